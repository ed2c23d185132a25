"""Temporal cache: converges on a still view to what NONE draws, never shows
a far surface through a near one under motion, invalidates on changes,
frees its buffers when switched off."""

import bpy
import numpy as np
import pytest

from helpers import apply_preset, artefact_rate, in_gpu_context, render_animation_frames, still_camera_frames

W, H = 80, 45
PIXEL_ANGLE = 1.0 / H  # the seed camera: half-height 1 at 2 units


def _job(scene, ft, acceleration, mode=None):
    s = scene.fractal_tracer
    s.acceleration = acceleration
    if mode:
        s.cache_mode = mode
    return render_animation_frames(scene, ft)


def _setup(scene, view, frames=6):
    scene.render.resolution_x, scene.render.resolution_y = W, H
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.fractal_tracer.float32_guard = True
    scene.frame_start, scene.frame_end = 1, frames


@pytest.mark.parametrize("mode", ["SEED", "REPROJECT"])
@pytest.mark.parametrize("view", ["mandelbulb/default", "hall_of_pillars/bottleneck_corridor"])
def test_still_view_converges_to_none(scene, ft, tmp_path, mode, view):
    _setup(scene, view)
    scene.render.filepath = str(tmp_path / "none_####")
    ref = _job(scene, ft, 'NONE')
    scene.render.filepath = str(tmp_path / "cache_####")
    cached = _job(scene, ft, 'TEMPORAL_CACHE', mode)
    assert cached[0][1].cache.endswith("cold")  # the first frame of a job starts cold
    assert all(c[1].cache.endswith("warm") for c in cached[1:])
    last_ref, last = ref[-1][2], cached[-1][2]
    rate = artefact_rate(last_ref, last, PIXEL_ANGLE)
    if mode == 'REPROJECT':
        assert rate == 0.0, "%.3f%% pixels differ from NONE" % (100 * rate)
        assert cached[-1][1].mean_evaluations <= 2.0
    else:
        assert rate <= 0.01  # the seed's rule underestimates by 0.9: it converges too
    full = ref[-1][1].mean_evaluations
    if mode == 'REPROJECT':
        assert cached[-1][1].mean_evaluations < 0.5 * full
    else:
        # The seed's rule alternates: a cheap frame, then its 0.9 x start makes
        # the kept distances disagree and pixels recast (as its tables show).
        assert np.mean([c[1].mean_evaluations for c in cached[4:]]) < full


def _slide(scene, start, end, frames):
    cam = scene.camera
    for f, loc in ((1, start), (frames, end)):
        cam.location = loc
        cam.keyframe_insert("location", frame=f)
    for fc in _fcurves(cam):
        for kp in fc.keyframe_points:
            kp.interpolation = 'LINEAR'


def _fcurves(ob):
    from bl_ext.user_default.fractal_tracer import compat
    return compat.fcurves(ob)


@pytest.mark.parametrize("secant", [False, True])
def test_near_surface_sliding_over_far_never_shows_through(scene, ft, tmp_path, secant):
    """Hall of Pillars, simple geometry: near pillar edges slide sideways over
    the far hall, 1.5 pixels a frame. REPROJECT must match NONE's hit mask
    and keep every near pixel near (with the secant finish too: its jumps
    start from the reprojected distance)."""
    _setup(scene, "hall_of_pillars/simple_geometry", frames=12)
    scene.fractal_tracer.secant_finish = secant
    eye = np.array(scene.camera.location)
    right = np.array(scene.camera.matrix_world.col[0][:3])
    _slide(scene, eye, eye + right * 0.6, 12)
    scene.render.filepath = str(tmp_path / "none_####")
    ref = _job(scene, ft, 'NONE')
    scene.render.filepath = str(tmp_path / "cache_####")
    cached = _job(scene, ft, 'TEMPORAL_CACHE', 'REPROJECT')
    assert sum(c[1].cache.endswith("warm") for c in cached) >= 8
    for (f, _s, r), (_f, stats, c) in zip(ref, cached):
        t_ref, t = r["info"][..., 1], c["info"][..., 1]
        # A far surface through a near one: the cached ray ends behind NONE's.
        through = (t - t_ref) > np.maximum(t_ref * PIXEL_ANGLE, 1e-6)
        assert not through.any(), "frame %d: %d pixels show a farther surface" % (f, through.sum())
        assert artefact_rate(r, c, PIXEL_ANGLE) <= 0.002
    saved = np.mean([c[1].mean_evaluations for c in cached[1:]])
    full = np.mean([r[1].mean_evaluations for r in ref[1:]])
    assert saved < full


def test_disoccluded_surface_is_not_skipped(scene, ft, tmp_path):
    """The seed's flythrough at 10x its speed, frames 40-44: pillars hidden
    last frame come into view in front of surfaces seen before. A start
    taken only because the skipped stretch lay inside the previous view
    jumps past them (2.7 % of the pixels by frame 44, growing, as each wrong
    distance is reprojected again); the empty-space test must keep the far
    surface from showing through."""
    bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH', time_scale=0.1)
    scene.render.resolution_x, scene.render.resolution_y = 160, 90
    scene.fractal_tracer.secant_finish = True
    scene.frame_start, scene.frame_end = 40, 44
    scene.render.filepath = str(tmp_path / "c_####")
    cached = _job(scene, ft, 'TEMPORAL_CACHE', 'REPROJECT')
    scene.fractal_tracer.secant_finish = False
    scene.render.filepath = str(tmp_path / "n_####")
    ref = _job(scene, ft, 'NONE')
    angle = 2.0 * np.tan(scene.camera.data.angle_y / 2.0) / 90
    assert all(c[1].cache.endswith("warm") for c in cached[1:])
    for (f, _s, r), (_f, _st, c) in zip(ref, cached):
        t_ref, t = r["info"][..., 1], c["info"][..., 1]
        both = (r["info"][..., 2] > 0) & (c["info"][..., 2] > 0)
        behind = both & ((t - t_ref) > np.maximum(t_ref * angle, 1e-6))
        assert behind.mean() <= 0.001, "frame %d: %.2f%% of pixels end behind" % (f, 100 * behind.mean())


def test_setting_change_invalidates(scene, ft, tmp_path):
    _setup(scene, "mandelbulb/default")
    s = scene.fractal_tracer
    s.mandelbulb_power = 8.0
    s.keyframe_insert("mandelbulb_power", frame=1)
    s.mandelbulb_power = 9.0
    s.keyframe_insert("mandelbulb_power", frame=4)
    for fc in _fcurves(scene):
        for kp in fc.keyframe_points:
            kp.interpolation = 'CONSTANT'
    scene.render.filepath = str(tmp_path / "c_####")
    cached = _job(scene, ft, 'TEMPORAL_CACHE', 'REPROJECT')
    states = [c[1].cache for c in cached]
    assert states == ["reproject cold", "reproject warm", "reproject warm",
                      "reproject cold", "reproject warm", "reproject warm"]
    scene.render.filepath = str(tmp_path / "n_####")
    ref = _job(scene, ft, 'NONE')
    assert artefact_rate(ref[3][2], cached[3][2], PIXEL_ANGLE) == 0.0


def test_switching_off_counts_no_cache_buffers(scene, ft, tmp_path):
    """The frame's own count of GPU bytes (FrameStats.gpu_bytes, kept by
    pipeline/temporal_cache.py) falls back to the passes alone and the frame
    reports no cache. Blender's gpu module does not say what it holds, so
    that the textures themselves are released is not measured here."""
    _setup(scene, "mandelbulb/default", frames=4)
    s = scene.fractal_tracer
    s.acceleration = 'TEMPORAL_CACHE'
    s.keyframe_insert("acceleration", frame=1)
    s.acceleration = 'NONE'
    s.keyframe_insert("acceleration", frame=3)
    scene.render.filepath = str(tmp_path / "c_####")
    frames = render_animation_frames(scene, ft)
    passes_bytes = W * H * 16 * 3
    assert frames[0][1].gpu_bytes > passes_bytes  # cache buffers allocated
    assert frames[2][1].gpu_bytes == passes_bytes  # and freed
    assert frames[2][1].cache is None


def test_resize_reallocates_cold(scene, ft):
    _setup(scene, "mandelbulb/default")
    scene.fractal_tracer.acceleration = 'TEMPORAL_CACHE'
    scene.fractal_tracer.cache_mode = 'REPROJECT'
    camera = ft.sync.camera

    def run(depsgraph):
        core = ft.pipeline.core.DrawCore()
        out = []
        for w, h in ((W, H), (W, H), (W // 2, H // 2), (W // 2, H // 2)):
            view = camera.view_from_scene_camera(scene, depsgraph, w, h)
            st = core.trace(ft.sync.read(scene), view)
            out.append((st.width, st.cache, core.cache.size))
        core.free()
        return out

    got = in_gpu_context(scene, run)
    assert [g[0] for g in got] == [W, W, W // 2, W // 2]
    assert [g[1] for g in got] == ["reproject cold", "reproject warm", "reproject cold", "reproject warm"]
    assert got[2][2] == (W // 2, H // 2)


ALL_FORMULAS = [f.id for f in __import__("conftest").FT.fractals.registry() if f.is_3d]
PRESETS = [("Draft", False), ("Preview", False), ("Final", False), ("MSc Report", False), ("Reference", False),
           ("MSc Report", True), ("Final", True)]


def _later(fid):
    """A later library formula (a transcribed published reference only)."""
    import formula_reference as fref
    import outside_reference as outside
    return fid in outside.OURS and fid not in fref.DE


# Every preset on the formulas of the MSc report and docs/formulas.md; a
# later library formula (the cache does not know one formula from another:
# what differs is the DE it re-evaluates) takes the viewport's Draft and
# Final with the Secant Finish, the cases that exercise the most of the
# cache's rules, so the suite grows by two renders a formula, not seven.
CASES = [(fid, preset, secant) for fid in ALL_FORMULAS for preset, secant in PRESETS
         if not _later(fid) or (preset, secant) in (("Draft", False), ("Final", True))]


@pytest.mark.parametrize("fid,preset,secant", CASES)
def test_still_camera_is_exact_under_every_preset(scene, ft, fid, preset, secant):
    """A still camera's warm frames equal the uncached trace bit for bit in
    hit/miss and within float32 rounding in depth, for every formula and
    every shipped preset (Refine Steps, the pixel epsilon, the guard), with
    and without the Secant Finish.
    Misses' distances (past the view distance, never drawn) and rays out of
    Max Steps (thousands of float32 steps in the Mandelbox's fuzz, which
    the cached and plain variants round differently) are not compared."""
    formula = ft.fractals.registry()[fid]
    bpy.ops.fractal_tracer.gallery_view(view=formula.view_keys()[0])
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    apply_preset(preset)
    scene.fractal_tracer.secant_finish = secant  # with an absolute epsilon too: a secant hit is settled where it landed
    plain, frames = still_camera_frames(scene, ft)
    assert frames[-1][1].cache.endswith("warm")
    hit = plain["info"][..., 2] > 0
    converged = plain["info"][..., 2] == 1
    for _f, _stats, passes in frames:
        assert np.array_equal(passes["info"][..., 2] > 0, hit)
        assert np.allclose(passes["info"][..., 1][converged], plain["info"][..., 1][converged], rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("preset", ["MSc Report", "Final"])
@pytest.mark.parametrize("view", ["mandelbulb/default", "hall_of_pillars/default", "menger/overview"])
def test_a_still_lit_frame_reuses_its_normals(scene, ft, view, preset):
    """A still camera's warm Lit frame takes each hit's normal from last
    frame (the restart finds the same hit): the same normals and colours as
    the uncached trace, at about one DE evaluation a pixel instead of five
    on its hits. Shadows and DE occlusion off: they are lighting, traced
    every frame."""
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    apply_preset(preset)
    s = scene.fractal_tracer
    s.shading, s.soft_shadows, s.de_ao = 'LIT', False, False
    plain, frames = still_camera_frames(scene, ft)
    hit = plain["info"][..., 2] == 1
    assert hit.mean() > 0.05
    for _f, stats, passes in frames[1:]:
        assert stats.cache.endswith("warm")
        assert np.array_equal(passes["geom"][..., :3][hit], plain["geom"][..., :3][hit])
        assert np.allclose(passes["colour"][hit], plain["colour"][hit], atol=1e-6)
        assert stats.mean_evaluations <= 1.05, "%.2f DE evaluations a pixel on a still warm Lit frame" % (
            stats.mean_evaluations)
    assert float(plain["info"][..., 0][hit].mean()) >= 5.0
