"""Benchmark: fenced trace time and DE evaluations per pixel per gallery view.

    .venv/bin/python -m bench views                       # every 3D gallery view, 1280x720
    .venv/bin/python -m bench views --views mandelbulb/default --frames 20 --backend COMPUTE FRAGMENT

Each measured frame is a real final render (bpy.ops.render.render); the
time is the drawing core's fenced trace (dispatch, then a 1-pixel read that
waits for the GPU), never Blender's file or UI overhead. Beside each time:
the ratio to a bare trace (bench/bare.py) and what the frame gets wrong
against the converged Reference render (flips, hits within a footprint).
Prints a table with min/median/max and writes CSV."""

import argparse

import numpy as np

import measure


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "baseline.csv", frames=5, batch=1)
    ap.add_argument("--warmup", type=int, default=1, help="unmeasured frames first (shader compile)")
    ap.add_argument("--warm-seconds", type=float, default=1.0,
                    help="at least this long of unmeasured frames first (a GPU idle before runs slow at first)")
    ap.add_argument("--backend", nargs="+", default=["COMPUTE"], choices=("COMPUTE", "FRAGMENT"))
    ap.add_argument("--shading", default="SEED", choices=("SEED", "LIT", "HEATMAP"))
    ap.add_argument("--resolutions", type=int, nargs="+", default=None, metavar="W H",
                    help="several sizes, as pairs (640 360 1280 720 3840 2160); overrides --resolution")
    ap.add_argument("--no-bare", action="store_true",
                    help="skip the bare reference trace (bench/bare.py) and the ratio to it")
    ap.add_argument("--bare-literal", action="store_true",
                    help="also the bare trace with every formula parameter compiled in (bare.py literal), and "
                         "ours / it")
    ap.add_argument("--block-params", action="store_true",
                    help="ours reads every formula parameter from the block (options.literal_params off): the "
                         "variant before integer parameters were compiled in")
    ap.add_argument("--rounds", type=int, default=1,
                    help="alternate ours and the bare trace this many times, --frames fences each, and take the "
                         "median of the rounds' medians (a GPU whose clock moves during a view moves both)")
    ap.add_argument("--no-accuracy", action="store_true",
                    help="skip the error measures against the converged Reference render of each view")
    args = ap.parse_args(argv)
    measure.check_common(ap, args)
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    sizes = [tuple(args.resolution)]
    if args.resolutions:
        if len(args.resolutions) % 2 or min(args.resolutions) <= 0:
            ap.error("--resolutions takes positive pairs W H")
        sizes = list(zip(args.resolutions[::2], args.resolutions[1::2]))

    bpy, ft, scene, user = measure.start("ft-bench-")
    if args.block_params:
        ft.pipeline.options.current = ft.pipeline.options.TraceOptions(keep_last_frame=True, literal_params=False)
    views = measure.gallery_views(ft, args.views)
    if not args.no_bare:
        import bare
        measure.init_gpu(bpy, scene)  # the bare trace dispatches outside render()
    scene.render.resolution_percentage = 100
    rows = []
    for (width, height) in sizes:
        scene.render.resolution_x, scene.render.resolution_y = width, height
        for view in views:
            bpy.ops.fractal_tracer.gallery_view(view=view)
            scene.fractal_tracer.shading = args.shading
            for backend in args.backend:
                scene.fractal_tracer.backend = backend
                warmup = max(args.warmup, measure.warm_frames(bpy, ft, scene, user, args.warm_seconds))
                ours, theirs, literal = [], [], []
                for _round in range(args.rounds):
                    # A later round starts after the bare trace: one unmeasured frame first.
                    ours.append(measure.fenced(bpy, ft, scene, warmup if not ours else max(1, args.warmup),
                                               args.frames, user, args.batch))
                    if not args.no_bare:
                        theirs.append(bare.time_view(bpy, ft, scene, width, height, args.frames, args.batch))
                        if args.bare_literal:
                            literal.append(bare.time_view(bpy, ft, scene, width, height, args.frames, args.batch,
                                                          literal=True))
                ms_min, ms_max = min(o[0] for o in ours), max(o[2] for o in ours)
                ms_med = float(np.median([o[1] for o in ours]))
                stats, passes = ours[-1][3], ours[-1][4]
                info = passes["info"].copy()
                row = dict(view=view, backend=backend, width=width, height=height,
                           frames=args.frames, batch=args.batch, rounds=args.rounds, ms_min=round(ms_min, 4),
                           ms_median=round(ms_med, 4), ms_max=round(ms_max, 4),
                           de_per_pixel=round(stats.mean_evaluations, 3),
                           warp_de=round(ft.pipeline.metrics.warp_de(info[..., 0]), 3), renderer=measure.renderer())
                text = ""
                if not args.no_bare:
                    b_min, b_de = min(b[0] for b in theirs), theirs[-1][3]
                    b_med = float(np.median([b[1] for b in theirs]))
                    row.update(bare_ms_min=round(b_min, 4), bare_ms_median=round(b_med, 4),
                               bare_de_per_pixel=round(b_de, 3), ratio_to_bare=round(ms_med / b_med, 3))
                    text = "  bare %9.3f ms (%6.1f DE/px)  ours/bare x%.2f" % (b_med, b_de, row["ratio_to_bare"])
                    if literal:
                        l_med = float(np.median([b[1] for b in literal]))
                        row.update(bare_literal_ms_median=round(l_med, 4),
                                   ratio_to_bare_literal=round(ms_med / l_med, 3))
                        text += "  bare literal %9.3f ms  ours/it x%.2f" % (l_med, row["ratio_to_bare_literal"])
                if not args.no_accuracy:
                    row.update(accuracy(bpy, ft, scene, user, view, info, width, height))
                    text += "  flips %.3f%%  within a footprint %.2f%%" % (100 * row["flips"],
                                                                          100 * row["within_footprint"])
                rows.append(row)
                print("%-36s %4dx%-4d %-8s  ms min %9.3f  median %9.3f  max %9.3f   DE/px %7.1f  warp DE %7.1f%s" % (
                    view, width, height, backend, row["ms_min"], row["ms_median"], row["ms_max"],
                    row["de_per_pixel"], row["warp_de"], text), flush=True)
    measure.write_csv(args.csv, rows)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


def accuracy(bpy, ft, scene, user, view, info, width, height):
    """What the timed frame gets wrong against the converged Reference
    render of the same view (docs/accuracy.md): flips, the share of hits
    within a footprint in depth and its 99th percentile in footprints.
    Leaves the scene on the view's own rules again."""
    measure.apply_candidate(bpy, scene, "Reference")
    _lo, _med, _hi, _st, ref = measure.fenced(bpy, ft, scene, 0, 1, user)
    v = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), width, height)
    flips, _off = ft.pipeline.metrics.error_rates(ref["info"], info, v.footprint(), v.ortho)
    within, p99 = ft.pipeline.metrics.depth_agreement(ref["info"], info, v.footprint(), v.ortho)
    shading = scene.fractal_tracer.shading
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.fractal_tracer.shading = shading
    return dict(flips=round(flips, 6), within_footprint=round(within, 5), p99_footprints=round(p99, 3))


if __name__ == "__main__":
    main()
