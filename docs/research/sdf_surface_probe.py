"""Probe (issue 19): how far the grid's surface lies from the converged
surface, in voxels and in pixel footprints, for the Mandelbulb's seed view.

    .venv/bin/python docs/research/sdf_surface_probe.py --levels 8 --resolution 320 180 --vpf 0.25 0.5

Bakes the view at each level, traces the converged Reference (no grid),
then Final with the grid as the surface (Finish with DE off) at each Voxels
per Footprint (at 2 and above a level-8 voxel is too coarse for the view's
footprints: no ray ends on the grid), and
prints, over the pixels both hit whose ray the grid ended (no DE step):
the share within a footprint, the depth error's quantiles in voxels, and
the hit/miss flips."""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
import measure  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, nargs="+", default=[8])
    ap.add_argument("--resolution", type=int, nargs=2, default=[320, 180])
    ap.add_argument("--vpf", type=float, nargs="+", default=[1.0])
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--band", type=float, default=None, help="narrow band in voxels (level 9 needs 3)")
    ap.add_argument("--surface-level", type=float, nargs="+", default=[0.0],
                    help="the value, in voxels, the grid's surface is at (pipeline/options.py sdf_surface_level)")
    ap.add_argument("--crossings", action="store_true",
                    help="also find, in float64, the first zero crossing of the stored values' trilinear "
                         "interpolation along each grid-hit pixel's ray: how far the shader's hit lies from "
                         "it, and it from the converged surface")
    args = ap.parse_args()
    bpy, ft, scene, user = measure.start("ft-sdf-probe-")
    measure.init_gpu(bpy, scene)
    import numpy as np
    for levels in args.levels:
        s = measure.sdf_view(bpy, scene, "mandelbulb/default", "Final", args.resolution, levels, band=args.band)
        s.mandelbulb_iterations = args.iterations
        s.sdf_filepath = os.path.join(user, "probe.vdb")
        bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
        voxel = ft.sdf.vdb_io.read(s.sdf_filepath)[0].region.voxel
        view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(),
                                                       *args.resolution)
        ref = measure.converged_info(bpy, ft, scene)
        for vpf, level in ((a, b) for a in args.vpf for b in args.surface_level):
            s.acceleration = 'SDF'
            s.sdf_surface = True
            s.sdf_de_finish = False  # the grid's own surface (the finish, on by default, ends every ray with the DE)
            s.sdf_voxels_per_footprint = vpf
            with ft.pipeline.options.using(sdf_surface_level=level):
                bpy.ops.render.render()
            info = ft.engine.final.last_frame[2]["info"].copy()
            if ft.engine.final.last_frame[1].sdf != "on":
                print("SDF not used: %s" % ft.engine.final.last_frame[1].sdf)
            hit_r, hit = ref[..., 2] > 0, info[..., 2] > 0
            grid = hit & hit_r & (info[..., 0] == 0)
            signed = (info[..., 1] - ref[..., 1])[grid] / voxel
            err = np.abs(signed) * voxel
            fp = view.footprint() * ref[..., 1][grid]
            q = np.quantile(err / voxel, [0.5, 0.9, 0.99]) if grid.any() else [0, 0, 0]
            print("surface at %g voxels, level %d voxel %.5f vpf %g: grid hits %.1f %% of hits, within a footprint %.1f %%, "
                  "error in voxels p50 %.3f p90 %.3f p99 %.3f, in front by > 1 voxel %.1f %%, behind by > 1 %.1f %%, "
                  "flips %.3f %%" % (
                      level, levels, voxel, vpf, 100 * grid.sum() / max(hit_r.sum(), 1),
                      100 * (err <= fp).mean() if grid.any() else 0, q[0], q[1], q[2], 100 * (signed < -1).mean(), 100 * (signed > 1).mean(),
                      100 * (hit != hit_r).mean()), flush=True)
            if args.crossings:
                crossing_report(ft, s, voxel, view, info, ref, grid, level)


def crossing_report(ft, s, voxel, view, info, ref, grid, level):
    """Split the grid's error: shader hit against the field's own first
    crossing (float64), and that crossing against the converged surface."""
    import numpy as np
    result = ft.sdf.vdb_io.read(s.sdf_filepath)[0]
    r = result.region
    dx, dy, dz = r.dims
    dense = np.full((dz + 2, dy + 2, dx + 2), np.nan)
    values = result.de_values if result.de_values is not None else result.bricks
    for (bx, by, bz), v in values.items():
        dense[1 + bz * 8:1 + (bz + 1) * 8, 1 + by * 8:1 + (by + 1) * 8, 1 + bx * 8:1 + (bx + 1) * 8] = v

    def at(v):
        v = np.clip(v, 0, np.array([dx, dy, dz]) + 1)  # the NaN padding beyond the region
        return dense[v[:, 2], v[:, 1], v[:, 0]]

    def sample(p):
        return measure.trilinear((p - r.lo) / r.voxel + 0.5, at) - level * voxel  # +1 - 0.5: padded centres

    ys, xs = np.nonzero(grid)
    eye, d = measure.pixel_rays(view, xs, ys)
    o = np.broadcast_to(eye, d.shape)
    t_shader, t_ref = info[ys, xs, 1], ref[ys, xs, 1]
    t_cross = np.full(len(xs), np.nan)
    for t in np.arange(voxel / 8, 6.0, voxel / 8):
        v = sample(o + d * t)
        new = np.isnan(t_cross) & (v < 0) & np.isfinite(v)
        t_cross[new] = t
    ok = np.isfinite(t_cross)
    a = (t_shader - t_cross)[ok] / voxel
    b = (t_cross - t_ref)[ok] / voxel
    print("  crossing found on %.1f %% of grid hits; shader - crossing p10/p50/p90 %.2f %.2f %.2f voxels; "
          "crossing - converged p10/p50/p90 %.2f %.2f %.2f voxels" % (
              100 * ok.mean(), *np.quantile(a, [0.1, 0.5, 0.9]), *np.quantile(b, [0.1, 0.5, 0.9])), flush=True)


if __name__ == "__main__":
    main()
