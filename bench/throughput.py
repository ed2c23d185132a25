"""Throughput of the main job: animation frames through `blender -b -a` as a
user renders them, and where each frame's wall time goes.

    .venv/bin/python -m bench throughput                      # 1280x720 and 1920x1080, 1 and 16 samples
    .venv/bin/python -m bench throughput --frames 3 --resolutions 320x180 --scenes empty --csv out/t.csv

Each row is one animation job in a child process (a bpy script calling
bpy.ops.render.render(animation=True), the bpy module's `blender -b -a`),
the extension installed from a fresh zip. Scenes: the MSc report's Hall of
Pillars flythrough (its first frames), the Mandelbulb's power sweep (the
parameter animation, a few frames apart) and `empty`: the Mandelbulb's
default view turned round, every ray a miss (what a frame costs beyond its
trace). Measured in the child, per frame (the first frame of a job, which
compiles the shaders, is run but not counted):
- wall: from one frame's render start to the next's (Blender's image write
  and frame change included);
- gpu: time inside the GPU calls (gpu.compute.dispatch, fragment draws'
  frame-buffer reads, every read_color: the fences and read-backs), which
  on llvmpipe is where the work is done and on a GPU where it is waited for;
- overhead: wall - gpu, everything outside those calls (our Python and
  Blender's);
- python: our own Python, timed inside the engine's render(): its time
  less the GPU calls and the calls into Blender it makes (begin_result,
  foreach_set, end_result, progress: the engine's clock);
- blender: overhead - python, Blender's own time a frame (the render
  result, the passes handed over, the view transform, the image encoder
  and write, the frame change);
- floor: the same frames rendered again by a bench engine that only hands
  Blender the passes our engine wrote for that view (one foreach_set a
  pass, as ours), to the same format: what Blender takes for a frame of
  this size whatever draws it, to set `blender` against.
The performance log's split of the same frames is in docs/speed.md."""

import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIELDS = ("scene", "width", "height", "samples", "frames", "format", "wall_ms", "gpu_ms", "overhead_ms", "python_ms",
          "blender_ms", "floor_ms", "renderer")
SCENES = ("flythrough", "parameter", "empty")


def _child(args):
    """In the child process: one job, its per-frame figures as a JSON line."""
    import time
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import measure
    bpy, ft, scene, user = measure.start("ft-throughput-")
    # As a user's job: no frame kept for the benches (measure.start keeps them).
    ft.pipeline.options.current = ft.pipeline.options.TraceOptions()
    import gpu
    spent = [0.0]

    def timed(call):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            try:
                return call(*a, **k)
            finally:
                spent[0] += time.perf_counter() - t0
        return wrapper

    gpu.compute.dispatch = timed(gpu.compute.dispatch)
    frame_buffer = gpu.types.GPUFrameBuffer

    class TimedFrameBuffer:
        """GPUFrameBuffer with its reads timed (a C type: wrapped, not patched)."""

        def __init__(self, *a, **k):
            self._fb = frame_buffer(*a, **k)

        def bind(self):
            return self._fb.bind()

        def read_color(self, *a, **k):
            return timed(self._fb.read_color)(*a, **k)

        def __getattr__(self, name):
            return getattr(self._fb, name)

    gpu.types.GPUFrameBuffer = TimedFrameBuffer
    final = ft.engine.final.FinalRender
    render, python = final.render, []

    def timed_render(self, engine, depsgraph):
        t0, gpu0 = time.perf_counter(), spent[0]
        try:
            return render(self, engine, depsgraph)
        finally:
            # The engine's clock holds this frame's calls into Blender (taken at its start).
            python.append(time.perf_counter() - t0 - (spent[0] - gpu0) - self.clock.spent['blender'])

    final.render = timed_render
    w, h = args.resolution
    s = scene.fractal_tracer
    if args.scene == "flythrough":
        bpy.ops.fractal_tracer.seed_animation(animation='FLYTHROUGH', time_scale=1.0)
        scene.frame_start = 0
    elif args.scene == "parameter":
        # 0.01: the sweep's 8000 frames in 80, so a few frames show the power change.
        bpy.ops.fractal_tracer.seed_animation(animation='MANDELBULB_PARAMETER', time_scale=0.01)
        scene.frame_start = 0
    else:
        bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
        cam = scene.camera
        cam.rotation_euler.rotate_axis("Y", 3.141592653589793)  # facing away from the bulb
        scene.frame_start = 1
    scene.frame_end = scene.frame_start + args.frames  # + 1: the first frame compiles
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = w, h, 100
    s.render_samples = args.samples
    s.log_performance = False
    ft.compat.set_image_format(scene.render.image_settings, args.format)
    out = os.path.join(user, "frames")
    os.makedirs(out)
    scene.render.filepath = os.path.join(out, "f_####")
    marks = []
    bpy.app.handlers.render_pre.append(lambda *_a: marks.append((time.perf_counter(), spent[0])))
    bpy.app.handlers.render_complete.append(lambda *_a: marks.append((time.perf_counter(), spent[0])))
    bpy.ops.render.render(animation=True)
    counted = marks[1:]
    n = len(counted) - 1
    wall = (counted[-1][0] - counted[0][0]) / n * 1000.0
    gpu_ms = (counted[-1][1] - counted[0][1]) / n * 1000.0
    python_ms = sum(python[1:]) / (len(python) - 1) * 1000.0
    final.render = render
    floor = _floor(bpy, ft, scene)
    print("THROUGHPUT " + json.dumps(dict(scene=args.scene, width=w, height=h, samples=args.samples, frames=n,
                                          format=args.format,
                                          wall_ms=round(wall, 2), gpu_ms=round(gpu_ms, 2),
                                          overhead_ms=round(wall - gpu_ms, 2), python_ms=round(python_ms, 2),
                                          blender_ms=round(wall - gpu_ms - python_ms, 2), floor_ms=round(floor, 2),
                                          renderer=measure.renderer())),
          flush=True)
    return 0


def _floor(bpy, ft, scene):
    """Blender's own ms a frame for the job's frames: the passes of its
    first frame (rendered again by our engine, kept) handed over by a bench
    engine that does nothing else, over the same frames and format."""
    import time
    import numpy as np
    ft.pipeline.options.current = ft.pipeline.options.TraceOptions(keep_last_frame=True)
    scene.frame_set(scene.frame_start)
    bpy.ops.render.render(write_still=False)
    _frame, _stats, passes = ft.engine.final.last_frame
    ft.pipeline.options.current = ft.pipeline.options.TraceOptions()
    steps_name = ft.engine.final.STEPS_PASS
    layer = scene.view_layers[0]
    flat = {"Combined": passes["colour"], steps_name: passes["info"][..., 0]}
    if layer.use_pass_z:
        flat["Depth"] = passes["geom"][..., 3]
    if layer.use_pass_normal:
        flat["Normal"] = passes["geom"][..., :3]
    flat = {k: np.ascontiguousarray(v, dtype=np.float32).reshape(-1) for k, v in flat.items()}

    class Floor(bpy.types.RenderEngine):
        bl_idname = "FT_BENCH_FLOOR"
        bl_label = "Blender's floor (bench)"

        def render(self, depsgraph):
            r = depsgraph.scene.render
            self.add_pass(steps_name, 1, "X")
            result = self.begin_result(0, 0, r.resolution_x, r.resolution_y)
            for name, values in flat.items():
                result.layers[0].passes[name].rect.foreach_set(values)
            self.end_result(result)

    bpy.utils.register_class(Floor)
    engine = scene.render.engine
    scene.render.engine = Floor.bl_idname
    marks = []
    bpy.app.handlers.render_pre.append(lambda *_a: marks.append(time.perf_counter()))
    try:
        bpy.ops.render.render(animation=True)
    finally:
        scene.render.engine = engine
        bpy.utils.unregister_class(Floor)
    counted = marks[1:]
    return (counted[-1] - counted[0]) / (len(counted) - 1) * 1000.0


def _resolution(text):
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError("a resolution is WxH, e.g. 1280x720; got %r" % text)
    if w <= 0 or h <= 0:
        raise argparse.ArgumentTypeError("a resolution must be positive, got %r" % text)
    return w, h


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=8, help="counted frames per job (one more is rendered first)")
    ap.add_argument("--resolutions", type=_resolution, nargs="+", default=[(1280, 720), (1920, 1080)],
                    metavar="WxH")
    ap.add_argument("--samples", type=int, nargs="+", default=[1, 16], help="Render Samples of each job")
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), choices=SCENES)
    ap.add_argument("--format", default="PNG", choices=("PNG", "OPEN_EXR", "BMP"),
                    help="the frames' image format (Blender's time writes them: PNG, as a new scene)")
    ap.add_argument("--csv", default=os.path.join("bench", "results", "throughput.csv"))
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--scene", default="empty", choices=SCENES, help=argparse.SUPPRESS)
    ap.add_argument("--resolution", type=int, nargs=2, default=(1280, 720), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.frames < 2:
        ap.error("--frames must be at least 2")
    if any(not 1 <= n <= 4096 for n in args.samples):
        ap.error("--samples must be 1 to 4096")
    if args.child:
        args.samples = args.samples[0]
        return _child(args)
    rows = []
    print("%-11s %10s %7s %7s %10s %10s %12s %10s %11s %9s" % (
        "scene", "resolution", "samples", "frames", "wall ms", "gpu ms", "overhead ms", "python ms", "blender ms",
        "floor ms"), flush=True)
    for scene in args.scenes:
        for w, h in args.resolutions:
            for n in args.samples:
                cmd = [sys.executable, os.path.abspath(__file__), "--child", "--scene", scene, "--resolution",
                       str(w), str(h), "--samples", str(n), "--frames", str(args.frames), "--format", args.format]
                proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
                line = next((x for x in proc.stdout.splitlines() if x.startswith("THROUGHPUT ")), None)
                if proc.returncode != 0 or line is None:
                    print(proc.stdout[-2000:] + proc.stderr[-3000:], file=sys.stderr)
                    print("throughput: the %s job at %dx%d, %d samples failed" % (scene, w, h, n), file=sys.stderr)
                    return 1
                row = json.loads(line[len("THROUGHPUT "):])
                rows.append(row)
                print("%-11s %10s %7d %7d %10.1f %10.1f %12.1f %10.1f %11.1f %9.1f" % (
                    scene, "%dx%d" % (w, h), n, row["frames"], row["wall_ms"], row["gpu_ms"], row["overhead_ms"],
                    row["python_ms"], row["blender_ms"], row["floor_ms"]), flush=True)
    folder = os.path.dirname(os.path.abspath(args.csv))
    os.makedirs(folder, exist_ok=True)
    import csv
    with open(args.csv, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    print("renderer: %s\nwrote %s" % (rows[0]["renderer"] if rows else "", args.csv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
