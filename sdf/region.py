"""The grid a bake lives on (a box of 8^3 bricks), the constants the bake,
its refinement and its distances share, and the progress helpers: the base
of sdf/, importing nothing of it."""

import math

import numpy as np

BRICK = 8
# A unit cube's half diagonal: how far any point of a cell is from its centre, in cell sides.
HALF_DIAGONAL = 0.5 * math.sqrt(3.0)
LIPSCHITZ_SAFETY = 1.25


class Region:
    """Box [lo, lo + dims * voxel] with dims a multiple of BRICK."""

    def __init__(self, lo, voxel, dims, contains_fractal, seen=None):
        self.lo = np.asarray(lo, dtype=np.float64)
        self.voxel = float(voxel)
        self.dims = tuple(int(d) for d in dims)
        if self.voxel <= 0 or any(d <= 0 or d % BRICK for d in self.dims):
            raise ValueError("bad SDF region: voxel %r dims %r" % (voxel, dims))
        self.contains_fractal = bool(contains_fractal)
        # seen(centres, radius) -> mask of the bricks a camera can see (None:
        # all). The others are not baked; they stay "surface may be here".
        self.seen = seen
        # How the resolution was chosen, for the bake's report (None: as set).
        self.note = None
        # Finer Near the Camera (sdf/scene_region.py octree_plan): this level
        # holds what the camera path sees within reach_t of it (the tracer
        # reads it for rays up to that distance from the eye), the coarser
        # levels follow in `coarser`. One level: reach_t inf, coarser empty.
        self.reach_t = math.inf
        self.coarser = []

    @property
    def levels(self):
        """This level and the coarser ones, finest first."""
        return [self] + list(self.coarser)

    @classmethod
    def from_box(cls, lo, hi, levels=None, voxel=None, contains_fractal=False, seen=None):
        """A box resolved by octree levels (2^levels voxels on its longest
        side, as the seed's 8 = 256^3) or by a voxel size."""
        lo = np.asarray(lo, dtype=np.float64)
        hi = np.asarray(hi, dtype=np.float64)
        size = hi - lo
        if not np.all(size > 0):
            raise ValueError("the SDF region is empty (size %s)" % size)
        if voxel is None:
            if levels is None:
                raise ValueError("give levels or a voxel size")
            voxel = float(size.max()) / (2 ** int(levels))
        dims = [int(math.ceil(s / voxel / BRICK)) * BRICK for s in size]
        return cls(lo, voxel, dims, contains_fractal, seen)

    @property
    def bricks(self):
        return tuple(d // BRICK for d in self.dims)

    @property
    def hi(self):
        return self.lo + np.asarray(self.dims) * self.voxel

    def voxel_centres(self, bricks):
        """(n x 8^3, 3) world positions of the voxel centres of bricks (n,
        3), brick after brick, x fastest within each (one array operation
        for a chunk: a call a brick took a tenth of a level-8 bake)."""
        b = np.asarray(bricks).reshape(-1, 1, 3)
        k = np.arange(BRICK) + 0.5
        z, y, x = np.meshgrid(k, k, k, indexing="ij")
        local = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
        return (self.lo + (b * BRICK + local[None]) * self.voxel).reshape(-1, 3)


def _libc_trim():
    """glibc's malloc_trim, or None (another C library, another system)."""
    import ctypes
    import ctypes.util
    import sys
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6").malloc_trim
    except (OSError, AttributeError):
        return None


_TRIM = _libc_trim()


def give_back_freed_memory():
    """Return memory freed since to the system. A bake frees a chunk's
    temporaries (megabytes) between the small arrays it keeps; glibc then
    keeps the freed pages for later (its mmap threshold rises as large
    blocks are freed, so later ones come from the fragmented heap), and the
    process's resident size grows with the bake."""
    if _TRIM is not None:
        _TRIM(0)


def scaled(steps, start, share):
    """Yield a stage's fractions done as fractions of the whole bake (start
    to start + share); return the stage's result."""
    while True:
        try:
            fraction = next(steps)
        except StopIteration as done:
            return done.value
        yield start + share * fraction


def run(steps):
    """A generator of progress run to the end: its result."""
    while True:
        try:
            next(steps)
        except StopIteration as done:
            return done.value
