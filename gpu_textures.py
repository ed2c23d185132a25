"""The one way the add-on makes a GPUTexture (new), so that none starts
undefined, and binds one to a sampler (bind_sampler), so that no bind is
lost to another texture's GL name.

A GPUTexture made without data holds whatever that GPU memory held before:
zeros on llvmpipe, the last owner's texels on NVIDIA, AMD or Apple GPUs. A
texture made here without data is cleared at once, so a texel no pass wrote
reads the same on every GPU. Code that needs particular first contents (a
cache's "no previous frame", a counter's zero) writes them itself after
`new`; it never leans on this clear.

With FRACTAL_TRACER_POISON_TEXTURES=1 in the environment the clear fills
what reused memory may hold instead: NaN in float formats, 0xDEADBEEF in
integer ones. The CI's poisoned stage runs the whole suite that way, so a
read of a texel that no pass wrote fails on llvmpipe too.
tests/test_gpu_textures.py holds that no other GPUTexture( or
uniform_sampler( call is in the product, its tools or its tests."""

import os

POISON_ENV = "FRACTAL_TRACER_POISON_TEXTURES"
POISON_UINT = 0xDEADBEEF

# format -> (the clear's data format, components)
# (the formats the add-on makes; another is refused until it is added here)
_FORMATS = {
    'RGBA32F': ('FLOAT', 4), 'RG32F': ('FLOAT', 2), 'R16F': ('FLOAT', 1), 'R8': ('FLOAT', 1),
    'RGBA32UI': ('UINT', 4), 'RG32UI': ('UINT', 2), 'R32UI': ('UINT', 1),
}


def poisoned():
    """Whether new textures are filled with NaN / 0xDEADBEEF (POISON_ENV)."""
    return os.environ.get(POISON_ENV, "") not in ("", "0")


def new(size, format, data=None):
    """A GPUTexture of `size` ((w, h) or (w, h, d)) and `format`, holding
    `data` (a gpu.types.Buffer) or, without data, zeros (poison under
    POISON_ENV). Needs a GPU context."""
    import gpu
    if format not in _FORMATS:
        raise ValueError("gpu_textures.new: format %r has no clear value here" % format)
    if data is not None:
        return gpu.types.GPUTexture(size, format=format, data=data)
    tex = gpu.types.GPUTexture(size, format=format)
    kind, components = _FORMATS[format]
    if poisoned():
        # Blender reads a UINT clear's values as C ints: the same 32 bits, signed.
        value = float('nan') if kind == 'FLOAT' else POISON_UINT - (1 << 32)
    else:
        value = 0.0 if kind == 'FLOAT' else 0
    tex.clear(format=kind, value=(value,) * components)
    return tex


_placeholder = []  # a 1x1 texture alive until free(): bind_sampler's first bind


def bind_sampler(shader, name, texture):
    """shader.uniform_sampler(name, texture), applied for certain.

    Blender's GL state skips a sampler bind when the unit's record already
    holds that texture's GL name (GLStateManager::texture_bind, "Eliminate
    redundant binds"). A texture freed outside the context that bound it
    (the render context outlives each render; Python frees a texture when
    its last reference goes) leaves its name in that context's record and
    its object bound there, and NVIDIA's driver hands the freed name to the
    next new texture. The new texture's bind was then skipped and the shader
    sampled the freed one: a baked SDF after another test's, in one process
    (docs/engineering.md). Binding the placeholder first makes the record
    differ, so the real bind reaches the driver; only the last bind before
    a dispatch is applied, so it costs no GL call."""
    if not _placeholder:
        _placeholder.append(new((1, 1), 'RGBA32F'))
    shader.uniform_sampler(name, _placeholder[0])
    shader.uniform_sampler(name, texture)


def free():
    """Drop the placeholder (gpu_resources.free, on unregister)."""
    _placeholder.clear()
