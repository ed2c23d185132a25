"""What each picture term costs: Lit shading with every term off, then each
term on alone (Shadows, DE Occlusion, fog, orbit-trap colour, the AO /
Shadow / Mist passes' image, the material's Base Colour, Specular, Rim,
Glow, Emission and Reflection), then all of them, side by side in one run.

    .venv/bin/python -m bench terms --resolution 1280 720
    .venv/bin/python -m bench terms --views mandelbulb/default --batch 8

Each row: GPU time per trace (median of --frames, --batch traces before each
fence: the GPU's work) and DE evaluations per pixel (trace and shading), with
the ratio to the all-off row of its view. Depth of field costs through its
samples, not one trace: its rows are whole F12 renders of --dof-samples
samples, wall time, lens off and on (the rays leave a point of the aperture
instead of the eye, so the same frame marches other paths). Writes CSV."""

import argparse
import time

import measure

# (name, settings on top of the all-off Lit frame, light passes on)
TERMS = (
    ("off", {}, False),
    ("shadows", {"soft_shadows": True}, False),
    ("occlusion", {"de_ao": True}, False),
    ("fog", {"fog_density": 0.05}, False),
    ("orbit_trap", {"colour": 'TRAP_POINT'}, False),
    ("light_passes", {}, True),
    ("base_colour", {"colour": 'BASE'}, False),
    ("specular", {"use_specular": True}, False),
    ("rim", {"use_rim": True}, False),
    ("glow", {"use_glow": True}, False),
    ("emission", {"use_emission": True}, False),
    ("reflection", {"use_reflection": True}, False),
    ("all", {"soft_shadows": True, "de_ao": True, "fog_density": 0.05, "colour": 'TRAP_POINT',
             "use_specular": True, "use_rim": True, "use_glow": True, "use_emission": True,
             "use_reflection": True}, True),
)
OFF = {"soft_shadows": False, "de_ao": False, "fog_density": 0.0, "fog_from_mist": False, "colour": 'FORMULA',
       "use_specular": False, "use_rim": False, "use_glow": False, "use_emission": False,
       "use_reflection": False}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "terms.csv", frames=5, batch=1)
    ap.add_argument("--dof-samples", type=int, default=8, help="samples of the depth-of-field renders (0: none)")
    args = ap.parse_args(argv)
    measure.check_common(ap, args)
    bpy, ft, scene, folder = measure.start("ft-terms-")
    measure.init_gpu(bpy, scene)
    reg = ft.fractals.registry()
    views = args.views or [f.view_keys()[0] for f in reg if f.is_3d and f.view_keys()]
    vl = scene.view_layers[0]
    rows = []
    print("%-30s %-13s %9s %7s %9s %7s %9s %7s" % ("view", "term", "ms", "x off", "DE/px", "x off", "warp DE", "x off"))
    for key in views:
        bpy.ops.fractal_tracer.gallery_view(view=key)
        scene.render.resolution_x, scene.render.resolution_y = args.resolution
        scene.render.resolution_percentage = 100
        s = scene.fractal_tracer
        s.shading = 'LIT'
        base = None
        for name, on, light in TERMS:
            for k, v in dict(OFF, **on).items():
                setattr(s, k, v)
            vl.use_pass_ambient_occlusion = vl.use_pass_mist = light
            _lo, ms, _hi, stats, passes = measure.fenced(bpy, ft, scene, 1, args.frames, folder, args.batch)
            warp = ft.pipeline.metrics.warp_de(passes["info"][..., 0])
            base = base or (ms, stats.mean_evaluations, warp)
            rows.append(dict(view=key, term=name, ms=round(ms, 4), ms_ratio=round(ms / base[0], 3),
                             de_per_px=round(stats.mean_evaluations, 2),
                             de_ratio=round(stats.mean_evaluations / base[1], 3), warp_de=round(warp, 2),
                             warp_ratio=round(warp / base[2], 3), samples=1, timing="gpu_fenced",
                             batch=args.batch, width=args.resolution[0], height=args.resolution[1],
                             renderer=measure.renderer()))
            print("%-30s %-13s %9.3f %7.2f %9.1f %7.2f %9.1f %7.2f" % (
                key, name, ms, ms / base[0], stats.mean_evaluations, stats.mean_evaluations / base[1], warp,
                warp / base[2]), flush=True)
        vl.use_pass_ambient_occlusion = vl.use_pass_mist = False
        for k, v in OFF.items():
            setattr(s, k, v)
        if args.dof_samples:
            rows += _dof_rows(bpy, scene, key, args)
    measure.write_csv(args.csv, rows)
    print("renderer: %s\nwrote %s" % (measure.renderer(), args.csv))


def _dof_rows(bpy, scene, key, args):
    """Whole renders of --dof-samples samples, the lens off and on (focused
    on the view's centre of interest: the point the camera looks at, at the
    fractal's bounding distance)."""
    dof = scene.camera.data.dof
    s = scene.fractal_tracer
    s.render_samples = args.dof_samples
    eye = scene.camera.matrix_world.translation
    out, base = [], None
    for name, use in (("samples", False), ("samples_dof", True)):
        dof.use_dof = use
        dof.focus_object = None
        dof.focus_distance = max(eye.length, 1e-3)
        dof.aperture_fstop = 0.5
        bpy.ops.render.render()  # compile the variants and warm up
        t0 = time.perf_counter()
        bpy.ops.render.render()
        secs = time.perf_counter() - t0
        base = base or secs
        out.append(dict(view=key, term=name, ms=round(secs * 1000.0, 2), ms_ratio=round(secs / base, 3),
                        de_per_px="", de_ratio="", samples=args.dof_samples, timing="render_wall", batch=1,
                        width=args.resolution[0], height=args.resolution[1], renderer=measure.renderer()))
        print("%-30s %-13s %9.1f %7.2f   (%d samples, whole render, wall)" % (key, name, secs * 1000.0,
                                                                             secs / base, args.dof_samples),
              flush=True)
    dof.use_dof = False
    s.render_samples = 1
    return out


if __name__ == "__main__":
    main()
