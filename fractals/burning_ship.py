"""The Burning Ship (Michelitsch and Roessler, 1992) on the world plane
z = 0: z -> (|x| + i|y|)^2 conjugated, + c, from z0 = c, banded by escape
count (docs/formulas.md)."""

ID = 'BURNING_SHIP'
LABEL = "Burning Ship 2D"
DESCRIPTION = "The Burning Ship fractal on the world plane z = 0"
PREFIX = "burning_ship"
FAMILY = "2D Sets"
DIMENSIONS = 2
PARAMETERS = (
    dict(name="iterations", type='INT', label="Iterations", default=200, min=1, max=10000,
         description="Maximum iterations; points that never escape are inside (dark)"),
    dict(name="bailout", label="Bailout", default=1e5, min=4.0, max=1e10, group="Detail",
         description="Squared orbit radius at which a point counts as escaped: higher values smooth the bands"),
)
VIEWS = (
    dict(name="ship", eye=(-1.762, 0.012, 0.11), front=(0.0, 0.0, -1.0), label="Burning Ship: the little ship"),
)
