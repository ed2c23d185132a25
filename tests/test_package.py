"""The extension is built by Blender's CLI and installed from its zip."""

import os
import zipfile

import bpy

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
    bpy.ops.fractal_tracer.seed_view(view="mandelbulb/default")
    passes = render_passes(scene)
    assert np_any_hit(passes)


def np_any_hit(passes):
    return (passes["Steps"][..., 0] > 0).any()
