"""The 2D Mandelbrot set on the world plane z = 0, banded by escape count
as the MSc report drew it."""

import json
import os

ID = 'MANDELBROT'
LABEL = "Mandelbrot 2D"
DESCRIPTION = "The 2D Mandelbrot set on the world plane z = 0"
PREFIX = "mandelbrot"
FAMILY = "2D Sets"
DIMENSIONS = 2
PARAMETERS = (
    dict(name="start", label="Start", default=0.0, min=-2.0, max=2.0, soft_min=-0.75, soft_max=0.75,
         description="Real start value z0 of the iteration"),
    dict(name="iterations", type='INT', label="Iterations", default=500, min=1, max=10000,
         description="Maximum iterations; points that never escape are inside (white)"),
)
VIEW_GROUP = "mandelbrot_2d"

# The report's 2D "camera eye" (0.25, 0) was subtracted from the pixel
# position (c = uv - eye): looking down -Z from 2 units, the image plane's
# half-height 1 spans c.imag in [-1, 1] about c = -0.25.
_DATA = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "data", "seed-scenes.json")
with open(_DATA, encoding="utf-8") as _f:
    _ex, _ey, _ez = json.load(_f)["fractals"]["mandelbrot_2d"]["camera_eye"]
VIEWS = (dict(name="default", eye=(-_ex, -_ey, 2.0), front=(0.0, 0.0, -1.0), label="Mandelbrot: the whole set"),)
