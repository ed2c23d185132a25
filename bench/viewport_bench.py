"""The viewport's rates, through the viewport's own code path
(engine/viewport.py ViewportRender._trace: the same cores, samples and GPU
accumulation as Rendered shading), without a window.

    .venv/bin/python -m bench viewport --resolution 1920 1080
    .venv/bin/python -m bench viewport --views mandelbulb/default --samples 16

For each view: the time to the first image of a still view, to Viewport
Samples (--samples), and moving frames at Pixel Size Automatic (the size
it picks from the last full frame's time, and the median frame's time and
rate): the camera turns a little between them, as it does in a fly, so
each is traced (a still view's finished samples are shown without it).
Each time is wall time of the calls as the viewport makes them, each with
the trace's fence: what the viewport waits for. Writes CSV."""

import argparse
import statistics
import time

import measure


# Moving frames timed (after one that compiles).
MOVING_FRAMES = 5


class _Redraws:
    """What ViewportRender asks of its RenderEngine here: tag_redraw (the
    window's next draw). Counted, not drawn: this loop makes the draws."""

    def __init__(self):
        self.tags = 0

    def tag_redraw(self):
        self.tags += 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "viewport.csv")
    ap.set_defaults(resolution=(1920, 1080))
    ap.add_argument("--samples", type=int, default=16, help="Viewport Samples")
    args = ap.parse_args(argv)
    measure.check_common(ap, args)
    if args.samples < 1:
        ap.error("--samples must be at least 1")
    bpy, ft, scene, _user = measure.start("ft-viewport-")
    measure.init_gpu(bpy, scene)
    views = args.views or ["mandelbulb/default", "hall_of_pillars/default"]
    w, h = args.resolution
    rows = []
    for key in views:
        bpy.ops.fractal_tracer.gallery_view(view=key)
        s = scene.fractal_tracer
        s.shading = 'LIT'
        s.viewport_samples = args.samples
        view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), w, h)
        vp = ft.engine.viewport.ViewportRender()
        engine = _Redraws()
        turn = scene.camera.rotation_euler.z
        try:
            def still():
                """Draws of a still view until its samples are done: (ms to the first image, ms to all)."""
                vp.samples_key = None
                t0 = time.perf_counter()
                vp._trace(engine, scene, ft.sync.read(scene), view, vp.core, 1, False)
                first = (time.perf_counter() - t0) * 1000.0
                while vp.samples_done < args.samples:
                    vp._trace(engine, scene, ft.sync.read(scene), view, vp.core, 1, False)
                return first, (time.perf_counter() - t0) * 1000.0

            still()  # compile every variant first
            first, total = still()
            size = ft.engine.viewport.pixel_size('AUTO', True, vp.full_ms)
            core = vp.coarse if size > 1 else vp.core
            times = []
            for k in range(MOVING_FRAMES + 1):
                # A tenth of a degree each frame: a new view, every pixel traced again.
                scene.camera.rotation_euler.z = turn + 0.00175 * (k + 1)
                bpy.context.view_layer.update()
                moved = ft.sync.camera.view_from_scene_camera(
                    scene, bpy.context.evaluated_depsgraph_get(), max(1, w // size), max(1, h // size))
                t0 = time.perf_counter()
                vp._trace(engine, scene, ft.sync.read(scene), moved, core, size, False)
                times.append((time.perf_counter() - t0) * 1000.0)
            moving = statistics.median(times[1:])  # the first compiles the coarse variant
        finally:
            scene.camera.rotation_euler.z = turn
            vp.free()
        rows.append(dict(view=key, width=w, height=h, samples=args.samples, first_image_ms=round(first, 2),
                         all_samples_ms=round(total, 2), moving_pixel_size=size, moving_ms=round(moving, 2),
                         moving_fps=round(1000.0 / moving, 1), timing="wall, fenced per draw",
                         renderer=measure.renderer()))
        print("%-30s %dx%d  first image %8.1f ms  %d samples %9.1f ms  moving: pixel size %d, %7.1f ms (%.1f fps)"
              % (key, w, h, first, args.samples, total, size, moving, 1000.0 / moving), flush=True)
    measure.write_csv(args.csv, rows)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


if __name__ == "__main__":
    main()
