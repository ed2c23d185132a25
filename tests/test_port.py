"""The three original formulas render exactly as before the formula
registry: the Combined, Depth and Steps passes of every MSc report view
against renders saved from the code before the port (tests/data/
port_baseline.npz, written by `tools/test_baselines.py port` on that code;
the renders are tests/port_cases.py's)."""

import bpy
import numpy as np
import pytest

import port_cases
from helpers import assert_same_trace

BASELINE = port_cases.BASELINE
VIEWS = port_cases.VIEWS
SHADINGS = port_cases.SHADINGS


def _render(scene, view, shading):
    return port_cases.render(bpy, scene, view, shading)


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("view", VIEWS)
def test_renders_as_before_the_registry(scene, view, shading):
    base = np.load(BASELINE)
    now = _render(scene, view, shading)
    key = "%s|%s|" % (view, shading)
    assert_same_trace(now, {k: base[key + k] for k in ("steps", "depth", "combined")}, "steps", "depth",
                      ("combined",), label=key)
