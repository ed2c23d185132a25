"""The region a bake models, chosen from the scene: only what it needs,
at the resolution its camera needs."""

import math

import numpy as np

from .. import fractals
from . import visibility
from .region import BRICK, HALF_DIAGONAL, Region, run, scaled

# GPU bytes a stored brick costs the tracer (sdf/grid.py): 8^3 distance
# codes, 10^3 half-float values, its index entry.
BRICK_GPU_BYTES = BRICK ** 3 + 2 * (BRICK + 2) ** 3 + 16
# The level whose bricks are counted to estimate finer ones: a surface's
# bricks grow about 4x a level.
_PROBE_LEVEL = 6
LEVELS_RANGE = (4, 10)
# Finer Near the Camera: levels at most (the tracer reads as many as
# shaders/params.glsl's sdf_level array holds: pipeline/params.py sdf_level_slots),
# and the finest level it may reach (its bricks lie near the camera path
# only, so finer voxels fit the same memory).
OCTREE_LEVELS = 4
OCTREE_FINEST = 12

# Frames sampled along the camera's path for the Camera View region.
MAX_CAMERA_SAMPLES = 64
# Bricks of margin around the box of what Visible Surface Only's rays reach,
# at least as long as that many level-9 bricks: a ray that misses leaves the
# box there and the DE takes it on, which a finer level's thinner margin
# brought nearer the fractal (the Mandelbox at level 10: 1.6 DE/px more).
VISIBLE_MARGIN = 3
VISIBLE_MARGIN_LEVEL = 9


def visible_only(s):
    """Whether the settings ask for Visible Surface Only (a Camera View option)."""
    return s.sdf_region == 'CAMERA' and s.sdf_visible_only


def finer_near_camera(s):
    """Whether the settings ask for Finer Near the Camera (a Camera View option)."""
    return s.sdf_region == 'CAMERA' and s.sdf_finer_near_camera


def region_for_scene(scene, evaluate=None):
    """region_steps run to the end: the Region."""
    return run(region_steps(scene, evaluate))


def region_steps(scene, evaluate=None):
    """A generator yielding the fraction done and returning the Region the
    scene's SDF settings ask for (only Visible Surface Only takes long: its
    rays' two marches). evaluate(points) -> (DE, inside): the bake's own
    evaluator, for Visible Surface Only's rays (default: the CPU's float64
    DE, with fewer rays). The region and the camera are checked before the
    first yield (a bad setting raises there)."""
    s = scene.fractal_tracer
    lo, hi, contains_fractal, seen = _box(scene, s)
    if s.sdf_levels > LEVELS_RANGE[1] and not finer_near_camera(s) and not s.sdf_levels_from_camera:
        raise ValueError("Octree Levels %d: one grid finer than level %d over the whole region does not fit memory; "
                         "turn on Finer Near the Camera (Camera View) or lower Octree Levels"
                         % (s.sdf_levels, LEVELS_RANGE[1]))
    if finer_near_camera(s):
        _octree_pixel_angle(scene)  # its levels need a perspective camera: refused before the first yield
    visible = _VisibleRays(scene, evaluate) if visible_only(s) else None
    yield 0.0
    if visible is not None:
        yield from scaled(visible.march_steps(), 0.0, 0.5)
        # The box around where the rays start and what they reached, not the
        # frusta's: the same levels then give finer voxels. The starts are
        # in it because a ray takes the grid only from inside its box
        # (outside a box that does not hold the fractal the DE takes it from
        # the start, shaders/sdf_lib.glsl).
        reach = np.concatenate([visible.ends, visible.starts()])
        lo = np.maximum(lo, reach.min(0))
        hi = np.maximum(np.minimum(hi, reach.max(0)), lo + 1e-6)
    levels, note = s.sdf_levels, None
    if s.sdf_levels_from_camera:
        # Estimated over the frusta: the bricks the rays reach are known
        # only once the level is (a finer level's bricks are fewer of them).
        levels, why = camera_levels(scene, lo, hi, seen)
        note = "%d levels: %s" % (levels, why)
    if visible is None:
        region = Region.from_box(lo, hi, levels=levels, contains_fractal=contains_fractal, seen=seen)
    else:
        # A margin of VISIBLE_MARGIN bricks around the reached points: the
        # shell in front of them and the bricks a sampled ray's neighbours reach.
        side = float(np.max(hi - lo))
        voxel = side / 2 ** levels
        margin = VISIBLE_MARGIN * BRICK * max(voxel, side / 2 ** VISIBLE_MARGIN_LEVEL)
        lo = lo - margin
        reached = yield from scaled(visible.reached_steps(lo, voxel, s.sdf_band), 0.5, 0.5)
        frusta = seen
        seen = reached.seen if frusta is None else (lambda c, r: frusta(c, r) & reached.seen(c, r))
        region = Region.from_box(lo, hi + margin, voxel=voxel,
                                 contains_fractal=contains_fractal, seen=seen)
        line = "visible surface: %d rays over %d frames, %d bricks reached" % (
            len(visible.dirs), visible.frames, len(reached.keys))
        note = line if note is None else note + "; " + line
    if finer_near_camera(s):
        region, line = octree_levels(scene, region)
        note = line if note is None else note + "; " + line
    region.note = note
    return region


def camera_eyes(scene):
    """(n, 3) the scene camera's positions at the sampled frames."""
    cam = scene.camera
    return np.array([tuple(cam.matrix_world.translation) for _frame in sampled_frames(scene)], dtype=np.float64)


def octree_plan(scene, lo, hi, voxel, seen, eyes=None):
    """Finer Near the Camera's levels over the box [lo, hi]: [(lo, hi, voxel,
    reach, seen)], finest first, voxel doubling a level. A pixel's
    footprint at distance t from the eye is pixel_angle x t, so level k's
    voxel is a footprint / Voxels per Footprint from reach_{k-1} = vpf x
    voxel_k / angle on, and the next level's from twice that: level k
    holds what lies within reach_k = vpf x 2 voxel_k / angle of the camera
    path (+ the largest move between sampled frames), and a ray reads it
    up to reach_k from its eye. A point that far along a ray lies within
    that distance of the eye, so every point a ray from the path reads is
    in its level's box and bricks. The last level holds the whole box
    (reach inf): at most OCTREE_LEVELS, fewer where a level's reach already
    takes in the whole box or its voxel would be coarser than LEVELS_RANGE
    allows. A level whose box would hold nothing is left out."""
    s = scene.fractal_tracer
    angle = _octree_pixel_angle(scene)
    eyes = camera_eyes(scene) if eyes is None else np.asarray(eyes, dtype=np.float64)
    step = float(np.max(np.linalg.norm(np.diff(eyes, axis=0), axis=1))) if len(eyes) > 1 else 0.0
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    corners = np.array([(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    far = float(np.max(np.linalg.norm(corners[:, None, :] - eyes[None], axis=2)))
    side = float(np.max(hi - lo))
    plan = []
    for k in range(OCTREE_LEVELS):
        v = voxel * 2 ** k
        reach = s.sdf_voxels_per_footprint * 2 * v / angle
        if k == OCTREE_LEVELS - 1 or reach + step >= far or side / (2 * v) < 2 ** LEVELS_RANGE[0]:
            plan.append((lo, hi, v, math.inf, seen))
            break
        cap = reach + step
        klo, khi = np.maximum(lo, eyes.min(0) - cap), np.minimum(hi, eyes.max(0) + cap)
        if np.all(khi > klo):
            plan.append((klo, khi, v, reach, _near_path(eyes, cap, seen)))
    return plan


def _near_path(eyes, cap, seen):
    """seen(centres, radius) of a level: a ball within `cap` of a sampled
    eye, and seen by the camera where `seen` says."""
    def test(centres, radius):
        c = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
        near = np.zeros(len(c), dtype=bool)
        for start in range(0, len(c), 4096):
            part = c[start:start + 4096]
            nearest = np.min(np.linalg.norm(part[:, None, :] - eyes[None], axis=2), axis=1)
            near[start:start + 4096] = nearest - radius <= cap
        return near if seen is None else near & seen(c, radius)
    return test


def octree_levels(scene, region):
    """(the finest level's Region, with the coarser in its `coarser`; a
    line for the bake's report) of Finer Near the Camera over `region`."""
    levels = []
    for lo, hi, voxel, reach, seen in octree_plan(scene, region.lo, region.hi, region.voxel, region.seen):
        r = Region.from_box(lo, hi, voxel=voxel, contains_fractal=region.contains_fractal and reach == math.inf,
                            seen=seen)
        r.reach_t = reach
        levels.append(r)
    levels[0].coarser = levels[1:]
    if len(levels) == 1:
        return levels[0], "one level near the camera: the finest's reach takes in the whole box"
    line = "%d levels near the camera: voxels %s out to %s, then beyond" % (
        len(levels), ", ".join("%.4g" % r.voxel for r in levels), ", ".join("%.4g" % r.reach_t for r in levels[:-1]))
    return levels[0], line


# How near the surface, in voxels, a point of a Visible Surface Only ray
# marks its brick reached: the bake fills bricks whose centre's DE is within
# the band + its reach (up to about 4 half diagonals of a brick, 28 voxels).
_REACHED_VOXELS = 4 * HALF_DIAGONAL * BRICK


class _VisibleRays:
    """Visible Surface Only's rays (sdf/visibility.py) of the scene camera
    over the frame range, marched once for the box they reach (where they
    end) and again, once the voxel is known, for the bricks they cross."""

    def __init__(self, scene, evaluate=None):
        s = scene.fractal_tracer
        cam = scene.camera
        if cam is None or cam.type != 'CAMERA' or cam.data.type != 'PERSP':
            raise ValueError("Visible Surface Only needs a perspective scene camera (an orthographic one's rays "
                             "do not meet at an eye): turn it off to bake the whole Camera View")
        de_inside = fractals.cpu_de_inside(s)
        if de_inside is None:
            raise ValueError("%s to bake" % fractals.no_cpu_de_reason(s))
        formula = fractals.registry().of(s)
        self.bound = formula.bound(formula.values(s))
        self.evaluate = evaluate or de_inside
        self.limit = s.sdf_distance_limit
        self.angle = pixel_angle(scene)
        max_rays = visibility.MAX_RAYS if evaluate is not None else visibility.MAX_RAYS_CPU
        # The frames are visited here, at once: the marches below run a
        # step at a time under the bake's progress bar, and the scene must
        # not show another frame in between.
        self.eyes, self.dirs, self.frames = visibility.camera_rays(scene, sampled_frames(scene), max_rays)
        self.ends = None

    def march_steps(self):
        """The first march (a generator of progress): where the rays end."""
        self.ends, _ = yield from visibility.march_steps(self.eyes, self.dirs, self.evaluate, self.limit,
                                                         self.angle, self.bound)
        if not len(self.ends):
            raise ValueError("Visible Surface Only: no ray of the camera reaches the fractal within the Distance "
                             "Limit over the frame range: nothing to bake")

    def starts(self):
        """Where the rays start: the eyes, or where a ray enters the
        fractal's bounding ball (the tracer cuts it there, shaders/trace_lib.glsl
        ft_trace_ray); rays that miss the ball are left out."""
        if self.bound is None:
            return np.unique(self.eyes, axis=0)
        b = np.einsum("ij,ij->i", self.eyes, self.dirs)
        h2 = self.bound ** 2 - (np.einsum("ij,ij->i", self.eyes, self.eyes) - b * b)
        meets = h2 >= 0.0
        t0 = np.maximum(-b[meets] - np.sqrt(h2[meets]), 0.0)
        return self.eyes[meets] + self.dirs[meets] * t0[:, None]

    def reached_steps(self, lo, voxel, band):
        """The second march (a generator of progress): visibility.Reached on
        the bake's bricks (from lo, voxel)."""
        cell = BRICK * voxel
        near = (_REACHED_VOXELS + band) * voxel
        _ends, keys = yield from visibility.march_steps(self.eyes, self.dirs, self.evaluate, self.limit, self.angle,
                                                        self.bound, record=(lo, cell, near))
        return visibility.Reached(keys, lo, cell, len(self.dirs), self.frames)


def _box(scene, s):
    """(lo, hi, whether it holds the whole fractal, seen test or None) of
    the Region setting."""
    mode = s.sdf_region
    if mode == 'BOUNDS':
        formula = fractals.registry().of(s)
        r = formula.bound(formula.values(s)) if formula.is_3d else None
        if r is None:
            raise ValueError("Fractal Bounds needs a bounded fractal; %s goes on for ever: bake the Camera "
                             "View or an object's bounds" % formula.label)
        return (-r, -r, -r), (r, r, r), True, None
    if mode == 'OBJECT':
        ob = s.sdf_object
        if ob is None:
            raise ValueError("Object Bounds needs a Region Object (an Empty)")
        if ob.type == 'EMPTY':
            size = ob.empty_display_size
            local = [(x, y, z) for x in (-size, size) for y in (-size, size) for z in (-size, size)]
        else:
            local = [tuple(c) for c in ob.bound_box]
        pts = np.array([tuple(ob.matrix_world @ _vec(c)) for c in local])
        return pts.min(0), pts.max(0), False, None
    lo, hi, frusta = camera_bounds(scene, s.sdf_distance_limit)
    return lo, hi, False, frusta_test(frusta) if frusta else None


def sampled_frames(scene):
    """Each of up to MAX_CAMERA_SAMPLES frames across the frame range, made
    current in turn (a generator of frame numbers); the current frame is
    restored after."""
    frames = np.unique(np.linspace(scene.frame_start, scene.frame_end,
                                   min(MAX_CAMERA_SAMPLES, scene.frame_end - scene.frame_start + 1)).round())
    current = scene.frame_current
    try:
        for f in frames:
            scene.frame_set(int(f))
            yield int(f)
    finally:
        scene.frame_set(current)


def _vec(c):
    from mathutils import Vector
    return Vector(c)


def camera_bounds(scene, limit):
    """Box around everything the scene camera sees up to `limit` over the
    frame range (frustum corners at sampled frames), and the frusta
    [(eye, corner points at the limit)] (none for an orthographic camera)."""
    cam = scene.camera
    if cam is None:
        raise ValueError("Camera View needs a scene camera")
    pts = []
    frusta = []
    for _frame in sampled_frames(scene):
        m = cam.matrix_world
        pts.append(tuple(m.translation))
        corners = []
        for c in cam.data.view_frame(scene=scene):
            # view_frame corners lie on a plane in front of the camera: scale to the limit.
            scale = limit / max(abs(c.z), 1e-9)
            corners.append(tuple(m @ (c * scale)))
        pts.extend(corners)
        frusta.append((np.array(m.translation), np.array(corners)))
    pts = np.array(pts)
    if cam.data.type != 'PERSP':
        frusta = []
    return pts.min(0), pts.max(0), frusta


def frusta_test(frusta, sag=1.0):
    """seen(centres, radius): whether a ball of `radius` around each centre
    meets at least one of the frusta (the pyramid from the eye through the
    corners, out to the limit). Between the sampled frames the camera moves
    on: each pyramid is widened by `sag` x the largest distance between
    neighbouring samples' eyes. A ball that is not seen is only left out of
    the bake (the tracer then asks the DE there), so a miss costs speed,
    never correctness."""
    eyes = np.array([e for e, _c in frusta])
    step = float(np.max(np.linalg.norm(np.diff(eyes, axis=0), axis=1))) if len(eyes) > 1 else 0.0
    planes = []
    for eye, corners in frusta:
        centre = corners.mean(0)
        for a, b in zip(corners, np.roll(corners, -1, axis=0)):
            n = np.cross(a - eye, b - eye)
            n /= np.linalg.norm(n)
            if np.dot(centre - eye, n) < 0:
                n = -n
            planes.append((eye, n))
        n = np.cross(corners[1] - corners[0], corners[2] - corners[0])
        n /= np.linalg.norm(n)
        if np.dot(eye - corners[0], n) < 0:
            n = -n
        planes.append((eye, -n))                     # in front of the eye
        planes.append((corners[0], n))               # not beyond the limit
    normals = np.array([n for _o, n in planes]).reshape(len(frusta), 6, 3)
    offsets = np.array([np.dot(o, n) for o, n in planes]).reshape(len(frusta), 6)

    def seen(centres, radius):
        c = np.asarray(centres, dtype=np.float64)
        out = np.zeros(len(c), dtype=bool)
        for k in range(len(frusta)):
            signed = c @ normals[k].T - offsets[k]          # (n, 6), >= 0 inside
            out |= (signed >= -(radius + sag * step)).all(1)
        return out

    return seen


def _octree_pixel_angle(scene):
    """pixel_angle for Finer Near the Camera's levels (its errors name that setting)."""
    return pixel_angle(scene, "Finer Near the Camera", "turn it off")


def pixel_angle(scene, setting="Levels from Camera", instead="set Octree Levels"):
    """One pixel's size per unit of distance of the scene camera (its frame
    as Blender computes it, sensor fit and shift included); the error names
    the setting that needs it."""
    cam = scene.camera
    if cam is None or cam.type != 'CAMERA':
        raise ValueError("%s needs a scene camera" % setting)
    if cam.data.type != 'PERSP':
        raise ValueError("%s needs a perspective camera (the footprint of an orthographic one does not shrink "
                         "with distance: %s)" % (setting, instead))
    frame = cam.data.view_frame(scene=scene)
    ys = [c.y for c in frame]
    height = scene.render.resolution_y * scene.render.resolution_percentage / 100.0
    return (max(ys) - min(ys)) / abs(frame[0].z) / height


def camera_levels(scene, lo, hi, seen=None):
    """(levels, why): the octree levels for the box [lo, hi] whose voxel is
    no larger than the pixel footprint at the camera's nearest approach to
    the fractal over the frame range (the DE at the sampled eyes, a lower
    bound of that distance) divided by Voxels per Footprint, or the finest
    level whose estimated bricks fit the GPU Memory Budget, if that is
    coarser. seen: the Camera View's test of what the camera sees."""
    s = scene.fractal_tracer
    de_inside = fractals.cpu_de_inside(s)
    if de_inside is None:
        raise ValueError("%s to bake" % fractals.no_cpu_de_reason(s))
    angle = pixel_angle(scene)
    eyes = camera_eyes(scene)
    d, _inside = de_inside(eyes)
    nearest = float(np.min(np.maximum(d, 0.0)))
    if nearest <= 0.0:
        raise ValueError("the camera reaches the fractal's surface in the frame range: no footprint to size "
                         "voxels by; set Octree Levels")
    side = float(np.max(np.asarray(hi, dtype=np.float64) - np.asarray(lo, dtype=np.float64)))
    voxel = angle * nearest / s.sdf_voxels_per_footprint
    wanted = int(math.ceil(math.log2(side / voxel)))
    low, high = LEVELS_RANGE
    if finer_near_camera(s):
        high = OCTREE_FINEST
    levels = min(max(wanted, low), high)
    why = "voxels of a footprint / %g at %.4g (the camera's nearest approach)" % (s.sdf_voxels_per_footprint,
                                                                                 nearest)
    if wanted > high:
        why += ", capped at %d levels" % high
    budget = s.sdf_memory_budget * 2 ** 20

    def gpu_bytes(levels):
        if not finer_near_camera(s):
            return estimated_bricks(de_inside, lo, hi, seen, levels) * BRICK_GPU_BYTES
        # Each level's stored bricks and its index (16 bytes a brick of its box).
        return sum(estimated_bricks_at(de_inside, klo, khi, kseen, v) * BRICK_GPU_BYTES +
                   16 * int(np.prod(np.ceil((khi - klo) / (BRICK * v))))
                   for klo, khi, v, _reach, kseen in octree_plan(scene, lo, hi, side / 2 ** levels, seen, eyes))
    while levels > low and gpu_bytes(levels) > budget:
        levels -= 1
        why = "the finest whose bricks fit the GPU Memory Budget (%g MB)" % s.sdf_memory_budget
    return levels, why


def estimated_bricks(de_inside, lo, hi, seen, levels):
    """Stored bricks a bake of the box [lo, hi] at `levels` is estimated to
    hold: estimated_bricks_at its voxel."""
    side = float(np.max(np.asarray(hi, dtype=np.float64) - np.asarray(lo, dtype=np.float64)))
    return estimated_bricks_at(de_inside, lo, hi, seen, side / 2 ** levels)


def estimated_bricks_at(de_inside, lo, hi, seen, voxel):
    """Stored bricks a bake of the box [lo, hi] at `voxel` is estimated to
    hold: the bricks near the surface at a coarse level (their centre's DE
    within 1.5 brick half diagonals, the bake's first reach; seen by the
    camera where `seen` says), x 4 a level finer."""
    side = float(np.max(np.asarray(hi, dtype=np.float64) - np.asarray(lo, dtype=np.float64)))
    probe = Region.from_box(lo, hi, voxel=max(voxel, side / 2 ** _PROBE_LEVEL))
    bx, by, bz = probe.bricks
    idx = np.stack(np.meshgrid(np.arange(bx), np.arange(by), np.arange(bz), indexing="ij"), -1).reshape(-1, 3)
    centres = probe.lo + (idx + 0.5) * BRICK * probe.voxel
    d, inside = de_inside(centres)
    near = (np.abs(np.where(inside, 0.0, d)) <= 1.5 * HALF_DIAGONAL * BRICK * probe.voxel)
    if seen is not None:
        near &= seen(centres, HALF_DIAGONAL * BRICK * probe.voxel)
    return int(round(int(near.sum()) * (probe.voxel / voxel) ** 2))
