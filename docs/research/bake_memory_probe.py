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
    ap.add_argument("--cpu", action="store_true", help="with --phases: the numpy evaluator, not the GPU's")
    ap.add_argument("--phases", action="store_true",
                    help="run the bake's steps here and print the resident memory at each phase's end "
                         "(fill 0-0.2, sub-voxel test 0.2-0.7, distances 0.7-1) instead of the operator")
    args = ap.parse_args()
    bpy, ft, scene, user = measure.start("ft-bake-probe-")
    measure.init_gpu(bpy, scene)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    s = scene.fractal_tracer
    s.mandelbulb_iterations = args.iterations
    s.sdf_levels = args.levels
    s.sdf_band = args.band
    s.sdf_filepath = os.path.join(user, "probe.vdb")
    if args.phases:
        phases(bpy, ft, scene, args.cpu)
        return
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


def rss_mb():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS")) / 1024


def phases(bpy, ft, scene, cpu):
    """The bake's generator step by step, memory sampled every 0.1 s by a
    thread and put down to the phase the last yield was in (sampling at the
    yields alone missed the peaks inside a step: 1083 against 1572 MB at
    level 9)."""
    s = scene.fractal_tracer
    de = ft.fractals.cpu_de_inside(s)
    import importlib
    region = importlib.import_module(ft.__name__ + ".sdf.scene_region").region_for_scene(scene)

    def bake(_depsgraph):
        evaluate = None if cpu else importlib.import_module(ft.__name__ + ".pipeline.gpu_bake").gpu_point_evaluator(s)
        steps = importlib.import_module(ft.__name__ + ".sdf.bake").bake_steps(de, region, s.sdf_band, evaluate_points=evaluate,
                                                                            backend="CPU" if cpu else "GPU")
        import threading
        top = {}
        now = ["start"]
        running = [True]

        def sample():
            while running[0]:
                top[now[0]] = max(top.get(now[0], 0.0), rss_mb())
                time.sleep(0.1)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        t0 = time.perf_counter()
        try:
            while True:
                f = next(steps)
                now[0] = "fill" if f < 0.2 else "sub-voxel test" if f < 0.7 else "distances"
        except StopIteration as done:
            result = done.value
        running[0] = False
        sampler.join()
        print("bake %.1f s; resident memory at most, by phase: %s; after: %.0f MB" % (
            time.perf_counter() - t0, ", ".join("%s %.0f MB" % kv for kv in top.items()), rss_mb()), flush=True)
        return result
    # After measure.init_gpu's render the gpu module works here too.
    bake(None)


if __name__ == "__main__":
    main()
