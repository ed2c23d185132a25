"""Lit shading's lights (pipeline/lighting.py, shaders/trace_lib.glsl): the
scene's Sun lights and World, shadows marched along the DE, DE occlusion.
Expectations from outside the shader: a convex ball casts no shadow on
itself, a float64 march towards the sun (cpu_reference) says which Hall of
Pillars pixels are shadowed, and the World's colour is the background."""

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from helpers import render_passes

W, H = 96, 54


def _lit(scene, view, **settings):
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.view_layers[0].use_pass_z = scene.view_layers[0].use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    s = scene.fractal_tracer
    s.shading = 'LIT'
    for k, v in settings.items():
        setattr(s, k, v)


def _ball(scene, **settings):
    # One iteration of the Mandelbulb: 0.5 log(r) r / dr is zero on the unit sphere.
    _lit(scene, "mandelbulb/default", mandelbulb_iterations=1, **settings)


def _colour(scene, name):
    return render_passes(scene, name)["Combined"][..., :3]


def test_a_convex_ball_casts_no_shadow_on_itself(scene):
    _ball(scene, de_ao=False, soft_shadows=False)
    plain = render_passes(scene, "plain")
    scene.fractal_tracer.soft_shadows = True
    shadowed = _colour(scene, "shadows")
    hit = plain["Depth"][..., 0] < 1e9
    l = np.array(tuple(scene.fractal_tracer.light_direction))
    l /= np.linalg.norm(l)
    lit_side = hit & ((plain["Normal"] @ l) > 0.2)
    assert lit_side.mean() > 0.02
    diff = np.abs(shadowed - plain["Combined"][..., :3]).max(axis=-1)
    assert (diff[lit_side] < 1e-3).mean() > 0.99, "false shadow on %.1f%% of the lit side" % (
        100 * (diff[lit_side] >= 1e-3).mean())


def test_shadows_agree_with_a_float64_march_to_the_sun(scene):
    """The Menger sponge's face, lit obliquely: the holes' walls and floors
    lie in the shadow of the face around them."""
    import formula_reference as fref
    from conftest import FT
    formula, v = FT.fractals.registry().view("menger/face")
    _lit(scene, "menger/face", de_ao=False, soft_shadows=False, ambient=0.0, render_samples=1,
         light_direction=(0.55, 0.35, 0.76))
    plain = render_passes(scene, "plain")
    scene.fractal_tracer.soft_shadows = True
    scene.view_layers[0].use_pass_shadow = True
    shadowed_passes = render_passes(scene, "shadows")
    shadowed = shadowed_passes["Combined"][..., :3]
    s = scene.fractal_tracer
    l = np.array(tuple(s.light_direction))
    l /= np.linalg.norm(l)
    # Pixels facing the light: with no ambient each is its plain colour
    # (lit) or black (in shadow).
    base = plain["Combined"][..., :3].mean(-1)
    normal = plain["Normal"]
    candidates = (plain["Depth"][..., 0] < 1e9) & (base > 0.05) & ((normal @ l) > 0.3)
    gpu_shadow = shadowed.mean(-1) < 0.5 * base
    # The float64 reference: from each hit (the pixel's centre ray at the
    # Depth pass), just off the surface, a sphere trace towards the light.
    o, d, f = ref.seed_rays(v["eye"], v["front"], W, H)
    t = plain["Depth"][..., 0].reshape(-1) / (d @ f)  # both top row first
    idx = np.nonzero(candidates.reshape(-1))[0]
    idx = np.random.default_rng(1).choice(idx, size=min(400, len(idx)), replace=False)
    n = normal.reshape(-1, 3)[idx]
    start = o[idx] + d[idx] * t[idx, None] + n * (0.02 * t[idx, None] / H)
    values = formula.reference_values()
    values.update(v.get("parameters") or {})
    de = lambda q: formula.step_factor * fref.DE["MENGER"](q, values)  # noqa: E731
    _t, blocked, _steps = ref.sphere_trace(de, start, np.ascontiguousarray(np.broadcast_to(l, start.shape)),
                                           max_steps=3000, epsilon=1e-5, view_distance=s.view_distance)
    assert 0.05 < blocked.mean() < 0.95, "the view tests nothing: %.2f of lit pixels shadowed" % blocked.mean()
    gpu = gpu_shadow.reshape(-1)[idx]
    agree = (gpu == blocked).mean()
    assert agree >= 0.95, "GPU shadows agree with the float64 march on %.1f%% of lit pixels" % (100 * agree)
    # The Shadow pass says the same: the share of the sun's light that arrives.
    shadow_pass = shadowed_passes["Shadow"][..., 0].reshape(-1)[idx]
    agree = ((shadow_pass < 0.5) == blocked).mean()
    assert agree >= 0.95, "the Shadow pass agrees with the float64 march on %.1f%% of lit pixels" % (100 * agree)


def test_scene_sun_and_world_light_the_frame(scene):
    _ball(scene, de_ao=False, soft_shadows=False)
    plain = render_passes(scene, "builtin")
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    scene.collection.objects.link(sun)
    sun.data.color = (1.0, 0.2, 0.1)
    sun.data.energy = 1.0
    # Shining along -Z of its object: as the camera looks, from behind it.
    sun.matrix_world = scene.camera.matrix_world.normalized()
    towards = np.array(scene.camera.matrix_world.col[2][:3])
    towards /= np.linalg.norm(towards)
    scene.fractal_tracer.light_direction = (0.0, 1.0, 0.0)  # ignored while a Sun exists
    world = bpy.data.worlds.new("World")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True  # 5.0 always uses them (and deprecates the switch)
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.1, 0.3, 0.6, 1.0)
    scene.world = world
    lit = render_passes(scene, "scene_lights")
    hit = lit["Depth"][..., 0] < 1e9
    colour = lit["Combined"][..., :3]
    # Misses show the World's colour as set.
    assert np.allclose(colour[~hit], (0.1, 0.3, 0.6), atol=1e-5)
    # The side facing the sun is red-lit; the built-in light's is not.
    facing = hit & ((lit["Normal"] @ towards) > 0.5)
    assert facing.mean() > 0.02
    assert (colour[facing][:, 0] > 1.5 * colour[facing][:, 1]).mean() > 0.95
    assert not np.allclose(colour[hit], plain["Combined"][..., :3][hit], atol=1e-3)
    scene.fractal_tracer.use_world = False
    builtin_sky = render_passes(scene, "no_world")["Combined"][..., :3]
    assert not np.allclose(builtin_sky[~hit], (0.1, 0.3, 0.6), atol=1e-2)


def test_occlusion_darkens_crevices_not_a_ball(scene):
    _ball(scene, soft_shadows=False, de_ao=False)
    off = _colour(scene, "ball_off")
    scene.fractal_tracer.de_ao = True
    on = _colour(scene, "ball_on")
    hit = off.mean(-1) > 0
    ratio = on.mean(-1)[hit] / np.maximum(off.mean(-1)[hit], 1e-6)
    assert np.median(ratio) > 0.85, np.median(ratio)  # nothing folds back over a ball
    _lit(scene, "hall_of_pillars/intricate_geometry", soft_shadows=False, de_ao=False)
    off = _colour(scene, "pillars_off")
    scene.fractal_tracer.de_ao = True
    on = _colour(scene, "pillars_on")
    ratio = on.mean(-1) / np.maximum(off.mean(-1), 1e-6)
    assert (ratio < 0.7).mean() > 0.02 and (ratio > 0.95).mean() > 0.2, np.percentile(ratio, [5, 50, 95])


@pytest.mark.parametrize("k", [1, 5, 17])
def test_each_sample_takes_its_own_point_of_the_suns_disk(ft, scene, k):
    s = scene.fractal_tracer
    base = ft.pipeline.lighting.builtin(s)
    d0 = np.array(base.suns[0][0])
    tan_half = base.suns[0][2]
    dk = np.array(base.for_sample(k).suns[0][0])
    assert abs(np.linalg.norm(dk) - 1) < 1e-12
    angle = np.arccos(np.clip(dk @ d0, -1, 1))
    assert 0 < angle <= np.arctan(tan_half) + 1e-9
    assert base.for_sample(0) is base


def test_ao_pass_is_the_occlusion_that_darkens_the_frame(scene):
    """With Ambient 1 the built-in light is the sky alone, so Combined is
    the albedo times the occlusion: the AO pass is their ratio."""
    _lit(scene, "hall_of_pillars/intricate_geometry", soft_shadows=False, de_ao=False, ambient=1.0, ao_strength=0.0,
         use_world=False)
    scene.view_layers[0].use_pass_ambient_occlusion = True
    off = render_passes(scene, "ao_off")
    assert np.allclose(off["AO"], 1.0), "no occlusion term: AO is 1"
    scene.fractal_tracer.de_ao = True
    on = render_passes(scene, "ao_on")
    hit = on["Depth"][..., 0] < 1e9
    albedo = off["Combined"][..., :3][hit].mean(-1)
    bright = albedo > 0.05
    ratio = on["Combined"][..., :3][hit].mean(-1)[bright] / albedo[bright]
    ao = on["AO"][..., 0][hit][bright]
    assert np.abs(ratio - ao).max() < 1e-3
    assert (ao < 0.7).mean() > 0.02, "the view tests nothing: no crevice occluded"
    assert np.allclose(on["AO"][~hit], 1.0) and np.allclose(on["AO"][..., 0], on["AO"][..., 2])


@pytest.mark.parametrize("falloff,power", [('QUADRATIC', 2.0), ('LINEAR', 1.0), ('INVERSE_QUADRATIC', 0.5)])
def test_mist_pass_and_fog_follow_the_worlds_mist(scene, falloff, power):
    """Mist as Cycles computes it, from the ray's distance to the camera
    (the Depth pass over the ray's cosine here, in float64); Fog from Mist
    blends the frame into the World's colour by the same amount."""
    _lit(scene, "mandelbulb/default", soft_shadows=False, de_ao=False)
    world = bpy.data.worlds.new("World")
    scene.world = world
    m = world.mist_settings
    m.start, m.depth, m.falloff = 1.6, 0.6, falloff
    vl = scene.view_layers[0]
    vl.use_pass_mist = True
    clear = render_passes(scene, "clear")
    hit = clear["Depth"][..., 0] < 1e9
    formula, v = __import__("conftest").FT.fractals.registry().view("mandelbulb/default")
    _o, d, f = ref.seed_rays(v["eye"], v["front"], W, H)
    dist = clear["Depth"][..., 0].reshape(-1) / (d @ f)
    expected = np.clip((dist - m.start) / m.depth, 0.0, 1.0) ** power
    mist = clear["Mist"][..., 0].reshape(-1)
    assert np.abs(mist - expected)[hit.reshape(-1)].max() < 2e-3
    assert 0.1 < expected[hit.reshape(-1)].mean() < 0.9, "the view tests nothing"
    assert np.allclose(mist[~hit.reshape(-1)], 1.0)
    scene.fractal_tracer.fog_from_mist = True
    fogged = render_passes(scene, "fogged")["Combined"][..., :3].reshape(-1, 3)
    plain = clear["Combined"][..., :3].reshape(-1, 3)
    background = plain[~hit.reshape(-1)][0]  # the World's colour (test_scene_sun_and_world_light_the_frame)
    want = plain + (background - plain) * mist[:, None]
    assert np.abs(fogged - want)[hit.reshape(-1)].max() < 2e-3



@pytest.mark.parametrize("path", [dict(backend='FRAGMENT'), dict(compact_rays=True),
                                  dict(acceleration='TEMPORAL_CACHE')])
def test_light_passes_are_the_same_through_every_trace_path(scene, path):
    """The fragment entry, compute rounds and the temporal cache's (cold)
    frame write the same AO, Shadow and Mist as the plain compute trace."""
    _lit(scene, "hall_of_pillars/intricate_geometry")
    world = bpy.data.worlds.new("World")
    scene.world = world
    vl = scene.view_layers[0]
    vl.use_pass_ambient_occlusion = vl.use_pass_shadow = vl.use_pass_mist = True
    depth = render_passes(scene, "depth")["Depth"][..., 0]
    # Mist over the view's own depths, so the pass varies.
    world.mist_settings.start, world.mist_settings.depth = 0.0, 2.0 * float(np.median(depth[depth < 1e9]))
    plain = render_passes(scene, "plain")
    for name in ("AO", "Shadow", "Mist"):
        v = plain[name][..., 0]
        assert v.min() < 0.9 and v.max() > 0.1, "%s: the view tests nothing" % name
    for k, v in path.items():
        setattr(scene.fractal_tracer, k, v)
    other = render_passes(scene, "other")
    for name in ("AO", "Shadow", "Mist"):
        assert np.abs(other[name] - plain[name]).max() < 1e-4, name


def test_the_light_tab_draws_what_lit_shading_reads(scene):
    """Properties > Light under this engine: the light's datablock and a
    panel of what pipeline/lighting.py reads of a Sun (Color, Strength, Angle);
    a Point, Spot or Area light is said to be unused there."""
    from bl_ext.user_default.fractal_tracer.ui import panels
    from helpers import LayoutRecorder
    assert panels.ENGINE in bpy.types.DATA_PT_context_light.COMPAT_ENGINES
    sun = bpy.data.lights.new("Key", 'SUN')

    def draw(light):
        layout = LayoutRecorder()
        ctx = type("Ctx", (), {"scene": scene, "light": light, "engine": panels.ENGINE})()
        assert panels.DATA_PT_fractal_tracer_light.poll(ctx)
        panels.DATA_PT_fractal_tracer_light.draw(type("P", (), {"layout": layout})(), ctx)
        return layout

    scene.fractal_tracer.shading = 'LIT'
    layout = draw(sun)
    assert layout.props == ["type", "color", "energy", "angle"] and not layout.labels
    sun.type = 'POINT'
    layout = draw(sun)
    assert layout.props == ["type"] and any("not used" in text for text in layout.labels)


def test_a_light_that_is_not_a_sun_is_named_in_the_render_warning(scene, capfd):
    """Lit shading lights with Suns only: a Point light leaves the frame as
    it was and is named in the render's warning."""
    _ball(scene, de_ao=False, soft_shadows=False)
    plain = render_passes(scene, "no_lamp")
    lamp = bpy.data.objects.new("Lamp", bpy.data.lights.new("Lamp", 'POINT'))
    scene.collection.objects.link(lamp)
    capfd.readouterr()
    with_lamp = render_passes(scene, "lamp")
    out = capfd.readouterr()
    assert "not used: Lamp (Point)" in out.out + out.err
    np.testing.assert_array_equal(with_lamp["Combined"], plain["Combined"])
