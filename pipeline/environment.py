"""The World's baked image on the GPU (sync/world.py bakes it): the
parameter block's env fields and the two textures an environment variant
of the trace binds (shaders/trace_lib.glsl FT_ENV), made in the drawing
context on first use and kept for the last few bakes."""

from .. import gpu_textures

LEVELS = 4  # the blurred specular levels in the texture: Roughness 0.25, 0.5, 0.75, 1
_textures = {}  # bake key -> (background, levels) GPUTextures, the last few


def packed(bake):
    """The block's env fields: env (x 1 on, y levels, zw unused) and env_sh[9]."""
    if bake is None:
        return {'env': (0.0, 0.0, 0.0, 0.0), 'env_sh': [0.0] * 36}
    return {'env': (1.0, float(LEVELS), 0.0, 0.0),
            'env_sh': [c for row in bake.sh for c in (tuple(row) + (0.0,))]}


def textures(bake):
    """The Bake's (background, specular levels) GPUTextures, made in the
    current drawing context on first use."""
    made = _textures.get(bake.key)
    if made is None:
        import gpu
        made = []
        for a in (bake.background, bake.levels):
            buf = gpu.types.Buffer('FLOAT', a.size, a.ravel())
            made.append(gpu_textures.new((a.shape[1], a.shape[0]), 'RGBA32F', data=buf))
        while len(_textures) >= 4:
            _textures.pop(next(iter(_textures)))  # the GPUTextures go with their last reference
        made = _textures[bake.key] = tuple(made)
    return made


def free():
    """Drop every bake's textures (gpu_resources.free)."""
    _textures.clear()
