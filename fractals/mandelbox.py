"""Mandelbox (Tom Lowe, 2010): box fold, sphere fold, scale, add the point.
docs/formulas.md gives the mathematics."""

import numpy as np

ID = 'MANDELBOX'
LABEL = "Mandelbox"
DESCRIPTION = "Tom Lowe's Mandelbox: box and sphere folds, scaled"
PREFIX = "mandelbox"
FAMILY = "Boxes and Folds"
PARAMETERS = (
    dict(name="scale", label="Scale", default=2.0, min=-4.0, max=4.0,
         description="Scale after the folds (negative scales give the classic -1.5 box)"),
    dict(name="fold_limit", label="Fold Limit", default=1.0, min=0.1, max=3.0,
         description="Half size of the box fold"),
    dict(name="min_radius", label="Minimum Radius", default=0.5, min=0.01, max=2.0,
         description="Inside this radius the sphere fold scales by a constant"),
    dict(name="fixed_radius", label="Fixed Radius", default=1.0, min=0.1, max=3.0,
         description="Radius of the sphere inversion"),
    dict(name="iterations", type='INT', label="DE Iterations", default=12, min=1, max=64, group="Detail",
         description="Fold iterations per distance estimate"),
    dict(name="bailout", label="Bailout", default=1e4, min=4.0, max=1e8, group="Detail",
         description="Squared orbit radius at which a point counts as escaped"),
)
HYBRID_DE = 'LINEAR'
# |z| / |dr| is only as good as |z| is large at the bailout: with 1e4 it
# overestimates by at most 0.4 % at scale -1.5 on a lattice (2.2x with a
# bailout of 100). tests/test_formulas.py measures it.
STEP_FACTOR = 0.9
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=64.0)
VIEWS = (
    dict(name="overview", eye=(0.0, 7.0, 19.0), front=(0.0, -0.37, -1.0), label="Mandelbox: overview"),
    dict(name="corner", eye=(3.6, 3.2, 4.2), front=(-0.55, -0.45, -0.7), label="Mandelbox: corner",
         # Inside the box's corner every ray takes hundreds of steps: step
         # occlusion turned the frame black.
         look=dict(ao_strength=0.0)),
    dict(name="minus_1_5", eye=(0.0, 2.5, 7.5), front=(0.0, -0.33, -1.0), label="Mandelbox: scale -1.5",
         parameters=dict(scale=-1.5)),
)


def de(p, v):
    s, limit = v["scale"], v["fold_limit"]
    m2, f2 = v["min_radius"] ** 2, v["fixed_radius"] ** 2
    z = p.copy()
    dr = np.ones(len(p))
    alive = np.ones(len(p), dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(v["iterations"]):
            zn = np.clip(z, -limit, limit) * 2.0 - z
            r2 = np.einsum("ij,ij->i", zn, zn)
            k = np.where(r2 < m2, f2 / max(m2, 1e-30), np.where(r2 < f2, f2 / np.maximum(r2, 1e-30), 1.0))
            zn = s * (zn * k[:, None]) + p
            drn = dr * k * abs(s) + 1.0
            z = np.where(alive[:, None], zn, z)
            dr = np.where(alive, drn, dr)
            alive &= np.einsum("ij,ij->i", z, z) <= v["bailout"]
            if not alive.any():
                break
        d = np.linalg.norm(z, axis=1) / np.abs(dr)
    return np.where(np.isfinite(d), d, 0.0)


def step(z, dr, c, v):
    """One hybrid iteration (mandelbox_iterate)."""
    s, limit = v["scale"], v["fold_limit"]
    m2, f2 = v["min_radius"] ** 2, v["fixed_radius"] ** 2
    zn = np.clip(z, -limit, limit) * 2.0 - z
    r2 = np.einsum("ij,ij->i", zn, zn)
    k = np.where(r2 < m2, f2 / max(m2, 1e-30), np.where(r2 < f2, f2 / np.maximum(r2, 1e-30), 1.0))
    return s * (zn * k[:, None]) + c, dr * k * abs(s) + 1.0
