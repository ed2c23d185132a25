"""Speed against accuracy: candidate quality settings on every seed view,
measured against a Reference render of the same view.

    .venv/bin/python bench/quality_bench.py --resolution 320 180
    .venv/bin/python bench/quality_bench.py --candidates Seed Preview Final   # the shipped presets

For each view: the Reference preset (converged: absolute 1e-5, 5000 steps) and
each candidate are rendered through the engine; a row holds fenced ms, DE
evaluations per pixel, warp DE (the mean over 8x4 pixel blocks of the
block's largest count: what a GPU pays, pipeline/metrics.warp_de), the artefact rate (hit/miss flips plus distances off
by more than one pixel footprint), PSNR of Combined, and the candidate's
cost relative to the Seed rules. Writes CSV and a Pareto plot per view
(PNG; matplotlib from bench/requirements.txt)."""

import argparse
import math
import os

import numpy as np

import measure

def psnr(a, b):
    mse = float(np.mean((np.clip(a, 0, 1) - np.clip(b, 0, 1)) ** 2))
    return float("inf") if mse == 0 else 10 * math.log10(1.0 / mse)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "quality.csv", frames=3, batch=1)
    ap.add_argument("--candidates", nargs="*", default=None,
                    help="sweep points or preset names (presets/quality/*.py); default: the sweep and the "
                         "shipped presets")
    ap.add_argument("--plot", default=os.path.join("bench", "results", "pareto.png"))
    args = ap.parse_args(argv)
    measure.check_common(ap, args)

    bpy, ft, scene, user = measure.start("ft-quality-")
    views = measure.gallery_views(ft, args.views)
    # A shipped preset runs through Blender's preset operator, as in the menu.
    names = args.candidates or list(measure.SWEEP) + list(measure.PRESETS)
    measure.check_candidates(ap, names)
    metrics = ft.pipeline.metrics
    rows = []

    def render(name):
        bpy.ops.fractal_tracer.gallery_view(view=view)
        s = scene.fractal_tracer
        s.shading = 'SEED'
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
        measure.apply_candidate(bpy, scene, name)
        _lo, med, _hi, st, passes = measure.fenced(bpy, ft, scene, 2, args.frames, user, batch=args.batch)
        view_obj = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(),
                                                           *args.resolution)
        return med, st.mean_evaluations, {k: v.copy() for k, v in passes.items()}, view_obj

    for view in views:
        ref_ms, ref_de, ref, v = render("Reference")
        seed = None
        for name in names:
            ms, de, p, _v = render(name)
            warp = metrics.warp_de(p["info"][..., 0])
            if name.lower() in ("seed", "msc report"):
                seed = (de, warp, ms)
            flips, off = metrics.error_rates(ref["info"], p["info"], v.footprint(), v.ortho)
            within, p99 = metrics.depth_agreement(ref["info"], p["info"], v.footprint(), v.ortho)
            row = dict(view=view, candidate=name, ms=round(ms, 3), de_per_px=round(de, 3), warp_de=round(warp, 3),
                       artefact_rate=round(flips + off, 6), hit_flip_rate=round(flips, 6),
                       depth_off_rate=round(off, 6), within_footprint=round(within, 5),
                       p99_footprints=round(p99, 3),
                       psnr=round(psnr(ref["colour"][..., :3], p["colour"][..., :3]), 2),
                       reference_de_per_px=round(ref_de, 3), renderer=measure.renderer())
            rows.append(row)
        for r in rows:
            if r["view"] == view:
                r["cost_vs_seed"] = round(r["de_per_px"] / seed[0], 4) if seed else ""
                r["warp_vs_seed"] = round(r["warp_de"] / seed[1], 4) if seed else ""
                r["ms_vs_seed"] = round(r["ms"] / seed[2], 4) if seed else ""
                print("%-36s %-20s DE/px %7.2f (x%.2f)  warp DE %7.2f (x%.2f)  ms %8.3f (x%.2f)  flips %.3f%%  "
                      "within a footprint %6.2f%%  p99 %6.2f fp  PSNR %6.2f" % (
                          view, r["candidate"], r["de_per_px"], r["cost_vs_seed"] or 0, r["warp_de"],
                          r["warp_vs_seed"] or 0, r["ms"], r["ms_vs_seed"] or 0,
                          100 * r["hit_flip_rate"], 100 * r["within_footprint"], r["p99_footprints"], r["psnr"]),
                      flush=True)

    measure.write_csv(args.csv, rows)
    plt = measure.pyplot()
    if plt is not None:
        fig, axes = measure.panels(plt, len(views), 5, 4, 3.4)
        for ax, view in zip(axes, views):
            vr = [r for r in rows if r["view"] == view]
            for r in vr:
                ax.scatter(r["de_per_px"], 100 * r["hit_flip_rate"] + 1e-3,
                           c="red" if r["candidate"].lower() in ("seed", "msc report") else "tab:blue", s=18)
                ax.annotate(r["candidate"], (r["de_per_px"], 100 * r["hit_flip_rate"] + 1e-3), fontsize=6)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(view, fontsize=8)
            ax.set_xlabel("DE evaluations / pixel")
            ax.set_ylabel("hit/miss flips % (vs Reference)")
        fig.suptitle("Speed vs accuracy, %dx%d, %s" % (args.resolution[0], args.resolution[1], measure.renderer()),
                     fontsize=9)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print("wrote", args.plot)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
