"""Which voxels of a bake may hold surface: the voxel centres' values, then,
where they leave it open, a finer test at bake time.

The tracer's grid hands a ray over to the DE where it reaches a voxel that
may hold surface (sdf/distance.py), so the shell of such voxels sets how
far out the DE phase starts. From its centre's value v alone a voxel may
hold surface when v - lipschitz x its half diagonal is under HIT_VOXELS: at
level 8 on the Mandelbulb a centre DE under 1.6 voxels, about 4 voxels of
true distance (the DE underestimates 2-2.5x there).

The finer test halves the voxel twice, an octree's two levels more, and
keeps a cell only if its centre's DE less lipschitz x its half diagonal is
under HIT_VOXELS: a quarter of the slack at the last level. Lipschitz is the
one measured near the voxel's brick (sdf/bake.py local_lipschitz: the
largest change between neighbouring voxel centres in the brick, across its
faces and in the bricks around it, x the safety factor; the bake's own for
a loaded file) or, if steeper, the cell and its siblings' own (their largest
change per unit length x the same factor): the DE steepens on finer lattices
(over a whole bake level 9 measures 2.4 against level 8's 1.6), but in few
places. A voxel with a point inside the set, or a DE under HIT_VOXELS at a
point, holds surface at once.

HIT_VOXELS: any hit epsilon up to it finds no hit in a voxel said empty
(the seed's 1e-4 is a hundredth of a level-8 voxel, the Final preset's 0.25
pixel about a tenth at 720 rows)."""

import numpy as np

from .region import BRICK, HALF_DIAGONAL, LIPSCHITZ_SAFETY, give_back_freed_memory

HIT_VOXELS = 0.25
LEVELS = 2
# A cell's 8 children, x fastest: offsets from its centre in child sizes.
_CHILDREN = np.array([(x, y, z) for z in (-0.5, 0.5) for y in (-0.5, 0.5) for x in (-0.5, 0.5)])
# Neighbouring children (index pairs along x, y and z).
_PAIRS = np.array([(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7),
                   (0, 4), (1, 5), (2, 6), (3, 7)])


def centre_threshold(lipschitz):
    """The centre value, in voxels, under which a voxel may hold surface."""
    return lipschitz * HALF_DIAGONAL + HIT_VOXELS


def band_needed(lipschitz, band):
    """The narrowest band, in voxels, that rules out every voxel whose centre
    value lies at the band (so that the tracer may cross the bricks the bake
    left out, sdf/distance.py gaps_hold): the centre threshold, plus a
    value's half-float rounding in the file (band / 2048)."""
    return centre_threshold(lipschitz) + band / 2048.0


def centre_rule(values, lipschitz, voxel, margin=0.0):
    """Voxels whose centre value leaves open whether they hold surface (all
    that may, where no finer test was made). margin: the values' rounding."""
    return values <= centre_threshold(lipschitz) * voxel + margin


def _steep(d, inside, spacing):
    """Per cell, the largest DE change between outside neighbours among its
    children ((n, 8) values), per unit length."""
    a, b = d[:, _PAIRS[:, 0]], d[:, _PAIRS[:, 1]]
    both = ~(inside[:, _PAIRS[:, 0]] | inside[:, _PAIRS[:, 1]])
    return np.where(both, np.abs(a - b), 0.0).max(axis=1) / spacing


def refine_cells(centres, size, lipschitz, evaluate, levels=LEVELS):
    """For cells of side `size` at `centres` (n, 3): whether each may hold
    surface after `levels` halvings. lipschitz: one, or one a cell.
    evaluate(points (m, 3)) -> (DE, inside)."""
    n = len(centres)
    holds = np.zeros(n, dtype=bool)
    owner = np.arange(n)
    cells = np.asarray(centres, dtype=np.float64)
    lip = np.broadcast_to(np.asarray(lipschitz, dtype=np.float64), (n,)).copy()
    hit = HIT_VOXELS * size
    for _ in range(levels):
        if not len(cells):
            break
        size *= 0.5
        pts = cells[:, None, :] + _CHILDREN[None] * size
        d, inside = evaluate(pts.reshape(-1, 3))
        d = np.asarray(d, dtype=np.float64).reshape(-1, 8)
        inside = np.asarray(inside, dtype=bool).reshape(-1, 8)
        lip = np.maximum(lip, _steep(d, inside, size) * LIPSCHITZ_SAFETY)
        # A point inside the set or below the hit margin: surface, no more to test.
        now = (inside | (d <= hit)).any(axis=1)
        holds[owner[now]] = True
        keep = ~now[:, None] & (d - lip[:, None] * HALF_DIAGONAL * size <= hit)
        keep &= ~holds[owner][:, None]
        cell_i, child = np.nonzero(keep)
        cells = pts[cell_i, child]
        owner = owner[cell_i]
        lip = lip[cell_i]
    holds[owner] = True  # cells still open after the last level
    return holds


def refine_steps(result, evaluate, chunk=8192, group=4096):
    """Sub-voxel test of a bake's stored bricks: a generator yielding the
    fraction done and returning {brick key: (8, 8, 8) bool [z][y][x]}, True
    where the voxel may hold surface. A `group` of bricks at a time: one
    index array over every open voxel of a level-10 bake was about 1 GB
    (the cells tested, and so the result, are the same for any group). At
    most `chunk` voxels go to refine_cells at once: its second halving
    tests up to 64 points a voxel, and at 65536 voxels that step alone took
    about 500 MB."""
    r = result.region
    h = r.voxel
    keys = sorted(result.bricks)
    out = {}
    # The lipschitz near each brick where the bake measured it, else the bake's.
    local = result.brick_lipschitz or {}
    yield 0.0
    for first in range(0, len(keys), group):
        part = keys[first:first + group]
        values = np.stack([result.bricks[k] for k in part])  # [brick][z][y][x]
        lip = np.array([local.get(key, result.lipschitz) for key in part])
        # A hit at the centre, or inside the set (stored as -band): surface.
        surface = values <= HIT_VOXELS * h
        k, z, y, x = np.nonzero(centre_rule(values, lip[:, None, None, None], h) & ~surface)
        corners = np.array(part, dtype=np.float64) * BRICK
        for start in range(0, len(k), chunk):
            cut = slice(start, start + chunk)
            centres = r.lo + (corners[k[cut]] + np.stack([x[cut], y[cut], z[cut]], 1) + 0.5) * h
            holds = refine_cells(centres, h, lip[k[cut]], evaluate)
            surface[k[cut][holds], z[cut][holds], y[cut][holds], x[cut][holds]] = True
        out.update((key, surface[i]) for i, key in enumerate(part))
        give_back_freed_memory()
        yield min(1.0, (first + len(part)) / len(keys))
    return out
