"""Probe (issue 19): would another reconstruction of the baked DE values put
the grid's surface within a footprint of the converged surface on 99 % of
hits, where trilinear gets about 92 %?

    .venv/bin/python docs/research/sdf_reconstruction_probe.py --levels 9 --band 3 --resolution 320 180

Bakes the Mandelbulb's seed view, traces the converged Reference, then Final
with the grid as the surface (Voxels per Footprint 0.5, Finish with DE off),
and over the pixels whose ray the grid ended (no DE step) finds in float64
the first crossing of each field along the pixel's ray, in a window from
4 voxels or 1.5 footprints (the further) in front of the converged hit to 2
voxels behind it (a field already below its level at the window's start
counts as a crossing there: more than a footprint in front):
- trilinear: the stored values, as the shader reads them;
- signed: trilinear, with the values inside the set folded below 0 (below);
- tricubic: Catmull-Rom through the same values (4^3 of them);
- exact DE: the float64 DE itself (tests/cpu_reference.py), no grid: the
  bound of what any reconstruction of the DE's values can reach;
each at several surface levels (voxels; pipeline/options.py
sdf_surface_level), at the crossing and one step on from it ("to 0"): to
where the field's slope there extrapolates the field itself (not the field
less the level) to 0, at most a voxel, the point the DE trace's Refine
Steps end at (the shader's settle extrapolates to the level).
Prints the share within a footprint for each."""

import argparse
import importlib
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests"))
import measure  # noqa: E402


def catmull_rom(f):
    """The four Catmull-Rom weights of samples -1, 0, 1, 2 at fraction f."""
    import numpy as np
    f2, f3 = f * f, f * f * f
    return np.stack([-0.5 * f3 + f2 - 0.5 * f, 1.5 * f3 - 2.5 * f2 + 1.0,
                     -1.5 * f3 + 2.0 * f2 + 0.5 * f, 0.5 * f3 - 0.5 * f2])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", type=int, default=9)
    ap.add_argument("--band", type=float, default=3)
    ap.add_argument("--resolution", type=int, nargs=2, default=[320, 180])
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--fields", nargs="+", default=["trilinear", "signed", "tricubic", "exact"],
                    help="which fields to search (exact: the float64 DE, the slowest)")
    ap.add_argument("--shader-levels", type=float, nargs="+", default=[],
                    help="also render the grid at these surface levels (voxels) and print the shader's share")
    ap.add_argument("--vdb", default=None, help="use this bake of the view and level instead of baking")
    ap.add_argument("--surface-levels", type=float, nargs="+", default=[0.0, 0.01, 0.02, 0.04, 0.08, 0.15, 0.25])
    args = ap.parse_args()
    bpy, ft, scene, user = measure.start("ft-sdf-recon-")
    measure.init_gpu(bpy, scene)
    import numpy as np
    import cpu_reference

    s = measure.sdf_view(bpy, scene, "mandelbulb/default", "Final", args.resolution, args.levels, band=args.band)
    s.mandelbulb_iterations = args.iterations
    if args.vdb:
        s.sdf_filepath = args.vdb  # a bake of this view and level (level 10 takes 18 min on llvmpipe)
    else:
        s.sdf_filepath = os.path.join(user, "probe.vdb")
        bpy.ops.fractal_tracer.bake_sdf(overwrite=True)
    vdb_io = importlib.import_module(ft.__name__ + ".sdf.vdb_io")  # imported by a bake, not by --vdb
    result = vdb_io.read(s.sdf_filepath)[0]
    r = result.region
    h = r.voxel
    view = ft.sync.camera.view_from_scene_camera(scene, bpy.context.evaluated_depsgraph_get(), *args.resolution)
    ref = measure.converged_info(bpy, ft, scene)
    s.acceleration = 'SDF'
    s.sdf_surface = True
    s.sdf_de_finish = False
    s.sdf_voxels_per_footprint = 0.5
    bpy.ops.render.render()
    info = ft.engine.final.last_frame[2]["info"].copy()
    if ft.engine.final.last_frame[1].sdf != "on":
        raise SystemExit("SDF not used: %s" % ft.engine.final.last_frame[1].sdf)
    grid = (ref[..., 2] > 0) & (info[..., 2] > 0) & (info[..., 0] == 0)
    fp_all = view.footprint() * ref[..., 1]
    for level in args.shader_levels:
        with ft.pipeline.options.using(sdf_surface_level=level):
            bpy.ops.render.render()
        other = ft.engine.final.last_frame[2]["info"]
        mask = (ref[..., 2] > 0) & (other[..., 2] > 0) & (other[..., 0] == 0)
        err = np.abs(other[..., 1] - ref[..., 1])[mask]
        print("the shader at surface level %.2f voxels: grid hits %d, within a footprint %.1f %%, flips %.3f %%" % (
            level, mask.sum(), 100 * (err <= fp_all[mask]).mean(),
            100 * ((other[..., 2] > 0) != (ref[..., 2] > 0)).mean()), flush=True)
    shader_err = np.abs(info[..., 1] - ref[..., 1])[grid]
    print("level %d, voxel %.5f, %.2f footprints a voxel at the median hit; grid hits %d; the shader's hits "
          "within a footprint: %.1f %%" % (args.levels, h, np.median(h / fp_all[grid]), grid.sum(),
                                           100 * (shader_err <= fp_all[grid]).mean()), flush=True)

    # The stored bricks stacked, and per brick of the region its row (-1:
    # not stored): a dense array of the region is 8.6 GB at level 10.
    dims = np.array(r.dims)
    nb = dims // 8
    keys = list(result.de_values)
    row = np.full(tuple(nb), -1, dtype=np.int64)
    for n, key in enumerate(keys):
        row[key] = n
    de = np.stack([np.asarray(result.de_values[k], dtype=np.float32) for k in keys])  # [n][z][y][x]
    # Inside the set (the orbit never escaped: the level set holds -band).
    inside = np.stack([np.asarray(result.bricks[k]) <= -0.999 * result.band * h for k in keys])
    lo = np.asarray(r.lo, dtype=float)

    def gather(v, values):
        """values at integer voxels v (n, 3: x y z); NaN outside the stored bricks."""
        ok = np.all((v >= 0) & (v < dims), axis=1)
        vc = np.where(ok[:, None], v, 0)
        n = np.where(ok, row[vc[:, 0] // 8, vc[:, 1] // 8, vc[:, 2] // 8], -1)
        out = values[np.maximum(n, 0), vc[:, 2] % 8, vc[:, 1] % 8, vc[:, 0] % 8].astype(np.float64)
        return np.where(n >= 0, out, np.nan)

    # Signed: inside the set the DE is no distance (tiny, of either sign), so
    # the values fold to a V at the surface that no interpolation of centres
    # follows. Inside, take max over the outside face neighbours e of
    # DE(e) - h: the surface lies between them, at least DE(e) from e, so
    # this is at most the signed distance, and the field crosses 0 about
    # where the DE's values say the surface is. -h where no neighbour is
    # outside.
    def signed_at(v):
        base = gather(v, de)
        ins = gather(v, inside) > 0.5
        folded = np.full(len(v), -h)
        for axis in range(3):
            for shift in (-1, 1):
                u = v.copy()
                u[:, axis] += shift
                e = gather(u, de)
                out = gather(u, inside) < 0.5  # NaN (unstored) compares False
                folded = np.where(out & np.isfinite(e), np.maximum(folded, e - h), folded)
        return np.where(ins, folded, base)

    def trilinear(p, at=lambda v: gather(v, de)):
        return measure.trilinear((p - lo) / h - 0.5, at)  # voxel centres at integers

    def tricubic(p):
        q = (p - lo) / h - 0.5
        base = np.floor(q).astype(np.int64)
        f = q - base
        wx, wy, wz = catmull_rom(f[:, 0]), catmull_rom(f[:, 1]), catmull_rom(f[:, 2])
        out = np.zeros(len(p))
        for i in range(4):
            for j in range(4):
                for k in range(4):
                    out += wx[i] * wy[j] * wz[k] * gather(base + np.array([i - 1, j - 1, k - 1]), de)
        return out

    def exact(p):
        return cpu_reference.mandelbulb_de(p, power=8.0, iterations=args.iterations, escape=2.0)

    ys, xs = np.nonzero(grid)
    o, d = measure.pixel_rays(view, xs, ys)
    t_ref = ref[ys, xs, 1].astype(float)
    fp = fp_all[ys, xs]
    # Offsets from t_ref: from 4 voxels or 1.5 of the largest footprint in
    # front, whichever is further, so a crossing before the window (taken
    # at its start) lies more than a footprint in front.
    front = max(4.0 * h, 1.5 * float(fp.max()))
    ts = np.arange(-np.ceil(front / h * 16.0), 2.0 * 16.0 + 1e-9, 1.0) * (h / 16.0)
    fields = (("trilinear", trilinear), ("signed", lambda p: trilinear(p, signed_at)), ("tricubic", tricubic),
              ("exact DE", exact))
    for name, field in fields:
        if name.split()[0] not in args.fields:
            continue
        vals = np.stack([field(o + d * (t_ref + dt)[:, None]) for dt in ts])  # (steps, rays)
        for level in args.surface_levels:
            v = vals - level * h
            below = np.isfinite(v) & (v < 0)
            first = np.where(below.any(0), below.argmax(0), -1)
            found = first >= 0
            i = np.clip(first, 1, len(ts) - 1)
            k = np.arange(len(xs))
            # Between the last sample in front and the first behind (false position).
            v0, v1 = v[i - 1, k], v[i, k]
            with np.errstate(all="ignore"):
                frac = np.where(np.isfinite(v0) & (v0 > 0), v0 / (v0 - v1), 0.0)
            t_cross = t_ref + ts[i - 1] + frac * (ts[i] - ts[i - 1])
            t_cross = np.where(first == 0, t_ref + ts[0], t_cross)
            # On from the crossing to where the field's slope there (the two
            # samples about it) extrapolates the field itself to 0, at most a
            # voxel: the DE-ratio test's point, where the DE trace's Refine
            # Steps end.
            slope = np.where(np.isfinite(v1) & np.isfinite(v0), (v0 - v1) / (ts[i] - ts[i - 1]), 0.0)
            with np.errstate(all="ignore"):
                ahead = np.where(slope > 0, np.minimum(level * h / slope, h), 0.0)
            for label, t_end in (("crossing", t_cross), ("to 0", t_cross + ahead)):
                err = np.abs(t_end - t_ref)
                within = (err <= fp) & found
                print("  %-9s surface at %.2f voxels, %-8s: crossing found on %.1f %%, within a footprint %.1f %%, "
                      "|error| p50 %.2f p90 %.2f voxels" % (
                          name, level, label, 100 * found.mean(), 100 * within.mean(),
                          *np.quantile(err[found] / h, [0.5, 0.9])), flush=True)


if __name__ == "__main__":
    main()
