"""The scene's material (Shading panel; shaders/trace_lib.glsl ft_shade,
ft_ggx, ft_glow): GGX highlights where the mirror direction meets the sun,
the glow of rays that passed close, each term compiled out when off, and
every material setting keyable and finite over its whole range.

Expectations from outside the shader: on the one-iteration Mandelbulb (the
unit sphere: the hit point is its normal) the mirror direction of the
camera's view about the Normal pass, against the key light's direction."""

import bpy
import numpy as np
import pytest

from helpers import render_passes

W, H = 64, 36

# Every material setting: (property, the switch that compiles its term in).
SETTINGS = (("base_colour", None), ("specular", "use_specular"), ("roughness", "use_specular"),
            ("rim_colour", "use_rim"), ("rim_strength", "use_rim"), ("rim_falloff", "use_rim"),
            ("glow_colour", "use_glow"), ("glow_strength", "use_glow"), ("glow_steps", "use_glow"),
            ("emission_colour", "use_emission"), ("emission_strength", "use_emission"),
            ("reflection", "use_reflection"), ("de_ao_taps", "de_ao"))


def _lit(scene, view="mandelbulb/default", **settings):
    scene.render.resolution_x, scene.render.resolution_y = W, H
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_normal = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    s = scene.fractal_tracer
    s.shading = 'LIT'
    for k, v in settings.items():
        setattr(s, k, v)


def _mirror_towards_sun(scene, passes):
    """Per pixel: the cosine between the sun and the view's mirror
    direction about the normal (the sphere's hit point is its normal)."""
    n = passes["Normal"][..., :3].astype(np.float64)
    eye = np.array(scene.camera.matrix_world.translation)
    v = eye - n
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    r = 2.0 * (n * v).sum(-1, keepdims=True) * n - v
    l = np.array(tuple(scene.fractal_tracer.light_direction))
    return r @ (l / np.linalg.norm(l))


def test_roughness_zero_is_a_highlight_where_the_mirror_meets_the_sun(scene):
    _lit(scene, mandelbulb_iterations=1, soft_shadows=False, de_ao=False, use_specular=False)
    diffuse = render_passes(scene, "diffuse")
    hit = diffuse["Depth"][..., 0] < 1e9
    cos = _mirror_towards_sun(scene, diffuse)
    s = scene.fractal_tracer
    s.use_specular = True
    added = {}
    for roughness in (0.0, 1.0):
        s.roughness = roughness
        added[roughness] = (render_passes(scene, "rough%g" % roughness)["Combined"][..., :3]
                            - diffuse["Combined"][..., :3]).mean(-1)
    sharp, broad = added[0.0], added[1.0]
    peak = np.unravel_index(np.argmax(np.where(hit, sharp, -1.0)), sharp.shape)
    assert sharp[peak] > 0.5, "no highlight at roughness 0 (%.3f)" % sharp[peak]
    assert cos[peak] > 0.98, "the highlight is not where the mirror direction meets the sun (cos %.3f)" % cos[peak]
    far = hit & (cos < 0.8)
    assert far.mean() > 0.2 and np.abs(sharp[far]).max() < 0.02, "roughness 0 lights pixels far from the mirror"
    assert np.all(sharp[hit] >= -1e-6) and np.all(broad[hit] >= -1e-6)
    assert np.abs(broad[hit]).max() < 0.05, "roughness 1 still has a highlight (%.3f)" % np.abs(broad[hit]).max()


def test_terms_off_leave_the_image_as_it_was(scene):
    """Off, a term is compiled out: its settings, at their extremes, change
    nothing (today's image itself is pinned by test_one_loop and test_port)."""
    _lit(scene, soft_shadows=False)
    before = render_passes(scene, "before")
    s = scene.fractal_tracer
    s.glow_strength, s.glow_steps, s.glow_colour = 100.0, 1.0, (1.0, 0.0, 0.0)
    s.specular, s.roughness, s.rim_strength, s.emission_strength = 1.0, 0.0, 10.0, 100.0
    s.base_colour = (1.0, 0.0, 0.0)
    after = render_passes(scene, "after")
    for name in ("Combined", "Depth", "Steps", "Normal"):
        assert np.array_equal(before[name], after[name]), name


def test_glow_halos_the_misses_near_the_fractal(scene):
    _lit(scene, soft_shadows=False, de_ao=False)
    plain = render_passes(scene, "plain")
    s = scene.fractal_tracer
    s.use_glow, s.glow_colour, s.glow_strength, s.glow_steps = True, (0.0, 0.0, 1.0), 1.0, 40.0
    glow = render_passes(scene, "glow")
    miss = plain["Depth"][..., 0] > 1e9
    added = glow["Combined"][..., 2] - plain["Combined"][..., 2]
    steps = plain["Steps"][..., 0]
    expected = np.clip(steps / 40.0, 0.0, 1.0) ** 2
    assert np.allclose(added[miss], expected[miss], atol=2e-3)
    assert added[miss].max() > 0.2 and np.percentile(added[miss], 10) < 0.05, "no halo, or a flat one"
    assert np.array_equal(glow["Combined"][..., 0], plain["Combined"][..., 0]), "the glow's colour leaked"


@pytest.mark.parametrize("name,switch", SETTINGS, ids=[s[0] for s in SETTINGS])
def test_material_settings_are_finite_at_their_extremes_and_keyable(scene, name, switch):
    _lit(scene, colour='BASE' if name == "base_colour" else 'FORMULA', soft_shadows=False)
    scene.render.resolution_x, scene.render.resolution_y = 32, 18
    s = scene.fractal_tracer
    if switch:
        setattr(s, switch, True)
    prop = s.bl_rna.properties[name]
    size = getattr(prop, "array_length", 0)
    low, high = prop.hard_min, prop.hard_max
    images = []
    for frame, value in ((1, low), (2, high)):
        setattr(s, name, (value,) * size if size else value)
        s.keyframe_insert(name, frame=frame)
    for frame in (1, 2):
        scene.frame_set(frame)
        combined = render_passes(scene, "f%d" % frame)["Combined"]
        assert np.isfinite(combined).all(), "%s at frame %d is not finite" % (name, frame)
        images.append(combined)
    assert not np.array_equal(images[0], images[1]), "keying %s from %g to %g changed nothing" % (name, low, high)


def test_a_convex_ball_reflects_the_world_by_fresnel(scene):
    """The unit sphere's reflected rays all leave it (it is convex): each
    hit is its unreflected colour mixed towards the World's colour by
    Schlick's fresnel at the view's angle, and the bounce's DE
    evaluations count."""
    _lit(scene, mandelbulb_iterations=1, soft_shadows=False, de_ao=False)
    world = bpy.data.worlds.new("Plain")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True
    bg = next(n for n in world.node_tree.nodes if n.type == 'BACKGROUND')
    bg.inputs["Color"].default_value = (0.1, 0.6, 0.3, 1.0)
    bg.inputs["Strength"].default_value = 1.0
    scene.world = world
    plain = render_passes(scene, "plain")
    s = scene.fractal_tracer
    s.use_reflection, s.reflection = True, 0.3
    mirrored = render_passes(scene, "mirror")
    hit = plain["Depth"][..., 0] < 1e9
    n = plain["Normal"][..., :3].astype(np.float64)
    eye = np.array(scene.camera.matrix_world.translation)
    v = eye - n
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    nv = np.clip((n * v).sum(-1), 0.0, 1.0)[..., None]
    fresnel = 0.3 + 0.7 * (1.0 - nv) ** 5
    expected = plain["Combined"][..., :3] * (1.0 - fresnel) + np.array([0.1, 0.6, 0.3]) * fresnel
    # Away from the silhouette, where the normal pass's direction is exact.
    inner = hit & (nv[..., 0] > 0.2)
    assert inner.mean() > 0.2
    # (the hit point taken as its normal: within a hit epsilon of the sphere)
    assert np.allclose(mirrored["Combined"][..., :3][inner], expected[inner], atol=0.02)
    assert (mirrored["Steps"][..., 0][hit] > plain["Steps"][..., 0][hit]).all()
    assert np.array_equal(mirrored["Depth"], plain["Depth"])


def test_a_non_finite_material_setting_is_named(scene):
    _lit(scene, use_specular=True)
    scene.fractal_tracer.roughness = float("nan")
    with pytest.raises(RuntimeError, match=r"Roughness \(roughness\) is not finite"):
        render_passes(scene)


def test_the_shading_panel_shows_every_material_setting(scene):
    """The Shading panel's own draw() in Lit: each term's switch and its
    settings, Base Colour with Colour: Base Colour; none of it in Seed."""
    from helpers import draw_panels
    s = scene.fractal_tracer

    def draw():
        layout = draw_panels(scene, "RENDER_PT_fractal_tracer_shading")
        return layout.props

    s.shading, s.colour = 'LIT', 'BASE'
    props = draw()
    for name, switch in SETTINGS:
        assert name in props, name
        assert switch is None or switch in props, switch
    assert "use_reflection" in props
    s.shading = 'SEED'
    assert "use_specular" not in draw() and "base_colour" in draw()


@pytest.mark.parametrize("switch,field", [("use_specular", "specular"), ("use_rim", "rim"), ("use_glow", "glow"),
                                          ("use_emission", "emission"), ("use_reflection", "reflect")])
def test_each_term_is_its_own_variant_and_only_in_lit(scene, ft, switch, field):
    fp = ft.pipeline.frame_plan
    s = scene.fractal_tracer
    s.shading = 'LIT'

    def key():
        return fp.plan(s, None, None, False, ft.pipeline.options.TraceOptions()).shaders[0]

    off = key()
    setattr(s, switch, True)
    on = key()
    assert getattr(on, field) and not getattr(off, field)
    assert [f for f in on.__dataclass_fields__ if getattr(on, f) != getattr(off, f)] == [field]
    s.shading = 'SEED'
    assert not getattr(key(), field)
