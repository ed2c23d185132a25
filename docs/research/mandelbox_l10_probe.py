"""Probe: why the baked grid as the surface ended fewer rays at level 10 than
at level 9 on the Mandelbox at 30 iterations (Visible Surface Only, band 8,
Voxels per Footprint 1; docs/engineering.md, "An expensive formula").

It classifies every pixel by why ft_sdf_march (shaders/trace_lib.glsl)
handed its ray to the DE, which needs a shader probe: the march writes the
reason into the geom pass (x: reason, y: t there, z: footprint / voxel
there) in place of the normal, which the seed's unlit shading never uses.
The probe edit is PATCH below; apply it in a copy of the repository, never
in a working tree others render from:

    git clone -q /work/main /tmp/mbx && ln -s /work/main/.venv /tmp/mbx/.venv
    .venv/bin/python docs/research/mandelbox_l10_probe.py --print-patch | git -C /tmp/mbx apply
    cd /tmp/mbx && .venv/bin/python docs/research/mandelbox_l10_probe.py --levels 9 10   (about 2 min on llvmpipe)

Reasons: 1 grid hit; 2 out of Max Steps in the grid loop; 3 past the view
distance (the grid's miss); 4 outside the grid's box (g < 0); 5 in a brick
not stored whose bound is 0 ("surface may be here"); 6 a stored brick, the
footprint finer than Voxels per Footprint voxels; 7 stored, out of the box;
8 stored, footprint coarse enough (the distance break outside the surface
branch: never seen). Prints each bake's fill (near-surface bricks no
visibility ray reached: "unseen", bound 0; the lipschitz and reach), then
per level each reason's share of pixels, its DE evaluations, grid steps and
footprint / voxel, and the level-a x level-b transition table; saves the
per-pixel arrays (--save). --vis-hit scales where Visible Surface Only's
rays end (sdf/visibility.py march_steps' hit footprints).

Measured (before the fix in sdf/visibility.py and sdf/scene_region.py):
level 9 31.1 % of pixels end on the grid, 33.6 % hand over in an unstored
brick; level 10 22.2 % and 43.5 %; 8.9 % of the pixels go from a grid hit at
level 9 to an unstored brick at level 10, a median 7 level-10 voxels in
front of the surface, at 41 DE evaluations each. The cause: Visible Surface
Only's rays ended at a whole footprint's DE, bricks in front of where the
render's rays (a quarter footprint, then Refine Steps) end, and the bricks
between were never reached (unseen, bound 0). With those rays ended at a
quarter footprint and reaching 2 bricks past their end, and the box's margin
kept at level 9's length: level 9 36.3 % grid hits, level 10 34.7 %; the
level-10 hits handed over in an unstored brick 14.0 % -> 1.6 % of pixels.
What sdf/visibility.py keeps instead of the fixed 2 bricks is the render's
own rule (Final's quarter footprint, then Refine Steps to Refine Epsilon),
which the bench measures the same: docs/engineering.md, "An expensive
formula"."""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
import measure  # noqa: E402

PATCH = r'''diff --git a/shaders/trace_lib.glsl b/shaders/trace_lib.glsl
index 190e753..06f6aaf 100644
--- a/shaders/trace_lib.glsl
+++ b/shaders/trace_lib.glsl
@@ -2,6 +2,10 @@
 #define FT_TRACE_LIB
 #include "common_lib.glsl"
 #include "camera_lib.glsl"
+/* PROBE: why the grid march ended. */
+float ft_probe_reason = 0.0;
+float ft_probe_t = -1.0;
+float ft_probe_fp = 0.0;
 /* The sphere tracer, shared by the compute and the fragment entry points.
  * Before this file the variant includes exactly one fractal, which provides
  *   float fractal_de(vec3 p);  vec3 fractal_albedo(vec3 p);
@@ -285,6 +289,7 @@ float ft_sdf_settle(FtRay ray, FtSdfRay r, float t, float v, vec3 gradient, floa
 float ft_sdf_march(FtRay ray, float t, inout float grid_steps, inout float grid_hit)
 {
   FtSdfBrick last = ft_sdf_no_brick();
+  ft_probe_reason = 0.0;
   ft_sdf_k = -1;
   ft_sdf_level_at(t);
   FtSdfRay r = ft_sdf_ray(ray);
@@ -340,11 +345,24 @@ float ft_sdf_march(FtRay ray, float t, inout float grid_steps, inout float grid_
     }
 #endif
     if (g <= P.sdf_info.y * ft_sdf_o.w) {
+      {
+        vec3 qq = r.o + r.d * t;
+        if (g < 0.0) ft_probe_reason = 4.0;
+        else if (last.origin.x < 0) ft_probe_reason = 5.0;
+        else if (!ft_sdf_in_box(qq)) ft_probe_reason = 7.0;
+        else if (ft_footprint(t) < P.sdf_surface.x * ft_sdf_o.w) ft_probe_reason = 6.0;
+        else ft_probe_reason = 8.0;
+      }
       break;
     }
     t += g;
     grid_steps += 1.0;
   }
+  if (ft_probe_reason == 0.0) {
+    ft_probe_reason = (grid_hit > 0.5) ? 1.0 : ((t >= ray.t_max) ? 3.0 : 2.0);
+  }
+  ft_probe_t = t;
+  ft_probe_fp = ft_footprint(t) / ft_sdf_o.w;
 #ifdef FT_SDF_SURFACE
   /* Settled after the loop, not in it: a SIMD renderer (llvmpipe) runs
    * every branch of a loop's body for all its lanes. */
@@ -759,7 +777,7 @@ void ft_march_end(FtRay ray, FtMarch m, int steps_before, out vec4 colour, out v
     colour = vec4(P.imode.x == 2 ? ft_heat(evaluations) : ft_background(ray.dir), 1.0);
     normal = vec3(0.0);
   }
-  geom = vec4(normal, depth);
+  geom = vec4(ft_probe_reason, ft_probe_t, ft_probe_fp, depth);
   info = vec4(evaluations, t, status, steps + m.grid_steps);
 }
 
'''

NAMES = {0: "none", 1: "grid hit", 2: "max steps", 3: "miss", 4: "out of box", 5: "brick not stored",
         6: "footprint < voxel", 7: "stored, out of box", 8: "stored, coarse"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, nargs="+", default=[9, 10])
    ap.add_argument("--resolution", type=int, nargs=2, default=[320, 180])
    ap.add_argument("--view", default="mandelbox/overview")
    ap.add_argument("--iterations", type=int, default=30)
    ap.add_argument("--band", type=float, default=8.0)
    ap.add_argument("--vpf", type=float, default=1.0)
    ap.add_argument("--finish", choices=("off", "on"), default="off")
    ap.add_argument("--vis-hit", type=float, default=1.0,
                    help="Visible Surface Only's rays end where the DE is under this many pixel footprints "
                         "(sdf/visibility.py march_steps: 1)")
    ap.add_argument("--save", default="/tmp/mbx_probe.npz", help="per-pixel arrays of every level")
    ap.add_argument("--print-patch", action="store_true", help="print the shader probe (a git diff) and exit")
    args = ap.parse_args()
    if args.print_patch:
        sys.stdout.write(PATCH)
        return
    bpy, ft, scene, user = measure.start("ft-mbx-probe-")
    measure.init_gpu(bpy, scene)
    import numpy as np
    saved = {}
    import importlib
    bake = importlib.import_module(ft.__name__ + ".sdf.bake")
    finish = bake._finish_bake
    seen_log = {}

    def finish_logged(region, band, bricks, de_values, slopes, lipschitz, reach, unseen, coarse_pass, backend):
        # What the fill left: near-surface bricks no visibility ray reached
        # (unseen: "surface may be here", the DE's), and whether the gap
        # bound (empty bricks crossed whole) applied.
        seen_log.update(unseen=int(unseen.sum()), seen=int(coarse_pass.seen.sum()), n=len(coarse_pass.seen),
                        lipschitz=lipschitz, reach=reach, band=band,
                        gap_rule=bool(lipschitz * bake.HALF_DIAGONAL < band and lipschitz <= reach),
                        inside=int(coarse_pass.inside.sum()))
        return finish(region, band, bricks, de_values, slopes, lipschitz, reach, unseen, coarse_pass, backend)

    bake._finish_bake = finish_logged
    vis = importlib.import_module(ft.__name__ + ".sdf.visibility")
    march_steps = vis.march_steps

    def march_finer(eyes, dirs, evaluate, limit, pixel_angle, bound=None, record=None, max_steps=vis.MAX_STEPS):
        return (yield from march_steps(eyes, dirs, evaluate, limit, pixel_angle * args.vis_hit, bound, record,
                                       max_steps))

    vis.march_steps = march_finer
    for level in args.levels:
        bpy.ops.fractal_tracer.gallery_view(view=args.view)
        s = scene.fractal_tracer
        bpy.ops.script.execute_preset(filepath=measure.preset_path("Final"),
                                      menu_idname="FRACTAL_TRACER_MT_quality_presets")
        formula = ft.fractals.registry().of(s)
        setattr(s, next(formula.prop(p) for p in formula.params if p.name == "iterations"), args.iterations)
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
        s.shading = 'SEED'
        s.sdf_region = 'CAMERA'
        s.sdf_visible_only = True
        s.sdf_distance_limit = 200.0
        scene.frame_start = scene.frame_end = scene.frame_current
        s.sdf_levels = level
        s.sdf_band = args.band
        s.sdf_filepath = os.path.join(user, "probe.vdb")
        bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
        result, meta = ft.sdf.vdb_io.read(s.sdf_filepath)
        lv = result.levels[0]
        zero = int((lv.coarse <= 0).sum())
        print("bake: %s; bricks with bound 0 (stored or 'ask the DE'): %d, of them not stored: %d"
              % (seen_log, zero, zero - len(lv.bricks)))
        voxel = lv.region.voxel
        s.acceleration = 'NONE'
        bpy.ops.render.render()
        none = ft.engine.final.last_frame[2]["info"].copy()
        s.acceleration = 'SDF'
        s.sdf_surface = True
        s.sdf_voxels_per_footprint = args.vpf
        s.sdf_de_finish = args.finish == "on"
        bpy.ops.render.render()
        st = ft.engine.final.last_frame[1]
        info = ft.engine.final.last_frame[2]["info"].copy()
        geom = ft.engine.final.last_frame[2]["geom"].copy()
        reason = geom[..., 0].round().astype(int)
        de, grid = info[..., 0], info[..., 3] - info[..., 0]
        print("\nlevel %d: voxel %.5g, %d bricks, box %s, band %g, sdf %s: %.2f DE/px + %.2f grid steps "
              "(NONE %.2f DE/px)" % (level, voxel, len(lv.bricks), tuple(lv.coarse.shape), lv.band, st.sdf,
                                     de.mean(), grid.mean(), none[..., 0].mean()))
        n = reason.size
        for k in sorted(set(reason.ravel().tolist())):
            m = reason == k
            print("  %-20s %6.2f %% of px  DE/px there %7.2f (NONE %7.2f)  contributes %6.2f  grid steps "
                  "med %5.1f p90 %5.1f  fp/voxel med %.2f  t med %.4g" % (
                      NAMES.get(k, k), 100 * m.sum() / n, de[m].mean(), none[..., 0][m].mean(),
                      de[m].sum() / n, np.median(grid[m]), np.quantile(grid[m], 0.9),
                      np.median(geom[..., 2][m]), np.median(geom[..., 1][m])))
        saved["reason%d" % level] = reason
        saved["de%d" % level] = de
        saved["grid%d" % level] = grid
        saved["t%d" % level] = geom[..., 1]
        saved["fp%d" % level] = geom[..., 2]
        saved["depth%d" % level] = info[..., 1]
        saved["none_de"] = none[..., 0]
        saved["none_t"] = none[..., 1]
        saved["none_status"] = none[..., 2]
        saved["voxel%d" % level] = voxel
    np.savez(args.save, **saved)
    if len(args.levels) == 2:
        a, b = args.levels
        ra, rb = saved["reason%d" % a], saved["reason%d" % b]
        print("\nrows: level %d's reason, columns: level %d's (share of pixels %%; mean DE/px at %d -> %d)" % (a, b, a, b))
        ks = sorted(set(ra.ravel().tolist()) | set(rb.ravel().tolist()))
        print("  %-20s" % "" + "".join("%22s" % NAMES.get(k, k) for k in ks))
        for i in ks:
            cells = []
            for j in ks:
                m = (ra == i) & (rb == j)
                cells.append("%6.2f%% %5.1f>%5.1f" % (100 * m.mean(), saved["de%d" % a][m].mean() if m.any() else 0,
                                                      saved["de%d" % b][m].mean() if m.any() else 0))
            print("  %-20s" % NAMES.get(i, i) + "".join("%22s" % c for c in cells))
    print("saved", args.save)


if __name__ == "__main__":
    main()
