"""Amazing Surf (Kali's, with DarkBeam's additions, from Mandelbulb3D): the
Mandelbox's folds on x and y only, a sphere fold, a scale and the point
added with x and y swapped (docs/formulas.md)."""

import numpy as np

ID = 'AMAZING_SURF'
LABEL = "Amazing Surf"
DESCRIPTION = "Kali's Amazing Surf: a Mandelbox folded in x and y only, a sheet of waves and arches"
PREFIX = "amazing_surf"
FAMILY = "Boxes and Folds"
PARAMETERS = (
    dict(name="scale", label="Scale", default=2.0, min=0.5, max=3.0,
         description="Scale after the folds: low values give smooth waves, high values deep canyons"),
    dict(name="fold", type='VECTOR', size=2, label="Fold", default=(1.0, 1.0), min=0.1, max=3.0,
         description="Half size of the fold in X and Y: sets the spacing of the arches"),
    dict(name="min_radius", label="Minimum Radius", default=0.5, min=0.01, max=1.0,
         description="Inside this (squared) radius the sphere fold scales evenly: higher values open the holes"),
    dict(name="iterations", type='INT', label="DE Iterations", default=12, min=1, max=64, group="Detail",
         description="Fold iterations per distance estimate: more shows finer detail and costs more"),
    dict(name="escape_radius", label="Escape Radius", default=100.0, min=4.0, max=1e4, group="Detail",
         description="Orbit radius at which a point counts as escaped"),
)
HYBRID_DE = 'LINEAR'
# |z| / |dr| at the escape radius: at factor 1 the largest DE over the
# distance to the surface on the terrain view's lattice was 0.998
# (tests/test_formulas.py); 0.9, as the Mandelbox's at the same squared
# escape (1e4), leaves a margin.
STEP_FACTOR = 0.9
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=64.0)
VIEWS = (
    dict(name="terrain", eye=(0.3, -1.8, 0.8), front=(0.0, 0.9, -0.42), up=(0.0, 0.0, 1.0),
         parameters=dict(scale=2.7, min_radius=0.8), label="Amazing Surf: terrain"),
)


def _fold(z, c, v):
    """One iteration: fold x and y, sphere fold and scale, add c swapped;
    returns (z, the factor m)."""
    f = np.asarray(v["fold"], dtype=np.float64)
    z = z.copy()
    # |x + f| - |x - f| - x is the box fold 2 clamp(x, -f, f) - x.
    z[:, :2] = 2.0 * np.clip(z[:, :2], -f, f) - z[:, :2]
    rr = np.einsum("ij,ij->i", z, z)
    inner = np.sqrt(v["min_radius"])
    m = v["scale"] / np.where(rr < inner, inner, np.minimum(rr, 1.0))
    return z * m[:, None] + c[:, [1, 0, 2]], m


def step(z, dr, c, v):
    """One hybrid iteration (amazing_surf_iterate)."""
    z, m = _fold(z, c, v)
    return z, dr * np.abs(m) + 1.0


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
