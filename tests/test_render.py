"""Final renders through Blender: each fractal, passes in the EXR, cameras,
keyframes and drivers evaluated per frame, errors reported cleanly."""

import math

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from helpers import hit_mask, render_passes


@pytest.mark.parametrize("view", ["mandelbulb/default", "hall_of_pillars/default", "mandelbrot_2d/default"])
@pytest.mark.parametrize("backend", ["COMPUTE", "FRAGMENT"])
def test_each_fractal_renders(scene, view, backend):
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.fractal_tracer.backend = backend
    p = render_passes(scene)
    rgb = p["Combined"][..., :3]
    assert np.isfinite(rgb).all()
    assert rgb.std() > 0.02, "image is flat"
    assert (p["Steps"][..., 0] >= 1).mean() > 0.5


def test_compute_and_fragment_trace_the_same(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/bottleneck")
    scene.view_layers[0].use_pass_z = True
    scene.fractal_tracer.backend = 'COMPUTE'
    a = render_passes(scene, "compute")
    scene.fractal_tracer.backend = 'FRAGMENT'
    b = render_passes(scene, "fragment")
    assert (hit_mask(a) == hit_mask(b)).mean() > 0.995
    assert np.allclose(a["Combined"], b["Combined"], atol=1e-3)


def test_passes_in_multilayer_exr(scene):
    vl = scene.view_layers[0]
    vl.use_pass_z = True
    vl.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    p = render_passes(scene)
    assert {"Combined", "Depth", "Normal", "Steps"} <= set(p)
    depth = p["Depth"][..., 0]
    hit = depth < 1e9
    assert 0.1 < hit.mean() < 0.9
    assert np.all(depth[~hit] == np.float32(1e10)), "misses are 1e10 as in Cycles"
    # Mandelbulb default: the eye is ~2.7 from the origin; the bulb's radius ~1.2.
    assert 1.0 < depth[hit].min() and depth[hit].max() < 4.0
    n = np.linalg.norm(p["Normal"][hit], axis=-1)
    assert np.allclose(n, 1.0, atol=1e-3)
    assert np.all(p["Normal"][~hit] == 0.0)
    # Normals face the camera.
    cam = scene.camera.matrix_world
    fwd = -np.array(cam.col[2][:3])
    assert (p["Normal"][hit] @ fwd < 0.2).mean() > 0.95


def test_steps_pass_without_depth(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    p = render_passes(scene)
    assert "Depth" not in p and "Steps" in p


def test_orthographic_camera_matches_cpu_reference(scene):
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    cam = scene.camera
    cam.data.type = 'ORTHO'
    cam.data.ortho_scale = 3.0
    cam.data.sensor_fit = 'AUTO'
    cam.data.clip_start = 0.0
    eye = np.array(cam.matrix_world.translation)
    front = -np.array(cam.matrix_world.col[2][:3])
    p = render_passes(scene)
    W, H = scene.render.resolution_x, scene.render.resolution_y
    o, d, f = ref.ortho_rays(eye, front, W, H, 3.0)
    t, hit, _ = ref.sphere_trace(ref.mandelbulb_de, o, d)
    cpu_hit = hit.reshape(H, W)
    assert 0.1 < cpu_hit.mean() < 0.9
    assert (hit_mask(p) == cpu_hit).mean() >= 0.98
    both = hit_mask(p) & cpu_hit
    assert (np.abs(p["Depth"][..., 0] - t.reshape(H, W))[both] < 3.0 / W).mean() > 0.97


def test_lens_shift_translates_the_image(scene):
    scene.render.resolution_x, scene.render.resolution_y = 80, 40
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    cam = scene.camera.data
    cam.sensor_fit = 'HORIZONTAL'
    a = render_passes(scene, "unshifted")["Combined"]
    cam.shift_x = 0.25  # a quarter of the width: 20 pixels
    b = render_passes(scene, "shifted")["Combined"]
    assert np.abs(b[:, :60] - a[:, 20:]).max() < 1e-2
    assert np.abs(b - a).max() > 0.1


def test_resolution_percentage(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_percentage = 50
    p = render_passes(scene)
    assert p["Combined"].shape[:2] == (18, 32)


def test_keyframed_parameter_is_evaluated_per_frame(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.mandelbulb_power = 8.0
    s.keyframe_insert("mandelbulb_power", frame=1)
    s.mandelbulb_power = 3.0
    s.keyframe_insert("mandelbulb_power", frame=10)
    scene.frame_set(1)
    a = render_passes(scene, "f1")["Combined"]
    scene.frame_set(10)
    b = render_passes(scene, "f10")["Combined"]
    assert np.abs(a - b).mean() > 0.01, "keyframed power did not change the image"
    # The frame-10 render equals an unanimated render at power 3.
    scene.animation_data_clear()
    s.mandelbulb_power = 3.0
    c = render_passes(scene, "static")["Combined"]
    assert np.allclose(b, c, atol=1e-5)


def test_driver_drives_a_setting(scene):
    bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/simple_geometry")
    fc = scene.driver_add("fractal_tracer.pillars_fold")
    fc.driver.type = 'SCRIPTED'
    fc.driver.expression = "1.6 + frame * 0.1"  # a simple expression: no Python needed
    scene.frame_set(2)
    assert math.isclose(scene.fractal_tracer.pillars_fold, 1.8, abs_tol=1e-5)
    a = render_passes(scene, "d2")["Combined"]
    scene.frame_set(6)
    b = render_passes(scene, "d6")["Combined"]
    assert np.abs(a - b).mean() > 0.01


def test_scene_without_camera_is_a_clear_error(scene):
    assert scene.camera is None
    # Blender refuses before render(); our own check (sync.camera) says the same.
    with pytest.raises(RuntimeError, match="no (active )?camera"):
        render_passes(scene)


def test_panoramic_camera_is_a_clear_error(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.camera.data.type = 'PANO'
    with pytest.raises(RuntimeError, match="Panoramic"):
        render_passes(scene)


def test_zero_size_viewport_region_draws_nothing(ft):
    from types import SimpleNamespace
    vp = ft.engine.viewport.ViewportRender()
    ctx = SimpleNamespace(region=SimpleNamespace(width=0, height=37))
    assert vp.draw(engine=None, context=ctx, depsgraph=None) is None
    assert vp.core.colour_texture is None


def test_viewport_stats_from_gpu_tile_sums_match_full_readback(scene, ft):
    """view_draw takes its mean DE evaluations from per-tile sums on the GPU;
    they equal the mean of the whole info pass read back."""
    from helpers import in_gpu_context
    bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/default")
    camera = ft.sync.camera

    def run(depsgraph):
        core = ft.pipeline.core.DrawCore()
        view = camera.view_from_scene_camera(scene, depsgraph, 83, 41)  # not multiples of 16
        full = core.trace(ft.sync.read(scene), view).mean_evaluations
        tiles = core.trace(ft.sync.read(scene), view, read_info=False).mean_evaluations
        core.free()
        return full, tiles

    full, tiles = in_gpu_context(scene, run)
    assert full > 10.0
    assert tiles == pytest.approx(full, rel=1e-5)


def test_no_frame_outlives_its_render_by_default(scene, ft):
    """The product keeps no frame data in a module after a render; the
    tests and benchmarks ask for the last frame explicitly."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    with ft.pipeline.options.using(keep_last_frame=False):
        bpy.ops.render.render()
        assert ft.engine.final.last_frame is None
    bpy.ops.render.render()
    assert ft.engine.final.last_frame is not None


def test_a_resolution_the_gpu_cannot_hold_is_tiled_or_refused(scene, ft):
    """Wider than the GPU's largest texture: a final frame is traced in tiles
    (a thin strip keeps the test's memory small); where it cannot be tiled
    (the temporal cache needs the whole frame) it is refused before
    allocating, with the size and the limit."""
    from helpers import in_gpu_context
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    limit = in_gpu_context(scene, lambda _dg: __import__("gpu").capabilities.max_texture_size_get())
    scene.render.resolution_x, scene.render.resolution_y = limit + 8, 4
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].tiles > 1
    scene.fractal_tracer.acceleration = 'TEMPORAL_CACHE'
    with pytest.raises(RuntimeError, match=r"larger than this GPU's largest image \(%d pixels a side\)" % limit):
        bpy.ops.render.render()


def test_tiled_frame_equals_the_whole_frame(scene, ft):
    """Past options.tile_size a final frame is traced and written tile by
    tile (memory): the same rays, the same image."""
    vl = scene.view_layers[0]
    vl.use_pass_z = vl.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.fractal_tracer.shading = 'LIT'
    whole = render_passes(scene, "whole")
    with ft.pipeline.options.using(tile_size=24):  # 64x36: 3 x 2 tiles, uneven at the edges
        tiled = render_passes(scene, "tiled")
    assert np.array_equal(hit_mask(whole), hit_mask(tiled))
    assert (whole["Steps"] == tiled["Steps"]).mean() > 0.995
    both = hit_mask(whole)
    assert np.allclose(whole["Depth"][..., 0][both], tiled["Depth"][..., 0][both], rtol=1e-4)
    # A ray's direction may differ in its last bit (the tile's frustum), and
    # a step more or less shifts the step occlusion by 1/Max Steps.
    diff = np.abs(whole["Combined"] - tiled["Combined"])
    assert diff.mean() < 1e-4 and diff.max() < 0.01
