"""Probe (issue 19): a bake's time and the process's peak memory.

    /usr/bin/time -v .venv/bin/python docs/research/bake_memory_probe.py --levels 9 --band 3

Bakes the Mandelbulb's Bounds at the given level (GPU evaluator where the
first render made a context) and prints the bake's seconds and the peak
resident memory so far (ru_maxrss)."""

import argparse
import os
import resource
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
import measure  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, default=9)
    ap.add_argument("--band", type=float, default=3.0)
    ap.add_argument("--iterations", type=int, default=12)
    args = ap.parse_args()
    bpy, ft, scene, user = measure.start("ft-bake-probe-")
    measure.init_gpu(bpy, scene)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    s = scene.fractal_tracer
    s.mandelbulb_iterations = args.iterations
    s.sdf_levels = args.levels
    s.sdf_band = args.band
    s.sdf_filepath = os.path.join(user, "probe.vdb")
    t0 = time.perf_counter()
    bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
    seconds = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0 = time.perf_counter()
    result, _meta = ft.sdf.vdb_io.read(s.sdf_filepath)
    read_s = time.perf_counter() - t0
    print("level %d band %g: bake %.1f s, %d bricks, file %.1f MB, peak RSS %.0f MB (before the bake %.0f MB); "
          "read %.1f s, peak RSS then %.0f MB" % (
              args.levels, args.band, seconds, len(result.bricks), os.path.getsize(s.sdf_filepath) / 1e6, peak,
              before, read_s, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024), flush=True)


if __name__ == "__main__":
    main()
