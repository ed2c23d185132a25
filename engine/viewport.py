"""The 3D viewport in Rendered shading: trace the region's view with the
drawing core and show the Combined image through the display shader."""

from .. import fractals
from . import camera
from . import gpu_resources
from .core import DrawCore, eye_inside

# Draws so far and the last one's FrameStats, for tests and tools that
# watch the viewport from outside (a real Blender UI).
draw_count = 0
last_stats = None


class ViewportRender:
    """Per engine instance, i.e. per viewport region."""

    def __init__(self):
        self.core = DrawCore()

    def draw(self, engine, context, depsgraph):
        import gpu
        region = context.region
        width, height = region.width, region.height
        if width <= 0 or height <= 0:
            return None  # A collapsed region draws nothing.
        scene = depsgraph.scene
        view = camera.view_from_region(context, depsgraph, width, height)
        stats = self.core.trace(scene.fractal_tracer, view, read_info=False)

        shader = gpu_resources.display_shader()
        gpu.state.blend_set('ALPHA_PREMULT')
        engine.bind_display_space_shader(scene)
        shader.bind()
        shader.uniform_sampler("image", self.core.colour_texture)
        gpu_resources.fullscreen_batch(shader).draw(shader)
        engine.unbind_display_space_shader()
        gpu.state.blend_set('NONE')
        text = "Fractal Tracer | " + stats.summary()
        if eye_inside(scene.fractal_tracer, view):
            text += " | the camera is inside the %s: move it out" % fractals.registry().of(scene.fractal_tracer).label
        engine.update_stats("", text)
        global draw_count, last_stats
        draw_count += 1
        last_stats = stats
        return stats

    def free(self):
        self.core.free()
