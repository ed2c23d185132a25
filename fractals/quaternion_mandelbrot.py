"""Quaternion Mandelbrot set q -> q^2 + c, c = (x, y, z, slice): a 3D
slice of the 4D set (docs/formulas.md)."""

import numpy as np

ID = 'QUATERNION_MANDELBROT'
LABEL = "Quaternion Mandelbrot"
DESCRIPTION = "A 3D slice of the 4D quaternion Mandelbrot set of q^2 + c"
PREFIX = "quaternion_mandelbrot"
FAMILY = "4D and Hypercomplex"
PARAMETERS = (
    dict(name="slice", label="Slice", default=0.0, min=-1.5, max=1.5,
         description="The fourth coordinate of the slice drawn: 0 is the Mandelbrot set turned about its axis"),
    dict(name="iterations", type='INT', label="DE Iterations", default=14, min=1, max=64, group="Detail",
         description="Iterations per distance estimate: more shows finer buds and costs more"),
    dict(name="escape_radius", label="Escape Radius", default=10.0, min=2.0, max=100.0, group="Detail",
         description="Orbit radius at which a point counts as escaped"),
)
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    dict(name="trumpet", eye=(-2.4, 0.86, 1.32), front=(0.75, -0.3, -0.59), parameters=dict(slice=0.25),
         label="Quaternion Mandelbrot: trumpet"),
)


def bound(v):
    # |q^2 + c| >= |q|^2 - |c|: past 2 (and past |c|) an orbit grows for
    # good, and the set lies within |c| <= 2 (the 2D set's radius; the
    # slice adds to |c|, so only c within 2 of the origin can stay).
    return 2.0


def de(p, v):
    c = np.concatenate([p, np.full((len(p), 1), float(v["slice"]))], 1)
    q = c.copy()
    dr = np.ones(len(p))
    r = np.linalg.norm(q, axis=1)
    alive = np.ones(len(p), dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(v["iterations"]):
            a, u = q[:, :1], q[:, 1:]
            qn = np.concatenate([a * a - np.sum(u * u, axis=1, keepdims=True), 2.0 * a * u], 1) + c
            drn = 2.0 * r * dr + 1.0
            q = np.where(alive[:, None], qn, q)
            dr = np.where(alive, drn, dr)
            r = np.linalg.norm(q, axis=1)
            alive &= r <= v["escape_radius"]
            if not alive.any():
                break
        d = 0.5 * np.log(np.maximum(r, 1e-300)) * r / dr
    return np.where(np.isfinite(d), d, 0.0)
