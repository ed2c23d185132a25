"""The per-frame performance log of a render job: a CSV beside the render
output, one row per frame (the seed wrote per-frame pass times to text).

Besides the fenced time of the frame's (first sample's) trace, each row
splits the frame's wall time (wall_ms: from the last frame's end to this
one's, so Blender's image write and frame change between them count) into
gpu_ms (dispatch calls and the fences that wait for them: every sample's
work), readback_ms (pass images read into memory), setup_ms (our Python:
plans, parameter blocks, numpy) and blender_ms (Blender's calls: the render
result, passes, progress, and its time between frames); they add up to
wall_ms. warp_de: pipeline.metrics.warp_de of the frame's Steps pass."""

import csv
import os
import statistics

COLUMNS = ("frame", "ms_median", "ms_min", "ms_max", "repeats", "batch", "de_per_pixel",
           "acceleration", "cache", "gpu_bytes", "width", "height", "backend", "rounds",
           "reference_ms", "reference_de_per_pixel", "artefact_rate",
           "wall_ms", "gpu_ms", "readback_ms", "setup_ms", "blender_ms", "warp_de")
SPLIT = ("gpu", "readback", "setup", "blender")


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
        import bpy
        out = bpy.path.abspath(scene.render.frame_path(frame=scene.frame_start))
        name = "fractal_tracer_perf_%04d-%04d.csv" % (scene.frame_start, scene.frame_end)
        return cls(os.path.join(os.path.dirname(out), name))

    def write(self, frame, settings, repeats, reference=None, artefacts=None, wall=None, split=None,
              warp_de=None):
        """One frame's row. wall: the frame's wall time in seconds; split:
        {SPLIT kind: seconds} of it; warp_de: the frame's warp DE."""
        ms = [r.ms for r in repeats]
        last = repeats[-1]
        row = (frame, "%.4f" % statistics.median(ms), "%.4f" % min(ms), "%.4f" % max(ms), len(ms), last.batch,
               "%.4f" % last.mean_evaluations, settings.acceleration, last.cache or "",
               last.gpu_bytes, last.width, last.height, last.backend, last.rounds,
               "" if reference is None else "%.4f" % reference.ms,
               "" if reference is None else "%.4f" % reference.mean_evaluations,
               "" if artefacts is None else "%.6f" % artefacts,
               "" if wall is None else "%.4f" % (wall * 1000.0))
        row += tuple("" if split is None else "%.4f" % (split[k] * 1000.0) for k in SPLIT)
        row += ("" if warp_de is None else "%.4f" % warp_de,)
        # Append and close per frame: a cancelled or crashed job keeps its rows.
        with open(self.path, "a", newline="") as f:
            csv.writer(f).writerow(row)
