"""Test session: build the extension zip, install it into a temporary
BLENDER_USER_RESOURCES the way a user does, then import bpy. Every test gets
a fresh factory scene with Fractal Tracer as its engine."""

import os
import shutil
import sys
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from tools import session  # noqa: E402

_USER_DIR = tempfile.mkdtemp(prefix="fractal-tracer-user-")
ZIP_PATH = session.build_zip(os.path.join(_USER_DIR, "dist"))
bpy, FT = session.start(os.path.join(_USER_DIR, "user"), ZIP_PATH)
# The tests read each final frame's passes (engine/final.py last_frame).
FT.pipeline.options.current = FT.pipeline.options.TraceOptions(keep_last_frame=True)


def pytest_sessionfinish(session, exitstatus):
    shutil.rmtree(_USER_DIR, ignore_errors=True)


# Tests of baked SDFs need Blender's OpenVDB module, which the bpy 4.2
# wheel lacks (compat.py); there the panel and the operators say so instead
# (tests/test_sdf.py test_sdf_unavailable_is_said_before_trying).
needs_openvdb = pytest.mark.skipif(FT.compat.openvdb() is None, reason=str(FT.compat.openvdb_missing_reason()))


@pytest.fixture
def ft():
    """The installed extension's package (bl_ext.user_default.fractal_tracer)."""
    return FT


@pytest.fixture
def scene(tmp_path):
    """A fresh scene, Fractal Tracer engine, small resolution, Seed shading,
    one render sample."""
    bpy.ops.wm.read_homefile(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = 'FRACTAL_TRACER'
    sc.render.resolution_x, sc.render.resolution_y = 64, 36
    sc.render.resolution_percentage = 100
    sc.view_settings.view_transform = 'Standard'
    sc.fractal_tracer.shading = 'SEED'
    # One sample: the tests compare the trace itself; tests/test_samples.py
    # tests the samples' mean.
    sc.fractal_tracer.render_samples = 1
    sc.render.filepath = str(tmp_path / "render")
    return sc
