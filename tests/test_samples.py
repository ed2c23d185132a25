"""Render samples (pipeline/samples.py, engine/final.py): anti-aliasing by
sub-pixel jitter and depth of field from the Blender camera's own settings.
Expectations come from outside the sampler: the Halton sequence's known
values, the thin-lens geometry recomputed here with numpy, and a 4x4
supersampled render box-filtered down as the anti-aliased picture."""

import math

import bpy
import numpy as np
import pytest

from helpers import render_passes


def test_halton_and_pixel_offsets(ft):
    s = ft.pipeline.samples
    assert [s.halton(i, 2) for i in (1, 2, 3, 4)] == [0.5, 0.25, 0.75, 0.125]
    assert [round(s.halton(i, 3), 12) for i in (1, 2, 3)] == [round(1 / 3, 12), round(2 / 3, 12), round(1 / 9, 12)]
    assert s.pixel_offset(0) == (0.0, 0.0)
    offsets = np.array([s.pixel_offset(k) for k in range(1, 257)])
    assert offsets.min() >= -0.5 and offsets.max() < 0.5
    # Low discrepancy: each of the 4x4 sub-cells of the pixel gets 16 +- 2
    # (white noise: +- 4 a cell, one standard deviation).
    cells = np.floor((offsets + 0.5) * 4).astype(int)
    counts = np.bincount(cells[:, 0] * 4 + cells[:, 1], minlength=16)
    assert counts.min() >= 14 and counts.max() <= 18, counts


@pytest.mark.parametrize("blades", [0, 5])
def test_lens_points_fill_the_aperture_evenly(ft, blades):
    s = ft.pipeline.samples
    lens = s.Lens(radius=0.2, focus=3.0, blades=blades, rotation=0.3)
    pts = np.array([s.lens_offset(k, lens) for k in range(1, 1025)])
    r = np.hypot(pts[:, 0], pts[:, 1])
    assert r.max() <= 0.2 + 1e-12
    assert np.abs(pts.mean(axis=0)).max() < 0.01  # centred
    if blades:
        # Inside the pentagon: no point beyond the edge's apothem along
        # any edge normal.
        normals = 0.3 + 2 * math.pi * (np.arange(5) + 0.5) / 5
        apothem = 0.2 * math.cos(math.pi / 5)
        proj = pts @ np.stack([np.cos(normals), np.sin(normals)])
        assert proj.max() <= apothem + 1e-12
    # Even in area: half the points within 1/sqrt(2) of the radius (disk).
    if not blades:
        assert abs((r < 0.2 / math.sqrt(2)).mean() - 0.5) < 0.02


def _ray(view, px, py):
    """The ray through pixel coordinates (px, py) (0..width, from the bottom
    left) of a perspective View, from its frustum as documented."""
    sx, sy, ox, oy = view.frustum
    nx, ny = 2 * px / view.width - 1, 2 * py / view.height - 1
    d = view.forward + (nx * sx + ox) * view.right + (ny * sy + oy) * view.up
    return view.eye, d


def test_sample_views_jitter_in_the_pixel_and_meet_at_the_focus(ft, scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), 64, 36)
    s = ft.pipeline.samples
    for k in (1, 2, 7):
        jx, jy = s.pixel_offset(k)
        v = s.sample_view(view, k)
        for px, py in ((10.5, 3.5), (40.5, 30.5)):
            o, d = _ray(v, px, py)
            o0, d0 = _ray(view, px + jx, py + jy)
            assert np.allclose(o, o0) and np.allclose(d / np.linalg.norm(d), d0 / np.linalg.norm(d0), atol=1e-12)
    lens = s.Lens(radius=0.05, focus=2.5)
    for k in (1, 3, 11):
        jx, jy = s.pixel_offset(k)
        v = s.sample_view(view, k, lens)
        assert np.linalg.norm(v.eye - view.eye) > 0
        for px, py in ((20.5, 9.5), (60.5, 33.5)):
            o, d = _ray(v, px, py)
            o0, d0 = _ray(view, px + jx, py + jy)
            # Both reach the focus plane (2.5 along forward) at one point.
            a = o + d * (2.5 - (o - view.eye) @ view.forward) / (d @ view.forward)
            b = o0 + d0 * 2.5 / (d0 @ view.forward)
            assert np.allclose(a, b, atol=1e-9)


def _psnr(a, b):
    return 10 * math.log10(1.0 / float(np.mean((a - b) ** 2)))


def test_samples_anti_alias_towards_a_supersampled_render(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    # The MSc colouring: no term scaled by the pixel (Lit's normals are
    # taken at the footprint, so a 4x finer render is another picture).
    scene.fractal_tracer.shading = 'SEED'
    scene.view_layers[0].use_pass_z = True
    scene.render.resolution_x, scene.render.resolution_y = 256, 144
    big = render_passes(scene, "supersampled")["Combined"][..., :3]
    reference = big.reshape(36, 4, 64, 4, 3).mean(axis=(1, 3))
    scene.render.resolution_x, scene.render.resolution_y = 64, 36
    one = render_passes(scene, "one")
    scene.fractal_tracer.render_samples = 16
    many = render_passes(scene, "sixteen")
    p1, p16 = _psnr(np.clip(one["Combined"][..., :3], 0, 1), np.clip(reference, 0, 1)), \
        _psnr(np.clip(many["Combined"][..., :3], 0, 1), np.clip(reference, 0, 1))
    assert p16 > p1 + 8.0, (p1, p16)  # measured: 24.2 -> 37.2 dB
    # Depth and Steps come from the first, centred sample: exactly the one-sample frame's.
    assert np.array_equal(one["Depth"], many["Depth"])
    assert np.array_equal(one["Steps"], many["Steps"])


def test_depth_of_field_from_the_camera_blurs_out_of_focus(scene):
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    scene.fractal_tracer.shading = 'LIT'
    scene.render.resolution_x, scene.render.resolution_y = 96, 54
    scene.fractal_tracer.render_samples = 32
    sharp = render_passes(scene, "sharp")["Combined"][..., :3]
    dof = scene.camera.data.dof
    dof.use_dof = True
    dof.focus_distance = 40.0  # far behind the bulb
    dof.aperture_fstop = 0.05
    blurred = render_passes(scene, "blurred")["Combined"][..., :3]

    def detail(img):
        g = img.mean(axis=-1)
        return float(np.abs(np.diff(g, axis=0)).mean() + np.abs(np.diff(g, axis=1)).mean())
    assert detail(blurred) < 0.6 * detail(sharp), (detail(sharp), detail(blurred))
    # A focus behind the camera is refused with a message, not rendered.
    dof.focus_distance = 0.0
    dof.focus_object = None
    with pytest.raises(RuntimeError, match="focus"):
        bpy.ops.render.render(scene=scene.name)


def test_motion_blur_is_the_mean_over_the_shutter(ft, scene):
    """Blender's Motion Blur (Shutter 1 frame, centred): the frame equals the
    mean of sharp renders at times across the shutter, made here with
    Blender's own frame_set and one sample each; Depth stays the frame's."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.shading = 'SEED'
    scene.view_layers[0].use_pass_z = True
    scene.render.resolution_x, scene.render.resolution_y = 64, 36
    cam = scene.camera
    start = cam.location.copy()
    right = cam.matrix_world.col[0].xyz
    with ft.ui.animation.linear_keys():
        for frame, dx in ((0, -0.4), (1, 0.0), (2, 0.4)):  # fast sideways
            cam.location = start + right * dx
            cam.keyframe_insert("location", frame=frame)
    scene.frame_set(1)
    s.render_samples = 1
    sharp = render_passes(scene, "sharp")
    mean = np.zeros_like(sharp["Combined"][..., :3])
    times = np.linspace(-0.5, 0.5, 17)
    for t in times:
        whole = int(np.floor(1 + t))
        scene.frame_set(whole, subframe=float(1 + t - whole))
        mean += render_passes(scene, "t%+.3f" % t)["Combined"][..., :3] / len(times)
    scene.frame_set(1)
    scene.render.use_motion_blur = True
    scene.render.motion_blur_shutter = 1.0
    s.render_samples = 32
    blurred = render_passes(scene, "blurred")
    reference = np.clip(mean, 0, 1)
    p_blur = _psnr(np.clip(blurred["Combined"][..., :3], 0, 1), reference)
    p_sharp = _psnr(np.clip(sharp["Combined"][..., :3], 0, 1), reference)
    assert p_blur > p_sharp + 6.0 and p_blur > 28.0, (p_sharp, p_blur)
    assert np.array_equal(blurred["Depth"], sharp["Depth"])
