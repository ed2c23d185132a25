"""Keyframed animations as an artist sees them in the timeline: the seed's
parameter sweeps, its Hall of Pillars flythrough and artefact slide, keys of
the current view, and a clearance pass that keeps a flight path out of the
fractal. All real keyframes (keyframe_insert), linear like the seed's."""

import contextlib

import bpy
import numpy as np

from .. import compat, fractals
from ..engine import properties
from . import gallery

PARAMETER_PROPERTY = {'MANDELBULB': "mandelbulb_power", 'HALL_OF_PILLARS': "pillars_fold"}


@contextlib.contextmanager
def linear_keys():
    """New keyframes linear (the seed interpolated linearly), then restore
    the user's preference."""
    edit = bpy.context.preferences.edit
    old = edit.keyframe_new_interpolation_type
    edit.keyframe_new_interpolation_type = 'LINEAR'
    try:
        yield
    finally:
        edit.keyframe_new_interpolation_type = old


def _frame(start, frame, time_scale):
    return start + frame * time_scale


def ensure_camera(scene, name="Fractal Camera"):
    cam = scene.camera
    if cam is None or cam.type != 'CAMERA':
        cam = bpy.data.objects.new(name, bpy.data.cameras.new(name))
        scene.collection.objects.link(cam)
        scene.camera = cam
    return cam


def key_camera(cam, eye, front, frame, previous_quaternion=None, up=(0.0, 1.0, 0.0)):
    """Key location and rotation (quaternion, kept in the hemisphere of the
    previous key so linear interpolation never flips the long way round)."""
    m = gallery.look_matrix(eye, front, up)
    q = m.to_quaternion()
    if previous_quaternion is not None and q.dot(previous_quaternion) < 0.0:
        q.negate()
    cam.rotation_mode = 'QUATERNION'
    cam.location = eye
    cam.rotation_quaternion = q
    cam.keyframe_insert("location", frame=frame)
    cam.keyframe_insert("rotation_quaternion", frame=frame)
    return q


def _seed_setup(scene, fractal):
    s = scene.fractal_tracer
    gallery.set_formula(s, fractal)
    properties.apply_reference_rules(s, fractal)


def key_parameter_animation(scene, fractal, time_scale=1.0):
    """The seed's parameter sweep for `fractal`, with its camera, from the
    scene's start frame. Returns the last key's frame."""
    anim = gallery.load()["animations"]["parameter"]
    if fractal == 'MANDELBULB':
        keys, view = anim["mandelbulb_keys"], anim["mandelbulb_camera"]
        group = "mandelbulb"
    elif fractal == 'HALL_OF_PILLARS':
        keys, view = anim["hall_of_pillars_keys"], anim["hall_of_pillars_camera"]
        group = "hall_of_pillars"
    else:
        raise ValueError("the seed animated only the Mandelbulb and Hall of Pillars parameters")
    _seed_setup(scene, fractal)
    _key, _f, eye, front = gallery.view("%s/%s" % (group, view))
    cam = ensure_camera(scene)
    cam.matrix_world = gallery.look_matrix(eye, front)
    gallery.apply_camera_model(cam.data, fractal)
    settings = scene.fractal_tracer
    prop = PARAMETER_PROPERTY[fractal]
    start = scene.frame_start
    with linear_keys():
        for frame, value in keys:
            setattr(settings, prop, value)
            settings.keyframe_insert(prop, frame=_frame(start, frame, time_scale))
    last = _frame(start, keys[-1][0], time_scale)
    scene.frame_end = int(round(last))
    return last


def key_camera_pose(scene, matrix):
    """Key the scene camera (made if missing) at a camera-to-world pose on
    the current frame, linear, its rotation kept next to the previous key's."""
    cam = ensure_camera(scene)
    previous = cam.rotation_quaternion.copy() if cam.rotation_mode == 'QUATERNION' else None
    with linear_keys():
        key_camera(cam, tuple(matrix.translation), tuple(-matrix.col[2].xyz), scene.frame_current, previous,
                   up=tuple(matrix.col[1].xyz))
    return cam


def key_camera_path(scene, name, time_scale=1.0):
    """The seed's camera animation `name` ('hall_of_pillars_flythrough' or
    'hall_of_pillars_artefact_slide') as camera keys from the start frame."""
    anim = gallery.load()["animations"]
    if name not in anim or "keys" not in anim[name]:
        raise ValueError("no seed camera animation %r" % name)
    _seed_setup(scene, 'HALL_OF_PILLARS')
    cam = ensure_camera(scene)
    gallery.apply_camera_model(cam.data, 'HALL_OF_PILLARS')
    start = scene.frame_start
    q = None
    with linear_keys():
        for key in anim[name]["keys"]:
            q = key_camera(cam, key["eye"], key["front"], _frame(start, key["frame"], time_scale), q)
    last = _frame(start, anim[name]["keys"][-1]["frame"], time_scale)
    scene.frame_end = int(round(last))
    return last


def _location_curves(cam):
    curves = [None, None, None]
    for fc in compat.fcurves(cam):
        if fc.data_path == "location":
            curves[fc.array_index] = fc
    return curves


def _directions():
    """26 unit directions: the faces, edges and corners of a cube."""
    d = np.array([(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)],
                 dtype=np.float64)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _push_out(de, p, clearance, iterations=64):
    """The nearby point `clearance` from the surface. Outside, follow the DE
    gradient; inside (where a DE carries no direction) search 26 directions
    at growing radii for the nearest point that is clear."""
    p = np.asarray(p, dtype=np.float64).copy()
    d = float(de(p[None])[0])
    if d >= clearance:
        return p, True
    if d > 0.0:
        for _ in range(iterations):
            h = max(1e-6, 1e-3 * clearance)
            g = np.array([float(de((p + h * e)[None])[0] - de((p - h * e)[None])[0]) for e in np.eye(3)]) / (2 * h)
            n = np.linalg.norm(g)
            if not n > 0:
                break
            p += g / n * max(clearance - d, 1e-3 * clearance)
            d = float(de(p[None])[0])
            if d >= clearance:
                return p, True
    dirs = _directions()
    radius = clearance
    for _ in range(40):
        cand = p + radius * dirs
        dc = de(cand)
        ok = dc >= clearance
        if ok.any():
            return cand[np.flatnonzero(ok)[0]], True
        radius *= 1.5
    return p, False


def _set_location_key(curves, frame, p):
    for i, c in enumerate(curves):
        for kp in c.keyframe_points:
            if abs(kp.co[0] - frame) < 1e-4:
                kp.co[1] = kp.handle_left[1] = kp.handle_right[1] = p[i]
                break
        else:
            kp = c.keyframe_points.insert(frame, p[i])
        kp.interpolation = 'LINEAR'
        c.update()


def clear_path(scene, cam, clearance, samples_per_segment=8, max_passes=12):
    """Keep the camera `clearance` away from the fractal surface: move location
    keys that are too close out along the DE gradient, then sample between
    keys and insert keys where the path dips too close. Returns (moved,
    inserted, still_too_close) counts."""
    de = fractals.cpu_de(scene.fractal_tracer)
    if de is None:
        raise ValueError("%s to keep clear of" % fractals.no_cpu_de_reason(scene.fractal_tracer))
    curves = _location_curves(cam)
    if any(c is None for c in curves):
        raise ValueError("camera '%s' has no location keyframes to clear" % cam.name)
    moved = inserted = 0
    for _pass in range(max_passes):
        frames = sorted({kp.co[0] for c in curves for kp in c.keyframe_points})
        for f in frames:
            p = np.array([c.evaluate(f) for c in curves])
            if de(p[None])[0] < clearance:
                q, _ok = _push_out(de, p, clearance)
                _set_location_key(curves, f, q)
                moved += 1
        violations = []
        for a, b in zip(frames, frames[1:]):
            ts = np.linspace(a, b, samples_per_segment + 2)[1:-1]
            pts = np.array([[c.evaluate(t) for c in curves] for t in ts])
            if len(pts) == 0:
                continue
            d = de(pts)
            worst = int(np.argmin(d))
            if d[worst] < clearance:
                violations.append((ts[worst], pts[worst]))
        if not violations:
            return moved, inserted, 0
        for t, p in violations:
            q, _ok = _push_out(de, p, clearance)
            _set_location_key(curves, float(round(t)), q)
            inserted += 1
        for c in curves:
            c.update()
    remaining = 0
    frames = sorted({kp.co[0] for c in curves for kp in c.keyframe_points})
    for a, b in zip(frames, frames[1:]):
        ts = np.linspace(a, b, samples_per_segment + 2)
        pts = np.array([[c.evaluate(t) for c in curves] for t in ts])
        remaining += int((de(pts) < clearance).sum())
    return moved, inserted, remaining
