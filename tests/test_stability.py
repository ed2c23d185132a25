"""Numerical stability where users push: extreme parameters and cameras, a
property-based fuzz of legal settings, and a deep zoom against float64."""

import math

import bpy
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings as hsettings, strategies as st

import cpu_reference as ref
from helpers import render_passes

W, H = 32, 18


def _finite(p):
    for name, arr in p.items():
        assert np.isfinite(arr).all(), "non-finite pixels in %s" % name


def _setup(scene, view):
    scene.render.resolution_x, scene.render.resolution_y = W, H
    vl = scene.view_layers[0]
    vl.use_pass_z = vl.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.fractal_tracer.shading = 'LIT'


@pytest.mark.parametrize("name,value,view", [
    ("mandelbulb_power", 2.0, "mandelbulb/default"), ("mandelbulb_power", 32.0, "mandelbulb/default"),
    ("mandelbulb_iterations", 1, "mandelbulb/default"), ("mandelbulb_iterations", 64, "mandelbulb/default"),
    ("pillars_fold", 1.0, "hall_of_pillars/default"), ("pillars_fold", 3.0, "hall_of_pillars/default"),
    ("pillars_iterations", 64, "hall_of_pillars/large_hall"),
    ("max_steps", 1, "mandelbulb/default"), ("max_steps", 10000, "hall_of_pillars/large_hall"),
    ("hit_epsilon", 1e-7, "mandelbulb/bottleneck"), ("hit_epsilon", 1.0, "mandelbulb/default"),
])
def test_extreme_parameters(scene, name, value, view):
    _setup(scene, view)
    setattr(scene.fractal_tracer, name, value)
    p = render_passes(scene)
    _finite(p)


def test_camera_inside_the_fractal_hits_at_once(scene, capfd):
    _setup(scene, "mandelbulb/default")
    scene.camera.location = (0.0, 0.0, 0.1)  # deep inside the bulb
    # Steps counts the shading's estimates too: without shadows and
    # occlusion, what is left is the march (1) and the normal (4).
    scene.fractal_tracer.soft_shadows = scene.fractal_tracer.de_ao = False
    p = render_passes(scene)
    _finite(p)
    depth = p["Depth"][..., 0]
    assert (depth < 1e-3).all() and (depth >= 0).all(), "no hit behind the camera"
    assert (p["Steps"][..., 0] <= 5).all()
    assert "the camera is inside the Mandelbulb" in capfd.readouterr().out


@pytest.mark.parametrize("change,needle", [
    (dict(view_distance=0.5), "no ray hit the Mandelbulb within View Distance 0.5"),
    (dict(max_steps=1), "ran out of Max Steps (1)"),
])
def test_a_frame_wrong_because_of_the_settings_says_why(scene, capfd, change, needle):
    _setup(scene, "mandelbulb/default")
    for k, v in change.items():
        setattr(scene.fractal_tracer, k, v)
    _finite(render_passes(scene))
    assert needle in capfd.readouterr().out


def test_a_good_frame_has_no_warning(scene, capfd):
    _setup(scene, "mandelbulb/default")
    render_passes(scene)
    assert "Fractal Tracer:" not in capfd.readouterr().out


def _surface_point(direction, start=2.0):
    """Bisect along a ray towards the origin for the float64 surface."""
    d = np.asarray(direction, float)
    d /= np.linalg.norm(d)
    lo, hi = 0.0, start  # along -d from start*d: outside at 0, inside at start
    p = lambda s: (start - s) * d  # noqa: E731
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if ref.mandelbulb_de(p(mid)[None])[0] > 1e-9:
            lo = mid
        else:
            hi = mid
    return p(lo), d


def test_camera_a_millionth_from_the_surface(scene):
    _setup(scene, "mandelbulb/default")
    surf, n = _surface_point((0.3, 0.5, 0.8))
    eye = surf + n * 1e-6
    cam = scene.camera
    cam.matrix_world = _look(eye, -n)
    p = render_passes(scene)
    _finite(p)
    assert (p["Depth"][..., 0] < 1e9).mean() > 0.5  # the surface fills the view


def _look(eye, front):
    from bl_ext.user_default.fractal_tracer.ui import gallery
    return gallery.look_matrix(tuple(eye), tuple(front))


def test_eye_a_million_away(scene):
    _setup(scene, "mandelbulb/default")
    scene.fractal_tracer.view_distance = 1e6
    scene.camera.data.clip_end = 2e6
    scene.camera.matrix_world = _look((1e6, 0.0, 0.0), (-1.0, 0.0, 0.0))
    p = render_passes(scene)
    _finite(p)
    assert (p["Depth"][..., 0] >= 1e9).mean() > 0.9  # a bulb of radius 1.2 is sub-pixel from there


def test_orthographic_camera_with_huge_scale(scene):
    _setup(scene, "mandelbulb/default")
    cam = scene.camera.data
    cam.type = 'ORTHO'
    cam.ortho_scale = 1e5
    cam.clip_start, cam.clip_end = 0.0, 1e3
    p = render_passes(scene)
    _finite(p)
    assert (p["Depth"][..., 0] >= 1e9).mean() > 0.9


@st.composite
def legal_settings(draw):
    """A gallery view of any registered formula, its parameters anywhere in
    their legal ranges (from the properties the spec made), and the trace
    and shading settings anywhere in theirs."""
    import importlib
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    rna = bpy.types.Scene.bl_rna.properties["fractal_tracer"].fixed_type.properties
    view = draw(st.sampled_from(reg.view_keys()))
    formula, _v = reg.view(view)
    out = {}
    for param in formula.params:
        ident = formula.prop(param)
        p = rna[ident]
        if param.type == 'ENUM':
            out[ident] = draw(st.sampled_from([i.identifier for i in p.enum_items]))
        elif param.type == 'INT':
            out[ident] = draw(st.integers(p.hard_min, min(p.hard_max, 2000)))
        elif param.type == 'VECTOR':
            out[ident] = draw(st.tuples(*[st.floats(p.hard_min, p.hard_max, allow_nan=False)] * p.array_length))
        else:
            out[ident] = draw(st.floats(p.hard_min, p.hard_max, allow_nan=False))
    for ident in ("hit_epsilon", "epsilon_pixels", "step_scale", "view_distance", "ao_strength", "fog_density",
                  "ambient", "heatmap_scale"):
        p = rna[ident]
        if ident in ("hit_epsilon", "view_distance"):
            out[ident] = 10 ** draw(st.floats(math.log10(p.hard_min), math.log10(p.hard_max)))
        else:
            out[ident] = draw(st.floats(p.hard_min, p.hard_max, allow_nan=False))
    out["max_steps"] = draw(st.integers(1, 2000))
    out["epsilon_mode"] = draw(st.sampled_from(["ABSOLUTE", "PIXEL"]))
    out["shading"] = draw(st.sampled_from(["SEED", "LIT", "HEATMAP"]))
    out["float32_guard"] = draw(st.booleans())
    out["light_direction"] = draw(st.tuples(*[st.floats(-1, 1)] * 3))
    return view, out


@hsettings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=legal_settings())
def test_fuzz_legal_settings_give_finite_passes(scene, case):
    view, values = case
    scene.render.resolution_x, scene.render.resolution_y = 16, 9
    vl = scene.view_layers[0]
    vl.use_pass_z = vl.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    s = scene.fractal_tracer
    for k, v in values.items():
        setattr(s, k, v)
    _finite(render_passes(scene, "fuzz"))


def test_deep_zoom_matches_float64(scene):
    """A camera 1e-4 from the Mandelbulb's surface, pixel-footprint epsilon:
    hit mask and depth against the float64 tracer with the same rule."""
    scene.render.resolution_x, scene.render.resolution_y = 48, 27
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.epsilon_mode = 'PIXEL'
    s.epsilon_pixels = 0.5
    s.float32_guard = True
    surf, n = _surface_point((0.3, 0.5, 0.8))
    eye = surf + n * 1e-4
    front = -n + 0.3 * np.cross(n, (0, 1, 0))
    front /= np.linalg.norm(front)
    scene.camera.matrix_world = _look(eye, front)
    scene.camera.data.clip_start = 1e-7
    p = render_passes(scene)
    _finite(p)
    w, h = 48, 27
    o, d, f = ref.seed_rays(eye, front, w, h)
    pixel = 1.0 / h
    t = np.zeros(len(o))
    hit = np.zeros(len(o), bool)
    active = np.ones(len(o), bool)
    for _ in range(1000):  # the same rule in float64: stop below half a footprint
        idx = np.nonzero(active)[0]
        if not len(idx):
            break
        dd = ref.mandelbulb_de(o[idx] + d[idx] * t[idx, None])
        t[idx] += dd
        hh = dd < 0.5 * pixel * t[idx]
        hit[idx[hh]] = True
        active[idx[hh | (t[idx] > 256)]] = False
    gpu_depth = p["Depth"][..., 0]
    cpu_depth = (t * (d @ f)).reshape(h, w)
    gpu_hit = gpu_depth < 1e9
    cpu_hit = hit.reshape(h, w)
    assert cpu_hit.mean() > 0.5
    bad = (gpu_hit != cpu_hit) | (gpu_hit & cpu_hit & (np.abs(gpu_depth - cpu_depth) > cpu_depth * pixel))
    assert bad.mean() <= 0.01, "%.2f%% of pixels differ from float64" % (100 * bad.mean())


def test_a_non_finite_setting_is_named_as_the_user_sees_it(scene):
    """Blender lets a script store NaN in a float property: the render fails
    cleanly, naming the setting's label and property, not a block field."""
    _setup(scene, "mandelbulb/default")
    scene.fractal_tracer.fog_density = float("nan")
    with pytest.raises(RuntimeError, match=r"Fog Density \(fog_density\) is not finite"):
        render_passes(scene)


def _independent_de(formula, values, reg):
    """The tests' own float64 DE of a formula (cpu_reference for the MSc
    report's, formula_reference for the library's, outside_reference for
    its later ones), the step factor applied."""
    import formula_reference as fref
    k = formula.step_factor
    if formula.id == 'MANDELBULB':
        return lambda p: ref.mandelbulb_de(p, values["power"], values["iterations"], values["escape_radius"])
    if formula.id == 'HALL_OF_PILLARS':
        return lambda p: ref.pillars_de(p, values["fold"], values["iterations"])
    v = dict(values)
    if formula.members:
        v["members"] = {m.id: {p.name: getattr(bpy.context.scene.fractal_tracer, m.prop(p)) for p in m.params}
                        for m in reg.members()}
    used = {v.get("formula_" + slot) for slot in "abc" if v.get("iterations_" + slot)} if formula.members else set()
    if formula.id not in fref.DE or not used <= set(fref.HYBRID_STEPS):
        # A later library formula, or a hybrid of one: the transcribed
        # published reference (outside_reference has every member's step).
        import outside_reference as outside
        return lambda p: k * outside.OURS[formula.id](p, v)
    return lambda p: k * fref.DE[formula.id](p, v)


@st.composite
def formula_parameters(draw):
    import importlib
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    rna = bpy.types.Scene.bl_rna.properties["fractal_tracer"].fixed_type.properties
    view = draw(st.sampled_from([k for k in reg.view_keys() if reg.view(k)[0].is_3d]))
    formula, _v = reg.view(view)
    out = {}
    for param in formula.params:
        p = rna[formula.prop(param)]
        if param.type == 'ENUM':
            out[param.name] = draw(st.sampled_from([i.identifier for i in p.enum_items]))
        elif param.type == 'INT':
            out[param.name] = draw(st.integers(p.hard_min, min(p.hard_max, 64)))
        elif param.type == 'VECTOR':
            out[param.name] = draw(st.tuples(*[st.floats(p.hard_min, p.hard_max, allow_nan=False)] * p.array_length))
        else:
            out[param.name] = draw(st.floats(p.hard_min, p.hard_max, allow_nan=False))
    return view, out


def _float64_hits(formula, s, v, reg, w, h):
    """(hit mask (h, w): hit, not out of steps; steps (n,)) of the float64
    trace of the tests' own DE through the view's pixels. It starts where a
    ray enters the spec's bounding ball, as the tracer does (the set lies
    inside; a 1-iteration estimate is under the epsilon outside it)."""
    o, d, _f = ref.seed_rays(v["eye"], v["front"], w, h)
    o, enters = _into_ball(o, d, formula.bound(formula.values(s)), s.hit_epsilon)
    _t, hit, steps = ref.sphere_trace(_independent_de(formula, formula.values(s), reg), o, d,
                                      max_steps=s.max_steps, epsilon=s.hit_epsilon, view_distance=s.view_distance)
    return (hit & enters & (steps <= s.max_steps)).reshape(h, w), steps


@hsettings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(case=formula_parameters())
# Found by the fuzz under Blender 5.2 (any Blender had it): the Sierpinski's
# unescaped orbit squared past float32 (common_lib.glsl ft_length_wide);
# agreement was 0-47 %.
@example(case=("sierpinski/overview", dict(scale=4.0, iterations=32, offset=(2.0, 2.0, 2.0))))
@example(case=("sierpinski/overview", dict(scale=4.0, iterations=40, angle1=90.0, angle2=-45.0)))
def test_fuzz_hit_mask_agrees_with_the_float64_trace(scene, case):
    """Any formula at any legal parameters, the reference rules: the GPU's
    hit mask agrees with the float64 trace of the tests' own DE on the rays
    neither ran out of steps on, and where that trace hits on a fifth of
    the rays the GPU hits about as many (half to twice), and not all its
    rays run out of steps."""
    import importlib
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    view, values = case
    w, h = 12, 8
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    formula, v = reg.view(view)
    s = scene.fractal_tracer
    for name, value in values.items():
        setattr(s, formula.prop(next(p for p in formula.params if p.name == name)), value)
    s.float32_guard = True
    p = render_passes(scene, "fuzz")
    _finite(p)
    real_hit, steps = _float64_hits(formula, s, v, reg, w, h)
    gpu_hit = p["Depth"][..., 0] < 1e9
    # Rays either side gave up on (out of steps) say nothing about the mask.
    decided = (steps.reshape(h, w) < s.max_steps) & (p["Steps"][..., 0] < s.max_steps)
    agree = float((gpu_hit == real_hit)[decided].mean()) if decided.any() else 1.0
    # float32 against float64 at any legal parameters: a chaotic orbit may
    # part on a few pixels (at worst 15 % of 96 seen in 40 cases), never on
    # most of the frame.
    if decided.sum() >= 24:
        assert agree >= 0.75, "%s %s: hit masks agree on %.0f%% of %d pixels" % (view, values, 100 * agree,
                                                                                decided.sum())
    if real_hit.mean() >= 0.2:
        n_gpu, n_cpu = int(gpu_hit[decided].sum()), int(real_hit[decided].sum())
        assert 0.5 * n_cpu <= n_gpu <= 2 * n_cpu + 2, "%s %s: %d hits on the GPU, %d in float64" % (
            view, values, n_gpu, n_cpu)
        assert gpu_hit.any(), "%s %s: float64 hits %.0f%% of rays, the GPU frame is empty" % (
            view, values, 100 * real_hit.mean())
        assert (p["Steps"][..., 0] < s.max_steps).any(), "%s %s: every ray ran out of steps" % (view, values)


def _into_ball(o, d, radius, epsilon):
    """Ray origins moved to where each ray enters the ball of the spec's
    bound (grown as pipeline/params.py grows it: 2 % and four epsilons), and
    which rays enter it; all of them, unmoved, without a bound."""
    if radius is None:
        return o, np.ones(len(o), dtype=bool)
    r = 1.02 * radius + 4.0 * epsilon
    b = np.einsum("ij,ij->i", o, d)
    c = np.einsum("ij,ij->i", o, o) - r * r
    disc = b * b - c
    enters = (disc >= 0) & ((c <= 0) | (b < 0))
    t0 = np.where(c > 0, -b - np.sqrt(np.maximum(disc, 0.0)), 0.0)
    return o + d * np.maximum(t0, 0.0)[:, None], enters


def _power_orbit_overflows(formula, s):
    """A power formula (Mandelbulb, Juliabulb, or a hybrid with one of them)
    whose escape test lets one more power step take |z|^2 past float32's
    3.4e38: escape radius R, R^(2 power); a hybrid's squared bailout B, B^power."""
    if formula.id in ("MANDELBULB", "JULIABULB"):
        prefix = formula.id.lower()
        return 2.0 * getattr(s, prefix + "_power") * math.log10(max(getattr(s, prefix + "_escape_radius"), 1.0)) > 38.5
    if not formula.members:
        return False
    power = {"MANDELBULB": s.mandelbulb_power, "JULIABULB": s.juliabulb_power}
    used = [getattr(s, "hybrid_formula_" + k) for k in "abc" if getattr(s, "hybrid_iterations_" + k) > 0]
    return any(f in power and power[f] * math.log10(max(s.hybrid_bailout, 1.0)) > 38.5 for f in used)


OVERFLOW_CASES = [
    # A Juliabulb-only hybrid, bailout 66316 (|z| up to 257: its 8th power squared is past 3.4e38).
    ("hybrid/bulb_box", {"hybrid_formula_a": 'JULIABULB', "hybrid_iterations_a": 1, "hybrid_iterations_b": 0,
                         "hybrid_iterations": 3, "hybrid_bailout": 66316.0}),
    # The Mandelbulb at power 22, escape radius 9 (9^44 > 3.4e38).
    ("mandelbulb/bottleneck", {"mandelbulb_power": 22.0, "mandelbulb_escape_radius": 9.0}),
]


@pytest.mark.parametrize("view,settings", OVERFLOW_CASES, ids=[c[0].split("/")[0] for c in OVERFLOW_CASES])
def test_power_orbit_past_float32_is_no_false_hit(scene, view, settings):
    """Where the fuzz's hit masks parted most (issue 45): past the escape
    test one more power step takes the orbit beyond float32's range and the
    DE was not finite; its fallback (0 in the hybrid, 0 inside the ball in
    the Mandelbulb) read as a hit. The DEs now take the step before's
    estimate there (common_lib.glsl ft_escaped_de). The GPU's hit mask must
    agree with the float64 trace of the tests' own DE (at 75 %, as in the
    fuzz)."""
    import importlib
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    w, h = 12, 8
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    formula, v = reg.view(view)
    s = scene.fractal_tracer
    for k, x in settings.items():
        setattr(s, k, x)
    assert _power_orbit_overflows(formula, s)
    s.float32_guard = True
    p = render_passes(scene, "overflow")
    real_hit, steps = _float64_hits(formula, s, v, reg, w, h)
    decided = (steps.reshape(h, w) < s.max_steps) & (p["Steps"][..., 0] < s.max_steps)
    gpu_hit = p["Depth"][..., 0] < 1e9
    assert decided.sum() >= 24
    agree = (gpu_hit == real_hit)[decided].mean()
    assert agree >= 0.75, "hit masks agree on %.0f%%; %d GPU hits, %d float64" % (
        100 * agree, gpu_hit[decided].sum(), real_hit[decided].sum())
