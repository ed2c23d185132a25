"""App handlers (one place for them, as BlendLuxCore's handlers/)."""

import bpy
from bpy.app.handlers import persistent


@persistent
def load_post(_filepath):
    # A .blend that traces with a baked SDF: read the bake now (its
    # settings changed without an update), not in the first frame drawn.
    from ..sync import bakes
    bakes.sync_bakes(bpy.data.scenes)


classes = ()


def register():
    bpy.app.handlers.load_post.append(load_post)


def unregister():
    if load_post in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(load_post)
