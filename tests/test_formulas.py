"""The formula library: every registered formula against the tests' own
float64 reference (tests/formula_reference.py, written from docs/formulas.md
apart from the GLSL and the specs): its views traced on the GPU agree with a
float64 sphere trace, its DE stays a lower bound after its step factor, it
renders finite at its parameter extremes, bakes, and keeps a still camera's
cached frame exact. Parametrised from the registry: a new formula with a
reference DE here is tested without editing this file."""


import bpy
import numpy as np
import pytest

import cpu_reference as ref
import final_cases
import formula_reference as fref
from helpers import (apply_preset, hit_mask, pixel_footprint, render_animation_frames, render_passes,
                     still_camera_frames)
from conftest import needs_openvdb

W, H = 48, 27


def _registry():
    # The installed extension's registry (conftest installed it before this runs).
    import importlib
    return importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()


NEW = [f.id for f in _registry() if f.id in fref.DE]
# The library's later formulas have no reference of docs/formulas.md's own
# (tests/formula_reference.py): a transcribed published one only
# (tests/outside_reference.py). They take the lower-bound test here; the
# views' float64 traces, the Final floors, the bake and the cache tests stay
# with the formulas above (each formula's DE is what those test, and the
# outside reference holds every later one's DE on the GPU point by point).
import outside_reference as _outside  # noqa: E402
BOUNDED = NEW + [f.id for f in _registry() if f.id in _outside.OURS and f.id not in fref.DE]
VIEWS = [(f.id, key) for f in _registry() if f.id in fref.DE for key in f.view_keys()]


def _values(formula, reg, overrides=None):
    """The reference parameter values (and a view's overrides), a hybrid's
    members' too, in the reference module's shape."""
    v = formula.reference_values()
    v.update(overrides or {})
    if formula.members:
        v["members"] = {m.id: m.reference_values() for m in reg.members()}
    return v


def _reference_de(formula, values):
    de, k = fref.DE[formula.id], formula.step_factor
    return lambda p: k * de(p, values)


@pytest.mark.parametrize("fid,key", VIEWS)
def test_view_matches_the_float64_trace(scene, fid, key):
    reg = _registry()
    formula, view = reg.view(key)
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=key)
    scene.fractal_tracer.float32_guard = True  # float64 has no stall
    passes = render_passes(scene)
    gpu_hit, gpu_depth = hit_mask(passes), passes["Depth"][..., 0]

    origins, dirs, f = ref.seed_rays(view["eye"], view["front"], W, H)
    t, hit, _steps = ref.sphere_trace(_reference_de(formula, _values(formula, reg, view.get("parameters"))),
                                      origins, dirs, view_distance=formula.termination["view_distance"])
    cpu_hit = hit.reshape(H, W)
    cpu_depth = (t * (dirs @ f)).reshape(H, W)
    assert 0.05 < cpu_hit.mean(), "the view shows too little of %s to test" % formula.label
    agree = (gpu_hit == cpu_hit).mean()
    assert agree >= 0.97, "%s: hit masks agree on %.1f%% of pixels" % (key, 100 * agree)
    both = gpu_hit & cpu_hit
    close = (np.abs(gpu_depth - cpu_depth) <= np.maximum(cpu_depth * pixel_footprint(scene), 1e-4))[both].mean()
    assert close >= 0.95, "%s: depth within a footprint on %.1f%% of hit pixels" % (key, 100 * close)


# The Final preset against the converged float64 trace (absolute epsilon
# 1e-5, 5000 steps: the accuracy bench's reference, docs/accuracy.md): the
# share of both-hit pixels whose depth lies within one pixel footprint, and
# the hit/miss flips. The targets are 99 % and 0.1 %; these are the floors
# measured at this size (48x27, a footprint of 1/27 radian, one pixel 0.08 %
# of the image), a little below, so a change that makes depths wrong fails
# (Final as it was in session 18, 128 Refine Steps to 0.02, fails 13 of the
# 26 views: the Pillars', Sierpinski's and the quaternion Julia's).
FINAL_FLOORS = {  # formula: (within a footprint >=, flips <=)
    'MANDELBULB': (0.98, 0.002), 'HALL_OF_PILLARS': (0.98, 0.008), 'JULIABULB': (0.995, 0.002),
    'MENGER': (0.995, 0.002), 'QUATERNION_JULIA': (0.99, 0.002), 'SIERPINSKI': (0.99, 0.007),
}
# Where no reference converges (traced again to 1e-6 it moves or flips 4-97 %
# of its pixels: the Mandelbox, the pseudo-Kleinian, the hybrids and the
# 4-iteration Mandelbulb's close-up, docs/accuracy.md) there is no truth to
# hold Final to, and a floor low enough to pass guarded nothing (3 % within
# a footprint, 12 % flips): those views are held to their own previous
# result instead (tests/final_cases.py, tests/data/final_previous.npz).
PREVIOUS_VIEWS = final_cases.views(_registry())
FINAL_VIEWS = [(f.id, key) for f in _registry() if f.id in FINAL_FLOORS for key in f.view_keys()
               if key not in PREVIOUS_VIEWS]


def _converged_de(formula, reg, view):
    if formula.id == 'MANDELBULB':
        v = formula.reference_values()
        v.update(view.get("parameters") or {})
        return lambda p: ref.mandelbulb_de(p, v["power"], v["iterations"], v["escape_radius"])
    if formula.id == 'HALL_OF_PILLARS':
        v = formula.reference_values()
        v.update(view.get("parameters") or {})
        return lambda p: ref.pillars_de(p, v["fold"], v["iterations"])
    return _reference_de(formula, _values(formula, reg, view.get("parameters")))


@pytest.mark.parametrize("fid,key", FINAL_VIEWS)
def test_final_preset_against_the_converged_float64_trace(scene, fid, key):
    reg = _registry()
    formula, view = reg.view(key)
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=key)
    apply_preset("Final")
    passes = render_passes(scene)
    gpu_hit, gpu_depth = hit_mask(passes), passes["Depth"][..., 0]
    origins, dirs, f = ref.seed_rays(view["eye"], view["front"], W, H)
    t, hit, steps = ref.sphere_trace(_converged_de(formula, reg, view), origins, dirs, max_steps=5000,
                                     epsilon=1e-5, view_distance=formula.termination["view_distance"])
    cpu_hit = (hit & (steps <= 5000)).reshape(H, W)
    cpu_depth = (t * (dirs @ f)).reshape(H, W)
    both = gpu_hit & cpu_hit
    within = float((np.abs(gpu_depth - cpu_depth) <= cpu_depth * pixel_footprint(scene))[both].mean())
    flips = float((gpu_hit != cpu_hit).mean())
    floor, most = FINAL_FLOORS[fid]
    assert within >= floor and flips <= most, "%s Final: %.1f%% within a footprint (floor %.1f%%), %.2f%% flips " \
        "(at most %.1f%%)" % (key, 100 * within, 100 * floor, 100 * flips, 100 * most)


@pytest.mark.parametrize("key", PREVIOUS_VIEWS)
def test_final_preset_where_no_reference_converges_keeps_its_previous_result(scene, key):
    """Hit for hit (at most one pixel of the 1296 flips) and depth within a
    hundredth of a footprint on 99 % of the pixels both hit, against the
    stored previous Final render: a change of what Final traces there fails,
    and is rewritten on purpose (`tools/test_baselines.py final`)."""
    previous = np.load(final_cases.PREVIOUS)
    now = final_cases.render_view(bpy, scene, key, apply_preset, render_passes)
    depth, before = now["depth"], previous[key + "|depth"]
    hit, was = depth < 1e9, before < 1e9
    assert was.sum() > 50, "%s: the stored render shows too little" % key
    flips = int((hit != was).sum())
    both = hit & was
    close = float((np.abs(depth - before) <= 0.01 * before * pixel_footprint(scene))[both].mean())
    assert flips <= 1 and close >= 0.99, "%s Final: %d pixels flip, %.1f%% of depths within a hundredth of a " \
        "footprint of the previous result" % (key, flips, 100 * close)


def _lattice(formula, values, n=36):
    # The bounding ball's cube, or for a formula that fills space the cube
    # out to its first view's eye.
    half = formula.bound(values) or float(np.linalg.norm(formula.views[0]["eye"]))
    g = np.linspace(-half, half, n)
    return np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3), g[1] - g[0]


def _nearest_in_band(hit, radius):
    """Lattice (n, n, n) bool -> the distance in spacings from every lattice
    point to its nearest hit, exact where it is at most `radius`, inf beyond."""
    n = hit.shape[0]
    near = np.full(hit.shape, np.inf)
    pad = np.pad(hit, radius)
    r = range(-radius, radius + 1)
    for dx in r:
        for dy in r:
            for dz in r:
                d = np.sqrt(dx * dx + dy * dy + dz * dz)
                if d > radius:
                    continue
                shifted = pad[radius + dx:radius + dx + n, radius + dy:radius + dy + n, radius + dz:radius + dz + n]
                near[shifted] = np.minimum(near[shifted], d)
    return near.reshape(-1)


def _nearest(sample, hits):
    near = np.full(len(sample), np.inf)
    for i in range(0, len(hits), 2000):
        near = np.minimum(near, np.linalg.norm(sample[:, None] - hits[None, i:i + 2000], axis=-1).min(1))
    return near


@pytest.mark.parametrize("fid", BOUNDED)
def test_de_is_a_lower_bound_after_the_step_factor(scene, ft, fid):
    """No step leaves a lattice point past a point where the tracer stops:
    the shipped DE (the GLSL on the GPU, its STEP_FACTOR applied, as the
    tracer steps) at p is at most the distance from p to the nearest lattice
    point that the outside reference (tests/outside_reference.py, a published
    implementation) puts on the surface (its DE below a twentieth of the
    spacing h), plus that h / 20 (the stopping set reaches that far past its
    lattice points), for every view's parameters: every lattice point one to
    three spacings off the surface, and 2000 farther ones."""
    import outside_reference as outside
    from test_outside_reference import gpu_de, scene_values
    formula = _registry()[fid]
    # The later formulas' lattice has a plane through the origin (an odd
    # count), where a sheet such as the Amazing Surf's lies.
    n = 36 if fid in NEW else 37
    for key in formula.view_keys():
        bpy.ops.fractal_tracer.gallery_view(view=key)
        values = scene_values(ft, formula, scene.fractal_tracer)
        points, h = _lattice(formula, values, n)
        hit = outside.OURS[fid](points, values) < 0.05 * h
        assert hit.sum() > 20, "%s: the lattice misses the surface" % key
        near = _nearest_in_band(hit.reshape(n, n, n), 3) * h
        band = np.nonzero(~hit & np.isfinite(near))[0]
        far = np.nonzero(~hit & ~np.isfinite(near))[0]
        far = np.random.default_rng(1).choice(far, min(2000, len(far)), replace=False)
        near[far] = _nearest(points[far], points[hit])
        pick = np.concatenate([band, far])
        step = gpu_de(scene, ft, points[pick])
        worst = float((step / (near[pick] + 0.05 * h)).max())
        assert len(band) > 100, "%s: too few lattice points next to the surface" % key
        assert worst <= 1.0, "%s: a step of %.2fx the distance to the surface" % (key, worst)


def _extremes():
    out = []
    for f in _registry():
        if not f.is_3d or f.id not in fref.DE:
            continue
        for p in f.params:
            for value in p.extremes():
                out.append(pytest.param(f.id, p.name, value, id="%s-%s-%s" % (f.id, p.name, value)))
    return out


@pytest.mark.parametrize("fid,name,value", _extremes())
def test_finite_at_parameter_extremes(scene, fid, name, value):
    formula = _registry()[fid]
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    vl = scene.view_layers[0]
    vl.use_pass_z = vl.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view=formula.view_keys()[0])
    s = scene.fractal_tracer
    s.shading, s.max_steps = 'LIT', 300
    setattr(s, formula.prop(next(p for p in formula.params if p.name == name)), value)
    p = render_passes(scene)
    for pass_name, arr in p.items():
        assert np.isfinite(arr).all(), "non-finite pixels in %s" % pass_name
    assert (p["Depth"][..., 0] >= 0).all()


@needs_openvdb
@pytest.mark.parametrize("fid", NEW)
def test_bake_records_every_parameter_and_goes_stale(scene, fid, tmp_path):
    formula = _registry()[fid]
    bpy.ops.fractal_tracer.gallery_view(view=formula.view_keys()[0])
    s = scene.fractal_tracer
    s.sdf_filepath = str(tmp_path / "bake.vdb")
    s.sdf_levels = 5
    scene.view_layers[0].use_pass_z = True
    if formula.bound(formula.values(s)) is None:
        empty = bpy.data.objects.new("Region", None)
        empty.empty_display_size = 0.6
        scene.collection.objects.link(empty)
        s.sdf_region, s.sdf_object = 'OBJECT', empty
    assert bpy.ops.fractal_tracer.bake_sdf(backend='CPU') == {'FINISHED'}
    import importlib
    ft = importlib.import_module("bl_ext.user_default.fractal_tracer")
    meta = ft.sdf.grid.file_meta(s.sdf_filepath)
    assert meta["ft_fractal"] == fid
    assert ft.sdf.grid.stale_reason(meta, s) is None
    for p in formula.params:
        assert "ft_" + formula.prop(p) in meta
    first = next(p for p in formula.params if p.type in ('FLOAT', 'VECTOR'))
    prop = formula.prop(first)
    old = getattr(s, prop)
    setattr(s, prop, tuple(x * 0.9 + 0.01 for x in old) if first.type == 'VECTOR' else old * 0.9 + 0.01)
    reason = ft.sdf.grid.stale_reason(meta, s)
    assert reason is not None and prop in reason
    # The bake traces: same hits as the DE on the view.
    setattr(s, prop, old)
    s.acceleration = 'NONE'
    plain = render_passes(scene, "plain")
    s.acceleration = 'SDF'
    baked = render_passes(scene, "baked")
    assert (hit_mask(plain) == hit_mask(baked)).mean() > 0.97


@pytest.mark.parametrize("fid", NEW)
def test_still_camera_cache_is_exact(scene, ft, fid):
    formula = _registry()[fid]
    bpy.ops.fractal_tracer.gallery_view(view=formula.view_keys()[0])
    s = scene.fractal_tracer
    plain, frames = still_camera_frames(scene, ft)
    assert frames[-1][1].cache.endswith("warm")
    for _f, _stats, passes in frames:
        assert np.array_equal(passes["info"][..., 2] > 0, plain["info"][..., 2] > 0)
        assert np.allclose(passes["info"][..., 1], plain["info"][..., 1], rtol=1e-5, atol=1e-6)
    # A change of the formula's first shape parameter invalidates the cache:
    # the frame it is keyed to starts cold again.
    param = next(p for p in formula.params if p.type in ('FLOAT', 'VECTOR'))
    prop = formula.prop(param)
    old = getattr(s, prop)
    s.keyframe_insert(prop, frame=2)
    setattr(s, prop, tuple(x * 0.99 for x in old) if param.type == 'VECTOR' else old * 0.99 + 0.001)
    s.keyframe_insert(prop, frame=3)
    states = [f[1].cache.split()[-1] for f in render_animation_frames(scene, ft)]
    assert states == ["cold", "warm", "cold"], states
