"""The scene read: Blender's scene into plain data, once a frame.

read(scene) is the only code on the render path that touches
scene.fractal_tracer, bpy.data or the depsgraph: it returns the frame's
pipeline.description.Description (settings, lights and World, the baked
SDF), which the GPU side (pipeline/) takes and never a PropertyGroup. The
camera's views are sync/camera.py's. As Cycles' BlenderSync: the kernel
never sees an RNA pointer."""

from ..pipeline.description import Description
from . import bakes, lights, settings as settings_mod


def read(scene):
    """The Description of `scene` as it is now (its current frame)."""
    settings = settings_mod.snapshot(scene.fractal_tracer)
    return Description(settings=settings, lights=lights.read(scene, settings),
                       sdf_bake=bakes.stored(settings), unused_lights=lights.unused(scene, settings))
