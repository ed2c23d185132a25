"""GPU objects that live as long as the add-on: compiled shader variants and
the full-screen batch. Created on first use inside a GPU context, freed by
`free()` on unregister. The `gpu` module is imported lazily: it refuses to
load drawing functions at top level in background mode."""

import dataclasses

from .. import shaders
from ..sdf import grid as sdf_grid
from .. import gpu_textures
from . import environment

_shaders = {}
_batch = {}


class ShaderCompileError(RuntimeError):
    pass


def _create(info, assembled):
    import gpu
    try:
        return gpu.shader.create_from_info(info)
    except Exception as ex:
        # Blender prints the compiler log to stderr; name the files of the variant.
        files = ", ".join("%d=%s" % (i, n) for i, n in enumerate(assembled.files))
        raise ShaderCompileError("shader variant failed to compile (%s); source files by #line index: %s"
                                 % (ex, files)) from ex


def _compiled_once(build):
    """Cache a shader builder's result per arguments until free()."""
    def get(*args):
        key = (build.__name__,) + args
        sh = _shaders.get(key)
        if sh is None:
            info, assembled = build(*args)
            sh = _shaders[key] = _create(info, assembled)
        return sh
    get.__doc__ = build.__doc__
    return get


def _params_info():
    import gpu
    info = gpu.types.GPUShaderCreateInfo()
    info.typedef_source(shaders.params_struct())
    info.uniform_buf(0, 'FractalParams', 'P')
    return info


@_compiled_once
def _trace(fractal, stage, cache, sdf, rounds, secant, eps_pixel, refine, relax, shadows, de_ao, gradient, fog,
           light_pass, sdf_surface, ao_taps, base_colour, specular, rim, glow, emission, environment, reflect,
           literals):
    import gpu
    assembled = shaders.trace_source(fractal, stage, cache, sdf, rounds, secant, eps_pixel, refine, relax, shadows,
                                     de_ao, gradient, fog, light_pass, sdf_surface, ao_taps, base_colour, specular,
                                     rim, glow, emission, environment, reflect, literals)
    info = _params_info()
    for define in assembled.defines:
        info.define(define)
    if rounds is not None:
        info.define('FT_SHARED', 'shared')  # shaders/trace_comp.glsl says why
    if sdf:
        info.sampler(2, 'FLOAT_3D', 'sdf_atlas')
        info.sampler(3, 'FLOAT_3D', 'sdf_index')
    if sdf_surface:
        info.sampler(4, 'FLOAT_3D', 'sdf_values')
    if environment:
        # The World's image and its specular levels (sync/world.py, pipeline/environment.py),
        # bound by trace_shader.
        info.sampler(8, 'FLOAT_2D', 'ft_env')
        info.sampler(9, 'FLOAT_2D', 'ft_env_levels')
    if stage == 'COMPUTE':
        info.image(0, 'RGBA32F', 'FLOAT_2D', 'out_colour', qualifiers={'WRITE'})
        # A still camera's REPROJECT restart reads back last frame's normal.
        info.image(1, 'RGBA32F', 'FLOAT_2D', 'out_geom',
                   qualifiers={'READ', 'WRITE'} if cache == 'REPROJECT' else {'WRITE'})
        info.image(2, 'RGBA32F', 'FLOAT_2D', 'out_info', qualifiers={'WRITE'})
        if light_pass:
            info.image(7, 'RGBA32F', 'FLOAT_2D', 'out_light', qualifiers={'WRITE'})
        # gpu.compute.dispatch ends with texture-fetch and image barriers, so
        # the next dispatch sees these writes. The integer image is read as an
        # image: a usampler on a linearly filtered R32UI texture is incomplete
        # on NVIDIA (texelFetch returns 0), though llvmpipe tolerates it.
        if cache is not None:
            info.sampler(0, 'FLOAT_2D', 'cache_in')
            info.image(3, 'RGBA32F', 'FLOAT_2D', 'cache_out', qualifiers={'WRITE'})
        if cache in ('REPROJECT', 'REPROJECT_COLD'):
            info.image(4, 'R32UI', 'UINT_2D', 'reproj', qualifiers={'READ'})
            if rounds is None:
                # Deferred pixels (RG: pixel index, DE evaluations spent) and their count.
                info.image(5, 'RG32UI', 'UINT_2D', 'cold_list', qualifiers={'READ', 'WRITE'})
                info.image(6, 'R32UI', 'UINT_2D', 'cold_count', qualifiers={'READ', 'WRITE'})
        if rounds is not None:
            # Rays still going (pipeline/rounds.py: two rows of uvec4 an entry)
            # and their count: written by every round, read by the next;
            # after the cache's images where a moving cache takes the rounds
            # (units 5-7, in place of the cold list and the light image).
            first = 3 if cache is None else 5
            info.image(first, 'RGBA32UI', 'UINT_2D', 'round_out', qualifiers={'WRITE'})
            info.image(first + 1, 'R32UI', 'UINT_2D', 'round_counts', qualifiers={'READ', 'WRITE'})
            info.push_constant('INT', 'round_budget')
            info.push_constant('INT', 'round_index')
            if rounds == 'LIST':
                info.image(first + 2, 'RGBA32UI', 'UINT_2D', 'round_in', qualifiers={'READ'})
        info.local_group_size(8, 8)
        info.compute_source(assembled.source)
    else:
        iface = gpu.types.GPUStageInterfaceInfo("ft_fullscreen_iface")
        iface.smooth('VEC2', "uv")
        info.vertex_in(0, 'VEC2', "pos")
        info.vertex_out(iface)
        info.fragment_out(0, 'VEC4', "out_colour")
        info.fragment_out(1, 'VEC4', "out_geom")
        info.fragment_out(2, 'VEC4', "out_info")
        if light_pass:
            info.fragment_out(3, 'VEC4', "out_light")
        info.vertex_source(shaders.read("fullscreen_vert.glsl"))
        info.fragment_source(assembled.source)
    return info, assembled


_KEY_NAMES = {}  # ShaderKey's class -> its field names


def trace_shader(key):
    """The compiled trace shader of a frame_plan.ShaderKey (fractal, stage,
    temporal-cache mode, baked SDF, compute round): shaders.trace_source;
    each variant is compiled once."""
    # ShaderKey's fields are _trace's arguments, in order; read shallow
    # (astuple's deep copy cost more than the lookup, every frame).
    names = _KEY_NAMES.get(type(key))
    if names is None:
        names = _KEY_NAMES[type(key)] = tuple(f.name for f in dataclasses.fields(key))
    return _trace(*[getattr(key, n) for n in names])


def bind_environment(shader, bake):
    """Bind the World's images (bake: the frame's lights.environment, baked
    by sync/world.py) to a bound environment variant, as each dispatch
    binds its other textures."""
    if bake is None:
        raise RuntimeError("the World's Environment Texture was not prepared for this frame")
    background, levels = environment.textures(bake)
    gpu_textures.bind_sampler(shader, 'ft_env', background)
    gpu_textures.bind_sampler(shader, 'ft_env_levels', levels)


@_compiled_once
def reproject_shader():
    """Temporal cache, REPROJECT: the scatter pass."""
    assembled = shaders.reproject_source()
    info = _params_info()
    info.sampler(0, 'FLOAT_2D', 'cache_in')
    info.image(0, 'R32UI', 'UINT_2D', 'reproj', qualifiers={'READ', 'WRITE'})
    info.local_group_size(8, 8)
    info.compute_source(assembled.source)
    return info, assembled


@_compiled_once
def reduce_shader():
    """Per-tile sums of the DE evaluations, hits and rays out of steps (a frame's stats)."""
    import gpu
    assembled = shaders.reduce_source()
    info = gpu.types.GPUShaderCreateInfo()
    info.sampler(0, 'FLOAT_2D', 'info_pass')
    info.image(0, 'RGBA32F', 'FLOAT_2D', 'out_sums', qualifiers={'WRITE'})
    info.local_group_size(8, 8)
    info.compute_source(assembled.source)
    return info, assembled


@_compiled_once
def accumulate_shader():
    """Progressive samples: one more sample into the running mean."""
    import gpu
    assembled = shaders.accumulate_source()
    info = gpu.types.GPUShaderCreateInfo()
    info.sampler(0, 'FLOAT_2D', 'sample_in')
    info.image(0, 'RGBA32F', 'FLOAT_2D', 'accum', qualifiers={'READ', 'WRITE'})
    info.push_constant('FLOAT', 'weight')
    info.local_group_size(8, 8)
    info.compute_source(assembled.source)
    return info, assembled


@_compiled_once
def points_shader(fractal):
    """SDF bake: DE and inside flag at a batch of points (voxel centres, the
    sub-voxel test's points)."""
    assembled = shaders.points_source(fractal)
    info = _params_info()
    info.sampler(0, 'FLOAT_2D', 'points')
    info.image(0, 'RG32F', 'FLOAT_2D', 'out_points', qualifiers={'WRITE'})
    info.local_group_size(64, 1)
    info.compute_source(assembled.source)
    return info, assembled


@_compiled_once
def display_shader():
    """Shows the Combined image in the viewport."""
    import gpu
    iface = gpu.types.GPUStageInterfaceInfo("ft_display_iface")
    iface.smooth('VEC2', "uv")
    info = gpu.types.GPUShaderCreateInfo()
    info.vertex_in(0, 'VEC2', "pos")
    info.vertex_out(iface)
    info.sampler(0, 'FLOAT_2D', "image")
    info.fragment_out(0, 'VEC4', "frag_colour")
    info.vertex_source(shaders.read("fullscreen_vert.glsl"))
    info.fragment_source(shaders.read("display_frag.glsl"))
    assembled = shaders.Assembled()
    assembled.files = ["display_frag.glsl"]
    return info, assembled


def fullscreen_batch(shader):
    """A 4-vertex strip covering NDC, per shader (its vertex format). The
    entry holds its shader, so the id() it is found by stays that shader's."""
    entry = _batch.get(id(shader))
    if entry is None or entry[0] is not shader:
        from gpu_extras.batch import batch_for_shader
        entry = _batch[id(shader)] = (shader, batch_for_shader(shader, 'TRI_STRIP',
                                                               {"pos": ((-1, -1), (1, -1), (-1, 1), (1, 1))}))
    return entry[1]


def forget(fractal):
    """Drop the compiled variants of one formula (its GLSL was replaced:
    ui/frag_import.py); the next frame compiles them again."""
    for key in [k for k in _shaders if len(k) > 1 and k[1] == fractal]:
        del _shaders[key]


def free():
    """Drop every cached GPU object (Python owns them: dropping frees them)."""
    sdf_grid.free()
    environment.free()
    gpu_textures.free()
    _batch.clear()
    _shaders.clear()
