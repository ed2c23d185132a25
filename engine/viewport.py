"""The 3D viewport in Rendered shading: trace the region's view with the
drawing core and show the Combined image through the display shader."""

from .. import fractals
from . import camera
from . import gpu_resources
from .core import DrawCore, eye_inside

# Draws so far, the last one's FrameStats and the pixel sizes drawn, for
# tests and tools that watch the viewport from outside (a real Blender UI).
draw_count = 0
last_stats = None
pixel_sizes_drawn = {}


# A frame's time under this while the view moves: 60 frames a second.
TARGET_MS = 1000.0 / 60.0
PIXEL_SIZES = (1, 2, 4, 8)


def pixel_size(setting, moving, full_ms):
    """The pixel size of a viewport frame: full resolution while still; while
    moving the setting's, or (AUTO) the smallest whose share of the last full
    frame's time (time / size^2) is under TARGET_MS."""
    if not moving or setting == '1':
        return 1
    if setting != 'AUTO':
        return int(setting)
    if full_ms is None:
        return 1
    for size in PIXEL_SIZES:
        if full_ms / (size * size) <= TARGET_MS:
            return size
    return PIXEL_SIZES[-1]


class ViewportRender:
    """Per engine instance, i.e. per viewport region. While the view moves it
    traces at a lower resolution (Pixel Size) with a core of its own, so
    neither core reallocates its images; once still, full resolution."""

    def __init__(self):
        self.core = DrawCore()
        self.coarse = DrawCore()
        self.last_view = None
        self.full_ms = None  # the last full-resolution frame's time

    def draw(self, engine, context, depsgraph):
        import gpu
        region = context.region
        width, height = region.width, region.height
        if width <= 0 or height <= 0:
            return None  # A collapsed region draws nothing.
        scene = depsgraph.scene
        settings = scene.fractal_tracer
        view = camera.view_from_region(context, depsgraph, width, height)
        key = (tuple(view.eye), tuple(view.forward), tuple(view.up), view.frustum, width, height)
        moving = self.last_view is not None and key != self.last_view
        self.last_view = key
        size = pixel_size(settings.viewport_pixel_size, moving, self.full_ms)
        if size > 1:
            core = self.coarse
            view = camera.view_from_region(context, depsgraph, max(1, width // size), max(1, height // size))
            engine.tag_redraw()  # once the view stops, the next draw is full resolution
        else:
            core = self.core
        stats = core.trace(settings, view, read_info=False)
        if size == 1:
            self.full_ms = stats.ms

        shader = gpu_resources.display_shader()
        gpu.state.blend_set('ALPHA_PREMULT')
        engine.bind_display_space_shader(scene)
        shader.bind()
        shader.uniform_sampler("image", core.colour_texture)
        gpu_resources.fullscreen_batch(shader).draw(shader)
        engine.unbind_display_space_shader()
        gpu.state.blend_set('NONE')
        text = "Fractal Tracer | " + stats.summary()
        if size > 1:
            text += " | pixel size %d while moving" % size
        if eye_inside(scene.fractal_tracer, view):
            text += " | the camera is inside the %s: move it out" % fractals.registry().of(scene.fractal_tracer).label
        engine.update_stats("", text)
        global draw_count, last_stats
        draw_count += 1
        last_stats = stats
        pixel_sizes_drawn[size] = pixel_sizes_drawn.get(size, 0) + 1
        return stats

    def free(self):
        self.core.free()
        self.coarse.free()
