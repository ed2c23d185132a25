"""The scene's lights and World for Lit shading, read into a
pipeline.lighting.Lighting: its Sun lights (direction, colour x strength,
angle), its World's colour or Environment Texture (sync/world.py bakes
it), and the World's Mist settings; and which of its lights Lit shading
leaves out. The only reader of the scene's lights and World."""

import dataclasses
import math

from ..pipeline.lighting import MAX_SUNS, Lighting, builtin
from . import world as world_mod


def _world_colour(world):
    from .. import compat
    if compat.world_uses_nodes(world):
        bg = next((n for n in world.node_tree.nodes if n.type == 'BACKGROUND'), None)
        if bg is not None and not bg.inputs["Color"].is_linked:
            c = bg.inputs["Color"].default_value
            s = bg.inputs["Strength"].default_value
            return (c[0] * s, c[1] * s, c[2] * s)
    return tuple(world.color)


def _mist(world):
    """The World's Mist Pass settings (start, depth, falloff); Blender's defaults without a World."""
    m = world.mist_settings if world is not None else None
    if m is None:
        return Lighting.mist
    return (float(m.start), float(m.depth), m.falloff)


def read(scene, settings):
    """The Lighting of a frame of `scene` (settings: its Settings): for Lit
    shading its Suns and World, the built-in parts where it has none;
    otherwise the built-in pair (Lit's only). Always the World's mist."""
    mist = _mist(scene.world)
    base = dataclasses.replace(builtin(settings), mist=mist)
    if settings.shading != 'LIT':
        return base
    suns = []
    for ob in scene.objects:
        if ob.type != 'LIGHT' or ob.data.type != 'SUN' or ob.hide_render:
            continue
        z = ob.matrix_world.col[2].xyz  # a sun shines along its -Z: towards it is +Z
        if z.length == 0.0:
            continue
        z.normalize()
        colour = tuple(float(x) * ob.data.energy for x in ob.data.color)
        suns.append(((z.x, z.y, z.z), colour, math.tan(max(ob.data.angle, 1e-4) / 2)))
    suns.sort(key=lambda s: -sum(s[1]))  # the strongest first, where more than MAX_SUNS
    world = scene.world if settings.use_world else None
    sky, background = base.sky, None
    environment = world_mod.prepare(world)
    if environment is not None:
        # An image lights the scene as itself: its irradiance for the
        # ambient term and the image behind the fractal; only the scene's
        # own Suns besides it (no built-in key light where it has none).
        return Lighting(tuple(suns[:MAX_SUNS]), sky, None, environment, mist)
    if world is not None:
        # The World's hue lights the ambient term (its weight is Ambient:
        # Blender's default World, 0.05 grey, would leave every shadow
        # black); its colour as set is the background.
        background = tuple(float(x) for x in _world_colour(world))
        peak = max(background)
        sky = tuple(x / peak for x in background) if peak > 0 else (0.0, 0.0, 0.0)
    return Lighting(tuple(suns[:MAX_SUNS]) or base.suns, sky, background, None, mist)


def unused(scene, settings):
    """What Lit shading leaves out of the scene's lights, as one line for a
    warning, or "": it lights with Sun lights only (Point, Spot and Area
    lights are named), the MAX_SUNS strongest of them."""
    if settings.shading != 'LIT':
        return ""
    lights = [ob for ob in scene.objects if ob.type == 'LIGHT' and not ob.hide_render]
    others = sorted("%s (%s)" % (ob.name, ob.data.type.title()) for ob in lights if ob.data.type != 'SUN')
    suns = sum(1 for ob in lights if ob.data.type == 'SUN')
    parts = []
    if others:
        parts.append("Fractal Tracer lights with Suns only; not used: " + ", ".join(others))
    if suns > MAX_SUNS:
        parts.append("only the %d strongest of %d Suns light the fractal" % (MAX_SUNS, suns))
    return "; ".join(parts)
