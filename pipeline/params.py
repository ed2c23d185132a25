"""The parameter block (uniform buffer) built from settings and a camera view.

Pure functions of plain values: no bpy, no gpu, so tests and tools can
build and inspect a block anywhere. The layout comes from
shaders/params.glsl, parsed once, so the struct is defined in one place.
"""

import functools
import math
import re
import struct

import numpy as np

from .. import fractals, shaders
from . import colour, environment, lighting, options

_FIELD = re.compile(r'^\s*(vec4|ivec4)\s+(\w+)\s*(?:\[(\d+)\])?\s*;', re.M)

# float32 epsilon: rounding of a float32 position relative to its size.
FLOAT32_FLOOR = 2.0 * 1.1920929e-07
SHADING_CODES = {'SEED': 0, 'LIT': 1, 'HEATMAP': 2}

# The settings packed into the block, by the name the user sees: a value
# that is not finite is refused naming it (the formula's own parameters are
# named by fractals.pack).
USER_FLOATS = (("hit_epsilon", "Hit Epsilon"), ("epsilon_pixels", "Pixel Fraction"), ("step_scale", "Step Scale"),
               ("view_distance", "View Distance"), ("ao_strength", "Ambient Occlusion"),
               ("heatmap_scale", "Heat Map Scale"), ("ambient", "Ambient"), ("secant_reach", "Secant Reach"), ("refine_pixels", "Refine Epsilon"), ("relaxation", "Over-Relaxation"),
               ("fog_density", "Fog Density"), ("light_direction", "Key Light"),
               ("cache_threshold", "Invalidation Threshold"), ("cache_underestimate", "Underestimate"),
               ("reproject_margin", "Margin"), ("gradient_scale", "Scale (Colour)"),
               ("gradient_offset", "Offset (Colour)"), ("trap_point", "Trap Point"), ("trap_plane", "Trap Plane"),
               ("de_ao_radius", "Occlusion Radius"), ("de_ao_strength", "Occlusion Strength"),
               ("base_colour", "Base Colour"), ("specular", "Specular"), ("roughness", "Roughness"),
               ("rim_colour", "Rim Colour"), ("rim_strength", "Rim Strength"), ("rim_falloff", "Rim Falloff"),
               ("glow_colour", "Glow Colour"), ("glow_strength", "Glow Strength"), ("glow_steps", "Glow Steps"),
               ("emission_colour", "Emission Colour"), ("emission_strength", "Emission Strength"),
               ("reflection", "Reflection"))
# Block fields that come from the camera, for the message when one is not finite.
CAMERA_FIELDS = {'eye': "position", 'cam_right': "orientation", 'cam_up': "orientation",
                 'cam_fwd': "orientation", 'frustum': "lens (focal length, shift)", 'clip': "clip range"}


@functools.lru_cache(maxsize=None)
def layout():
    """((type, name, count), ...) of the FractalParams struct, in order
    (count: vec4s in the field, an array's length). Read from the shader
    file once: build() packs the block every frame."""
    return tuple((kind, name, int(n or 1)) for kind, name, n in _FIELD.findall(shaders.params_struct()))


def sdf_level_slots():
    """Grid levels the tracer reads at most: the length of the struct's
    sdf_level array (sdf/scene_region.py OCTREE_LEVELS bakes no more)."""
    return next(count for _kind, name, count in layout() if name == 'sdf_level')


class View:
    """A camera as the tracer needs it, in float64.

    eye, right, up, forward: world-space 3-vectors (right/up/forward unit).
    frustum: (sx, sy, ox, oy) so that the point on the plane one unit in
        front of a perspective eye (or the offset of an orthographic ray) is
        (ndc.x * sx + ox) * right + (ndc.y * sy + oy) * up.
    clip_start, clip_end: view-space z range (orthographic: may be negative).
    """

    def __init__(self, eye, right, up, forward, frustum, clip_start, clip_end, ortho, width, height, sample=0):
        self.eye = np.asarray(eye, dtype=np.float64)
        self.right = _unit(right)
        self.up = _unit(up)
        self.forward = _unit(forward)
        self.frustum = tuple(float(v) for v in frustum)
        self.clip_start = float(clip_start)
        self.clip_end = float(clip_end)
        self.ortho = bool(ortho)
        self.width = int(width)
        self.height = int(height)
        self.sample = int(sample)  # which render sample (pipeline/samples.py): the suns' jitter
        if self.width <= 0 or self.height <= 0:
            raise ValueError("view size must be positive, got %dx%d" % (self.width, self.height))

    @classmethod
    def from_matrices(cls, world, projection, clip_start, clip_end, ortho, width, height):
        """From a camera-to-world matrix and an OpenGL projection matrix.

        Only the projection's slope and shift terms are used (exact in
        float32); the clip range is passed in, because recovering it from a
        float32 projection fails for wide ranges such as 1e-3..1e5."""
        w = np.array(world, dtype=np.float64).reshape(4, 4)
        p = np.array(projection, dtype=np.float64).reshape(4, 4)
        if ortho:
            frustum = (1.0 / p[0][0], 1.0 / p[1][1], -p[0][3] / p[0][0], -p[1][3] / p[1][1])
        else:
            frustum = (1.0 / p[0][0], 1.0 / p[1][1], p[0][2] / p[0][0], p[1][2] / p[1][1])
        return cls(w[:3, 3], w[:3, 0], w[:3, 1], -w[:3, 2], frustum, clip_start, clip_end, ortho, width, height)

    def tile(self, x0, y0, width, height):
        """The same camera over the pixels [x0, x0 + width) x [y0, y0 + height)
        of this view (y0 from the bottom row, as the render result's tiles):
        its frustum narrowed to the tile, the rays exactly the full frame's."""
        sx, sy, ox, oy = self.frustum
        tx = (sx * width / self.width, sy * height / self.height,
              ox + sx * ((2.0 * x0 + width) / self.width - 1.0), oy + sy * ((2.0 * y0 + height) / self.height - 1.0))
        return View(self.eye, self.right, self.up, self.forward, tx, self.clip_start, self.clip_end, self.ortho,
                    width, height, self.sample)

    def moved(self, eye, frustum, sample):
        """The same camera seen from `eye` through `frustum`, as render
        sample `sample` (pipeline/samples.py sample_view)."""
        return View(eye, self.right, self.up, self.forward, frustum, self.clip_start, self.clip_end, self.ortho,
                    self.width, self.height, sample)

    def footprint(self):
        """Size of one pixel: radians (perspective) or world units (orthographic)."""
        return 2.0 * self.frustum[1] / self.height


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    if not n > 0.0:
        raise ValueError("camera basis vector has zero length")
    return v / n


def bounding_radius(settings, view):
    """Radius of a ball about the origin outside which no ray hits, or 0.

    The formula's spec bounds its surface (fractals bound(); the box a
    BOUNDS bake models holds that ball). A hit is an estimate below the
    epsilon, not a point of the set: 2 % and four epsilons (the largest the
    camera asks for there) more. Formulas that fill space (the pillars) have
    no ball."""
    formula = fractals.registry().of(settings)
    radius = formula.bound(formula.values(settings)) if formula.is_3d else None
    if radius is None:
        return 0.0
    if settings.epsilon_mode == 'PIXEL':
        reach = 1.0 if view.ortho else float(np.linalg.norm(view.eye)) + radius
        epsilon = settings.epsilon_pixels * view.footprint() * reach
    else:
        epsilon = settings.hit_epsilon
    return 1.02 * radius + 4.0 * epsilon


# The fields that change from one render sample to the next (the view's
# jitter and lens position, the suns' directions within their disks; the
# bounding ball's epsilon follows the eye; DE Occlusion's taps): Block.for_view
# repacks only these.
VIEW_FIELDS = ('eye', 'cam_right', 'cam_up', 'cam_fwd', 'frustum', 'clip', 'resolution', 'bound', 'iparams',
               'sun_dir', 'sun_col', 'sample_jitter', 'prev_eye', 'prev_right', 'prev_up', 'prev_fwd',
               'prev_frustum')


def _check_user_floats(settings):
    for name, label in USER_FLOATS:
        value = getattr(settings, name, 0.0)  # a material setting an older caller lacks: its default
        if not all(math.isfinite(float(x)) for x in (value if hasattr(value, "__len__") else (value,))):
            raise ValueError("%s (%s) is not finite: %r" % (label, name, tuple(value) if hasattr(value, "__len__")
                                                             else value))


def _view_values(settings, view, cache, bake_voxel, lights):
    """The VIEW_FIELDS of the block. lights: a lighting.Lighting, not yet
    turned for the view's sample."""
    sun_dir, sun_col, _sky, _background = lights.for_sample(view.sample).packed()
    prev = cache.prev_view if cache is not None else view
    return {
        'eye': tuple(view.eye) + (0.0,),
        'cam_right': tuple(view.right) + (0.0,),
        'cam_up': tuple(view.up) + (0.0,),
        'cam_fwd': tuple(view.forward) + (0.0,),
        'frustum': view.frustum,
        'clip': (view.clip_start, view.clip_end, settings.view_distance, view.footprint()),
        'resolution': (view.width, view.height, bake_voxel, settings.refine_pixels),
        'bound': (bounding_radius(settings, view) if options.current.bound_ball and not bake_voxel else 0.0,
                  settings.relaxation, 0.0, 0.0),
        'iparams': (settings.max_steps, settings.refine_steps,
                    1 if settings.epsilon_mode == 'PIXEL' else 0, 1 if view.ortho else 0),
        'sun_dir': sun_dir, 'sun_col': sun_col,
        'sample_jitter': lighting.occlusion_jitter(view.sample),
        'prev_eye': tuple(prev.eye) + (prev.clip_start,),
        'prev_right': tuple(prev.right) + (0.0,),
        'prev_up': tuple(prev.up) + (0.0,),
        'prev_fwd': tuple(prev.forward) + (0.0,),
        'prev_frustum': prev.frustum,
    }


def _static_values(settings, need_normals, cache, sdf, lights):
    """Every field but the VIEW_FIELDS: the same for all samples of a frame."""
    light = np.asarray(tuple(settings.light_direction), dtype=np.float64)
    ln = np.linalg.norm(light)
    light = light / ln if ln > 0 else np.array([0.0, 1.0, 0.0])
    shading = settings.shading
    values = {
        'trace': (settings.hit_epsilon, settings.epsilon_pixels, settings.step_scale,
                  FLOAT32_FLOOR if settings.float32_guard else 0.0),
        'light': tuple(light) + (settings.fog_density,),
        'shade': (settings.ao_strength, settings.heatmap_scale, settings.ambient, settings.secant_reach),
        'imode': (SHADING_CODES[shading], 1 if (need_normals or shading == 'LIT') else 0,
                  1 if settings.secant_finish else 0, 0),
    }
    _dirs, _cols, sky, background = lights.packed()
    values.update({
        'sky': sky, 'background': background,
        'mist': lighting.mist(settings, lights),
        'lighting': (float(min(len(lights.suns), lighting.MAX_SUNS)), settings.view_distance,
                     settings.de_ao_radius, settings.de_ao_strength),
    })
    values.update(colour.packed(settings))
    values.update(lighting.material(settings))
    values.update(environment.packed(lights.environment))
    static = cache is not None and cache.static
    values.update({
        'cache': (settings.cache_threshold, settings.cache_underestimate if (cache and cache.mode == 'SEED') else 1.0,
                  0.0 if static else settings.reproject_margin, cache.clearance if cache is not None else 0.0),
        'icache': (settings.cache_history, 1 if (cache is not None and cache.warm) else 0,
                   0 if static else settings.reproject_dilation, 1 if static else 0),
    })
    if sdf is not None:
        # Finest first; the unused slots repeat the last level (never read:
        # sdf_info.w says how many there are).
        slots = sdf_level_slots()
        if len(sdf.levels) > slots:
            raise ValueError("the baked SDF has %d levels; the tracer reads %d" % (len(sdf.levels), slots))
        levels = sdf.levels + [sdf.levels[-1]] * (slots - len(sdf.levels))
        values.update({
            'sdf_level': [x for lv in levels for x in tuple(lv.region.lo) + (lv.region.voxel,)],
            'sdf_level_dims': [x for lv in levels for x in tuple(lv.region.bricks) + (lv.index_z,)],
            # The last level's reach lies beyond any ray (float32's range).
            'sdf_reach': [min(lv.region.reach_t, 1e30) for lv in levels[:-1]] + [1e30],
            'sdf_info': (sdf.lipschitz, options.current.sdf_handover_voxels,
                         1.0 if sdf.levels[-1].region.contains_fractal else 0.0, float(len(sdf.levels))),
            'sdf_surface': (settings.sdf_voxels_per_footprint, options.current.sdf_surface_level, 0.0, 0.0),
            'sdf_finish': (1.0 if settings.sdf_de_finish else 0.0, options.current.sdf_finish_reach,
                           options.current.sdf_finish_graze, 0.0),
        })
    else:
        slots = sdf_level_slots()
        values.update({'sdf_level': (0.0, 0.0, 0.0, 1.0) * slots, 'sdf_level_dims': (1, 1, 1, 0) * slots,
                       'sdf_reach': (1e30,) * 4, 'sdf_info': (0.0, 0.0, 0.0, 1.0),
                       'sdf_surface': (0.0,) * 4, 'sdf_finish': (0.0,) * 4})
    reg = fractals.registry()
    values['formula'] = fractals.pack(reg, reg.of(settings), settings)
    return values


@functools.lru_cache(maxsize=None)
def _offsets():
    """{field: (byte offset, struct format)} of the block's std140 layout
    (every field a run of vec4 / ivec4: 16 bytes each)."""
    out, at = {}, 0
    for kind, name, count in layout():
        out[name] = (at, '<%d%s' % (4 * count, 'f' if kind == 'vec4' else 'i'))
        at += 16 * count
    return out


def _pack_into(buf, values):
    """Pack fields of `values` into the block bytes `buf` at their offsets,
    refusing a value that does not fit or is not finite, naming it."""
    offsets = _offsets()
    for name, v in values.items():
        if name not in offsets:
            raise ValueError("parameters not in shaders/params.glsl: %s" % name)
        at, fmt = offsets[name]
        count = int(fmt[1:-1])
        if len(v) != count:
            raise ValueError("field %s needs %d values, got %d" % (name, count, len(v)))
        if fmt[-1] == 'f':
            for x in v:
                if not math.isfinite(float(x)):
                    what = (("the camera's %s" % CAMERA_FIELDS[name]) if name in CAMERA_FIELDS
                            else "parameter %s" % name)
                    raise ValueError("%s is not finite: %r" % (what, v))
        struct.pack_into(fmt, buf, at, *v)


class Block:
    """A frame's parameter block, built once, for any number of views that
    differ only in their VIEW_FIELDS (the render samples of one frame or
    tile: the same settings, camera size and lights). for_view(view) is
    exactly build(settings, view, ...) (tests/test_throughput.py)."""

    def __init__(self, settings, view, need_normals=False, cache=None, sdf=None, bake_voxel=0.0, lights=None):
        if hasattr(settings, "bl_rna"):
            raise TypeError("the parameter block is packed from a frame's Settings (sync.read(scene).settings), "
                            "not from the PropertyGroup")
        _check_user_floats(settings)
        self.settings, self.cache, self.bake_voxel = settings, cache, bake_voxel
        self.lights = lights if lights is not None else lighting.builtin(settings)
        values = _static_values(settings, need_normals, cache, sdf, self.lights)
        values.update(_view_values(settings, view, cache, bake_voxel, self.lights))
        missing = set(_offsets()) - set(values)
        if missing:
            raise ValueError("shaders/params.glsl fields not packed: %s" % sorted(missing))
        size = sum(16 * count for _kind, _name, count in layout())
        self.data = bytearray(size)
        _pack_into(self.data, values)

    def for_view(self, view):
        """The block's bytes for `view` (a sample of the frame's view)."""
        _pack_into(self.data, _view_values(self.settings, view, self.cache, self.bake_voxel, self.lights))
        return bytes(self.data)


def build(settings, view, need_normals=False, cache=None, sdf=None, bake_voxel=0.0, lights=None):
    """Bytes of the FractalParams block (std140) for these settings and view.

    settings: a frame's pipeline.description.Settings (sync.read(scene).settings).
    cache: a temporal_cache.CacheFrame, or None when the cache is off.
    sdf: an sdf.grid.GPUGrid in use, or None.
    lights: an pipeline.lighting.Lighting (default: the built-in key light)."""
    return bytes(Block(settings, view, need_normals, cache, sdf, bake_voxel, lights).data)
