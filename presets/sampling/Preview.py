import bpy
# Looking closer: smooth edges in the viewport, quick renders.
s = bpy.context.scene.fractal_tracer
s.viewport_samples = 8
s.render_samples = 16
