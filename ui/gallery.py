"""The gallery: every formula's reference views (fractals/ specs; the MSc
report's under their own names), the report's scene data
(data/seed-scenes.json: camera, animations), and putting a scene at a view."""

import functools
import json
import math
import os

from .. import fractals

DATA_PATH = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data", "seed-scenes.json")

# The report's image plane: 2 units ahead, half-height 1 -> 2*atan(0.5);
# every gallery view uses this camera.
SEED_FOV_Y = 2.0 * math.atan(0.5)


@functools.lru_cache(maxsize=1)
def load():
    with open(DATA_PATH, encoding="utf-8") as f:
        return json.load(f)


def views():
    """[(key, fractal, eye, front)] for every formula's views, in menu order."""
    out = []
    for f in fractals.registry():
        for key, v in zip(f.view_keys(), f.views):
            out.append((key, f.id, tuple(v["eye"]), tuple(v["front"])))
    return out


def view(key):
    formula, v = fractals.registry().view(key)
    return key, formula.id, tuple(v["eye"]), tuple(v["front"])


def label(key):
    formula, v = fractals.registry().view(key)
    return v.get("label") or "%s: %s" % (formula.label, v["name"].replace("_", " ").title())


def look_matrix(eye, front, up=(0.0, 1.0, 0.0)):
    """Camera-to-world matrix (mathutils) at `eye` looking along `front`, with
    the report's up = +Y (or any `up` not parallel to front)."""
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


def view_distance(fractal):
    return float(fractals.registry()[fractal].termination.get("view_distance", 16.0))


def apply_camera_model(cam_data, fractal):
    """The report's camera: vertical sensor fit, 53.13 degrees, clip beyond
    the view distance so that the distance along the ray decides."""
    cam_data.type = 'PERSP'
    cam_data.sensor_fit = 'VERTICAL'
    cam_data.angle_y = SEED_FOV_Y
    cam_data.shift_x = cam_data.shift_y = 0.0
    cam_data.clip_start = 1e-4
    cam_data.clip_end = 2.0 * view_distance(fractal)


def look_settings():
    """Every setting some view's look sets (the registry's), in order."""
    names = []
    for f in fractals.registry():
        for v in f.views:
            names += [n for n in v.get("look", {}) if n not in names]
    return names


def apply_look(settings, view):
    """A view's look: the settings any look sets back to their defaults
    (a look must not carry over to the next view), then this view's."""
    rna = settings.bl_rna.properties
    for name in look_settings():
        prop = rna[name]
        setattr(settings, name, tuple(prop.default_array) if getattr(prop, "is_array", False) else prop.default)
    for name, value in view.get("look", {}).items():
        setattr(settings, name, value)


def set_formula(settings, fractal, overrides=None):
    """Switch to `fractal` with its parameters at their reference values (and
    a view's own overrides)."""
    formula = fractals.registry()[fractal]
    settings.fractal = fractal
    values = formula.reference_values()
    values.update(overrides or {})
    for p in formula.params:
        setattr(settings, formula.prop(p), values[p.name])
