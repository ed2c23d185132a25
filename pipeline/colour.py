"""The Colour setting's gradient as the parameter block carries it: an
orbit trap of each hit's orbit, mapped through 64 samples of the ColorRamp
the artist edits in Blender's own widget (read by sync/gradient.py into
the settings' gradient_samples). Pure functions of the settings."""

import numpy as np

# Colour's items: the trap each source reads (shaders/trace_lib.glsl ft_gradient).
SOURCE_CODES = {'TRAP_POINT': 0, 'TRAP_PLANE': 1, 'TRAP_ORIGIN': 2, 'ITERATIONS': 3}
SAMPLES = 64
# A new gradient's stops (and the colours used while the scene has none):
# deep blue, teal, gold, coral, ivory, in scene-linear RGBA.
DEFAULT_STOPS = ((0.0, (0.004, 0.008, 0.04, 1.0)), (0.25, (0.01, 0.2, 0.3, 1.0)),
                 (0.5, (0.85, 0.5, 0.08, 1.0)), (0.75, (0.8, 0.15, 0.08, 1.0)), (1.0, (1.0, 0.95, 0.85, 1.0)))


def _default_samples():
    x = np.linspace(0.0, 1.0, SAMPLES)
    at = np.array([s[0] for s in DEFAULT_STOPS])
    rgba = np.array([s[1] for s in DEFAULT_STOPS])
    return [tuple(np.interp(v, at, rgba[:, c]) for c in range(4)) for v in x]


DEFAULT_SAMPLES = tuple(_default_samples())


def samples(settings):
    """The gradient at i / 63, i = 0..63: 64 RGBA tuples (the default stops
    where the scene has no gradient)."""
    got = getattr(settings, "gradient_samples", None)
    return DEFAULT_SAMPLES if got is None else got


def packed(settings):
    """The block's gradient fields: gradient, trap_point, trap_plane, ramp."""
    normal = np.asarray(tuple(settings.trap_plane), dtype=np.float64)
    length = float(np.linalg.norm(normal))
    if settings.colour == 'TRAP_PLANE' and not length > 0.0:
        raise ValueError("Trap Plane (trap_plane) needs a non-zero normal")
    normal = normal / length if length > 0.0 else np.array([0.0, 0.0, 1.0])
    return {
        'gradient': (settings.gradient_scale, settings.gradient_offset,
                     float(SOURCE_CODES.get(settings.colour, 0)), 1.0 if settings.gradient_repeat else 0.0),
        'trap_point': tuple(settings.trap_point) + (0.0,),
        'trap_plane': tuple(normal) + (0.0,),
        'ramp': [c for rgba in samples(settings) for c in rgba],
    }
