"""Hybrid: alternate the iterations of up to three registered formulas
(Mandelbulber's and Mandelbulb3D's hybrid mode; docs/formulas.md). Its
members are the formulas whose spec has HYBRID_DE and a numpy step()."""

import numpy as np

ID = 'HYBRID'
LABEL = "Hybrid"
DESCRIPTION = "Alternate the iterations of two or three formulas (each keeps its own parameters)"
PREFIX = "hybrid"
FAMILY = "Hybrids"
MEMBERS = True
PARAMETERS = (
    dict(name="formula_a", type='ENUM', items='FORMULAS', label="First", default='MANDELBULB', group="Sequence",
         description="The first formula of the sequence"),
    dict(name="iterations_a", type='INT', label="First Iterations", default=1, min=0, max=16, group="Sequence",
         description="Iterations of the first formula in each round"),
    dict(name="formula_b", type='ENUM', items='FORMULAS', label="Second", default='MANDELBOX', group="Sequence",
         description="The second formula of the sequence"),
    dict(name="iterations_b", type='INT', label="Second Iterations", default=1, min=0, max=16, group="Sequence",
         description="Iterations of the second formula in each round"),
    dict(name="formula_c", type='ENUM', items='FORMULAS', label="Third", default='MANDELBULB', group="Sequence",
         description="The third formula of the sequence"),
    dict(name="iterations_c", type='INT', label="Third Iterations", default=0, min=0, max=16, group="Sequence",
         description="Iterations of the third formula in each round (0: two formulas only)"),
    dict(name="iterations", type='INT', label="DE Iterations", default=10, min=1, max=64, group="Detail",
         description="Iterations in all per distance estimate"),
    dict(name="bailout", label="Bailout", default=16.0, min=4.0, max=1e6, group="Detail",
         description="Squared orbit radius at which a point counts as escaped"),
    dict(name="distance_estimate", type='ENUM', label="Distance Estimate", default='LINEAR', group="Detail",
         items=(('LINEAR', "Linear", "|z| / dr: folding formulas (Mandelbox, IFS)"),
                ('LOG', "Logarithmic", "0.5 log|z| |z| / dr: power formulas (Mandelbulb)")),
         description="How the orbit's end becomes a distance"),
)
# Mixed members' running derivative is a cruder bound than each formula's
# own. Measured on a lattice (tests/test_formulas.py, largest DE over the
# distance to the surface): 1.18 for the default Mandelbulb/Mandelbox, 1.00
# with the log estimate, 0.88 Mandelbulb x2/Sierpinski (log), 0.75
# Mandelbulb x2/Menger; but 4.4-6.6 where the Mandelbox leads a power or IFS
# member: such sequences need Step Scale (Quality) at 0.15 or below.
STEP_FACTOR = 0.5
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=64.0)
VIEWS = (
    dict(name="bulb_box", eye=(0.0, 0.7, 2.5), front=(0.0, -0.27, -1.0), label="Hybrid: Mandelbulb and Mandelbox"),
    dict(name="bulb_sierpinski", eye=(2.0, 1.4, 2.4), front=(-0.6, -0.42, -0.68),
         label="Hybrid: Mandelbulb and Sierpinski",
         parameters=dict(formula_b='SIERPINSKI', iterations_a=2, iterations_b=1, distance_estimate='LOG')),
)


def de(p, v):
    counts = [v["iterations_a"], v["iterations_b"], v["iterations_c"]]
    ids = [v["formula_a"], v["formula_b"], v["formula_c"]]
    z = p.copy()
    dr = np.ones(len(p))
    if sum(counts) > 0:
        alive = np.ones(len(p), dtype=bool)
        slot, left = 0, counts[0]
        with np.errstate(all="ignore"):
            for _ in range(v["iterations"]):
                while left <= 0:
                    slot = (slot + 1) % 3
                    left = counts[slot]
                step, values = v["members"][ids[slot]]
                zn, drn = step(z, dr, p, values)
                z = np.where(alive[:, None], zn, z)
                dr = np.where(alive, drn, dr)
                left -= 1
                alive &= np.einsum("ij,ij->i", z, z) <= v["bailout"]
                if not alive.any():
                    break
    with np.errstate(all="ignore"):
        r = np.linalg.norm(z, axis=1)
        adr = np.maximum(np.abs(dr), 1e-300)
        d = 0.5 * np.log(np.maximum(r, 1e-300)) * r / adr if v["distance_estimate"] == 'LOG' else r / adr
    return np.where(np.isfinite(d), d, 0.0)
