"""The GPU renderer's name, read once inside a render (the gpu module only
works there in background mode)."""

import bpy

renderer = None


@bpy.app.handlers.persistent
def _grab(scene, *_args):
    global renderer
    if renderer is None:
        try:
            import gpu
            renderer = gpu.platform.renderer_get()
        except Exception:  # outside a GPU context: try again on the next frame
            pass


bpy.app.handlers.render_post.append(_grab)
