"""Mandelbulb: White and Nylander's power-n bulb, the MSc report's formula
(its figure 4.2) and distance estimator 0.5 log(r) r / dr."""

import numpy as np

ID = 'MANDELBULB'
LABEL = "Mandelbulb"
DESCRIPTION = "White/Nylander power Mandelbulb, the MSc report's distance estimator"
PREFIX = "mandelbulb"
FAMILY = "Bulbs"
DIMENSIONS = 3
PARAMETERS = (
    dict(name="power", label="Power", default=8.0, min=2.0, max=32.0, soft_max=16.0,
         description="Exponent of the Mandelbulb iteration"),
    dict(name="iterations", type='INT', label="DE Iterations", default=4, min=1, max=64, soft_max=24,
         group="Detail", description="Iterations of the Mandelbulb formula per distance estimate"),
    dict(name="escape_radius", label="Escape Radius", default=2.0, min=1.5, max=16.0, group="Detail",
         description="Orbit radius at which a point counts as escaped"),
)
HYBRID_DE = 'LOG'
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=256.0)
# float32 holds every rule at 92-95 % of hits within a footprint on the
# Mandelbulb's views, and the MSc rules are the most accurate of them there:
# Preview and Final cost 1.1-8.4x their warp DE (4.7-8.4x on no_space and
# bottleneck) for no more hits within a footprint, fewer on bottleneck
# (35 and 16 % against 99.97 %; llvmpipe, 320x180, against the converged
# Reference: `bench/quality_bench.py --views mandelbulb/default
# mandelbulb/no_space mandelbulb/bottleneck mandelbulb/empty_space
# --resolution 320 180`, docs/accuracy.md). So they take the reference rules.
REFERENCE_PRESETS = ("Preview", "Final")
VIEW_GROUP = "mandelbulb"
# Its views are the MSc report's (data/seed-scenes.json), read by the registry.
REPORT_VIEWS = "mandelbulb"


def radius(power, escape):
    """A ball about the origin holding the Mandelbulb's surface: past
    2^(1/(power-1)) an orbit grows at every iteration (|z^p + c| >=
    |z|^p - |c|, and the triplex power keeps |z^p| = |z|^p), and a point past
    the escape radius has escaped at once."""
    return min(escape, 2.0 ** (1.0 / (power - 1.0)))


def bound(v):
    # The report's 1.25 box (1.2 for power 8), or more where low powers swell
    # towards the escape radius.
    return max(1.25, 1.02 * radius(v["power"], v["escape_radius"]))


def mandelbulb(p, power=8.0, iterations=4, escape=2.0, bounded=False, counts=False):
    """Distance estimates; with bounded=True also the mask of points whose
    orbit never escaped (inside the set, where the DE is no distance); with
    counts=True also how many iterations each point's estimate ran."""
    p = np.atleast_2d(np.asarray(p, dtype=np.float64))
    z = p.copy()
    dr = np.ones(len(p))
    r = np.zeros(len(p))
    alive = np.ones(len(p), dtype=bool)
    ran = np.zeros(len(p), dtype=np.int32)
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            rn = np.linalg.norm(z, axis=1)
            r = np.where(alive, rn, r)
            alive &= rn <= escape
            if not alive.any():
                break
            ran += alive
            rs = np.maximum(rn, 1e-300)
            theta = np.arctan2(np.hypot(z[:, 0], z[:, 1]), z[:, 2]) * power
            phi = np.arctan2(z[:, 1], z[:, 0]) * power
            dr = np.where(alive, rs ** (power - 1.0) * power * dr + 1.0, dr)
            zr = rs ** power
            zn = zr[:, None] * np.stack([np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta), np.cos(theta)], 1) + p
            z = np.where(alive[:, None], zn, z)
        d = 0.5 * np.log(np.maximum(r, 1e-300)) * r / dr
    d = np.where(np.isfinite(d), d, 0.5 * np.maximum(np.linalg.norm(p, axis=1) - 1.2, 0.0))
    out = (d,)
    if bounded:
        out += (alive & (np.linalg.norm(z, axis=1) <= escape),)
    if counts:
        out += (ran,)
    return out if len(out) > 1 else d


def de(p, v):
    return mandelbulb(p, v["power"], v["iterations"], v["escape_radius"])


def inside(p, v):
    return mandelbulb(p, v["power"], v["iterations"], v["escape_radius"], bounded=True)[1]


def step(z, dr, c, v):
    """One hybrid iteration (mandelbulb_iterate): z^power + c, dr' = k r^(k-1) dr + 1."""
    k = v["power"]
    r = np.maximum(np.linalg.norm(z, axis=1), 1e-300)
    theta = np.arctan2(np.hypot(z[:, 0], z[:, 1]), z[:, 2]) * k
    phi = np.arctan2(z[:, 1], z[:, 0]) * k
    zn = (r ** k)[:, None] * np.stack([np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta), np.cos(theta)], 1)
    return zn + c, k * r ** (k - 1.0) * dr + 1.0
