"""Compute rounds (pipeline/rounds.py): a frame traced in rounds that pack the
rays still going changes the order of the work on the GPU, never what a ray
does. Every pass of every pixel equals the one-pass trace's, bit for bit."""

import bpy
import numpy as np
import pytest

import loop_cases
from conftest import needs_openvdb
from helpers import apply_preset


@pytest.fixture
def rounds(ft):
    yield ft.pipeline.rounds


def _trace(ft, scene, budgets):
    scene.fractal_tracer.compact_rays = bool(budgets)
    with ft.pipeline.options.using(**({"round_budgets": budgets} if budgets else {})):
        bpy.ops.render.render()
    _frame, stats, passes = ft.engine.final.last_frame
    return stats, {k: v.copy() for k, v in passes.items()}


@pytest.mark.parametrize("view, preset, acceleration", [
    ("mandelbulb/default", "MSc Report", 'NONE'),
    ("hall_of_pillars/default", "MSc Report", 'SECANT_LIT'),  # secant finish, normals
    # Refine Steps (256): a refinement longer than a round pauses and resumes
    ("hall_of_pillars/default", "Final", 'NONE'),
    pytest.param("mandelbulb/default", "Final", 'SDF', marks=needs_openvdb),  # pixel epsilon
])
def test_rounds_trace_exactly_what_one_pass_traces(scene, ft, rounds, tmp_path, view, preset, acceleration):
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.render.resolution_x, scene.render.resolution_y = 96, 54
    apply_preset(preset)
    s = scene.fractal_tracer
    if preset == "Final":
        # Final's own rules (the Mandelbulb's Final preset takes its MSc
        # rules): the pixel epsilon and Refine Steps are what rounds pause.
        for k, v in loop_cases.RULES["Final"].items():
            setattr(s, k, v)
    if acceleration == 'SECANT_LIT':
        s.secant_finish = True
        s.shading = 'LIT'
    elif acceleration != 'NONE':
        s.sdf_levels = 6
        s.sdf_filepath = str(tmp_path / "bulb.vdb")
        assert bpy.ops.fractal_tracer.bake_sdf() == {'FINISHED'}
        s.acceleration = 'SDF'
    one_stats, one = _trace(ft, scene, ())
    # Short rounds of uneven length: rays go through many lists and stop
    # at every kind of step (first, converging, mid-secant).
    budgets = (1, 2, 1, 3, 5, 2, 7, 3, 11)
    many_stats, many = _trace(ft, scene, budgets)
    assert one_stats.rounds == 1 and many_stats.rounds == len(budgets) + 1
    if acceleration.startswith('SDF'):
        assert many_stats.sdf == "on"
    steps = one["info"][..., 0]
    assert (steps > 4).mean() > 0.2, "too few rays outlast the rounds to test them"
    for name in one:
        assert np.array_equal(one[name], many[name]), "%s pass differs in %d pixels" % (
            name, int((one[name] != many[name]).any(axis=-1).sum()))
    assert many_stats.mean_evaluations == one_stats.mean_evaluations


def test_rounds_only_where_they_apply(scene, ft, rounds):
    """Rounds when Compact Rays is on; the fragment backend, the temporal
    cache and the 2D Mandelbrot trace in one pass all the same."""
    with ft.pipeline.options.using(round_budgets=(4, 4)):
        _only_where_they_apply(scene, ft)


def _only_where_they_apply(scene, ft):
    s = scene.fractal_tracer
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].rounds == 1, "Compact Rays is off by default"
    s.compact_rays = True
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].rounds == 3
    for change in (dict(backend='FRAGMENT'), dict(acceleration='TEMPORAL_CACHE'), dict(fractal='MANDELBROT')):
        bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
        for k, v in change.items():
            setattr(s, k, v)
        bpy.ops.render.render()
        assert ft.engine.final.last_frame[1].rounds == 1, change


def test_rounds_fall_back_to_one_pass_where_the_lists_do_not_fit(scene, ft, rounds):
    """The lists take 2 x height rows: past the GPU's largest texture the
    frame is traced in one pass, not refused."""
    s = scene.fractal_tracer
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s.compact_rays = True
    scene.render.resolution_x, scene.render.resolution_y = 8, 64
    bpy.ops.render.render()
    assert ft.engine.final.last_frame[1].rounds > 1
    limit = ft.pipeline.rounds.max_texture_size
    scene.render.resolution_y = limit // 2 + 8
    with ft.pipeline.options.using(tile_size=limit):  # one whole frame, not tiles
        bpy.ops.render.render()
    _frame, stats, passes = ft.engine.final.last_frame
    assert stats.rounds == 1 and stats.height == limit // 2 + 8
    assert (passes["info"][..., 2] == 1).mean() > 0.05


def test_round_budgets_parse(ft):
    parse = ft.pipeline.rounds.parse
    assert parse("off") == () and parse("8,4, 4") == (8, 4, 4)
    with pytest.raises(ValueError, match="positive"):
        parse("4,0")


def _slide_over_pillars(scene):
    """Hall of Pillars, simple geometry: near pillar edges slide sideways
    over the far hall, about 1.5 pixels a frame (starts that hit at once)."""
    bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/simple_geometry")
    cam = scene.camera
    eye = np.array(cam.location)
    right = np.array(cam.matrix_world.col[0][:3])
    for f, loc in ((1, eye), (12, eye + right * 0.6)):
        cam.location = loc
        cam.keyframe_insert("location", frame=f)
    scene.frame_start, scene.frame_end = 1, 5


def _flythrough(scene):
    """The seed's flythrough at 10x, frames 40-43: pillars come into view
    (pixels with no start)."""
    bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH', time_scale=0.1)
    scene.frame_start, scene.frame_end = 40, 43


@pytest.mark.parametrize("shading", ['SEED', 'LIT'])
@pytest.mark.parametrize("motion,margin", [(_slide_over_pillars, 0.0), (_flythrough, 2.0)], ids=["slide", "flythrough"])
def test_a_moving_cache_in_rounds_traces_what_its_cold_pass_traced(scene, ft, shading, motion, margin):
    """REPROJECT under motion with Compact Rays: the rounds take the cold
    pass's place (its deferred rays start from the camera in the first
    round, a start that hit at once is traced again from there) and every
    moving frame is the two-pass cache's: Seed shading bit for bit, Lit too
    but for the DE evaluations a start that hit at once no longer shades
    before it is traced again. The slide with no Margin: starts on last
    frame's hits, many of which hit at once."""
    from helpers import render_animation_frames
    motion(scene)
    scene.fractal_tracer.reproject_margin = margin
    scene.render.resolution_x, scene.render.resolution_y = 96, 54
    s = scene.fractal_tracer
    s.shading = shading
    s.acceleration, s.cache_mode = 'TEMPORAL_CACHE', 'REPROJECT'
    s.compact_rays = False
    two_pass = render_animation_frames(scene, ft)
    s.compact_rays = True
    with ft.pipeline.options.using(round_budgets=(1, 2, 1, 3, 5)):
        rounds = render_animation_frames(scene, ft)
    assert [st.rounds for _f, st, _p in rounds][1:] == [6] * (len(rounds) - 1), "moving frames not in rounds"
    again = 0
    for (f, _a, one), (_f, _b, many) in zip(two_pass[1:], rounds[1:]):
        for name in one:
            if shading == 'LIT' and name == 'info':
                assert np.array_equal(one[name][..., 1:], many[name][..., 1:]), "frame %d" % f
                assert (many[name][..., 0] <= one[name][..., 0]).all(), "frame %d" % f
                again += int((many[name][..., 0] < one[name][..., 0]).sum())
                continue
            assert np.array_equal(one[name], many[name]), "frame %d: %s differs in %d pixels" % (
                f, name, int((one[name] != many[name]).any(axis=-1).sum()))
    if shading == 'LIT' and margin == 0.0:
        assert again > 0, "no start hit at once: the rounds' second trace went untested"
