import bpy
# Chosen on the measured front (docs/accuracy.md): half a footprint, then
# up to 64 Refine Steps to a fiftieth of one (32 kept 86.6 % of the Pillars'
# hits within a footprint, 64 keep 94.5 % for 5 % more DE evaluations).
s = bpy.context.scene.fractal_tracer
s.epsilon_mode = 'PIXEL'
s.epsilon_pixels = 0.5
s.max_steps = 400
s.step_scale = 1.0
s.float32_guard = True
s.secant_finish = False
s.secant_reach = 1.0
s.refine_steps = 64
s.refine_pixels = 0.02
s.relaxation = 1.0
