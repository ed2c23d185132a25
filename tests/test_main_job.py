"""The README's main job: tools/render.py renders the default scene to an image."""

import os
import subprocess
import sys

import numpy as np

from conftest import ROOT


def test_main_job_renders_default_scene_to_png(tmp_path):
    out = tmp_path / "default.png"
    proc = subprocess.run(
        [sys.executable, os.path.join(ROOT, "tools", "render.py"), "-o", str(out),
         "--resolution", "96", "54", "--user-dir", str(tmp_path / "user")],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert out.exists()
    import bpy
    img = bpy.data.images.load(str(out))
    try:
        assert tuple(img.size) == (96, 54)
        px = np.empty(96 * 54 * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
        rgb = px.reshape(54, 96, 4)[..., :3]
        assert rgb.std() > 0.05  # the bulb against the sky, not a flat frame
    finally:
        bpy.data.images.remove(img)
