"""The baked SDFs the scenes trace with, read from their files: when
Acceleration or SDF File change, after a .blend loads, by the Bake and Load
operators and at a render job's start. A frame only looks its bake up
(sync.read: no file I/O while drawing)."""

import os

from .. import fractals


def path_of(settings):
    """The absolute path of a scene's SDF File (Blender's // relative paths resolved)."""
    import bpy
    return os.path.abspath(bpy.path.abspath(settings.sdf_filepath))


def sync_bakes(scenes, reload=()):
    """Read the bake each scene traces with into memory (file I/O, once per
    path, or again for the paths in reload) and evict the bakes no scene
    uses."""
    from ..sdf import grid
    reload = {os.path.abspath(p) for p in reload}
    keep = set()
    for scene in scenes:
        s = scene.fractal_tracer
        if s.acceleration != 'SDF' or not fractals.registry().of(s).is_3d:
            continue
        path = path_of(s)
        keep.add(path)
        if path in reload or grid.stored(path) is None:
            grid.load(path)
    grid.evict(keep)


def stored(settings):
    """The bake read for a scene's SDF File (sdf.grid's entry), or None."""
    if settings.acceleration != 'SDF':
        return None
    from ..sdf import grid
    return grid.stored(path_of(settings))
