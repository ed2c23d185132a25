"""Speed against accuracy: candidate quality settings on every seed view,
measured against a Reference render of the same view.

    .venv/bin/python bench/quality_bench.py --resolution 320 180
    .venv/bin/python bench/quality_bench.py --candidates Seed Preview Final   # the shipped presets

For each view: the Reference preset (converged: absolute 1e-5, 5000 steps) and
each candidate are rendered through the engine; a row holds fenced ms, DE
evaluations per pixel, the artefact rate (hit/miss flips plus distances off
by more than one pixel footprint), PSNR of Combined, and the candidate's
cost relative to the Seed rules. Writes CSV and a Pareto plot per view
(PNG; matplotlib from bench/requirements.txt)."""

import argparse
import math
import os

import numpy as np

import measure

# Every candidate is measured against the converged Reference preset
# (presets/quality/Reference.py: absolute 1e-5, 5000 steps, the float32
# guard), which `python -m bench accuracy` validates against float64.
SWEEP = {
    "seed": None,  # the seed's rules, set by the seed view operator
    "abs1e-4_guard": dict(epsilon_mode='ABSOLUTE', hit_epsilon=1e-4, float32_guard=True),
    "abs1e-3_guard": dict(epsilon_mode='ABSOLUTE', hit_epsilon=1e-3, float32_guard=True),
}
for px in (0.25, 0.5, 1.0, 2.0):
    for steps in (100, 250, 999):
        SWEEP["pixel%g_steps%d" % (px, steps)] = dict(epsilon_mode='PIXEL', epsilon_pixels=px, max_steps=steps,
                                                       float32_guard=True)


def preset_path(name):
    return os.path.join(measure.session.ROOT, "presets", "quality", name + ".py")


def psnr(a, b):
    mse = float(np.mean((np.clip(a, 0, 1) - np.clip(b, 0, 1)) ** 2))
    return float("inf") if mse == 0 else 10 * math.log10(1.0 / mse)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "quality.csv", frames=3)
    ap.add_argument("--candidates", nargs="*", default=None,
                    help="preset names (presets/quality/*.py); default: the built-in sweep")
    ap.add_argument("--plot", default=os.path.join("bench", "results", "pareto.png"))
    args = ap.parse_args(argv)
    measure.check_common(ap, args)

    bpy, ft, scene, user = measure.start("ft-quality-")
    views = measure.gallery_views(ft, args.views)
    # A shipped preset runs through Blender's preset operator, as in the menu.
    candidates = ({n: preset_path(n) for n in args.candidates} if args.candidates else SWEEP)
    metrics = ft.engine.metrics
    rows = []

    def render(values):
        bpy.ops.fractal_tracer.gallery_view(view=view)
        s = scene.fractal_tracer
        s.shading = 'SEED'
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
        if isinstance(values, str):
            bpy.ops.script.execute_preset(filepath=values, menu_idname="FRACTAL_TRACER_MT_quality_presets")
        else:
            for k, v in (values or {}).items():
                setattr(s, k, v)
        _lo, med, _hi, st, passes = measure.fenced(bpy, ft, scene, 1, args.frames, user)
        view_obj = ft.engine.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(),
                                                           *args.resolution)
        return med, st.mean_evaluations, {k: v.copy() for k, v in passes.items()}, view_obj

    for view in views:
        ref_ms, ref_de, ref, v = render(preset_path("Reference"))
        seed_de = None
        for name, values in candidates.items():
            ms, de, p, _v = render(values)
            if name.lower() in ("seed", "msc report"):
                seed_de = de
            flips, off = metrics.error_rates(ref["info"], p["info"], v.footprint(), v.ortho)
            row = dict(view=view, candidate=name, ms=round(ms, 3), de_per_px=round(de, 3),
                       artefact_rate=round(flips + off, 6), hit_flip_rate=round(flips, 6),
                       depth_off_rate=round(off, 6),
                       psnr=round(psnr(ref["colour"][..., :3], p["colour"][..., :3]), 2),
                       reference_de_per_px=round(ref_de, 3), renderer=measure.renderer())
            rows.append(row)
        for r in rows:
            if r["view"] == view:
                r["cost_vs_seed"] = round(r["de_per_px"] / seed_de, 4) if seed_de else ""
                print("%-36s %-20s DE/px %7.2f  (x%.2f of seed)  ms %8.2f  flips %.3f%%  depth off %.3f%%  "
                      "PSNR %6.2f" % (view, r["candidate"], r["de_per_px"], r["cost_vs_seed"] or 0, r["ms"],
                                      100 * r["hit_flip_rate"], 100 * r["depth_off_rate"], r["psnr"]), flush=True)

    measure.write_csv(args.csv, rows)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        n = len(views)
        cols = min(n, 5)
        fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(4 * cols, 3.4 * ((n + cols - 1) // cols)),
                                 squeeze=False)
        for ax, view in zip(axes.ravel(), views):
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
        for ax in axes.ravel()[n:]:
            ax.axis("off")
        fig.suptitle("Speed vs accuracy, %dx%d, %s" % (args.resolution[0], args.resolution[1], measure.renderer()),
                     fontsize=9)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print("wrote", args.plot)
    except ImportError:
        print("matplotlib missing (pip install -r bench/requirements.txt): no plot")
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
