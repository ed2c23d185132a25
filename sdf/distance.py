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
from .region import BRICK, HALF_DIAGONAL, give_back_freed_memory, run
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
    return refine.band_needed(result.lipschitz, result.band)


def may_hold_surface(result, padding):
    """(Z, Y, X) bools over the whole region, `padding` voxels added on each
    side: where the surface may be. distance_steps builds it a tile at a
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
    # an int64 array of the tile first (600 MB for a slab across a level-10 region).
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


# Tiles transformed at a time, in bricks: SLAB_BRICKS layers along z by
# TILE_BRICKS x TILE_BRICKS across, each with the window's voxels on every
# side, never the whole region (a level-10 region's int16 distances alone
# would be 2 GB), nor a whole layer of it (at level 7 a box four times as
# wide as the Mandelbulb's, mostly empty, took a peak of 250 MB in slabs
# across x and y, 84 MB in tiles). A tile with no voxel that may hold
# surface within its window is skipped.
SLAB_BRICKS = 4
TILE_BRICKS = 32


def _paste(occ, lo, origin, block):
    """occ (whose voxel [0, 0, 0] is at lo) = block (at origin) where they overlap."""
    src, dst = [], []
    for a, o, n, m in zip(lo, origin, block.shape, occ.shape):
        v0, v1 = max(o, a), min(o + n, a + m)
        if v1 <= v0:
            return
        src.append(slice(v0 - o, v1 - o))
        dst.append(slice(v0 - a, v1 - a))
    occ[tuple(dst)] = block[tuple(src)]


def _tile_occupancy(lo, hi, unknown_bricks, stored_near):
    """may_hold_surface over the voxel box [lo, hi) ((z, y, x), which may
    reach past the region: False there); stored_near: the stored bricks'
    ((bz, by, bx), surface voxels) that may lie in it."""
    occ = np.zeros(tuple(b - a for a, b in zip(lo, hi)), dtype=bool)
    b_lo = [max(a // BRICK, 0) for a in lo]
    b_hi = [min(-(-b // BRICK), n) for b, n in zip(hi, unknown_bricks.shape)]
    block = unknown_bricks[b_lo[0]:b_hi[0], b_lo[1]:b_hi[1], b_lo[2]:b_hi[2]]
    if block.any():
        voxels = np.repeat(np.repeat(np.repeat(block, BRICK, 0), BRICK, 1), BRICK, 2)
        _paste(occ, lo, [b * BRICK for b in b_lo], voxels)
    for zyx, holds in stored_near:
        _paste(occ, lo, [b * BRICK for b in zyx], holds)
    return occ


def distance_steps(result):
    """A generator yielding the fraction done and returning ({brick key:
    (8, 8, 8) uint8 codes [z][y][x]}, (bz, by, bx) float32 bounds for the
    bricks not stored, in world units, 0 where the surface may be). Seconds
    at level 8, half a minute at level 9 (numpy): the bake does it once and
    stores it (sdf/vdb_io.py), a load only for files from before that. In
    tiles (SLAB_BRICKS, TILE_BRICKS), each with the window's voxels on every
    side: the transform is separable and exact within its window, so each
    tile's own voxels come out as the whole region's would."""
    r = result.region
    pad = WINDOW
    nz, ny, nx = result.coarse.shape
    empty = (result.coarse > 0.0) if gaps_hold(result) else np.zeros(result.coarse.shape, dtype=bool)
    unknown = ~empty
    stored = {}
    for key, values in result.bricks.items():
        if result.surface is not None:
            holds = result.surface[key]
        else:
            holds = refine.centre_rule(values, result.lipschitz, r.voxel, _margin(result))
        bx, by, bz = key
        unknown[bz, by, bx] = False
        stored[key] = holds
    # Each tile's stored bricks, and whether any brick its window reaches may hold surface.
    tile = np.array([SLAB_BRICKS, TILE_BRICKS, TILE_BRICKS])
    by_tile = {}
    for (bx, by, bz), holds in stored.items():
        by_tile.setdefault((bz // SLAB_BRICKS, by // TILE_BRICKS, bx // TILE_BRICKS), []).append(((bz, by, bx), holds))
    reach = -(-pad // BRICK)
    rz, ry, rx = (-(-reach // t) for t in tile)  # tiles a window reaches on each side
    occupied = unknown.copy()
    for bx, by, bz in stored:
        occupied[bz, by, bx] = True
    bricks = {}
    per_brick = np.full((nz, ny, nx), float(3 * (2 * pad + 1) ** 2))  # beyond the cap where nothing is near
    tiles = [(z, y, x) for z in range(0, nz, SLAB_BRICKS) for y in range(0, ny, TILE_BRICKS)
             for x in range(0, nx, TILE_BRICKS)]
    yield 0.05
    for n, first in enumerate(tiles):
        last = tuple(min(f + t, m) for f, t, m in zip(first, tile, (nz, ny, nx)))
        z, y, x = first
        if occupied[max(z - reach, 0):last[0] + reach, max(y - reach, 0):last[1] + reach,
                    max(x - reach, 0):last[2] + reach].any():
            key = tuple(f // t for f, t in zip(first, tile))
            near = [b for dz in range(-rz, rz + 1) for dy in range(-ry, ry + 1) for dx in range(-rx, rx + 1)
                    for b in by_tile.get((key[0] + dz, key[1] + dy, key[2] + dx), ())]
            lo = tuple(f * BRICK - pad for f in first)
            hi = tuple(l * BRICK + pad for l in last)
            sq = run(squared_box_distance_steps(_tile_occupancy(lo, hi, unknown, near)))
            size = tuple(l - f for f, l in zip(first, last))
            inner = sq[pad:pad + size[0] * BRICK, pad:pad + size[1] * BRICK, pad:pad + size[2] * BRICK]
            for (bz, by, bx), _holds in by_tile.get(key, ()):
                block = inner[(bz - z) * BRICK:(bz - z + 1) * BRICK, (by - y) * BRICK:(by - y + 1) * BRICK,
                              (bx - x) * BRICK:(bx - x + 1) * BRICK]
                bricks[(bx, by, bz)] = encode(_voxels(block, WINDOW))
            per_brick[z:last[0], y:last[1], x:last[2]] = inner.reshape(
                size[0], BRICK, size[1], BRICK, size[2], BRICK).min(axis=(1, 3, 5))
            del sq, inner
            give_back_freed_memory()
        yield 0.05 + 0.95 * (n + 1) / len(tiles)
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
