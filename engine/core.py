"""The one drawing core: traces a view into pass images on the GPU.

Both the viewport (view_draw) and final renders (render) call
`DrawCore.trace`; tests exercise it through real renders. A DrawCore owns
the images of one consumer (a viewport region or a render job) and
rebuilds them only when the size changes. Must be used inside a GPU
context (RenderEngine with bl_use_gpu_context)."""

import time

import numpy as np

from . import gpu_resources
from . import params as params_mod

PASS_SLOTS = {'colour': 0, 'geom': 1, 'info': 2}


class FrameStats:
    """What one traced frame cost."""

    def __init__(self, ms, mean_evaluations, width, height, backend):
        self.ms = ms
        self.mean_evaluations = mean_evaluations
        self.width = width
        self.height = height
        self.backend = backend

    def summary(self):
        return "%.1f ms | %.1f DE/px | %dx%d %s" % (
            self.ms, self.mean_evaluations, self.width, self.height, self.backend.lower())


class DrawCore:
    def __init__(self):
        self._size = None
        self._textures = None
        self._ubo = None
        self._fb = None
        self.last_stats = None

    # -- GPU objects owned by this consumer ------------------------------------
    def _ensure(self, width, height):
        import gpu
        if self._size != (width, height):
            self._textures = tuple(gpu.types.GPUTexture((width, height), format='RGBA32F') for _ in PASS_SLOTS)
            self._size = (width, height)

    def _upload(self, block):
        import gpu
        if self._ubo is None:
            self._ubo = gpu.types.GPUUniformBuf(block)
        else:
            self._ubo.update(block)

    def free(self):
        self._fb = None
        self._textures = None
        self._ubo = None
        self._size = None

    @property
    def colour_texture(self):
        return self._textures[0] if self._textures else None

    # -- tracing ---------------------------------------------------------------
    def trace(self, settings, view, need_normals=False, measure=True):
        """Trace `view` with `settings` into this core's pass images.

        Returns FrameStats: fenced wall time (dispatch, then a 1-pixel read
        that waits for the GPU) and mean DE evaluations per pixel."""
        import gpu
        block = params_mod.build(settings, view, need_normals=need_normals)
        w, h = view.width, view.height
        self._ensure(w, h)
        self._upload(block)
        backend = settings.backend
        shader = gpu_resources.trace_shader(settings.fractal, backend)
        # Frame buffers belong to one GL context: made per call (cheap), kept
        # for this call's reads.
        fb = self._fb = gpu.types.GPUFrameBuffer(color_slots=self._textures)
        t0 = time.perf_counter()
        if backend == 'COMPUTE':
            shader.bind()
            shader.uniform_block('P', self._ubo)
            for name, tex in zip(('out_colour', 'out_geom', 'out_info'), self._textures):
                shader.image(name, tex)
            gpu.compute.dispatch(shader, (w + 7) // 8, (h + 7) // 8, 1)
        else:
            with fb.bind():
                gpu.state.viewport_set(0, 0, w, h)
                gpu.state.blend_set('NONE')
                gpu.state.depth_test_set('NONE')
                shader.bind()
                shader.uniform_block('P', self._ubo)
                gpu_resources.fullscreen_batch(shader).draw(shader)
        # The fence: a one-pixel read blocks until the GPU has finished.
        with fb.bind():
            fb.read_color(0, 0, 1, 1, 4, 0, 'FLOAT')
        ms = (time.perf_counter() - t0) * 1000.0
        evaluations = self.read_pass('info')[..., 0]
        stats = FrameStats(ms, float(evaluations.mean()), w, h, backend)
        self.last_stats = stats
        return stats

    def read_pass(self, name):
        """(H, W, 4) float32 array of one pass image of the last trace; row 0
        is the bottom row. Call in the same GPU context as trace()."""
        import gpu
        w, h = self._size
        arr = np.empty((h, w, 4), dtype=np.float32)
        buf = gpu.types.Buffer('FLOAT', arr.size, arr.reshape(-1))
        with self._fb.bind():
            self._fb.read_color(0, 0, w, h, 4, PASS_SLOTS[name], 'FLOAT', data=buf)
        return arr

    def read_passes(self):
        return {name: self.read_pass(name) for name in PASS_SLOTS}
