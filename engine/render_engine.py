"""The RenderEngine: thin; each method hands its work to final.py or
viewport.py and makes sure no exception escapes into Blender (one that
escaped render() crashed bpy 5.0.1)."""

import traceback

import bpy

from . import final, viewport
from ..sync import world


class FractalTracerEngine(bpy.types.RenderEngine):
    bl_idname = 'FRACTAL_TRACER'
    bl_label = "Fractal Tracer"
    # Draw with Blender's GPU module inside render() too (headless: EGL).
    bl_use_gpu_context = True
    # No material previews: fractals have no materials to preview.
    bl_use_preview = False
    # The Shader Editor edits the World's Blender nodes under this engine
    # (Background, Environment Texture): Blender hides them from a custom
    # engine unless it says it draws no node system of its own.
    bl_use_shading_nodes_custom = False

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._final = None
        self._viewport = None

    def __del__(self):
        # Engine instances go away with their render job or viewport.
        for owner in (getattr(self, "_final", None), getattr(self, "_viewport", None)):
            if owner is not None:
                owner.free()

    def _fail(self, ex):
        msg = "Fractal Tracer: %s" % (ex,)
        traceback.print_exc()
        self.report({'ERROR'}, msg)
        self.error_set(msg)

    # -- final renders -----------------------------------------------------
    def render(self, depsgraph):
        try:
            if self._final is None:
                self._final = final.FinalRender()
            world.look_again()
            self._final.render(self, depsgraph)
        except Exception as ex:  # Never let it reach Blender.
            self._fail(ex)

    def update_render_passes(self, scene=None, renderlayer=None):
        try:
            final.register_passes(self, scene, renderlayer)
        except Exception as ex:
            traceback.print_exc()
            self.report({'ERROR'}, "Fractal Tracer passes: %s" % ex)

    # -- viewport ----------------------------------------------------------
    def view_update(self, context, depsgraph):
        # Any change of settings, camera or frame: draw again.
        world.look_again()
        self.tag_redraw()

    def view_draw(self, context, depsgraph):
        try:
            if self._viewport is None:
                self._viewport = viewport.ViewportRender()
            self._viewport.draw(self, context, depsgraph)
        except Exception as ex:
            traceback.print_exc()
            self.report({'ERROR'}, "Fractal Tracer viewport: %s" % ex)
            self.update_stats("", "Fractal Tracer error: %s" % ex)


classes = (FractalTracerEngine,)
