"""What compute rounds could save on a GPU, modelled from real per-pixel
step counts (pipeline/rounds.py; no GPU needed).

A GPU runs 32 rays of a warp in lock step, so a warp costs what its slowest
ray costs. This renders each view (NONE and SDF, under each --presets) on
whatever GL the machine has, takes every pixel's DE evaluations and grid
steps from the info pass, and replays them through each round schedule:
round 1 in place over 8x4 tiles, later rounds over the packed rays still
going, each warp paying min(budget, its slowest ray's remaining steps). It
prints the cost per pixel in DE-step units (a grid step counted as
--grid-cost DE steps) against the mean, the cost no packing can beat.
Dispatch overheads are not modelled: measure on a GPU with
bench/sdf_bench.py --rounds.

    .venv/bin/python bench/rounds_model.py --resolution 640 360
"""

import argparse
import os

import numpy as np

import measure

FIELDS = ("view", "rules", "acceleration", "schedule", "rounds", "mean_cost", "model_cost", "vs_one_pass", "renderer")


def warp_order(a):
    """Per-pixel values in dispatch order: 8x8 groups row-major, each group
    row-major (a warp = 32 consecutive = an 8x4 tile)."""
    h, w = a.shape
    a = a[:h - h % 8, :w - w % 8]
    return a.reshape(h // 8, 8, w // 8, 8).transpose(0, 2, 1, 3).reshape(-1).astype(np.float64)


def schedule_cost(steps, budgets):
    """Mean warp cost per pixel of tracing `steps` (dispatch order) in
    rounds of `budgets` and a last round to the end."""
    remaining = steps
    cost = 0.0
    for r, budget in enumerate(tuple(budgets) + (np.inf,)):
        if r:
            remaining = remaining[remaining > 0]  # packed
        if remaining.size == 0:
            break
        pad = (-remaining.size) % 32
        warps = np.concatenate([remaining, np.zeros(pad)]).reshape(-1, 32)
        cost += np.minimum(warps.max(axis=1), budget).sum()
        remaining = remaining - budget
    return cost * 32 / steps.size


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=int, nargs=2, default=(640, 360), metavar=("W", "H"))
    ap.add_argument("--views", nargs="+", default=["mandelbulb/default", "hall_of_pillars/default"])
    ap.add_argument("--presets", nargs="+", default=["MSc Report", "Final"])
    ap.add_argument("--iterations", type=int, default=12, help="DE iterations (kept through the presets)")
    ap.add_argument("--schedules", nargs="+",
                    default=["off", "8,4,4,8", "8,4,4,4,4,8,16", "8,8,16,16,32,32,64", "4,4,8,8,16,16,32,32,64"])
    ap.add_argument("--grid-cost", type=float, default=0.25, help="a grid step's cost in DE evaluations")
    ap.add_argument("--levels", type=int, default=8)
    ap.add_argument("--csv", default=os.path.join("bench", "results", "rounds_model.csv"))
    args = ap.parse_args(argv)

    bpy, ft, scene, user = measure.start("ft-rounds-model-")
    rows = []
    for view in args.views:
        for preset in args.presets:
            bpy.ops.fractal_tracer.gallery_view(view=view)
            s = scene.fractal_tracer
            scene.render.resolution_x, scene.render.resolution_y = args.resolution
            scene.render.resolution_percentage = 100
            bpy.ops.script.execute_preset(
                filepath=os.path.join(measure.session.ROOT, "presets", "quality", preset + ".py"),
                menu_idname="FRACTAL_TRACER_MT_quality_presets")
            s.shading = 'SEED'
            if s.fractal == 'MANDELBULB':
                s.mandelbulb_iterations = args.iterations
            else:
                s.pillars_iterations = args.iterations
            s.sdf_region = 'BOUNDS' if s.fractal == 'MANDELBULB' else 'CAMERA'
            scene.frame_start = scene.frame_end = scene.frame_current
            s.sdf_levels = args.levels
            s.sdf_filepath = os.path.join(user, "model.vdb")
            bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
            for acc in ('NONE', 'SDF'):
                s.acceleration = acc
                _lo, _med, _hi, st, passes = measure.fenced(bpy, ft, scene, 0, 1, user)
                if acc == 'SDF' and st.sdf != "on":
                    raise RuntimeError("SDF not used: %s" % st.sdf)
                info = passes["info"]
                # x DE evaluations, w DE + grid steps: grid steps weighted.
                steps = warp_order(info[..., 0] + args.grid_cost * (info[..., 3] - info[..., 0]))
                one = schedule_cost(steps, ())
                for text in args.schedules:
                    budgets = ft.pipeline.rounds.parse(text)
                    cost = schedule_cost(steps, budgets)
                    rows.append(dict(view=view, rules=preset, acceleration=acc, schedule=text,
                                     rounds=len(budgets) + 1, mean_cost=round(float(steps.mean()), 3),
                                     model_cost=round(cost, 3), vs_one_pass=round(one / cost, 3),
                                     renderer=measure.renderer()))
                    print("%-26s %-6s %-4s %-20s mean %6.1f  warp cost %6.1f  x%.2f vs one pass" % (
                        view, preset, acc, text, steps.mean(), cost, one / cost), flush=True)
    measure.write_csv(args.csv, rows, FIELDS)
    print("grid step = %.2f DE; wrote %s" % (args.grid_cost, args.csv))


if __name__ == "__main__":
    main()
