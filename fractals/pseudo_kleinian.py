"""Knighty's pseudo-Kleinian, box, sphere size, shift and thickness open
(docs/formulas.md). It fills space: no bounding ball."""

import numpy as np

ID = 'PSEUDO_KLEINIAN'
LABEL = "Pseudo-Kleinian"
DESCRIPTION = "Knighty's pseudo-Kleinian: the Hall of Pillars' family with its box, size, shift and thickness"
PREFIX = "pseudo_kleinian"
FAMILY = "Kleinian and Inversion"
PARAMETERS = (
    dict(name="box", type='VECTOR', label="Box", default=(0.92436, 0.90756, 0.92436), min=0.1, max=2.0,
         subtype='XYZ', description="Half size of the box fold"),
    dict(name="size", label="Sphere Size", default=1.0, min=0.1, max=2.0,
         description="Squared radius of the sphere inversion"),
    dict(name="shift", type='VECTOR', label="Shift", default=(0.0, 0.0, 0.0), min=-1.0, max=1.0,
         subtype='XYZ', description="Added after each fold"),
    dict(name="thickness", label="Thickness", default=0.01, min=0.0, max=0.5,
         description="Thickness of the final cylinders"),
    dict(name="iterations", type='INT', label="DE Iterations", default=10, min=1, max=40, group="Detail",
         description="Fold iterations per distance estimate"),
)
# The final max(rxy - T, |rxy z| / |z|) over the folds' product k_total
# overestimates next to the thin cylinders, measured on a lattice
# (tests/test_formulas.py): 2.6x at the defaults, 3.4x with the arches
# view's shift. The DE is scaled to stay a lower bound.
STEP_FACTOR = 0.25
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=100.0)
VIEWS = (
    dict(name="gallery", eye=(0.4, 0.3, 1.7), front=(0.1, 0.05, -1.0), label="Pseudo-Kleinian: gallery",
         look=dict(fog_density=0.3)),
    dict(name="arches", eye=(1.2, 0.6, 0.2), front=(-0.9, -0.1, 0.4), label="Pseudo-Kleinian: arches",
         parameters=dict(shift=(0.05, 0.0, 0.08)), look=dict(fog_density=0.3)),
)


def de(p, v):
    box = np.asarray(v["box"], dtype=np.float64)
    shift = np.asarray(v["shift"], dtype=np.float64)
    z = p[:, [0, 2, 1]].copy()
    k_total = np.ones(len(p))
    with np.errstate(all="ignore"):
        for _ in range(v["iterations"]):
            z = 2.0 * np.clip(z, -box, box) - z
            k = np.maximum(v["size"] / np.maximum(np.einsum("ij,ij->i", z, z), 1e-30), 1.0)
            z *= k[:, None]
            k_total *= k
            z += shift
        rxy = np.hypot(z[:, 0], z[:, 1])
        d = np.maximum(rxy - v["thickness"], np.abs(rxy * z[:, 2]) / np.maximum(np.linalg.norm(z, axis=1), 1e-30))
        d = d / k_total
    return np.where(np.isfinite(d), d, 0.0)
