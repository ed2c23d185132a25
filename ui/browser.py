"""The formula browser: a thumbnail grid (template_icon_view) of the
formulas, by family, with a search field, above the Fractal panel's menu.

The thumbnails are the engine's own pictures, shipped as small PNGs in
data/thumbnails (tools/thumbnails.py renders them); a formula without one
(a user's own, an imported .frag) shows its name over a blank icon. The
browser's state (family, search) is the window's, not the scene's: it is
never saved in a .blend, and picking a thumbnail sets the scene's Fractal
(undoable, keyable as before)."""

import os

import bpy
from bpy.props import EnumProperty, PointerProperty, StringProperty

from .. import fractals

THUMBNAILS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data", "thumbnails")
ALL = 'ALL'

_previews = None  # bpy.utils.previews collection: formula id -> its thumbnail's icon
# Blender keeps only pointers to an enum callback's strings: the last lists
# made are kept here, so they outlive the draw that asked for them.
_keep = {}


def thumbnail_path(fid):
    return os.path.join(THUMBNAILS, fid.lower() + ".png")


def icon_of(fid):
    """The icon id of a formula's thumbnail, or 0 (none shipped)."""
    if _previews is None:
        return 0
    if fid not in _previews:
        path = thumbnail_path(fid)
        if not os.path.isfile(path):
            return 0
        _previews.load(fid, path, 'IMAGE')
    return _previews[fid].icon_id


def families():
    """The families the registry's formulas come in, FAMILIES' order first."""
    found = {f.family for f in fractals.registry()}
    return [f for f in fractals.FAMILIES if f in found] + sorted(found - set(fractals.FAMILIES))


def shown(family, search):
    """The formulas the browser shows for a family (or ALL) and a search text
    (each word in the label or the description, any case)."""
    words = search.lower().split()
    out = []
    for f in fractals.registry():
        if family != ALL and f.family != family:
            continue
        text = (f.label + " " + f.description + " " + f.family).lower()
        if all(w in text for w in words):
            out.append(f)
    return out


def _family_items(_self, _context):
    items = [(ALL, "All Families", "Every formula")] + [(f, f, "The %s" % f) for f in families()]
    _keep['families'] = items
    return items


def _formula_items(self, _context):
    items = [(f.id, f.label, f.description, icon_of(f.id), fractals.enum_number(f.id))
             for f in shown(self.family, self.search)]
    _keep['formulas'] = items
    return items


def _get_formula(_self):
    scene = bpy.context.scene
    return fractals.enum_number(scene.fractal_tracer.fractal) if scene is not None else 0


def _set_formula(self, value):
    for f in fractals.registry():
        if fractals.enum_number(f.id) == value:
            bpy.context.scene.fractal_tracer.fractal = f.id
            return


class FractalTracerBrowser(bpy.types.PropertyGroup):
    family: EnumProperty(name="Family", items=_family_items, options=set(),
                         description="Show the formulas of one family")
    search: StringProperty(name="Search", default="", options={'TEXTEDIT_UPDATE'},
                           description="Show the formulas whose name or description holds these words")
    formula: EnumProperty(name="Formula", items=_formula_items, get=_get_formula, set=_set_formula,
                          options=set(), description="The formula drawn: pick a picture")


def available():
    """Blender 4.2 (as the bpy 4.2.23 module) crashes at exit once a
    property group with an enum callback is registered: there the Fractal
    panel keeps its menu alone (4.3's real UI and 4.5+ have the browser)."""
    return bpy.app.version >= (4, 3, 0)


def draw(layout, context):
    """The browser's rows, for the Fractal panel (nothing where not available())."""
    browser = getattr(context.window_manager, "fractal_tracer_browser", None)
    if browser is None:
        return
    row = layout.row(align=True)
    row.prop(browser, "family", text="")
    row.prop(browser, "search", text="", icon='VIEWZOOM')
    if not shown(browser.family, browser.search):
        layout.label(text="No formula matches", icon='INFO')
        return
    layout.template_icon_view(browser, "formula", show_labels=True, scale=5.0, scale_popup=4.0)


# Registered by the add-on's register(), then register(), where available().
classes = (FractalTracerBrowser,) if available() else ()


def register():
    global _previews
    if not available():
        return
    import bpy.utils.previews
    _previews = bpy.utils.previews.new()
    bpy.types.WindowManager.fractal_tracer_browser = PointerProperty(type=FractalTracerBrowser)


def unregister():
    global _previews
    if hasattr(bpy.types.WindowManager, "fractal_tracer_browser"):
        del bpy.types.WindowManager.fractal_tracer_browser
    if _previews is not None:
        bpy.utils.previews.remove(_previews)
        _previews = None
    _keep.clear()
