"""Rendering through Blender and reading the result back from a real
multilayer EXR (OpenImageIO, bundled with Blender)."""

import os

import bpy
import numpy as np


def read_exr_passes(path):
    """{pass name: (H, W, C) float32}, top row first, from a multilayer EXR."""
    bpy.utils.expose_bundled_modules()
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise IOError("cannot open %s: %s" % (path, oiio.geterror()))
    out = {}
    try:
        sub = 0
        while inp.seek_subimage(sub, 0):
            names = inp.spec().channelnames
            px = inp.read_image("float")
            for i, name in enumerate(names):
                parts = name.split(".")
                pass_name = parts[-2] if len(parts) >= 2 else name
                out.setdefault(pass_name, []).append(px[..., i])
            sub += 1
    finally:
        inp.close()
    return {k: np.stack(v, axis=-1) for k, v in out.items()}


def render_passes(scene, name="frame"):
    """Render the scene (F12 path, write_still) to a 32-bit multilayer EXR
    and read every pass back."""
    s = scene.render.image_settings
    s.media_type = 'MULTI_LAYER_IMAGE'
    s.file_format = 'OPEN_EXR_MULTILAYER'
    s.color_depth = '32'
    s.exr_codec = 'ZIP'
    base = os.path.dirname(bpy.path.abspath(scene.render.filepath)) or "."
    path = os.path.join(base, name + ".exr")
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True, scene=scene.name)
    return read_exr_passes(path)


def hit_mask(passes):
    return passes["Depth"][..., 0] < 1e9
