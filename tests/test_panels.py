"""The Render tab in Cycles' shape: the panel tree as written below, the
termination rules' inner knobs only in closed panels, and every setting
drawn somewhere (each panel's own draw(), tests/helpers.py draw_panels)."""

import itertools

import pytest

from helpers import draw_panels

P = "RENDER_PT_fractal_tracer_"
# panel: (parent, closed by default). The Render tab top to bottom.
TREE = {
    P + "fractal": (None, False),
    P + "sampling": (None, False),
    P + "quality": (None, False),
    P + "advanced": (P + "quality", True),
    P + "performance": (None, True),
    P + "sdf": (P + "performance", True),
    P + "motion_blur": (None, True),
    P + "shading": (None, False),
    P + "colour": (P + "shading", False),
    P + "lighting": (P + "shading", False),
    P + "occlusion": (P + "shading", True),
    P + "shadows": (P + "shading", True),
    P + "specular": (P + "shading", True),
    P + "rim": (P + "shading", True),
    P + "glow": (P + "shading", True),
    P + "emission": (P + "shading", True),
    P + "reflection": (P + "shading", True),
    P + "fog": (P + "shading", True),
    P + "animation": (None, True),
    P + "log": (None, True),
    P + "debug": (None, True),
}
# The termination rules' inner knobs and the accelerations' internals: set
# by the presets, never in a panel that opens by itself.
INNER = {"step_scale", "float32_guard", "secant_finish", "secant_reach", "relaxation", "refine_steps",
         "refine_pixels", "cache_mode", "cache_history", "cache_threshold", "cache_underestimate",
         "reproject_margin", "reproject_dilation", "backend", "compact_rays"}


def _ours(ft):
    return {c.__name__: c for c in ft.ui.panels.classes if c.__name__.startswith(P)}


def test_the_render_tab_is_the_written_tree(ft):
    got = {name: (getattr(c, "bl_parent_id", None), 'DEFAULT_CLOSED' in getattr(c, "bl_options", set()))
           for name, c in _ours(ft).items()}
    assert got == TREE


@pytest.mark.parametrize("shading", ['SEED', 'LIT', 'HEATMAP'])
def test_no_inner_knob_in_a_panel_that_opens_by_itself(scene, ft, shading):
    s = scene.fractal_tracer
    s.shading, s.acceleration = shading, 'TEMPORAL_CACHE'
    for name, (parent, closed) in TREE.items():
        # A panel shows open where it and every panel above it open by themselves.
        chain = [name]
        while TREE[chain[-1]][0]:
            chain.append(TREE[chain[-1]][0])
        if any(TREE[n][1] for n in chain):
            continue
        layout = draw_panels(scene, name, sub_panels=False)
        assert not INNER & set(layout.props), (name, sorted(INNER & set(layout.props)))


def test_every_setting_is_drawn_somewhere(scene, ft):
    """Over the settings' states that show or hide rows, every property of
    scene.fractal_tracer (the current formula's parameters included) is
    laid out by some panel."""
    s = scene.fractal_tracer
    reg = ft.fractals.registry()
    formula_props = {f.prop(p) for f in reg for p in f.params}
    # name: every PropertyGroup's own, no setting
    wanted = {p.identifier for p in s.bl_rna.properties if p.identifier not in ('rna_type', 'name')} - formula_props
    wanted |= {reg.of(s).prop(p) for p in reg.of(s).params}
    drawn = set()
    states = itertools.product(['SEED', 'LIT', 'HEATMAP'], ['ABSOLUTE', 'PIXEL'],
                               [('NONE', 'SEED'), ('TEMPORAL_CACHE', 'SEED'), ('TEMPORAL_CACHE', 'REPROJECT')],
                               ['FORMULA', 'BASE', 'TRAP_POINT', 'TRAP_PLANE'], ['BOUNDS', 'CAMERA', 'OBJECT'],
                               [False, True])
    for shading, eps, (acc, cache), colour, region, levels in states:
        s.shading, s.epsilon_mode, s.acceleration, s.cache_mode = shading, eps, acc, cache
        s.colour, s.sdf_region, s.sdf_levels_from_camera = colour, region, levels
        for name, (parent, _closed) in TREE.items():
            if parent is None:
                layout = draw_panels(scene, name, developer=True)
                drawn |= set(layout.props) | {t[2] for t in layout.templates if t[0] == "ID"}
    assert not wanted - drawn, sorted(wanted - drawn)


def test_debug_shows_with_developer_extras_only(scene, ft):
    assert not draw_panels(scene, P + "debug").props
    debug = draw_panels(scene, P + "debug", developer=True)
    assert "backend" in debug.props
    report = [p for p in debug.operator_props if p.idname == "script.execute_preset"]
    assert len(report) == 1 and report[0].filepath.endswith("MSc Report.py")
    import os
    assert os.path.isfile(report[0].filepath)


@pytest.mark.parametrize("developer", [False, True])
def test_the_report_preset_is_in_the_menu_only_with_developer_extras(ft, developer):
    """The Quality preset menu's own draw(), through Blender's path_menu."""
    import bpy
    prefs = bpy.context.preferences.view
    was = prefs.show_developer_ui
    prefs.show_developer_ui = developer
    try:
        seen = []

        def path_menu(paths, operator, **kw):
            for name in sorted(os.listdir(paths[0])):
                if kw["filter_ext"](os.path.splitext(name)[1]) and kw["filter_path"](name):
                    seen.append(os.path.splitext(name)[0])
        import os
        ft.ui.panels.FRACTAL_TRACER_MT_quality_presets.draw(
            type("M", (), {"path_menu": staticmethod(path_menu), "preset_operator": "script.execute_preset",
                           "bl_idname": "FRACTAL_TRACER_MT_quality_presets"})(), bpy.context)
    finally:
        prefs.show_developer_ui = was
    assert {"Draft", "Preview", "Final"} <= set(seen)
    assert ("MSc Report" in seen) == developer


def test_the_gallery_menu_names_views_and_keeps_the_artists_quality(scene, ft):
    """Each formula's own views under its name, the MSc report's in one
    sub-menu; an entry sets camera and parameters, and the artist's
    Quality stays unless they ask for the view's (the Redo panel)."""
    import bpy
    from helpers import LayoutRecorder
    panels = ft.ui.panels

    def draw(menu):
        layout = LayoutRecorder()
        menu.draw(type("M", (), {"layout": layout})(), bpy.context)
        return layout

    top, report = draw(panels.FRACTAL_TRACER_MT_gallery), draw(panels.FRACTAL_TRACER_MT_gallery_report)
    assert "FRACTAL_TRACER_MT_gallery_report" in top.operators
    reg = ft.fractals.registry()
    views = {k: v for f in reg for k, v in zip(f.view_keys(), f.views)}
    shown_top = {p.view for p in top.operator_props if p.idname == "fractal_tracer.gallery_view"}
    shown_report = {p.view for p in report.operator_props}
    assert shown_top == {k for k, v in views.items() if not v.get("report")}
    assert shown_report == {k for k, v in views.items() if v.get("report")}
    assert {"mandelbulb/default", "hall_of_pillars/large_hall"} <= shown_report
    for p in top.operator_props + report.operator_props:
        if p.idname == "fractal_tracer.gallery_view":
            assert p.termination is False and p.look is True and "MSc Report" not in p.text, p.text
    s = scene.fractal_tracer
    s.max_steps, s.view_distance = 123, 7.0
    bpy.ops.fractal_tracer.gallery_view(view="mandelbox/overview", termination=False)
    assert s.fractal == 'MANDELBOX' and (s.max_steps, s.view_distance) == (123, 7.0)
    bpy.ops.fractal_tracer.gallery_view(view="mandelbox/overview")
    assert s.max_steps == reg['MANDELBOX'].termination["max_steps"]


def test_a_views_look_is_set_and_never_carried_to_the_next(scene, ft):
    """Each look names real settings; picking a view with its look sets
    them, and the next view's look starts from the defaults."""
    import bpy
    s = scene.fractal_tracer
    looks = {k: v["look"] for f in ft.fractals.registry() for k, v in zip(f.view_keys(), f.views) if "look" in v}
    assert {"hall_of_pillars/default", "sierpinski/overview", "mandelbox/corner"} <= set(looks)
    for look in looks.values():
        assert set(look) <= set(s.bl_rna.properties.keys())
    bpy.ops.fractal_tracer.gallery_view(view="sierpinski/overview", look=True)
    assert s.use_glow and s.glow_strength == pytest.approx(0.8)
    bpy.ops.fractal_tracer.gallery_view(view="hall_of_pillars/default", look=True)
    assert not s.use_glow and s.fog_density == pytest.approx(0.01)
    assert tuple(s.light_direction) == pytest.approx((0.9, 0.35, -0.25))
    s.fog_density = 0.5
    bpy.ops.fractal_tracer.gallery_view(view="mandelbox/overview")  # a script's call: no look
    assert s.fog_density == pytest.approx(0.5)


def test_a_blend_saved_before_the_new_panels_renders_the_same_picture(ft, tmp_path):
    """tests/data/settings_2026_12_24.blend was saved by Blender 4.2.23 (the
    oldest we support: every later one reads it) with the extension of that
    morning (de4c481: one flat Quality and Shading panel, ten formulas):
    its settings load as they were set, and it renders what the same values
    set by hand render (one GPU, the same block: bit for bit)."""
    import os
    import bpy
    import numpy as np
    from helpers import render_passes
    bpy.ops.wm.open_mainfile(filepath=os.path.join(os.path.dirname(__file__), "data", "settings_2026_12_24.blend"))
    scene = bpy.context.scene
    s = scene.fractal_tracer
    assert (s.fractal, s.hybrid_formula_b, s.shading) == ('MENGER', 'SIERPINSKI', 'LIT')
    assert (s.fog_density, s.use_specular, s.menger_scale) == (pytest.approx(0.2), True, pytest.approx(2.8))
    scene.render.filepath = str(tmp_path / "old")
    old = render_passes(scene, "old")
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'FRACTAL_TRACER'
    bpy.ops.fractal_tracer.gallery_view(view="menger/overview")
    s = scene.fractal_tracer
    s.shading, s.fog_density, s.use_specular, s.menger_scale = 'LIT', 0.2, True, 2.8
    s.render_samples = 1
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 64, 36, 100
    scene.render.filepath = str(tmp_path / "new")
    new = render_passes(scene, "new")
    assert np.array_equal(old["Combined"], new["Combined"])


def test_settings_use_blenders_subtypes(scene):
    """Shares as Factor sliders, distances in the scene's length unit, as
    Blender's own settings (Principled's Roughness, a Light's Radius)."""
    rna = scene.fractal_tracer.bl_rna.properties
    for name in ("ambient", "specular", "roughness", "reflection"):
        assert rna[name].subtype == 'FACTOR', name
    for name in ("hit_epsilon", "view_distance", "sdf_distance_limit"):
        assert rna[name].unit == 'LENGTH', name
    assert rna["light_direction"].subtype == 'DIRECTION' and rna["base_colour"].subtype == 'COLOR'


def test_sampling_presets_set_both_samples_and_save_the_artists_own(scene, ft, tmp_path):
    """Sampling's header preset (Cycles' PresetPanel): the shipped presets
    set Viewport and Render samples; + saves the artist's own beside them."""
    import os
    import bpy
    panels = ft.ui.panels
    s = scene.fractal_tracer
    expected = {"Draft": (1, 4), "Preview": (8, 16), "Final": (16, 64)}
    for name, samples in expected.items():
        bpy.ops.script.execute_preset(filepath=os.path.join(panels.SHIPPED_SAMPLING, name + ".py"),
                                      menu_idname="FRACTAL_TRACER_PT_sampling_presets")
        assert (s.viewport_samples, s.render_samples) == samples, name
    s.viewport_samples, s.render_samples = 3, 7
    assert bpy.ops.fractal_tracer.sampling_preset_add(name="Mine") == {'FINISHED'}
    listed = []

    def path_menu(paths, operator, **kw):
        for folder in paths:
            for name in sorted(os.listdir(folder)):
                if kw["filter_ext"](os.path.splitext(name)[1]):
                    listed.append((folder, os.path.splitext(name)[0]))
    panels.FRACTAL_TRACER_PT_sampling_presets.draw(
        type("P", (), {"layout": type("L", (), {})(), "path_menu": staticmethod(path_menu),
                       "preset_operator": "script.execute_preset",
                       "preset_add_operator": "fractal_tracer.sampling_preset_add"})(), bpy.context)
    names = [n for _f, n in listed]
    assert set(expected) <= set(names) and "Mine" in names
    mine = next(os.path.join(f, n + ".py") for f, n in listed if n == "Mine")
    s.viewport_samples, s.render_samples = 1, 1
    bpy.ops.script.execute_preset(filepath=mine, menu_idname="FRACTAL_TRACER_PT_sampling_presets")
    assert (s.viewport_samples, s.render_samples) == (3, 7)
    os.remove(mine)
