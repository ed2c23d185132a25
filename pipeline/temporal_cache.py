"""Temporal cache: offscreen GPU buffers that let a frame start its rays
where earlier frames ended them.

One TemporalCache per drawing core (a viewport region or a render job),
allocated only while the cache is on, re-created on resize, freed when
switched off. The two RGBA32F images swap roles every frame (ping-pong: the
shader reads one and writes the other, no copy); REPROJECT adds an R32UI
image of scattered nearest distances."""

import numpy as np

from .. import fractals, gpu_textures

# Settings that change where rays stop: a change invalidates the cache (the
# next frame starts cold), as does any parameter of the current formula
# (fractals.surface_props: the fractal and its spec's parameters).
TRACE_SETTINGS = (
    "max_steps", "hit_epsilon", "epsilon_mode", "epsilon_pixels", "step_scale", "view_distance", "float32_guard",
    "secant_finish", "secant_reach", "refine_steps", "refine_pixels", "relaxation", "cache_mode", "cache_history",
)


def surface_key(settings):
    names = fractals.surface_props(settings) + list(TRACE_SETTINGS)
    return tuple(_hashable(getattr(settings, name)) for name in names)


def _hashable(v):
    return v if isinstance(v, (int, float, str, bool)) else tuple(v)


def same_view(a, b):
    return (a.ortho == b.ortho and a.frustum == b.frustum and a.clip_start == b.clip_start
            and a.clip_end == b.clip_end and all(np.array_equal(x, y) for x, y in (
                (a.eye, b.eye), (a.right, b.right), (a.up, b.up), (a.forward, b.forward))))


class CacheFrame:
    """What this frame's shaders need to know of the cache."""

    def __init__(self, mode, warm, prev_view, clearance, static=False):
        self.mode = mode
        self.warm = warm
        self.prev_view = prev_view
        # Float64 DE at this frame's eye: no surface is nearer to the camera.
        self.clearance = max(clearance, 0.0)
        # Same camera as last frame: every pixel's own end point is exact, so
        # no margin or dilation (a frame costs about one DE per pixel).
        self.static = static


class TemporalCache:
    def __init__(self):
        self.size = None
        self.mode = None
        self.images = None      # [read, write]
        self.reproj = None
        self.cold_list = None
        self.cold_count = None
        self.prev_view = None
        self.prev_key = None
        self.cold_frames = 0
        self.warm_frames = 0

    def _allocate(self, width, height, mode):
        self.images = [gpu_textures.new((width, height), 'RGBA32F') for _ in range(2)]
        self.reproj = self.cold_list = self.cold_count = None
        if mode == 'REPROJECT':
            self.reproj = gpu_textures.new((width, height), 'R32UI')
            # Pixels deferred to the packed second pass, and how many.
            self.cold_list = gpu_textures.new((width, height), 'RG32UI')
            self.cold_count = gpu_textures.new((1, 1), 'R32UI')
        self.size = (width, height)
        self.mode = mode
        self.prev_view = None

    def gpu_bytes(self):
        if self.size is None:
            return 0
        w, h = self.size
        ping_pong = 2 * 16 * w * h
        if self.reproj is None:
            return ping_pong
        return ping_pong + 4 * w * h + 8 * w * h + 4  # scatter, deferred list, its count

    def begin(self, settings, view, clearance):
        """Decide warm or cold for this frame; (re)allocate as needed."""
        mode = settings.cache_mode
        if self.size != (view.width, view.height) or self.mode != mode:
            self._allocate(view.width, view.height, mode)
        key = surface_key(settings)
        warm = self.prev_view is not None and key == self.prev_key
        if warm and view.ortho != self.prev_view.ortho:
            warm = False
        if not warm:
            # Cold: no history. SEED reads "-1 = nothing kept"; REPROJECT w = 0.
            self.images[0].clear(format='FLOAT', value=(-1.0, -1.0, -1.0, 0.0))
            self.cold_frames += 1
        else:
            self.warm_frames += 1
        static = warm and same_view(self.prev_view, view)
        frame = CacheFrame(mode, warm, self.prev_view or view, clearance, static)
        self.prev_view, self.prev_key = view, key
        return frame

    def end(self):
        """After the trace: this frame's output is the next frame's input."""
        self.images.reverse()

    def free(self):
        self.images = None
        self.reproj = self.cold_list = self.cold_count = None
        self.size = None
        self.prev_view = None
