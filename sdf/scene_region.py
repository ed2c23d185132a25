"""The region a bake models, chosen from the scene: only what it needs."""

import numpy as np

from .. import fractals
from .region import Region

# Frames sampled along the camera's path for the Camera View region.
MAX_CAMERA_SAMPLES = 64


def region_for_scene(scene):
    s = scene.fractal_tracer
    mode = s.sdf_region
    if mode == 'BOUNDS':
        formula = fractals.registry().of(s)
        r = formula.bound(formula.values(s)) if formula.is_3d else None
        if r is None:
            raise ValueError("Fractal Bounds needs a bounded fractal; %s goes on for ever: bake the Camera "
                             "View or an object's bounds" % formula.label)
        return Region.from_box((-r, -r, -r), (r, r, r), levels=s.sdf_levels, contains_fractal=True)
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
        return Region.from_box(pts.min(0), pts.max(0), levels=s.sdf_levels)
    lo, hi, frusta = camera_bounds(scene, s.sdf_distance_limit)
    return Region.from_box(lo, hi, levels=s.sdf_levels, seen=frusta_test(frusta) if frusta else None)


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
    frames = np.unique(np.linspace(scene.frame_start, scene.frame_end,
                                   min(MAX_CAMERA_SAMPLES, scene.frame_end - scene.frame_start + 1)).round())
    current = scene.frame_current
    pts = []
    frusta = []
    try:
        for f in frames:
            scene.frame_set(int(f))
            m = cam.matrix_world
            pts.append(tuple(m.translation))
            corners = []
            for c in cam.data.view_frame(scene=scene):
                # view_frame corners lie on a plane in front of the camera: scale to the limit.
                scale = limit / max(abs(c.z), 1e-9)
                corners.append(tuple(m @ (c * scale)))
            pts.extend(corners)
            frusta.append((np.array(m.translation), np.array(corners)))
    finally:
        scene.frame_set(current)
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
