import bpy
s = bpy.context.scene.fractal_tracer
# The seed's termination rules exactly (its float32 stall included).
s.epsilon_mode = 'ABSOLUTE'
s.hit_epsilon = 0.0001
s.max_steps = 999
s.step_scale = 1.0
s.float32_guard = False
s.view_distance = 256.0 if s.fractal == 'MANDELBULB' else 24000.0
if s.fractal == 'MANDELBULB':
    s.mandelbulb_iterations = 4
elif s.fractal == 'HALL_OF_PILLARS':
    s.pillars_iterations = 12
s.secant_finish = False
s.secant_reach = 1.0
