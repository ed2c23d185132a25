"""Image-based lighting from the scene's World: an Environment Texture
feeding the World's Background node, baked when the World changes into what
Lit shading reads (shaders/trace_lib.glsl FT_ENV):
- the background: the image itself, at most 1024 x 512 (area means), the
  misses' colour;
- the diffuse light: the image's irradiance as 9 spherical-harmonic
  coefficients (Ramamoorthi and Hanrahan 2001), already divided by pi, so
  that a white surface facing a direction reads the mean of the sky's
  radiance over its hemisphere, cosine-weighted; 9 vec4s in the parameter
  block, no texture;
- the specular light: Roughness 0 the background itself, then the image
  blurred for Roughness 0.25, 0.5, 0.75 and 1 (a Phong lobe of GGX's
  alpha, exponent 2 / alpha^2 - 2, about the mirror direction), 64 x 32
  each (0.2 s a World change on a CPU core), stacked in one texture.
Directions map to the image as Cycles' Environment Texture (Equirectangular)
maps them, Blender's world axes (Z up): u = 0.5 - atan2(y, x) / 2 pi,
v = 0.5 + atan2(z, |xy|) / pi. The image's pixels, the World's nodes and
Strength are read through Blender's own API (Image.pixels, the node tree);
a Mapping node or other nodes between them are not followed (then the
World's colour lights, as before).

The bake is kept per (the image's pixels, Strength), never per where the
World or the image lives (Blender hands a new image the memory of one just
freed): a frame that finds the same pays a read and a digest of the image's
pixels, once a frame (look_again). The GPU textures are made in the drawing
context on first use (pipeline/environment.py) and freed with the shaders."""

import math
import zlib

import numpy as np

# The blurred specular levels: Roughness 0.25, 0.5, 0.75, 1 (0: the background).
from ..pipeline.environment import LEVELS


LEVEL_SIZE = (64, 32)
MAX_BACKGROUND = (1024, 512)

_baked = {}      # key -> Bake (the last few)


class Bake:
    """What Lit shading reads of a World's image (plain arrays; the GPU
    textures are pipeline/environment.py's, made from these)."""

    def __init__(self, key, background, levels, sh):
        self.key = key
        self.background = background  # (H, W, 4) float32, row 0 at the bottom (-Z)
        self.levels = levels          # (LEVELS * 32, 64, 4) float32, Roughness 0.25 at the bottom
        self.sh = sh                  # (9, 3) float64: irradiance / pi


def environment_node(world):
    """(Environment Texture node, Background Strength) lighting the World,
    or None: its active World Output's Surface from a Background node whose
    Color comes straight from an Environment Texture with an image."""
    from .. import compat
    if world is None or not compat.world_uses_nodes(world):
        return None
    nodes = world.node_tree.nodes
    outputs = [n for n in nodes if n.type == 'OUTPUT_WORLD']
    out = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
    if out is None or not out.inputs["Surface"].is_linked:
        return None
    bg = out.inputs["Surface"].links[0].from_node
    if bg.type != 'BACKGROUND' or not bg.inputs["Color"].is_linked:
        return None
    tex = bg.inputs["Color"].links[0].from_node
    if tex.type != 'TEX_ENVIRONMENT' or tex.image is None or tex.projection != 'EQUIRECTANGULAR':
        return None
    return tex, float(bg.inputs["Strength"].default_value)


# Image uid -> (its state when last read, the digest of its pixels then);
# the uids read since look_again().
_digests = {}
_looked = set()


def look_again():
    """Read each World image's pixels again at its next prepare(): called
    once a final frame and once a viewport update (engine/render_engine.py).
    Blender tells an add-on nothing when an image's file is reloaded (no
    depsgraph update; has_data comes back as soon as anything draws it), so
    a frame digests its image once; the same frame's later prepare()s (its
    samples, the viewport's redraws) reuse that."""
    _looked.clear()


def _state(image):
    """What says an image is the one last read: its session-wide unique id
    (a new image in a freed one's memory gets a new one, where as_pointer()
    repeats), its file and size."""
    uid = getattr(image, "session_uid", None)
    return (uid if uid is not None else image.as_pointer(), image.filepath, tuple(image.size), image.channels)


def _pixels_and_digest(image):
    """(the image's pixels as read now, or None where this frame read them
    already, the digest of its pixels): what the bake is keyed on. An
    edited (dirty) or unloaded image is read every time."""
    state = _state(image)
    known = _digests.get(state[0])
    if known is not None and known[0] == state and state[0] in _looked and image.has_data and not image.is_dirty:
        return None, known[1]
    pixels = _read_pixels(image)
    # crc32 runs at memory speed (2048x1024 RGBA: 3 ms to read, 6 ms to digest).
    digest = tuple(image.size) + (image.channels, zlib.crc32(pixels))
    _digests[state[0]] = (state, digest)
    _looked.add(state[0])
    return pixels, digest


def _read_pixels(image):
    w, h = image.size
    if w < 2 or h < 1:
        raise ValueError("World Environment Texture %r has no pixels (size %dx%d)" % (image.name, w, h))
    pixels = np.empty(w * h * image.channels, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    return pixels


def prepare(world):
    """The Bake of the World's environment (baked now if the World
    changed); None without one."""
    found = environment_node(world)
    if found is None:
        return None
    tex, strength = found
    if not math.isfinite(strength) or strength < 0.0:
        raise ValueError("World Background Strength must be finite and >= 0, got %r" % strength)
    image = tex.image
    pixels, digest = _pixels_and_digest(image)
    # What the light is made of, never where the World or the image lives.
    key = digest + (strength,)
    bake = _baked.get(key)
    if bake is None:
        if pixels is None:
            pixels = _read_pixels(image)
        w, h = image.size
        rgb = pixels.reshape(h, w, image.channels)[..., :3].astype(np.float64) * strength
        if not np.isfinite(rgb).all():
            raise ValueError("World Environment Texture %r has pixels that are not finite" % image.name)
        bake = bake_image(key, rgb)
        while len(_baked) >= 4:
            _baked.pop(next(iter(_baked)))
        _baked[key] = bake
    return bake


def _area_mean(rgb, size):
    """rgb resampled to size (w, h) by the mean of the pixels each covers
    (nearest where the image is smaller)."""
    h, w = rgb.shape[:2]
    tw, th = size
    ys = np.minimum((np.arange(th + 1) * h) // th, h)
    xs = np.minimum((np.arange(tw + 1) * w) // tw, w)
    # Cumulative sums: the mean over each block, blocks at least a pixel.
    c = np.zeros((h + 1, w + 1, 3))
    c[1:, 1:] = rgb.cumsum(0).cumsum(1)
    y0, y1 = ys[:-1], np.maximum(ys[1:], ys[:-1] + 1)
    x0, x1 = xs[:-1], np.maximum(xs[1:], xs[:-1] + 1)
    y1, x1 = np.minimum(y1, h), np.minimum(x1, w)
    y0, x0 = np.minimum(y0, y1 - 1), np.minimum(x0, x1 - 1)
    s = c[y1][:, x1] - c[y0][:, x1] - c[y1][:, x0] + c[y0][:, x0]
    return s / ((y1 - y0)[:, None, None] * (x1 - x0)[None, :, None])


def directions(w, h):
    """(h, w, 3) unit directions of an equirectangular image's pixel
    centres (row 0 at the bottom) and (h, w) their solid angles."""
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    phi = (0.5 - u) * 2.0 * math.pi           # atan2(y, x)
    lat = (v - 0.5) * math.pi                 # atan2(z, |xy|)
    cl = np.cos(lat)[:, None]
    d = np.stack([cl * np.cos(phi)[None, :], cl * np.sin(phi)[None, :], np.sin(lat)[:, None] * np.ones((1, w))],
                 axis=-1)
    omega = (2.0 * math.pi / w) * (math.pi / h) * np.cos(lat)[:, None] * np.ones((1, w))
    return d, omega


def sh_basis(d):
    """The 9 real spherical harmonics at unit directions d (..., 3)."""
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return np.stack([0.282095 * np.ones_like(x), 0.488603 * y, 0.488603 * z, 0.488603 * x,
                     1.092548 * x * y, 1.092548 * y * z, 0.315392 * (3.0 * z * z - 1.0), 1.092548 * x * z,
                     0.546274 * (x * x - y * y)], axis=-1)


# The clamped cosine's bands (A_l / pi): irradiance / pi from radiance.
_BANDS = np.array([1.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25, 0.25, 0.25, 0.25, 0.25])


def bake_image(key, rgb):
    """A Bake from an equirectangular (h, w, 3) radiance image, row 0 at
    the bottom (as Image.pixels)."""
    h, w = rgb.shape[:2]
    bw, bh = min(w, MAX_BACKGROUND[0]), min(h, MAX_BACKGROUND[1])
    background = _area_mean(rgb, (bw, bh)) if (bw, bh) != (w, h) else rgb
    # Diffuse: project a 64 x 32 copy onto the harmonics.
    small = _area_mean(rgb, LEVEL_SIZE)
    d, omega = directions(*LEVEL_SIZE)
    y = sh_basis(d)
    sh = np.einsum('hwk,hwc,hw->kc', y, small, omega) * _BANDS[:, None]
    # Specular: Phong lobes of alpha = r^2 about each texel's direction.
    flat_d = d.reshape(-1, 3).astype(np.float32)
    flat_w = (small * omega[..., None]).reshape(-1, 3).astype(np.float32)
    flat_omega = omega.reshape(-1).astype(np.float32)
    cosines = np.clip(flat_d @ flat_d.T, 1e-30, 1.0)
    log_cos = np.log(cosines)
    levels = []
    for i in range(1, LEVELS + 1):
        alpha = (i / LEVELS) ** 2
        power = max(2.0 / (alpha * alpha) - 2.0, 0.0)
        c = np.exp(power * log_cos) * (cosines > 1e-29)
        out = (c @ flat_w) / np.maximum(c @ flat_omega, 1e-30)[:, None]
        levels.append(out.reshape(small.shape))
    def rgba(a):
        return np.concatenate([a, np.ones(a.shape[:2] + (1,))], axis=-1).astype(np.float32)
    return Bake(key, rgba(background), rgba(np.concatenate(levels, axis=0)), sh)


def free():
    """Forget every bake and digest (unregister)."""
    _digests.clear()
    _looked.clear()
    _baked.clear()
