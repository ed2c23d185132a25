"""The bounding ball (pipeline/params.py bounding_radius): no hit of the uncut
trace lies outside it, for the legal extremes of power, escape radius and
iterations, near and far cameras, absolute and pixel epsilons; cut to it,
rays take fewer DE steps and find the same picture."""


import bpy
import numpy as np
import pytest
from mathutils import Vector

import loop_cases
from helpers import apply_preset, artefact_rate

W, H = 96, 54
PIXEL_ANGLE = 1.0 / H  # the seed camera: half-height 1 at 2 units


def _frame(ft, scene, on):
    with ft.pipeline.options.using(bound_ball=on):
        bpy.ops.render.render()
    _f, stats, passes = ft.engine.final.last_frame
    return stats, {k: v.copy() for k, v in passes.items()}


def _hit_points(ft, scene, info):
    """World positions of the hits of an info pass (row 0 at the bottom)."""
    view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), W, H)
    y, x = np.mgrid[0:H, 0:W] + 0.5
    sx, sy, ox, oy = view.frustum
    d = (view.forward + ((x / W * 2 - 1) * sx + ox)[..., None] * view.right
         + ((y / H * 2 - 1) * sy + oy)[..., None] * view.up)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    hit = info[..., 2] == 1
    return (view.eye + d * info[..., 1:2].astype(np.float64))[hit], view


CASES = [
    # power, escape radius, iterations, preset, camera distance factor (lens
    # alike; further out the uncut trace is no reference: see the far test)
    (8.0, 2.0, 12, "MSc Report", 1.0),
    (8.0, 2.0, 12, "Final", 1.0),
    (8.0, 2.0, 2, "Final", 1.0),
    (2.0, 16.0, 8, "MSc Report", 2.0),
    (2.0, 1.5, 16, "Final", 1.0),
    (3.0, 4.0, 6, "Final", 1.0),
    (4.0, 2.0, 12, "MSc Report", 1.0),  # the set reaches 1.246, the bound 2^(1/3) = 1.26
    (32.0, 2.0, 4, "Final", 1.0),
]


def _setup(scene, power, escape, iterations, preset, far):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.render.resolution_x, scene.render.resolution_y = W, H
    apply_preset(preset)
    s = scene.fractal_tracer
    if preset == "Final":
        # Final's own rules, the pixel-footprint epsilon and Refine Steps
        # (the Mandelbulb's Final preset takes its MSc rules, tested beside).
        for k, v in loop_cases.RULES["Final"].items():
            setattr(s, k, v)
    s.mandelbulb_power, s.mandelbulb_escape_radius, s.mandelbulb_iterations = power, escape, iterations
    if far > 1.0:
        # Back along the view axis, with a longer lens: the same framing.
        cam = scene.camera
        forward = cam.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))
        cam.location = cam.location - forward * (far - 1.0) * cam.location.length
        cam.data.lens *= far
    return s


@pytest.mark.parametrize("power, escape, iterations, preset, far", CASES)
def test_no_hit_outside_the_ball(scene, ft, power, escape, iterations, preset, far):
    s = _setup(scene, power, escape, iterations, preset, far)
    cut_stats, cut = _frame(ft, scene, True)
    full_stats, full = _frame(ft, scene, False)
    points, view = _hit_points(ft, scene, full["info"])
    assert len(points) > 0.05 * W * H, "nothing to compare: the fractal is not in view"
    radius = ft.pipeline.params.bounding_radius(s, view)
    assert np.linalg.norm(points, axis=1).max() < radius
    # A march that starts at the ball samples other points along the ray:
    # where the estimate is poor (few iterations, power 2, the escape radius
    # at its minimum) a handful of grazing rays then stop on, or step over,
    # a thin feature the other did not.
    hit, full_hit = cut["info"][..., 2] == 1, full["info"][..., 2] == 1
    assert (hit != full_hit).mean() <= 0.005
    if iterations >= 4 and escape >= 2.0:
        assert artefact_rate(full, cut, PIXEL_ANGLE / far) <= 0.005
    assert cut_stats.mean_evaluations < 0.9 * full_stats.mean_evaluations


def test_far_camera_sees_the_mandelbulb(scene, ft):
    """Escaped at once, the Mandelbulb's estimate 0.5 r log r / dr outgrows
    the distance past r ~ 5: from 26 units away the uncut first step leapt
    past the whole fractal and the frame came out empty. Cut to the ball,
    the view ten times further out with a ten times longer lens frames the
    fractal as the near view does (all but the perspective)."""
    _setup(scene, 8.0, 2.0, 12, "Final", 1.0)
    _stats, near = _frame(ft, scene, True)
    _setup(scene, 8.0, 2.0, 12, "Final", 10.0)
    _stats, far = _frame(ft, scene, True)
    near_hit, far_hit = near["info"][..., 2] == 1, far["info"][..., 2] == 1
    assert near_hit.mean() > 0.2
    assert far_hit.mean() == pytest.approx(near_hit.mean(), rel=0.25)
