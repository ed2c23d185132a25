"""Where a baked SDF's slow rays go: per band of hit distance, the share of
pixels and their DE evaluations and grid steps with SDF, against NONE's DE
evaluations on the same pixels (counts, no timing).

    .venv/bin/python bench/sdf_slow_rays.py                       # pillars default, Final, level 8
    .venv/bin/python bench/sdf_slow_rays.py --levels 9 --band 3 --limit 500

A pixel's band is its hit distance in the first bake's trace, so every bake
of one run (--limit takes several) is compared on the same pixels. Prints a
table and writes CSV."""

import argparse
import os

import numpy as np

import measure


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--view", default="hall_of_pillars/default")
    ap.add_argument("--resolution", type=int, nargs=2, default=(320, 180), metavar=("W", "H"))
    ap.add_argument("--preset", default="Final", help="quality preset (presets/quality/NAME.py)")
    ap.add_argument("--levels", type=int, default=8)
    ap.add_argument("--band", type=float, default=None, help="narrow band in voxels (default: the scene's)")
    ap.add_argument("--limit", type=float, nargs="+", default=[200.0],
                    help="Camera View distance limits to bake (Hall of Pillars views)")
    ap.add_argument("--edges", type=float, nargs="+", default=[100.0, 200.0, 300.0],
                    help="hit distances that split the bands")
    ap.add_argument("--csv", default=os.path.join("bench", "results", "sdf_slow_rays.csv"))
    args = ap.parse_args(argv)

    bpy, ft, scene, user = measure.start("ft-slow-rays-")
    measure.init_gpu(bpy, scene)
    s = measure.sdf_view(bpy, scene, args.view, args.preset, args.resolution, args.levels, args.band)
    s.sdf_filepath = os.path.join(user, "slow.vdb")

    def info(acc):
        s.acceleration = acc
        return measure.fenced(bpy, ft, scene, 0, 1, user)[4]["info"].copy()

    none = info('NONE')
    edges = [0.0] + list(args.edges) + [np.inf]
    rows, bands = [], None
    for limit in args.limit:
        s.sdf_distance_limit = limit
        bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
        sdf = info('SDF')
        if bands is None:
            bands = sdf[..., 1]  # info y: the ray's distance t
        de, grid = sdf[..., 0], sdf[..., 3] - sdf[..., 0]
        for lo, hi in zip(edges[:-1], edges[1:]):
            m = (bands >= lo) & (bands < hi)
            row = dict(view=args.view, preset=args.preset, levels=args.levels, limit=limit, t_from=lo, t_to=hi,
                       share=round(float(m.mean()), 4),
                       sdf_de=round(float(de[m].mean()), 2) if m.any() else "",
                       sdf_grid=round(float(grid[m].mean()), 2) if m.any() else "",
                       none_de=round(float(none[..., 0][m].mean()), 2) if m.any() else "",
                       de_work_share=round(float(de[m].sum() / de.sum()), 4))
            rows.append(row)
            print("limit %6.0f  t %6.0f-%-6s %5.1f %% of pixels  SDF %5.1f DE + %5.1f grid  NONE %5.1f DE  "
                  "%4.1f %% of SDF's DE work" % (limit, lo, "%.0f" % hi, 100 * row["share"], row["sdf_de"] or 0,
                                                  row["sdf_grid"] or 0, row["none_de"] or 0,
                                                  100 * row["de_work_share"]), flush=True)
    measure.write_csv(args.csv, rows)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
