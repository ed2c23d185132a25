"""What Final costs on the Mandelbulb at 4, 8 and 12 DE iterations: the MSc rules, Final as it was
(128 Refine Steps to 0.02 footprint) and Final now (256 to 0.002), DE evaluations per pixel at 160x90, Lit.

    .venv/bin/python docs/research/final_cost_iterations.py

Finding (llvmpipe; DE counts are hardware independent): 4.28x on the bottleneck view at 4 iterations
(the estimate is no bound there, the refinement creeps through its shells until Refine Steps end it),
1.06-1.29x everywhere else (docs/results/llvmpipe_final_cost_iterations_160x90.txt)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import measure  # noqa: E402

bpy, ft, scene, user = measure.start("ft-iters-")
scene.render.resolution_x, scene.render.resolution_y = 160, 90
scene.render.resolution_percentage = 100
for view in ("mandelbulb/bottleneck", "mandelbulb/no_space", "mandelbulb/default"):
    for it in (4, 8, 12):
        out = []
        for name, steps, eps in (("MSc Report", None, None), ("Final", 128, 0.02), ("Final", 256, 0.002)):
            bpy.ops.fractal_tracer.gallery_view(view=view)
            measure.apply_candidate(bpy, scene, name)
            s = scene.fractal_tracer
            s.shading = 'LIT'
            if steps:
                s.refine_steps, s.refine_pixels = steps, eps
            formula = ft.fractals.registry().view(view)[0]
            prop = [formula.prop(p) for p in formula.params if p.name == "iterations"][0]
            setattr(s, prop, it)
            _lo, ms, _hi, st, _p = measure.fenced(bpy, ft, scene, 0, 1, user)
            out.append(st.mean_evaluations)
        print("%-24s it %2d  MSc %7.2f  Final-old %7.2f  Final-new %7.2f  new/old %.2f" % (view, it, out[0], out[1], out[2], out[2] / out[1]), flush=True)
