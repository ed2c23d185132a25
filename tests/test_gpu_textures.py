"""Every GPU texture the add-on makes starts defined (gpu_textures.py):
made in one place, cleared at creation, or poisoned there under
FRACTAL_TRACER_POISON_TEXTURES (the CI's poisoned stage)."""

import importlib
import os
import re

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# What runs in Blender's GL context: the extension, the tools and benches
# that drive it, and the tests (a test's stale bind would meet the engine's
# in the same context); this file alone names the calls.
_NOT_PRODUCT = {"docs", ".git", "out"}  # out/: tools/render.py's installed copy (README)


def _product_sources():
    for top, dirs, files in os.walk(ROOT):
        rel = os.path.relpath(top, ROOT)
        first = rel.split(os.sep)[0]
        if first in _NOT_PRODUCT or first.startswith("."):  # .git, .venv*, the GPU bundle's .c*
            if rel != ".":
                dirs[:] = []
                continue
        for name in files:
            if name.endswith(".py"):
                yield os.path.join(top, name)


@pytest.mark.parametrize("call", ["GPUTexture", "uniform_sampler"])
def test_no_texture_is_made_or_sampled_outside_the_factory(call):
    """gpu.types.GPUTexture( and shader.uniform_sampler( appear in
    gpu_textures.py alone (new, bind_sampler), here besides."""
    factory = os.path.join(ROOT, "gpu_textures.py")
    found = []
    sources = list(_product_sources())
    assert factory in sources and len(sources) > 40
    for path in sources:
        if path in (factory, os.path.abspath(__file__)):
            continue
        with open(path, encoding="utf-8") as f:
            for n, line in enumerate(f, 1):
                if re.search(call + r"\s*\(", line):
                    found.append("%s:%d" % (os.path.relpath(path, ROOT), n))
    assert not found, "%s( outside gpu_textures.py: %s" % (call, found)


def _read(tex, w, h):
    import gpu
    out = np.empty((h, w, 4), dtype=np.float32)
    fb = gpu.types.GPUFrameBuffer(color_slots=(tex,))
    with fb.bind():
        fb.read_color(0, 0, w, h, 4, 0, 'FLOAT', data=gpu.types.Buffer('FLOAT', out.size, out.reshape(-1)))
    return out


def _read_uint(tex, w, h, fmt):
    """An integer texture's texels as uint32 (h, w, 4), through a shader:
    a frame buffer reads only the first channel of a multi-channel UINT
    texture back (Blender 5.0, llvmpipe)."""
    import gpu
    info = gpu.types.GPUShaderCreateInfo()
    info.image(0, fmt, 'UINT_2D', 'src', qualifiers={'READ'})
    info.image(1, 'RGBA32F', 'FLOAT_2D', 'dst', qualifiers={'WRITE'})
    info.local_group_size(1, 1)
    info.compute_source("void main() { ivec2 p = ivec2(gl_GlobalInvocationID.xy);"
                        " imageStore(dst, p, uintBitsToFloat(imageLoad(src, p))); }")
    shader = gpu.shader.create_from_info(info)
    dst = gpu.types.GPUTexture((w, h), format='RGBA32F')
    shader.bind()
    shader.image('src', tex)
    shader.image('dst', dst)
    gpu.compute.dispatch(shader, w, h, 1)
    return _read(dst, w, h).view(np.uint32)


@pytest.mark.parametrize("poison", [False, True])
def test_a_texture_made_without_data_is_cleared_or_poisoned(ft, scene, monkeypatch, poison):
    """Made without data: zeros, or NaN / 0xDEADBEEF in every texel under
    the poison switch, in float and integer formats alike; made with data:
    that data, whatever the switch."""
    import bpy
    from helpers import in_gpu_context
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")  # a camera to render through
    textures = importlib.import_module(ft.__name__ + ".gpu_textures")
    if poison:
        monkeypatch.setenv(textures.POISON_ENV, "1")
    else:
        monkeypatch.delenv(textures.POISON_ENV, raising=False)
    data = np.arange(5 * 3 * 4, dtype=np.float32).reshape(3, 5, 4)

    def run(_depsgraph):
        import gpu
        f = textures.new((5, 3), 'RGBA32F')
        u = textures.new((5, 3), 'R32UI')
        u4 = textures.new((5, 3), 'RGBA32UI')
        given = textures.new((5, 3), 'RGBA32F', data=gpu.types.Buffer('FLOAT', data.size, data.ravel()))
        return _read(f, 5, 3), _read_uint(u, 5, 3, 'R32UI')[..., :1], _read_uint(u4, 5, 3, 'RGBA32UI'), _read(given, 5, 3)

    f, u, u4, given = in_gpu_context(scene, run)
    if poison:
        assert np.isnan(f).all()
        assert (u == 0xDEADBEEF).all() and (u4 == 0xDEADBEEF).all()
    else:
        assert (f == 0).all() and (u == 0).all() and (u4 == 0).all()
    np.testing.assert_array_equal(given, data)


def test_unknown_format_is_refused(ft):
    textures = importlib.import_module(ft.__name__ + ".gpu_textures")
    with pytest.raises(ValueError, match="RGB9_E5"):
        textures.new((2, 2), 'RGB9_E5')
