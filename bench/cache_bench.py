"""Temporal-cache benchmark: NONE vs SEED vs REPROJECT, side by side.

    .venv/bin/python bench/cache_bench.py                          # 1280x720, everything
    .venv/bin/python bench/cache_bench.py --resolution 320 180 --anim-frames 200 --static-frames 5

Every row is one animation job of the real engine with the performance log
on and "Compare with Reference": each frame is traced with the cache and,
in the same render call, without acceleration (NONE), so the pair is always
measured side by side and the artefact rate is per frame against NONE.
Scenarios: every seed view held still (after warm-up), the seed's Hall of
Pillars flythrough (its first frames at the seed's speed and at 10x), and
its artefact slide. Method SDF is the baked SDF instead of a cache: before
each animation it bakes the Camera View over the job's frame range
(--sdf-levels, --sdf-band, --sdf-limit; --sdf-vpf > 0 takes the grid as the
surface, --sdf-visible bakes the Visible Surface Only, --sdf-finer Finer Near
the Camera's levels) and every frame is
traced with it and, in the same render call, without (NONE). With --converged N, every Nth frame of each animation
(and its last) is also rendered with the converged Reference preset and
no cache, and both the cached frame and NONE's are measured against it:
hit/miss flips and the share of hits within a footprint (the accuracy
issue's measures), so what the cache adds to the preset's own error shows.
Prints a table and writes CSV."""

import argparse
import csv
import glob
import os
import sys
import statistics

import measure

FIELDS = ("scenario", "method", "frames", "de_per_px", "warp_de", "none_de_per_px", "de_ratio", "ms_median", "ms_min",
          "ms_max", "none_ms_median", "gain_percent", "artefact_rate_mean", "artefact_rate_max", "warm_share",
          "converged_frames", "none_flips", "none_within", "cache_flips", "cache_within", "bake_s", "active_bricks",
          "sdf_levels", "sdf_finer", "grid_levels", "sdf_band", "sdf_bands", "sdf_vpf", "sdf_visible", "width", "height", "renderer")


def run_job(bpy, scene, method, out_dir, batch=1):
    s = scene.fractal_tracer
    # NONE: no cache, only what else is set (the secant finish) against the plain reference.
    s.acceleration = {'NONE': 'NONE', 'SDF': 'SDF'}.get(method, 'TEMPORAL_CACHE')
    if s.acceleration == 'TEMPORAL_CACHE':
        s.cache_mode = method
    s.log_performance = True
    s.log_reference = True
    s.log_warmup = 0
    s.log_repeats = 1
    # A cache sees each frame once (the core batches only a still camera's warm
    # frames); the SDF's frames are the same trace each time: --batch of them a fence.
    s.log_batch = batch if method == 'SDF' else 1
    for old in glob.glob(os.path.join(out_dir, "*")):
        os.remove(old)
    scene.render.filepath = os.path.join(out_dir, "f_####")
    sys.modules[measure.session.MODULE].compat.set_image_format(scene.render.image_settings, 'BMP')  # cheapest to write: the frames are not the point
    bpy.ops.render.render(animation=True, write_still=False)
    logs = glob.glob(os.path.join(out_dir, "fractal_tracer_perf_*.csv"))
    return list(csv.DictReader(open(logs[0])))


def summarise(scenario, method, rows, skip, renderer):
    rows = rows[skip:]
    f = lambda k: [float(r[k]) for r in rows]  # noqa: E731
    ms, none_ms = f("ms_median"), f("reference_ms")
    de, none_de = statistics.mean(f("de_per_pixel")), statistics.mean(f("reference_de_per_pixel"))
    art = f("artefact_rate")
    # The method's warp DE, where the performance log has it (engine/perf_log.py).
    warp = statistics.mean(f("warp_de")) if rows[0].get("warp_de") else ""
    return dict(
        scenario=scenario, method=method, frames=len(rows), de_per_px=round(de, 3),
        warp_de=round(warp, 3) if warp != "" else "",
        none_de_per_px=round(none_de, 3), de_ratio=round(none_de / de, 3) if de > 0 else "",
        ms_median=round(statistics.median(ms), 3), ms_min=round(min(ms), 3), ms_max=round(max(ms), 3),
        none_ms_median=round(statistics.median(none_ms), 3),
        gain_percent=round((sum(none_ms) - sum(ms)) / sum(none_ms) * 100.0, 2),
        artefact_rate_mean=round(statistics.mean(art), 6), artefact_rate_max=round(max(art), 6),
        warm_share=round(sum(1 for r in rows if r["cache"].endswith("warm")) / len(rows), 3),
        width=rows[0]["width"], height=rows[0]["height"], renderer=renderer)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "temporal_cache.csv", batch=1)
    ap.add_argument("--static-warmup", type=int, default=5, help="still frames before measuring")
    ap.add_argument("--static-frames", type=int, default=10, help="measured still frames")
    ap.add_argument("--anim-frames", type=int, default=2000, help="frames of each animation")
    ap.add_argument("--methods", nargs="+", default=["SEED", "REPROJECT"], choices=("NONE", "SEED", "REPROJECT", "SDF"),
                    help="NONE: no cache (with --secant: the secant finish alone); SDF: the baked SDF, no cache")
    ap.add_argument("--scenarios", nargs="+", default=["static", "flythrough", "flythrough_10x", "slide"])
    ap.add_argument("--margin", type=float, default=None, help="REPROJECT margin in footprints (default: the setting's)")
    ap.add_argument("--dilation", type=int, default=None, help="REPROJECT dilation in pixels")
    ap.add_argument("--preset", default=None, help="apply a shipped quality preset (presets/quality/NAME.py) "
                    "instead of the seed's termination rules")
    ap.add_argument("--secant", action="store_true",
                    help="trace with the secant finish on (the NONE reference stays plain)")
    ap.add_argument("--secant-reach", type=float, default=None, help="secant reach in footprints")
    ap.add_argument("--float32-guard", action="store_true",
                    help="trace with the float32 guard on (default: the seed's exact rules)")
    ap.add_argument("--sdf-levels", type=int, default=9, help="SDF: octree levels of the Camera View bake")
    ap.add_argument("--sdf-band", type=float, default=3.0, help="SDF: least narrow band in voxels (widened where the DE is steeper: column sdf_bands)")
    ap.add_argument("--sdf-limit", type=float, default=200.0, help="SDF: the Camera View's distance limit")
    ap.add_argument("--sdf-vpf", type=float, default=0.0,
                    help="SDF: Voxels per Footprint of the grid as the surface; 0: the grid hands over to the DE")
    ap.add_argument("--sdf-visible", action="store_true", help="SDF: bake the Visible Surface Only")
    ap.add_argument("--sdf-finer", action="store_true",
                    help="SDF: Finer Near the Camera (--sdf-levels is the finest level's; up to 3 coarser follow)")
    ap.add_argument("--compact-rays", action="store_true",
                    help="Compact Rays on (NONE's frames in rounds; REPROJECT's moving frames take the rounds in place "
                         "of the cold pass)")
    ap.add_argument("--converged", type=int, default=0, metavar="N",
                    help="every Nth frame of the animations (and the last): the cached frame and NONE's against the "
                         "converged Reference render of that frame; 0: off")
    ap.add_argument("--frames-csv", default=os.path.join("bench", "results", "temporal_cache_frames.csv"),
                    help="per-frame rows of the animations (for the report's plots)")
    ap.add_argument("--heatmap", default=os.path.join("bench", "results", "heatmaps.npz"),
                    help="DE-evaluation maps, NONE and cached, of the last still frame of each view")
    args = ap.parse_args(argv)
    measure.check_common(ap, args)

    bpy, ft, scene, user = measure.start("ft-cache-bench-")
    if "SDF" in args.methods:
        measure.init_gpu(bpy, scene)  # the bake's DE on the GPU
    out_dir = os.path.join(user, "frames")
    os.makedirs(out_dir)
    results = []
    per_frame = []
    heatmaps = {}

    def setup(view=None, animation=None, time_scale=1.0, frames=None):
        scene.animation_data_clear()
        if scene.camera is not None:
            scene.camera.animation_data_clear()
        if view:
            bpy.ops.fractal_tracer.gallery_view(view=view)
        else:
            bpy.ops.fractal_tracer.seed_animation(animation=animation, time_scale=time_scale)
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
        scene.fractal_tracer.shading = 'SEED'
        scene.fractal_tracer.float32_guard = args.float32_guard
        if args.preset:
            bpy.ops.script.execute_preset(filepath=os.path.join(measure.session.ROOT, "presets", "quality", args.preset + ".py"),
                                          menu_idname="FRACTAL_TRACER_MT_quality_presets")
        scene.fractal_tracer.secant_finish = args.secant
        scene.fractal_tracer.compact_rays = args.compact_rays
        if args.secant_reach is not None:
            scene.fractal_tracer.secant_reach = args.secant_reach
        if args.margin is not None:
            scene.fractal_tracer.reproject_margin = args.margin
        if args.dilation is not None:
            scene.fractal_tracer.reproject_dilation = args.dilation
        scene.frame_start = 0 if animation else 1
        scene.frame_end = scene.frame_start + frames - 1

    def bake(row_extra):
        """The SDF method's bake over the job's frame range; its cost goes into the row."""
        s = scene.fractal_tracer
        s.sdf_region, s.sdf_visible_only, s.sdf_finer_near_camera = 'CAMERA', args.sdf_visible, args.sdf_finer
        s.sdf_levels, s.sdf_band, s.sdf_distance_limit = args.sdf_levels, args.sdf_band, args.sdf_limit
        s.sdf_surface = args.sdf_vpf > 0
        s.sdf_voxels_per_footprint = max(args.sdf_vpf, 0.25)
        s.sdf_filepath = os.path.join(user, "flight.vdb")
        if bpy.ops.fractal_tracer.bake_sdf(overwrite=True) != {'FINISHED'}:
            raise RuntimeError("SDF bake failed")
        result, meta = ft.sdf.vdb_io.read(s.sdf_filepath)
        row_extra.update(bake_s=round(meta["ft_bake_seconds"], 2),
                         active_bricks=sum(len(r.bricks) for r in result.levels), sdf_levels=args.sdf_levels,
                         sdf_finer=args.sdf_finer, grid_levels=len(result.levels), sdf_band=args.sdf_band,
                         sdf_bands=measure.bands(result),
                         sdf_vpf=args.sdf_vpf,
                         sdf_visible=args.sdf_visible)

    def against_converged(kept):
        """Flips and within-a-footprint of each kept cached frame and of
        NONE's frame, against the Reference render of the same frame."""
        s = scene.fractal_tracer
        errors = {"none": [], "cache": []}
        for frame, cached in sorted(kept.items()):
            scene.frame_set(frame)
            view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(),
                                                           *args.resolution)
            converged = measure.converged_info(bpy, ft, scene)
            acceleration, logging = s.acceleration, s.log_performance
            s.acceleration, s.log_performance = 'NONE', False
            bpy.ops.render.render()
            none = ft.engine.final.last_frame[2]["info"]
            s.acceleration, s.log_performance = acceleration, logging
            errors["none"].append(measure.converged_errors(ft, converged, none, view))
            errors["cache"].append(measure.converged_errors(ft, converged, cached, view))
        mean = lambda name, i: round(statistics.mean(e[i] for e in errors[name]), 6)  # noqa: E731
        return dict(converged_frames=len(kept), none_flips=mean("none", 0), none_within=mean("none", 1),
                    cache_flips=mean("cache", 0), cache_within=mean("cache", 1))

    def report(row):
        results.append(row)
        print("%-44s %-9s DE/px %8.2f (NONE %8.2f, %5.2fx)  ms %9.2f (NONE %9.2f, gain %6.1f%%)  artefacts %.4f%% "
              "(max %.4f%%)" % (row["scenario"], row["method"], row["de_per_px"], row["none_de_per_px"],
                                row["de_ratio"] or 0, row["ms_median"], row["none_ms_median"], row["gain_percent"],
                                100 * row["artefact_rate_mean"], 100 * row["artefact_rate_max"]), flush=True)
        if row.get("converged_frames"):
            print("%-44s %-9s against the converged Reference (%d frames): flips %.3f%% (NONE %.3f%%), within a "
                  "footprint %.2f%% (NONE %.2f%%)" % (
                      row["scenario"], row["method"], row["converged_frames"], 100 * row["cache_flips"],
                      100 * row["none_flips"], 100 * row["cache_within"], 100 * row["none_within"]), flush=True)

    if "static" in args.scenarios:
        views = measure.gallery_views(ft, args.views)
        for view in views:
            for method in args.methods:
                setup(view=view, frames=args.static_warmup + args.static_frames)
                rows = run_job(bpy, scene, method, out_dir)
                report(summarise("static " + view, method, rows, args.static_warmup, measure.renderer()))
                heatmaps["%s|%s" % (view, method)] = ft.engine.final.last_frame[2]["info"][..., 0].copy()
            scene.fractal_tracer.acceleration = 'NONE'
            scene.fractal_tracer.log_performance = False
            bpy.ops.render.render()
            heatmaps["%s|NONE" % view] = ft.engine.final.last_frame[2]["info"][..., 0].copy()
    anims = {"flythrough": ('FLYTHROUGH', 1.0), "flythrough_10x": ('FLYTHROUGH', 0.1), "slide": ('ARTEFACT_SLIDE', 1.0)}
    for name in args.scenarios:
        if name not in anims:
            continue
        animation, scale = anims[name]
        for method in args.methods:
            setup(animation=animation, time_scale=scale, frames=args.anim_frames)
            extra = {}
            if method == 'SDF':
                bake(extra)
            kept = {}
            sample = set(range(scene.frame_start + args.converged, scene.frame_end + 1, args.converged)
                         if args.converged else ()) | ({scene.frame_end} if args.converged else set())

            def keep(scene_, *_):
                # After each frame of the job: the frame's own passes (engine/final.py last_frame).
                if scene_.frame_current in sample:
                    kept[scene_.frame_current] = ft.engine.final.last_frame[2]["info"].copy()
            bpy.app.handlers.render_post.append(keep)
            try:
                rows = run_job(bpy, scene, method, out_dir, args.batch)
            finally:
                bpy.app.handlers.render_post.remove(keep)
            # Frame 0 is cold by definition and pays the shader compile: not summed.
            row = summarise(name, method, rows, 1, measure.renderer())
            if kept:
                row.update(against_converged(kept))
            row.update(extra)
            report(row)
            if extra:
                print("%-44s %-9s bake %.1f s, %d bricks at level %d (%d grid levels)" % (
                    name, method, extra["bake_s"], extra["active_bricks"], extra["sdf_levels"],
                    extra["grid_levels"]), flush=True)
            for r in rows:
                per_frame.append(dict(scenario=name, method=method, frame=r["frame"], ms=r["ms_median"],
                                      none_ms=r["reference_ms"], de_per_px=r["de_per_pixel"],
                                      none_de_per_px=r["reference_de_per_pixel"], artefact_rate=r["artefact_rate"]))

    measure.write_csv(args.csv, results, FIELDS)
    if per_frame:
        measure.write_csv(args.frames_csv, per_frame)
    if heatmaps:
        import numpy as np
        # Quarter resolution, float16: small enough to come back from a GPU machine.
        np.savez_compressed(args.heatmap, **{k: v[::4, ::4].astype(np.float16) for k, v in heatmaps.items()})
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
