"""Render farms (farm/): the Open Job Description template run by the real
local runner (`openjd run`, openjd-cli), the Flamenco job type compiled under
Node and its tasks run as a worker runs them, and the check that fails a job
whose baked SDF is missing or stale. Workers here are Blender as a module
(farm/bpy-blender stands for `blender`). Chunked renders must equal one
single render of the same range bit for bit."""

import csv
import glob
import json
import os
import shutil
import subprocess
import sys

import bpy
import numpy as np
import pytest

from conftest import ROOT, needs_openvdb

TEMPLATE = os.path.join(ROOT, "farm", "fractal_tracer_render.yaml")
JOB_TYPE = os.path.join(ROOT, "farm", "flamenco", "fractal_tracer.js")
SHIM = os.path.join(ROOT, "farm", "bpy-blender")
OPENJD = os.path.join(os.path.dirname(sys.executable), "openjd")
ENV = dict(os.environ, FT_PYTHON=sys.executable)


def _flight(scene, tmp_path, name="flight.blend"):
    """The report's flythrough, 8 frames at 32x18, performance log on, PNG."""
    bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH', time_scale=0.01)
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    scene.frame_start, scene.frame_end = 1, 8
    scene.fractal_tracer.log_performance = True
    scene.fractal_tracer.render_samples = 2
    scene.render.image_settings.file_format = 'PNG'
    blend = str(tmp_path / name)
    bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
    return blend


def _openjd_run(blend, out, tmp_path, start=1, end=8, chunk=2):
    env = dict(ENV, FRACTAL_TRACER_USER_DIR=str(tmp_path / "worker"))
    return subprocess.run(
        [OPENJD, "run", TEMPLATE, "-p", "BlendFile=" + blend, "-p", "OutputPattern=" + out,
         "-p", "FrameStart=%d" % start, "-p", "FrameEnd=%d" % end, "-p", "ChunkSize=%d" % chunk,
         "-p", "Blender=" + SHIM, "-p", "MergedLog=" + str(tmp_path / "merged.csv")],
        capture_output=True, text=True, timeout=900, env=env, cwd=str(tmp_path))


def _single(blend, out, tmp_path, start=1, end=8):
    env = dict(ENV, FRACTAL_TRACER_USER_DIR=str(tmp_path / "worker"))
    proc = subprocess.run([SHIM, "-b", blend, "-o", out, "-s", str(start), "-e", str(end), "-a"],
                          capture_output=True, text=True, timeout=900, env=env)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]


def _pixels(path):
    img = bpy.data.images.load(path)
    try:
        px = np.empty(img.size[0] * img.size[1] * img.channels, np.float32)
        img.pixels.foreach_get(px)
        return px
    finally:
        bpy.data.images.remove(img)


def _same_frames(a_dir, b_dir, frames):
    for f in frames:
        a, b = _pixels(os.path.join(a_dir, "f_%04d.png" % f)), _pixels(os.path.join(b_dir, "f_%04d.png" % f))
        assert np.array_equal(a, b), "frame %d differs" % f


def test_template_passes_openjd_check():
    proc = subprocess.run([OPENJD, "check", TEMPLATE], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and "passes validation" in proc.stdout, proc.stdout + proc.stderr


def test_openjd_run_in_chunks_equals_one_render(scene, tmp_path):
    blend = _flight(scene, tmp_path)
    proc = _openjd_run(blend, str(tmp_path / "chunks" / "f_####.png"), tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
    # Check, four chunks of two frames, Collect.
    assert proc.stdout.count("ChunkStart(INT) =") == 4 and "farm check: ok" in proc.stdout, proc.stdout[-3000:]
    assert len(glob.glob(str(tmp_path / "chunks" / "fractal_tracer_perf_*.csv"))) == 4
    _single(blend, str(tmp_path / "single" / "f_####.png"), tmp_path)
    _same_frames(str(tmp_path / "chunks"), str(tmp_path / "single"), range(1, 9))
    rows = list(csv.DictReader(open(tmp_path / "merged.csv")))
    assert [int(r["frame"]) for r in rows] == list(range(1, 9))
    first = _pixels(str(tmp_path / "single" / "f_0001.png"))
    assert np.abs(first - _pixels(str(tmp_path / "single" / "f_0008.png"))).mean() > 0.01  # the camera moved


def test_a_missing_baked_sdf_fails_the_job_before_any_frame(scene, tmp_path):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y = 16, 9
    scene.frame_start, scene.frame_end = 1, 2
    s = scene.fractal_tracer
    s.acceleration = 'SDF'
    s.sdf_filepath = str(tmp_path / "never_baked.vdb")
    blend = str(tmp_path / "sdf.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
    proc = _openjd_run(blend, str(tmp_path / "out" / "f_####.png"), tmp_path, 1, 2, 1)
    assert proc.returncode != 0
    assert "never_baked.vdb" in proc.stdout and "cannot be read" in proc.stdout, proc.stdout[-3000:]
    assert "ChunkStart(INT)" not in proc.stdout  # no render task ran
    assert not glob.glob(str(tmp_path / "out" / "f_*.png"))


@needs_openvdb
def test_a_stale_baked_sdf_fails_the_job(scene, tmp_path):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y = 16, 9
    scene.frame_start, scene.frame_end = 1, 1
    s = scene.fractal_tracer
    s.sdf_levels = 5
    s.sdf_filepath = str(tmp_path / "bulb.vdb")
    assert bpy.ops.fractal_tracer.bake_sdf() == {'FINISHED'}
    s.acceleration = 'SDF'
    s.mandelbulb_power = 7.0  # the bake was of power 8
    blend = str(tmp_path / "stale.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
    proc = _openjd_run(blend, str(tmp_path / "out" / "f_####.png"), tmp_path, 1, 1, 1)
    assert proc.returncode != 0 and "is stale" in proc.stdout and "power" in proc.stdout.lower(), proc.stdout[-3000:]


def _flamenco(settings):
    node = shutil.which("node") or shutil.which("nodejs")
    assert node, "Node.js is needed (apt install nodejs; tools/setup.sh installs it)"
    proc = subprocess.run([node, os.path.join(ROOT, "tests", "flamenco_harness.js"), JOB_TYPE,
                           json.dumps(settings)], capture_output=True, text=True, timeout=60)
    return proc


@pytest.mark.parametrize("frames,size,chunks", [
    ("1-8", 2, [(1, 2), (3, 4), (5, 6), (7, 8)]),
    ("1-7", 3, [(1, 3), (4, 6), (7, 7)]),
    ("3, 5-10, 9", 3, [(3, 3), (5, 7), (8, 10)]),
    ("12", 4, [(12, 12)]),
])
def test_flamenco_chunks(frames, size, chunks, tmp_path):
    proc = _flamenco(dict(frames=frames, chunk_size=size, render_output_path="/o/f_####.png",
                          blendfile="/b.blend"))
    assert proc.returncode == 0, proc.stderr
    tasks = json.loads(proc.stdout)
    renders = [t for t in tasks if t["name"].startswith("render-")]
    got = [(int(t["commands"][0]["params"]["args"][3]), int(t["commands"][0]["params"]["args"][5])) for t in renders]
    assert got == chunks
    assert tasks[0]["name"] == "check-scene" and all(t["deps"] == ["check-scene"] for t in renders)
    assert tasks[-1]["name"] == "collect" and tasks[-1]["deps"] == [t["name"] for t in renders]


@pytest.mark.parametrize("settings,message", [
    (dict(frames="1-8", chunk_size=0), "chunk_size must be 1 or more"),
    (dict(frames="8-1", chunk_size=2), "ends before it starts"),
    (dict(frames="1-x", chunk_size=2), "cannot read '1-x'"),
])
def test_flamenco_refuses_bad_settings(settings, message):
    settings.update(render_output_path="/o/f_####.png", blendfile="/b.blend")
    proc = _flamenco(settings)
    assert proc.returncode == 3 and message in proc.stderr, proc.stderr


def test_flamenco_tasks_run_as_a_worker_equal_one_render(scene, tmp_path):
    """The job's tasks, run in order as a Flamenco worker runs them
    ({blender} = the module's stand-in), render what one run renders, and
    its collect task merges the chunks' logs."""
    blend = _flight(scene, tmp_path)
    out = str(tmp_path / "flamenco" / "f_####.png")
    proc = _flamenco(dict(frames="1-8", chunk_size=3, render_output_path=out, blendfile=blend))
    assert proc.returncode == 0, proc.stderr
    env = dict(ENV, FRACTAL_TRACER_USER_DIR=str(tmp_path / "worker"))
    for task in json.loads(proc.stdout):
        for cmd in task["commands"]:
            p = cmd["params"]
            # {blender}: the worker's Blender, here the module's stand-in.
            argv = ([SHIM, "-b", p["blendfile"]] + p["args"]) if cmd["type"] == "blender-render" \
                else [SHIM if p["exe"] == "{blender}" else p["exe"]] + p["args"]
            run = subprocess.run(argv, capture_output=True, text=True, timeout=900, env=env)
            assert run.returncode == 0, (task["name"], run.stdout[-2000:], run.stderr[-2000:])
    _single(blend, str(tmp_path / "single" / "f_####.png"), tmp_path)
    _same_frames(str(tmp_path / "flamenco"), str(tmp_path / "single"), range(1, 9))
    rows = list(csv.DictReader(open(tmp_path / "flamenco" / "fractal_tracer_perf.csv")))
    assert [int(r["frame"]) for r in rows] == list(range(1, 9))
