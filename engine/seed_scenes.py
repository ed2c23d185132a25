"""The seed's scenes (data/seed-scenes.json, shipped with the extension):
views, camera model, fractal defaults. Placing a camera at a seed view."""

import functools
import json
import math
import os

DATA_PATH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data", "seed-scenes.json")

# seed-scenes.json group name -> our fractal enum.
GROUP_FRACTAL = {'mandelbulb': 'MANDELBULB', 'hall_of_pillars': 'HALL_OF_PILLARS'}

# The seed's image plane: 2 units ahead, half-height 1 -> 2*atan(0.5).
SEED_FOV_Y = 2.0 * math.atan(0.5)


@functools.lru_cache(maxsize=1)
def load():
    with open(DATA_PATH, encoding="utf-8") as f:
        return json.load(f)


def views():
    """[(key, fractal, eye, front)] for every representative view, plus the 2D one.

    The 2D Mandelbrot view looks down -Z at the plane z = 0 from 2 units
    away, so the seed's image plane (half-height 1) spans c.imag in [-1, 1].
    The seed's 2D "camera eye" (0.25, 0) was subtracted from the pixel
    position (c = uv - eye), so the view centre is c = -0.25."""
    data = load()
    out = []
    for group, fractal in GROUP_FRACTAL.items():
        for v in data["views"][group]:
            out.append(("%s/%s" % (group, v["name"]), fractal, tuple(v["eye"]), tuple(v["front"])))
    ex, ey, _ = data["fractals"]["mandelbrot_2d"]["camera_eye"]
    out.append(("mandelbrot_2d/default", 'MANDELBROT', (-ex, -ey, 2.0), (0.0, 0.0, -1.0)))
    return out


def view(key):
    for v in views():
        if v[0] == key:
            return v
    raise KeyError("no seed view %r (have: %s)" % (key, ", ".join(v[0] for v in views())))


def look_matrix(eye, front, up=(0.0, 1.0, 0.0)):
    """Camera-to-world matrix (mathutils) at `eye` looking along `front`, with
    the seed's up = +Y (or any `up` not parallel to front)."""
    from mathutils import Matrix, Vector
    f = Vector(front).normalized()
    u = Vector(up)
    if abs(f.dot(u.normalized())) > 0.9999:
        u = Vector((0.0, 0.0, 1.0)) if abs(f.z) < 0.9 else Vector((1.0, 0.0, 0.0))
    r = f.cross(u).normalized()
    u = r.cross(f).normalized()
    m = Matrix.Identity(4)
    for i in range(3):
        m[i][0], m[i][1], m[i][2], m[i][3] = r[i], u[i], -f[i], eye[i]
    return m


def seed_view_distance(fractal):
    vd = load()["termination"]["view_distance"]
    return {'MANDELBULB': vd["mandelbulb"], 'HALL_OF_PILLARS': vd["hall_of_pillars"]}.get(fractal, 16.0)


def apply_camera_model(cam_data, fractal):
    """The seed's camera: vertical sensor fit, 53.13 degrees, clip beyond the
    view distance so that the seed's rule (distance along the ray) decides."""
    cam_data.type = 'PERSP'
    cam_data.sensor_fit = 'VERTICAL'
    cam_data.angle_y = SEED_FOV_Y
    cam_data.shift_x = cam_data.shift_y = 0.0
    cam_data.clip_start = 1e-4
    cam_data.clip_end = 2.0 * seed_view_distance(fractal)
