"""The formula registry's claim: a new formula is one GLSL file and one spec
in a folder, and with no other file edited it renders, invalidates the
cache, is checked for staleness in a bake and shows its own panel. Plus the
pure parts (packing, names, spec errors) without rendering."""

import os
import textwrap

import addon_utils
import bpy
import numpy as np
import pytest

from helpers import hit_mask, render_animation_frames, render_passes

MODULE = "bl_ext.user_default.fractal_tracer"

SPEC = '''
"""A test formula: a ball of adjustable radius, offset along x."""
import numpy as np
ID = 'TEST_BALL'
LABEL = "Test Ball"
PREFIX = "test_ball"
PARAMETERS = (
    dict(name="radius", label="Ball Radius", default=1.0, min=0.1, max=3.0, description="Radius of the ball"),
    dict(name="centre", type='VECTOR', label="Centre", default=(0.5, 0.0, 0.0), min=-2.0, max=2.0),
)
TERMINATION = dict(max_steps=200, hit_epsilon=1e-5, view_distance=50.0)
VIEWS = (dict(name="front", eye=(0.5, 0.0, 4.0), front=(0.0, 0.0, -1.0)),)

def bound(v):
    return float(np.linalg.norm(v["centre"])) + v["radius"]

def de(p, v):
    return np.linalg.norm(p - np.asarray(v["centre"]), axis=1) - v["radius"]
'''

GLSL = '''
#include "common_lib.glsl"
float test_ball_de(vec3 p) { return length(p - TEST_BALL_CENTRE) - TEST_BALL_RADIUS; }
vec3 test_ball_albedo(vec3 p) { return vec3(0.8, 0.4, 0.2); }
'''


@pytest.fixture
def extra_formula(tmp_path, monkeypatch):
    folder = tmp_path / "formulas"
    folder.mkdir()
    (folder / "test_ball.py").write_text(textwrap.dedent(SPEC))
    (folder / "test_ball.glsl").write_text(textwrap.dedent(GLSL))
    monkeypatch.setenv("FRACTAL_TRACER_FORMULAS", str(folder))
    addon_utils.disable(MODULE)
    addon_utils.enable(MODULE)
    yield folder
    monkeypatch.delenv("FRACTAL_TRACER_FORMULAS")
    addon_utils.disable(MODULE)
    addon_utils.enable(MODULE)


def test_a_formula_from_a_folder_is_a_whole_formula(extra_formula, scene, tmp_path, ft):
    # `scene` comes after the extension was enabled again with the folder.
    s = scene.fractal_tracer
    # Its enum item, properties with the spec's names and ranges.
    items = {i.identifier: i.name for i in s.bl_rna.properties["fractal"].enum_items}
    assert items["TEST_BALL"] == "Test Ball"
    radius = s.bl_rna.properties["test_ball_radius"]
    assert (radius.name, radius.hard_min, radius.hard_max) == ("Ball Radius", pytest.approx(0.1), 3.0)
    # Its gallery view and reference rules.
    bpy.ops.fractal_tracer.gallery_view(view="test_ball/front")
    assert s.fractal == 'TEST_BALL' and s.max_steps == 200 and s.view_distance == 50.0

    # It renders: the depth of an analytic ball, centre (0.5, 0, 0), radius 1.
    scene.view_layers[0].use_pass_z = True
    s.shading = 'LIT'
    s.float32_guard = True
    p = render_passes(scene)
    hit = hit_mask(p)
    assert 0.05 < hit.mean() < 0.9
    h, w = hit.shape
    ys, xs = np.mgrid[0:h, 0:w]
    ndc_x = ((xs + 0.5) / w * 2 - 1) * (w / h) * 0.5  # gallery camera: half-height tan 0.5
    ndc_y = -((ys + 0.5) / h * 2 - 1) * 0.5
    d = np.stack([ndc_x, ndc_y, -np.ones_like(ndc_x)], -1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    o = np.array([0.5, 0.0, 4.0]) - np.array([0.5, 0.0, 0.0])
    b = d @ o
    disc = b * b - (o @ o - 1.0)
    t = -b - np.sqrt(np.maximum(disc, 0))
    analytic_hit = disc > 0
    assert (analytic_hit == hit).mean() > 0.97
    both = analytic_hit & hit
    depth = t * -d[..., 2]
    assert np.allclose(p["Depth"][..., 0][both], depth[both], rtol=1e-3)

    # Its parameters are in the cache's key: a change starts the next frame cold.
    assert "test_ball_radius" in ft.fractals.surface_props(s)
    s.acceleration, s.cache_mode = 'TEMPORAL_CACHE', 'REPROJECT'
    scene.frame_start, scene.frame_end = 1, 3
    s.keyframe_insert("test_ball_radius", frame=2)
    s.test_ball_radius = 1.2
    s.keyframe_insert("test_ball_radius", frame=3)
    frames = render_animation_frames(scene, ft)
    assert [f[1].cache.split()[-1] for f in frames] == ["cold", "warm", "cold"]

    # Its own panel: the Fractal panel draws its properties and no other formula's.
    drawn = _panel_props(scene)
    assert {"fractal", "test_ball_radius", "test_ball_centre"} <= drawn
    assert not any(name.startswith(("mandelbulb_", "pillars_")) for name in drawn)

    # A bake records it and goes stale when it changes (where this Blender
    # has OpenVDB; elsewhere the bake says why it cannot).
    scene.animation_data_clear()
    s.acceleration = 'NONE'
    s.test_ball_radius = 1.0
    s.sdf_filepath = str(tmp_path / "ball.vdb")
    s.sdf_levels = 5
    if ft.compat.openvdb() is None:
        with pytest.raises(RuntimeError, match="no OpenVDB Python module"):
            bpy.ops.fractal_tracer.bake_sdf(backend='CPU')
        return
    assert bpy.ops.fractal_tracer.bake_sdf(backend='CPU') == {'FINISHED'}
    meta = ft.sdf.grid.file_meta(s.sdf_filepath)
    assert meta["ft_fractal"] == "TEST_BALL" and meta["ft_test_ball_radius"] == pytest.approx(1.0)
    assert ft.sdf.grid.stale_reason(meta, s) is None
    s.test_ball_centre = (0.4, 0.0, 0.0)
    assert "test_ball_centre" in ft.sdf.grid.stale_reason(meta, s)


def _panel_props(scene):
    """The properties the Fractal panel's draw() lays out, recorded by a
    stand-in for UILayout (the panel's code itself runs)."""
    from helpers import draw_panels
    return set(draw_panels(scene, "RENDER_PT_fractal_tracer_fractal", sub_panels=False).props)


def test_spec_errors_name_the_file(tmp_path, ft):
    folder = tmp_path / "bad"
    folder.mkdir()
    (folder / "twin.py").write_text("ID = 'MANDELBULB'\nLABEL = 'Twin'\nPREFIX = 'twin'\n"
                                    "def de(p, v):\n    return p[:, 0]\n")
    (folder / "twin.glsl").write_text("")
    with pytest.raises(ft.fractals.SpecError, match="twin.py: ID MANDELBULB is already registered"):
        ft.fractals.scan([str(folder)])
    (folder / "twin.py").write_text("ID = 'TWIN'\nLABEL = 'Twin'\nPREFIX = 'twin'\n"
                                    "PARAMETERS = (dict(name='k', default=1.0),)\ndef de(p, v):\n    return p[:, 0]\n")
    with pytest.raises(ft.fractals.SpecError, match="twin.py.*k needs min and max"):
        ft.fractals.scan([str(folder)])
    os.remove(folder / "twin.glsl")
    with pytest.raises(ft.fractals.SpecError, match="twin.glsl is missing"):
        ft.fractals.scan([str(folder)])


def test_packing_follows_the_spec_order_and_starts_vectors_on_a_vec4(ft):
    reg = ft.fractals.registry()
    rows = [(f.id, p.name, slot, comp) for f, p, slot, comp in ft.fractals.layout(reg, reg["JULIABULB"])]
    assert rows == [("JULIABULB", "power", 0, 0), ("JULIABULB", "julia", 1, 0),
                    ("JULIABULB", "iterations", 1, 3), ("JULIABULB", "escape_radius", 2, 0)]
    # A hybrid packs its own parameters, then every member's, none overlapping.
    cells = [(slot, comp + i) for f, p, slot, comp in ft.fractals.layout(reg, reg["HYBRID"]) for i in range(p.size)]
    assert len(cells) == len(set(cells))
    assert max(s for s, _c in cells) < ft.fractals.BLOCK_SLOTS


def test_a_non_finite_parameter_is_named_for_the_user(scene, ft):
    bpy.ops.fractal_tracer.gallery_view(view="juliabulb/overview")

    class Settings:
        def __getattr__(self, name):
            return getattr(scene.fractal_tracer, name)

    s = Settings()
    s.juliabulb_julia = (float("nan"), 0.0, 0.0)
    reg = ft.fractals.registry()
    with pytest.raises(ValueError, match=r"Julia Constant \(juliabulb_julia\) is not finite"):
        ft.fractals.pack(reg, reg["JULIABULB"], s)


def test_a_saved_scene_keeps_its_formula_when_one_is_added(tmp_path, monkeypatch):
    """Blender saves an enum as its number: a formula added later (here one
    whose label sorts before the rest of the menu) must not renumber the
    formulas a .blend chose, nor a Hybrid's members (fractals.enum_number)."""
    scene = bpy.context.scene
    s = scene.fractal_tracer
    s.fractal, s.hybrid_formula_b = 'MENGER', 'SIERPINSKI'
    path = str(tmp_path / "before.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    folder = tmp_path / "formulas"
    folder.mkdir()
    spec = textwrap.dedent(SPEC).replace("TEST_BALL", "AARDVARK").replace("Test Ball", "Aardvark Ball")
    (folder / "aardvark.py").write_text(spec.replace('"test_ball"', '"aardvark"'))
    (folder / "aardvark.glsl").write_text(textwrap.dedent(GLSL).replace("test_ball", "aardvark")
                                          .replace("TEST_BALL", "AARDVARK"))
    monkeypatch.setenv("FRACTAL_TRACER_FORMULAS", str(folder))
    addon_utils.disable(MODULE)
    addon_utils.enable(MODULE)
    try:
        items = [i.identifier for i in bpy.types.Scene.bl_rna.properties["fractal_tracer"].fixed_type
                 .properties["fractal"].enum_items]
        assert items.index("AARDVARK") < items.index("MENGER")  # it does sort before
        bpy.ops.wm.open_mainfile(filepath=path)
        s = bpy.context.scene.fractal_tracer
        assert (s.fractal, s.hybrid_formula_b) == ('MENGER', 'SIERPINSKI')
    finally:
        monkeypatch.delenv("FRACTAL_TRACER_FORMULAS")
        addon_utils.disable(MODULE)
        addon_utils.enable(MODULE)
