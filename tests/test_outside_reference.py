"""The library's formulas after the report's: their shipped GLSL DE,
evaluated on the GPU (the bake's points shader, shaders/points_comp.glsl, at
float32 like the tracer), against float64 DEs transcribed from published
implementations (tests/outside_reference.py names each source). Where our
formula deliberately differs from its source, the difference is tested on
its own: the source's unchanged DE and ours stand in the relation the
difference says. The later formulas (no tests/formula_reference.py DE) also
have their spec's float64 DE held to the source, a 2D one its rendered
escape counts, and a hybrid member its step inside a hybrid."""

import bpy
import numpy as np
import pytest

import outside_reference as outside
from helpers import in_gpu_context

FORMULAS = sorted(outside.OURS)


def _registry(ft):
    return ft.fractals.registry()


def _formula_views():
    import importlib
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    return [(f.id, k) for f in reg if f.id in outside.OURS for k in f.view_keys()]


def scene_values(ft, formula, settings):
    """Our parameter values as the scene holds them (what the GLSL reads), a
    hybrid's members' too, in outside_reference's shape."""
    v = {k: x for k, x in formula.values(settings).items() if k != "members"}
    if formula.members:
        v["members"] = {m.id: m.values(settings) for m in _registry(ft).members()}
    return v


def gpu_de(scene, ft, points):
    """The shipped DE of the scene's formula at `points` (float32 on the GPU)."""
    import importlib
    gpu_bake = importlib.import_module(ft.__name__ + ".pipeline.gpu_bake")

    def run(_depsgraph):
        return gpu_bake.gpu_point_evaluator(ft.sync.settings.snapshot(scene.fractal_tracer))(points)[0]
    return in_gpu_context(scene, run)


def sample_points(formula, values, de, n=4000, seed=7):
    """Points in the bounding ball's cube (or a cube of 2 about the origin),
    and as many again within a few thousandths of the surface: each uniform
    point sphere-traced toward the origin on the outside DE itself, then
    jittered."""
    rng = np.random.default_rng(seed)
    half = formula.bound(values) or 2.0
    p = rng.uniform(-half, half, (n, 3))
    q = p.copy()
    d = np.ones(len(p))
    direction = -q / np.linalg.norm(q, axis=1)[:, None]
    going = np.arange(len(q))
    for _ in range(120):  # only the points still marching
        d[going] = de(q[going], values)
        going = going[d[going] >= 1e-3]
        q[going] += direction[going] * d[going][:, None] * 0.9
    near = q[np.abs(d) < 1e-3]
    near = near + rng.normal(scale=2e-3 * half, size=near.shape)
    return np.concatenate([p, near])


def _agree(gpu, ref):
    return np.abs(gpu - ref) <= 2e-3 * np.abs(ref) + 2e-5


@pytest.mark.parametrize("fid,key", _formula_views())
def test_shipped_de_matches_its_outside_source(scene, ft, fid, key):
    formula = _registry(ft)[fid]
    bpy.ops.fractal_tracer.gallery_view(view=key)
    values = scene_values(ft, formula, scene.fractal_tracer)
    points = sample_points(formula, values, outside.OURS[fid])
    ref = outside.OURS[fid](points, values)
    # fractal_de is the formula's DE times its spec's STEP_FACTOR.
    gpu = gpu_de(scene, ft, points) / formula.step_factor
    assert np.isfinite(gpu).all()
    ok = _agree(gpu, ref)
    # float32 against float64: an orbit that passes within float32's reach of
    # a fold's edge or the bailout may take the other branch; at most 1 %.
    assert ok.mean() >= 0.99, "%s: %.2f%% of points agree with %s (worst %s at %s: GPU %s)" % (
        key, 100 * ok.mean(), fid, ref[~ok][:3], points[~ok][:3], gpu[~ok][:3])
    near = np.abs(ref) < 0.01
    assert near.sum() > 500 and ok[near].mean() >= 0.97, "%s near the surface: %.2f%% agree" % (
        key, 100 * ok[near].mean())


def _published_relation(fid, points, values, gpu):
    """(mask, expected GPU value) of the points where the source's unchanged
    DE and the documented difference give ours exactly."""
    pub = outside.PUBLISHED[fid](points, values)
    if fid == "MANDELBOX":
        # Where the orbit stays inside the bailout for every iteration, the
        # bailout changes nothing: ours = |z| / dr and the source's is
        # (|z| - |S - 1|) / dr - |S|^(1 - n) on the same orbit.
        z, w, de = outside.rrrola_state(points, values["scale"], values["iterations"])
        s, n = values["scale"], values["iterations"]
        stay = np.ones(len(points), dtype=bool)
        zz = outside.rrrola_state(points, s, n, bailout=values["bailout"])[0]
        stay &= np.all(zz == z, axis=1)
        return stay, pub + abs(s - 1.0) / w + abs(s) ** (1 - n)
    if fid == "SIERPINSKI":
        return np.ones(len(points), dtype=bool), pub - np.linalg.norm(values["offset"]) * values["scale"] ** (
            -values["iterations"])
    if fid == "JULIABULB":
        return np.ones(len(points), dtype=bool), np.maximum(pub, 0.0)
    if fid == "QUATERNION_JULIA":
        return np.ones(len(points), dtype=bool), pub
    if fid == "MENGER":
        # The unit box holds the unit ball, so its distance is at most |z| - 1:
        # ours <= the source's - S^-n, equal where z lies on an axis.
        return None, pub - values["scale"] ** (-values["iterations"])
    # A later formula's relation lives beside its source (outside.RELATIONS).
    return outside.RELATIONS[fid](points, values, pub)


@pytest.mark.parametrize("fid", ["MANDELBOX", "MENGER", "QUATERNION_JULIA", "SIERPINSKI", "JULIABULB"]
                         + sorted(outside.RELATIONS))
def test_difference_from_the_published_de_is_the_documented_one(scene, ft, fid):
    """The source's own DE, unchanged, at our reference parameters (which the
    source can take: outside.matches_source), against the shipped GLSL: they
    differ exactly as outside.DIFFERENCES says."""
    formula = _registry(ft)[fid]
    bpy.ops.fractal_tracer.gallery_view(view=formula.view_keys()[0])
    values = scene_values(ft, formula, scene.fractal_tracer)
    assert outside.matches_source(fid, values), "%s's first view leaves the source's parameters" % fid
    points = sample_points(formula, values, outside.OURS[fid], n=3000)
    gpu = gpu_de(scene, ft, points) / formula.step_factor
    mask, expected = _published_relation(fid, points, values, gpu)
    if mask is None:
        assert (gpu <= expected + 2e-3 * np.abs(expected) + 2e-5).all()
        return
    assert mask.mean() > 0.2, "too few points to test the difference on"
    ok = _agree(gpu[mask], expected[mask])
    assert ok.mean() >= 0.99, "%s: %.2f%% of points differ from the source as documented" % (fid, 100 * ok.mean())


def test_pseudo_kleinian_final_shape_is_the_documented_difference(scene, ft):
    """Ours keeps Knighty's loop and changes the final shape: on the source's
    state (p, DEfactor), ours is max((rxy - T) / DEfactor, 2 Thingy(p, 0)),
    Thingy at thickness 0 being 0.5 |rxy z| / |p| / DEfactor (the source's
    basic shape, its own function), in Blender's axes p.xzy."""
    formula = _registry(ft)["PSEUDO_KLEINIAN"]
    for key in formula.view_keys():
        bpy.ops.fractal_tracer.gallery_view(view=key)
        values = scene_values(ft, formula, scene.fractal_tracer)
        points = sample_points(formula, values, outside.OURS["PSEUDO_KLEINIAN"], n=3000)
        gpu = gpu_de(scene, ft, points) / formula.step_factor
        thingy0 = outside.PUBLISHED["PSEUDO_KLEINIAN"](points, dict(values, thickness=0.0))
        z, k = outside.knighty_pk_state(points[:, [0, 2, 1]], values["box"], values["size"], values["shift"],
                                        values["iterations"])
        expected = np.maximum((np.hypot(z[:, 0], z[:, 1]) - values["thickness"]) / k, 2.0 * thingy0)
        ok = _agree(gpu, expected)
        assert ok.mean() >= 0.99, "%s: %.2f%% of points as documented" % (key, 100 * ok.mean())


def _later_views():
    import importlib
    import formula_reference as fref
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    return [(f.id, k) for f in reg if f.id in outside.OURS and f.id not in fref.DE and f.is_3d
            for k in f.view_keys()]


@pytest.mark.parametrize("fid,key", _later_views())
def test_spec_de_matches_its_outside_source(scene, ft, fid, key):
    """The spec's own float64 DE (fractals/<name>.py, what the engine runs on
    the CPU: bakes, the camera's clearance), written apart from the source's
    loop, agrees with its transcription in float64 on the shared points."""
    formula = _registry(ft)[fid]
    bpy.ops.fractal_tracer.gallery_view(view=key)
    values = scene_values(ft, formula, scene.fractal_tracer)
    points = sample_points(formula, values, outside.OURS[fid], n=1500)
    ref = outside.OURS[fid](points, values)
    got = formula.cpu_de(formula.values(scene.fractal_tracer))(points) / formula.step_factor
    close = np.abs(got - ref) <= 1e-9 * np.abs(ref) + 1e-12
    # float64 against float64: only an orbit exactly on a fold's edge may
    # take the other branch.
    assert close.mean() >= 0.999, "%s: %.2f%% of points agree" % (key, 100 * close.mean())


def _plane_views():
    import importlib
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    return [(f.id, k) for f in reg if f.id in outside.ESCAPES for k in f.view_keys()]


@pytest.mark.parametrize("fid,key", _plane_views())
def test_plane_escape_counts_match_their_outside_source(scene, fid, key):
    """A 2D formula's render (48x27, the Steps pass holds each pixel's escape
    count) against its source's loop in float64 at each pixel's point on the
    plane z = 0 (the seed camera's ray through the pixel centre)."""
    import cpu_reference as ref
    from helpers import render_passes
    w, h = 48, 27
    scene.render.resolution_x, scene.render.resolution_y = w, h
    bpy.ops.fractal_tracer.gallery_view(view=key)
    import importlib
    formula, view = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry().view(key)
    values = formula.values(scene.fractal_tracer)
    got = render_passes(scene)["Steps"][..., 0]
    o, d, _f = ref.seed_rays(view["eye"], view["front"], w, h, view.get("up", (0.0, 1.0, 0.0)))
    on_plane = o + d * (-o[:, 2] / d[:, 2])[:, None]
    expected = outside.ESCAPES[fid](on_plane[:, :2], values).reshape(h, w)
    assert len(np.unique(expected)) > 5, "%s: the view shows too little of the set to test" % key
    same = got == expected
    # float32 against float64: near the set's edge an orbit passes close to
    # the set for many steps, its float32 rounding grows by |z'| each step and
    # the counts part; the pixels that escape early (under 20 steps) count as
    # the source, all but one in a hundred.
    early = expected < 20
    assert early.mean() > 0.3, "%s: too few pixels escape early to test" % key
    assert same[early].mean() >= 0.99 and same.mean() >= 0.9, (
        "%s: %.1f%% of early and %.1f%% of all pixels count as the source (first: GPU %s, source %s)" % (
            key, 100 * same[early].mean(), 100 * same.mean(), got[~same][:5], expected[~same][:5]))


def _later_members():
    import importlib
    import formula_reference as fref
    reg = importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()
    return [m.id for m in reg.members() if m.id in outside.OURS and m.id not in fref.DE]


@pytest.mark.parametrize("fid", _later_members())
def test_later_member_in_a_hybrid_matches_its_outside_step(scene, ft, fid):
    """A later formula as the hybrid's second member (Mandelbulb, then it, in
    turn; its own estimate, linear or logarithmic): the shipped hybrid GLSL
    against the hybrid's reference, whose step for it is the source's
    (outside.HYBRID_STEPS)."""
    reg = _registry(ft)
    formula = reg["HYBRID"]
    bpy.ops.fractal_tracer.gallery_view(view="hybrid/bulb_box")
    s = scene.fractal_tracer
    s.hybrid_formula_b = fid
    s.hybrid_distance_estimate = reg[fid].hybrid_de
    values = scene_values(ft, formula, s)
    rng = np.random.default_rng(3)
    points = rng.uniform(-1.5, 1.5, (3000, 3))
    ref = outside.OURS["HYBRID"](points, values)
    gpu = gpu_de(scene, ft, points) / formula.step_factor
    assert np.isfinite(gpu).all()
    ok = _agree(gpu, ref)
    assert ok.mean() >= 0.99, "%s in a hybrid: %.2f%% of points agree (worst %s at %s: GPU %s)" % (
        fid, 100 * ok.mean(), ref[~ok][:3], points[~ok][:3], gpu[~ok][:3])
