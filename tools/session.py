"""Build the extension zip with Blender's extension CLI and start a bpy
session with it installed the way a user installs it. Shared by the tests,
the main render job and the benchmark: one path from source to a running
engine, never importing the source tree directly."""

import glob
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTENSION_ID = "fractal_tracer"
MODULE = "bl_ext.user_default." + EXTENSION_ID


def _blender_ext_cli():
    import importlib.util
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("the bpy module is not installed in this Python (pip install bpy==5.0.1)")
    base = list(spec.submodule_search_locations)[0]
    hits = glob.glob(os.path.join(base, "*", "scripts", "addons_core", "bl_pkg", "cli", "blender_ext.py"))
    if not hits:
        raise RuntimeError("Blender's extension CLI (blender_ext.py) not found under %s" % base)
    return hits[0]


def build_zip(out_dir=None):
    """Validate and build the extension; returns the zip's path."""
    out_dir = out_dir or os.path.join(ROOT, "dist")
    os.makedirs(out_dir, exist_ok=True)
    cli = _blender_ext_cli()
    for old in glob.glob(os.path.join(out_dir, EXTENSION_ID + "-*.zip")):
        os.remove(old)
    subprocess.run([sys.executable, cli, "validate", ROOT], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([sys.executable, cli, "build", "--source-dir", ROOT, "--output-dir", out_dir],
                   check=True, stdout=subprocess.DEVNULL)
    zips = glob.glob(os.path.join(out_dir, EXTENSION_ID + "-*.zip"))
    if len(zips) != 1:
        raise RuntimeError("expected one built zip in %s, found %s" % (out_dir, zips))
    return zips[0]


def start(user_dir, zip_path=None):
    """Import bpy with BLENDER_USER_RESOURCES = user_dir and install + enable
    the zip. Must run before anything imports bpy. Returns (bpy, module)."""
    if "bpy" in sys.modules:
        raise RuntimeError("start() must run before bpy is imported (BLENDER_USER_RESOURCES)")
    zip_path = zip_path or build_zip()
    os.makedirs(user_dir, exist_ok=True)
    os.environ["BLENDER_USER_RESOURCES"] = user_dir
    import bpy
    result = bpy.ops.extensions.package_install_files(
        filepath=zip_path, repo="user_default", enable_on_install=True)
    if result != {'FINISHED'}:
        raise RuntimeError("installing %s failed: %s" % (zip_path, result))
    import importlib
    module = importlib.import_module(MODULE)
    return bpy, module
