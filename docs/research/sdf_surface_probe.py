"""Probe (issue 19): how far the grid's surface lies from the converged
surface, in voxels and in pixel footprints, for the Mandelbulb's seed view.

    .venv/bin/python docs/research/sdf_surface_probe.py --levels 8 --resolution 320 180 --vpf 1 2 4

Bakes the view at each level, traces the converged Reference (no grid),
then Final with the grid as the surface at each Voxels per Footprint, and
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
    args = ap.parse_args()
    bpy, ft, scene, user = measure.start("ft-sdf-probe-")
    measure.init_gpu(bpy, scene)
    import numpy as np
    for levels in args.levels:
        s = measure.sdf_view(bpy, scene, "mandelbulb/default", "Final", args.resolution, levels)
        s.mandelbulb_iterations = args.iterations
        s.sdf_filepath = os.path.join(user, "probe.vdb")
        bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
        voxel = ft.sdf.vdb_io.read(s.sdf_filepath)[0].region.voxel
        view = ft.engine.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(),
                                                       *args.resolution)
        ref = measure.converged_info(bpy, ft, scene)
        for vpf in args.vpf:
            s.acceleration = 'SDF'
            s.sdf_surface = True
            s.sdf_voxels_per_footprint = vpf
            bpy.ops.render.render()
            info = ft.engine.final.last_frame[2]["info"].copy()
            hit_r, hit = ref[..., 2] > 0, info[..., 2] > 0
            grid = hit & hit_r & (info[..., 0] == 0)
            signed = (info[..., 1] - ref[..., 1])[grid] / voxel
            err = np.abs(signed) * voxel
            fp = view.footprint() * ref[..., 1][grid]
            q = np.quantile(err / voxel, [0.5, 0.9, 0.99]) if grid.any() else [0, 0, 0]
            print("level %d voxel %.5f vpf %g: grid hits %.1f %% of hits, within a footprint %.1f %%, "
                  "error in voxels p50 %.3f p90 %.3f p99 %.3f, in front by > 1 voxel %.1f %%, behind by > 1 %.1f %%, "
                  "flips %.3f %%" % (
                      levels, voxel, vpf, 100 * grid.sum() / max(hit_r.sum(), 1),
                      100 * (err <= fp).mean() if grid.any() else 0, q[0], q[1], q[2], 100 * (signed < -1).mean(), 100 * (signed > 1).mean(),
                      100 * (hit != hit_r).mean()), flush=True)


if __name__ == "__main__":
    main()
