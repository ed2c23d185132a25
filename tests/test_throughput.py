"""Issue 42, the main job at GPU speed: render samples accumulated on the
GPU equal the CPU mean of the per-sample passes, the per-sample parameter
block equals a full build, the ColorRamp follows its edits, the
performance log's columns add up to the frame's wall time, and a
cancelled render stops within one sample. (Speed itself is measured by
`python -m bench throughput`, never asserted here.)"""

import ast
import csv
import glob
import os
import time

import bpy
import numpy as np
import pytest

from conftest import ROOT
from helpers import in_gpu_context


def _view(ft, scene):
    return ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(),
                                                   scene.render.resolution_x, scene.render.resolution_y)


def test_sample_block_equals_a_full_build(ft, scene):
    """Block.for_view repacks a sample's fields only; the bytes are build()'s
    (Lit with a scene Sun: the suns turn per sample; a pixel epsilon: the
    bounding ball follows the eye on the lens)."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.shading = 'LIT'
    s.epsilon_mode = 'PIXEL'
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    scene.collection.objects.link(sun)
    sun.data.angle = 0.2
    e, p = ft.pipeline.samples, ft.pipeline.params
    view = _view(ft, scene)
    lens = e.Lens(radius=0.05, focus=2.0, blades=5, rotation=0.3)
    desc = e.uncached(ft.sync.read(scene))
    settings, lights = desc.settings, desc.lights
    block = p.Block(settings, view, need_normals=True, lights=lights)
    for k in (0, 1, 2, 7, 15):
        v = e.sample_view(view, k, lens)
        assert block.for_view(v) == p.build(settings, v, need_normals=True, lights=lights), k


def test_colour_ramp_is_sampled_again_when_edited(ft, scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    bpy.ops.fractal_tracer.new_gradient()
    s.colour = 'TRAP_POINT'
    c = ft.sync.gradient
    before = c.samples(s.gradient)
    ramp = c.ramp_node(s.gradient).color_ramp
    ramp.elements[0].color = (1.0, 0.0, 0.0, 1.0)
    after = c.samples(s.gradient)
    assert after != before
    assert np.allclose(after[0], (1.0, 0.0, 0.0, 1.0))
    assert np.allclose(after, [tuple(ramp.evaluate(i / 63)) for i in range(64)])
    ramp.interpolation = 'CONSTANT'
    assert np.allclose(c.samples(s.gradient), [tuple(ramp.evaluate(i / 63)) for i in range(64)])
    assert ft.sync.read(scene).settings.gradient_samples == c.samples(s.gradient)


def test_gpu_running_mean_equals_the_cpu_mean_of_the_samples(ft, scene):
    """Combined and the light passes of an 8-sample frame (accumulated on the
    GPU in float32) against the float64 mean of the same 8 samples traced
    one by one and read back: equal within float32 rounding."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.shading = 'LIT'
    n = 8
    s.render_samples = n
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    layer = scene.view_layers[0]
    layer.use_pass_ambient_occlusion = True
    layer.use_pass_mist = True
    cam = scene.camera.data
    cam.dof.use_dof, cam.dof.focus_distance, cam.dof.aperture_fstop = True, 2.0, 2.0
    bpy.ops.render.render()
    passes = ft.engine.final.last_frame[2]
    view = _view(ft, scene)
    lens = ft.sync.camera.lens_from_camera(scene.camera)
    desc = ft.sync.read(scene)
    samples = ft.pipeline.samples
    colour = np.zeros((27, 48, 4))
    light = np.zeros((27, 48, 4))

    # In a render's GPU context, as the engine traces (outside one, GL
    # objects of another context were left for the next render: a segfault
    # in the order of seed 719383276, poisoned).
    def run(_depsgraph):
        for k in range(n):
            core = ft.pipeline.core.DrawCore()
            try:
                core.trace(samples.uncached(desc) if k else desc, samples.sample_view(view, k, lens),
                           light_pass=True)
                colour[...] += core.read_pass('colour')
                light[...] += core.read_pass('light')
            finally:
                core.free()
    in_gpu_context(scene, run)
    colour /= n
    light /= n
    assert np.std(colour[..., :3]) > 0.05  # a picture, not a flat frame
    scale = 8 * np.finfo(np.float32).eps  # a few roundings of the running mean
    assert np.abs(passes['colour'] - colour).max() <= scale * max(1.0, np.abs(colour).max())
    assert np.abs(passes['light'] - light).max() <= scale * max(1.0, np.abs(light).max())


def test_log_columns_add_up_to_the_frame_wall(ft, scene, tmp_path):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.render_samples = 4
    s.log_performance = True
    scene.render.filepath = str(tmp_path / "f_####")
    scene.frame_start, scene.frame_end = 1, 4
    # Once first: the process's first render sets up Blender's GPU context and
    # this formula's shaders before any frame's clock starts (0.2 s on an H200
    # when the suite ran in an order that put this test first).
    s.log_performance = False
    bpy.ops.render.render()
    s.log_performance = True
    t0 = time.perf_counter()
    bpy.ops.render.render(animation=True)
    job = time.perf_counter() - t0
    rows = list(csv.DictReader(open(glob.glob(str(tmp_path / "fractal_tracer_perf_*.csv"))[0])))
    assert [int(r["frame"]) for r in rows] == [1, 2, 3, 4]
    for r in rows:
        wall = float(r["wall_ms"])
        parts = [float(r[k]) for k in ("gpu_ms", "readback_ms", "setup_ms", "blender_ms")]
        assert min(parts) >= 0.0 and float(r["gpu_ms"]) > 0.0
        assert abs(sum(parts) - wall) <= 0.1 * wall, r
    # The rows account for the job: its wall time outside the frames is Blender's start of the job and
    # its last write, a few ms whatever the frames cost (an H200's 17 ms job left 1.9 ms outside).
    total = sum(float(r["wall_ms"]) for r in rows) / 1000.0
    assert min(0.9 * job, job - 0.005) <= total <= job, (total, job)
    info = ft.engine.final.last_frame[2]["info"]
    assert float(rows[-1]["warp_de"]) == pytest.approx(ft.pipeline.metrics.warp_de(info[..., 0]), abs=1e-4)
    assert float(rows[-1]["warp_de"]) >= float(rows[-1]["de_per_pixel"])


def test_a_cancelled_render_stops_within_one_sample(ft, scene, monkeypatch):
    """engine.test_break() is asked before every sample: once it says
    cancel, no further sample is traced."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.fractal_tracer.render_samples = 16
    final = ft.engine.final
    asked, traced = [0], [0]

    def cancelled(engine):
        asked[0] += 1
        return asked[0] >= 4  # the check after sample 0's trace, then before samples 1, 2, 3

    original = ft.pipeline.core.DrawCore.trace_sample

    def trace_sample(self, chain, view):
        traced[0] += 1
        return original(self, chain, view)
    monkeypatch.setattr(final, "cancelled", cancelled)
    monkeypatch.setattr(ft.pipeline.core.DrawCore, "trace_sample", trace_sample)
    final.last_frame = None
    bpy.ops.render.render()
    assert asked[0] == 4 and traced[0] == 2
    assert final.last_frame is None  # the frame was not finished


def test_no_import_circle_between_lighting_samples_and_params():
    """Issue 41: pipeline/lighting.py -> samples.py -> params.py -> lighting.py
    was a circle (imports inside functions count too)."""
    engine = os.path.join(ROOT, "engine")
    graph = {}
    for path in glob.glob(os.path.join(engine, "*.py")):
        name = os.path.splitext(os.path.basename(path))[0]
        deps = set()
        for node in ast.walk(ast.parse(open(path).read())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                if node.module:
                    deps.add(node.module.split(".")[0])
                else:
                    deps.update(a.name for a in node.names)
        graph[name] = deps

    def reaches(start, goal, seen=()):
        return any(d == goal or (d not in seen and reaches(d, goal, seen + (d,))) for d in graph.get(start, ()))
    for name in ("lighting", "samples", "params"):
        assert not reaches(name, name), name


def test_stats_from_gpu_sums_equal_the_read_info_pass(ft, scene):
    """trace(read_info='steps'), a final frame's path: the mean DE count and
    the ray counts from the GPU's tile sums equal numpy's over the whole
    info pass read back, and its Steps image is that pass's x, bit for bit.
    The view has hits, misses and (Max Steps 12) rays out of steps; 333x187
    leaves partial 16x16 tiles at the top and right edges."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.max_steps = 12
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 333, 187, 100
    view = _view(ft, scene)
    desc = ft.sync.read(scene)

    def run(_depsgraph):  # in a render's GPU context, as the engine traces
        core = ft.pipeline.core.DrawCore()
        try:
            full = core.trace(desc, view, read_info=True)
            info = core.take_info()
            sums = core.trace(desc, view, read_info='steps')
            return full, info, sums, core.take_steps()
        finally:
            core.free()
    full, info, sums, steps = in_gpu_context(scene, run)
    status = info[..., 2].astype(np.int64)
    expected = (status.size, int((status > 0).sum()), int((status == 2).sum()))
    assert 0 < expected[2] < expected[1] < expected[0], "the view must have misses, hits and rays out of steps"
    assert full.counts == expected
    assert sums.counts == expected
    assert sums.mean_evaluations == pytest.approx(float(info[..., 0].astype(np.float64).mean()), rel=1e-12)
    assert steps.shape == info.shape[:2] and steps.flags.c_contiguous
    assert np.array_equal(steps, info[..., 0])


def test_a_frame_not_kept_writes_the_same_steps_pass(ft, scene, tmp_path):
    """A user's render (no frame kept: the Steps pass read alone, the stats
    from the GPU's sums) writes the same passes as one that reads the whole
    info pass (the tests' and benches' kept frame)."""
    from helpers import render_passes
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 96, 64, 100
    scene.view_layers[0].use_pass_z = True
    scene.render.filepath = str(tmp_path / "x")
    kept = render_passes(scene, "kept")
    was = ft.pipeline.options.current
    ft.pipeline.options.current = ft.pipeline.options.TraceOptions(keep_last_frame=False)
    try:
        user = render_passes(scene, "user")
    finally:
        ft.pipeline.options.current = was
    assert (kept["Steps"] > 0).any()
    for name in ("Combined", "Depth", "Steps"):
        assert np.array_equal(kept[name], user[name]), name
