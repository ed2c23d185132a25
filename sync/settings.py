"""scene.fractal_tracer as plain values: the settings half of a frame's
description (sync/scene.py). Read once a frame; the GPU side reads these
and never the PropertyGroup, so it can be driven from data a test builds.

Every RNA property of the group is copied: numbers and strings as they
are, arrays as tuples. Of its two pointers, Gradient becomes the 64
samples of its ColorRamp (gradient_samples; None: the default stops) and
Region Object is left out: only the bake operators read it, from the
scene."""

import operator

from ..pipeline.description import Settings
from . import gradient

# Pointers that are not values: read into something else, or not at all.
_POINTERS = {'gradient', 'sdf_object'}


# The group's class -> ((identifier, kind), ...): the properties are
# registered once a session (again when a formula folder changes).
_layouts = {}


def _layout(group):
    """(names, a getter of all their values at once, the names of arrays,
    the names of enum flags) of a group's class."""
    cls = type(group)
    layout = _layouts.get(cls)
    if layout is None:
        names, arrays, flags = [], [], []
        for prop in group.bl_rna.properties:
            name = prop.identifier
            if name == 'rna_type' or name in _POINTERS:
                continue
            names.append(name)
            if prop.type == 'ENUM' and prop.is_enum_flag:
                flags.append(name)
            elif prop.type in ('FLOAT', 'INT', 'BOOLEAN') and prop.is_array:
                arrays.append(name)
        layout = _layouts[cls] = (tuple(names), operator.attrgetter(*names), tuple(arrays), tuple(flags))
    return layout


def snapshot(group):
    """The Settings of a PropertyGroup (scene.fractal_tracer) as it is now."""
    names, get, arrays, flags = _layout(group)
    values = dict(zip(names, get(group)))  # one C call reads them all
    for name in arrays:
        values[name] = tuple(values[name])
    for name in flags:
        values[name] = frozenset(values[name])
    values['gradient_samples'] = gradient.samples(group.gradient)
    return Settings(values)


def defaults(**changes):
    """Settings at every property's default (the registered group's), with
    `changes`: a frame's settings built without a scene (tests, tools)."""
    import bpy
    rna = bpy.types.Scene.bl_rna.properties['fractal_tracer'].fixed_type
    values = {}
    for prop in rna.properties:
        name = prop.identifier
        if name == 'rna_type' or name in _POINTERS:
            continue
        if prop.type == 'ENUM':
            values[name] = frozenset(prop.default_flag) if prop.is_enum_flag else prop.default
        elif prop.type in ('FLOAT', 'INT', 'BOOLEAN') and prop.is_array:
            values[name] = tuple(prop.default_array)
        else:
            values[name] = prop.default
    values['gradient_samples'] = None
    return Settings(values).replace(**changes)
