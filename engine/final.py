"""Final renders (F12, animation, `blender -b -f/-a`): trace the scene camera
with the drawing core and write the passes into the render result."""

import numpy as np

from . import camera, metrics, perf_log, samples
from .. import fractals
from . import frame_plan, options
from .core import DrawCore, FrameStats

STEPS_PASS = "Steps"

# (frame, FrameStats, passes) of the most recent final-render frame, kept
# only when asked (options.keep_last_frame: the benchmarks and tests): fenced
# trace time, DE evaluations per pixel and the pass arrays ({'colour',
# 'geom', 'info'}: (H, W, 4), bottom row first).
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


class FinalRender:
    """One render job: the same instance renders every frame of an animation,
    so its core (and the GPU images) is reused across frames."""

    def __init__(self):
        self.core = DrawCore()
        self.reference = None  # a second core tracing without acceleration
        self.sampler = None    # the samples after the first (no temporal cache: they are not the frame's rays)
        self.log = None
        self.bakes_read = False

    def start(self):
        """Once per job, before its first frame: read the bakes it traces
        with (a .blend rendered with -b had no setting change to do it)."""
        import bpy
        from .core import sync_bakes
        sync_bakes(bpy.data.scenes)
        self.bakes_read = True

    def render(self, engine, depsgraph):
        if not self.bakes_read:
            self.start()
        scene = depsgraph.scene
        settings = scene.fractal_tracer
        width, height = camera.render_size(scene)
        view = camera.view_from_scene_camera(scene, depsgraph, width, height)
        view_layer = depsgraph.view_layer
        engine.update_stats("", "Fractal Tracer | tracing %dx%d" % (width, height))
        need_normals = view_layer.use_pass_normal
        light = bool(light_passes(view_layer))
        # A repeated trace would see its own frame in a temporal cache: with
        # the cache on, each frame is traced once (repeat whole jobs instead).
        cached = frame_plan.cache_mode(settings) is not None
        if settings.log_performance and self.log is None:
            self.log = perf_log.PerfLog.for_scene(scene)
            for _ in range(0 if cached else settings.log_warmup):
                self.core.trace(settings, view, need_normals=need_normals, light_pass=light)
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
        engine.add_pass(STEPS_PASS, 1, "X")
        n_samples = settings.render_samples
        lens = samples.lens_from_camera(scene.camera) if scene.camera is not None else None
        counts, evaluations, ms, passes = [0, 0, 0], 0.0, 0.0, {}
        repeats = reference = artefacts = stats = None
        for n, (x0, y0, w, h) in enumerate(tiles):
            tile = view if len(tiles) == 1 else view.tile(x0, y0, w, h)
            repeats = [self.core.trace(settings, tile, need_normals=need_normals, batch=batch, light_pass=light)
                       for _ in range(count)]
            stats = repeats[-1]
            if engine.test_break():
                return None
            info = self.core.take_info()
            if self.log is not None and settings.log_reference:
                if self.reference is None:
                    self.reference = DrawCore()
                reference = self.reference.trace(metrics.WithoutAcceleration(settings), tile,
                                                 need_normals=need_normals, batch=stats.batch)
                artefacts = metrics.artefact_rate(self.reference.info, info, view.footprint(), view.ortho)
            counts = [a + b for a, b in zip(counts, metrics.status_counts(info))]
            evaluations += stats.mean_evaluations * w * h
            ms += stats.ms
            means = None
            if n_samples > 1:
                rect = None if len(tiles) == 1 else (x0, y0, w, h)
                means = self._more_samples(engine, depsgraph, view, rect, lens, n_samples, need_normals,
                                           (n, len(tiles)), light)
                if means is None:
                    return None
            result = engine.begin_result(x0, y0, w, h)
            try:
                self._write(result.layers[0], view_layer, info, means, passes if keep else None)
            finally:
                engine.end_result(result)
            del info, means
            engine.update_progress((n + 1) / len(tiles))
        if len(tiles) > 1:
            stats = FrameStats(ms, evaluations / (width * height), width, height, stats.backend, stats.cache,
                               stats.gpu_bytes, stats.sdf, stats.grid_bytes, stats.rounds, 1, tiles=len(tiles))
        global last_frame
        # A tiled frame keeps its stats, not its passes (the point of tiles).
        last_frame = (scene.frame_current, stats, passes) if options.current.keep_last_frame else None
        if self.log is not None:
            self.log.write(scene.frame_current, settings, repeats, reference, artefacts)
        if stats.sdf and stats.sdf != "on":
            engine.report({'WARNING'}, "Fractal Tracer: baked SDF %s" % stats.sdf)
        for warning in self.warnings(settings, view, counts):
            engine.report({'WARNING'}, "Fractal Tracer: " + warning)
        engine.update_progress(1.0)
        engine.update_stats("", "Fractal Tracer | frame %d | %s" % (scene.frame_current, stats.summary()))
        return stats

    def _more_samples(self, engine, depsgraph, view, rect, lens, count, need_normals, tile, light):
        """{'colour': Combined[, 'light': the light passes]} as the means of
        `count` samples (engine/samples.py): the first is the core's last
        trace; the rest are traced by a second core
        without the temporal cache (their rays are not the frame's, and the
        cache must see each frame once). With Blender's Motion Blur on, each
        sample sees the scene at its own time within the shutter (camera
        and every keyed setting, through RenderEngine.frame_set). rect: the
        tile of `view` this call renders, or None; light: whether the light
        passes are written. None if the user cancelled."""
        scene = depsgraph.scene
        r = scene.render
        blur = r.use_motion_blur and r.motion_blur_shutter > 0.0
        frame = scene.frame_current
        names = ('colour', 'light') if light else ('colour',)
        mean = {name: self.core.read_pass(name).astype(np.float64) for name in names}
        if self.sampler is None:
            self.sampler = DrawCore()
        n, tiles = tile
        try:
            for k in range(1, count):
                if engine.test_break():
                    return None
                v = view
                if blur:
                    time = frame + samples.shutter_offset(k, r.motion_blur_shutter, r.motion_blur_position)
                    engine.frame_set(int(np.floor(time)), float(time - np.floor(time)))
                    v = camera.view_from_scene_camera(scene, depsgraph, view.width, view.height)
                if rect is not None:
                    v = v.tile(*rect)
                self.sampler.trace(samples.Uncached(scene.fractal_tracer), samples.sample_view(v, k, lens),
                                   need_normals=need_normals, read_info=False, light_pass=light)
                for name in names:
                    mean[name] += (self.sampler.read_pass(name) - mean[name]) / (k + 1)
                engine.update_progress((n + (k + 1) / count) / tiles)
                engine.update_stats("", "Fractal Tracer | sample %d/%d" % (k + 1, count))
        finally:
            if blur:
                engine.frame_set(frame, 0.0)
        return {name: m.astype(np.float32) for name, m in mean.items()}

    def _write(self, layer, view_layer, info, means, keep):
        """The passes of the last trace into a render result's layer. The
        info pass goes into Steps first and is let go; then the image passes
        are read one at a time, so a frame (or tile) holds about one pass
        beside Blender's own result. means: the samples' means of Combined
        and the light passes ('colour', 'light'; None: the trace's own);
        keep: a dict to keep them in (tests)."""
        means = means or {}
        layer.passes[STEPS_PASS].rect.foreach_set(np.ascontiguousarray(info[..., 0]).reshape(-1))
        if keep is not None:
            keep['info'] = info
        colour = means.pop('colour', None)
        if colour is None:
            colour = self.core.read_pass('colour')
        layer.passes["Combined"].rect.foreach_set(colour.reshape(-1))
        if keep is not None:
            keep['colour'] = colour
        del colour
        wanted = light_passes(view_layer)
        if wanted:
            light = means.pop('light', None)
            if light is None:
                light = self.core.read_pass('light')
            for name, x, channels, _ids, _kind, _switch in wanted:
                values = np.repeat(light[..., x:x + 1], channels, axis=-1)
                layer.passes[name].rect.foreach_set(np.ascontiguousarray(values).reshape(-1))
            del light
        if view_layer.use_pass_z or view_layer.use_pass_normal or keep is not None:
            geom = self.core.read_pass('geom')
            if view_layer.use_pass_z:
                layer.passes["Depth"].rect.foreach_set(np.ascontiguousarray(geom[..., 3]).reshape(-1))
            if view_layer.use_pass_normal:
                layer.passes["Normal"].rect.foreach_set(np.ascontiguousarray(geom[..., :3]).reshape(-1))
            if keep is not None:
                keep['geom'] = geom

    @staticmethod
    def warnings(settings, view, counts):
        from .core import eye_inside
        return metrics.frame_warnings(settings, counts, eye_inside(settings, view),
                                      fractals.registry().of(settings).label)

    def free(self):
        self.core.free()
        for extra in (self.reference, self.sampler):
            if extra is not None:
                extra.free()
