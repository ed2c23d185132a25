"""Render every gallery view (each formula's reference views) to PNGs.

    .venv/bin/python tools/gallery.py -o docs/gallery --resolution 320 180

One image per view, named <formula group>_<view>.png, with the Final
quality preset and Lit shading, plus the view's look (its spec's VIEWS
`look`: settings an artist would touch first, judged by eye at 640x360, 16
samples; the Gallery menu sets them too; --plain leaves them out). Installs the extension from a
freshly built zip into a private Blender user folder, as tools/render.py
does.

    .venv/bin/python tools/gallery.py -o docs/gallery --resolution 640 360"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tools import session  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", default="out/gallery", help="folder for the images")
    ap.add_argument("--resolution", type=int, nargs=2, default=(320, 180), metavar=("W", "H"))
    ap.add_argument("--views", nargs="*", help="gallery keys (default: all)")
    ap.add_argument("--preset", default="Final", help="quality preset (presets/quality/NAME.py)")
    ap.add_argument("--samples", type=int, default=16, help="Render Samples")
    ap.add_argument("--plain", action="store_true", help="without the views' looks: each view's default F12")
    ap.add_argument("--user-dir", default=os.path.join(session.ROOT, "out", "blender-user"))
    args = ap.parse_args(argv)
    if min(args.resolution) <= 0:
        ap.error("--resolution must be positive")
    bpy, ft = session.start(args.user_dir, session.build_zip(os.path.join(args.user_dir, "dist")))
    keys = args.views or [v[0] for v in ft.ui.gallery.views()]
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    scene = bpy.context.scene
    scene.render.engine = 'FRACTAL_TRACER'
    scene.render.resolution_x, scene.render.resolution_y = args.resolution
    scene.render.resolution_percentage = 100
    ft.compat.set_image_format(scene.render.image_settings, 'PNG')
    for key in keys:
        bpy.ops.fractal_tracer.gallery_view(view=key, look=not args.plain)
        bpy.ops.script.execute_preset(filepath=os.path.join(session.ROOT, "presets", "quality", args.preset + ".py"),
                                      menu_idname="FRACTAL_TRACER_MT_quality_presets")
        scene.fractal_tracer.shading = 'LIT'
        scene.fractal_tracer.render_samples = args.samples
        scene.render.filepath = os.path.join(out, key.replace("/", "_") + ".png")
        t0 = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        print("%-40s %.2f s" % (key, time.perf_counter() - t0))


if __name__ == "__main__":
    main()
