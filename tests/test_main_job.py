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


def _render_py(*args, tmp_path):
    return subprocess.run([sys.executable, os.path.join(ROOT, "tools", "render.py"), *args,
                           "--user-dir", str(tmp_path / "user")], capture_output=True, text=True, timeout=300)


def test_bad_arguments_are_refused_before_blender_starts(tmp_path):
    (tmp_path / "afile").write_text("")
    proc = _render_py("--resolution", "0", "4", "--frames", "5", "1", "-o", str(tmp_path / "afile" / "x.png"),
                      "--view", "no/such", "--samples", "0", tmp_path=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 5 and "Traceback" not in proc.stderr, proc.stderr
    for needle in ("--resolution must be positive", "START <= END", "is a file, not a folder",
                   "--view no/such: no such gallery view", "--samples must be 1 to 4096"):
        assert any(needle in line for line in lines), (needle, lines)
    assert not (tmp_path / "user").exists(), "Blender was started for bad arguments"
    proc = _render_py("--blend", str(tmp_path / "missing.blend"), "-o", str(tmp_path / "x.tif"), tmp_path=tmp_path)
    assert proc.returncode == 2 and "no such file" in proc.stderr and "unsupported image type" in proc.stderr


def test_a_failing_render_exits_1_with_blenders_message(tmp_path):
    """A frame that fails (here: the Hall of Pillars asked for the fractal
    bounds it does not have) exits 1 with the message, no traceback."""
    import bpy
    blend = tmp_path / "bad.blend"
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'FRACTAL_TRACER'
    scene.render.resolution_x, scene.render.resolution_y = 16, 16
    # No camera: Blender itself refuses the render.
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    proc = _render_py("--blend", str(blend), "-o", str(tmp_path / "x.png"), tmp_path=tmp_path)
    assert proc.returncode == 1, proc.stdout[-1000:] + proc.stderr[-1000:]
    assert "render failed" in proc.stderr and "Traceback" not in proc.stderr
