"""Accuracy against a converged float64 reference: what each quality preset
(and Refine Steps) gets wrong, beside what it costs.

    .venv/bin/python -m bench accuracy --resolution 96 54 --candidates Draft Preview Final "MSc Report" \\
        --refine 0 8 16

For each view the float64 numpy trace of the formula's spec DE (the MSc
report's loop, absolute epsilon 1e-5, 5000 steps, no float32 anywhere) is
the converged surface; each candidate renders through the engine and is
measured against it: hit/miss flips, the share of pixels both hit whose ray
distance lies within one pixel footprint of the converged one, and the 99th
percentile of that error in footprints; and against the converged GPU
render (the Reference preset, Lit shading): PSNR of Combined and the angle
between normals. DE evaluations per pixel are
hardware independent; times only mean something from a GPU (views bench)."""

import argparse

import numpy as np

import measure


def camera_rays(view, width, height):
    """The gallery camera's rays: origin and (width x height, 3) unit
    directions, top row first."""
    f = np.asarray(view["front"], float)
    f /= np.linalg.norm(f)
    up = np.asarray(view.get("up", (0.0, 1.0, 0.0)), float)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * (width / height) * 0.5
    y = -((np.arange(height) + 0.5) / height * 2 - 1) * 0.5
    X, Y = np.meshgrid(x, y)
    d = f + X[..., None] * r + Y[..., None] * u
    return np.asarray(view["eye"], float), (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)


def float64_trace(formula, values, view, width, height, view_distance, epsilon=1e-5, max_steps=5000):
    """(t, hit) per pixel, top row first: the converged reference."""
    de = formula.cpu_de(values)
    o, d = camera_rays(view, width, height)
    t = np.zeros(len(d))
    hit = np.zeros(len(d), bool)
    active = np.ones(len(d), bool)
    for _ in range(max_steps):
        idx = np.nonzero(active)[0]
        if not len(idx):
            break
        dist = de(o + d[idx] * t[idx, None])
        # An absolute epsilon: one relative to the footprint (1e-3 of it)
        # was tried and lost a quarter of the Mandelbulb bottleneck view's
        # hits (0.84 -> 0.63 of its pixels: out of 5000 steps, or through a
        # surface its estimate, no strict bound at 4 iterations, oversteps).
        h = dist < epsilon
        t[idx] += dist
        hit[idx[h]] = True
        active[idx[h | (t[idx] >= view_distance)]] = False
    # The converged surface's normal at each hit, by central differences at
    # half a footprint (the scale a pixel sees), for the grazing measure.
    cos = np.ones(len(d))
    idx = np.nonzero(hit)[0]
    if len(idx):
        p = o + d[idx] * t[idx, None]
        h = np.maximum(0.5 * t[idx] / height, 1e-7)[:, None]
        g = np.stack([de(p + h * e) - de(p - h * e) for e in np.eye(3)], axis=1)
        n = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-300)
        cos[idx] = np.abs(np.sum(n * d[idx], axis=1))
    return t.reshape(height, width), hit.reshape(height, width), cos.reshape(height, width)


def image_measures(ref, passes):
    """Against the converged Reference render with the same (Lit) shading:
    PSNR of Combined, and the angle between normals where both hit
    (degrees, mean and 99th percentile)."""
    a, b = np.clip(ref["colour"][..., :3], 0, 1), np.clip(passes["colour"][..., :3], 0, 1)
    mse = float(np.mean((a - b) ** 2))
    both = (ref["info"][..., 2] > 0) & (passes["info"][..., 2] > 0)
    cos = np.clip(np.sum(ref["geom"][..., :3] * passes["geom"][..., :3], axis=-1), -1.0, 1.0)[both]
    angle = np.degrees(np.arccos(cos)) if cos.size else np.zeros(1)
    return dict(psnr=float("inf") if mse == 0 else 10.0 * np.log10(1.0 / mse),
                normal_mean_deg=float(angle.mean()), normal_p99_deg=float(np.percentile(angle, 99)))


def measures(t_ref, hit_ref, cos_ref, info, footprint):
    """Flips, share within one footprint in depth along the ray, p99 of that
    error in footprints, and the share whose hit point lies within one
    footprint of the converged surface (the depth error times the cosine
    between ray and normal): a grazing pixel sees the surface over a depth
    range of a footprint / cosine, so its depth can be off by more than a
    footprint along the ray while the point is on the surface it shows
    (info: the engine's pass, bottom row first)."""
    info = info[::-1]
    hit = info[..., 2] > 0
    t = info[..., 1]
    both = hit & hit_ref
    err = np.abs(t - t_ref)[both] / np.maximum(t_ref[both] * footprint, 1e-9)
    return dict(flips=float((hit != hit_ref).mean()), out_of_steps=float((info[..., 2] == 2).mean()),
                within_footprint=float((err <= 1.0).mean()) if both.any() else 1.0,
                p99_footprints=float(np.percentile(err, 99)) if both.any() else 0.0,
                within_surface=float((err * cos_ref[both] <= 1.0).mean()) if both.any() else 1.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    measure.add_common(ap, "accuracy.csv")
    ap.set_defaults(resolution=(96, 54))
    ap.add_argument("--candidates", nargs="+", default=["Draft", "Preview", "Final", "Reference", "MSc Report"],
                    help="quality presets (presets/quality/NAME.py) or sweep points (%s)" % ", ".join(measure.SWEEP))
    ap.add_argument("--refine", type=int, nargs="+", default=[None],
                    help="Refine Steps to try with each preset (default: the preset's)")
    ap.add_argument("--refine-epsilon", type=float, nargs="+", default=[None],
                    help="Refine Epsilon values (footprints) to try with each preset (default: the preset's)")
    ap.add_argument("--relax", type=float, nargs="+", default=[None],
                    help="Over-Relaxation factors to try (default: the preset's)")
    ap.add_argument("--plot", default=None, help="PNG of the measured front (matplotlib)")
    ap.add_argument("--stability", type=float, default=None, metavar="EPS",
                    help="trace each view again in float64 to this finer absolute epsilon (20000 steps) and "
                         "report how much of the reference stays put (docs/accuracy.md, where no reference "
                         "converges); slow on the dusty formulas")
    ap.add_argument("--reference-epsilon", type=float, default=1e-5, metavar="EPS",
                    help="the float64 reference's absolute epsilon (default 1e-5, 5000 steps; finer: 20000 "
                         "steps), to see whether a candidate moves with a finer reference where none converges")
    args = ap.parse_args(argv)
    if not 0 < args.reference_epsilon <= 1e-4:
        ap.error("--reference-epsilon %g: 1e-4 (the MSc rules') at most" % args.reference_epsilon)
    if args.stability is not None and not 0 < args.stability < args.reference_epsilon:
        ap.error("--stability %g: a finer epsilon than the reference's %g is needed" % (
            args.stability, args.reference_epsilon))
    measure.check_common(ap, args)
    measure.check_candidates(ap, args.candidates)
    bpy, ft, scene, user = measure.start("ft-accuracy-")
    # Blender clamps a value past a property's range without a word: refuse it.
    rna = scene.fractal_tracer.bl_rna.properties
    for option, values, prop in (("refine", args.refine, "refine_steps"), ("refine-epsilon", args.refine_epsilon,
                                 "refine_pixels"), ("relax", args.relax, "relaxation")):
        lo, hi = rna[prop].hard_min, rna[prop].hard_max  # float32: 0.001 reads 0.0010000000474974513
        bad = [x for x in values if x is not None and not lo - 1e-6 * abs(lo) <= x <= hi + 1e-6 * abs(hi)]
        if bad:
            ap.error("--%s %s: %s takes %g to %g" % (option, " ".join("%g" % x for x in bad), rna[prop].name, lo, hi))
    views = measure.gallery_views(ft, args.views)
    w, h = args.resolution
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.render.resolution_percentage = 100
    rows = []
    for key in views:
        formula, v = ft.fractals.registry().view(key)
        bpy.ops.fractal_tracer.gallery_view(view=key)
        s = scene.fractal_tracer
        t_ref, hit_ref, cos_ref = float64_trace(formula, formula.values(s), v, w, h, s.view_distance,
                                                epsilon=args.reference_epsilon,
                                                max_steps=5000 if args.reference_epsilon >= 1e-5 else 20000)
        footprint = 1.0 / h  # the gallery camera: 2 tan(atan(0.5)) / height
        stable = {}
        if args.stability:
            # Where a finer epsilon moves the reference by over a footprint
            # (or flips it), "within a footprint of it" says which sliver the
            # reference stopped on, not how accurate a candidate is.
            t_fine, hit_fine, _ = float64_trace(formula, formula.values(s), v, w, h, s.view_distance,
                                                epsilon=args.stability, max_steps=20000)
            both = hit_ref & hit_fine
            same = (hit_ref == hit_fine)
            same[both] = np.abs(t_fine - t_ref)[both] <= t_ref[both] * footprint
            stable = dict(reference_stable=round(float(same.mean()), 5), stability_epsilon=args.stability,
                          finer_hit_share=round(float(hit_fine.mean()), 4))
            print("%-34s the reference against epsilon %g: %.2f%% of the pixels agree (hit share %.1f%% -> "
                  "%.1f%%)" % (key, args.stability, 100 * stable["reference_stable"], 100 * hit_ref.mean(),
                               100 * hit_fine.mean()), flush=True)
        # The converged GPU image, Lit (normals on), for the image measures.
        measure.apply_candidate(bpy, scene, "Reference")
        s.shading = 'LIT'
        _lo, _ms, _hi, _st, ref_passes = measure.fenced(bpy, ft, scene, 0, 1, user)
        ref_passes = {k: v_.copy() for k, v_ in ref_passes.items()}
        for name, refine, r_eps, relax in [(n, r, e, x) for n in args.candidates for r in args.refine
                                           for e in args.refine_epsilon for x in args.relax]:
            bpy.ops.fractal_tracer.gallery_view(view=key)
            measure.apply_candidate(bpy, scene, name)
            s.shading = 'LIT'
            if refine is not None:
                s.refine_steps = refine
            if r_eps is not None:
                s.refine_pixels = r_eps
            if relax is not None:
                s.relaxation = relax
            _lo, ms, _hi, stats, passes = measure.fenced(bpy, ft, scene, 0, 1, user)
            row = dict(view=key, preset=name, refine_steps=s.refine_steps, refine_pixels=s.refine_pixels,
                       relaxation=s.relaxation,
                       de_per_px=round(stats.mean_evaluations, 3),
                       warp_de=round(ft.pipeline.metrics.warp_de(passes["info"][..., 0]), 3),
                       width=w, height=h, renderer=measure.renderer(),
                       reference_epsilon=args.reference_epsilon,
                       reference_hit_share=round(float(hit_ref.mean()), 4), **stable)
            row.update({k: round(val, 5) for k, val in measures(t_ref, hit_ref, cos_ref, passes["info"], footprint).items()})
            row.update({k: round(val, 3) for k, val in image_measures(ref_passes, passes).items()})
            rows.append(row)
            print("%-34s %-10s refine %3d to %.3f relax %.2f  DE/px %7.2f  warp DE %7.2f  flips %5.2f%%  within a footprint %6.2f%% "
                  "(of the surface %6.2f%%)  p99 %6.2f fp  PSNR %5.1f  normals %5.2f/%5.1f deg" % (
                      key, name, s.refine_steps, s.refine_pixels, s.relaxation, row["de_per_px"], row["warp_de"],
                      100 * row["flips"],
                      100 * row["within_footprint"], 100 * row["within_surface"], row["p99_footprints"], row["psnr"],
                      row["normal_mean_deg"],
                      row["normal_p99_deg"]), flush=True)
    measure.write_csv(args.csv, rows)
    print("wrote", args.csv)
    if args.plot:
        plot_front(rows, args.plot, "%dx%d, %s" % (w, h, measure.renderer()))


def plot_front(rows, path, title):
    """The measured front: per formula, each candidate's DE evaluations
    against the MSc rules' (mean over its views) and the worst view's share
    of hits within a footprint."""
    plt = measure.pyplot()
    if plt is None:
        return
    msc = {r["view"]: r["de_per_px"] for r in rows if r["preset"] == "MSc Report"}
    families = sorted({r["view"].split("/")[0] for r in rows})
    fig, axes = measure.panels(plt, len(families), 3, 4.2, 3.4)
    for ax, fam in zip(axes, families):
        for name in dict.fromkeys(r["preset"] for r in rows):
            vr = [r for r in rows if r["preset"] == name and r["view"].split("/")[0] == fam]
            cost = np.mean([r["de_per_px"] / msc[r["view"]] if msc else r["de_per_px"] for r in vr])
            worst = 100 * min(r["within_footprint"] for r in vr)
            shipped = name in measure.PRESETS or name == "Reference"
            ax.scatter(cost, worst, c="tab:red" if shipped else "tab:blue", s=20 if shipped else 10)
            ax.annotate(name.replace("pixel", "p").replace("_refine", " r"), (cost, worst), fontsize=6)
        ax.set_title(fam, fontsize=8)
        ax.set_xlabel("DE evaluations / MSc rules'" if msc else "DE evaluations / pixel", fontsize=7)
        ax.set_ylabel("worst view: % within a footprint", fontsize=7)
    fig.suptitle("Accuracy against float64, " + title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    print("wrote", path)


if __name__ == "__main__":
    main()
