"""The Julia set of z -> z^2 + c (Julia, Fatou, 1918) on the world plane
z = 0: the point is z0, the constant c is a parameter; banded by escape
count (docs/formulas.md)."""

ID = 'JULIA'
LABEL = "Julia 2D"
DESCRIPTION = "A quadratic Julia set on the world plane z = 0"
PREFIX = "julia"
FAMILY = "2D Sets"
DIMENSIONS = 2
PARAMETERS = (
    dict(name="c", type='VECTOR', size=2, label="Julia Constant", default=(-0.8, 0.156), min=-2.0, max=2.0,
         soft_min=-1.0, soft_max=1.0,
         description="The constant added each step: points of the Mandelbrot set give connected shapes"),
    dict(name="iterations", type='INT', label="Iterations", default=300, min=1, max=10000,
         description="Maximum iterations; points that never escape are inside (dark)"),
    dict(name="bailout", label="Bailout", default=1e5, min=4.0, max=1e10, group="Detail",
         description="Squared orbit radius at which a point counts as escaped: higher values smooth the bands"),
)
VIEWS = (
    dict(name="spirals", eye=(0.0, 0.0, 1.7), front=(0.0, 0.0, -1.0), label="Julia: spirals"),
)
