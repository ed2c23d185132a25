"""The Cone Pre-pass (shaders/prepass_comp.glsl): every tile's start lies
before the converged float64 surface of each of its pixels (read from the
GPU), and rays started there find the surface the plain trace finds, on
every formula's views; the pre-pass's own evaluations are counted.

Where the estimate is no lower bound of the distance the surface a trace
finds depends on where it starts, even in float64: started at the tile
starts, a float64 trace of the Mandelbulb's bottleneck view (camera 0.013
from the bulb) lands 2.6 % of the depth (two footprints) from its own
trace from the camera at the 90th percentile. There the floors below are
what the pre-pass keeps (docs/speed.md)."""

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from helpers import apply_preset, hit_mask, pixel_footprint, render_passes

W, H = 128, 72


def _registry():
    import importlib
    return importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()


VIEWS = [key for f in _registry() if f.is_3d for key in f.view_keys()]


def _view(scene, key, preset=None):
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=key)
    if preset:
        apply_preset(preset)


def _compare(a, b, scene):
    hit_a, hit_b = hit_mask(a), hit_mask(b)
    da, db = a["Depth"][..., 0], b["Depth"][..., 0]
    both = hit_a & hit_b
    within = (np.abs(da - db) <= np.maximum(db * pixel_footprint(scene), 1e-4))[both]
    return float((hit_a != hit_b).mean()), float(within.mean()) if within.size else 1.0


# view: (share of both-hit pixels within a footprint of the plain trace, at
# least; hit/miss flips, at most); the rest: (0.99, 0.005). The three are
# views whose float64 reference itself moves with its epsilon
# (docs/accuracy.md): the Mandelbox's corner moved a median 74 footprints
# at 1e-6, and under Final's 256 Refine Steps to 0.002 (session 19) a
# pre-passed ray creeps to another point of that band on 8.7 % of the hits.
FLOORS = {"mandelbulb/bottleneck": (0.5, 0.005), "hybrid/bulb_box": (0.8, 0.02), "mandelbox/corner": (0.88, 0.005)}


@pytest.mark.parametrize("key", VIEWS)
def test_the_prepass_finds_the_plain_traces_surface(scene, key):
    """Under Final (a footprint epsilon, refined hits): with an absolute
    epsilon far above the footprint, as the MSc rules' 1e-4 at the
    Mandelbulb's bottleneck view (depths of 0.02), any other sequence of
    steps stops elsewhere in the estimate's band, a footprint or more away."""
    _view(scene, key, "Final")
    plain = render_passes(scene, "plain")
    scene.fractal_tracer.cone_prepass = True
    pre = render_passes(scene, "prepass")
    flips, within = _compare(pre, plain, scene)
    floor, most = FLOORS.get(key, (0.99, 0.005))
    assert flips <= most and within >= floor, "%s: %.2f%% flips, %.1f%% of hits within a footprint (floor %.0f%%)" % (
        key, 100 * flips, 100 * within, 100 * floor)
    # Its evaluations are in Steps: a frame of misses still costs the cones.
    assert pre["Steps"].sum() > 0


SAFE_W, SAFE_H = 64, 36
SAFE_VIEWS = ["mandelbulb/default", "mandelbulb/bottleneck", "hall_of_pillars/default", "menger/overview",
              "sierpinski/overview", "quaternion_julia/overview", "juliabulb/overview"]


@pytest.mark.parametrize("key", SAFE_VIEWS)
def test_tile_starts_lie_before_the_float64_surface(ft, scene, key):
    """The tile starts the GPU wrote, against a converged float64 trace of
    each pixel (the formula's reference DE, tests/formula_reference.py)."""
    import test_formulas as tf
    reg = _registry()
    formula, view = reg.view(key)
    scene.render.resolution_x, scene.render.resolution_y = SAFE_W, SAFE_H
    bpy.ops.fractal_tracer.gallery_view(view=key)
    s = scene.fractal_tracer
    s.cone_prepass = True
    bpy.ops.render.render()  # the gpu module works outside render() from here on (background mode)
    cam = ft.engine.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), SAFE_W, SAFE_H)
    core = ft.engine.core.DrawCore()
    try:
        core.trace(s, cam)
        starts = np.array(core.tile_starts(), dtype=np.float64)[..., 0]
    finally:
        core.free()
    origins, dirs, _f = ref.seed_rays(view["eye"], view["front"], SAFE_W, SAFE_H)
    t, hit, steps = ref.sphere_trace(tf._converged_de(formula, reg, view), origins, dirs, max_steps=5000, epsilon=1e-6,
                                     view_distance=formula.termination["view_distance"])
    t = t.reshape(SAFE_H, SAFE_W)[::-1]  # bottom row first, as the GPU's images
    hit = (hit & (steps <= 5000)).reshape(SAFE_H, SAFE_W)[::-1]
    per_pixel = np.repeat(np.repeat(starts, 8, axis=0), 8, axis=1)[:SAFE_H, :SAFE_W]
    assert hit.mean() > 0.05 and (per_pixel[hit] > 0).mean() > 0.5, "the view tests nothing"
    past = hit & (per_pixel > t * (1.0 + 1e-5))
    assert not past.any(), "%s: %d tile starts past the surface, worst %.2e of the depth" % (
        key, past.sum(), ((per_pixel - t) / t)[past].max())
