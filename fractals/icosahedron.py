"""Icosahedron as a kaleidoscopic IFS (Knighty): the icosahedral mirror
prefolds once, then per iteration abs, one mirror and a scale about the
offset (docs/formulas.md)."""

import math

import numpy as np

ID = 'ICOSAHEDRON'
LABEL = "Icosahedron / Kaleidoscopic IFS"
DESCRIPTION = "Knighty's icosahedral kaleidoscopic IFS: mirror folds, then a scale about a corner"
PREFIX = "icosahedron"
FAMILY = "Kaleidoscopic IFS"
PARAMETERS = (
    dict(name="scale", label="Scale", default=2.0, min=1.2, max=4.0,
         description="How much each fold shrinks the copies"),
    dict(name="phi", label="Mirror Angle", default=1.618, min=1.0, max=2.5,
         description="Tilts the mirrors: the golden ratio (1.618) gives the icosahedron, other values break it open"),
    dict(name="offset", type='VECTOR', label="Offset", default=(0.850650808, 0.525731112, 0.0), min=0.0, max=1.5,
         subtype='XYZ', description="Corner the copies are scaled towards (the default is an icosahedron's vertex)"),
    dict(name="iterations", type='INT', label="DE Iterations", default=13, min=1, max=40, group="Detail",
         description="Levels of the fractal resolved: more shows finer copies and costs more"),
)
HYBRID_DE = 'LINEAR'
SIGNED_DE = True
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    dict(name="snowflake", eye=(1.15, 0.75, 1.6), front=(-0.545, -0.356, -0.759), parameters=dict(scale=2.6), label="Icosahedron: snowflake"),
)


def _normal(x, y, z):
    n = np.array([x, y, z], dtype=np.float64)
    return n / np.linalg.norm(n)


def _mirrors(phi):
    """The three mirror normals n1, n2, n3 (they depend on the angle)."""
    return _normal(-phi, phi - 1.0, 1.0), _normal(1.0, -phi, phi + 1.0), _normal(0.0, 0.0, -1.0)


def bound(v):
    # abs and the mirrors are isometries and each inverse scale takes the
    # ball of radius |offset| into itself: the level-n set lies in it.
    return math.sqrt(sum(x * x for x in v["offset"]))


def _reflect(z, n):
    """Reflect the points on the positive side of the plane through 0 with normal n."""
    t = z @ n
    return z - 2.0 * np.maximum(t, 0.0)[:, None] * n


def _body(z, v, n1):
    s, o = v["scale"], np.asarray(v["offset"], dtype=np.float64)
    return s * _reflect(np.abs(z), n1) - o * (s - 1.0)


def step(z, dr, c, v):
    """One hybrid iteration (icosahedron_iterate: the loop's body, without
    the prefolds); c is not used."""
    return _body(z, v, _mirrors(v["phi"])[0]), dr * v["scale"]


def de(p, v):
    n1, n2, n3 = _mirrors(v["phi"])
    z = np.abs(p)
    for n in (n1, n2, n3, n2):
        z = _reflect(z, n)
    for _ in range(v["iterations"]):
        z = _body(z, v, n1)
    return (np.linalg.norm(z, axis=1) - np.linalg.norm(v["offset"])) / v["scale"] ** v["iterations"]
