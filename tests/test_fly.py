"""Fractal Fly (ui/fly_speed.py, ui/fly.py): the speed follows the distance to
the surface and no step enters the fractal, checked with the tests' own
float64 DEs (cpu_reference), not the flight's. The modal operator itself runs
in the real-UI stage (tests/ui/viewport_check.py), which needs a window."""

import importlib

import bpy
import numpy as np
import pytest

import cpu_reference as ref


def _flight(ft, scene, view, speed=1.0):
    bpy.ops.fractal_tracer.gallery_view(view=view)
    from importlib import import_module
    ui_fly = import_module(ft.__name__ + ".ui.fly")
    return ft.ui.fly_speed.Flight(scene.camera.matrix_world, ui_fly._surface_distance(scene.fractal_tracer), speed)


def _reference_de(scene):
    s = scene.fractal_tracer
    if s.fractal == 'MANDELBULB':
        return lambda p: ref.mandelbulb_de(np.array([p]), s.mandelbulb_power, s.mandelbulb_iterations,
                                           s.mandelbulb_escape_radius)[0]
    return lambda p: ref.pillars_de(np.array([p]), s.pillars_fold, s.pillars_iterations)[0]


@pytest.mark.parametrize("view", ["mandelbulb/default", "hall_of_pillars/default"])
def test_speed_is_speed_times_distance_and_slows_near_the_surface(ft, scene, view):
    f = _flight(ft, scene, view, speed=1.0)
    de = _reference_de(scene)
    dt = 1.0 / 60.0
    d0 = de(tuple(f.eye))
    for _ in range(120):  # W held for two seconds
        d = de(tuple(f.eye))
        step = f.advance({'W'}, dt)
        assert step == pytest.approx(min(d * dt, 0.5 * d), rel=1e-6)
        assert de(tuple(f.eye)) > 0.0
    if view.startswith("mandelbulb"):
        # Flying at the bulb: the gap shrinks, the surface is never reached,
        # and two seconds cover less than the first gap (Blender's walk
        # moved 52.8 units in one second here, in the UI test).
        assert 0.0 < de(tuple(f.eye)) < d0
        assert f.travelled < d0


@pytest.mark.parametrize("view", ["mandelbulb/default", "hall_of_pillars/default"])
def test_no_speed_enters_the_fractal(ft, scene, view):
    f = _flight(ft, scene, view, speed=100.0)
    de = _reference_de(scene)
    for i in range(300):
        d = de(tuple(f.eye))
        step = f.advance({'W', 'Q'} if i % 2 else {'W', 'D'}, 0.1, boost=4.0)
        assert step <= 0.5 * d * (1 + 1e-9)
        assert de(tuple(f.eye)) > 0.0


def test_look_keeps_the_horizon_and_no_key_no_motion(ft, scene):
    f = _flight(ft, scene, "mandelbulb/default")
    eye = f.eye.copy()
    assert f.advance(set(), 0.1) == 0.0 and f.eye == eye
    for dx, dy in ((40, 0), (0, 25), (-13, 90), (7, -300)):
        f.look(dx, dy)
        right = f.rotation @ ft.ui.fly_speed.Vector((1.0, 0.0, 0.0))
        ahead = f.rotation @ ft.ui.fly_speed.Vector((0.0, 0.0, -1.0))
        assert abs(right.dot(f.up)) < 1e-6  # no roll
        assert abs(ahead.dot(f.up)) < 0.996  # never over the pole
    m = np.array(f.matrix_world)
    assert np.allclose(m[:3, :3].T @ m[:3, :3], np.eye(3), atol=1e-6)


def test_operator_needs_the_3d_viewport_and_our_engine(ft, scene):
    """Background mode has no 3D viewport: the operator refuses, it does not
    crash. The positive case needs one: no 3D view context can be made
    headless (bpy as a module has no window, screen or area), so the poll is
    given a stand-in context of a 3D view's shape; the real-UI stage
    (tests/ui/viewport_check.py fractal_fly) invokes it in a real one."""
    from types import SimpleNamespace
    assert not bpy.ops.fractal_tracer.fly.poll()
    op = importlib.import_module(ft.__name__ + ".ui.fly").FRACTAL_TRACER_OT_fly

    def context(area='VIEW_3D', region_data=True, engine='FRACTAL_TRACER'):
        return SimpleNamespace(area=SimpleNamespace(type=area), region_data=object() if region_data else None,
                               scene=SimpleNamespace(render=SimpleNamespace(engine=engine)))

    assert op.poll(context())
    assert not op.poll(context(area='PROPERTIES'))
    assert not op.poll(context(region_data=False))
    assert not op.poll(context(engine='CYCLES'))
    assert not op.poll(SimpleNamespace(area=None, region_data=None, scene=scene))
