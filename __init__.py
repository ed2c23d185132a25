"""Fractal Tracer: a GPU render engine that sphere-traces 3D fractals.

Registers its modules in a fixed order and unregisters them in reverse.
Registration errors are not hidden: they reach Blender's add-on manager."""

import bpy

from . import compat  # noqa: F401  (the version shims, as ft.compat for tools and tests)
from .engine import handlers, properties, render_engine
from .pipeline import gpu_resources
from .sync import world
from .ui import browser, fly, frag_import, operators, panels

_MODULES = (properties, handlers, render_engine, operators, fly, frag_import, browser, panels)


def register():
    for module in _MODULES:
        for cls in module.classes:
            bpy.utils.register_class(cls)
        if hasattr(module, "register"):
            module.register()


def unregister():
    for module in reversed(_MODULES):
        if hasattr(module, "unregister"):
            module.unregister()
        for cls in reversed(module.classes):
            bpy.utils.unregister_class(cls)
    gpu_resources.free()
    world.free()  # the World's bakes and pixel digests go with the add-on too
