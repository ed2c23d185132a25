import bpy
s = bpy.context.scene.fractal_tracer
s.epsilon_mode = 'PIXEL'
s.epsilon_pixels = 0.05
s.max_steps = 5000
s.step_scale = 1.0
s.float32_guard = True
s.secant_finish = False
s.secant_reach = 1.0
