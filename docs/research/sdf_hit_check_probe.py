"""Probe (issue 19): can one DE evaluation at the grid's hit tell the grid's
good hits from its bad ones, so that Finish with DE runs only where the
grid is off?

    .venv/bin/python docs/research/sdf_hit_check_probe.py --levels 9 --band 3 --resolution 320 180

The grid alone puts about 92 % of its hits within a footprint of the
converged trace (docs/engineering.md, "Why the grid alone stops at about
92 %"); Finish with DE puts 99.4 % there but runs the DE's whole last
stretch (Final's Refine Steps) on every grid hit, 13 DE evaluations a pixel.
This probe renders the Mandelbulb's seed view (Final, 12 iterations) three
ways: the converged Reference, the grid alone (Voxels per Footprint 0.5) and
the grid with the finish. Over the pixels the grid ended, it evaluates the
float64 DE (tests/cpu_reference.py) at the grid's hit p and a little in
front of it along the ray, and for each rule below keeps the grid's hit
where the rule accepts it and the finish's result elsewhere. It prints,
per rule, the share of grid hits accepted, the accepted ones' share within
a footprint, and the combined frame's share within a footprint and DE
evaluations a pixel (the check's evaluations counted: one or two per grid
hit), beside the two ends.

Rules (fp: the pixel footprint at the hit, h: the voxel):
- "de < a fp": accept where 0 < DE(p) < a * fp. The DE is a lower bound,
  so a large DE(p) (or one <= 0: inside) puts the grid's hit provably off;
  a small one does not prove it near (the DE underestimates).
- "ratio": DE at p and at p - h along the ray extrapolate the DE to 0 at t*;
  accept where |t* - t_grid| < a * fp (the DE-ratio test Refine Steps uses)."""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests"))
import measure  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, default=9)
    ap.add_argument("--band", type=float, default=3)
    ap.add_argument("--resolution", type=int, nargs=2, default=[320, 180])
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--preset", default="Final")
    ap.add_argument("--vdb", default=None, help="use this bake of the view and level instead of baking")
    ap.add_argument("--thresholds", type=float, nargs="+", default=[0.05, 0.1, 0.25, 0.5, 1.0])
    args = ap.parse_args()
    bpy, ft, scene, user = measure.start("ft-sdf-check-")
    measure.init_gpu(bpy, scene)
    import numpy as np
    import cpu_reference

    s = measure.sdf_view(bpy, scene, "mandelbulb/default", args.preset, args.resolution, args.levels,
                         band=args.band)
    s.mandelbulb_iterations = args.iterations
    if args.vdb:
        s.sdf_filepath = args.vdb
    else:
        s.sdf_filepath = os.path.join(user, "probe.vdb")
        bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
    view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), *args.resolution)
    ref = measure.converged_info(bpy, ft, scene)
    s.acceleration = 'SDF'
    s.sdf_surface = True
    s.sdf_voxels_per_footprint = 0.5
    frames = {}
    for finish in (False, True):
        s.sdf_de_finish = finish
        bpy.ops.render.render()
        if ft.engine.final.last_frame[1].sdf != "on":
            raise SystemExit("SDF not used: %s" % ft.engine.final.last_frame[1].sdf)
        frames[finish] = ft.engine.final.last_frame[2]["info"].copy()
    alone, finished = frames[False], frames[True]
    vdb_io = __import__(ft.__name__ + ".sdf.vdb_io", fromlist=["read"])
    h = vdb_io.read(s.sdf_filepath)[0].region.voxel
    fp_all = view.footprint() * ref[..., 1]
    grid = (alone[..., 2] > 0) & (alone[..., 0] == 0)

    ys, xs = np.nonzero(grid)
    o, d = measure.pixel_rays(view, xs, ys)
    t_grid = alone[ys, xs, 1].astype(float)
    fp = view.footprint() * t_grid

    def de(t):
        return cpu_reference.mandelbulb_de(o + d * t[:, None], power=8.0, iterations=args.iterations, escape=2.0)

    d0 = de(t_grid)
    d1 = de(t_grid - h)
    with np.errstate(all="ignore"):
        t_star = np.where(d1 > d0, t_grid + d0 * h / (d1 - d0), np.inf)

    both = (ref[..., 2] > 0) & (alone[..., 2] > 0)

    def summary(label, depth, steps, accepted=None):
        err = np.abs(depth - ref[..., 1])
        m = (ref[..., 2] > 0) & (depth > 0)
        flips = 100 * ((ref[..., 2] > 0) != (depth > 0)).mean()
        line = "%-22s within a footprint %.2f %%, flips %.3f %%, DE/px %.2f" % (
            label, 100 * (err[m] <= fp_all[m]).mean(), flips, steps.mean())
        if accepted is not None:
            a_err = np.abs(t_grid - ref[ys, xs, 1])[accepted & both[ys, xs]]
            a_fp = fp_all[ys, xs][accepted & both[ys, xs]]
            line += ", accepted %.1f %% of grid hits (%.2f %% of them within)" % (
                100 * accepted.mean(), 100 * (a_err <= a_fp).mean() if len(a_err) else float("nan"))
        print(line, flush=True)

    print("level %d, voxel %.5f (%.2f footprints at the median grid hit), grid hits %d of %d pixels" % (
        args.levels, h, np.median(h / fp), grid.sum(), grid.size), flush=True)
    bad = both[ys, xs] & (np.abs(t_grid - ref[ys, xs, 1]) > fp_all[ys, xs])
    late = t_grid > ref[ys, xs, 1]
    print("grid hits off by more than a footprint: %.2f %% of grid hits; of them %.1f %% behind the converged "
          "hit (the ray passed detail the grid does not hold), %.1f %% in front; DE(p) <= 0 on %.1f %% of them "
          "(on %.1f %% of the good ones)" % (100 * bad.mean(), 100 * (bad & late).sum() / max(bad.sum(), 1),
                                           100 * (bad & ~late).sum() / max(bad.sum(), 1),
                                           100 * (d0[bad] <= 0).mean(), 100 * (d0[~bad & both[ys, xs]] <= 0).mean()),
          flush=True)
    summary("grid alone", np.where(alone[..., 2] > 0, alone[..., 1], 0.0), alone[..., 0])
    summary("Finish with DE", np.where(finished[..., 2] > 0, finished[..., 1], 0.0), finished[..., 0])
    fin_depth = np.where(finished[..., 2] > 0, finished[..., 1], 0.0)
    for rule, evals in (("de", 1.0), ("ratio", 2.0)):
        for a in args.thresholds:
            if rule == "de":
                accepted = (d0 > 0) & (d0 < a * fp)
            else:
                accepted = (d0 > 0) & (np.abs(t_star - t_grid) < a * fp)
            depth = fin_depth.copy()
            steps = finished[..., 0].astype(float).copy()
            depth[ys[accepted], xs[accepted]] = t_grid[accepted]
            steps[ys[accepted], xs[accepted]] = 0.0
            steps[ys, xs] += evals
            summary("%s < %.2f fp" % (rule, a), depth, steps, accepted)


if __name__ == "__main__":
    main()
