"""Octahedron as a kaleidoscopic IFS (Knighty): four reflection folds and a
scale about the offset (docs/formulas.md)."""

import math

import numpy as np

ID = 'OCTAHEDRON'
LABEL = "Octahedron / Kaleidoscopic IFS"
DESCRIPTION = "Knighty's octahedral kaleidoscopic IFS: mirror folds, then a scale about a corner"
PREFIX = "octahedron"
FAMILY = "Kaleidoscopic IFS"
PARAMETERS = (
    dict(name="scale", label="Scale", default=2.0, min=1.2, max=4.0,
         description="How much each fold shrinks the copies (2 gives the octahedron's edges touching)"),
    dict(name="offset", type='VECTOR', label="Offset", default=(1.0, 0.0, 0.0), min=0.0, max=1.5,
         subtype='XYZ', description="Corner the copies are scaled towards: moves them apart or together"),
    dict(name="iterations", type='INT', label="DE Iterations", default=13, min=1, max=40, group="Detail",
         description="Levels of the fractal resolved: more shows finer copies and costs more"),
)
HYBRID_DE = 'LINEAR'
# Over-relaxation may be used: |z| - |offset| is negative inside the offset's ball.
SIGNED_DE = True
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    dict(name="crystal", eye=(1.25, 0.8, 1.7), front=(-0.556, -0.347, -0.756), parameters=dict(scale=2.0, offset=(1.0, 0.25, 0.25)), label="Octahedron: crystal"),
)

# The four mirror planes' unit normals, in the order the folds reflect.
_NORMALS = np.array([[1.0, 1.0, 0.0], [1.0, 0.0, 1.0], [1.0, -1.0, 0.0], [1.0, 0.0, -1.0]]) / math.sqrt(2.0)


def bound(v):
    # The folds are isometries and each inverse scale takes the ball of
    # radius |offset| into itself, so the level-n set lies in it.
    return math.sqrt(sum(x * x for x in v["offset"]))


def _fold(z, v):
    s, o = v["scale"], np.asarray(v["offset"], dtype=np.float64)
    for n in _NORMALS:
        t = z @ n
        z = z - 2.0 * np.minimum(t, 0.0)[:, None] * n
    return s * z - o * (s - 1.0)


def step(z, dr, c, v):
    """One hybrid iteration (octahedron_iterate): c is not used."""
    return _fold(z, v), dr * v["scale"]


def de(p, v):
    z = p.copy()
    for _ in range(v["iterations"]):
        z = _fold(z, v)
    return (np.linalg.norm(z, axis=1) - np.linalg.norm(v["offset"])) / v["scale"] ** v["iterations"]
