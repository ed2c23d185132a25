"""Anti-aliasing noise: each formula's first gallery view rendered with 1, 4,
16 and 64 Render Samples against a 256-sample render of the same frame.

    .venv/bin/python -m bench samples --resolution 320 180
    .venv/bin/python -m bench samples --views hall_of_pillars/default --shading SEED

Every render is a real F12 render (the extension's samples loop,
pipeline/samples.py); PSNR of Combined (clipped to [0, 1]) against the
reference, beside the render's wall time (llvmpipe: only the ratios mean
something). Target: >= 30 dB after 16 samples on every view. Writes CSV."""

import argparse
import math
import time

import numpy as np

import measure

COUNTS = (1, 4, 16, 64)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "samples.csv")
    ap.set_defaults(resolution=(320, 180))
    ap.add_argument("--reference-samples", type=int, default=256)
    ap.add_argument("--shading", choices=("SEED", "LIT", "HEATMAP"), default="LIT")
    args = ap.parse_args(argv)
    measure.check_common(ap, args)
    if args.reference_samples <= max(COUNTS):
        ap.error("--reference-samples must be above %d" % max(COUNTS))
    bpy, ft, scene, user = measure.start("ft-samples-")
    reg = ft.fractals.registry()
    views = args.views or [f.view_keys()[0] for f in reg if f.is_3d and f.view_keys()]
    rows = []
    for key in views:
        bpy.ops.fractal_tracer.gallery_view(view=key)
        s = scene.fractal_tracer
        s.shading = args.shading
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100

        def render(n):
            s.render_samples = n
            t0 = time.perf_counter()
            bpy.ops.render.render()
            return ft.engine.final.last_frame[2]["colour"][..., :3].copy(), time.perf_counter() - t0

        reference, ref_s = render(args.reference_samples)
        reference = np.clip(reference, 0, 1)
        for n in COUNTS:
            img, secs = render(n)
            mse = float(np.mean((np.clip(img, 0, 1) - reference) ** 2))
            psnr = float("inf") if mse == 0 else 10 * math.log10(1.0 / mse)
            rows.append(dict(view=key, samples=n, psnr=round(psnr, 2), seconds=round(secs, 3),
                             reference_samples=args.reference_samples, width=args.resolution[0],
                             height=args.resolution[1], shading=args.shading, renderer=measure.renderer()))
            print("%-32s %3d samples  PSNR %6.2f dB  %7.2f s" % (key, n, psnr, secs), flush=True)
    measure.write_csv(args.csv, rows)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
