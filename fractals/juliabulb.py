"""Juliabulb: the Mandelbulb with a Julia constant (docs/formulas.md)."""

import math

import numpy as np

ID = 'JULIABULB'
LABEL = "Juliabulb"
DESCRIPTION = "The Mandelbulb's power iteration with a constant Julia seed"
PREFIX = "juliabulb"
FAMILY = "Bulbs"
PARAMETERS = (
    dict(name="power", label="Power", default=8.0, min=2.0, max=16.0,
         description="Exponent of the triplex power"),
    dict(name="julia", type='VECTOR', label="Julia Constant", default=(0.2, -0.45, 0.1), min=-1.5, max=1.5,
         subtype='XYZ', description="The constant added after each power (the Mandelbulb adds the point)"),
    dict(name="iterations", type='INT', label="DE Iterations", default=8, min=1, max=64, group="Detail",
         description="Iterations per distance estimate"),
    dict(name="escape_radius", label="Escape Radius", default=2.0, min=1.5, max=16.0, group="Detail",
         description="Orbit radius at which a point counts as escaped"),
)
HYBRID_DE = 'LOG'
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    dict(name="overview", eye=(0.0, 0.4, 2.9), front=(0.0, -0.14, -1.0), label="Juliabulb: overview"),
    dict(name="above", eye=(1.3, 2.1, 1.2), front=(-0.46, -0.76, -0.45), label="Juliabulb: from above"),
)


def bound(v):
    # |z^k + c| >= |z|^k - |c| >= |z| once |z| >= max(1, (1 + |c|)^(1/(k-1))),
    # and a point past the escape radius has escaped at once.
    c = math.sqrt(sum(x * x for x in v["julia"]))
    grow = max(1.0, (1.0 + c) ** (1.0 / (v["power"] - 1.0)))
    return 1.02 * min(v["escape_radius"], grow)


def _orbit(p, v):
    k, escape = v["power"], v["escape_radius"]
    c = np.asarray(v["julia"], dtype=np.float64)
    z = p.copy()
    dr = np.ones(len(p))
    r = np.linalg.norm(z, axis=1)
    alive = np.ones(len(p), dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(v["iterations"]):
            rn = np.linalg.norm(z, axis=1)
            r = np.where(alive, rn, r)
            alive &= rn <= escape
            if not alive.any():
                break
            rs = np.maximum(rn, 1e-300)
            theta = np.arctan2(np.hypot(z[:, 0], z[:, 1]), z[:, 2]) * k
            phi = np.arctan2(z[:, 1], z[:, 0]) * k
            dr = np.where(alive, k * rs ** (k - 1.0) * dr, dr)
            zn = (rs ** k)[:, None] * np.stack([np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta),
                                                np.cos(theta)], 1) + c
            z = np.where(alive[:, None], zn, z)
    return z, r, dr, alive


def de(p, v):
    _z, r, dr, _alive = _orbit(p, v)
    with np.errstate(all="ignore"):
        d = np.maximum(0.5 * np.log(np.maximum(r, 1e-300)) * r / np.maximum(dr, 1e-300), 0.0)
    return np.where(np.isfinite(d), d, 0.5 * np.maximum(np.linalg.norm(p, axis=1) - 1.2, 0.0))


def inside(p, v):
    z, _r, _dr, alive = _orbit(p, v)
    return alive & (np.linalg.norm(z, axis=1) <= v["escape_radius"])


def step(z, dr, c, v):
    """One hybrid iteration (juliabulb_iterate): c is not used."""
    k = v["power"]
    r = np.maximum(np.linalg.norm(z, axis=1), 1e-300)
    theta = np.arctan2(np.hypot(z[:, 0], z[:, 1]), z[:, 2]) * k
    phi = np.arctan2(z[:, 1], z[:, 0]) * k
    zn = (r ** k)[:, None] * np.stack([np.sin(theta) * np.cos(phi), np.sin(phi) * np.sin(theta), np.cos(theta)], 1)
    return zn + np.asarray(v["julia"], dtype=np.float64), k * r ** (k - 1.0) * dr
