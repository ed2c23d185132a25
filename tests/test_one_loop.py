"""The trace's one loop (shaders/trace_lib.glsl ft_march: march, Refine
Steps, the secant jump, over-relaxation and the SDF finish as states of one
loop with one DE call) traces exactly what the nested loops before it did:
tests/loop_cases.py's renders against tests/data/loop_baseline.npz, written
by `tools/test_baselines.py loop` on the commit before the change (bf8c792's loops,
the Cone Pre-pass removed) on llvmpipe: bit for bit there, within the bounds
another GPU's float32 keeps elsewhere (helpers.assert_same_trace)."""

import numpy as np
import pytest

import loop_cases
from helpers import apply_preset, assert_same_trace, render_passes

import bpy


@pytest.mark.parametrize("case", loop_cases.CASES, ids=[c[0] for c in loop_cases.CASES])
def test_one_loop_traces_what_the_nested_loops_traced(scene, case):
    base = np.load(loop_cases.BASELINE)
    now = loop_cases.render_case(bpy, scene, case, apply_preset, render_passes)
    name = case[0]
    assert_same_trace(now, {k: base[name + "|" + k] for k in ("Steps", "Depth", "Normal", "Combined")},
                      "Steps", "Depth", ("Normal", "Combined"), label=name)


def test_the_bounds_off_llvmpipe_pass_a_silhouette_and_refuse_a_change():
    """assert_same_trace's GPU bounds: a baseline against itself with one
    silhouette pixel flipped and a few counts off by one passes; DE counts
    up by a tenth, a hole away from the silhouette, depths moved by 1 % or
    a colour changed everywhere fail."""
    base = np.load(loop_cases.BASELINE)
    ref = {k: base["bulb_final|" + k].copy() for k in ("Steps", "Depth", "Normal", "Combined")}
    hit = ref["Depth"][..., 0] < 1e9
    edge = np.argwhere(hit & ~np.roll(hit, 1, axis=1))[0]
    flipped = {k: v.copy() for k, v in ref.items()}
    flipped["Depth"][edge[0], edge[1] - 1, 0] = flipped["Depth"][tuple(edge) + (0,)]
    flipped["Steps"][0, :3, 0] += 1
    assert_same_trace(flipped, ref, "Steps", "Depth", ("Normal", "Combined"), exact=False)
    with pytest.raises(AssertionError):
        assert_same_trace(flipped, ref, "Steps", "Depth", ("Normal", "Combined"), exact=True)
    more = {k: v.copy() for k, v in ref.items()}
    more["Steps"] *= 1.1
    with pytest.raises(AssertionError, match="mean DE count"):
        assert_same_trace(more, ref, "Steps", "Depth", exact=False)
    deep = {k: v.copy() for k, v in ref.items()}
    deep["Depth"][hit] *= 1.01
    with pytest.raises(AssertionError, match="depths"):
        assert_same_trace(deep, ref, "Steps", "Depth", exact=False)
    inner = np.argwhere(hit & ~_edge_of(hit))[0]
    hole = {k: v.copy() for k, v in ref.items()}
    hole["Depth"][tuple(inner) + (0,)] = 1e10
    with pytest.raises(AssertionError, match="silhouette"):
        assert_same_trace(hole, ref, "Steps", "Depth", exact=False)
    tinted = {k: v.copy() for k, v in ref.items()}
    tinted["Combined"][..., 0] += 0.1
    with pytest.raises(AssertionError, match="Combined"):
        assert_same_trace(tinted, ref, "Steps", "Depth", ("Normal", "Combined"), exact=False)


def _edge_of(hit):
    import helpers
    return helpers._edge(hit)
