"""Everything that differs between the Blender versions we support (4.2 LTS,
4.5 LTS, 5.0), in one place: image format settings, the bundled Python
modules and their names. Callers ask here instead of testing versions."""

import bpy

VERSION = bpy.app.version


def set_image_format(image_settings, file_format):
    """Set a render output format. Blender 5.0 groups formats by media type
    (an image, a multilayer EXR, a video) and refuses a format of another
    media type; earlier versions have no media type."""
    if hasattr(image_settings, "media_type"):
        image_settings.media_type = 'MULTI_LAYER_IMAGE' if file_format == 'OPEN_EXR_MULTILAYER' else 'IMAGE'
    image_settings.file_format = file_format


def world_uses_nodes(world):
    """Whether a World's colour comes from its node tree: always from 5.0
    (World.use_nodes is deprecated there), else as the World says."""
    if VERSION >= (5, 0, 0):
        return world.node_tree is not None
    return bool(world.use_nodes) and world.node_tree is not None


def _expose():
    if hasattr(bpy.utils, "expose_bundled_modules"):
        bpy.utils.expose_bundled_modules()


def openvdb():
    """Blender's OpenVDB Python module: `openvdb` (4.4 and later), `pyopenvdb`
    (4.1-4.3), or None where this Blender has none (the 4.2 Python-module
    build)."""
    _expose()
    try:
        import openvdb as module
        return module
    except ImportError:
        pass
    try:
        import pyopenvdb as module
        return module
    except ImportError:
        return None


def openvdb_missing_reason():
    """Why baked SDFs are unavailable here, for the panel; None if they work."""
    if openvdb() is not None:
        return None
    return ("this Blender %d.%d has no OpenVDB Python module (the bpy 4.2 wheel lacks it): "
            "SDF bake and load need Blender 4.3+ or the full Blender 4.2" % VERSION[:2])


def openimageio():
    """Blender's bundled OpenImageIO Python module, or None."""
    _expose()
    try:
        import OpenImageIO as module
        return module
    except ImportError:
        return None


def fcurves(id_data):
    """The F-curves animating an ID, on Blender 4.2 (action.fcurves) and on
    4.4+ layered actions (the channel bag of the assigned slot)."""
    ad = id_data.animation_data
    if ad is None or ad.action is None:
        return []
    action = ad.action
    slot = getattr(ad, "action_slot", None)
    if slot is not None and hasattr(action, "layers"):
        from bpy_extras import anim_utils
        bag = anim_utils.action_get_channelbag_for_slot(action, slot)
        return list(bag.fcurves) if bag is not None else []
    return list(action.fcurves)
