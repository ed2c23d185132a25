"""Keyframed animations: the seed's sweeps and flights as real keys,
animation renders with their performance log, farm chunks, clear paths."""

import csv
import glob
import json
import math
import os
import subprocess
import sys

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from conftest import ROOT
from helpers import compat, read_exr_passes, render_passes

with open(os.path.join(ROOT, "data", "seed-scenes.json")) as f:
    SEED = json.load(f)


def _front(cam):
    return -np.array(cam.matrix_world.col[2][:3])


def test_mandelbulb_power_sweep_is_linear_keys(scene):
    scene.frame_start = 1
    bpy.ops.fractal_tracer.seed_animation(animation='MANDELBULB_PARAMETER')
    s = scene.fractal_tracer
    assert scene.frame_end == 8001
    for frame, expected in ((1, 10.0), (1001, 13.0), (2001, 16.0), (4001, 10.0), (6001, 4.0), (8001, 10.0)):
        scene.frame_set(frame)
        assert s.mandelbulb_power == pytest.approx(expected, abs=1e-4), frame
    eye = SEED["views"]["mandelbulb"][0]["eye"]
    assert np.allclose(scene.camera.matrix_world.translation, eye, atol=1e-5)


def test_time_scale_and_rendered_frames_follow_the_parameter(scene):
    scene.frame_start = 0
    bpy.ops.fractal_tracer.seed_animation(animation='PILLARS_PARAMETER', time_scale=0.01)
    assert scene.frame_end == 80
    scene.frame_set(20)
    assert scene.fractal_tracer.pillars_fold == pytest.approx(2.4, abs=1e-5)
    scene.frame_set(0)
    a = render_passes(scene, "f0")["Combined"]
    scene.frame_set(60)
    b = render_passes(scene, "f60")["Combined"]
    assert np.abs(a - b).mean() > 0.01


def test_flythrough_camera_matches_seed_keys_without_flips(scene):
    scene.frame_start = 0
    bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH')
    keys = SEED["animations"]["hall_of_pillars_flythrough"]["keys"]
    assert scene.frame_end == keys[-1]["frame"]
    cam = scene.camera
    prev = None
    for k in keys:
        scene.frame_set(k["frame"])
        assert np.allclose(cam.matrix_world.translation, k["eye"], atol=1e-3)
        front = np.array(k["front"]) / np.linalg.norm(k["front"])
        assert np.dot(_front(cam), front) > 1 - 1e-5, k["frame"]
        q = np.array(cam.rotation_quaternion)
        if prev is not None:
            assert np.dot(q, prev) >= 0.0, "rotation flips before frame %d" % k["frame"]
        prev = q
    # Between keys the view turns smoothly: the mid-frame direction lies between the two fronts.
    a, b = keys[2], keys[3]
    scene.frame_set((a["frame"] + b["frame"]) // 2)
    mid = _front(cam)
    assert np.dot(mid, a["front"]) > 0.5 and np.dot(mid, b["front"]) > 0.5


def test_animation_render_writes_frames_and_performance_log(scene, tmp_path):
    bpy.ops.fractal_tracer.seed_animation(animation='MANDELBULB_PARAMETER', time_scale=0.001)
    scene.frame_start, scene.frame_end = 1, 3
    s = scene.fractal_tracer
    s.log_performance = True
    s.log_warmup = 1
    s.log_repeats = 3
    compat.set_image_format(scene.render.image_settings, 'PNG')
    scene.render.filepath = str(tmp_path / "anim_####")
    bpy.ops.render.render(animation=True)
    assert sorted(os.path.basename(p) for p in glob.glob(str(tmp_path / "anim_*.png"))) == [
        "anim_0001.png", "anim_0002.png", "anim_0003.png"]
    log = tmp_path / "fractal_tracer_perf_0001-0003.csv"
    rows = list(csv.DictReader(open(log)))
    assert [int(r["frame"]) for r in rows] == [1, 2, 3]
    for r in rows:
        assert int(r["repeats"]) == 3
        assert 1.0 < float(r["de_per_pixel"]) < 1000.0
        assert r["acceleration"] == "NONE"
        assert (int(r["width"]), int(r["height"])) == (64, 36)
        assert int(r["rounds"]) == 1  # Compact Rays off



@pytest.mark.parametrize("backend", ["COMPUTE", "FRAGMENT"])
def test_frames_per_fence_trace_the_same_frame_and_are_logged(scene, ft, tmp_path, backend):
    """Frames per Fence submits several traces before one wait: the frame is
    the one a single trace gives, and the log says how it was timed."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y = 64, 36
    s = scene.fractal_tracer
    s.backend = backend
    s.log_performance, s.log_repeats = True, 2
    scene.render.filepath = str(tmp_path / "f_####")
    logs = []
    for batch in (1, 5):
        s.log_batch = batch
        bpy.ops.render.render()
        logs.append(list(csv.DictReader(open(glob.glob(str(tmp_path / "fractal_tracer_perf_*.csv"))[0])))[-1])
        logs[-1]["passes"] = ft.engine.final.last_frame[2]
    assert [int(r["batch"]) for r in logs] == [1, 5]
    for name in ("colour", "geom", "info"):
        assert np.array_equal(logs[0]["passes"][name], logs[1]["passes"][name]), name
    if backend == 'FRAGMENT':
        return
    # A temporal cache (compute only) sees each frame once: batched only
    # where the batch is the same trace, a warm frame of a still camera.
    s.acceleration = 'TEMPORAL_CACHE'
    compat.set_image_format(scene.render.image_settings, 'BMP')
    scene.frame_start, scene.frame_end = 1, 3

    def job():
        for old in glob.glob(str(tmp_path / "fractal_tracer_perf_*.csv")):
            os.remove(old)
        bpy.ops.render.render(animation=True)
        log = list(csv.DictReader(open(glob.glob(str(tmp_path / "fractal_tracer_perf_*.csv"))[0])))
        return [int(r["batch"]) for r in log], ft.engine.final.last_frame[2]

    for mode in ('REPROJECT', 'SEED'):
        s.cache_mode = mode
        s.log_batch = 1
        single, single_passes = job()
        s.log_batch = 5
        batched, batched_passes = job()
        # The first frame is cold: traced once; the warm still frames are batched.
        assert single == [1, 1, 1] and batched == [1, 5, 5], mode
        for name in ("colour", "geom", "info"):
            assert np.array_equal(single_passes[name], batched_passes[name]), (mode, name)
    # A moving camera: each frame once, whatever the batch asks.
    cam = scene.camera
    for f in (1, 3):
        cam.location.x += 0.01
        cam.keyframe_insert("location", frame=f)
    assert job()[0] == [1, 1, 1]


def _render_chunk(blend, out_pattern, start, end, user):
    proc = subprocess.run(
        [sys.executable, os.path.join(ROOT, "tools", "render.py"), "--blend", blend, "-o", out_pattern,
         "--frames", str(start), str(end), "--user-dir", user],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]


def test_chunked_render_equals_single_run(scene, tmp_path):
    bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH', time_scale=0.01)
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    blend = str(tmp_path / "flight.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    user = str(tmp_path / "user")
    _render_chunk(blend, str(tmp_path / "single" / "f_####.exr"), 1, 4, user)
    _render_chunk(blend, str(tmp_path / "chunks" / "f_####.exr"), 1, 2, user)
    _render_chunk(blend, str(tmp_path / "chunks" / "f_####.exr"), 3, 4, user)
    for f in range(1, 5):
        a = read_exr_passes(str(tmp_path / "single" / ("f_%04d.exr" % f)))
        b = read_exr_passes(str(tmp_path / "chunks" / ("f_%04d.exr" % f)))
        assert np.array_equal(a["Combined"], b["Combined"]), f
    a1 = read_exr_passes(str(tmp_path / "single" / "f_0001.exr"))["Combined"]
    a4 = read_exr_passes(str(tmp_path / "single" / "f_0004.exr"))["Combined"]
    assert np.abs(a1 - a4).mean() > 0.01  # the camera moved


def test_clear_camera_path_keeps_flight_out_of_the_bulb(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    cam = scene.camera
    cam.rotation_mode = 'QUATERNION'
    for frame, x in ((1, -2.0), (41, 2.0)):  # straight through the bulb
        cam.location = (x, 0.05, 0.02)
        cam.keyframe_insert("location", frame=frame)
    clearance = 0.05
    result = bpy.ops.fractal_tracer.clear_camera_path(clearance=clearance, samples=16)
    assert result == {'FINISHED'}
    pts = []
    for f in range(1, 42):
        scene.frame_set(f)
        pts.append(np.array(cam.matrix_world.translation))
    d = ref.mandelbulb_de(np.array(pts))
    assert d.min() > 0.5 * clearance, "path still enters the surface: min DE %g" % d.min()
    scene.frame_set(1)
    assert np.allclose(cam.location, (-2.0, 0.05, 0.02), atol=1e-5)  # far keys untouched


def test_clear_camera_path_on_2d_fractal_is_an_error(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbrot_2d/default")
    scene.camera.keyframe_insert("location", frame=1)
    with pytest.raises(RuntimeError, match="no distance field"):
        bpy.ops.fractal_tracer.clear_camera_path()


def _formula_ids():
    import importlib
    return [f.id for f in importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()]


@pytest.mark.parametrize("fid", _formula_ids())
def test_every_formula_parameter_is_keyframable(scene, ft, fid):
    """Each numeric parameter of each registered formula keyed at its range's
    ends on frames 1 and 3: frame 2 holds a value between them (an F-curve
    drives the property) and the parameter block the shader reads changes
    with it. No render: the block is what a frame's trace is handed."""
    reg = ft.fractals.registry()
    formula = reg[fid]
    s = scene.fractal_tracer
    s.fractal = fid
    for p in formula.params:
        if p.type not in ('FLOAT', 'INT', 'VECTOR'):
            continue
        prop = formula.prop(p)
        lo, hi = p.extremes()
        setattr(s, prop, lo)
        s.keyframe_insert(prop, frame=1)
        setattr(s, prop, hi)
        s.keyframe_insert(prop, frame=3)
        blocks = []
        for frame in (1, 2, 3):
            scene.frame_set(frame)
            blocks.append(ft.fractals.pack(reg, formula, s))
        scene.frame_set(2)
        mid = getattr(s, prop)
        first = mid[0] if p.type == 'VECTOR' else mid
        lo0, hi0 = (lo[0], hi[0]) if p.type == 'VECTOR' else (lo, hi)
        assert min(lo0, hi0) <= first <= max(lo0, hi0), "%s at frame 2: %r" % (prop, mid)
        if p.type != 'INT':
            assert lo0 < first < hi0, "%s is not interpolated at frame 2: %r" % (prop, mid)
        assert blocks[0] != blocks[2], "%s: the parameter block does not follow the keys" % prop
        scene.animation_data_clear()  # the keys live on the scene; the next parameter starts unkeyed
