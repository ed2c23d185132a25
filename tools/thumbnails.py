"""Render the formula browser's thumbnails with the engine itself: each
formula's picture (its first own view, else its first) with its look, the
Final preset, Lit shading and 16 samples, as a small PNG in
data/thumbnails/<formula id>.png (shipped with the extension; the browser
falls back to the formula's name where a formula has none, as a user's own).

    .venv/bin/python tools/thumbnails.py                 # every formula
    .venv/bin/python tools/thumbnails.py --formulas MENGER --size 96"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tools import session  # noqa: E402

SIZE = 96
FOLDER = os.path.join(session.ROOT, "data", "thumbnails")


def thumbnail_view(formula):
    """The gallery key a formula's thumbnail shows, or None (no views)."""
    own = [k for k, v in zip(formula.view_keys(), formula.views) if not v.get("report")]
    keys = own or formula.view_keys()
    return keys[0] if keys else None


def render(bpy, ft, formula, path, size=SIZE, samples=16):
    """One thumbnail of `formula` to `path`, in a new empty scene: no
    startup Point light (not used, and warned), the built-in sky, Blender's
    default view transform."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'FRACTAL_TRACER'
    scene.render.resolution_x = scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    ft.compat.set_image_format(scene.render.image_settings, 'PNG')
    scene.render.image_settings.color_mode = 'RGB'
    scene.render.image_settings.compression = 100
    bpy.ops.fractal_tracer.gallery_view(view=thumbnail_view(formula), look=True)
    bpy.ops.script.execute_preset(filepath=os.path.join(session.ROOT, "presets", "quality", "Final.py"),
                                  menu_idname="FRACTAL_TRACER_MT_quality_presets")
    scene.fractal_tracer.shading = 'LIT'
    scene.fractal_tracer.render_samples = samples
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--formulas", nargs="*", help="formula IDs (default: every one with a view)")
    ap.add_argument("--size", type=int, default=SIZE, help="width and height in pixels")
    ap.add_argument("-o", "--output", default=FOLDER, help="folder for the PNGs")
    ap.add_argument("--user-dir", default=os.path.join(session.ROOT, "out", "blender-user"))
    args = ap.parse_args(argv)
    if args.size <= 0:
        ap.error("--size must be positive")
    bpy, ft = session.start(args.user_dir, session.build_zip(os.path.join(args.user_dir, "dist")))
    reg = ft.fractals.registry()
    unknown = set(args.formulas or ()) - set(reg.ids())
    if unknown:
        ap.error("unknown formulas: %s (known: %s)" % (", ".join(sorted(unknown)), ", ".join(reg.ids())))
    os.makedirs(args.output, exist_ok=True)
    for f in reg:
        if (args.formulas and f.id not in args.formulas) or thumbnail_view(f) is None:
            continue
        path = os.path.join(os.path.abspath(args.output), f.id.lower() + ".png")
        render(bpy, ft, f, path, args.size)
        print("%-20s %s %d bytes" % (f.id, thumbnail_view(f), os.path.getsize(path)))


if __name__ == "__main__":
    main()
