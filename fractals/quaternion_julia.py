"""Quaternion Julia set q -> q^2 + c, a 3D slice of 4D (docs/formulas.md)."""

import math

import numpy as np

ID = 'QUATERNION_JULIA'
LABEL = "Quaternion Julia"
DESCRIPTION = "A 3D slice of the quaternion Julia set of q^2 + c"
PREFIX = "quaternion_julia"
FAMILY = "4D and Hypercomplex"
PARAMETERS = (
    dict(name="c", type='VECTOR', size=4, label="Julia Constant", default=(-0.291, -0.399, 0.339, 0.437),
         min=-2.0, max=2.0, soft_min=-1.0, soft_max=1.0, description="The constant c of q^2 + c (4D)"),
    dict(name="slice", label="Slice", default=0.0, min=-2.0, max=2.0,
         description="The fourth coordinate of the 3D slice drawn"),
    dict(name="iterations", type='INT', label="DE Iterations", default=11, min=1, max=64, group="Detail",
         description="Iterations per distance estimate"),
    dict(name="bailout", label="Bailout", default=16.0, min=4.0, max=1e4, group="Detail",
         description="Squared radius at which an orbit counts as escaped"),
)
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)
VIEWS = (
    dict(name="overview", eye=(0.0, 0.3, 3.0), front=(0.0, -0.1, -1.0), label="Quaternion Julia: overview"),
    dict(name="side", eye=(2.4, 1.2, 0.9), front=(-0.85, -0.42, -0.32), label="Quaternion Julia: side"),
    dict(name="slice", eye=(0.0, 2.6, 0.6), front=(0.0, -1.0, -0.23), label="Quaternion Julia: slice 0.3",
         parameters=dict(slice=0.3)),
)


def bound(v):
    # Past R = (1 + sqrt(1 + 4|c|)) / 2, |q^2 + c| >= |q|^2 - |c| > |q|: the
    # orbit escapes; a 3D point's quaternion is at least as long as it.
    c = math.sqrt(sum(x * x for x in v["c"]))
    return 0.5 * (1.0 + math.sqrt(1.0 + 4.0 * c))


def _square(q):
    return np.concatenate([(q[:, 0] ** 2 - np.einsum("ij,ij->i", q[:, 1:], q[:, 1:]))[:, None],
                           2.0 * q[:, :1] * q[:, 1:]], 1)


def _orbit(p, v):
    q = np.concatenate([p, np.full((len(p), 1), v["slice"])], 1)
    c = np.asarray(v["c"], dtype=np.float64)
    dq = np.ones(len(p))
    alive = np.ones(len(p), dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(v["iterations"]):
            dqn = 2.0 * np.linalg.norm(q, axis=1) * dq
            qn = _square(q) + c
            q = np.where(alive[:, None], qn, q)
            dq = np.where(alive, dqn, dq)
            alive &= np.einsum("ij,ij->i", q, q) <= v["bailout"]
            if not alive.any():
                break
    return q, dq, alive


def de(p, v):
    q, dq, _alive = _orbit(p, v)
    r = np.linalg.norm(q, axis=1)
    with np.errstate(all="ignore"):
        d = 0.5 * r * np.log(np.maximum(r, 1e-300)) / np.maximum(dq, 1e-300)
    return np.where(np.isfinite(d), d, 0.0)


def inside(p, v):
    return _orbit(p, v)[2]
