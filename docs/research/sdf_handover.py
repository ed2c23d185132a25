"""Where the baked grid hands rays over to the DE, and what they cost after.

    .venv/bin/python bench/sdf_handover.py                                  # Mandelbulb, level 8, 640x360
    .venv/bin/python bench/sdf_handover.py --view hall_of_pillars/default --levels 9 --band 3

Traces the view with NONE and with SDF in its probe variant (pipeline.params.
SDF_PROBE, shaders/trace_lib.glsl FT_SDF_PROBE: the passes give the t where
the grid handed each ray over and the DE there) and prints, over the pixels
both call hits, percentiles of the DE at the hand-over and of the distance
along the ray from there to the hit (both in voxels), and the DE evaluations
SDF spends after the hand-over against NONE's on the same pixels; then the
same per band of hit distance (--edges) and per band of the DE at the
hand-over. A hand-over that stops a voxel short of a surface the ray meets
at a grazing angle leaves it many voxels of DE steps. Counts, no timing (a
GPU's counts equal llvmpipe's). Writes CSV."""

import argparse
import os

import numpy as np

import measure

FIELDS = ("view", "preset", "levels", "voxel", "band", "from", "to", "share_of_hits", "de_at_handover_voxels",
          "gap_voxels", "sdf_de_after", "none_de")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--view", default="mandelbulb/default")
    ap.add_argument("--resolution", type=int, nargs=2, default=(640, 360), metavar=("W", "H"))
    ap.add_argument("--preset", default="Final", help="quality preset (presets/quality/NAME.py)")
    ap.add_argument("--iterations", type=int, default=12, help="Mandelbulb DE iterations")
    ap.add_argument("--levels", type=int, default=8)
    ap.add_argument("--band", type=float, default=None, help="narrow band in voxels (default: the scene's)")
    ap.add_argument("--limit", type=float, default=200.0, help="Camera View distance limit (Hall of Pillars)")
    ap.add_argument("--edges", type=float, nargs="+", default=None,
                    help="hit distances that split the bands (default: none for the Mandelbulb, 100 200 300)")
    ap.add_argument("--csv", default=os.path.join("bench", "results", "sdf_handover.csv"))
    args = ap.parse_args(argv)

    bpy, ft, scene, user = measure.start("ft-handover-")
    measure.init_gpu(bpy, scene)
    s = measure.sdf_view(bpy, scene, args.view, args.preset, args.resolution, args.levels, args.band, args.limit)
    if s.fractal == 'MANDELBULB':
        s.mandelbulb_iterations = args.iterations
        edges = args.edges or []
    else:
        edges = args.edges or [100.0, 200.0, 300.0]
    s.sdf_filepath = os.path.join(user, "handover.vdb")

    def passes(acc):
        s.acceleration = acc
        p = measure.fenced(bpy, ft, scene, 0, 1, user)[4]
        return p["info"].copy(), p["geom"].copy()

    none, _ = passes('NONE')
    bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
    voxel = float(ft.sdf.vdb_io.read(s.sdf_filepath)[1]["ft_voxel_size"])
    ft.pipeline.params.SDF_PROBE = True
    try:
        info, geom = passes('SDF')
    finally:
        ft.pipeline.params.SDF_PROBE = False
    hit = (info[..., 2] == 1) & (none[..., 2] == 1)
    t_hit = info[..., 1][hit]
    de_h = geom[..., 0][hit] / voxel
    gap = (t_hit - info[..., 3][hit]) / voxel
    after, none_de = info[..., 0][hit], none[..., 0][hit]
    print("%s, %s, level %d (voxel %.4g): %.1f %% of pixels hit; SDF %.2f DE a hit after the hand-over, NONE %.2f"
          % (args.view, args.preset, args.levels, voxel, 100 * hit.mean(), after.mean(), none_de.mean()))
    rows = []

    def row(band, lo, hi, m):
        r = dict(view=args.view, preset=args.preset, levels=args.levels, voxel=round(voxel, 6), band=band,
                 share_of_hits=round(float(m.mean()), 4), de_at_handover_voxels=round(float(np.median(de_h[m])), 3),
                 gap_voxels=round(float(np.median(gap[m])), 2), sdf_de_after=round(float(after[m].mean()), 2),
                 none_de=round(float(none_de[m].mean()), 2))
        r["from"], r["to"] = lo, hi
        rows.append(r)
        print("  %-10s %8s-%-8s %5.1f %% of hits  DE at hand-over %6.3f vox (median)  on to the hit %7.2f vox  "
              "SDF %5.1f DE after it  NONE %5.1f DE" % (band, lo, hi, 100 * r["share_of_hits"],
                                                       r["de_at_handover_voxels"], r["gap_voxels"],
                                                       r["sdf_de_after"], r["none_de"]), flush=True)

    for q in (10, 25, 50, 75, 90):
        print("  percentile %2d: DE at hand-over %.3f vox, on to the hit %.2f vox, %d DE after it (NONE %d)" % (
            q, np.percentile(de_h, q), np.percentile(gap, q), np.percentile(after, q), np.percentile(none_de, q)))
    bounds = [0.0] + edges + [np.inf]
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        m = (t_hit >= lo) & (t_hit < hi)
        if m.any():
            row("hit t", lo, hi, m)
    for lo, hi in ((0.0, 0.25), (0.25, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, np.inf)):
        m = (de_h >= lo) & (de_h < hi)
        if m.any():
            row("DE voxels", lo, hi, m)
    measure.write_csv(args.csv, rows, FIELDS)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
