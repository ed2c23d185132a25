"""The benchmark report: our tables beside the seed's (its tables 5.1 and
5.2), per-frame time and gain over the flythrough beside the seed's own
series (its figures 5.9/5.10), step heat maps split NONE | cache (its figure
5.6) and the speed/accuracy Pareto plot.

    .venv/bin/python bench/report.py [--results bench/results] [--seed ../shared/reference]

Reads the CSVs the other bench scripts write; writes REPORT.md and PNGs
into the results folder. matplotlib comes from bench/requirements.txt."""

import argparse
import csv
import json
import os
import statistics

import numpy as np

import measure


def read(path):
    return list(csv.DictReader(open(path))) if os.path.exists(path) else []


def main(argv=None):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=os.path.join(root, "bench", "results"))
    ap.add_argument("--seed", default=os.path.join(os.path.dirname(root), "shared", "reference"))
    args = ap.parse_args(argv)
    res = args.results
    seed = json.load(open(os.path.join(root, "data", "seed-scenes.json")))["results_seed_rtx2060m"]
    base = {r["view"]: r for r in read(os.path.join(res, "baseline.csv")) if r.get("backend", "COMPUTE") == "COMPUTE"}
    frag = {r["view"]: r for r in read(os.path.join(res, "baseline.csv")) if r.get("backend") == "FRAGMENT"}
    cache = read(os.path.join(res, "temporal_cache.csv"))
    sdf = read(os.path.join(res, "sdf.csv"))
    quality = read(os.path.join(res, "quality.csv"))
    renderer = next((r["renderer"] for r in list(base.values()) + cache + sdf if r.get("renderer")), "?")
    out = ["# Fractal Tracer benchmark report", "", "Renderer: %s. Seed: RTX 2060 Mobile, its tables 5.1/5.2." % renderer,
           "Gain % = (unoptimised - optimised) / unoptimised x 100, as the seed.", ""]

    out += ["## Seed views: time, DE evaluations, gains (resolutions as run: see the CSVs)", "",
            "| view | seed unopt. ms | seed SDF gain % | seed cache gain % | our NONE ms (med; min-max) | "
            "fragment ms | DE/px | SEED gain % | REPROJECT gain % | REPROJECT DE/px | SDF gain % |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    seed_rows = {("%s/%s" % (g, r[0])): r for g in ("mandelbulb", "hall_of_pillars") for r in seed[g]}
    static = {(r["scenario"].split(" ", 1)[1], r["method"]): r for r in cache if r["scenario"].startswith("static")}
    sdf_by_view = {}
    for r in sdf:
        sdf_by_view.setdefault(r["view"], r)  # the first (fewest iterations) row of a view
    views = list(dict.fromkeys(list(base) + [k[0] for k in static]))
    for v in views:
        s = seed_rows.get(v)
        b = base.get(v)
        f = frag.get(v)
        c_seed, c_rep = static.get((v, "SEED")), static.get((v, "REPROJECT"))
        sd = sdf_by_view.get(v)
        sdf_gain = ""
        if sd:
            sdf_gain = "%.1f" % ((float(sd["none_ms"]) - float(sd["sdf_ms"])) / float(sd["none_ms"]) * 100)
        out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            v, "%.2f" % (s[1] / 1e6) if s else "", s[2] if s else "", s[3] if s else "",
            "%s; %s-%s" % (b["ms_median"], b["ms_min"], b["ms_max"]) if b else "",
            f["ms_median"] if f else "", b["de_per_pixel"][:6] if b else "",
            c_seed["gain_percent"] if c_seed else "", c_rep["gain_percent"] if c_rep else "",
            c_rep["de_per_px"] if c_rep else "", sdf_gain))
    if cache:
        out += ["", "## Temporal cache (each frame also traced without it, same run)", "",
                "| scenario | method | frames | DE/px | NONE DE/px | x fewer | ms | NONE ms | gain % | "
                "artefacts % mean | max |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in cache:
            out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %.4f | %.4f |" % (
                r["scenario"], r["method"], r["frames"], r["de_per_px"], r["none_de_per_px"], r["de_ratio"],
                r["ms_median"], r["none_ms_median"], r["gain_percent"], 100 * float(r["artefact_rate_mean"]),
                100 * float(r["artefact_rate_max"])))
    if sdf:
        out += ["", "## Baked SDF against NONE (same run)", "",
                "| view | DE iterations | levels | NONE ms | SDF ms | speed-up | NONE DE/px | SDF DE/px | bake s | "
                "active bricks | .vdb MB | GPU MB | % of dense |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in sdf:
            out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s (%s) | %s/%s | %.2f | %.2f | %.1f |" % (
                r["view"], r["de_iterations"], r["levels"], r["none_ms"], r["sdf_ms"], r["speedup"],
                r["none_de_per_px"], r["sdf_de_per_px"], r["bake_s"], r["bake_backend"], r["active_bricks"],
                r["total_bricks"], int(r["vdb_bytes"]) / 1e6, int(r["gpu_bytes"]) / 1e6,
                100 * float(r["memory_share"])))
    if quality:
        out += ["", "## Speed against accuracy (vs the Reference render)", "",
                "| view | candidate | DE/px | x of Seed | ms | hit/miss flips % | depth off % | PSNR |",
                "|---|---|---|---|---|---|---|---|"]
        for r in quality:
            out.append("| %s | %s | %s | %s | %s | %.3f | %.3f | %s |" % (
                r["view"], r["candidate"], r["de_per_px"], r.get("cost_vs_seed", ""), r["ms"],
                100 * float(r["hit_flip_rate"]), 100 * float(r["depth_off_rate"]), r["psnr"]))
        totals = {}
        for r in quality:
            totals.setdefault(r["candidate"], []).append(r)
        out += ["", "| candidate | total DE/px over the views | x cheaper than Seed | mean flips % | max flips % |",
                "|---|---|---|---|---|"]
        seed_total = sum(float(r["de_per_px"]) for r in totals.get("seed", totals.get("Seed", [])))
        for name, rs in totals.items():
            tot = sum(float(r["de_per_px"]) for r in rs)
            flips = [100 * float(r["hit_flip_rate"]) for r in rs]
            out.append("| %s | %.1f | %s | %.3f | %.3f |" % (name, tot, "%.2f" % (seed_total / tot) if seed_total else "",
                                                             statistics.mean(flips), max(flips)))
    plots = make_plots(res, args.seed)
    if plots:
        out += ["", "## Plots", ""] + ["![%s](%s)" % (p, p) for p in plots]
    path = os.path.join(res, "REPORT.md")
    open(path, "w").write("\n".join(out) + "\n")
    print("wrote", path)


def make_plots(res, seed_dir):
    plt = measure.pyplot()
    if plt is None:
        return []
    made = []
    frames = read(os.path.join(res, "temporal_cache_frames.csv"))
    seed_series = [r for r in read(os.path.join(seed_dir, "seed-animation-timings.csv"))
                   if r["animation"] == "hall_of_pillars_flythrough"]
    if frames:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
        rs, f, none = [], [], None
        for method in sorted({r["method"] for r in frames if r["scenario"] == "flythrough"}):
            rs = [r for r in frames if r["scenario"] == "flythrough" and r["method"] == method]
            f = [int(r["frame"]) for r in rs]
            ms, none = np.array([float(r["ms"]) for r in rs]), np.array([float(r["none_ms"]) for r in rs])
            a1.plot(f, ms, label="ours %s" % method, lw=0.8)
            a2.plot(f, (none - ms) / none * 100, label="ours %s" % method, lw=0.8)
        if rs:
            a1.plot(f, none, label="ours NONE", lw=0.8, c="k")
        n = len(f)
        if seed_series:
            sf = [int(r["frame"]) for r in seed_series][:max(n, 1)]
            su = np.array([float(r["unoptimised_median_ns"]) for r in seed_series][:len(sf)]) / 1e6
            sc = np.array([float(r["temporal_cache_median_ns"]) for r in seed_series][:len(sf)]) / 1e6
            a1.plot(sf, su, label="seed unoptimised (RTX 2060M)", lw=0.8, ls="--")
            a1.plot(sf, sc, label="seed cache (RTX 2060M)", lw=0.8, ls="--")
            a2.plot(sf, (su - sc) / su * 100, label="seed cache", lw=0.8, ls="--")
        a1.set_ylabel("ms per frame")
        a2.set_ylabel("gain %")
        a2.set_xlabel("flythrough frame")
        a1.legend(fontsize=7)
        a2.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(res, "flythrough.png"), dpi=110)
        made.append("flythrough.png")
    hm = os.path.join(res, "heatmaps.npz")
    if os.path.exists(hm):
        maps = np.load(hm)
        views = sorted({k.split("|")[0] for k in maps.files})
        fig, axes = plt.subplots(len(views), 1, figsize=(6, 3.4 * len(views)), squeeze=False)
        for ax, v in zip(axes[:, 0], views):
            none, cached = maps["%s|NONE" % v], maps.get("%s|REPROJECT" % v) if "%s|REPROJECT" % v in maps.files else None
            img = none.copy()
            if cached is not None:
                w = img.shape[1]
                img[:, w // 2:] = cached[:, w // 2:]
            ax.imshow(np.flipud(img), cmap="inferno", vmin=0, vmax=max(float(np.percentile(none, 99)), 1.0))
            ax.axvline(img.shape[1] // 2, c="w", lw=0.8)
            ax.set_title("%s: DE evaluations, NONE | REPROJECT (still)" % v, fontsize=8)
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(os.path.join(res, "heatmaps.png"), dpi=100)
        made.append("heatmaps.png")
    for p in ("pareto.png",):
        if os.path.exists(os.path.join(res, p)):
            made.append(p)
    return made


if __name__ == "__main__":
    main()
