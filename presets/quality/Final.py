import bpy
# Chosen on the measured front (docs/accuracy.md): a quarter footprint, then
# up to 128 Refine Steps to a fiftieth of one; as accurate as the converged
# Reference on the smooth formulas, at about the MSc rules' DE count.
s = bpy.context.scene.fractal_tracer
s.epsilon_mode = 'PIXEL'
s.epsilon_pixels = 0.25
s.max_steps = 999
s.step_scale = 1.0
s.float32_guard = True
s.secant_finish = False
s.secant_reach = 1.0
s.refine_steps = 128
s.refine_pixels = 0.02
s.relaxation = 1.0
