"""The distance the tracer steps by in the baked grid: a Euclidean distance
transform of the voxels that may hold surface, made from the level set when
a bake is loaded.

Why not the level set's own values: they are DE values, and the DE
underestimates the distance to the surface (2-2.5x near the Mandelbulb's),
so a step by a value at most the DE is never longer than the DE's own step
and the grid can only trade DE evaluations one for one for texture fetches.
The distance to the nearest voxel that may hold surface is a lower bound of
the true distance, and is as long as the geometry allows.

Which voxels may hold surface (sdf/refine.py): of a stored brick, those the
bake's sub-voxel test kept, or, in a file from before it, those whose centre
value v has v - lipschitz x half diagonal under HIT_VOXELS voxels (plus the
file's rounding); elsewhere every voxel of a brick not stored and not known
empty (unbaked, inside the set). The rest hold no point with a DE under
HIT_VOXELS: no surface, and no hit for any epsilon up to it.
Outside the box nothing is known when it does not hold the whole fractal
(a camera region): there the tracer cuts each step at the box's face, so
the segment stepped lies inside it, where only these voxels hold surface.

The bound at a point p: for q the voxel centre nearest p, the distance from
q to the nearest such voxel's box, less |p - q| (a distance is 1-lipschitz,
whatever the DE is). Stored in 8 bits, CODES_PER_VOXEL codes a voxel,
rounded down, capped at CAP_VOXELS (steps further come from the brick index
or the DE)."""

import math

import numpy as np

from . import refine
from .region import BRICK, HALF_DIAGONAL, run
from .refine import HIT_VOXELS

CODES_PER_VOXEL = 16
CAP_VOXELS = 255 / CODES_PER_VOXEL
# Search window of the transform: a box any nearer than the cap lies
# within it along every axis.
WINDOW = int(math.ceil(CAP_VOXELS + 0.5))


def _margin(result):
    # A stored value is the DE rounded to a half float (sdf/vdb_io.py), at
    # most band x 2^-11 from it.
    return result.background / 2048.0


def gaps_hold(result):
    """Whether the bricks not stored with a bound > 0 (sdf/bake.py) are known
    to hold no DE under HIT_VOXELS: bricks the bake left empty, whose voxels
    all had values of at least the band (so a DE >= band - lipschitz x half
    diagonal), and bricks too far to fill, whose centre's DE exceeded reach
    brick half diagonals + the band."""
    return (result.band > narrowest_band(result) and
            (result.reach - result.lipschitz) * HALF_DIAGONAL * BRICK + result.band > HIT_VOXELS)


def narrowest_band(result):
    """The band, in voxels, under which gaps_hold fails for this bake's
    lipschitz: a centre value at the band must rule the voxel out."""
    return refine.centre_threshold(result.lipschitz) + _margin(result) / result.region.voxel


def may_hold_surface(result, padding):
    """(Z, Y, X) bools over the whole region, `padding` voxels added on each
    side: where the surface may be. distance_steps builds it a slab at a
    time; this is the whole of it (tests/test_sdf.py compares the two)."""
    r = result.region
    dx, dy, dz = r.dims
    shape = (dz + 2 * padding, dy + 2 * padding, dx + 2 * padding)
    occ = np.zeros(shape, dtype=bool)
    inner = occ[padding:padding + dz, padding:padding + dy, padding:padding + dx]
    empty = (result.coarse > 0.0) if gaps_hold(result) else np.zeros(result.coarse.shape, dtype=bool)
    unknown = np.repeat(np.repeat(np.repeat(~empty, BRICK, 0), BRICK, 1), BRICK, 2)
    inner[...] = unknown
    for (bx, by, bz), values in result.bricks.items():
        if result.surface is not None:
            holds = result.surface[(bx, by, bz)]
        else:
            holds = refine.centre_rule(values, result.lipschitz, r.voxel, _margin(result))
        inner[bz * BRICK:(bz + 1) * BRICK, by * BRICK:(by + 1) * BRICK, bx * BRICK:(bx + 1) * BRICK] = holds
    return occ


def _min_plus_pass(a, axis, window, big):
    """Along one axis: out[x] = min over |o| <= window of a[x + o] + w(o), with
    w(o) = (2 max(|o| - 0.5, 0))^2, a squared box distance in quarter voxels."""
    out = a.copy()
    n = a.shape[axis]
    for o in range(1, window + 1):
        w = (2 * o - 1) ** 2
        if o >= n:
            break
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis] = slice(0, n - o)
        hi[axis] = slice(o, n)
        lo, hi = tuple(lo), tuple(hi)
        np.minimum(out[lo], a[hi] + w, out=out[lo])
        np.minimum(out[hi], a[lo] + w, out=out[hi])
    return np.minimum(out, big, out=out)


def squared_box_distance_steps(occ, window=WINDOW):
    """A generator yielding the fraction done after each axis and returning the squared
    distance, in quarter voxels squared (int16), from every voxel centre to
    the nearest box of a True voxel: exact up to (window - 0.5)^2, capped at
    3 (2 window + 1)^2. Separable: the squared distance is a sum over the
    axes."""
    big = 3 * (2 * window + 1) ** 2
    # big + the largest weight < 2^15. Filled in place: np.where would make
    # an int64 array of the slab first (600 MB at level 10).
    sq = np.full(occ.shape, big, dtype=np.int16)
    sq[occ] = 0
    for i, axis in enumerate((2, 1, 0)):
        sq = _min_plus_pass(sq, axis, window, big)
        yield (i + 1) / 3
    return sq


def _voxels(sq, window):
    """Squared quarter-voxel distances to distances in voxels, capped at
    window - 0.5 (a window missing the nearest box finds a further one, so
    the cap is a lower bound)."""
    return np.minimum(np.sqrt(sq, dtype=np.float64) * 0.5, window - 0.5)


def box_distance(occ, window=WINDOW):
    """Distance, in voxels, from every voxel centre to the nearest box of a
    True voxel, exact up to window - 0.5 and capped there."""
    return _voxels(run(squared_box_distance_steps(occ, window)), window)


def encode(voxels):
    """Distances in voxels to 8-bit codes, rounded down (never above)."""
    return np.floor(np.minimum(voxels, CAP_VOXELS) * CODES_PER_VOXEL).astype(np.uint8)


# Brick layers (along z) transformed at a time: the transform's arrays
# span the region's x and y, this many bricks and a window on each side in
# z, never the whole region (a level-10 region's int16 distances alone
# would be 2 GB).
SLAB_BRICKS = 4


def _slab_occupancy(result, z0, z1, pad, unknown_bricks, stored_in):
    """may_hold_surface over voxel layers [z0, z1) of the region (which may
    reach past it: False there), with `pad` False voxels around x and y."""
    r = result.region
    dx, dy, _dz = r.dims
    occ = np.zeros((z1 - z0, dy + 2 * pad, dx + 2 * pad), dtype=bool)
    nz = result.coarse.shape[0]
    for bz in range(max(z0 // BRICK, 0), min(-(-z1 // BRICK), nz)):
        lo, hi = max(bz * BRICK, z0), min((bz + 1) * BRICK, z1)
        layer = np.repeat(np.repeat(unknown_bricks[bz], BRICK, 0), BRICK, 1)  # (dy, dx)
        occ[lo - z0:hi - z0, pad:pad + dy, pad:pad + dx] = layer[None]
        for (bx, by), holds in stored_in.get(bz, {}).items():
            occ[lo - z0:hi - z0, pad + by * BRICK:pad + (by + 1) * BRICK, pad + bx * BRICK:pad + (bx + 1) * BRICK] = \
                holds[lo - bz * BRICK:hi - bz * BRICK]
    return occ


def distance_steps(result):
    """A generator yielding the fraction done and returning ({brick key:
    (8, 8, 8) uint8 codes [z][y][x]}, (bz, by, bx) float32 bounds for the
    bricks not stored, in world units, 0 where the surface may be). Seconds
    at level 8, half a minute at level 9 (numpy): the bake does it once and
    stores it (sdf/vdb_io.py), a load only for files from before that. In
    slabs of SLAB_BRICKS brick layers, each with the window's layers on
    either side: the transform is separable and exact within its window, so
    each slab's own layers come out as the whole region's would."""
    r = result.region
    pad = WINDOW
    nz, ny, nx = result.coarse.shape
    empty = (result.coarse > 0.0) if gaps_hold(result) else np.zeros(result.coarse.shape, dtype=bool)
    unknown = ~empty
    stored_in = {}
    for (bx, by, bz), values in result.bricks.items():
        if result.surface is not None:
            holds = result.surface[(bx, by, bz)]
        else:
            holds = refine.centre_rule(values, result.lipschitz, r.voxel, _margin(result))
        unknown[bz, by, bx] = False
        stored_in.setdefault(bz, {})[(bx, by)] = holds
    bricks = {}
    per_brick = np.empty((nz, ny, nx))
    yield 0.05
    for first in range(0, nz, SLAB_BRICKS):
        last = min(first + SLAB_BRICKS, nz)
        z0, z1 = first * BRICK - pad, last * BRICK + pad
        occ = _slab_occupancy(result, z0, z1, pad, unknown, stored_in)
        sq = run(squared_box_distance_steps(occ))
        inner = sq[pad:pad + (last - first) * BRICK, pad:pad + ny * BRICK, pad:pad + nx * BRICK]
        for bz in range(first, last):
            for (bx, by) in stored_in.get(bz, {}):
                block = inner[(bz - first) * BRICK:(bz - first + 1) * BRICK, by * BRICK:(by + 1) * BRICK,
                              bx * BRICK:(bx + 1) * BRICK]
                bricks[(bx, by, bz)] = encode(_voxels(block, WINDOW))
        per_brick[first:last] = inner.reshape(last - first, BRICK, ny, BRICK, nx, BRICK).min(axis=(1, 3, 5))
        yield 0.05 + 0.95 * last / nz
    # A brick not stored: any of its points is within a voxel's half
    # diagonal of one of its centres.
    per_brick = np.minimum(_voxels(per_brick, WINDOW), CAP_VOXELS)
    bounds = np.maximum(per_brick - HALF_DIAGONAL, 0.0) * r.voxel
    bounds = np.where(result.coarse > 0.0, np.maximum(result.coarse, bounds), 0.0).astype(np.float32)
    return bricks, bounds


def distance_bricks(result):
    """distance_steps' result: as the bake stored it, else computed now."""
    if result.distance is not None:
        return result.distance, result.coarse
    return run(distance_steps(result))


def decoded_lower_bound(codes, offset_voxels, voxel):
    """What the sampler (shaders/sdf_lib.glsl) steps by: the code's distance
    less the distance to the centre, in world units."""
    return (codes.astype(np.float64) / CODES_PER_VOXEL - offset_voxels) * voxel
