"""Render samples: where each sample's ray leaves the pixel and the lens.

One sample is one trace of a View; anti-aliasing and depth of field are
both changes of that View, so the tracer itself is untouched (the View
also carries its sample's index, from which pipeline/lighting.py takes each
sun's direction within its disk: the shadows' penumbra):
- the sub-pixel jitter moves the frustum's offset by a fraction of a pixel;
- a lens position moves the eye across the aperture and shifts the frustum
  so that the rays still meet on the plane in focus (a thin lens).
Motion blur moves the samples in time instead (engine/final.py asks Blender
for the scene at each sample's time). Sample 0 is the pixel centre through
the lens centre at the frame's own time: the passes that must stay exact
for compositing (Depth, Normal, Steps) come from it. The others
follow the Halton sequence (bases 2, 3 for the pixel, 5, 7 for the lens), so
any prefix of the samples covers the pixel and the aperture evenly (a
low-discrepancy sequence: the error falls about as 1/N, white noise's as
1/sqrt(N)). Pure: no bpy, and no import of pipeline/params.py (a sample's
View is made by the View itself, View.moved), so pipeline/lighting.py can take
halton() from here without an import circle."""

import dataclasses
import math


def halton(index, base):
    """The radical inverse of index in base (index >= 1): in [0, 1)."""
    f, r = 1.0, 0.0
    i = index
    while i > 0:
        f /= base
        r += f * (i % base)
        i //= base
    return r


def pixel_offset(k):
    """Sample k's offset from the pixel centre, in pixels, in [-0.5, 0.5)."""
    if k == 0:
        return 0.0, 0.0
    return halton(k, 2) - 0.5, halton(k, 3) - 0.5


def shutter_offset(k, shutter, position='CENTER'):
    """Sample k's time within the shutter, in frames from the frame's own
    time (Blender's Motion Blur: Shutter in frames, Position CENTER, START
    or END of the interval; Halton base 17; sample 0 at the frame)."""
    if k == 0:
        return 0.0
    u = halton(k, 17)
    if position == 'START':
        return shutter * u
    if position == 'END':
        return -shutter * u
    return shutter * (u - 0.5)


@dataclasses.dataclass(frozen=True)
class Lens:
    """A thin lens: aperture radius and focus distance in world units (the
    focus along the view direction), blades (0: round) and their rotation
    in radians, and the aperture's width / height (anamorphic ratio)."""
    radius: float
    focus: float
    blades: int = 0
    rotation: float = 0.0
    ratio: float = 1.0


def _disk(u, v):
    """Shirley and Chiu's concentric map of the unit square onto the unit
    disk: area-preserving, so an even set of (u, v) stays even."""
    a, b = 2.0 * u - 1.0, 2.0 * v - 1.0
    if a == 0.0 and b == 0.0:
        return 0.0, 0.0
    if abs(a) > abs(b):
        r, phi = a, (math.pi / 4.0) * (b / a)
    else:
        r, phi = b, math.pi / 2.0 - (math.pi / 4.0) * (a / b)
    return r * math.cos(phi), r * math.sin(phi)


def _polygon(u, v, blades, rotation):
    """A point of the regular polygon with `blades` corners on the unit
    circle, even in area: u picks the triangle (corner, centre, next corner)
    and the point in it, v the point across it."""
    n = int(blades)
    side = min(int(u * n), n - 1)
    u = u * n - side
    # Uniform in the triangle (centre, c0, c1): sqrt for even area.
    s = math.sqrt(u)
    a0 = rotation + 2.0 * math.pi * side / n
    a1 = a0 + 2.0 * math.pi / n
    x = s * ((1.0 - v) * math.cos(a0) + v * math.cos(a1))
    y = s * ((1.0 - v) * math.sin(a0) + v * math.sin(a1))
    return x, y


def lens_offset(k, lens):
    """Sample k's point on the aperture (world units along right, up)."""
    if lens is None or k == 0:
        return 0.0, 0.0
    u, v = halton(k, 5), halton(k, 7)
    x, y = _polygon(u, v, lens.blades, lens.rotation) if lens.blades >= 3 else _disk(u, v)
    return x * lens.radius * math.sqrt(lens.ratio), y * lens.radius / math.sqrt(lens.ratio)


def sample_view(view, k, lens=None):
    """The View of sample k: jittered within the pixel and, with a lens
    (perspective only), seen from its point on the aperture."""
    if k == 0:
        return view
    jx, jy = pixel_offset(k)
    sx, sy, ox, oy = view.frustum
    ox += sx * 2.0 * jx / view.width
    oy += sy * 2.0 * jy / view.height
    eye = view.eye
    if lens is not None and lens.radius > 0.0 and not view.ortho:
        lx, ly = lens_offset(k, lens)
        eye = view.eye + lx * view.right + ly * view.up
        # The ray through (ndc) from the moved eye still meets the point of
        # the focus plane that the centre eye's ray meets.
        ox -= lx / lens.focus
        oy -= ly / lens.focus
    return view.moved(eye, (sx, sy, ox, oy), k)


def uncached(desc):
    """A frame's Description as given, but without the temporal cache (a
    sample after the first is not a frame's ray set): every other
    acceleration stays."""
    if desc.settings.acceleration == 'TEMPORAL_CACHE':
        return desc.replace(acceleration='NONE')
    return desc
