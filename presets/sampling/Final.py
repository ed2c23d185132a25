import bpy
# Frames to keep: smooth edges, soft shadows and depth of field.
s = bpy.context.scene.fractal_tracer
s.viewport_samples = 16
s.render_samples = 64
