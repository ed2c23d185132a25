"""Baking a sparse SDF: which region to model, and the brick-by-brick bake.

The region is an axis-aligned box on a voxel grid of 8^3 bricks (OpenVDB's
leaf size). A brick is active (stored) only if the surface may lie within
the narrow band of one of its voxels; every brick, active or not, gets a
lower bound of the distance from any of its points to the surface (the
coarse grid), which the tracer steps by through empty space.

The stored values are DE values at voxel centres, clamped to the narrow
band (a level set's background). The sampler takes the nearest centre's
value minus lipschitz x the distance to that centre; lipschitz is measured
during the bake (largest DE change between neighbouring voxels per unit
length, with a safety factor), so a sample never exceeds the DE there."""

import math

import numpy as np

from . import distance, refine
from .region import BRICK, HALF_DIAGONAL, LIPSCHITZ_SAFETY, Region, give_back_freed_memory, run, scaled  # noqa: F401 (the bake's API)


class BakeResult:
    def __init__(self, region, band, bricks, coarse, lipschitz, seconds=0.0, backend="CPU", surface=None,
                 reach=1.5, distance=None):
        self.region = region
        self.band = band                  # narrow-band half width, in voxels
        self.band_asked = band            # the least band asked (bake_steps widens it where the DE is steep)
        self.bricks = bricks              # {(bx, by, bz): (8, 8, 8) float32 [z][y][x]}
        self.coarse = coarse              # (bz, by, bx) float32 lower bounds
        self.lipschitz = lipschitz
        self.seconds = seconds
        self.backend = backend
        # {brick key: (8, 8, 8) bool}: the voxels that may hold surface by
        # the bake's sub-voxel test (sdf/refine.py); None: not made (a file
        # from before it), the centre values decide.
        self.surface = surface
        # {brick key: (8, 8, 8) uint8 codes}: the distance grid the tracer
        # steps by (sdf/distance.py), with `coarse` raised by it; None: not
        # stored (a file from before it), computed on load.
        self.distance = distance
        # Bricks whose centre's DE exceeded reach x the brick half diagonal
        # + the band were not filled (1.5 in files from before it was kept).
        self.reach = reach
        # {brick key: (8, 8, 8) float32}: the DE itself at the voxel centres,
        # clamped to the band, where `bricks` holds -band wherever the orbit
        # never escaped (the Mandelbulb's stays bounded well outside the
        # DE's surface at few iterations): the grid as the surface
        # interpolates these. None: a file from before them.
        self.de_values = None
        # {brick key: lipschitz} near each stored brick (local_lipschitz),
        # for the sub-voxel test; None: the bake's (a loaded file).
        self.brick_lipschitz = None
        # The bakes of region.coarser's levels (Finer Near the Camera), each
        # with its own region; empty for one level.
        self.coarser = []

    @property
    def background(self):
        return self.band * self.region.voxel

    def release(self):
        """Drop the per-brick arrays (once written: the scalars and the
        region stay for a report)."""
        self.bricks, self.surface, self.distance, self.de_values, self.brick_lipschitz = {}, None, None, None, None
        self.coarse = np.zeros((0, 0, 0), dtype=np.float32)
        for level in self.coarser:
            level.release()

    @property
    def levels(self):
        """This level and the coarser ones, finest first."""
        return [self] + list(self.coarser)


# Shares of a bake's progress bar: the bricks, the sub-voxel test (about ten
# times as many points) and the distance transform.
_FILL_SHARE = 0.2
_REFINE_SHARE = 0.5
# Passes of the brick fill at most (each widening the reach to the lipschitz
# measured; two suffice at levels 8 and 9).
_FILL_PASSES = 4
# Brick centres evaluated at once in the coarse pass.
_CENTRES_PART = 16384


class _Pages:
    """(8, 8, 8) float32 bricks handed out from pages of PAGE bricks: one
    allocation a page, not a small one a brick (each small array its own
    malloc)."""
    PAGE = 4096

    def __init__(self):
        self._page, self._used = None, self.PAGE

    def put(self, values):
        """A slot of a page holding `values`, as a (8, 8, 8) array (a view of the page)."""
        if self._used == self.PAGE:
            self._page, self._used = np.empty((self.PAGE, BRICK, BRICK, BRICK), dtype=np.float32), 0
        slot = self._page[self._used]
        slot[...] = values
        self._used += 1
        return slot


# The widest band a bake widens to (Narrow Band's own maximum, in voxels).
MAX_BAND = 16.0
# Headroom over the band the steepness measured so far needs, when the bake
# widens it: the steepness measured goes on rising a little as the fill
# goes on, and each widening starts the fill again.
_BAND_HEADROOM = 1.2


class _Steeper(Exception):
    """The fill measured a DE too steep for its band: start again wider."""

    def __init__(self, lipschitz, reach):
        super().__init__()
        self.lipschitz, self.reach = lipschitz, reach


def bake_steps(de_bounded, region, band=2.0, chunk=256, backend="CPU", evaluate_points=None, widen=True):
    """Bake brick by brick, then test the shell's voxels finer
    (sdf/refine.py); a generator yielding the fraction done and returning
    the BakeResult (StopIteration.value). de_bounded (float64 CPU) selects
    the bricks from their centres; evaluate_points(points (n, 3)) -> (DE,
    inside) fills them and samples the shell (default: the same CPU DE; the
    GPU bake passes pipeline/gpu_bake.py's compute evaluator).

    band is the least band: with widen, where the fill measures a DE too
    steep for it (a fine level measures a steeper DE: the pillars' 7.3 at
    voxels of 0.3, where a band of 3 left the tracer no brick it could
    cross), the fill starts again with a band wide enough, up to MAX_BAND
    (result.band is the band baked, result.band_asked the one asked)."""
    import time
    t0 = time.perf_counter()
    evaluate_points = evaluate_points or de_bounded
    coarse_pass = _CoarsePass(de_bounded, region)
    asked, reach, shown = band, 1.5, 0.0
    yield 0.0
    while True:
        try:
            fill = _fill_steps(evaluate_points, region, coarse_pass, band, reach, chunk,
                               refine.band_needed if widen and band < MAX_BAND else None)
            # The bar never goes back when the fill starts again.
            while True:
                try:
                    shown = max(shown, next(fill))
                except StopIteration as done:
                    bricks, de_values, slopes, lipschitz, reach, unseen = done.value
                    break
                yield shown
            break
        except _Steeper as steeper:
            band = min(MAX_BAND, math.ceil(2.0 * _BAND_HEADROOM * refine.band_needed(steeper.lipschitz, band)) / 2.0)
            reach = steeper.reach
    result = _finish_bake(region, band, bricks, de_values, slopes, lipschitz, reach, unseen, coarse_pass, backend)
    result.band_asked = asked
    result.surface = yield from scaled(refine.refine_steps(result, evaluate_points),
                                        _FILL_SHARE, _REFINE_SHARE)
    result.distance, result.coarse = yield from scaled(distance.distance_steps(result),
                                                        _FILL_SHARE + _REFINE_SHARE,
                                                        1.0 - _FILL_SHARE - _REFINE_SHARE)
    result.seconds = time.perf_counter() - t0
    return result


class _CoarsePass:
    """The DE at every brick centre of the region (which bricks to fill),
    and which bricks its cameras see: the same for any band."""

    def __init__(self, de_bounded, region):
        bx, by, bz = region.bricks
        h = region.voxel
        self.brick_half_diag = HALF_DIAGONAL * BRICK * h
        self.idx = np.stack(np.meshgrid(np.arange(bx), np.arange(by), np.arange(bz), indexing="ij"),
                            -1).reshape(-1, 3)
        centres = region.lo + (self.idx + 0.5) * BRICK * h
        # In parts: the DE's and the frusta test's temporaries are hundreds of
        # bytes a point, and most bricks of a large region are empty (at level
        # 7, a region twice as large took 26 % more memory when evaluated at once).
        n = len(self.idx)
        self.d = np.empty(n)
        self.inside = np.empty(n, dtype=bool)
        self.seen = np.ones(n, dtype=bool)
        for start in range(0, n, _CENTRES_PART):
            part = slice(start, start + _CENTRES_PART)
            d, inside = de_bounded(centres[part])
            self.d[part], self.inside[part] = d, inside
            if region.seen is not None:
                # One brick of margin: an empty brick just inside a frustum then
                # keeps its gap (unseen bricks count as "surface may be here").
                self.seen[part] = region.seen(centres[part], self.brick_half_diag + BRICK * h)


def _fill_steps(evaluate_points, region, coarse_pass, band, reach, chunk, needed):
    """Fill the bricks near the surface with DE values clamped to the band;
    a generator yielding the fraction done and returning (bricks, de_values,
    slopes, lipschitz, reach, unseen). needed(lipschitz, band): the band the
    steepness measured needs; where it exceeds `band`, raises _Steeper.

    A brick is filled when its centre's DE is within `reach` x its half
    diagonal + the band: one further out holds no DE under the band as long
    as lipschitz <= reach. The DE steepens on finer lattices (level 8
    measures 1.6, level 9 2.4), so when the fill measures more than `reach`,
    the bricks within the new reach are filled too, until it holds."""
    h = region.voxel
    idx, d_c, seen = coarse_pass.idx, coarse_pass.d, coarse_pass.seen
    brick_half_diag = coarse_pass.brick_half_diag
    filled = np.zeros(len(idx), dtype=bool)
    background32 = np.float32(band * h)
    bricks = {}
    de_values = {}
    level_pages, value_pages = _Pages(), _Pages()
    slopes = {}
    lipschitz = 1.0
    for _ in range(_FILL_PASSES):
        near = np.abs(d_c) <= reach * brick_half_diag + band * h
        unseen = near & ~seen
        todo = near & seen & ~filled
        active = idx[todo]
        before = int(filled.sum())
        total = max(len(active) + before, 1)
        for start in range(0, len(active), chunk):
            part = active[start:start + chunk]
            d, inside = evaluate_points(region.voxel_centres(part))
            raw = np.clip(np.nan_to_num(np.asarray(d, dtype=np.float64)), -band * h, band * h)
            raw = raw.astype(np.float32).reshape(len(part), BRICK, BRICK, BRICK)
            d = np.where(inside, -band * h, d)
            vals = d.reshape(len(part), BRICK, BRICK, BRICK)  # [brick][z][y][x]
            outside = ~np.asarray(inside, dtype=bool).reshape(vals.shape)
            # Largest DE change between outside neighbours, per unit length:
            # per brick, and over the bake.
            slope = np.zeros(len(part))
            for axis in (1, 2, 3):
                both = np.logical_and(np.take(outside, range(1, BRICK), axis),
                                      np.take(outside, range(BRICK - 1), axis))
                step = np.where(both, np.abs(np.diff(vals, axis=axis)), 0.0)
                slope = np.maximum(slope, step.reshape(len(part), -1).max(axis=1) / h)
            lipschitz = max(lipschitz, float(slope.max()))
            if needed is not None and needed(lipschitz * LIPSCHITZ_SAFETY, band) >= band:
                # Before the rest of the fill: what is filled so far is filled again.
                raise _Steeper(lipschitz * LIPSCHITZ_SAFETY, reach)
            for b, v, s, r in zip(part, vals, slope, raw):
                key = tuple(int(x) for x in b)
                slopes[key] = float(s)
                v = np.clip(v, -band * h, band * h).astype(np.float32)
                # Bricks whose narrow band is empty are not stored: dropped
                # here, not after the fill (at level 9 more than half the
                # bricks filled). Against the band as stored, in float32:
                # against the float64 band a brick all inside the set (all
                # -band) passed or failed by how band x voxel rounded (one
                # region stored 1048 bricks, one 0.004 % coarser 495).
                if np.abs(v).min() < background32:
                    # Copies into pages of kept bricks alone, not views of the
                    # chunk (a view would keep the whole chunk's array alive
                    # for one brick kept of it).
                    bricks[key] = level_pages.put(v)
                    de_values[key] = value_pages.put(r)
            give_back_freed_memory()
            yield _FILL_SHARE * min(1.0, (before + start + len(part)) / total)
        filled |= todo
        if lipschitz * LIPSCHITZ_SAFETY <= reach:
            break
        reach = lipschitz * LIPSCHITZ_SAFETY
    return bricks, de_values, slopes, lipschitz * LIPSCHITZ_SAFETY, reach, unseen


def _finish_bake(region, band, bricks, de_values, slopes, lipschitz, reach, unseen, coarse_pass, backend):
    """The BakeResult of a fill: its coarse lower bounds (the distance from
    any point of a brick to the surface) and each brick's lipschitz."""
    bx, by, bz = region.bricks
    h = region.voxel
    brick_half_diag = coarse_pass.brick_half_diag
    coarse = np.maximum(coarse_pass.d - lipschitz * brick_half_diag, 0.0).reshape(bx, by, bz)
    if lipschitz * HALF_DIAGONAL < band and lipschitz <= reach:
        # A surface point lies within half a diagonal of a voxel centre, whose
        # DE is then below lipschitz x half diagonal < band: only stored
        # bricks can hold surface, so an outside brick is at least as far from
        # it as from the nearest stored brick, and it is empty: the tracer
        # may cross it to its far side (a bound > 0 says so; 0 means "ask the
        # DE"). Unseen bricks near the surface were not baked: they may hold it.
        may_hold = unseen.reshape(bx, by, bz).copy()
        for key in bricks:
            may_hold[key] = True
        gap = brick_gap(may_hold) * BRICK * h
        empty = ~(coarse_pass.inside | unseen).reshape(bx, by, bz)
        coarse = np.where(empty, np.maximum(coarse, np.maximum(gap, 1e-3 * h)), coarse)
    coarse = coarse.transpose(2, 1, 0).astype(np.float32)  # [z][y][x]
    result = BakeResult(region, band, bricks, coarse, lipschitz, 0.0, backend, reach=reach)
    result.de_values = de_values
    result.brick_lipschitz = local_lipschitz(bricks, slopes, h, band)
    return result


def local_lipschitz(bricks, slopes, h, band):
    """{brick key: lipschitz} for the stored bricks: the largest change per
    unit length between outside neighbours measured in the brick, across its
    faces and in the 26 bricks around it, at least 1, x the safety factor.
    The DE is steep in few places (at level 9 the Mandelbulb's measures 2.4
    over the bake, against a median of 1.35 over its bricks; 11 % of them
    measure 2 or more): the bake's one value would thicken the shell of
    voxels that may hold surface everywhere by what a few bricks need.
    slopes: {brick key: slope inside it} of every brick filled; bricks: the
    stored values (inside the set: -band x h)."""
    slopes = dict(slopes)
    floor = -band * h
    faces = ((0, lambda v: v[:, :, -1], lambda v: v[:, :, 0]), (1, lambda v: v[:, -1, :], lambda v: v[:, 0, :]),
             (2, lambda v: v[-1], lambda v: v[0]))
    for key, a in bricks.items():
        for axis, last, first in faces:
            other = list(key)
            other[axis] += 1
            b = bricks.get(tuple(other))
            if b is None:
                continue
            va, vb = last(a), first(b)
            both = (va > floor) & (vb > floor)
            if both.any():
                s = float(np.abs(va - vb)[both].max()) / h
                slopes[key] = max(slopes.get(key, 0.0), s)
                slopes[tuple(other)] = max(slopes.get(tuple(other), 0.0), s)
    out = {}
    for (x, y, z) in bricks:
        s = 1.0
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    s = max(s, slopes.get((x + dx, y + dy, z + dz), 0.0))
        out[(x, y, z)] = s * LIPSCHITZ_SAFETY
    return out


def brick_gap(mask, reach=4):
    """(bx, by, bz) distances, in bricks, from each brick to the nearest
    brick where `mask` is set (box to box: 0 for neighbours), capped at
    reach - 1."""
    gap = np.full(mask.shape, float(reach - 1))
    pad = np.pad(mask, reach)
    n = np.array(mask.shape)
    for dx in range(-reach, reach + 1):
        for dy in range(-reach, reach + 1):
            for dz in range(-reach, reach + 1):
                dist = math.sqrt(max(abs(dx) - 1, 0) ** 2 + max(abs(dy) - 1, 0) ** 2 + max(abs(dz) - 1, 0) ** 2)
                if dist >= reach - 1:
                    continue
                o = np.array((dx, dy, dz)) + reach
                shifted = pad[o[0]:o[0] + n[0], o[1]:o[1] + n[1], o[2]:o[2] + n[2]]
                gap[shifted] = np.minimum(gap[shifted], dist)
    return gap


def bake(de_bounded, region, band=2.0, **kwargs):
    """bake_levels_steps run to the end."""
    return run(bake_levels_steps(de_bounded, region, band, **kwargs))


def bake_levels_steps(de_bounded, region, band=2.0, **kwargs):
    """bake_steps for the region and each of its coarser levels (their share
    of the progress bar by their bricks), the finest's BakeResult holding
    the others in `coarser`."""
    levels = region.levels
    weights = np.array([float(np.prod(r.bricks)) for r in levels])
    starts = np.concatenate([[0.0], np.cumsum(weights / weights.sum())])
    results = []
    for k, r in enumerate(levels):
        results.append((yield from scaled(bake_steps(de_bounded, r, band, **kwargs), starts[k],
                                          starts[k + 1] - starts[k])))
    results[0].coarser = results[1:]
    results[0].seconds = sum(r.seconds for r in results)
    return results[0]


def dense_bytes(region):
    """What the same resolution costs as a dense float32 grid."""
    return int(np.prod(region.dims)) * 4


def dense_bytes_of(result):
    """What the bake's finest voxel costs as a dense float32 grid over the
    box of all its levels (the coarsest's)."""
    box = result.levels[-1].region
    return int(np.prod(np.ceil((box.hi - box.lo) / result.region.voxel - 1e-9))) * 4
