"""Why do Final's hits miss the float64 reference by more than a footprint?

    .venv/bin/python docs/research/final_miss_probe.py --resolution 96 54 --views hall_of_pillars/default \\
        hall_of_pillars/bottleneck_corridor hall_of_pillars/intricate_geometry sierpinski/overview

Renders each view with the Final preset (the engine, llvmpipe), traces it in
float64 (bench/accuracy.py float64_trace) and takes the pixels both hit
whose depth differs by more than a footprint (t / height). Along each such
ray the float64 DE is sampled densely between Final's t (less 2 footprints)
and the reference's, and the ray is classed:
- steps: out of Max Steps (status 2 or the info pass's steps at Max Steps);
- behind: Final's t past the reference's (solid: the float64 DE is <= 0
  somewhere between, Final went through; graze: it is not, the reference
  stopped on a sliver the ray passes by at under 1e-5);
- dip: in front, and after its minimum the DE rises by 2x or more before
  the last half footprint in front of the reference's t (a sliver the ray
  passes by);
- monotone: in front, no such rise (the estimate underestimates; its ratio,
  the gap over the DE at Final's t, is printed).
It then replays Final's march + ft_refine in float64 on every pixel (same
rules: hit at 0.25 footprint, refine to 0.02, 64 refine steps, 999 steps) as
it stands ("final"), with the brief's rule of one more safe step after
convergence that calls a risen DE a pass-by ("extra1"), and with a rising
DE never taken as converged ("rise": ft_refine's `ahead` is infinite when
the last estimate is not below the one before, so the ray steps on until the
passing-by test or Refine Steps end it).

Finding (96x54, llvmpipe, the four views in the command): the replay of
Final matches the engine per pixel (|dt| median 4e-6, max 0.03 footprint
on the Pillars' default view; the same DE count, the same share within), so
float32 plays no part. No miss is out of steps or behind the surface;
98-100 % are dips: the centre ray passes a sliver at a median 0.004-0.007
footprint (the DE is under twice that for 0.03-0.12 footprint), rises by
2x or more, and meets the reference's surface 4-7 footprints on
(median). ft_refine ends such a ray in two ways: on the way down (49-84 %:
the falling estimate extrapolates to a zero within 0.02 footprint) and past
the minimum (the rest: a risen estimate gives `ahead` = d0, under 0.02).
Not converging on a risen estimate ("rise") with Refine Epsilon 0.002 and
128 Refine Steps brings the Pillars to 99.0-99.1 % within (DE/px +43 %) and
the Sierpinski to 99.4 % (+11 %); "rise" alone at 0.02: 95-96.5 % / 91 %.
Built: "rise" is ft_refine's rule since session 18 and Final takes 128
Refine Steps (measured in the engine: docs/accuracy.md, Refine Hits). Run
now, the probe's "final" replay no longer matches the engine (it replays
the rule before).
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import accuracy  # noqa: E402
import measure  # noqa: E402

EPS_PX, REFINE_PX, REFINE, MAX_STEPS = 0.25, 0.02, 64, 999
# The float64 replays:
# (rule, Refine Epsilon in footprints, Refine Steps; 128 was past the setting's maximum of 64 then).
VARIANTS = (("final", 0.02, 64), ("extra1", 0.02, 64), ("rise", 0.02, 64), ("final", 0.002, 64), ("rise", 0.002, 64),
            ("rise", 0.002, 128))


def simulate(de, o, dirs, h, tmax, variant, refine_px=REFINE_PX, refine=REFINE):
    """Final's ft_march + ft_refine in float64, vectorised; (t, hit, DE evaluations)."""
    n = len(dirs)
    t, t0, d0, dp = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    tp = np.full(n, -1.0)
    i, j = np.zeros(n, int), np.zeros(n, int)
    mode = np.zeros(n, int)   # 0 march, 1 refine, 2 the extra step after convergence
    state = np.zeros(n, int)  # 0 going, 1 hit, 2 out of steps, 3 miss
    while True:
        r = np.nonzero((state == 0) & (mode == 1))[0]
        if len(r):
            fall = (tp[r] >= 0) & (dp[r] > d0[r])
            ahead = np.where(fall, np.maximum(d0[r], d0[r] * (t0[r] - tp[r]) / np.where(fall, dp[r] - d0[r], 1.0)),
                             d0[r])
            if variant == "rise":
                ahead = np.where((tp[r] >= 0) & ~fall, np.inf, ahead)
            conv = (ahead < refine_px * t0[r] / h) | (t0[r] >= tmax)
            out = (j[r] >= refine) | (i[r] >= MAX_STEPS)
            confirm = conv & ~out if variant == "extra1" else np.zeros(len(r), bool)
            end = r[(conv | out) & ~confirm]
            state[end], t[end] = 1, t0[end]
            mode[r[confirm]] = 2
        g = np.nonzero(state == 0)[0]
        if not len(g):
            break
        te = np.where(mode[g] == 0, t[g], t0[g] + d0[g])
        dist = de(o + dirs[g] * te[:, None])
        i[g] += 1
        m = mode[g]
        a = g[m == 0]
        ta, da = te[m == 0], dist[m == 0]
        tn = ta + da
        hit = da < EPS_PX * tn / h
        b = a[hit]
        mode[b], t0[b], d0[b], tp[b], j[b] = 1, ta[hit], np.maximum(da[hit], 0.0), -1.0, 0
        c = a[~hit]
        t[c] = tn[~hit]
        state[c[tn[~hit] >= tmax]] = 3
        state[c[(tn[~hit] < tmax) & (i[c] > MAX_STEPS)]] = 2
        for mm in (1, 2):
            a, ta, da = g[m == mm], te[m == mm], dist[m == mm]
            by = da >= EPS_PX * ta / h if mm == 1 else da > d0[a]  # passing by / the extra step rose
            b = a[by]
            mode[b], t[b] = 0, ta[by] + np.maximum(da[by], 0.0)
            k = ~by
            if mm == 1:
                j[a] += 1
                tp[a[k]], dp[a[k]] = t0[a[k]], d0[a[k]]
                t0[a[k]], d0[a[k]] = ta[k], np.maximum(da[k], 0.0)
            else:
                state[a[k]], t[a[k]] = 1, ta[k]
    return t, (state == 1) | (state == 2), i


def along(de, o, dirs, a, b, h, n=600, fine=300):
    """Sorted sample distances (M, n + fine) on [a, b] (finer over its first
    10 footprints) and the float64 DE there, in footprints of each sample."""
    u = np.linspace(0.0, 1.0, n)[None, :]
    ts = a[:, None] + (b - a)[:, None] * u
    span = np.minimum(b - a, 10.0 * np.abs(a) / h)
    ts = np.sort(np.concatenate([ts, a[:, None] + span[:, None] * np.linspace(0, 1, fine)[None, :]], 1), 1)
    p = o + dirs[:, None, :] * ts[..., None]
    return ts, de(p.reshape(-1, 3)).reshape(ts.shape) / np.maximum(ts / h, 1e-12)


def med(x):
    return "%8.3g" % np.median(x) if len(x) else "       -"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=int, nargs=2, default=(96, 54), metavar=("W", "H"))
    ap.add_argument("--views", nargs="+", default=["hall_of_pillars/default", "sierpinski/overview"])
    args = ap.parse_args(argv)
    bpy, ft, scene, user = measure.start("ft-final-miss-")
    w, h = args.resolution
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.render.resolution_percentage = 100
    for key in args.views:
        t_start = time.time()
        formula, view = ft.fractals.registry().view(key)
        bpy.ops.fractal_tracer.gallery_view(view=key)
        s = scene.fractal_tracer
        values = formula.values(s)
        tmax = s.view_distance
        t_ref, hit_ref, _cos = accuracy.float64_trace(formula, values, view, w, h, tmax)
        t_ref, hit_ref = t_ref.ravel(), hit_ref.ravel()
        measure.apply_candidate(bpy, scene, "Final")
        s.refine_steps = REFINE  # Final as it was when the probe was written
        s.shading = 'LIT'
        assert np.allclose((s.epsilon_pixels, s.refine_steps, s.refine_pixels, s.max_steps), (EPS_PX, REFINE, REFINE_PX, MAX_STEPS))
        _lo, _ms, _hi, _st, passes = measure.fenced(bpy, ft, scene, 0, 1, user)
        info = passes["info"][::-1].reshape(-1, 4)
        t_g, status, steps = info[:, 1].astype(float), info[:, 2], info[:, 3]
        de = formula.cpu_de(values)
        o, dirs = accuracy.camera_rays(view, w, h)
        fp = t_ref / h
        both = (status > 0) & hit_ref
        err = np.where(both, (t_g - t_ref) / np.maximum(fp, 1e-12), 0.0)
        miss = both & (np.abs(err) > 1.0)
        idx = np.nonzero(miss)[0]
        cls = np.full(len(idx), "", object)
        out = (status[idx] == 2) | (steps[idx] >= MAX_STEPS)
        cls[out] = "steps"
        # Behind: does the float64 DE go <= 0 between the reference's t and Final's?
        bi = np.nonzero(~out & (err[idx] > 1.0))[0]
        if len(bi):
            _ts, dv = along(de, o, dirs[idx[bi]], t_ref[idx[bi]], t_g[idx[bi]], h)
            cls[bi] = np.where(dv.min(1) <= 0.0, "behind/solid", "behind/graze")
        # In front: the DE from 2 footprints before Final's t to the reference's.
        fi = np.nonzero(~out & (err[idx] < -1.0))[0]
        mins, widths, de_at, desc = np.zeros(len(idx)), np.zeros(len(idx)), np.zeros(len(idx)), np.zeros(len(idx), bool)
        if len(fi):
            k = idx[fi]
            a = np.maximum(t_g[k] - 2.0 * t_g[k] / h, 0.0)
            ts, dv = along(de, o, dirs[k], a, t_ref[k], h)
            before = ts <= (t_ref[k] - 0.5 * fp[k])[:, None]
            dm = np.where(before, dv, np.inf)
            am = np.argmin(dm, 1)
            dmin = dm[np.arange(len(k)), am]
            after = np.where(before & (np.arange(ts.shape[1])[None, :] >= am[:, None]), dv, -np.inf).max(1)
            dip = after >= 2.0 * np.maximum(dmin, 1e-12)
            cls[fi] = np.where(dip, "dip", "monotone")
            mins[fi] = dmin
            desc[fi] = t_g[k] < ts[np.arange(len(k)), am]  # stopped on the way down, before the minimum
            # width of the dip: the span where the DE is under twice its minimum, in footprints
            low = before & (dv <= 2.0 * np.maximum(dmin, 1e-12)[:, None])
            widths[fi] = (np.where(low, ts, -np.inf).max(1) - np.where(low, ts, np.inf).min(1)) / (t_g[k] / h)
            de_at[fi] = de(o + dirs[k] * t_g[k, None]) / (t_g[k] / h)
        gap = np.abs(err[idx])
        sims = {"%s %g/%d" % vr: simulate(de, o, dirs, h, tmax, *vr) for vr in VARIANTS}
        within = {}
        for v, (ts_, hs_, _n) in sims.items():
            e = np.abs(ts_ - t_ref) / np.maximum(fp, 1e-12)
            within[v] = (e <= 1.0) & hs_
        print("\n%s  %dx%d  hits both %d, missed by > 1 footprint %d (%.2f %%); GPU Final within %.2f %%  (%.0f s)" % (
            key, w, h, both.sum(), miss.sum(), 100 * miss.sum() / max(both.sum(), 1),
            100 * (1 - miss.sum() / max(both.sum(), 1)), time.time() - t_start))
        names = list(sims)
        print("  %-13s %4s %6s %7s %8s %7s %8s %7s %7s %6s" % (
            "class", "n", "share", "gap fp", "DE(tF)fp", "gap/DE", "minDE fp", "width", "descent", "f64Fin"),
              *["%14s" % v for v in names[1:]])
        for c in ("dip", "monotone", "behind/solid", "behind/graze", "steps"):
            sel = cls == c
            if not sel.any():
                continue
            ks, front, dip = idx[sel], c in ("dip", "monotone"), c == "dip"
            print("  %-13s %4d %5.1f%% %7.3g %s %s %s %s %s %5.1f%%" % (
                c, sel.sum(), 100 * sel.mean(), np.median(gap[sel]), med(de_at[sel] if front else []),
                med(gap[sel] / np.maximum(de_at[sel], 1e-12) if front else []), med(mins[sel] if dip else []),
                med(widths[sel] if dip else []), "%6.1f%%" % (100 * desc[sel].mean()) if dip else "      -",
                100 * (~within[names[0]][ks]).mean()), *["%13.1f%%" % (100 * within[v][ks].mean()) for v in names[1:]])
        print("  (gap, DE at Final's t, min DE, dip width: medians in footprints; descent: stopped before the dip's"
              " minimum; f64Fin: share the float64 replay of Final misses too; then the share each replay gets within)")
        for v, (ts_, hs_, n_) in sims.items():
            b2 = hs_ & hit_ref
            print("  float64 %-15s within a footprint %6.2f %%  flips %5.2f %%  DE evaluations/px %6.1f" % (
                v, 100 * within[v][b2].mean() if b2.any() else 100.0, 100 * (hs_ != hit_ref).mean(), n_.mean()))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
