import bpy
# The MSc report's termination rules exactly (its float32 stall included), or
# the current formula's reference rules for formulas the report did not have.
# A quality preset never changes the fractal itself.
bpy.ops.fractal_tracer.reference_rules()
s = bpy.context.scene.fractal_tracer
s.secant_reach = 1.0
