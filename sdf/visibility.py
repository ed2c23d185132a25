"""What the camera's rays reach (the Camera View's *Visible Surface Only*):
the sampled frames' rays marched with the bake's own DE, a ray every few
pixels: where they end, for the box, and the bricks they cross near the
surface on their way in. A bake keeps those bricks and their neighbours and
leaves the rest of the shell out: the back of a Mandelbulb, the inside of
its folds, the pillars behind the pillars. A brick left out is "surface may
be here" to the tracer, so a ray that reaches one after all (between the
sampled rays or frames, or past an edge it grazed) asks the DE there: a
miss costs speed, never correctness, as with the frusta
(sdf/scene_region.py frusta_test)."""

import numpy as np

from .region import run

# Rays marched over all the sampled frames, at most (each step evaluates
# every ray still going in one call: the GPU's bake evaluator takes 2^19
# points in about 0.1 s on llvmpipe) and on the CPU's numpy DE (about 40x
# slower).
MAX_RAYS = 1 << 19
MAX_RAYS_CPU = 1 << 15
# A ray every SPACING pixels each way: at Voxels per Footprint 1 a brick
# spans 8 pixels where the camera comes nearest.
SPACING = 4
# Steps a ray marches at most (one that is still going then creeps along a
# surface: it counts as ended there).
MAX_STEPS = 256
# A ray that leaves counts where it came within this many footprints of the
# surface.
GRAZE = 2.0
# A ray ends as the Final preset's rays do: its DE under HIT_FOOTPRINTS of a
# footprint (Pixel Fraction), then Refine Steps on until the last two
# estimates extrapolate to zero within REFINE_FOOTPRINTS (Refine Epsilon),
# at most REFINE_STEPS steps (shaders/trace_lib.glsl ft_refine). The
# Mandelbox's DE at 30 iterations underestimates so much in its crevices
# that a ray ended at a whole footprint stood bricks in front of the surface
# the render's rays reach; at level 10 (bricks half as deep) the neighbour
# margin no longer covered them, and 14 % of the pixels asked the DE in a
# brick left out (docs/research/mandelbox_l10_probe.py).
HIT_FOOTPRINTS = 0.25
REFINE_FOOTPRINTS = 0.002
REFINE_STEPS = 256


def frame_rays(matrix, frame, nx, ny):
    """(eye (3,), unit directions (ny * nx, 3)) of a camera with world
    matrix `matrix` (4x4) and frame corners `frame` (Blender's view_frame,
    camera space: sensor fit and shift included), through the centres of an
    nx x ny grid over the frame."""
    m = np.asarray(matrix, dtype=np.float64)
    xs, ys, z = [c[0] for c in frame], [c[1] for c in frame], frame[0][2]
    u = min(xs) + (np.arange(nx) + 0.5) / nx * (max(xs) - min(xs))
    v = min(ys) + (np.arange(ny) + 0.5) / ny * (max(ys) - min(ys))
    uu, vv = np.meshgrid(u, v)
    d = np.stack([uu.ravel(), vv.ravel(), np.full(uu.size, z)], 1) @ m[:3, :3].T
    return m[:3, 3].copy(), d / np.linalg.norm(d, axis=1, keepdims=True)


def march(eyes, dirs, evaluate, limit, pixel_angle, bound=None, record=None, max_steps=MAX_STEPS):
    """march_steps run to the end."""
    return run(march_steps(eyes, dirs, evaluate, limit, pixel_angle, bound, record, max_steps))


def march_steps(eyes, dirs, evaluate, limit, pixel_angle, bound=None, record=None, max_steps=MAX_STEPS):
    """A generator yielding the share of rays done after each step and
    returning march's result. Sphere-trace every ray (eyes (n, 3), dirs (n, 3)) with evaluate(points)
    -> (DE, inside); a hit as Final's refined hit (HIT_FOOTPRINTS above),
    on the footprint pixel_angle x t: the render's pixel, not the sampled
    rays' spacing, since the DE underestimates the distance 2-2.5x near a
    Mandelbulb and a coarser hit stops rays bricks in front of the
    surface. Outside the fractal's bounding ball (radius `bound`, None:
    none) a ray steps by the distance to the ball, just into it, and never
    hits: the GPU evaluator leaves the ball out, and far out some estimates
    exceed the distance.

    Returns (points, keys): where each ray that did not leave (past
    `limit`) ended, and where each that left came nearest the surface if it
    came within GRAZE footprints of it; and with record = (lo, cell, near)
    the sorted cell keys (Reached.key, cells of side `cell` from lo) of
    every point of the rays' march whose DE was at most `near` (else
    None): the bricks of the shell the rays crossed on their way in, not
    only the ones they ended in."""
    n = len(eyes)
    t = np.zeros(n)
    best_d = np.full(n, np.inf)
    best_t = np.zeros(n)
    going = np.arange(n)
    ended = np.zeros(n, dtype=bool)
    d_prev = np.zeros(n)  # the last step's length: none yet
    refined = np.zeros(n, dtype=np.int64)
    keys = []
    for _ in range(max_steps):
        if not len(going):
            break
        p = eyes[going] + dirs[going] * t[going, None]
        d, inside = evaluate(p)
        d = np.where(np.asarray(inside, dtype=bool), 0.0, np.nan_to_num(np.asarray(d, dtype=np.float64), nan=0.0))
        footprint = pixel_angle * t[going]
        passed = d <= HIT_FOOTPRINTS * footprint
        if bound is not None:
            r = np.linalg.norm(p, axis=1)
            out = r > bound
            d = np.where(out, r - bound + 1e-4 * bound, d)
            passed &= ~out
        # Stepping by the estimate, the last step was d_prev long: the two
        # estimates extrapolate to zero d x d_prev / (d_prev - d) further on.
        dp = d_prev[going]
        with np.errstate(divide="ignore", invalid="ignore"):
            ahead = np.where(dp > d, d * dp / (dp - d), np.inf)
        refined[going] = np.where(passed, refined[going] + 1, 0)
        hit = passed & ((ahead < REFINE_FOOTPRINTS * footprint) | (refined[going] > REFINE_STEPS) | (d <= 0.0))
        d_prev[going] = np.maximum(d, 0.0)
        if record is not None:
            lo, cell, near = record
            keys.append(np.unique(key(np.floor((p[d <= near] - lo) / cell))))
        closer = d < best_d[going]
        best_d[going[closer]] = d[closer]
        best_t[going[closer]] = t[going[closer]]
        ended[going[hit]] = True
        t[going] += np.maximum(d, 0.0)
        left = t[going] > limit
        going = going[~hit & ~left]
        yield 1.0 - len(going) / max(n, 1)
    ended[going] = True  # still going after the last step: near something it creeps along
    reach_t = np.where(ended, np.minimum(t, limit), best_t)
    # A ray that left counts where it grazed the surface (within GRAZE
    # footprints).
    keep = ended | (best_d <= GRAZE * pixel_angle * best_t)
    points = (eyes + dirs * reach_t[:, None])[keep]
    return points, (np.unique(np.concatenate(keys)) if keys else np.zeros(0, dtype=np.int64)) if record else None


def key(cells):
    """Integer cells (n, 3) to one int64 key each (21 bits an axis, offset
    to be positive)."""
    c = np.asarray(cells).astype(np.int64) + (1 << 20)
    return (c[:, 0] << 42) | (c[:, 1] << 21) | c[:, 2]


class Reached:
    """The bricks (cells of side `cell` from `lo`, the bake's) that the
    camera's rays crossed near the surface, as sorted keys."""

    def __init__(self, keys, lo, cell, rays, frames):
        self.keys = keys
        self.lo = np.asarray(lo, dtype=np.float64)
        self.cell = float(cell)
        self.rays = rays
        self.frames = frames

    def seen(self, centres, radius):
        """Whether the brick of each centre (n, 3), or one of its neighbours
        within `radius` (at least the 26 around it: between two sampled
        rays a ray crosses a brick next to theirs), was reached."""
        c = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
        out = np.zeros(len(c), dtype=bool)
        if not len(self.keys) or not len(c):
            return out
        base = np.floor((c - self.lo) / self.cell)
        k = max(1, int(np.ceil(radius / self.cell - 1.0)))
        span = range(-k, k + 1)
        for dx in span:
            for dy in span:
                for dz in span:
                    q = key(base + (dx, dy, dz))
                    i = np.minimum(np.searchsorted(self.keys, q), len(self.keys) - 1)
                    out |= self.keys[i] == q
        return out


def camera_rays(scene, frames, max_rays=MAX_RAYS):
    """(eyes (n, 3), unit directions (n, 3), frames) of the scene camera over
    `frames` (a generator that makes each sampled frame current in turn,
    sdf/scene_region.py sampled_frames): a ray every SPACING pixels of the
    render size, fewer where the frames' rays would exceed max_rays."""
    cam = scene.camera
    scale = scene.render.resolution_percentage / 100.0
    nx = max(int(scene.render.resolution_x * scale // SPACING), 1)
    ny = max(int(scene.render.resolution_y * scale // SPACING), 1)
    views = [(np.array(cam.matrix_world), [tuple(c) for c in cam.data.view_frame(scene=scene)]) for _f in frames]
    if not views:
        return np.zeros((0, 3)), np.zeros((0, 3)), 0
    shrink = min(1.0, (max_rays / (len(views) * nx * ny)) ** 0.5)
    nx, ny = max(int(nx * shrink), 1), max(int(ny * shrink), 1)
    eyes, dirs = [], []
    for matrix, frame in views:
        e, d = frame_rays(matrix, frame, nx, ny)
        eyes.append(np.broadcast_to(e, d.shape))
        dirs.append(d)
    return np.concatenate(eyes), np.concatenate(dirs), len(views)
