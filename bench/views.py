"""Benchmark: fenced trace time and DE evaluations per pixel per gallery view.

    .venv/bin/python -m bench views                       # every 3D gallery view, 1280x720
    .venv/bin/python -m bench views --views mandelbulb/default --frames 20 --backend COMPUTE FRAGMENT

Each measured frame is a real final render (bpy.ops.render.render); the
time is the drawing core's fenced trace (dispatch, then a 1-pixel read that
waits for the GPU), never Blender's file or UI overhead. Prints a table with
min/median/max and writes CSV."""

import argparse
import os

import measure


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "baseline.csv", frames=5, batch=1)
    ap.add_argument("--warmup", type=int, default=1, help="unmeasured frames first (shader compile)")
    ap.add_argument("--warm-seconds", type=float, default=1.0,
                    help="at least this long of unmeasured frames first (a GPU idle before runs slow at first)")
    ap.add_argument("--backend", nargs="+", default=["COMPUTE"], choices=("COMPUTE", "FRAGMENT"))
    ap.add_argument("--shading", default="SEED", choices=("SEED", "LIT", "HEATMAP"))
    args = ap.parse_args(argv)
    measure.check_common(ap, args)

    bpy, ft, scene, user = measure.start("ft-bench-")
    views = measure.gallery_views(ft, args.views)
    scene.render.resolution_x, scene.render.resolution_y = args.resolution
    scene.render.resolution_percentage = 100
    rows = []
    for view in views:
        bpy.ops.fractal_tracer.gallery_view(view=view)
        scene.fractal_tracer.shading = args.shading
        for backend in args.backend:
            scene.fractal_tracer.backend = backend
            warmup = max(args.warmup, measure.warm_frames(bpy, ft, scene, user, args.warm_seconds))
            ms_min, ms_med, ms_max, stats, _passes = measure.fenced(bpy, ft, scene, warmup, args.frames, user,
                                                                       args.batch)
            row = dict(view=view, backend=backend, width=args.resolution[0], height=args.resolution[1],
                       frames=args.frames, batch=args.batch, ms_min=round(ms_min, 4), ms_median=round(ms_med, 4),
                       ms_max=round(ms_max, 4), de_per_pixel=round(stats.mean_evaluations, 3),
                       renderer=measure.renderer())
            rows.append(row)
            print("%-40s %-8s  ms min %9.2f  median %9.2f  max %9.2f   DE/px %7.1f" % (
                view, backend, row["ms_min"], row["ms_median"], row["ms_max"], row["de_per_pixel"]), flush=True)
    measure.write_csv(args.csv, rows)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
