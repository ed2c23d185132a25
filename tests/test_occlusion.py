"""DE Occlusion (shaders/trace_lib.glsl ft_de_ao) converges over render
samples: each sample draws its own tap distances (pipeline/lighting.py
occlusion_jitter), so the mean of 16 samples of 4 taps is the occlusion a
256-sample render of 64 taps gives. The fixed taps of before drew the same
shells of the Mandelbulb's 4-iteration estimate in every sample: rings that
no number of samples smoothed. Compared on the AO pass (the occlusion
alone: no lights, no colour), 96x54 (31.9 dB): at 64x36 the pixel jitter alone
holds 16 samples to 31.7 dB (16 samples of 64 taps)."""

import bpy
import numpy as np

from helpers import render_passes

W, H = 96, 54


def _occlusion(scene, samples, taps, name):
    scene.render.resolution_x, scene.render.resolution_y = W, H
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s = scene.fractal_tracer
    s.shading = 'LIT'
    s.soft_shadows = False
    s.de_ao = True
    s.de_ao_taps = taps
    s.ao_strength = 0.0  # the step count's occlusion off: DE Occlusion alone
    s.render_samples = samples
    scene.view_layers[0].use_pass_ambient_occlusion = True
    scene.view_layers[0].use_pass_z = True
    p = render_passes(scene, name)
    return p["AO"][..., 0], p["Depth"][..., 0] < 1e9


def _psnr(a, b):
    return 10.0 * np.log10(1.0 / max(float(np.mean((a - b) ** 2)), 1e-12))


def test_sixteen_samples_converge_on_the_many_tap_occlusion(scene):
    reference, hit = _occlusion(scene, 256, 64, "reference")
    assert hit.mean() > 0.3 and reference[hit].std() > 0.05, "the view shows no occlusion to compare"
    sixteen, _ = _occlusion(scene, 16, 4, "sixteen")
    one, _ = _occlusion(scene, 1, 4, "one")
    psnr16, psnr1 = _psnr(sixteen[hit], reference[hit]), _psnr(one[hit], reference[hit])
    print("occlusion PSNR against 256 samples x 64 taps: 1 sample %.1f dB, 16 samples %.1f dB" % (psnr1, psnr16))
    assert psnr16 >= 30.0, "16 samples: %.1f dB" % psnr16
    assert psnr16 > psnr1 + 3.0, "samples do not converge (1: %.1f dB, 16: %.1f dB)" % (psnr1, psnr16)


def test_the_taps_are_a_setting_that_counts_its_evaluations(scene, ft):
    """Occlusion Taps: the hit, the slope and the taps, in the Steps pass."""
    s = scene.fractal_tracer
    scene.render.resolution_x, scene.render.resolution_y = W, H
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    s.shading = 'LIT'
    s.soft_shadows = False
    scene.view_layers[0].use_pass_z = True
    counts = {}
    for taps in (4, 9):
        s.de_ao = True
        s.de_ao_taps = taps
        on = render_passes(scene, "taps%d" % taps)
        s.de_ao = False
        off = render_passes(scene, "off%d" % taps)
        hit = on["Depth"][..., 0] < 1e9
        counts[taps] = np.unique((on["Steps"][..., 0] - off["Steps"][..., 0])[hit])
    assert list(counts[4]) == [6.0] and list(counts[9]) == [11.0], counts


def test_jitter_is_even_and_sample_zero_is_the_fixed_taps(ft):
    jitter = ft.pipeline.lighting.occlusion_jitter
    assert jitter(0) == (1.0, 0.5, 0.0, 0.0)
    u = np.array([jitter(k)[:2] for k in range(1, 17)])
    assert ((u[:, 0] > 0.0) & (u[:, 0] <= 1.0)).all() and ((u[:, 1] >= 0.0) & (u[:, 1] < 1.0)).all()
    # Any 16 consecutive samples cover each quarter of both offsets.
    for col in range(2):
        assert set(np.minimum((u[:, col] * 4).astype(int), 3)) == {0, 1, 2, 3}
