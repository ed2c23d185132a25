"""Fenced timing the way every bench script takes it: one final render in
which the engine's drawing core traces warm-up + measured times (the
performance log's repeats), so no per-render set-up (new engine instance,
new GPU images, shader binding) is timed; then min/median/max."""

import csv
import glob
import os


def fenced(bpy, ft, scene, warmup, frames, folder):
    """(ms_min, ms_median, ms_max, FrameStats, passes) of the scene's view."""
    s = scene.fractal_tracer
    s.log_performance, s.log_warmup, s.log_repeats = True, warmup, frames
    s.log_reference = False
    scene.render.filepath = os.path.join(folder, "bench_####")
    for old in glob.glob(os.path.join(folder, "fractal_tracer_perf_*.csv")):
        os.remove(old)
    bpy.ops.render.render()
    _frame, stats, passes = ft.engine.final.last_frame
    log = glob.glob(os.path.join(folder, "fractal_tracer_perf_*.csv"))[0]
    last = list(csv.DictReader(open(log)))[-1]
    s.log_performance = False
    return float(last["ms_min"]), float(last["ms_median"]), float(last["ms_max"]), stats, passes
