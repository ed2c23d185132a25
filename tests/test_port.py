"""The three original formulas render exactly as before the formula
registry: the Combined, Depth and Steps passes of every MSc report view
against renders saved from the code before the port (tests/data/
port_baseline.npz, written by FT_WRITE_PORT_BASELINE=1 on that code)."""

import os

import bpy
import numpy as np
import pytest

from helpers import render_passes

BASELINE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "port_baseline.npz")
VIEWS = ["mandelbulb/default", "mandelbulb/bottleneck", "hall_of_pillars/default",
         "hall_of_pillars/intricate_geometry", "mandelbrot_2d/default"]
SHADINGS = ["LIT", "SEED"]


def _render(scene, view, shading):
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    scene.view_layers[0].use_pass_z = True
    if hasattr(bpy.types, "FRACTAL_TRACER_OT_gallery_view"):
        bpy.ops.fractal_tracer.gallery_view(view=view)
    else:  # the code before the registry, writing the baseline
        bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.fractal_tracer.shading = shading
    if hasattr(scene.fractal_tracer, "soft_shadows"):
        # Lit shading as it was: the later shadows and occlusion are
        # tested on their own (tests/test_lighting.py).
        scene.fractal_tracer.soft_shadows = scene.fractal_tracer.de_ao = False
    p = render_passes(scene)
    return {"combined": p["Combined"], "depth": p["Depth"][..., 0], "steps": p["Steps"][..., 0]}


def test_write_baseline(scene):
    if not os.environ.get("FT_WRITE_PORT_BASELINE"):
        pytest.skip("only writes the baseline when asked (FT_WRITE_PORT_BASELINE=1)")
    out = {}
    for view in VIEWS:
        for shading in SHADINGS:
            for k, v in _render(scene, view, shading).items():
                out["%s|%s|%s" % (view, shading, k)] = v
    np.savez_compressed(BASELINE, **out)


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("view", VIEWS)
def test_renders_as_before_the_registry(scene, view, shading):
    base = np.load(BASELINE)
    now = _render(scene, view, shading)
    assert np.array_equal(now["steps"], base["%s|%s|steps" % (view, shading)]), "DE counts changed"
    assert np.allclose(now["depth"], base["%s|%s|depth" % (view, shading)], rtol=1e-6, atol=0)
    assert np.allclose(now["combined"], base["%s|%s|combined" % (view, shading)], atol=1e-5)
