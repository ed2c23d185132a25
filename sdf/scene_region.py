"""The region a bake models, chosen from the scene: only what it needs."""

import numpy as np

from .bake import Region, mandelbulb_half_size

# Frames sampled along the camera's path for the Camera View region.
MAX_CAMERA_SAMPLES = 64


def region_for_scene(scene):
    s = scene.fractal_tracer
    mode = s.sdf_region
    if mode == 'BOUNDS':
        if s.fractal != 'MANDELBULB':
            raise ValueError("Fractal Bounds needs a bounded fractal (the Mandelbulb); the Hall of Pillars "
                             "goes on for ever: bake the Camera View or an object's bounds")
        r = mandelbulb_half_size(s.mandelbulb_power, s.mandelbulb_escape_radius)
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
    return Region.from_box(*camera_bounds(scene, s.sdf_distance_limit), levels=s.sdf_levels)


def _vec(c):
    from mathutils import Vector
    return Vector(c)


def camera_bounds(scene, limit):
    """Box around everything the scene camera sees up to `limit` over the
    frame range (frustum corners at sampled frames)."""
    cam = scene.camera
    if cam is None:
        raise ValueError("Camera View needs a scene camera")
    frames = np.unique(np.linspace(scene.frame_start, scene.frame_end,
                                   min(MAX_CAMERA_SAMPLES, scene.frame_end - scene.frame_start + 1)).round())
    current = scene.frame_current
    pts = []
    try:
        for f in frames:
            scene.frame_set(int(f))
            m = cam.matrix_world
            pts.append(tuple(m.translation))
            for c in cam.data.view_frame(scene=scene):
                # view_frame corners lie on a plane in front of the camera: scale to the limit.
                scale = limit / max(abs(c.z), 1e-9)
                pts.append(tuple(m @ (c * scale)))
    finally:
        scene.frame_set(current)
    pts = np.array(pts)
    return pts.min(0), pts.max(0)
