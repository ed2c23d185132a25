"""Menger sponge as a fold IFS (after Knighty): docs/formulas.md."""

import math

import numpy as np

ID = 'MENGER'
LABEL = "Menger Sponge"
DESCRIPTION = "The Menger sponge as a folding IFS (scale and offset open)"
PREFIX = "menger"
FAMILY = "Kaleidoscopic IFS"
PARAMETERS = (
    dict(name="scale", label="Scale", default=3.0, min=2.0, max=4.0,
         description="Scale of each fold (3 is the sponge)"),
    dict(name="offset", type='VECTOR', label="Offset", default=(1.0, 1.0, 1.0), min=0.0, max=2.0,
         subtype='XYZ', description="Centre of the scaling (1, 1, 1 is the sponge)"),
    dict(name="iterations", type='INT', label="DE Iterations", default=5, min=1, max=12, group="Detail",
         description="Levels of the sponge resolved"),
)
HYBRID_DE = 'LINEAR'
# Over-relaxation may be used: the unit box's distance is negative inside.
SIGNED_DE = True
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    dict(name="overview", eye=(2.2, 1.9, 2.6), front=(-0.58, -0.5, -0.64), label="Menger Sponge: overview"),
    dict(name="face", eye=(0.12, 0.05, 1.6), front=(0.0, 0.0, -1.0), label="Menger Sponge: into a face"),
)


def bound(v):
    # After the sort z.x is the largest component and z'.x = s z.x - o.x (s-1):
    # past max(1, max o) the largest component grows every iteration and
    # the unit box is never reached (docs/formulas.md).
    return math.sqrt(3.0) * max(1.0, max(v["offset"]))


def _fold(z, s, o):
    z = np.abs(z)
    x, y, w = z[:, 0].copy(), z[:, 1].copy(), z[:, 2].copy()
    sw = x < y
    x[sw], y[sw] = y[sw], x[sw].copy()
    sw = x < w
    x[sw], w[sw] = w[sw], x[sw].copy()
    sw = y < w
    y[sw], w[sw] = w[sw], y[sw].copy()
    z = np.stack([x, y, w], 1) * s - np.asarray(o) * (s - 1.0)
    shift = z[:, 2] < -0.5 * o[2] * (s - 1.0)
    z[shift, 2] += o[2] * (s - 1.0)
    return z


def de(p, v):
    s, o = v["scale"], tuple(v["offset"])
    z = p.copy()
    for _ in range(v["iterations"]):
        z = _fold(z, s, o)
    q = np.abs(z) - 1.0
    box = np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(1), 0.0)
    return box / s ** v["iterations"]


def step(z, dr, c, v):
    """One hybrid iteration (menger_iterate): c is not used."""
    return _fold(z, v["scale"], tuple(v["offset"])), dr * v["scale"]
