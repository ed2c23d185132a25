"""The per-frame performance log of a render job: a CSV beside the render
output, one row per frame (the seed wrote per-frame pass times to text)."""

import csv
import os
import statistics

import bpy

COLUMNS = ("frame", "ms_median", "ms_min", "ms_max", "repeats", "batch", "de_per_pixel",
           "acceleration", "cache", "gpu_bytes", "width", "height", "backend", "rounds",
           "reference_ms", "reference_de_per_pixel", "artefact_rate")


class PerfLog:
    def __init__(self, path):
        self.path = path
        os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        # A new render job starts its log anew: the log is derived data.
        with open(path, "w", newline="") as f:
            csv.writer(f).writerow(COLUMNS)

    @classmethod
    def for_scene(cls, scene):
        """fractal_tracer_perf_<start>-<end>.csv in the output folder, so that
        farm chunks (-s/-e) each write their own."""
        out = bpy.path.abspath(scene.render.frame_path(frame=scene.frame_start))
        name = "fractal_tracer_perf_%04d-%04d.csv" % (scene.frame_start, scene.frame_end)
        return cls(os.path.join(os.path.dirname(out), name))

    def write(self, frame, settings, repeats, reference=None, artefacts=None):
        ms = [r.ms for r in repeats]
        last = repeats[-1]
        row = (frame, "%.4f" % statistics.median(ms), "%.4f" % min(ms), "%.4f" % max(ms), len(ms), last.batch,
               "%.4f" % last.mean_evaluations, settings.acceleration, last.cache or "",
               last.gpu_bytes, last.width, last.height, last.backend, last.rounds,
               "" if reference is None else "%.4f" % reference.ms,
               "" if reference is None else "%.4f" % reference.mean_evaluations,
               "" if artefacts is None else "%.6f" % artefacts)
        # Append and close per frame: a cancelled or crashed job keeps its rows.
        with open(self.path, "a", newline="") as f:
            csv.writer(f).writerow(row)
