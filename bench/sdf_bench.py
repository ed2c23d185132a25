"""Baked-SDF benchmark: SDF vs NONE in the same run, bake cost and memory.

    .venv/bin/python bench/sdf_bench.py                     # 1280x720, levels 8
    .venv/bin/python bench/sdf_bench.py --resolution 320 180 --levels 7 --iterations 4 12
    .venv/bin/python bench/sdf_bench.py --levels 8 9 --handover 0.5 0.866 --presets "MSc Report" Final \
        --pillars-views

For the Mandelbulb (seed default view) at each DE iteration count, and for
the Hall of Pillars seed views (region: what the camera sees up to
--pillars-limit), it bakes at each --levels, then under each --presets
renders NONE and SDF at each --handover (fenced ms,
min/median/max, DE evaluations and grid steps per pixel) and reports bake
seconds, .vdb bytes and GPU bytes against a dense float32 grid of the same
resolution. Each time is measured twice: a fence per frame (none_ms, sdf_ms:
what one frame waits, submission and sync included) and --batch frames per
fence (none_gpu_ms, sdf_gpu_ms: the GPU's work per frame, what the seed's GPU
timer measured). The warp-max columns: the mean over 8x4 pixel tiles of the
tile's largest count, what a GPU warp (32 threads of an 8x8 group) waits
for. artefact_rate: the share of pixels whose hit/miss or ray distance SDF
changes by more than a pixel footprint against NONE. --floor also times
(GPU work) a temporal cache on the still camera, warm, whose rays start
next to the surface they hit before (measure.still_cached): the floor under
any grid that hands over to the DE, which still takes the hit test, the
normal and the shading. ceiling = NONE / floor is the most such a grid can
gain; realised = (NONE - SDF) / (NONE - floor) the share of it SDF gains.
Prints a table and writes CSV."""

import argparse
import os

import measure

FIELDS = ("view", "region", "rules", "de_iterations", "levels", "finer", "grid_levels", "bands", "handover_voxels", "voxels_per_footprint", "de_finish", "rounds",
          "none_ms", "sdf_ms",
          "speedup", "batch", "none_gpu_ms", "sdf_gpu_ms", "gpu_speedup", "none_de_per_px", "sdf_de_per_px", "sdf_grid_steps_per_px", "none_de_warp_max", "sdf_de_warp_max",
          "sdf_steps_warp_max", "sdf_grid_warp", "de_warp_ratio", "floor_gpu_ms", "floor_de_per_px", "ceiling", "realised", "artefact_rate",
          "none_flips", "none_within", "sdf_flips", "sdf_within", "attempts", "none_agree", "bake_s", "bake_backend", "active_bricks", "total_bricks", "vdb_bytes", "gpu_bytes",
          "dense_bytes", "memory_share", "sdf_ms_min", "sdf_ms_max", "none_ms_min", "none_ms_max", "renderer")


# Seconds of frames traced before a measurement (see run_case).
WARM_SECONDS = 1.0
# The two NONE measurements of a case must agree within this fraction, in
# both timings, or the case is measured again, at most ATTEMPTS times.
AGREE = 0.1
ATTEMPTS = 3


def _agree(a, b):
    return all(abs(a[k][1] - b[k][1]) <= AGREE * min(a[k][1], b[k][1]) for k in ("ms", "gpu_ms"))


def _pair(a, b):
    """Two measurements of one case: the mean of their medians, the lower
    min and the higher max (counts are the same)."""
    out = dict(a)
    for key in ("ms", "gpu_ms"):
        out[key] = (min(a[key][0], b[key][0]), 0.5 * (a[key][1] + b[key][1]), max(a[key][2], b[key][2]))
    return out


def _iterations_prop(ft, s):
    """The scene property of the formula's 'iterations' parameter, or None."""
    formula = ft.fractals.registry().of(s)
    return next((formula.prop(p) for p in formula.params if p.name == "iterations"), None)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "sdf.csv", frames=5, batch=16)
    ap.add_argument("--levels", type=int, nargs="+", default=[8])
    ap.add_argument("--band", type=float, default=None,
                    help="least narrow-band half width in voxels (default: the scene's); the bake widens it "
                         "where the DE is steeper (column bands: each level's band baked)")
    ap.add_argument("--handover", type=float, nargs="+", default=None,
                    help="grid-to-DE hand-over distances in voxels to compare (default: the engine's)")
    ap.add_argument("--vpf", type=float, nargs="+", default=None,
                    help="Voxels per Footprint values to compare, 0 for the grid not as the surface (only "
                         "skipping empty space, the DE finds every hit); default: the scene's")
    ap.add_argument("--finish", nargs="+", choices=("off", "on"), default=None,
                    help="Finish with DE off, on or both with the grid as the surface; default: the scene's")
    ap.add_argument("--iterations", type=int, nargs="*", default=[4, 8, 12, 16],
                    help="Mandelbulb DE iterations (none: only the Hall of Pillars views)")
    ap.add_argument("--pillars-views", nargs="*", default=None, help="Hall of Pillars views (default: all)")
    ap.add_argument("--formula-views", nargs="*", default=[], metavar="VIEW[:ITERATIONS]",
                    help="gallery views of other formulas, e.g. mandelbox/overview:30 hybrid/bulb_box (their "
                         "Bounds when bounded, else the Camera View up to --pillars-limit); ITERATIONS sets "
                         "the formula's 'iterations' parameter")
    ap.add_argument("--pillars-limit", type=float, default=200.0, help="camera region distance limit")
    ap.add_argument("--region", choices=("auto", "camera", "visible"), default="auto",
                    help="auto: the Mandelbulb's and bounded formulas' Bounds, else the Camera View; camera: "
                         "the Camera View for every view; visible: the Camera View with Visible Surface Only")
    ap.add_argument("--finer", nargs="+", choices=("off", "on"), default=["off"],
                    help="Finer Near the Camera off, on or both (Camera View regions: --region camera or "
                         "visible): --levels is then the finest level's, up to 3 coarser ones follow")
    ap.add_argument("--rounds", nargs="+", default=None,
                    help="compute round budgets to compare, each 'off' (one pass) or DE steps a round such "
                         "as 16,16,32,64 (Compact Rays, pipeline/rounds.py; default: off, as a new scene); "
                         "NONE and SDF alike")
    ap.add_argument("--presets", nargs="+", default=None,
                    help="quality presets (presets/quality/NAME.py) to measure each case under; default: the "
                         "seed's termination rules, as the seed view sets them")
    ap.add_argument("--plot", default=None,
                    help="PNG of the speed-accuracy front (bench/sdf_pareto.py; matplotlib)")
    ap.add_argument("--floor", action="store_true",
                    help="also time the floor under any hand-over to the DE (a warm still temporal cache)")
    args = ap.parse_args(argv)
    measure.check_common(ap, args)
    if "on" in args.finer and args.region == "auto":
        ap.error("--finer on needs a Camera View region: --region camera or visible")

    bpy, ft, scene, user = measure.start("ft-sdf-bench-")
    measure.init_gpu(bpy, scene)
    rows = []

    def fenced(acc, warmup=2):
        """One fenced measurement: ms (min, median, max), per-pixel and
        slowest-in-warp counts, GPU bytes of the grid, the SDF state."""
        scene.fractal_tracer.acceleration = acc
        lo, med, hi, st, passes = measure.fenced(bpy, ft, scene, warmup, args.frames, user)
        gpu_ms = measure.fenced(bpy, ft, scene, 0, args.frames, user, args.batch)[:3]
        # info: x DE evaluations, w trace steps (DE + grid); Seed shading adds no normals.
        info = passes["info"]
        return dict(ms=(lo, med, hi), gpu_ms=gpu_ms, de=st.mean_evaluations, grid=float((info[..., 3] - info[..., 0]).mean()),
                    warp_de=ft.pipeline.metrics.warp_de(info[..., 0]),
                    warp_steps=ft.pipeline.metrics.warp_de(info[..., 3]),
                    # The grid's march is a loop before the DE's: a warp pays the
                    # slowest lane of each (grid samples are texture reads, not
                    # estimates: counted apart).
                    warp_grid=ft.pipeline.metrics.warp_de(info[..., 3] - info[..., 0]),
                    gpu_bytes=st.grid_bytes, info=info.copy(),
                    sdf=st.sdf)

    # The engine's own hand-over unless asked for others.
    handovers = args.handover or [ft.pipeline.options.current.sdf_handover_voxels]
    # Compact Rays is off by default: one pass.
    schedules = [ft.pipeline.rounds.parse(r) for r in args.rounds] if args.rounds else [()]

    def run_case(view, iterations):
        s = scene.fractal_tracer
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
        s.shading = 'SEED'
        # One grid above level 10 is refused (sdf/scene_region.py): those
        # levels are measured with Finer Near the Camera only.
        for levels, finer in ((lv, f) for lv in args.levels for f in args.finer if lv <= 10 or f == "on"):
            s.sdf_levels = levels
            s.sdf_finer_near_camera = finer == "on"
            s.sdf_filepath = os.path.join(user, "bench.vdb")
            if args.band is not None:
                s.sdf_band = args.band
            if bpy.ops.fractal_tracer.bake_sdf(overwrite=True) != {'FINISHED'}:
                raise RuntimeError("the bake failed (level %d, finer %s): see the message above" % (levels, finer))
            result, meta = ft.sdf.vdb_io.read(s.sdf_filepath)
            for preset in args.presets or [None]:
                if preset:
                    bpy.ops.script.execute_preset(
                        filepath=os.path.join(measure.session.ROOT, "presets", "quality", preset + ".py"),
                        menu_idname="FRACTAL_TRACER_MT_quality_presets")
                    # The presets leave the DE iterations alone; set the row's.
                    if iterations is not None:
                        setattr(s, _iterations_prop(ft, s), iterations)
                for budgets in schedules:
                    s.compact_rays = bool(budgets)
                    # Warm up after the bake (measure.warm_frames), then
                    # measure NONE, SDF, SDF, NONE (drift cancels); each time
                    # is the mean of its two medians. Where the two NONE
                    # disagree by more than AGREE, the clock moved under
                    # the measurement (on an H100 one NONE took 2.2 ms, the
                    # other 0.9): measure all four again, up to ATTEMPTS.
                    scene.fractal_tracer.acceleration = 'NONE'
                    warm = measure.warm_frames(bpy, ft, scene, user, WARM_SECONDS)
                    floor = None
                    if args.floor:
                        floor = measure.still_cached(bpy, ft, scene, args.frames, user, args.batch)
                    variants = ((h, v, f) for h in handovers for v in (args.vpf or [None])
                                for f in (args.finish or [None]))
                    for handover, vpf, finish in variants:
                        if vpf is not None:
                            s.sdf_surface = vpf > 0
                            s.sdf_voxels_per_footprint = max(vpf, 0.25)
                        if finish is not None:
                            if not s.sdf_surface and finish != args.finish[0]:
                                continue  # the finish acts on the grid's hits alone: one row without them
                            s.sdf_de_finish = finish == "on"
                        changes = dict(sdf_handover_voxels=handover)
                        if budgets:
                            changes["round_budgets"] = budgets
                        with ft.pipeline.options.using(**changes):
                            for attempt in range(1, ATTEMPTS + 1):
                                first = fenced('NONE', warm)
                                sdf = _pair(fenced('SDF', warm), fenced('SDF'))
                                last = fenced('NONE')
                                if _agree(first, last):
                                    break
                            none = _pair(first, last)
                            if sdf["sdf"] != "on":
                                raise RuntimeError("SDF not used: %s" % sdf["sdf"])
                            case = dict(view=view, region=region_name(s), rules=preset or "seed view",
                                        de_iterations=iterations,
                                        levels=levels, finer=finer, grid_levels=len(result.levels),
                                        handover_voxels=handover,
                                        voxels_per_footprint=s.sdf_voxels_per_footprint if s.sdf_surface else 0,
                                        de_finish=("on" if s.sdf_de_finish else "off") if s.sdf_surface else "",
                                        rounds=",".join(map(str, budgets)) or "off", attempts=attempt,
                                        none_agree=_agree(first, last))
                            report(case, none, sdf, result, meta, floor)

    def report(case, none, sdf, result, meta, floor):
        dense = ft.sdf.bake.dense_bytes_of(result)
        view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(),
                                                       *args.resolution)
        # Pixels whose hit/miss or distance SDF changes by more than a footprint.
        artefacts = ft.pipeline.metrics.artefact_rate(none["info"], sdf["info"], view.footprint(), view.ortho)
        # Both against the converged Reference render (the accuracy issue's measures).
        converged = measure.converged_info(bpy, ft, scene)
        none_flips, none_within = measure.converged_errors(ft, converged, none["info"], view)
        sdf_flips, sdf_within = measure.converged_errors(ft, converged, sdf["info"], view)
        row = dict(case, artefact_rate=round(artefacts, 6), none_flips=round(none_flips, 6),
                   none_within=round(none_within, 5), sdf_flips=round(sdf_flips, 6), sdf_within=round(sdf_within, 5),
                   none_ms=round(none["ms"][1], 4), sdf_ms=round(sdf["ms"][1], 4),
                   speedup=round(none["ms"][1] / sdf["ms"][1], 3), batch=args.batch,
                   none_gpu_ms=round(none["gpu_ms"][1], 4), sdf_gpu_ms=round(sdf["gpu_ms"][1], 4),
                   gpu_speedup=round(none["gpu_ms"][1] / sdf["gpu_ms"][1], 3),
                   none_de_per_px=round(none["de"], 3), sdf_de_per_px=round(sdf["de"], 3),
                   sdf_grid_steps_per_px=round(sdf["grid"], 3),
                   none_de_warp_max=round(none["warp_de"], 3), sdf_de_warp_max=round(sdf["warp_de"], 3),
                   sdf_steps_warp_max=round(sdf["warp_steps"], 3), sdf_grid_warp=round(sdf["warp_grid"], 3),
                   de_warp_ratio=round(none["warp_de"] / max(sdf["warp_de"], 1e-9), 3),
                   bake_s=round(meta["ft_bake_seconds"], 3), bake_backend=meta["ft_bake_backend"],
                   active_bricks=sum(len(r.bricks) for r in result.levels),
                   bands=measure.bands(result),
                   total_bricks=sum(int(r.coarse.size) for r in result.levels),
                   vdb_bytes=os.path.getsize(scene.fractal_tracer.sdf_filepath), gpu_bytes=sdf["gpu_bytes"],
                   dense_bytes=dense, memory_share=round(sdf["gpu_bytes"] / dense, 4),
                   sdf_ms_min=round(sdf["ms"][0], 4), sdf_ms_max=round(sdf["ms"][2], 4),
                   none_ms_min=round(none["ms"][0], 4), none_ms_max=round(none["ms"][2], 4),
                   renderer=measure.renderer())
        if floor is not None:
            none_ms, sdf_ms = none["gpu_ms"][1], sdf["gpu_ms"][1]
            row.update(floor_gpu_ms=round(floor[1], 4), floor_de_per_px=round(floor[3], 3),
                       ceiling=round(none_ms / floor[1], 3),
                       realised=round((none_ms - sdf_ms) / (none_ms - floor[1]), 3) if none_ms > floor[1] else "")
            print("  floor (warm still cache) %.3f ms GPU work, %.2f DE/px: ceiling x%.2f, SDF realises %s of it"
                  % (floor[1], floor[3], row["ceiling"], row["realised"]), flush=True)
        rows.append(row)
        print("%-30s %-7s %-9s it %2s  L%d%s h%.2f vpf %g finish %-3s rounds %-14s  NONE %9.2f ms (%6.1f DE/px, "
              "warp %6.1f)  SDF %9.2f ms (%6.1f DE/px + %5.1f grid steps; warp: grid steps %6.1f, DE %6.1f, x%.2f NONE's)  x%.2f  GPU work %.3f / %.3f ms x%.2f  "
              "artefacts %.3f%%  vs converged: NONE %.3f%% flips %.1f%% within, SDF %.3f%% flips %.1f%% within  "
              "bake %.1fs %s %d bricks  vdb %.1f MB  gpu %.1f MB = %.1f%% of dense" % (
                  row["view"], row["region"], row["rules"], row["de_iterations"], row["levels"],
                  " (%d levels)" % row["grid_levels"] if row["grid_levels"] > 1 else "", row["handover_voxels"],
                  row["voxels_per_footprint"], row["de_finish"],
                  row["rounds"], row["none_ms"], row["none_de_per_px"], row["none_de_warp_max"], row["sdf_ms"],
                  row["sdf_de_per_px"], row["sdf_grid_steps_per_px"], row["sdf_grid_warp"], row["sdf_de_warp_max"],
                  row["de_warp_ratio"], row["speedup"], row["none_gpu_ms"],
                  row["sdf_gpu_ms"], row["gpu_speedup"], 100 * row["artefact_rate"], 100 * row["none_flips"],
                  100 * row["none_within"], 100 * row["sdf_flips"], 100 * row["sdf_within"], row["bake_s"],
                  row["bake_backend"], row["active_bricks"], row["vdb_bytes"] / 1e6, row["gpu_bytes"] / 1e6, 100 * row["memory_share"]),
              flush=True)

    def region_name(s):
        return "visible" if s.sdf_region == 'CAMERA' and s.sdf_visible_only else s.sdf_region.lower()

    def set_region(s, bounded):
        """The Region for a view: Bounds where bounded, unless --region asks
        for the Camera View (over the current frame alone)."""
        s.sdf_region = 'BOUNDS' if bounded and args.region == "auto" else 'CAMERA'
        s.sdf_visible_only = args.region == "visible"
        s.sdf_distance_limit = args.pillars_limit
        scene.frame_start = scene.frame_end = scene.frame_current

    for it in args.iterations:
        bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
        scene.fractal_tracer.mandelbulb_iterations = it
        set_region(scene.fractal_tracer, True)
        run_case("mandelbulb/default", it)
    views = args.pillars_views if args.pillars_views is not None else args.views
    if views is None:
        views = [v[0] for v in ft.ui.gallery.views() if v[0].startswith("hall_of_pillars")]
    for view in views:
        bpy.ops.fractal_tracer.gallery_view(view=view)
        s = scene.fractal_tracer
        set_region(s, False)
        run_case(view, s.pillars_iterations)

    for item in args.formula_views:
        view, _, count = item.partition(":")
        bpy.ops.fractal_tracer.gallery_view(view=view)
        s = scene.fractal_tracer
        prop = _iterations_prop(ft, s)
        if count:
            if prop is None:
                ap.error("%s has no 'iterations' parameter" % view)
            setattr(s, prop, int(count))
        formula = ft.fractals.registry().of(s)
        set_region(s, formula.bound(formula.values(s)) is not None)
        run_case(view, getattr(s, prop) if prop else None)

    measure.write_csv(args.csv, rows, FIELDS)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))
    if args.plot:
        import sdf_pareto
        sdf_pareto.plot(rows, args.plot, "%dx%d, %s" % (args.resolution[0], args.resolution[1], measure.renderer()))


if __name__ == "__main__":
    main()
