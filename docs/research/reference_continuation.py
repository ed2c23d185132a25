"""Is the float64 reference converged? Continue its hits to a far finer stop.

    .venv/bin/python docs/research/reference_continuation.py --resolution 160 90 \\
        --views mandelbulb/bottleneck mandelbulb/default mandelbulb/no_space hall_of_pillars/default

bench/accuracy.py's reference stops where the float64 DE is under 1e-5. This
takes each of its hits on along the ray, stepping by the same DE, until the
DE is under --fraction of a pixel footprint (1e-3 by default), for up to
--steps more steps; a ray whose DE rises over 1e-4 has left the surface it
grazed (escaped). It prints, per view, the shares that converge, escape or
run out of steps, and how far (in footprints) the converging ones moved: a
reference whose hits move by more than a footprint is not converged at the
footprint scale there, and within-a-footprint against it measures which
surface a trace stops on, not how accurately."""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import accuracy  # noqa: E402
import measure  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=int, nargs=2, default=(160, 90), metavar=("W", "H"))
    ap.add_argument("--views", nargs="+", default=["mandelbulb/bottleneck", "mandelbulb/default"])
    ap.add_argument("--fraction", type=float, default=1e-3, help="the finer stop, in footprints")
    ap.add_argument("--steps", type=int, default=3000, help="steps at most after the reference's hit")
    args = ap.parse_args(argv)
    bpy, ft, scene, _user = measure.start("ft-reference-continuation-")
    w, h = args.resolution
    for key in args.views:
        formula, view = ft.fractals.registry().view(key)
        bpy.ops.fractal_tracer.gallery_view(view=key)
        s = scene.fractal_tracer
        values = formula.values(s)
        t_ref, hit_ref, _cos = accuracy.float64_trace(formula, values, view, w, h, s.view_distance)
        de = formula.cpu_de(values)
        o, d = accuracy.camera_rays(view, w, h)
        hits = np.nonzero(hit_ref.ravel())[0]
        t0 = t_ref.ravel()[hits]
        t = t0.copy()
        stop = args.fraction * t0 / h  # the gallery camera's footprint: t / height
        active = np.ones(len(hits), bool)
        converged = np.zeros(len(hits), bool)
        escaped = np.zeros(len(hits), bool)
        for _ in range(args.steps):
            i = np.nonzero(active)[0]
            if not len(i):
                break
            dist = de(o + d[hits[i]] * t[i, None])
            near, away = dist < stop[i], dist > 1e-4
            converged[i[near]] = True
            escaped[i[away & ~near]] = True
            active[i[near | away]] = False
            go = ~near & ~away
            t[i[go]] += dist[go]
        moved = np.abs(t - t0)[converged] / (t0[converged] / h)
        print("%-28s hits %6d  converged %5.1f %%  escaped %5.1f %%  out of steps %5.1f %%  "
              "moved over a footprint %5.1f %% of the converged (median %.2f, 90th percentile %.2f footprints)" % (
                  key, len(hits), 100 * converged.mean(), 100 * escaped.mean(), 100 * active.mean(),
                  100 * (moved > 1).mean() if moved.size else 0.0, np.median(moved) if moved.size else 0.0,
                  np.percentile(moved, 90) if moved.size else 0.0), flush=True)


if __name__ == "__main__":
    main()
