"""The extension is built by Blender's CLI and installed from its zip."""

import os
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


def test_register_unregister_cycles_cleanly(scene, ft):
    import addon_utils
    from helpers import render_passes
    for _ in range(20):
        addon_utils.disable(ft.__name__, default_set=True)
        assert not hasattr(bpy.types.Scene, "fractal_tracer")
        addon_utils.enable(ft.__name__, default_set=True)
        assert hasattr(bpy.types.Scene, "fractal_tracer")
    scene.render.engine = 'FRACTAL_TRACER'
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    passes = render_passes(scene)
    assert np_any_hit(passes)


def np_any_hit(passes):
    return (passes["Steps"][..., 0] > 0).any()


def test_only_applicable_builtin_panels_show(ft):
    ours = [p for p in bpy.types.Panel.__subclasses__()
            if 'FRACTAL_TRACER' in (getattr(p, "COMPAT_ENGINES", None) or ())]
    names = {getattr(p, "bl_idname", None) or p.__name__ for p in ours}
    assert "RENDER_PT_format" in names and "RENDER_PT_fractal_tracer_quality" in names
    prefixes = ft.ui.panels.BUILTIN_PANEL_PREFIXES + ("RENDER_PT_fractal_tracer", "VIEWLAYER_PT_fractal_tracer")
    odd = sorted(n for n in names if not n.startswith(prefixes) and n not in ft.ui.panels.BUILTIN_PANEL_NAMES)
    assert not odd, odd
    # Sampling, light paths, world and material panels of other engines are not ours.
    assert not any("sampling" in n.lower() or "light" in n.lower() for n in names
                   if not n.startswith("RENDER_PT_fractal_tracer"))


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
