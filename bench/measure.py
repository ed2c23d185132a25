"""What every bench script shares: starting Blender with the extension
installed from a fresh zip, fenced timing, writing CSV.

Fenced timing is one final render in which the engine's drawing core traces
warm-up + measured times (the performance log's repeats), so no per-render
set-up (new engine instance, new GPU images, shader binding) is timed; then
min/median/max."""

import csv
import glob
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tools import session  # noqa: E402


def add_common(ap, csv, frames=None, batch=None):
    """The options every benchmark shares: --resolution, --views (gallery
    keys; default: every 3D view), --frames and --batch where it measures
    frames, and --csv under bench/results/."""
    ap.add_argument("--resolution", type=int, nargs=2, default=(1280, 720), metavar=("W", "H"))
    ap.add_argument("--views", nargs="*", default=None,
                    help="gallery views (formula/view, as the Gallery menu; default: every 3D view)")
    if frames is not None:
        ap.add_argument("--frames", type=int, default=frames, help="measured frames per row")
    if batch is not None:
        ap.add_argument("--batch", type=int, default=batch,
                        help="frames per fence: above 1, the GPU's work per frame without each frame's sync")
    ap.add_argument("--csv", default=os.path.join("bench", "results", csv))


def check_common(ap, args):
    """Refuse bad shared options before Blender starts."""
    if min(args.resolution) <= 0:
        ap.error("--resolution must be positive, got %d %d" % tuple(args.resolution))
    for name in ("frames", "batch"):
        if getattr(args, name, 1) < 1:
            ap.error("--%s must be at least 1" % name)


def gallery_views(ft, keys=None):
    """The views a benchmark runs: the given gallery keys, or every 3D view."""
    if keys:
        return keys
    return [v[0] for v in ft.ui.gallery.views() if ft.fractals.registry()[v[1]].is_3d]


# Quality candidates the speed-accuracy benches share: the shipped presets
# (presets/quality/NAME.py, applied through Blender's preset operator, as in
# the menu) and the sweep the presets are chosen from: the pixel-footprint
# epsilon against Refine Steps, the finish that keeps depth close where the
# DE underestimates ("seed": the gallery view's own MSc rules).
SWEEP = {"seed": {}, "abs1e-4_guard": dict(epsilon_mode='ABSOLUTE', hit_epsilon=1e-4, float32_guard=True)}
for _px in (0.25, 0.5, 1.0, 2.0):
    for _refine in (0, 8, 32, 64):
        SWEEP["pixel%g_refine%d" % (_px, _refine)] = dict(
            epsilon_mode='PIXEL', epsilon_pixels=_px, max_steps=400, float32_guard=True, secant_finish=False,
            refine_steps=_refine, refine_pixels=0.02, relaxation=1.0)
# Final's rules before the Mandelbulb's Final took its reference rules
# (fractals/mandelbulb.py REFERENCE_PRESETS): what the yardsticks' Final is.
SWEEP["final_rules"] = dict(epsilon_mode='PIXEL', epsilon_pixels=0.25, max_steps=999, float32_guard=True,
                            secant_finish=False, refine_steps=256, refine_pixels=0.002, relaxation=1.0)
PRESETS = ("Draft", "Preview", "Final", "MSc Report")


def preset_path(name):
    return os.path.join(session.ROOT, "presets", "quality", name + ".py")


def check_candidates(ap, names):
    for n in names:
        if n not in SWEEP and not os.path.exists(preset_path(n)):
            ap.error("--candidates: %r is neither a sweep point (%s) nor a preset in presets/quality"
                     % (n, ", ".join(SWEEP)))


def apply_candidate(bpy, scene, name):
    """Set the scene's quality settings to a sweep point or a shipped preset."""
    if name in SWEEP:
        for k, v in SWEEP[name].items():
            setattr(scene.fractal_tracer, k, v)
    else:
        bpy.ops.script.execute_preset(filepath=preset_path(name), menu_idname="FRACTAL_TRACER_MT_quality_presets")


def converged_info(bpy, ft, scene):
    """The info pass of the scene's current frame traced with the converged
    Reference preset and no acceleration, the scene's settings left as
    they were: what the benches' error measures are taken against."""
    s = scene.fractal_tracer
    saved = {k: getattr(s, k) for k in ft.pipeline.temporal_cache.TRACE_SETTINGS + ("acceleration", "log_performance")}
    try:
        s.log_performance = False
        apply_candidate(bpy, scene, "Reference")
        s.acceleration = 'NONE'
        bpy.ops.render.render()
        return ft.engine.final.last_frame[2]["info"].copy()
    finally:
        for k, v in saved.items():
            setattr(s, k, v)


def converged_errors(ft, converged, info, view):
    """(hit/miss flips, share of both-hit pixels within a footprint) of a
    frame's info pass against converged_info's."""
    flips, _off = ft.pipeline.metrics.error_rates(converged, info, view.footprint(), view.ortho)
    within, _p99 = ft.pipeline.metrics.depth_agreement(converged, info, view.footprint(), view.ortho)
    return flips, within


def start(prefix):
    """(bpy, extension package, scene, scratch folder), engine selected."""
    user = tempfile.mkdtemp(prefix=prefix)
    bpy, ft = session.start(user, session.build_zip(os.path.join(user, "dist")))
    # The benchmarks read each final frame's stats and passes (engine/final.py last_frame).
    ft.pipeline.options.current = ft.pipeline.options.TraceOptions(keep_last_frame=True)
    import gpu_info  # noqa: F401  (records the renderer's name at the first render)
    scene = bpy.context.scene
    scene.render.engine = 'FRACTAL_TRACER'
    # One sample a frame: the benches measure the trace (the samples bench
    # sets its own counts).
    scene.fractal_tracer.render_samples = 1
    return bpy, ft, scene, user


def init_gpu(bpy, scene):
    """Render one tiny frame of the Mandelbulb's seed view (the scene is left
    on that view): in background mode Blender's gpu module works outside
    render() only after that, and bakes then run on the GPU (as in Blender
    with a UI) instead of numpy."""
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    size = scene.render.resolution_x, scene.render.resolution_y
    scene.render.resolution_x, scene.render.resolution_y = 16, 16
    bpy.ops.render.render()
    scene.render.resolution_x, scene.render.resolution_y = size


def warm_frames(bpy, ft, scene, folder, seconds=1.0, settle=0.03, limit=10.0):
    """Warm the GPU up on the scene's current case and return a frame count
    that takes about `seconds` to trace, for fenced()'s warm-up.

    A GPU left idle, as through a bake's seconds of numpy, runs its next
    frames at a low clock (on an H100 the first measurement after a bake
    took 2-5x its settled time, docs/results/gpu_h100_sdf_refined_repeats.csv),
    and one second of frames did not always bring it back (a level-9 bake of
    70 s: 0.96 ms a frame against 0.47 ms settled). So rounds of `seconds`
    of frames run until two medians agree within `settle`, or `limit`
    seconds have gone."""
    _lo, med, _hi, _st, _passes = fenced(bpy, ft, scene, 0, 1, folder)
    frames = min(1000, max(2, int(seconds * 1000.0 / max(med, 0.05))))
    spent, last = 0.0, None
    while spent < limit:
        _lo, med, _hi, _st, _passes = fenced(bpy, ft, scene, 0, frames, folder)
        spent += frames * med / 1000.0
        if last is not None and abs(med - last) <= settle * last:
            break
        last = med
    return frames


def renderer():
    import gpu_info
    return gpu_info.renderer


def pyplot():
    """matplotlib's pyplot drawing to files (Agg), or None with a message:
    the plots are optional (bench/requirements.txt; the GPU machine's bundle
    has none), the CSVs are the results."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing (pip install -r bench/requirements.txt): no plot")
        return None
    return plt


def panels(plt, n, cols, width, height):
    """A figure of n panels, cols a row (at most), each width x height
    inches; the unused ones switched off. Returns the figure and the n axes."""
    cols = max(1, min(n, cols))
    nrows = (n + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(width * cols, height * nrows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    return fig, list(axes.ravel()[:n])


def write_csv(path, rows, fields=None):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fields or rows[0]))
        w.writeheader()
        w.writerows(rows)


def fenced(bpy, ft, scene, warmup, frames, folder, batch=1):
    """(ms_min, ms_median, ms_max, FrameStats, passes) of the scene's view;
    batch > 1: each time is one trace's share of `batch` traces submitted
    before one fence (the GPU's work, without per-frame sync)."""
    s = scene.fractal_tracer
    s.log_performance, s.log_warmup, s.log_repeats, s.log_batch = True, warmup, frames, batch
    s.log_reference = False
    scene.render.filepath = os.path.join(folder, "bench_####")
    for old in glob.glob(os.path.join(folder, "fractal_tracer_perf_*.csv")):
        os.remove(old)
    bpy.ops.render.render()
    _frame, stats, passes = ft.engine.final.last_frame
    log = glob.glob(os.path.join(folder, "fractal_tracer_perf_*.csv"))[0]
    last = list(csv.DictReader(open(log)))[-1]
    s.log_performance, s.log_batch = False, 1
    return float(last["ms_min"]), float(last["ms_median"]), float(last["ms_max"]), stats, passes


def still_cached(bpy, ft, scene, frames, folder, batch, mode='REPROJECT'):
    """(ms_min, ms_median, ms_max, DE evaluations per pixel) of a temporal
    cache's warm frames on a still camera: an animation job of frames + 2
    frames from the current one, the first (cold) and the second left out.
    Each frame's time is one trace's share of `batch` traces (the core
    batches a still warm frame: the same trace each time). With REPROJECT
    every ray starts next to the surface it hit before: the floor under any
    method that only chooses where the DE starts (a baked grid among them),
    which must still take the hit test, the normal and the shading."""
    s = scene.fractal_tracer
    saved = (s.acceleration, s.cache_mode, scene.frame_start, scene.frame_end, scene.frame_current,
             scene.render.image_settings.file_format)
    s.acceleration, s.cache_mode = 'TEMPORAL_CACHE', mode
    s.log_performance, s.log_warmup, s.log_repeats, s.log_batch = True, 0, 1, batch
    s.log_reference = False
    scene.frame_start, scene.frame_end = scene.frame_current, scene.frame_current + frames + 1
    scene.render.filepath = os.path.join(folder, "still_####")
    ft.compat.set_image_format(scene.render.image_settings, 'BMP')  # cheapest to write: the frames are not the point
    for old in glob.glob(os.path.join(folder, "fractal_tracer_perf_*.csv")):
        os.remove(old)
    try:
        bpy.ops.render.render(animation=True)
        rows = list(csv.DictReader(open(glob.glob(os.path.join(folder, "fractal_tracer_perf_*.csv"))[0])))[2:]
    finally:
        (s.acceleration, s.cache_mode, scene.frame_start, scene.frame_end, frame,
         scene.render.image_settings.file_format) = saved
        scene.frame_set(frame)
        s.log_performance, s.log_batch = False, 1
    if [int(r["batch"]) for r in rows] != [batch] * frames:
        raise RuntimeError("the still frames were not batched as warm: %s" % [r["batch"] for r in rows])
    ms = sorted(float(r["ms_median"]) for r in rows)
    return ms[0], statistics.median(ms), ms[-1], statistics.mean(float(r["de_per_pixel"]) for r in rows)


def bands(result):
    """Each level's narrow band as baked (the bake widens it where the DE is steep), finest first."""
    return "/".join("%g" % r.band for r in result.levels)


def pixel_rays(view, xs, ys):
    """(eye, unit directions) in float64 of the perspective rays through the
    centres of pixels (xs, ys), rows bottom first as GL's: the rays of
    shaders/camera_lib.glsl ft_ray, for the probes that follow a frame's
    rays on the CPU."""
    import numpy as np
    sx, sy, ox, oy = view.frustum
    px = ((np.asarray(xs) + 0.5) / view.width * 2 - 1) * sx + ox
    py = ((np.asarray(ys) + 0.5) / view.height * 2 - 1) * sy + oy
    d = view.forward + px[:, None] * view.right + py[:, None] * view.up
    return np.asarray(view.eye, dtype=float), d / np.linalg.norm(d, axis=1, keepdims=True)


def trilinear(q, at):
    """Trilinear interpolation at points q (n, 3: x y z, in voxels, voxel
    centres at integers) of the values at(v) at integer voxels v (n, 3): the
    baked grid as shaders/sdf_lib.glsl reads it, for the probes that follow
    it on the CPU."""
    import numpy as np
    base = np.floor(q).astype(np.int64)
    f = q - base
    out = np.zeros(len(q))
    for cx in (0, 1):
        for cy in (0, 1):
            for cz in (0, 1):
                w = (f[:, 0] if cx else 1 - f[:, 0]) * (f[:, 1] if cy else 1 - f[:, 1]) * \
                    (f[:, 2] if cz else 1 - f[:, 2])
                out += w * at(base + np.array([cx, cy, cz]))
    return out


def sdf_view(bpy, scene, view, preset, resolution, levels, band=None, limit=None):
    """Set the scene up for a bake-and-trace count of a seed view: the view,
    a quality preset (presets/quality/NAME.py), the size, the seed's unlit
    shading (no normals: a pixel's DE evaluations are its trace's), the
    octree levels and band; a Hall of Pillars view bakes its Camera View
    (up to `limit`) over the current frame. Returns the settings."""
    bpy.ops.fractal_tracer.gallery_view(view=view)
    bpy.ops.script.execute_preset(filepath=os.path.join(session.ROOT, "presets", "quality", preset + ".py"),
                                  menu_idname="FRACTAL_TRACER_MT_quality_presets")
    s = scene.fractal_tracer
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    s.shading = 'SEED'
    s.sdf_levels = levels
    if band is not None:
        s.sdf_band = band
    if s.fractal != 'MANDELBULB':
        s.sdf_region = 'CAMERA'
        if limit is not None:
            s.sdf_distance_limit = limit
    scene.frame_start = scene.frame_end = scene.frame_current
    return s
