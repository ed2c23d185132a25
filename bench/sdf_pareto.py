"""The baked grid's speed-accuracy front: per case (view, rules, DE
iterations), each measured variant (level, Voxels per Footprint, Finish with
DE) as GPU work relative to NONE's in the same run against the share of hit
pixels within a footprint of the converged trace, NONE itself at 1.

    .venv/bin/python bench/sdf_pareto.py docs/results/llvmpipe_sdf_vpf_sweep_320x180.csv --plot vpf.png

bench/sdf_bench.py --plot draws it after its run; this draws it again from
CSVs written elsewhere (the GPU machine's bundle has no matplotlib). Only
ratios within one CSV row are plotted: NONE and SDF of a row were measured
side by side."""

import argparse
import csv

import measure


def _float(row, key):
    try:
        return float(row[key])
    except (KeyError, TypeError, ValueError):
        return None


def cases(rows):
    """Rows grouped by case, in first-seen order; only rows that carry both
    GPU times and both accuracy measures."""
    out = {}
    for r in rows:
        if None in (_float(r, "none_gpu_ms"), _float(r, "sdf_gpu_ms"), _float(r, "none_within"), _float(r, "sdf_within")):
            continue
        key = (r["view"], r.get("rules", ""), r.get("de_iterations", ""))
        out.setdefault(key, []).append(r)
    return out


def label(r):
    """A variant's short name: level, Voxels per Footprint (0: the grid hands
    over to the DE), Finish with DE."""
    parts = ["L" + str(r.get("levels", "?"))]
    vpf = _float(r, "voxels_per_footprint")
    parts.append("hand-over" if not vpf else "vpf %g" % vpf)
    if str(r.get("de_finish", "")) == "on" and vpf:
        parts.append("finish")
    return " ".join(parts)


def plot(rows, path, title):
    plt = measure.pyplot()
    if plt is None:
        return False
    grouped = cases(rows)
    if not grouped:
        print("no row with GPU times and accuracy: no plot")
        return False
    fig, axes = measure.panels(plt, len(grouped), 3, 4.4, 3.4)
    for ax, (key, rs) in zip(axes, grouped.items()):
        # NONE is measured again beside each variant: its mean accuracy.
        none_within = sum(100 * _float(r, "none_within") for r in rs) / len(rs)
        ax.scatter([1.0], [none_within], c="tab:red", s=24, zorder=3)
        ax.annotate("NONE", (1.0, none_within), fontsize=6)
        for r in rs:
            cost = _float(r, "sdf_gpu_ms") / _float(r, "none_gpu_ms")
            within = 100 * _float(r, "sdf_within")
            flips = _float(r, "sdf_flips") or 0.0
            # Hollow where the accuracy bar (<= 0.5 % flips, >= 99 %
            # within a footprint) is missed: the front an artist may pick
            # from is the filled points.
            ok = flips <= 0.005 and within >= 99.0
            ax.scatter([cost], [within], s=16, zorder=2, edgecolors="tab:blue",
                       facecolors="tab:blue" if ok else "none")
            ax.annotate(label(r), (cost, within), fontsize=6)
        ax.axvline(0.5, color="0.8", lw=0.8, ls="--")
        ax.axhline(99.0, color="0.8", lw=0.8, ls="--")
        view, rules, iterations = key
        ax.set_title("%s, %s%s" % (view, rules, ", %s it" % iterations if iterations else ""), fontsize=8)
        ax.set_xlabel("GPU work / NONE's (same run)", fontsize=7)
        ax.set_ylabel("% of hits within a footprint", fontsize=7)
        ax.tick_params(labelsize=6)
    fig.suptitle("Baked grid as the surface: speed against accuracy, " + title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)
    return True


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+", help="CSVs of bench/sdf_bench.py")
    ap.add_argument("--plot", required=True, help="PNG to write")
    args = ap.parse_args(argv)
    rows = []
    for name in args.csv:
        with open(name, newline="") as f:
            rows += list(csv.DictReader(f))
    renderers = sorted({r.get("renderer", "") for r in rows} - {""})
    plot(rows, args.plot, ", ".join(renderers) or "renderer unknown")


if __name__ == "__main__":
    main()
