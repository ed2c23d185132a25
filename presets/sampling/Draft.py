import bpy
# Exploring: one sample while you move, a few for a still frame.
s = bpy.context.scene.fractal_tracer
s.viewport_samples = 1
s.render_samples = 4
