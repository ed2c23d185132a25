"""Does loading a bake (its distance transform, seconds of CPU inside the
render) slow the frames after it, NONE included?

    .venv/bin/python bench/sdf_load_check.py --resolution 1280 720

On session 5's H100 every frame after the first SDF frame ran 3-4x slower
(docs/results/gpu_h100_session5_first_ab.log); on llvmpipe nothing of the
kind. Session 6 (docs/results/gpu_h100_session6_bench.log): with the
distances stored at bake time a load runs no transform, and NONE after SDF
ran as fast as before it (2.77 ms against 2.83-2.93, Final preset); what
varies is the clock after the GPU sat idle (the Seed preset's first NONE
7.3 ms, 3.8 ms a few frames later), which sdf_bench.py now warms up for.

Prints fenced ms of NONE before and after the transform run outside a
render, after a pause, and of SDF, each followed by NONE again, under the
Final preset's rules and the seed's."""
import argparse
import importlib
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import measure  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--resolution", type=int, nargs=2, default=(1280, 720), metavar=("W", "H"))
args = ap.parse_args()
bpy, ft, scene, user = measure.start("ft-sdf-load-")
measure.init_gpu(bpy, scene)
dist = importlib.import_module(ft.__name__ + ".sdf.distance")
s = scene.fractal_tracer
bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
scene.render.resolution_x, scene.render.resolution_y = args.resolution
scene.render.resolution_percentage = 100
s.shading = 'SEED'
bpy.ops.script.execute_preset(filepath=os.path.join(measure.session.ROOT, "presets", "quality", "Final.py"),
                              menu_idname="FRACTAL_TRACER_MT_quality_presets")
s.mandelbulb_iterations = 12
s.sdf_levels = 8
s.sdf_filepath = os.path.join(user, "d.vdb")
bpy.ops.fractal_tracer.bake_sdf(overwrite=True)


def f(acc, label):
    s.acceleration = acc
    lo, med, hi, st, passes = measure.fenced(bpy, ft, scene, 2, 20, user)
    info = passes["info"]
    print("%-28s %-4s median %.3f ms (min %.3f max %.3f)  DE %.2f grid %.2f" % (
        label, acc, med, lo, hi, st.mean_evaluations, float((info[..., 3] - info[..., 0]).mean())), flush=True)


f('NONE', 'start')
f('NONE', 'start')
result, meta = ft.sdf.vdb_io.read(s.sdf_filepath)
result.distance = None  # as a file from before the stored distances: the load's transform
t0 = time.time()
dist.distance_bricks(result)
print("EDT on CPU %.2f s" % (time.time() - t0))
f('NONE', 'after CPU EDT')
f('NONE', 'after CPU EDT')
time.sleep(3)
f('NONE', 'after 3 s sleep')
ft.sdf.grid.free()
f('SDF', 'first')
f('SDF', 'again')
f('NONE', 'after SDF')
bpy.ops.script.execute_preset(filepath=os.path.join(measure.session.ROOT, "presets", "quality", "Seed.py"),
                              menu_idname="FRACTAL_TRACER_MT_quality_presets")
s.mandelbulb_iterations = 12
f('NONE', 'Seed')
f('SDF', 'Seed')
f('NONE', 'Seed after SDF')
