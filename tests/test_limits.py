"""Every numeric setting at its range limits renders finite passes, and the
process does not grow over many renders (no GPU object leaked per frame)."""

import resource

import bpy
import numpy as np
import pytest

from helpers import render_passes


def _numeric_properties():
    import bpy as _bpy
    rna = _bpy.types.Scene.bl_rna.properties["fractal_tracer"].fixed_type
    out = []
    for p in rna.properties:
        if p.type in {'FLOAT', 'INT'} and not p.is_array:
            out.append((p.identifier, p.hard_min, p.hard_max))
    return out


def _registry():
    import importlib
    return importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()


def _owner(identifier):
    """The formula whose parameter the property is, or None (an engine setting)."""
    return next((f for f in _registry() if identifier in f.props()), None)


def _extremes_elsewhere(identifier):
    """Formula parameters that test_formulas.py's test_finite_at_parameter_extremes
    renders at their limits on their own formula's view (the formulas with a
    tests/formula_reference.py DE): not rendered again here."""
    import formula_reference as fref
    f = _owner(identifier)
    return f is not None and f.is_3d and f.id in fref.DE


def _view_for(identifier):
    """A formula's parameter on that formula's own first view (where it acts);
    an engine setting on the Mandelbulb's and the Pillars' views."""
    f = _owner(identifier)
    if f is not None:
        return [f.view_keys()[0]]
    return ["mandelbulb/default", "hall_of_pillars/default"]


CASES = [pytest.param(ident, limit, value, view, id="%s-%s-%s" % (ident, limit, view.split("/")[0]))
         for ident, lo, hi in _numeric_properties() if not _extremes_elsewhere(ident)
         for limit, value in (("min", lo), ("max", hi))
         for view in _view_for(ident)]
# A vector parameter of a formula without a tests/formula_reference.py DE
# (the later library formulas): every component at its minimum, then at its
# maximum (the spec's extremes), on the formula's first view.
CASES += [pytest.param(f.prop(p), limit, value, f.view_keys()[0], id="%s-%s" % (f.prop(p), limit))
          for f in _registry() for p in f.params
          if p.type == 'VECTOR' and not _extremes_elsewhere(f.prop(p))
          for limit, value in zip(("min", "max"), p.extremes())]


def test_every_numeric_setting_is_covered():
    """Each numeric setting is rendered at its limits here or, for the later
    formulas' parameters, by test_formulas.py at the spec's limits, which are
    the property's (so neither list misses one)."""
    here = {c.values[0] for c in CASES}
    for ident, lo, hi in _numeric_properties():
        if ident in here:
            continue
        f = _owner(ident)
        assert f is not None and _extremes_elsewhere(ident), "%s is rendered at its limits nowhere" % ident
        spec = next(p for p in f.params if f.prop(p) == ident)
        assert (spec.min, spec.max) == pytest.approx((lo, hi)), "%s: the spec's range is not the property's" % ident
    assert {"mandelbulb_power", "max_steps", "hit_epsilon", "pillars_fold", "view_distance"} <= here


@pytest.mark.parametrize("identifier,limit,value,view", CASES)
def test_range_limits_render_finite(scene, identifier, limit, value, view):
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    vl = scene.view_layers[0]
    vl.use_pass_z = vl.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    s = scene.fractal_tracer
    s.shading = 'LIT'
    if identifier.startswith("gradient_"):
        s.colour = 'TRAP_POINT'  # the gradient's settings act only through it
    setattr(s, identifier, value)
    p = render_passes(scene)
    for name, arr in p.items():
        assert np.isfinite(arr).all(), "%s has non-finite pixels with %s=%r" % (name, identifier, value)
    assert (p["Steps"] >= 0).all()


def _rss_mb():
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def test_two_hundred_renders_keep_memory_flat(scene):
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    for _ in range(20):
        render_passes(scene)
    before = _rss_mb()
    for _ in range(200):
        render_passes(scene)
    grown = _rss_mb() - before
    assert grown < 8.0, "resident memory grew %.1f MB over 200 renders" % grown
