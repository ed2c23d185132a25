"""Render a scene headless to an image: the main job.

    .venv/bin/python tools/render.py -o out/mandelbulb.png

Without --blend it renders the default scene: the Mandelbulb at the seed's
default view. Installs the extension from a freshly built zip into a private
Blender user folder (out/blender-user) first, as a user would."""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tools import session  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", default="out/mandelbulb.png", help="image file (.png, .exr, .jpg)")
    ap.add_argument("--blend", help="render this .blend instead of the default scene")
    ap.add_argument("--view", default="mandelbulb/default", help="seed view of the default scene")
    ap.add_argument("--resolution", type=int, nargs=2, default=(1280, 720), metavar=("W", "H"))
    ap.add_argument("--shading", choices=("SEED", "LIT", "HEATMAP"), default="LIT")
    ap.add_argument("--frames", type=int, nargs=2, metavar=("START", "END"),
                    help="render this frame range as an animation (like blender -b -s START -e END -a); "
                         "the output path may hold #### for the frame number")
    ap.add_argument("--user-dir", default=os.path.join(session.ROOT, "out", "blender-user"),
                    help="Blender user folder to install the extension into")
    args = ap.parse_args(argv)

    bpy, _module = session.start(args.user_dir, session.build_zip(os.path.join(args.user_dir, "dist")))
    if args.blend:
        bpy.ops.wm.open_mainfile(filepath=os.path.abspath(args.blend))
        scene = bpy.context.scene
        scene.render.engine = 'FRACTAL_TRACER'
    else:
        scene = bpy.context.scene
        scene.render.engine = 'FRACTAL_TRACER'
        bpy.ops.fractal_tracer.gallery_view(view=args.view)
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
        scene.fractal_tracer.shading = args.shading

    out = os.path.abspath(args.output)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    ext = os.path.splitext(out)[1].lower()
    fmt = {".png": 'PNG', ".jpg": 'JPEG', ".jpeg": 'JPEG', ".exr": 'OPEN_EXR_MULTILAYER'}.get(ext)
    if fmt is None:
        ap.error("unsupported image type %r (use .png, .jpg or .exr)" % ext)
    _module.compat.set_image_format(scene.render.image_settings, fmt)
    scene.render.filepath = out
    t0 = time.perf_counter()
    if args.frames:
        scene.frame_start, scene.frame_end = args.frames
        bpy.ops.render.render(animation=True)
    else:
        bpy.ops.render.render(write_still=True)
    print("rendered %s (%dx%d) in %.2f s" % (out, scene.render.resolution_x, scene.render.resolution_y,
                                             time.perf_counter() - t0))


if __name__ == "__main__":
    main()
