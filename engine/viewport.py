"""The 3D viewport in Rendered shading: trace the region's view with the
drawing core and show the Combined image through the display shader."""

from .. import fractals, gpu_textures, sync
from ..pipeline import gpu_resources, samples
from ..pipeline import params as params_mod
from ..pipeline.core import DrawCore, accumulate, eye_inside
from ..sync import camera

# Draws so far, the last one's FrameStats and the pixel sizes drawn, for
# tests and tools that watch the viewport from outside (a real Blender UI).
draw_count = 0
last_stats = None
pixel_sizes_drawn = {}
last_samples = (0, 0)  # (samples in the shown image, Viewport Samples)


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
        self.sampler = DrawCore()  # samples after the first (no temporal cache)
        self.last_view = None
        self.full_ms = None  # the last full-resolution frame's time
        # Progressive samples of a still view: the running mean, how many
        # samples it holds, and what they were traced for.
        self.accum = None
        self.samples_done = 0
        self.samples_key = None
        self.first_stats = None

    def draw(self, engine, context, depsgraph):
        import gpu
        region = context.region
        width, height = region.width, region.height
        if width <= 0 or height <= 0:
            return None  # A collapsed region draws nothing.
        scene = depsgraph.scene
        desc = sync.read(scene)
        settings = desc.settings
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
        through_camera = context.region_data is not None and context.region_data.view_perspective == 'CAMERA'
        texture, stats, sample_note = self._trace(engine, scene, desc, view, core, size, through_camera)

        shader = gpu_resources.display_shader()
        gpu.state.blend_set('ALPHA_PREMULT')
        engine.bind_display_space_shader(scene)
        shader.bind()
        gpu_textures.bind_sampler(shader, "image", texture)
        gpu_resources.fullscreen_batch(shader).draw(shader)
        engine.unbind_display_space_shader()
        gpu.state.blend_set('NONE')
        text = "Fractal Tracer | " + stats.summary() + sample_note
        if size > 1:
            text += " | pixel size %d while moving" % size
        if eye_inside(settings, view):
            text += " | the camera is inside the %s: move it out" % fractals.registry().of(settings).label
        if desc.unused_lights:
            text += " | " + desc.unused_lights
        engine.update_stats("", text)
        global draw_count, last_stats
        draw_count += 1
        last_stats = stats
        pixel_sizes_drawn[size] = pixel_sizes_drawn.get(size, 0) + 1
        return stats

    def _trace(self, engine, scene, desc, view, core, size, through_camera):
        """(texture to show, the frame's FrameStats, stats note). Moving: one
        coarse sample. Still: sample 0 through the core (temporal cache and
        all), then one more jittered sample a redraw into the running mean
        until Viewport Samples; a view whose samples are done is shown
        without tracing. The stats stay sample 0's: the cache's saving.
        Depth of field only through the scene camera, as Blender's own."""
        settings = desc.settings
        if size > 1 or settings.viewport_samples <= 1:
            stats = core.trace(desc, view, read_info=False)
            if size == 1:
                self.full_ms = stats.ms
            self.samples_key = None
            return core.colour_texture, stats, ""
        # Everything the block holds (settings, view, the scene's lights):
        # any change starts the samples again.
        key = (bytes(params_mod.build(settings, view, lights=desc.lights)), view.width, view.height)
        if key != self.samples_key or self.accum is None:
            stats = core.trace(desc, view, read_info=False)
            self.full_ms = stats.ms
            self.first_stats = stats
            self._ensure_accum(view.width, view.height)
            self._accumulate(core.colour_texture, 1.0)
            self.samples_key, self.samples_done = key, 1
        elif self.samples_done < settings.viewport_samples:
            k = self.samples_done
            lens = camera.lens_from_camera(scene.camera) if (through_camera and scene.camera is not None) else None
            self.sampler.trace(samples.uncached(desc), samples.sample_view(view, k, lens), read_info=False)
            self._accumulate(self.sampler.colour_texture, 1.0 / (k + 1))
            self.samples_done += 1
        if self.samples_done < settings.viewport_samples:
            engine.tag_redraw()  # refine while nothing changes
        global last_samples
        last_samples = (self.samples_done, settings.viewport_samples)
        return self.accum, self.first_stats, " | sample %d/%d" % (self.samples_done, settings.viewport_samples)

    def _ensure_accum(self, w, h):
        if self.accum is None or (self.accum.width, self.accum.height) != (w, h):
            self.accum = gpu_textures.new((w, h), 'RGBA32F')

    def _accumulate(self, texture, weight):
        accumulate(texture, self.accum, weight)

    def free(self):
        self.core.free()
        self.coarse.free()
        self.sampler.free()
        self.accum = None
