"""The one drawing core: traces a view into pass images on the GPU.

Both the viewport (view_draw) and final renders (render) call
`DrawCore.trace`; tests exercise it through real renders. A DrawCore owns
the images of one consumer (a viewport region or a render job) and
rebuilds them only when the size changes. Must be used inside a GPU
context (RenderEngine with bl_use_gpu_context)."""

import time

import numpy as np

from .. import fractals
from .. import gpu_textures
from . import frame_plan, gpu_resources, metrics, options
from .description import Description
from . import params as params_mod
from . import rounds as rounds_mod
from .temporal_cache import TemporalCache

PASS_SLOTS = {'colour': 0, 'geom': 1, 'info': 2}
# The AO, Shadow and Mist passes' image (x, y, z): made and written only for
# a trace that asks for them (trace(light_pass=True)), the frame buffer's 4th.
LIGHT_SLOT = 3


class FrameStats:
    """What one traced frame cost."""

    def __init__(self, ms, mean_evaluations, width, height, backend, cache=None, gpu_bytes=0, sdf=None,
                 grid_bytes=0, rounds=1, batch=1, tiles=1, counts=None):
        self.ms = ms
        # (pixels, rays that hit or ran out of steps, rays out of steps): the frame's warnings (metrics)
        self.counts = counts
        self.tiles = tiles  # final frames past options.tile_size are traced in tiles
        self.batch = batch  # traces per fence: ms is one trace's share of them
        self.rounds = rounds  # dispatches of the trace (pipeline/rounds.py)
        # None (SDF off), 'on', or why the bake was not used this frame.
        self.sdf = sdf
        self.gpu_bytes = gpu_bytes
        self.grid_bytes = grid_bytes  # of gpu_bytes, the baked SDF's
        self.mean_evaluations = mean_evaluations
        self.width = width
        self.height = height
        self.backend = backend
        # None (cache off), or 'warm' / 'cold' and the cache mode.
        self.cache = cache

    def summary(self):
        text = "%.1f ms | %.1f DE/px | %dx%d %s" % (
            self.ms, self.mean_evaluations, self.width, self.height, self.backend.lower())
        if self.cache:
            text += " | cache %s" % self.cache
        if self.sdf:
            text += " | sdf %s" % self.sdf
        if self.rounds > 1:
            text += " | %d rounds" % self.rounds
        if self.tiles > 1:
            text += " | %d tiles" % self.tiles
        return text


def sdf_grid(desc):
    """(GPUGrid or None, note): the baked SDF to trace with this frame. A
    bake that no longer matches the settings is not used, and says why."""
    settings = desc.settings
    if settings.acceleration != 'SDF':
        return None, None
    formula = fractals.registry().of(settings)
    if not formula.is_3d:
        return None, "not used for %s (2D)" % formula.label
    from ..sdf import grid
    # No file I/O here: the bake was read when the setting changed, by the
    # Load or Bake operator or at the render job's start (sync/bakes.py).
    entry = desc.sdf_bake
    if entry is None:
        return None, "not loaded (Load SDF or Bake SDF): tracing with the DE"
    if entry.error is not None:
        return None, "unavailable (%s): tracing with the DE" % entry.error
    reason = grid.stale_reason(entry.meta, settings)
    if reason is not None:
        return None, "stale (%s): tracing with the DE" % reason
    return entry.gpu_grid(), "on"


def eye_inside(settings, view):
    """Whether the camera sits inside the formula's set (float64 DE at the
    eye at or below 0, or an orbit that never escapes): every ray hits at once."""
    de = fractals.cpu_de_inside(settings)
    if de is None:
        return False
    d, mask = de(np.asarray(view.eye)[None])
    return bool(mask[0]) or float(d[0]) <= 0.0


def eye_clearance(settings, view):
    """Float64 DE at the camera: nothing is nearer to it than this. Far out
    the Mandelbulb's estimate outgrows the distance (tests/test_bound.py),
    so no more than the distance to its bounding ball."""
    de = fractals.cpu_de(settings)
    if de is None:
        return 0.0
    clearance = float(de(np.asarray(view.eye)[None])[0])
    radius = params_mod.bounding_radius(settings, view)
    if radius > 0.0:
        clearance = min(clearance, max(float(np.linalg.norm(view.eye)) - radius, 0.0))
    return clearance


def _settings_of(desc):
    """desc.settings; a PropertyGroup or anything else is refused: the GPU
    side reads a frame's scene as sync.read made it, once, never from RNA."""
    if not isinstance(desc, Description):
        raise TypeError("the drawing core traces a pipeline.description.Description (sync.read(scene)), "
                        "not %s" % type(desc).__name__)
    return desc.settings


class Clock:
    """Seconds a render job spends, per kind, since the last take(): 'gpu'
    (dispatch calls and the fences that wait for them), 'readback' (pass
    images read into memory), 'blender' (Blender's own calls). Shared by a
    job's cores (engine/final.py); engine/perf_log.py writes it per frame."""

    KINDS = ('gpu', 'readback', 'blender')

    def __init__(self):
        self.spent = dict.fromkeys(self.KINDS, 0.0)

    def add(self, kind, seconds):
        self.spent[kind] += seconds

    def take(self):
        spent, self.spent = self.spent, dict.fromkeys(self.KINDS, 0.0)
        return spent


class SampleChain:
    """What the render samples after the first of one frame (or tile)
    share, set up once (DrawCore.prepare_samples): the plan, the compiled
    shaders, the grid, the frame buffer and the parameter block, of which
    each sample repacks only its view's fields (params.Block.for_view)."""

    def __init__(self, desc, plan, shaders, grid, block, fb, light_pass, need_normals):
        self.desc, self.plan, self.shaders, self.grid = desc, plan, shaders, grid
        self.block, self.fb, self.light_pass, self.need_normals = block, fb, light_pass, need_normals
        self.inside = None  # the chain without the grid, for a sample whose eye is inside (made when needed)


def accumulate(texture, accum, weight):
    """Fold one sample (texture) into a running mean image (accum, RGBA32F
    of the same size): accum += (sample - accum) * weight, weight 1 / (samples
    so far); weight 1 copies. shaders/accumulate_comp.glsl."""
    import gpu
    sh = gpu_resources.accumulate_shader()
    sh.bind()
    gpu_textures.bind_sampler(sh, 'sample_in', texture)
    sh.image('accum', accum)
    sh.uniform_float('weight', weight)
    gpu.compute.dispatch(sh, (accum.width + 7) // 8, (accum.height + 7) // 8, 1)


def read_texture(fb, slot, w, h, clock=None, channels=4):
    """(H, W, 4) float32 of colour slot `slot` of frame buffer fb, one read;
    channels=1: its x alone, (H, W), a quarter of the bytes."""
    import gpu
    t0 = time.perf_counter()
    arr = np.empty((h, w, channels) if channels > 1 else (h, w), dtype=np.float32)
    with fb.bind():
        fb.read_color(0, 0, w, h, channels, slot, 'FLOAT',
                      data=gpu.types.Buffer('FLOAT', arr.size, arr.reshape(-1)))
    if clock is not None:
        clock.add('readback', time.perf_counter() - t0)
    return arr


def fence(fb, clock=None):
    """Wait for the GPU's work so far: a one-pixel read of fb."""
    t0 = time.perf_counter()
    with fb.bind():
        fb.read_color(0, 0, 1, 1, 4, 0, 'FLOAT')
    if clock is not None:
        clock.add('gpu', time.perf_counter() - t0)


class DrawCore:
    def __init__(self):
        self.clock = None  # a Clock the job's time goes into (engine/final.py), or None
        self._size = None
        self._textures = None
        self._light = None
        self._ubo = None
        self._fb = None
        self._info = None
        self._steps = None
        self._sums = None
        self.cache = None
        self.rounds = None
        self.last_stats = None
        self._environment = None  # the World's bake where the trace dispatched is an environment variant

    # -- GPU objects owned by this consumer ------------------------------------
    @staticmethod
    def check_size(width, height):
        """Refuse, before anything is allocated, a frame the GPU cannot hold
        as one image (the driver would fail, or worse)."""
        import gpu
        limit = gpu.capabilities.max_texture_size_get()
        if max(width, height) > limit:
            raise ValueError("Resolution %dx%d is larger than this GPU's largest image (%d pixels a side): lower "
                             "the resolution or its %% scale" % (width, height, limit))

    def _ensure(self, width, height, light_pass):
        if self._size != (width, height):
            self._textures = tuple(gpu_textures.new((width, height), 'RGBA32F') for _ in PASS_SLOTS)
            self._light = None
            self._size = (width, height)
        if light_pass and self._light is None:
            self._light = gpu_textures.new((width, height), 'RGBA32F')

    def _upload(self, block):
        import gpu
        if self._ubo is None:
            self._ubo = gpu.types.GPUUniformBuf(block)
        else:
            self._ubo.update(block)

    def free(self):
        self._free_cache()
        self._free_rounds()
        self._fb = None
        self._info = None
        self._sums = None
        self._textures = None
        self._light = None
        self._ubo = None
        self._size = None

    def _free_cache(self):
        if self.cache is not None:
            self.cache.free()
            self.cache = None

    def _free_rounds(self):
        if self.rounds is not None:
            self.rounds.free()
            self.rounds = None

    def gpu_bytes(self):
        w, h = self._size or (0, 0)
        images = len(PASS_SLOTS) + (1 if self._light is not None else 0)
        return (w * h * 16 * images + (self.cache.gpu_bytes() if self.cache else 0)
                + (self.rounds.gpu_bytes() if self.rounds else 0))

    @property
    def info(self):
        """The last trace's info pass, already read for its stats."""
        return self._info

    def take_info(self):
        """The last trace's info pass, no longer held here."""
        info, self._info = self._info, None
        return info

    def take_steps(self):
        """The last trace's DE evaluations per pixel (the info pass's x,
        (H, W) float32, contiguous: the Steps pass), no longer held here;
        from a trace(read_info='steps') it is all that was read, from one
        that read the whole info pass a copy of its x (the pass stays)."""
        if self._steps is None and self._info is not None:
            return np.ascontiguousarray(self._info[..., 0])
        steps, self._steps = self._steps, None
        return steps

    @property
    def colour_texture(self):
        return self._textures[0] if self._textures else None

    @property
    def light_texture(self):
        """The AO, Shadow and Mist image of the last light_pass trace, or None."""
        return self._light

    # -- tracing ---------------------------------------------------------------
    def trace(self, desc, view, need_normals=False, read_info=True, batch=1, light_pass=False):
        """Trace `view` of a frame's scene (desc: a pipeline.description
        Description, sync.read's) into this core's pass images.

        Returns FrameStats: fenced wall time (dispatch, then a 1-pixel read
        that waits for the GPU), mean DE evaluations per pixel and the ray
        counts. read_info: True reads the whole info pass (self.info);
        'steps' (a final frame) only its DE evaluations (take_steps), and
        False (the viewport) nothing: there the mean and counts come from
        per-tile sums on the GPU. batch > 1 submits that many
        identical traces before the fence and times one of them: the GPU's
        work alone (pipeline/frame_plan.py says when a temporal cache may).
        light_pass: also write the AO, Shadow and Mist passes (read_pass('light'))."""
        import gpu
        settings = _settings_of(desc)
        self.check_size(view.width, view.height)
        mode = frame_plan.cache_mode(settings)
        frame = None
        if mode is None:
            self._free_cache()
        else:
            if self.cache is None:
                self.cache = TemporalCache()
            clearance = eye_clearance(settings, view) if mode == 'REPROJECT' else 0.0
            frame = self.cache.begin(settings, view, clearance)
        grid, sdf_note = sdf_grid(desc)
        if grid is not None and eye_inside(settings, view):
            # The grid knows the surface's shell, not the solid's inside:
            # from a camera inside, its distances step to the shell's inner
            # side, where the DE trace hits at once (the seed's flythrough
            # passes through a pillar around frames 1740-1800).
            grid = None
        w, h = view.width, view.height
        plan = frame_plan.plan(settings, view, frame, grid is not None, options.current, batch,
                               rounds_fit=rounds_mod.fit(w, h) if settings.compact_rays else True,
                               light_pass=light_pass, environment=desc.lights.environment is not None)
        block = params_mod.build(settings, view, need_normals=need_normals, cache=frame, sdf=grid, lights=desc.lights)
        surface = plan.shaders[0].sdf_surface
        self._environment = desc.lights.environment if plan.shaders[0].environment else None
        self._ensure(w, h, light_pass)
        self._upload(block)
        if not plan.budgets:
            self._free_rounds()
        # Shaders are looked up (compiled on first use) before the timed span.
        shaders = [gpu_resources.trace_shader(key) for key in plan.shaders]
        # Frame buffers belong to one GL context: made per call (cheap), kept
        # for this call's reads.
        fb = self._fb = gpu.types.GPUFrameBuffer(
            color_slots=self._textures + ((self._light,) if light_pass else ()))
        t0 = time.perf_counter()
        groups = ((w + 7) // 8, (h + 7) // 8, 1)
        for _ in range(plan.batch):
            if plan.scatter:
                self._scatter(groups)
            if plan.budgets:
                self._trace_rounds(settings, grid, shaders, plan.budgets, groups, light_pass, surface, frame, mode)
            elif plan.backend == 'COMPUTE':
                for shader in shaders:  # the trace; under motion then the deferred pixels, packed
                    self._bind_compute(shader, grid, frame, mode, light_pass, surface)
                    gpu.compute.dispatch(shader, *groups)
            else:
                self._draw_fragment(shaders[0], fb, w, h, grid, surface)
        # The fence: a one-pixel read blocks until the GPU has finished.
        with fb.bind():
            fb.read_color(0, 0, 1, 1, 4, 0, 'FLOAT')
        spent = time.perf_counter() - t0
        if self.clock is not None:
            self.clock.add('gpu', spent)
        ms = spent * 1000.0 / plan.batch
        if frame is not None:
            self.cache.end()
        self._info = self._steps = None
        if read_info is True:
            # The info pass is read once per trace: for the stats and the result.
            self._info = self.read_pass('info')
            mean_evaluations = float(self._info[..., 0].mean())
            counts = metrics.status_counts(self._info)
        else:
            mean_evaluations, counts = self._sums_on_gpu(w, h)
            if read_info == 'steps':
                self._steps = read_texture(fb, PASS_SLOTS['info'], w, h, self.clock, channels=1)
        cache_state = None if frame is None else "%s %s" % (mode.lower(), "warm" if frame.warm else "cold")
        stats = FrameStats(ms, mean_evaluations, w, h, plan.backend, cache_state,
                           self.gpu_bytes() + (grid.gpu_bytes if grid is not None else 0), sdf_note,
                           grid.gpu_bytes if grid is not None else 0, plan.rounds, plan.batch, counts=counts)
        self.last_stats = stats
        return stats

    def _scatter(self, groups):
        """REPROJECT under motion: last frame's end points into this frame's pixels."""
        import gpu
        self.cache.cold_count.clear(format='UINT', value=(0,))
        # +inf bits: above every finite distance, so atomicMin keeps the nearest.
        self.cache.reproj.clear(format='UINT', value=(0x7F800000,))
        scatter = gpu_resources.reproject_shader()
        scatter.bind()
        scatter.uniform_block('P', self._ubo)
        gpu_textures.bind_sampler(scatter, 'cache_in', self.cache.images[0])
        scatter.image('reproj', self.cache.reproj)
        gpu.compute.dispatch(scatter, *groups)

    def _trace_rounds(self, settings, grid, shaders, budgets, groups, light, surface, frame=None, mode=None):
        """The frame in rounds (pipeline/rounds.py): each round's budget of DE
        steps, then a last round that runs the rays still going to the end.
        shaders: the first round's and the later rounds' variants; frame,
        mode: a moving REPROJECT cache's, whose rounds replace its cold pass."""
        import gpu
        if self.rounds is None:
            self.rounds = rounds_mod.RoundLists()
        lists = self.rounds
        lists.ensure(*self._size)
        # Once a frame; then each round zeroes the count the round after it fills.
        lists.counts.clear(format='UINT', value=(0,))
        # Max Steps + 1 more steps end every ray (ft_march's loop index).
        for r, budget in enumerate(tuple(budgets) + (settings.max_steps + 1,)):
            shader = shaders[1 if r else 0]
            self._bind_compute(shader, grid, frame, mode, light, surface, rounds=True)
            shader.image('round_out', lists.lists[r % 2])
            shader.image('round_counts', lists.counts)
            if r:
                shader.image('round_in', lists.lists[1 - r % 2])
            shader.uniform_int('round_budget', budget)
            shader.uniform_int('round_index', r)
            gpu.compute.dispatch(shader, *groups)

    def _draw_fragment(self, shader, fb, w, h, grid, surface):
        """The fragment stage's trace: one full-screen pass into fb."""
        import gpu
        with fb.bind():
            gpu.state.viewport_set(0, 0, w, h)
            gpu.state.blend_set('NONE')
            gpu.state.depth_test_set('NONE')
            shader.bind()
            self._bind_textures(shader, grid, surface)
            shader.uniform_block('P', self._ubo)
            gpu_resources.fullscreen_batch(shader).draw(shader)

    def _bind_textures(self, shader, grid, surface):
        """The trace's textures: the baked grid's, the World's images (an
        environment variant: self._environment, the bake, set from the plan)."""
        if self._environment is not None:
            gpu_resources.bind_environment(shader, self._environment)
        if grid is not None:
            for name, texture in grid.textures(surface).items():
                gpu_textures.bind_sampler(shader, name, texture)

    def _bind_compute(self, shader, grid, frame, mode, light=False, surface=False, rounds=False):
        shader.bind()
        self._bind_textures(shader, grid, surface)
        shader.uniform_block('P', self._ubo)
        for name, tex in zip(('out_colour', 'out_geom', 'out_info'), self._textures):
            shader.image(name, tex)
        if light:
            shader.image('out_light', self._light)
        if frame is not None:
            gpu_textures.bind_sampler(shader, 'cache_in', self.cache.images[0])
            shader.image('cache_out', self.cache.images[1])
            if mode == 'REPROJECT':
                shader.image('reproj', self.cache.reproj)
                if not rounds:  # the rounds' lists take the cold pass's place
                    shader.image('cold_list', self.cache.cold_list)
                    shader.image('cold_count', self.cache.cold_count)

    def _sums_on_gpu(self, w, h):
        """(mean DE evaluations, metrics.status_counts) of the info pass
        from its 16x16 tiles' sums on the GPU (shaders/reduce_comp.glsl)."""
        import gpu
        tw, th = (w + 15) // 16, (h + 15) // 16
        if self._sums is None or (self._sums.width, self._sums.height) != (tw, th):
            self._sums = gpu_textures.new((tw, th), 'RGBA32F')
        sh = gpu_resources.reduce_shader()
        sh.bind()
        gpu_textures.bind_sampler(sh, 'info_pass', self._textures[PASS_SLOTS['info']])
        sh.image('out_sums', self._sums)
        gpu.compute.dispatch(sh, (tw + 7) // 8, (th + 7) // 8, 1)
        fb = gpu.types.GPUFrameBuffer(color_slots=(self._sums,))
        sums = read_texture(fb, 0, tw, th, self.clock).reshape(-1, 4).sum(axis=0, dtype=np.float64)
        return float(sums[0] / (w * h)), (w * h, int(sums[1]), int(sums[2]))

    def read_pass(self, name):
        """(H, W, 4) float32 array of one pass image of the last trace
        (PASS_SLOTS, or 'light' after a light_pass trace); row 0 is the
        bottom row. Call in the same GPU context as trace()."""
        w, h = self._size
        return read_texture(self._fb, LIGHT_SLOT if name == 'light' else PASS_SLOTS[name], w, h, self.clock)

    # -- render samples after the first (engine/final.py) -----------------------
    def prepare_samples(self, desc, view, need_normals=False, light_pass=False, grid=None):
        """A SampleChain for samples of `view` (desc without a temporal
        cache: samples.uncached): what trace() would set up for each, once.
        grid: the baked grid to trace with (sdf_grid(desc)[0] if omitted)."""
        import gpu
        settings = _settings_of(desc)
        if frame_plan.cache_mode(settings) is not None:
            raise ValueError("render samples are traced without the temporal cache")
        self.check_size(view.width, view.height)
        self._free_cache()
        if grid is None:
            grid, _note = sdf_grid(desc)
        grid = grid or None  # False: without the grid
        w, h = view.width, view.height
        plan = frame_plan.plan(settings, view, None, grid is not None, options.current, 1,
                               rounds_fit=rounds_mod.fit(w, h) if settings.compact_rays else True,
                               light_pass=light_pass, environment=desc.lights.environment is not None)
        block = params_mod.Block(settings, view, need_normals=need_normals, sdf=grid, lights=desc.lights)
        self._ensure(w, h, light_pass)
        if not plan.budgets:
            self._free_rounds()
        shaders = [gpu_resources.trace_shader(key) for key in plan.shaders]
        fb = self._fb = gpu.types.GPUFrameBuffer(
            color_slots=self._textures + ((self._light,) if light_pass else ()))
        return SampleChain(desc, plan, shaders, grid, block, fb, light_pass, need_normals)

    def trace_sample(self, chain, view):
        """Dispatch one sample of the chain's frame, seen as `view` (the
        chain's view jittered: samples.sample_view), into this core's pass
        images. No fence, no read: the caller folds the colour (and light)
        image into its running mean on the GPU and reads that once."""
        import gpu
        if chain.grid is not None and eye_inside(chain.desc.settings, view):
            # As trace(): a sample whose eye (on the lens) is inside the set is traced with the DE.
            if chain.inside is None:
                chain.inside = self.prepare_samples(chain.desc, view, chain.need_normals, chain.light_pass,
                                                    grid=False)
            chain = chain.inside
        self._upload(chain.block.for_view(view))
        grid = chain.grid
        surface = chain.plan.shaders[0].sdf_surface
        self._environment = chain.desc.lights.environment if chain.plan.shaders[0].environment else None
        w, h = view.width, view.height
        groups = ((w + 7) // 8, (h + 7) // 8, 1)
        plan = chain.plan
        clock = self.clock
        if plan.budgets:
            t0 = time.perf_counter()
            self._trace_rounds(chain.desc.settings, grid, chain.shaders, plan.budgets, groups, chain.light_pass, surface)
            if clock is not None:
                clock.add('gpu', time.perf_counter() - t0)
        elif plan.backend == 'COMPUTE':
            for shader in chain.shaders:
                self._bind_compute(shader, grid, None, None, chain.light_pass, surface)
                t0 = time.perf_counter()
                gpu.compute.dispatch(shader, *groups)
                if clock is not None:
                    clock.add('gpu', time.perf_counter() - t0)
        else:
            t0 = time.perf_counter()
            self._draw_fragment(chain.shaders[0], chain.fb, w, h, grid, surface)
            if clock is not None:
                clock.add('gpu', time.perf_counter() - t0)

    def read_passes(self):
        return {name: (self._info if name == 'info' else self.read_pass(name)) for name in PASS_SLOTS}
