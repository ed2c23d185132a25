"""Bristorbrot (Doug Bristor): a power-2 triplex map whose y and z terms
mix, z' = (x^2 - y^2 - z^2, y (2x - z), z (2x + y)) + c, and the
Mandelbulb's estimate 0.5 log(r) r / dr (docs/formulas.md)."""

import numpy as np

ID = 'BRISTORBROT'
LABEL = "Bristorbrot"
DESCRIPTION = "Doug Bristor's quadratic 3D Mandelbrot: twisted, ribbed lobes"
PREFIX = "bristorbrot"
FAMILY = "Bulbs"
PARAMETERS = (
    dict(name="iterations", type='INT', label="DE Iterations", default=14, min=1, max=64, group="Detail",
         description="Iterations per distance estimate: more shows finer ribs and costs more"),
    dict(name="escape_radius", label="Escape Radius", default=10.0, min=2.0, max=100.0, group="Detail",
         description="Orbit radius at which a point counts as escaped"),
)
HYBRID_DE = 'LOG'
# The map is not conformal, so |z|'s running derivative understates how
# fast the orbit stretches: the largest DE over the distance to the surface
# on the lobes view's lattice was 1.53 (tests/test_formulas.py). Scaled to
# stay a lower bound, with a margin.
STEP_FACTOR = 0.6
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    dict(name="lobes", eye=(-2.45, 1.0, 1.5), front=(0.82, -0.33, -0.49), label="Bristorbrot: lobes"),
)


def _square(z):
    x, y, w = z[:, 0], z[:, 1], z[:, 2]
    return np.stack([x * x - (y * y + w * w), 2.0 * x * y - y * w, 2.0 * x * w + y * w], 1)


def step(z, dr, c, v):
    """One hybrid iteration (bristorbrot_iterate): dr' = 2 |z| dr + 1."""
    return _square(z) + c, 2.0 * np.linalg.norm(z, axis=1) * dr + 1.0


def de(p, v):
    z = p.copy()
    dr = np.ones(len(p))
    alive = np.ones(len(p), dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(v["iterations"]):
            zn, drn = step(z, dr, p, v)
            z = np.where(alive[:, None], zn, z)
            dr = np.where(alive, drn, dr)
            alive &= np.linalg.norm(z, axis=1) <= v["escape_radius"]
            if not alive.any():
                break
        r = np.linalg.norm(z, axis=1)
        d = 0.5 * np.log(np.maximum(r, 1e-300)) * r / dr
    return np.where(np.isfinite(d), d, 0.0)
