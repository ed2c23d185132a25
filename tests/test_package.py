"""The extension is built by Blender's CLI and installed from its zip."""

import os
import re
import zipfile

import bpy
import numpy as np
import pytest

from conftest import ZIP_PATH


def test_zip_holds_the_extension_and_no_dev_files():
    names = zipfile.ZipFile(ZIP_PATH).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names
    assert "data/seed-scenes.json" in names
    assert any(n.startswith("shaders/") and n.endswith(".glsl") for n in names)
    for dev in ("tests/", "tools/", ".ci/", "bench/", ".venv/", "dist/"):
        assert not any(n.startswith(dev) for n in names), dev


def test_installed_from_zip_not_from_source(ft):
    user = os.environ["BLENDER_USER_RESOURCES"]
    assert os.path.abspath(ft.__file__).startswith(os.path.abspath(user))
    assert ft.__name__ == "bl_ext.user_default.fractal_tracer"
    assert 'FRACTAL_TRACER' in {getattr(e, 'bl_idname', None) for e in bpy.types.RenderEngine.__subclasses__()}


def _our_functions(ft):
    """Every function defined in the extension's modules."""
    import sys
    import types
    out = []
    for name, module in list(sys.modules.items()):
        if name == ft.__name__ or name.startswith(ft.__name__ + "."):
            out += [f for f in vars(module).values() if isinstance(f, types.FunctionType)
                    and f.__module__ == name]
    return out


def _our_handlers(ft):
    """(handler list, function) of every app handler from the extension."""
    out = []
    for attr in dir(bpy.app.handlers):
        handlers = getattr(bpy.app.handlers, attr)
        if isinstance(handlers, list):
            out += [(attr, f) for f in handlers if (getattr(f, "__module__", "") or "").startswith(ft.__name__)]
    return out


def _our_classes(ft):
    """The extension's Blender classes that are registered now."""
    bases = (bpy.types.Panel, bpy.types.Operator, bpy.types.Menu, bpy.types.RenderEngine, bpy.types.PropertyGroup,
             bpy.types.UIList, bpy.types.Header, bpy.types.AddonPreferences)
    seen, stack = set(), [c for b in bases for c in b.__subclasses__()]
    while stack:
        c = stack.pop()
        if c not in seen:
            seen.add(c)
            stack += c.__subclasses__()
    return {c for c in seen if c.__module__.startswith(ft.__name__) and getattr(c, "is_registered", False)}


def _our_keymap_items():
    kc = bpy.context.window_manager.keyconfigs.addon
    if kc is None:  # background mode keeps no add-on key configuration
        return []
    return [(km.name, kmi.idname) for km in kc.keymaps for kmi in km.keymap_items
            if kmi.idname.startswith("fractal_tracer.")]


def _our_timers(ft):
    return [f for f in _our_functions(ft) if bpy.app.timers.is_registered(f)]


def test_register_unregister_cycles_cleanly(scene, ft):
    """Disabling leaves nothing of the extension behind: no scene property,
    app handler, timer, registered class or key map item; enabling again
    brings back exactly what there was (20 cycles add no second handler)."""
    import addon_utils
    from helpers import render_passes
    handlers = sorted((a, f.__qualname__) for a, f in _our_handlers(ft))
    classes = {c.__qualname__ for c in _our_classes(ft)}
    keys = sorted(_our_keymap_items())
    assert handlers and classes, "nothing of ours to see registered"
    assert "FRACTAL_TRACER" in {c.bl_idname for c in _our_classes(ft) if issubclass(c, bpy.types.RenderEngine)}
    for _ in range(20):
        addon_utils.disable(ft.__name__, default_set=True)
        assert not hasattr(bpy.types.Scene, "fractal_tracer")
        assert not _our_handlers(ft), _our_handlers(ft)
        assert not _our_classes(ft), sorted(c.__qualname__ for c in _our_classes(ft))
        assert not _our_keymap_items()
        assert not _our_timers(ft)
        addon_utils.enable(ft.__name__, default_set=True)
        assert hasattr(bpy.types.Scene, "fractal_tracer")
    import importlib
    ft = importlib.import_module(ft.__name__)
    assert sorted((a, f.__qualname__) for a, f in _our_handlers(ft)) == handlers
    assert {c.__qualname__ for c in _our_classes(ft)} == classes
    assert sorted(_our_keymap_items()) == keys
    scene.render.engine = 'FRACTAL_TRACER'
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    passes = render_passes(scene)
    assert np_any_hit(passes)


def np_any_hit(passes):
    return (passes["Steps"][..., 0] > 0).any()


# Blender's own panels that apply to a renderer that draws the scene's
# camera, output, colour management, World Mist and light datablock, and nothing of another
# engine's (its samples, lights, materials, passes), written out here apart
# from ui/panels.py's prefixes. Each Blender version shows those of these it
# has (4.2 lacks some of 5.0's sub-panels).
APPLICABLE_BUILTIN_PANELS = {
    # Output properties: format, frame range, output file, encoding, stamp, post processing.
    "RENDER_PT_format", "RENDER_PT_frame_range", "RENDER_PT_time_stretching", "RENDER_PT_output",
    "RENDER_PT_output_color_management", "RENDER_PT_output_pixel_density", "RENDER_PT_output_views",
    "RENDER_PT_encoding", "RENDER_PT_encoding_video", "RENDER_PT_encoding_audio", "RENDER_PT_stamp",
    "RENDER_PT_stamp_note", "RENDER_PT_stamp_burn", "RENDER_PT_post_processing",
    # Colour management (the view transform applies to our Combined pass).
    "RENDER_PT_color_management", "RENDER_PT_color_management_curves", "RENDER_PT_color_management_display_settings",
    "RENDER_PT_color_management_advanced", "RENDER_PT_color_management_white_balance",
    "RENDER_PT_color_management_working_space",
    # The camera: lens, sensor, depth of field (the samples' thin lens), display and guides.
    "DATA_PT_context_camera", "DATA_PT_lens", "DATA_PT_camera", "DATA_PT_camera_dof", "DATA_PT_camera_dof_aperture",
    "DATA_PT_camera_display", "DATA_PT_camera_display_composition_guides", "DATA_PT_camera_safe_areas",
    "DATA_PT_camera_safe_areas_center_cut", "DATA_PT_custom_props_camera", "DATA_PT_camera_background_image",
    "DATA_PT_camera_animation",
    # Stereoscopy and the output's views poll on the scene's Stereoscopy themselves.
    "DATA_PT_camera_stereoscopy",
    # The view layer (its passes are ours), the World and its Mist (the Mist pass, Fog from Mist).
    "VIEWLAYER_PT_layer", "WORLD_PT_context_world", "EEVEE_WORLD_PT_mist",
    # The World's Surface: its node tree from the World Output, as Cycles draws it.
    "EEVEE_WORLD_PT_surface",
    # The light's datablock (our own Light panel draws what Lit shading reads of it).
    "DATA_PT_context_light",
}


def test_only_applicable_builtin_panels_show(ft):
    """The built-in panels that offer our engine are exactly the applicable
    ones (the list above) that this Blender has, plus our own panels."""
    every = {getattr(p, "bl_idname", None) or p.__name__ for p in bpy.types.Panel.__subclasses__()}
    shown = {getattr(p, "bl_idname", None) or p.__name__ for p in bpy.types.Panel.__subclasses__()
             if 'FRACTAL_TRACER' in (getattr(p, "COMPAT_ENGINES", None) or ())
             and not p.__module__.startswith(ft.__name__)}
    assert shown == APPLICABLE_BUILTIN_PANELS & every, (sorted(shown - APPLICABLE_BUILTIN_PANELS),
                                                         sorted((APPLICABLE_BUILTIN_PANELS & every) - shown))
    assert {"RENDER_PT_format", "DATA_PT_lens", "EEVEE_WORLD_PT_mist"} <= shown


def test_openexr_reader_matches_blenders_openimageio(scene, tmp_path):
    """The EXR reader the tests fall back to where Blender has no
    OpenImageIO (the bpy 4.2 wheel) reads a render as OpenImageIO does."""
    import helpers
    if helpers.compat.openimageio() is None:
        pytest.skip("this Blender has no OpenImageIO to compare with")
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.view_layers[0].use_pass_z = scene.view_layers[0].use_pass_normal = True
    helpers.render_passes(scene, "both")
    path = str(tmp_path / "both.exr")
    a, b = helpers.read_exr_passes(path), helpers._read_with_openexr(path)
    assert set(a) == set(b) and {"Combined", "Depth", "Normal", "Steps"} <= set(a)
    for name in a:
        assert a[name].shape == b[name].shape and np.array_equal(a[name], b[name]), name


def test_every_setting_has_a_short_tooltip_in_blenders_spelling():
    """Every Fractal Tracer setting (formula parameters included) has a
    tooltip of at most 180 characters that names no GPU model, report or
    compiler (figures go to docs/), and its name and tooltip spell Color as
    Blender does."""
    props = [p for p in bpy.types.Scene.bl_rna.properties["fractal_tracer"].fixed_type.properties
             if p.identifier != "rna_type"]
    assert len(props) > 100
    assert not [p.identifier for p in props if not p.description.strip()]
    assert not [(p.identifier, len(p.description)) for p in props if len(p.description) > 180]
    # An artist's words: no GPU model, no citation of the MSc report, no compiler.
    assert not [p.identifier for p in props if re.search(r"H100|H200|MSc|report|compil", p.description)]
    assert not [p.identifier for p in props if "olour" in p.name or "olour" in p.description]
