"""Render every gallery view (each formula's reference views) to PNGs.

    .venv/bin/python tools/gallery.py -o docs/gallery --resolution 320 180

One image per view, named <formula group>_<view>.png, with the Final
quality preset and Lit shading, plus the view's look below (LOOKS: settings
an artist would touch first, judged by eye at 640x360, 16 samples; --plain
leaves them out: each view's default F12). Installs the extension from a
freshly built zip into a private Blender user folder, as tools/render.py
does.

    .venv/bin/python tools/gallery.py -o docs/gallery --resolution 640 360"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tools import session  # noqa: E402


# Per view, the settings on top of the Final preset and Lit (their reasons
# in docs/pictures.md, "The gallery"). The halls of pillars fill the frame
# to the view distance: without fog nothing says what is near, and the
# built-in key light from behind the camera casts no shadow it can see.
_SIDE_LIGHT = (0.9, 0.35, -0.25)
_TOP_LIGHT = (0.3, 0.9, -0.3)
LOOKS = {
    "hall_of_pillars/default": dict(light_direction=_SIDE_LIGHT, fog_density=0.01),
    "hall_of_pillars/large_hall": dict(light_direction=_SIDE_LIGHT, fog_density=0.0005),
    "hall_of_pillars/bottleneck_corridor": dict(light_direction=_TOP_LIGHT, fog_density=0.005),
    "hall_of_pillars/intricate_geometry": dict(light_direction=(0.9, 0.35, 0.25), fog_density=0.004),
    "hall_of_pillars/parameter_animation_room": dict(light_direction=_TOP_LIGHT, fog_density=0.0005),
    # Inside the box's corner every ray takes hundreds of steps: the seed's
    # step occlusion (Ambient Occlusion) turned the frame black.
    "mandelbox/corner": dict(ao_strength=0.0),
    "pseudo_kleinian/gallery": dict(fog_density=0.3),
    "pseudo_kleinian/arches": dict(fog_density=0.3),
    # Dust: the glow gives the sparse set a body.
    "sierpinski/overview": dict(use_glow=True, glow_strength=0.8, glow_steps=60.0),
    "sierpinski/kaleidoscope": dict(use_glow=True, glow_strength=0.8, glow_steps=60.0),
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", default="out/gallery", help="folder for the images")
    ap.add_argument("--resolution", type=int, nargs=2, default=(320, 180), metavar=("W", "H"))
    ap.add_argument("--views", nargs="*", help="gallery keys (default: all)")
    ap.add_argument("--preset", default="Final", help="quality preset (presets/quality/NAME.py)")
    ap.add_argument("--samples", type=int, default=16, help="Render Samples")
    ap.add_argument("--plain", action="store_true", help="without the views' LOOKS: each view's default F12")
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
        bpy.ops.fractal_tracer.gallery_view(view=key)
        bpy.ops.script.execute_preset(filepath=os.path.join(session.ROOT, "presets", "quality", args.preset + ".py"),
                                      menu_idname="FRACTAL_TRACER_MT_quality_presets")
        scene.fractal_tracer.shading = 'LIT'
        scene.fractal_tracer.render_samples = args.samples
        # Every look's settings back to their defaults first: a view's look
        # must not carry over to the next view.
        s = scene.fractal_tracer
        for name in {n for look in LOOKS.values() for n in look}:
            prop = s.bl_rna.properties[name]
            setattr(s, name, tuple(prop.default_array) if getattr(prop, "is_array", False) else prop.default)
        for name, value in ({} if args.plain else LOOKS.get(key, {})).items():
            setattr(s, name, value)
        scene.render.filepath = os.path.join(out, key.replace("/", "_") + ".png")
        t0 = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        print("%-40s %.2f s" % (key, time.perf_counter() - t0))


if __name__ == "__main__":
    main()
