"""ABox Mod Kali (Kali's, from Mandelbulb3D): z' = a - |z|, a sphere fold
that scales by scale / clamp(r^2, min, 1), then the point added
(docs/formulas.md)."""

import numpy as np

ID = 'ABOX_MOD_KALI'
LABEL = "ABox Mod Kali"
DESCRIPTION = "Kali's box variation: a mirror fold towards a corner, a sphere fold and a scale"
PREFIX = "abox_mod_kali"
FAMILY = "Boxes and Folds"
PARAMETERS = (
    dict(name="scale", label="Scale", default=2.5, min=0.5, max=3.0,
         description="Scale after the folds: below 2 the chambers fill all space, above it they close into a cube"),
    dict(name="corner", type='VECTOR', label="Fold Corner", default=(0.5, 0.5, 0.5), min=0.0, max=2.0,
         subtype='XYZ', description="Each coordinate's size is subtracted from this: reshapes the chambers"),
    dict(name="min_radius", label="Minimum Radius", default=0.6, min=0.01, max=1.0,
         description="Inside this (squared) radius the sphere fold scales evenly: higher values fill the holes"),
    dict(name="iterations", type='INT', label="DE Iterations", default=14, min=1, max=64, group="Detail",
         description="Fold iterations per distance estimate: more shows finer detail and costs more"),
    dict(name="escape_radius", label="Escape Radius", default=100.0, min=4.0, max=1e4, group="Detail",
         description="Orbit radius at which a point counts as escaped"),
)
HYBRID_DE = 'LINEAR'
# |z| / |dr| at the escape radius: at factor 1 the largest DE over the
# distance to the surface on the cube view's lattice was 0.98
# (tests/test_formulas.py); 0.9 leaves the Mandelbox's margin.
STEP_FACTOR = 0.9
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=64.0)
VIEWS = (
    dict(name="cube", eye=(3.4, 2.75, 4.85), front=(-0.54, -0.42, -0.73), label="ABox Mod Kali: cube"),
)


def step(z, dr, c, v):
    """One hybrid iteration (abox_mod_kali_iterate)."""
    z = np.asarray(v["corner"], dtype=np.float64) - np.abs(z)
    rr = np.einsum("ij,ij->i", z, z)
    lo = v["min_radius"]
    m = v["scale"] / np.where(rr < lo, lo, np.minimum(rr, 1.0))
    return z * m[:, None] + c, dr * np.abs(m) + 1.0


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
        d = np.linalg.norm(z, axis=1) / np.abs(dr)
    return np.where(np.isfinite(d), d, 0.0)
