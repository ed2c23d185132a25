"""What the GPU side draws: a frame's scene as plain, immutable data.

sync/ reads Blender's scene into a Description once a frame (and once a
viewport redraw); pipeline/ takes that and never a PropertyGroup, bpy.data
or the depsgraph, so the core, the rounds and the cache run, read and test
from data a test builds (tests/test_description.py)."""

import dataclasses


class Settings:
    """Frozen attribute access to the values of scene.fractal_tracer.

    replace(**changes) gives a copy with some values changed (a sample
    without the temporal cache, the reference without acceleration); a
    name the group does not have is refused, so a typo cannot pass. The
    values are the instance's own __dict__: each read is a plain attribute
    lookup, cheaper than the RNA read it replaces."""

    def __init__(self, values):
        object.__setattr__(self, '__dict__', dict(values))

    def __getattr__(self, name):  # only for a name it does not have
        raise AttributeError("Fractal Tracer settings have no %r" % name)

    def __setattr__(self, name, value):
        raise AttributeError("a frame's settings are read-only: use replace(%s=...)" % name)

    def __delattr__(self, name):
        raise AttributeError("a frame's settings are read-only")

    def __eq__(self, other):
        return isinstance(other, Settings) and self.__dict__ == other.__dict__

    __hash__ = None

    def __repr__(self):
        return "Settings(%d values, fractal %r)" % (len(self.__dict__), self.__dict__.get('fractal'))

    def replace(self, **changes):
        unknown = set(changes) - set(self.__dict__)
        if unknown:
            raise AttributeError("Fractal Tracer settings have no %s" % ", ".join(sorted(unknown)))
        values = dict(self.__dict__)
        values.update(changes)
        return Settings(values)

    def as_dict(self):
        return dict(self.__dict__)


@dataclasses.dataclass(frozen=True)
class Description:
    """A frame's scene as the GPU side reads it.

    settings: the Settings of scene.fractal_tracer (the formula and its
      values, quality rules, accelerations, material, samples);
    lights: pipeline.lighting.Lighting: the Suns, the World's colour or its
      baked Environment Texture, and its Mist settings;
    sdf_bake: the baked SDF read for Acceleration's SDF File (sdf.grid's
      stored entry, or None: not loaded), whether or not it still matches;
    unused_lights: the scene's lights Lit shading leaves out, as one
      warning line, or ""."""

    settings: Settings
    lights: object
    sdf_bake: object = None
    unused_lights: str = ""

    def replace(self, **changes):
        """The same scene with some settings changed (Settings.replace)."""
        return dataclasses.replace(self, settings=self.settings.replace(**changes))
