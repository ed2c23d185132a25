"""The Colour setting's gradient as the artist keeps it: a node group the
add-on makes (one ColorRamp node, a datablock that is saved, linked,
appended and keyframed as Blender's own are), read into the 64 samples the
parameter block carries (pipeline/colour.py packs them; the shader
interpolates linearly)."""

from ..pipeline.colour import DEFAULT_STOPS, SAMPLES

GRADIENT_NAME = "Fractal Gradient"


def ramp_node(tree):
    """The ColorRamp node of a gradient node group, or None."""
    if tree is None:
        return None
    return next((n for n in tree.nodes if n.bl_idname == 'ShaderNodeValToRGB'), None)


def _ramp_key(ramp):
    """Everything a ColorRamp's colours follow from: its modes and stops.
    Read every frame (a few RNA reads: the ramp may be keyed); sampling it
    again is 64 evaluate() calls."""
    return (ramp.interpolation, ramp.color_mode, ramp.hue_interpolation,
            tuple((e.position, tuple(e.color)) for e in ramp.elements))


# (key, samples) of the last ramp sampled: the settings are read every
# frame and every viewport redraw, the ramp changes only when the artist
# edits (or keys) it.
_cache = {}


def samples(tree):
    """The gradient node group's ColorRamp at i / 63, i = 0..63: 64 RGBA
    tuples, or None where there is none (the default stops are used)."""
    node = ramp_node(tree)
    if node is None:
        return None
    ramp = node.color_ramp
    key = _ramp_key(ramp)
    hit = _cache.get('ramp')
    if hit is None or hit[0] != key:
        hit = _cache['ramp'] = (key, tuple(tuple(ramp.evaluate(i / (SAMPLES - 1))) for i in range(SAMPLES)))
    return hit[1]


def new_gradient(name=GRADIENT_NAME):
    """A node group holding one ColorRamp with the default stops."""
    import bpy
    tree = bpy.data.node_groups.new(name, 'ShaderNodeTree')
    node = tree.nodes.new('ShaderNodeValToRGB')
    node.label = "Fractal Tracer Colour"
    elements = node.color_ramp.elements
    while len(elements) < len(DEFAULT_STOPS):
        elements.new(0.5)
    for element, (position, rgba) in zip(elements, DEFAULT_STOPS):
        element.position = position
        element.color = rgba
    return tree
