"""Does the float64 reference depend on its own epsilon? Trace it again finer.

    .venv/bin/python docs/research/reference_epsilon.py --resolution 96 54 \\
        --views mandelbox/overview pseudo_kleinian/gallery hybrid/bulb_box hall_of_pillars/default

bench/accuracy.py's reference stops where the float64 DE is under 1e-5
(absolute). On the dusty formulas final_miss_probe.py finds Final's misses
are rays that pass a sliver at a median 2e-4 footprint, about 1e-5 in
absolute terms: the reference's own epsilon. This traces each view again
with smaller epsilons (and more steps) and prints, against the 1e-5 trace,
the hit share, the flips and the share of pixels both hit whose depth lies
within a footprint (t / height). A reference that moves by more than a
footprint when its epsilon shrinks is not converged there, and a target of
"99 % within a footprint of it" is then a target on which sliver the
reference happened to stop at, not on the accuracy of a preset."""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import accuracy  # noqa: E402
import measure  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=int, nargs=2, default=(96, 54), metavar=("W", "H"))
    ap.add_argument("--views", nargs="+", default=["mandelbox/overview", "hall_of_pillars/default"])
    ap.add_argument("--epsilons", type=float, nargs="+", default=[1e-6, 1e-7])
    ap.add_argument("--steps", type=int, default=20000, help="steps at most of the finer traces")
    args = ap.parse_args(argv)
    bpy, ft, scene, _user = measure.start("ft-reference-epsilon-")
    w, h = args.resolution
    for key in args.views:
        formula, view = ft.fractals.registry().view(key)
        bpy.ops.fractal_tracer.gallery_view(view=key)
        s = scene.fractal_tracer
        values = formula.values(s)
        t_ref, hit_ref, _cos = accuracy.float64_trace(formula, values, view, w, h, s.view_distance)
        print("%-26s eps 1e-05  hits %5.1f %% of the pixels" % (key, 100 * hit_ref.mean()), flush=True)
        for eps in args.epsilons:
            t, hit, _ = accuracy.float64_trace(formula, values, view, w, h, s.view_distance, epsilon=eps,
                                               max_steps=args.steps)
            both = hit & hit_ref
            off = np.abs(t - t_ref)[both] / (t_ref[both] / h)
            # A ray neither hit nor past the view distance ran out of steps:
            # a hit share that falls only through those would be the step
            # limit, not the surface.
            out = ~hit & (t < s.view_distance)
            print("%-26s eps %.0e  hits %5.1f %%  out of steps %5.2f %%  flips against 1e-5 %5.2f %%  within a "
                  "footprint of 1e-5 %5.1f %%  moved median %.2f, 90th percentile %.1f footprints" % (
                      key, eps, 100 * hit.mean(), 100 * out.mean(), 100 * (hit != hit_ref).mean(),
                      100 * (off <= 1).mean(), np.median(off), np.percentile(off, 90)), flush=True)


if __name__ == "__main__":
    main()
