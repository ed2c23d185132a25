"""The Colour setting (pipeline/colour.py, shaders/trace_lib.glsl ft_gradient):
an orbit trap of each hit's orbit through a ColorRamp the artist edits.
Expectations from outside the shader: a float64 orbit of the Mandelbulb
at each hit (from the Depth pass) through Blender's own ColorRamp.evaluate,
and for every registered formula, colours that vary over the surface and
lie on the ramp."""

import bpy
import numpy as np
import pytest

import cpu_reference as ref
from helpers import hit_mask, render_passes

W, H = 96, 54


def _registry():
    import importlib
    return importlib.import_module("bl_ext.user_default.fractal_tracer").fractals.registry()


def _gradient(scene, stops):
    """A gradient made as the New button makes it, set to these (position, rgba) stops."""
    bpy.ops.fractal_tracer.new_gradient()
    tree = scene.fractal_tracer.gradient
    ramp = next(n for n in tree.nodes if n.bl_idname == 'ShaderNodeValToRGB').color_ramp
    while len(ramp.elements) > len(stops):
        ramp.elements.remove(ramp.elements[-1])
    for element, (position, rgba) in zip(ramp.elements, stops):
        element.position = position
        element.color = rgba
    return ramp


def _flat(scene, view, **settings):
    """Step Occlusion with no occlusion: a hit's colour is its albedo."""
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.view_layers[0].use_pass_z = True
    bpy.ops.fractal_tracer.gallery_view(view=view)
    s = scene.fractal_tracer
    s.shading = 'SEED'
    s.ao_strength = 0.0
    for k, v in settings.items():
        setattr(s, k, v)


def _mandelbulb_orbit(p, point, iterations=4, power=8.0, escape=2.0):
    """float64: the orbit's nearest approach to `point`, and the share of
    the iterations run before it escaped (as the GLSL's contract defines)."""
    z = p.copy()
    trap = np.full(len(p), np.inf)
    done = np.zeros(len(p))
    alive = np.ones(len(p), dtype=bool)
    for _ in range(iterations):
        r = np.linalg.norm(z, axis=1)
        alive &= r <= escape
        theta = np.arctan2(np.hypot(z[:, 0], z[:, 1]), z[:, 2]) * power
        phi = np.arctan2(z[:, 1], z[:, 0]) * power
        z_new = (r ** power)[:, None] * np.stack(
            [np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta), np.cos(theta)], 1) + p
        z = np.where(alive[:, None], z_new, z)
        trap = np.where(alive, np.minimum(trap, np.linalg.norm(z - point, axis=1)), trap)
        done += alive
    return trap, done / iterations


def _hits(scene, passes):
    """float64 positions of the hit pixels (the centre ray at the Depth pass)."""
    formula, v = _registry().view("mandelbulb/default")
    o, d, f = ref.seed_rays(v["eye"], v["front"], W, H)
    hit = hit_mask(passes).reshape(-1)
    t = passes["Depth"][..., 0].reshape(-1) / (d @ f)
    return hit, o[hit] + d[hit] * t[hit, None]


def test_point_trap_and_iterations_follow_a_float64_orbit(scene):
    point = (0.1, -0.3, 0.2)
    _flat(scene, "mandelbulb/default", colour='TRAP_POINT', trap_point=point, gradient_scale=0.8,
          gradient_offset=-0.1)
    ramp = _gradient(scene, [(0.0, (0.0, 0.0, 0.0, 1.0)), (0.5, (1.0, 0.2, 0.0, 1.0)), (1.0, (0.2, 0.6, 1.0, 1.0))])
    passes = render_passes(scene, "point")
    hit, p = _hits(scene, passes)
    assert hit.mean() > 0.1
    trap, share = _mandelbulb_orbit(p, np.array(point))
    expected = np.array([ramp.evaluate(float(np.clip(x * 0.8 - 0.1, 0.0, 1.0)))[:3] for x in trap])
    got = passes["Combined"][..., :3].reshape(-1, 3)[hit]
    close = np.abs(got - expected).max(axis=1) < 0.03
    assert close.mean() >= 0.95, "%.1f%% of hits off the float64 orbit's colour" % (100 * (1 - close.mean()))
    assert np.ptp(expected[:, 0]) > 0.3, "the view tests nothing: the trap hardly varies"

    s = scene.fractal_tracer
    s.colour, s.gradient_scale, s.gradient_offset = 'ITERATIONS', 1.0, 0.0
    passes = render_passes(scene, "iterations")
    hit2, p = _hits(scene, passes)
    _trap, share = _mandelbulb_orbit(p, np.array(point))
    expected = np.array([ramp.evaluate(float(x))[:3] for x in share])
    got = passes["Combined"][..., :3].reshape(-1, 3)[hit2]
    # A hit lies on the 4th iteration's escape boundary: float32 and float64
    # disagree on its side there for some pixels.
    close = np.abs(got - expected).max(axis=1) < 0.03
    assert close.mean() >= 0.8, "%.1f%% of hits off the float64 iteration count" % (100 * (1 - close.mean()))
    assert len(np.unique(np.round(share, 3))) >= 2


FORMULAS = [f.id for f in _registry()]


@pytest.mark.parametrize("fid", FORMULAS)
def test_every_formula_colours_each_trap_differently(scene, fid):
    """Each trap through a grey ramp: the hit colours are grey (on the
    ramp), vary over the surface, and differ between the traps. No orbit is
    compared here (test_point_trap_and_iterations_follow_a_float64_orbit
    does that, on the Mandelbulb)."""
    formula = _registry()[fid]
    _flat(scene, formula.view_keys()[0], colour='TRAP_POINT', trap_point=(0.3, 0.2, 0.1),
          trap_plane=(0.3, 0.5, 0.8), gradient_repeat=True, gradient_scale=3.0)
    _gradient(scene, [(0.0, (0.0, 0.0, 0.0, 1.0)), (1.0, (1.0, 1.0, 1.0, 1.0))])
    images = {}
    for source in ('TRAP_POINT', 'TRAP_PLANE', 'TRAP_ORIGIN'):
        scene.fractal_tracer.colour = source
        passes = render_passes(scene, source)
        hit = hit_mask(passes)
        assert hit.mean() > 0.05
        c = passes["Combined"][..., :3][hit]
        assert np.abs(c - c.mean(axis=1, keepdims=True)).max() < 1e-3, "%s: colours off the grey ramp" % source
        assert c[:, 0].std() > 0.02, "%s: one colour over the whole surface" % source
        images[source] = c[:, 0]
    assert np.abs(images['TRAP_POINT'] - images['TRAP_PLANE']).mean() > 0.01
    assert np.abs(images['TRAP_PLANE'] - images['TRAP_ORIGIN']).mean() > 0.01


def test_gradient_edits_and_keys_change_the_frame(scene):
    """Editing the ramp changes the image; a keyed ramp colour and a keyed
    Scale are evaluated per frame; no gradient renders the default one."""
    _flat(scene, "mandelbulb/default", colour='TRAP_ORIGIN')
    default = render_passes(scene, "default")["Combined"]
    hit = hit_mask(render_passes(scene, "mask"))
    ramp = _gradient(scene, [(0.0, (0.0, 0.0, 0.0, 1.0)), (1.0, (1.0, 1.0, 1.0, 1.0))])
    grey = render_passes(scene, "grey")["Combined"]
    assert np.abs(grey - default)[hit].max() > 0.1
    element = ramp.elements[1]
    element.color = (1.0, 0.0, 0.0, 1.0)
    element.keyframe_insert("color", frame=1)
    element.color = (0.0, 0.0, 1.0, 1.0)
    element.keyframe_insert("color", frame=2)
    s = scene.fractal_tracer
    s.gradient_scale = 1.0
    s.keyframe_insert("gradient_scale", frame=1)
    s.gradient_scale = 0.5
    s.keyframe_insert("gradient_scale", frame=2)
    scene.frame_set(1)
    one = render_passes(scene, "one")["Combined"][..., :3][hit]
    scene.frame_set(2)
    two = render_passes(scene, "two")["Combined"][..., :3][hit]
    assert one[:, 2].max() < 1e-3 < one[:, 0].max(), "frame 1's ramp is red"
    assert two[:, 0].max() < 1e-3 < two[:, 2].max(), "frame 2's ramp is blue"


def test_a_flat_trap_plane_is_refused_naming_it(scene):
    _flat(scene, "mandelbulb/default", colour='TRAP_PLANE', trap_plane=(0.0, 0.0, 0.0))
    with pytest.raises(RuntimeError, match=r"Trap Plane \(trap_plane\) needs a non-zero normal"):
        render_passes(scene, "flat")


def test_the_shading_panel_shows_the_gradient(scene):
    """The Shading panel's own draw(): the formula's colouring asks for
    nothing more; a trap shows the gradient's datablock (New Gradient makes
    one), its ColorRamp in Blender's widget once there is one, and the
    trap's own setting."""
    from helpers import draw_panels
    s = scene.fractal_tracer
    s.shading = 'LIT'

    def draw():
        layout = draw_panels(scene, "RENDER_PT_fractal_tracer_shading")
        return layout

    assert "colour" in draw().props and not draw().templates
    s.colour = 'TRAP_POINT'
    layout = draw()
    assert ("ID", s, "gradient", "fractal_tracer.new_gradient") in layout.templates
    assert not any(t[0] == "COLOR_RAMP" for t in layout.templates)
    assert "trap_point" in layout.props and "trap_plane" not in layout.props
    bpy.ops.fractal_tracer.new_gradient()
    s.colour = 'TRAP_PLANE'
    layout = draw()
    ramps = [t for t in layout.templates if t[0] == "COLOR_RAMP"]
    assert ramps and ramps[0][1].bl_idname == 'ShaderNodeValToRGB' and ramps[0][2] == "color_ramp"
    assert "trap_plane" in layout.props and "trap_point" not in layout.props
