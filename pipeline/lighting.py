"""Lit shading's lights as the parameter block carries them: the Suns
(direction, colour x strength, angle for the penumbra), the World's colour
(the ambient term's hue and the background) or its baked image, and its
Mist settings; read from the scene by sync/lights.py. Where the scene has
no Sun, the built-in key light (Light Direction, Ambient); where it has no
World, the built-in sky. The built-in pair gives exactly the Lit shading of
before scene lights were read. Packed by pipeline/params.py."""

import dataclasses
import math

import numpy as np

from .samples import halton

MAX_SUNS = 4  # shaders/params.glsl sun_dir[4], sun_col[4]
# The built-in key light's angular diameter: a soft but readable penumbra.
BUILTIN_ANGLE = math.radians(3.0)


@dataclasses.dataclass(frozen=True)
class Lighting:
    suns: tuple          # ((direction towards the light, rgb, tan of half the angle), ...)
    sky: tuple           # rgb of the ambient term (times Ambient)
    background: tuple    # rgb of the misses (the World's), or None: the built-in gradient
    environment: object = None  # sync/world.Bake of the World's Environment Texture, or None
    # The World's Mist Pass settings (start, depth, falloff): Blender's defaults without a World.
    mist: tuple = (5.0, 25.0, 'QUADRATIC')

    def packed(self):
        """(sun_dir[4], sun_col[4], sky, background) as the parameter block's floats."""
        dirs, cols = [], []
        for d, c, tan_half in self.suns[:MAX_SUNS]:
            dirs += list(d) + [tan_half]
            cols += list(c) + [0.0]
        pad = 4 * (MAX_SUNS - min(len(self.suns), MAX_SUNS))
        bg = list(self.background) + [1.0] if self.background is not None else [0.0, 0.0, 0.0, 0.0]
        return dirs + [0.0] * pad, cols + [0.0] * pad, list(self.sky) + [0.0], bg


    def for_sample(self, k):
        """The suns as sample k sees them: its own direction within each
        sun's disk (Halton, bases 11 and 13; sample 0 the centre), so the
        samples' mean shadow is the share of the disk in view: the penumbra."""
        if k == 0:
            return self
        u, v = halton(k, 11), halton(k, 13)
        r, phi = math.sqrt(u), 2.0 * math.pi * v  # uniform on the unit disk
        suns = []
        for d, c, tan_half in self.suns:
            d = np.asarray(d, dtype=np.float64)
            a = np.cross(d, (1.0, 0.0, 0.0) if abs(d[0]) < 0.9 else (0.0, 1.0, 0.0))
            a /= np.linalg.norm(a)
            b = np.cross(d, a)
            j = d + tan_half * r * (math.cos(phi) * a + math.sin(phi) * b)
            suns.append((tuple(j / np.linalg.norm(j)), c, tan_half))
        return dataclasses.replace(self, suns=tuple(suns))


def builtin(settings):
    """The key light of Light Direction and the white sky, weighted by
    Ambient as Lit always was: ambient + (1 - ambient) x diffuse."""
    d = np.asarray(tuple(settings.light_direction), dtype=np.float64)
    n = np.linalg.norm(d)
    d = d / n if n > 0 else np.array([0.0, 1.0, 0.0])
    k = 1.0 - settings.ambient
    return Lighting(((tuple(d), (k, k, k), math.tan(BUILTIN_ANGLE / 2)),), (1.0, 1.0, 1.0), None)


# The World's Mist Falloff as the exponent Cycles raises the mist to.
MIST_FALLOFF = {'QUADRATIC': 2.0, 'LINEAR': 1.0, 'INVERSE_QUADRATIC': 0.5}


def mist(settings, lights):
    """The block's `mist` field: the World's Mist settings (lights.mist:
    start, 1 / depth, falloff exponent) and whether the fog follows them
    (Fog from Mist)."""
    start, depth, falloff = lights.mist
    return (float(start), 1.0 / depth if depth > 0.0 else 0.0, MIST_FALLOFF[falloff],
            1.0 if settings.fog_from_mist else 0.0)



# DE Occlusion's per-sample offsets: the R2 sequence (Roberts 2018, the
# plastic number's Kronecker pair), even over any prefix of the samples,
# where a Halton base this large (the bases below 19 are taken) would
# cover only [0, k / 19) for the first 18 samples.
_R2 = (0.7548776662466927, 0.5698402909980532)


def occlusion_jitter(k):
    """Sample k's block field sample_jitter: (the taps' offset in (0, 1],
    the slope tap's in [0, 1), 0, 0); sample 0 (1, 0.5), the fixed taps of
    before (shaders/trace_lib.glsl ft_de_ao)."""
    if k == 0:
        return (1.0, 0.5, 0.0, 0.0)
    u = 1.0 - ((0.5 + k * _R2[0]) % 1.0)  # (0, 1]
    v = (0.5 + k * _R2[1]) % 1.0
    return (u, v, 0.0, 0.0)


# GGX alpha's floor: Roughness 0 is a small, bright highlight, not a
# delta no sample would find (the suns' disks are jittered per sample).
MIN_ALPHA = 0.02


def material(settings):
    """The block's material fields (base_colour, specular, rim, glow,
    emission, mirror: Reflection) from the scene's settings; the compiled switches
    (pipeline/frame_plan.py) decide which of them the shader reads."""
    def rgb(name, strength):
        c = tuple(float(x) for x in getattr(settings, name, (1.0, 1.0, 1.0)))
        return tuple(x * float(getattr(settings, strength, 0.0)) for x in c)
    rough = float(getattr(settings, "roughness", 0.5))
    return {
        'base_colour': tuple(float(x) for x in getattr(settings, "base_colour", (0.8, 0.8, 0.8))) + (0.0,),
        'specular': (float(getattr(settings, "specular", 0.5)), max(rough * rough, MIN_ALPHA),
                     float(getattr(settings, "rim_falloff", 4.0)), 0.0),
        'rim': rgb("rim_colour", "rim_strength") + (0.0,),
        'glow': rgb("glow_colour", "glow_strength") + (float(getattr(settings, "glow_steps", 100.0)),),
        'emission': rgb("emission_colour", "emission_strength") + (0.0,),
        'mirror': (float(getattr(settings, "reflection", 0.2)), 0.0, 0.0, 0.0),
    }
