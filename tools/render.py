"""Render a scene headless to an image: the main job.

    .venv/bin/python tools/render.py -o out/mandelbulb.png

Without --blend it renders the default scene: the Mandelbulb at the MSc
report's default view (any gallery view with --view). Installs the extension
from a freshly built zip into a private Blender user folder (out/blender-user)
first, as a user would. Bad arguments are refused before Blender starts (one
line each, exit 2); a render that fails exits 1 with Blender's message."""

import argparse
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from tools import session  # noqa: E402

FORMATS = {".png": 'PNG', ".jpg": 'JPEG', ".jpeg": 'JPEG', ".exr": 'OPEN_EXR_MULTILAYER'}


def _writable_folder(path):
    """The nearest existing folder above path is writable (the missing ones
    will be made), and nothing on the way is a file."""
    folder = os.path.dirname(os.path.abspath(path))
    while not os.path.exists(folder):
        folder = os.path.dirname(folder)
    return os.path.isdir(folder) and os.access(folder, os.W_OK | os.X_OK)


def check(args):
    """The arguments' errors, one line each (empty: all good)."""
    errors = []
    w, h = args.resolution
    if w <= 0 or h <= 0:
        errors.append("--resolution must be positive, got %d %d" % (w, h))
    if args.samples is not None and not 1 <= args.samples <= 4096:
        errors.append("--samples must be 1 to 4096, got %d" % args.samples)
    if args.frames and args.frames[0] > args.frames[1]:
        errors.append("--frames START END needs START <= END, got %d %d" % tuple(args.frames))
    ext = os.path.splitext(args.output)[1].lower()
    if ext not in FORMATS:
        errors.append("--output %s: unsupported image type %r (use .png, .jpg or .exr)" % (args.output, ext))
    out_dir = os.path.dirname(os.path.abspath(args.output))
    if os.path.isfile(out_dir):
        errors.append("--output %s: %s is a file, not a folder" % (args.output, out_dir))
    elif not _writable_folder(args.output):
        errors.append("--output %s: the folder %s cannot be written" % (args.output, out_dir))
    if args.blend and not os.path.isfile(args.blend):
        errors.append("--blend %s: no such file" % args.blend)
    if not args.blend:
        import fractals  # the pure registry: the views without starting Blender
        keys = fractals.scan().view_keys()
        if args.view not in keys:
            errors.append("--view %s: no such gallery view (have: %s)" % (args.view, ", ".join(keys)))
    return errors


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", default="out/mandelbulb.png", help="image file (.png, .exr, .jpg)")
    ap.add_argument("--blend", help="render this .blend instead of the default scene")
    ap.add_argument("--view", default="mandelbulb/default", help="gallery view of the default scene")
    ap.add_argument("--resolution", type=int, nargs=2, default=(1280, 720), metavar=("W", "H"))
    ap.add_argument("--shading", choices=("SEED", "LIT", "HEATMAP"), default="LIT")
    ap.add_argument("--colour", choices=("FORMULA", "TRAP_POINT", "TRAP_PLANE", "TRAP_ORIGIN", "ITERATIONS"),
                    default=None, help="surface colour: the formula's, or an orbit trap through a new gradient")
    ap.add_argument("--samples", type=int, default=None,
                    help="Render Samples (anti-aliasing, depth of field); default: the scene's (16 in a new one)")
    ap.add_argument("--frames", type=int, nargs=2, metavar=("START", "END"),
                    help="render this frame range as an animation (like blender -b -s START -e END -a); "
                         "the output path may hold #### for the frame number")
    ap.add_argument("--user-dir", default=os.path.join(session.ROOT, "out", "blender-user"),
                    help="Blender user folder to install the extension into")
    args = ap.parse_args(argv)
    errors = check(args)
    if errors:
        for e in errors:
            print("%s: error: %s" % (ap.prog, e), file=sys.stderr)
        return 2

    bpy, module = session.start(args.user_dir, session.build_zip(os.path.join(args.user_dir, "dist")))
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

    if args.samples is not None:
        scene.fractal_tracer.render_samples = args.samples
    if args.colour is not None:
        if args.colour != 'FORMULA' and scene.fractal_tracer.gradient is None:
            bpy.ops.fractal_tracer.new_gradient()
        scene.fractal_tracer.colour = args.colour

    out = os.path.abspath(args.output)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    module.compat.set_image_format(scene.render.image_settings, FORMATS[os.path.splitext(out)[1].lower()])
    scene.render.filepath = out
    t0 = time.perf_counter()
    try:
        if args.frames:
            scene.frame_start, scene.frame_end = args.frames
            bpy.ops.render.render(animation=True)
        else:
            bpy.ops.render.render(write_still=True)
    except RuntimeError as ex:
        print("%s: render failed: %s" % (ap.prog, str(ex).strip().replace("\n", " ")), file=sys.stderr)
        return 1
    print("rendered %s (%dx%d) in %.2f s" % (out, scene.render.resolution_x, scene.render.resolution_y,
                                             time.perf_counter() - t0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
