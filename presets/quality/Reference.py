import bpy
# Converged: an absolute epsilon far below any pixel's footprint, steps to
# spare, the float32 guard where float32 cannot resolve it. Measured against
# a float64 trace (python -m bench accuracy): within a footprint on 97-100 %
# of hits on the MSc report's views.
s = bpy.context.scene.fractal_tracer
s.epsilon_mode = 'ABSOLUTE'
s.hit_epsilon = 1e-05
s.max_steps = 5000
s.step_scale = 1.0
s.float32_guard = True
s.secant_finish = False
s.secant_reach = 1.0
s.refine_steps = 0
s.refine_pixels = 0.02
s.relaxation = 1.0
