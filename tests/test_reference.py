"""Renders of the seed views agree with an independent float64 CPU tracer:
same hit mask, same depth within one pixel footprint."""

import math

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from helpers import hit_mask, pixel_footprint, render_passes

W, H = 64, 36


def _seed_views():
    import json
    import os
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data", "seed-scenes.json")
    with open(path) as f:
        data = json.load(f)
    out = []
    for group in ("mandelbulb", "hall_of_pillars"):
        for v in data["views"][group]:
            out.append(pytest.param(group, v["name"], v["eye"], v["front"], id="%s-%s" % (group, v["name"])))
    return out


@pytest.mark.parametrize("group,name,eye,front", _seed_views())
def test_seed_view_matches_cpu_reference(scene, group, name, eye, front):
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view="%s/%s" % (group, name))
    # float64 has no stall: compare with our float32 guard on (see below).
    scene.fractal_tracer.float32_guard = True
    passes = render_passes(scene)
    footprint = pixel_footprint(scene)
    gpu_hit = hit_mask(passes)
    gpu_depth = passes["Depth"][..., 0]

    origins, dirs, f = ref.seed_rays(eye, front, W, H)
    if group == "mandelbulb":
        de, vd = ref.mandelbulb_de, 256.0
    else:
        de, vd = ref.pillars_de, 24000.0
    t, hit, steps = ref.sphere_trace(de, origins, dirs, view_distance=vd)
    cpu_hit = hit.reshape(H, W)
    cpu_depth = (t * (dirs @ f)).reshape(H, W)

    agree = (gpu_hit == cpu_hit).mean()
    assert agree >= 0.97, "hit masks agree on only %.1f%% of pixels" % (100 * agree)
    both = gpu_hit & cpu_hit
    assert both.sum() > 0.05 * W * H or cpu_hit.sum() < 0.05 * W * H
    tol = np.maximum(cpu_depth * footprint, 1e-3)
    close = (np.abs(gpu_depth - cpu_depth) <= tol)[both].mean() if both.any() else 1.0
    assert close >= 0.95, "depth within one footprint on only %.1f%% of hit pixels" % (100 * close)
    # The Steps pass counts DE evaluations like the seed's loop does.
    gpu_steps = passes["Steps"][..., 0][both & (np.abs(gpu_depth - cpu_depth) <= tol)]
    cpu_steps = steps.reshape(H, W)[both & (np.abs(gpu_depth - cpu_depth) <= tol)]
    if len(cpu_steps):
        assert abs(np.median(gpu_steps) - np.median(cpu_steps)) <= max(2.0, 0.1 * np.median(cpu_steps))


def test_float32_guard_removes_the_seeds_stall_far_from_the_origin(scene):
    """At the large hall (|eye| ~ 3000) one float32 ulp of the position is
    above the seed's 1e-4: with the seed's exact rule rays stall until Max
    Steps; the guard stops them where float64 does, at the same depth."""
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/large_hall")
    assert scene.fractal_tracer.float32_guard is False  # seed rules: exact
    seed = render_passes(scene, "seed")
    footprint = pixel_footprint(scene)
    scene.fractal_tracer.float32_guard = True
    guarded = render_passes(scene, "guarded")
    both = hit_mask(seed) & hit_mask(guarded)
    assert (seed["Steps"][..., 0] >= 999).mean() > 0.2  # the stall
    assert (guarded["Steps"][..., 0] >= 999).mean() < 0.02
    d_seed, d_guard = seed["Depth"][..., 0][both], guarded["Depth"][..., 0][both]
    assert (np.abs(d_seed - d_guard) <= d_guard * footprint).mean() > 0.97
