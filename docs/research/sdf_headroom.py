"""How much any baked grid could save: the DE trace's cost by distance from the surface.

    .venv/bin/python bench/sdf_headroom.py                          # seed rules, 12 DE iterations
    .venv/bin/python bench/sdf_headroom.py --epsilon-pixels 0.25    # the Final preset's epsilon

A grid that hands a ray over to the DE at distance x can at best remove the
DE evaluations made further than x from the surface; the ones closer stay.
This traces the Mandelbulb's seed view on the CPU (float64, fractals/mandelbulb.py,
the same formula as the shader) and prints, for hand-over distances given in
voxels of a `--levels` bake, the share of the DE's cost made beyond them:
over all pixels (what a mean cost sees) and over the slowest ray of each
`--warp` tile (what a GPU, which runs a warp's rays in lock step, waits for).
The ideal speed-up is 1 / (1 - share): a grid whose steps cost nothing.
Cost of an evaluation = its Mandelbulb iterations + `--overhead` (the trace
step around it, in iterations). Writes CSV."""

import argparse
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from fractals import mandelbulb as cpu_de  # noqa: E402  (the float64 Mandelbulb lives with its spec)
import measure  # noqa: E402

FIELDS = ("rules", "handover_voxels", "handover_distance", "share_evaluations", "share_cost_all",
          "share_cost_warp_max", "ideal_speedup_all", "ideal_speedup_warp_max")


def rays(width, height, eye, front):
    """Unit directions of the seed camera (vertical fov 2 atan(0.5), y up)."""
    f = np.asarray(front, dtype=np.float64)
    f /= np.linalg.norm(f)
    right = np.cross(f, (0.0, 1.0, 0.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * 0.5 * width / height
    y = ((np.arange(height) + 0.5) / height * 2 - 1) * 0.5
    xx, yy = np.meshgrid(x, y)
    d = f + xx.reshape(-1, 1) * right + yy.reshape(-1, 1) * up
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def trace(eye, dirs, de, epsilon, t_max=256.0, max_steps=999):
    """Plain sphere trace; per evaluation: (ray, estimate, iterations)."""
    n = len(dirs)
    t = np.zeros(n)
    alive = np.ones(n, dtype=bool)
    log = []
    for _ in range(max_steps + 1):
        idx = np.nonzero(alive)[0]
        if not len(idx):
            break
        d, ran = de(eye + dirs[idx] * t[idx, None])
        log.append((idx, d, ran))
        t[idx] += d
        done = (d < epsilon(t[idx] - d)) | (t[idx] >= t_max)
        alive[idx[done]] = False
    ray = np.concatenate([x[0] for x in log])
    return ray, np.concatenate([x[1] for x in log]), np.concatenate([x[2] for x in log])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=int, nargs=2, default=(320, 180), metavar=("W", "H"))
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--epsilon-pixels", type=float, default=None,
                    help="hit epsilon in pixel footprints at --footprint-height (default: the seed's 1e-4)")
    ap.add_argument("--footprint-height", type=int, default=720, help="image height the footprint is taken at")
    ap.add_argument("--levels", type=int, default=8, help="voxels = 2^levels across the bounding box (2 x 1.25)")
    ap.add_argument("--handover", type=float, nargs="+", default=[2.0, 1.0, 0.5, 0.25, 0.1])
    ap.add_argument("--warp", type=int, nargs=2, default=(8, 4), metavar=("X", "Y"))
    ap.add_argument("--overhead", type=float, default=0.7)
    ap.add_argument("--csv", default=os.path.join("bench", "results", "sdf_headroom.csv"))
    args = ap.parse_args(argv)

    with open(os.path.join(ROOT, "data", "seed-scenes.json"), encoding="utf-8") as f:
        view = [v for v in json.load(f)["views"]["mandelbulb"] if v["name"] == "default"][0]
    w, h = args.resolution
    eye = np.asarray(view["eye"], dtype=np.float64)
    dirs = rays(w, h, eye, view["front"])
    if args.epsilon_pixels is None:
        rules = "seed 1e-4"
        epsilon = lambda t: 1e-4  # noqa: E731
    else:
        rules = "%g px" % args.epsilon_pixels
        epsilon = lambda t: args.epsilon_pixels * t / args.footprint_height  # noqa: E731
    de = lambda p: cpu_de.mandelbulb(p, 8.0, args.iterations, 2.0, counts=True)  # noqa: E731
    ray, d, ran = trace(eye, dirs, de, epsilon)
    cost = ran + args.overhead
    per_ray = np.bincount(ray, weights=cost, minlength=len(dirs))
    wx, wy = args.warp
    tiles = per_ray.reshape(h // wy, wy, w // wx, wx).transpose(0, 2, 1, 3).reshape(-1, wx * wy)
    ids = np.arange(len(dirs)).reshape(h // wy, wy, w // wx, wx).transpose(0, 2, 1, 3).reshape(-1, wx * wy)
    slowest = np.zeros(len(dirs), dtype=bool)
    slowest[ids[np.arange(len(ids)), tiles.argmax(1)]] = True
    in_slowest = slowest[ray]
    voxel = 2.5 / 2 ** args.levels
    print("%s, %d DE iterations, %dx%d: %.2f DE/px, %.1f iterations/px; level %d voxel %.5f" % (
        rules, args.iterations, w, h, len(d) / len(dirs), ran.sum() / len(dirs), args.levels, voxel))
    rows = []
    for k in args.handover:
        far = d > k * voxel
        share_all = cost[far].sum() / cost.sum()
        share_warp = cost[far & in_slowest].sum() / cost[in_slowest].sum()
        row = dict(rules=rules, handover_voxels=k, handover_distance=k * voxel,
                   share_evaluations=round(float(far.mean()), 4), share_cost_all=round(float(share_all), 4),
                   share_cost_warp_max=round(float(share_warp), 4),
                   ideal_speedup_all=round(1.0 / (1.0 - share_all), 3),
                   ideal_speedup_warp_max=round(1.0 / (1.0 - share_warp), 3))
        rows.append(row)
        print("  hand-over at %5.2f voxels (%.5f): %5.1f%% of evaluations, %5.1f%% of cost (slowest ray per "
              "warp: %5.1f%%) beyond it -> at best x%.2f (x%.2f)" % (
                  k, k * voxel, 100 * row["share_evaluations"], 100 * share_all, 100 * share_warp,
                  row["ideal_speedup_all"], row["ideal_speedup_warp_max"]))
    measure.write_csv(args.csv, rows, FIELDS)
    print("wrote %s" % args.csv)


if __name__ == "__main__":
    main()
