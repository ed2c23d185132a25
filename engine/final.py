"""Final renders (F12, animation, `blender -b -f/-a`): trace the scene camera
with the drawing core and write the passes into the render result."""

import time

import numpy as np

from . import perf_log
from .. import fractals, gpu_textures, sync
from ..pipeline import frame_plan, metrics, options, samples
from ..pipeline.core import Clock, DrawCore, FrameStats, accumulate, eye_inside, fence, read_texture
from ..sync import camera

STEPS_PASS = "Steps"

# (frame, FrameStats, passes) of the most recent final-render frame, kept
# only when asked (options.keep_last_frame: the benchmarks and tests): fenced
# trace time, DE evaluations per pixel and the pass arrays ({'colour',
# 'geom', 'info'[, 'light']}: (H, W, 4), bottom row first).
last_frame = None


# The light image's passes (core.LIGHT_SLOT: x AO, y Shadow, z Mist), with
# Blender's names, channels and View Layer switches (Cycles' AO and Mist,
# EEVEE's Shadow); means over the render samples, as Combined.
LIGHT_PASSES = (("AO", 0, 3, "RGB", 'COLOR', "use_pass_ambient_occlusion"),
                ("Shadow", 1, 3, "RGB", 'COLOR', "use_pass_shadow"),
                ("Mist", 2, 1, "Z", 'VALUE', "use_pass_mist"))


def light_passes(view_layer):
    """The LIGHT_PASSES the view layer asks for (a switch this Blender lacks is off)."""
    return [p for p in LIGHT_PASSES if getattr(view_layer, p[5], False)]


def register_passes(engine, scene, view_layer):
    """The passes this engine writes (Blender asks in update_render_passes)."""
    engine.register_pass(scene, view_layer, "Combined", 4, "RGBA", 'COLOR')
    if view_layer.use_pass_z:
        engine.register_pass(scene, view_layer, "Depth", 1, "Z", 'VALUE')
    if view_layer.use_pass_normal:
        engine.register_pass(scene, view_layer, "Normal", 3, "XYZ", 'VECTOR')
    for name, _x, channels, ids, kind, _switch in light_passes(view_layer):
        engine.register_pass(scene, view_layer, name, channels, ids, kind)
    engine.register_pass(scene, view_layer, STEPS_PASS, 1, "X", 'VALUE')


# Progress and stats go to Blender at most this often (seconds): each call
# is an RNA call and a redraw request, and a sample can take a millisecond.
PROGRESS_EVERY = 0.25


def cancelled(engine):
    """Whether the user cancelled the render (one place: tests count its calls)."""
    return engine.test_break()


class FinalRender:
    """One render job: the same instance renders every frame of an animation,
    so its core (and the GPU images) is reused across frames."""

    def __init__(self):
        self.clock = Clock()
        self.core = DrawCore()
        self.core.clock = self.clock
        self.reference = None  # a second core tracing without acceleration
        self.sampler = None    # the samples after the first (no temporal cache: they are not the frame's rays)
        self.log = None
        self.bakes_read = False
        self._accum = None     # (colour, light or None, frame buffer): the samples' running means on the GPU
        self._returned = None  # when the last frame's render() returned: Blender's time between frames
        self._progress_at = 0.0

    def start(self):
        """Once per job, before its first frame: read the bakes it traces
        with (a .blend rendered with -b had no setting change to do it)."""
        import bpy
        sync.bakes.sync_bakes(bpy.data.scenes)
        self.bakes_read = True

    def _compile_keyed(self, scene):
        """Before an animation's first frame: the trace variants of every
        value its keyed integer formula parameters take (DE Iterations is a
        literal of the variant, frame_plan.keyed_literals), so no frame of
        the job waits for a compile."""
        import dataclasses
        from .. import compat
        from ..pipeline import gpu_resources
        desc = sync.read(scene)
        settings = desc.settings
        if not fractals.registry().of(settings).is_3d:
            return
        frames = range(scene.frame_start, scene.frame_end + 1, max(scene.frame_step, 1))
        sets = frame_plan.keyed_literals(settings, compat.fcurves(scene), frames)
        if not sets or not options.current.literal_params:
            return
        keys = frame_plan.plan(settings, None, None, False, options.current,
                               environment=desc.lights.environment is not None).shaders
        for literals in sorted(sets):
            for key in keys:
                gpu_resources.trace_shader(dataclasses.replace(key, literals=literals))

    def _blender(self, call, *args):
        """A call into Blender, its time counted as Blender's."""
        t0 = time.perf_counter()
        try:
            return call(*args)
        finally:
            self.clock.add('blender', time.perf_counter() - t0)

    def _progress(self, engine, fraction, text=None, force=False):
        """Progress (and stats) to Blender, a few times a second."""
        now = time.perf_counter()
        if not force and now - self._progress_at < PROGRESS_EVERY:
            return
        self._progress_at = now
        self._blender(engine.update_progress, fraction)
        if text is not None:
            self._blender(engine.update_stats, "", text)

    def render(self, engine, depsgraph):
        begun = time.perf_counter()
        # Blender's time since the last frame returned (its image write, the
        # frame change) is this frame's: the log's columns add up to the wall.
        between = begun - self._returned if self._returned is not None else 0.0
        self.clock.take()
        try:
            return self._render(engine, depsgraph, begun, between)
        finally:
            self._returned = time.perf_counter()

    def _render(self, engine, depsgraph, begun, between):
        if not self.bakes_read:
            self.start()
            if engine.is_animation:
                self._compile_keyed(depsgraph.scene)
        scene = depsgraph.scene
        desc = sync.read(scene)
        settings = desc.settings
        width, height = camera.render_size(scene)
        view = camera.view_from_scene_camera(scene, depsgraph, width, height)
        view_layer = depsgraph.view_layer
        self._progress(engine, 0.0, "Fractal Tracer | tracing %dx%d" % (width, height), force=True)
        need_normals = view_layer.use_pass_normal
        light = bool(light_passes(view_layer))
        # A repeated trace would see its own frame in a temporal cache: with
        # the cache on, each frame is traced once (repeat whole jobs instead).
        cached = frame_plan.cache_mode(settings) is not None
        if settings.log_performance and self.log is None:
            self.log = perf_log.PerfLog.for_scene(scene)
            for _ in range(0 if cached else settings.log_warmup):
                self.core.trace(desc, view, need_normals=need_normals, light_pass=light)
        side = options.current.tile_size
        if not cached and self.log is None and max(width, height) > side:
            tiles = [(x, y, min(side, width - x), min(side, height - y))
                     for y in range(0, height, side) for x in range(0, width, side)]
        else:
            tiles = [(0, 0, width, height)]
        count = settings.log_repeats if (self.log and not cached) else 1
        # With a cache each frame is traced once, and so is its reference;
        # the core batches a cached frame only where that is the same trace
        # (a still camera, warm): the log records what it did.
        batch = settings.log_batch if self.log else 1
        keep = options.current.keep_last_frame and len(tiles) == 1
        # The whole info pass only where something reads more than Steps (the
        # kept frame, the log's artefact rate): else its x alone, a quarter
        # of the bytes, and the stats from sums on the GPU.
        read_info = True if keep or (self.log is not None and settings.log_reference) else 'steps'
        self._blender(engine.add_pass, STEPS_PASS, 1, "X")
        n_samples = settings.render_samples
        lens = camera.lens_from_camera(scene.camera) if scene.camera is not None else None
        counts, evaluations, ms, passes = [0, 0, 0], 0.0, 0.0, {}
        repeats = reference = artefacts = stats = None
        warp, warp_pixels = 0.0, 0
        for n, (x0, y0, w, h) in enumerate(tiles):
            tile = view if len(tiles) == 1 else view.tile(x0, y0, w, h)
            repeats = [self.core.trace(desc, tile, need_normals=need_normals, read_info=read_info, batch=batch,
                                       light_pass=light)
                       for _ in range(count)]
            stats = repeats[-1]
            if cancelled(engine):
                return None
            steps, info = self.core.take_steps(), self.core.take_info()
            if self.log is not None and settings.log_reference:
                if self.reference is None:
                    self.reference = DrawCore()
                    self.reference.clock = self.clock
                reference = self.reference.trace(metrics.without_acceleration(desc), tile,
                                                 need_normals=need_normals, batch=stats.batch)
                artefacts = metrics.artefact_rate(self.reference.info, info, view.footprint(), view.ortho)
            counts = [a + b for a, b in zip(counts, stats.counts)]
            evaluations += stats.mean_evaluations * w * h
            if self.log is not None:
                warp += metrics.warp_de(steps) * w * h
                warp_pixels += w * h
            ms += stats.ms
            means = None
            if n_samples > 1:
                rect = None if len(tiles) == 1 else (x0, y0, w, h)
                means = self._more_samples(engine, depsgraph, desc, view, rect, lens, n_samples, need_normals,
                                           (n, len(tiles)), light)
                if means is None:
                    return None
            result = self._blender(engine.begin_result, x0, y0, w, h)
            try:
                self._write(result.layers[0], view_layer, steps, info, means, passes if keep else None)
            finally:
                self._blender(engine.end_result, result)
            del steps, info, means
            self._progress(engine, (n + 1) / len(tiles))
        if len(tiles) > 1:
            stats = FrameStats(ms, evaluations / (width * height), width, height, stats.backend, stats.cache,
                               stats.gpu_bytes, stats.sdf, stats.grid_bytes, stats.rounds, 1, tiles=len(tiles),
                               counts=tuple(counts))
        global last_frame
        # A tiled frame keeps its stats, not its passes (the point of tiles).
        last_frame = (scene.frame_current, stats, passes) if options.current.keep_last_frame else None
        if stats.sdf and stats.sdf != "on":
            engine.report({'WARNING'}, "Fractal Tracer: baked SDF %s" % stats.sdf)
        for warning in self.warnings(desc, view, counts):
            engine.report({'WARNING'}, "Fractal Tracer: " + warning)
        self._progress(engine, 1.0, "Fractal Tracer | frame %d | %s" % (scene.frame_current, stats.summary()),
                       force=True)
        if self.log is not None:
            spent = self.clock.take()
            ended = time.perf_counter()
            inside = ended - begun
            split = dict(gpu=spent['gpu'], readback=spent['readback'], blender=spent['blender'] + between,
                         setup=max(inside - spent['gpu'] - spent['readback'] - spent['blender'], 0.0))
            self.log.write(scene.frame_current, settings, repeats, reference, artefacts,
                           wall=inside + between, split=split, warp_de=warp / max(warp_pixels, 1))
        return stats

    def _accumulator(self, w, h, light):
        """The running-mean images (RGBA32F) for a w x h tile, made once a size."""
        import gpu
        acc = self._accum
        if acc is None or (acc[0].width, acc[0].height) != (w, h) or (light and acc[1] is None):
            colour = gpu_textures.new((w, h), 'RGBA32F')
            light_tex = gpu_textures.new((w, h), 'RGBA32F') if light else None
            acc = self._accum = (colour, light_tex, None)
        # Frame buffers belong to one GL context (each render call's): made here, kept for its reads.
        slots = (acc[0],) + ((acc[1],) if light else ())
        acc = self._accum = (acc[0], acc[1], gpu.types.GPUFrameBuffer(color_slots=slots))
        return acc

    def _more_samples(self, engine, depsgraph, desc, view, rect, lens, count, need_normals, tile, light):
        """{'colour': Combined[, 'light': the light passes]} as the means of
        `count` samples (pipeline/samples.py), accumulated on the GPU
        (shaders/accumulate_comp.glsl: the running mean, as the viewport's)
        and read once: the first is the core's last trace; the rest are
        traced by a second core without the temporal cache (their rays are
        not the frame's, and the cache must see each frame once), each a
        few dispatches (core.SampleChain: plan, shaders and block set up
        once). With Blender's Motion Blur on, each sample sees the scene at
        its own time within the shutter (camera and every keyed setting,
        through RenderEngine.frame_set): there each sample sets up anew.
        desc: the frame's Description; rect: the tile of `view` this call renders, or None; light: whether
        the light passes are written. None if the user cancelled (checked
        before every sample)."""
        scene = depsgraph.scene
        r = scene.render
        blur = r.use_motion_blur and r.motion_blur_shutter > 0.0
        frame = scene.frame_current
        if self.sampler is None:
            self.sampler = DrawCore()
            self.sampler.clock = self.clock
        n, tiles = tile
        base = view if rect is None else view.tile(*rect)
        acc_colour, acc_light, acc_fb = self._accumulator(base.width, base.height, light)
        t0 = time.perf_counter()
        accumulate(self.core.colour_texture, acc_colour, 1.0)
        if light:
            accumulate(self.core.light_texture, acc_light, 1.0)
        self.clock.add('gpu', time.perf_counter() - t0)
        desc = samples.uncached(desc)
        sampler = self.sampler
        chain = None
        try:
            for k in range(1, count):
                if cancelled(engine):
                    return None
                v = base
                if blur:
                    time_k = frame + samples.shutter_offset(k, r.motion_blur_shutter, r.motion_blur_position)
                    self._blender(engine.frame_set, int(np.floor(time_k)), float(time_k - np.floor(time_k)))
                    v = camera.view_from_scene_camera(scene, depsgraph, view.width, view.height)
                    if rect is not None:
                        v = v.tile(*rect)
                    # The scene moved: settings, lights and camera at the sample's time.
                    desc, chain = samples.uncached(sync.read(scene)), None
                if chain is None:
                    chain = sampler.prepare_samples(desc, v, need_normals=need_normals, light_pass=light)
                sampler.trace_sample(chain, samples.sample_view(v, k, lens))
                t0 = time.perf_counter()
                accumulate(sampler.colour_texture, acc_colour, 1.0 / (k + 1))
                if light:
                    accumulate(sampler.light_texture, acc_light, 1.0 / (k + 1))
                self.clock.add('gpu', time.perf_counter() - t0)
                self._progress(engine, (n + (k + 1) / count) / tiles, "Fractal Tracer | sample %d/%d" % (k + 1, count))
        finally:
            if blur:
                self._blender(engine.frame_set, frame, 0.0)
        # The one wait for the samples, then one read a pass.
        fence(acc_fb, self.clock)
        w, h = base.width, base.height
        means = {'colour': read_texture(acc_fb, 0, w, h, self.clock)}
        if light:
            means['light'] = read_texture(acc_fb, 1, w, h, self.clock)
        return means

    def _write(self, layer, view_layer, steps, info, means, keep):
        """The passes of the last trace into a render result's layer, one
        foreach_set each from a contiguous float32 array. Steps goes first
        and is let go; then the image passes are read one at a time, so a
        frame (or tile) holds about one pass beside Blender's own result.
        steps: the DE evaluations (H, W); info: the whole info pass where it
        was read (else None); means: the samples' means of Combined and the
        light passes ('colour', 'light'; None: the trace's own); keep: a
        dict to keep them in (tests)."""
        means = means or {}
        put = self._put
        put(layer, STEPS_PASS, steps)
        if keep is not None:
            keep['info'] = info
        colour = means.pop('colour', None)
        if colour is None:
            colour = self.core.read_pass('colour')
        put(layer, "Combined", colour)
        if keep is not None:
            keep['colour'] = colour
        del colour
        wanted = light_passes(view_layer)
        if wanted:
            light = means.pop('light', None)
            if light is None:
                light = self.core.read_pass('light')
            for name, x, channels, _ids, _kind, _switch in wanted:
                put(layer, name, light[..., x:x + 1] if channels == 1 else np.repeat(light[..., x:x + 1], channels,
                                                                                     axis=-1))
            if keep is not None:
                keep['light'] = light
            del light
        if view_layer.use_pass_z or view_layer.use_pass_normal or keep is not None:
            geom = self.core.read_pass('geom')
            if view_layer.use_pass_z:
                put(layer, "Depth", geom[..., 3])
            if view_layer.use_pass_normal:
                put(layer, "Normal", geom[..., :3])
            if keep is not None:
                keep['geom'] = geom

    def _put(self, layer, name, values):
        """One pass from a float32 array (made contiguous once where it is a
        view of some channels), one foreach_set: Blender's time."""
        flat = np.ascontiguousarray(values, dtype=np.float32).reshape(-1)
        t0 = time.perf_counter()
        layer.passes[name].rect.foreach_set(flat)
        self.clock.add('blender', time.perf_counter() - t0)

    @staticmethod
    def warnings(desc, view, counts):
        settings = desc.settings
        out = list(metrics.frame_warnings(settings, counts, eye_inside(settings, view),
                                          fractals.registry().of(settings).label))
        return out + [desc.unused_lights] if desc.unused_lights else out

    def free(self):
        self._accum = None
        self.core.free()
        for extra in (self.reference, self.sampler):
            if extra is not None:
                extra.free()
