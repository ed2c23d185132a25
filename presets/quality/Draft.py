import bpy
# Chosen on the measured front (docs/accuracy.md): the cheapest point whose
# flips stay near 1 % on the smooth formulas at 320x180.
s = bpy.context.scene.fractal_tracer
s.epsilon_mode = 'PIXEL'
s.epsilon_pixels = 1.0
s.max_steps = 150
s.step_scale = 1.0
s.float32_guard = True
s.secant_finish = False
s.secant_reach = 1.0
s.refine_steps = 8
s.refine_pixels = 0.02
s.relaxation = 1.0
