"""Sierpinski tetrahedron as a kaleidoscopic IFS (Knighty), with its scale,
offset and two rotations open (docs/formulas.md)."""

import math

import numpy as np

ID = 'SIERPINSKI'
LABEL = "Sierpinski / Kaleidoscopic IFS"
DESCRIPTION = "Sierpinski tetrahedron as a kaleidoscopic IFS: folds, rotations, scale"
PREFIX = "sierpinski"
FAMILY = "Kaleidoscopic IFS"
PARAMETERS = (
    dict(name="scale", label="Scale", default=2.0, min=1.2, max=4.0,
         description="Scale of each fold (2 is the tetrahedron)"),
    dict(name="offset", type='VECTOR', label="Offset", default=(1.0, 1.0, 1.0), min=0.0, max=2.0,
         subtype='XYZ', description="Centre of the scaling: the tetrahedron's corner"),
    dict(name="angle1", label="Rotation 1", default=0.0, min=-180.0, max=180.0,
         description="Degrees about Z before the scale"),
    dict(name="angle2", label="Rotation 2", default=0.0, min=-180.0, max=180.0,
         description="Degrees about X after the scale"),
    dict(name="iterations", type='INT', label="DE Iterations", default=12, min=1, max=40, group="Detail",
         description="Levels of the IFS resolved"),
)
HYBRID_DE = 'LINEAR'
# Over-relaxation may be used: |z| - |offset| is negative inside the offset's ball.
SIGNED_DE = True
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    # Dust: the glow gives the sparse set a body.
    dict(name="overview", eye=(2.1, 1.0, 3.2), front=(-0.55, -0.25, -0.8), label="Sierpinski: overview",
         look=dict(use_glow=True, glow_strength=0.8, glow_steps=60.0)),
    dict(name="kaleidoscope", eye=(0.5, 1.2, 2.2), front=(-0.2, -0.45, -0.87), label="Sierpinski: twisted",
         parameters=dict(angle1=12.0, angle2=-6.0), look=dict(use_glow=True, glow_strength=0.8, glow_steps=60.0)),
)


def bound(v):
    # Every inverse map takes the ball of radius |offset| into itself, so
    # the level-n set lies in it (docs/formulas.md).
    return math.sqrt(sum(x * x for x in v["offset"]))


def _rot_z(z, a):
    c, s = math.cos(a), math.sin(a)
    return np.stack([c * z[:, 0] - s * z[:, 1], s * z[:, 0] + c * z[:, 1], z[:, 2]], 1)


def _rot_x(z, a):
    c, s = math.cos(a), math.sin(a)
    return np.stack([z[:, 0], c * z[:, 1] - s * z[:, 2], s * z[:, 1] + c * z[:, 2]], 1)


def _fold(z, v):
    s, o = v["scale"], np.asarray(v["offset"], dtype=np.float64)
    x, y, w = z[:, 0].copy(), z[:, 1].copy(), z[:, 2].copy()
    m = x + y < 0
    x[m], y[m] = -y[m], -x[m]
    m = x + w < 0
    x[m], w[m] = -w[m], -x[m]
    m = y + w < 0
    y[m], w[m] = -w[m], -y[m]
    return _rot_x(s * _rot_z(np.stack([x, y, w], 1), math.radians(v["angle1"])) - o * (s - 1.0),
                  math.radians(v["angle2"]))


def step(z, dr, c, v):
    """One hybrid iteration (sierpinski_iterate): c is not used."""
    return _fold(z, v), dr * v["scale"]


def de(p, v):
    s, o = v["scale"], np.asarray(v["offset"], dtype=np.float64)
    z = p.copy()
    for _ in range(v["iterations"]):
        z = _fold(z, v)
    return (np.linalg.norm(z, axis=1) - np.linalg.norm(o)) / s ** v["iterations"]
