"""Shader assembly: every variant's #line map points at the right file line,
and the parameter block packs exactly the struct of shaders/params.glsl."""

import importlib
import os
import re
import struct

import numpy as np
import pytest


@pytest.mark.parametrize("fractal", ["MANDELBULB", "HALL_OF_PILLARS", "MANDELBROT"])
@pytest.mark.parametrize("stage,cache,sdf", [("COMPUTE", None, False), ("FRAGMENT", None, False),
                                             ("COMPUTE", "REPROJECT", False), ("COMPUTE", "SEED", False),
                                             ("COMPUTE", None, True)])
def test_line_map_points_at_source_lines(ft, fractal, stage, cache, sdf):
    a = ft.shaders.trace_source(fractal, stage, cache, sdf)
    assert len(set(a.files)) == len(a.files)  # each file once (include guards)
    current = None
    checked = 0
    for line in a.source.splitlines():
        m = re.match(r"#line (\d+) (\d+)$", line)
        if m:
            current = [int(m.group(1)), int(m.group(2))]
            continue
        name = a.files[current[1]]
        if name.startswith("<"):  # generated from the spec: the text the assembler made
            text = a.texts[current[1]]
        elif name in os.listdir(ft.shaders.SHADER_DIR):
            text = ft.shaders.read(name)
        else:  # the formula's own file
            text = open(ft.fractals.registry()[fractal].glsl_path, encoding="utf-8").read()
        original = text.splitlines()[current[0] - 1]
        assert line == original, a.describe_line(current[1], current[0])
        current[0] += 1
        checked += 1
    assert checked > 50
    assert a.describe_line(0, 3) == "%s:3" % a.files[0]


def test_only_the_fractal_in_use_is_compiled(ft):
    a = ft.shaders.trace_source("HALL_OF_PILLARS", "COMPUTE")
    assert "hall_of_pillars.glsl" in a.files and "mandelbulb.glsl" not in a.files


def test_parameter_block_matches_the_struct(ft, scene):
    import bpy
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    layout = ft.pipeline.params.layout()
    assert layout[0] == ("vec4", "eye", 1) and ("ivec4", "icache", 1) in layout
    assert ("vec4", "formula", ft.fractals.BLOCK_SLOTS) in layout
    s = scene.fractal_tracer
    s.mandelbulb_power, s.mandelbulb_iterations, s.mandelbulb_escape_radius = 7.5, 9, 3.25
    view = ft.pipeline.params.View((0, 0, 3), (1, 0, 0), (0, 1, 0), (0, 0, -1), (0.5, 0.5, 0, 0), 0.1, 100, False, 64, 36)
    block = ft.pipeline.params.build(ft.sync.settings.snapshot(s), view)
    # The formula's parameters where the shader's macros read them: the
    # spec's order in the first vec4 of `formula` (at its std140 offset).
    offset = next(at for _k, name, _n, at in _std140_members(ft.shaders.params_struct())[0] if name == "formula")
    assert struct.unpack_from("<4f", block, offset) == (7.5, 9.0, 3.25, 0.0)
    glue = ft.fractals.glsl_glue(ft.fractals.registry(), ft.fractals.registry()["MANDELBULB"])
    assert "#define MANDELBULB_POWER (P.formula[0].x)" in glue
    assert "#define MANDELBULB_ITERATIONS (int(P.formula[0].y))" in glue
    with pytest.raises(ValueError, match="positive"):
        ft.pipeline.params.View((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, -1), (1, 1, 0, 0), 0.1, 1, False, 0, 10)


# std140 (OpenGL 4.5 core profile, section 7.6.2.2): a scalar aligns to 4
# bytes, a vec2 to 8, a vec3 or vec4 to 16 (a vec3 is 12 bytes long); an
# array's elements each align to 16 and take a multiple of 16; the block is
# as long as its last member's end, rounded up to 16. Written here apart
# from pipeline/params.py's parse.
_STD140 = {}
for _prefix, _scalar in (("", "float"), ("i", "int"), ("u", "uint"), ("b", "bool")):
    _STD140[_scalar] = (4, 4)
    _STD140[_prefix + "vec2"] = (8, 8)
    _STD140[_prefix + "vec3"] = (16, 12)
    _STD140[_prefix + "vec4"] = (16, 16)


def _std140_members(source):
    """[(type, name, array length or 0, byte offset)], block size."""
    import re
    body = re.search(r"struct\s+FractalParams\s*\{(.*?)\};", source, re.S).group(1)
    body = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
    body = re.sub(r"//[^\n]*", "", body)
    out, at = [], 0
    for decl in filter(None, (d.strip() for d in body.split(";"))):
        m = re.fullmatch(r"(\w+)\s+(\w+)\s*(?:\[\s*(\d+)\s*\])?", decl)
        assert m and m.group(1) in _STD140, "a member std140 here cannot lay out: %r" % decl
        kind, name, n = m.group(1), m.group(2), int(m.group(3) or 0)
        align, size = _STD140[kind]
        if n:
            align, size = 16, n * ((size + 15) // 16 * 16)
        at = (at + align - 1) // align * align
        out.append((kind, name, n, at))
        at += size
    return out, (at + 15) // 16 * 16


def test_parameter_block_offsets_follow_std140(ft, scene):
    """Every field of shaders/params.glsl at the offset std140 gives it, in
    the bytes params.build() packs, and the GPU reads each at that offset:
    a shader copies every field out and each comes back as the marker put at
    the std140 offset."""
    import bpy
    import gpu
    from helpers import in_gpu_context
    params = importlib.import_module(ft.__name__ + ".pipeline.params")
    members, size = _std140_members(ft.shaders.params_struct())
    offsets = params._offsets()
    assert {m[1] for m in members} == set(offsets)
    for kind, name, n, at in members:
        assert offsets[name][0] == at, "%s: packed at byte %d, std140 puts it at %d" % (name, offsets[name][0], at)
    bpy.ops.fractal_tracer.gallery_view(view="mandelbulb/default")
    view = params.View((0, 0, 3), (1, 0, 0), (0, 1, 0), (0, 0, -1), (0.5, 0.5, 0, 0), 0.1, 100, False, 64, 36)
    assert len(params.build(ft.sync.read(scene).settings, view)) == size
    # Markers: texel k holds the k-th vec4 of the block (each member element).
    texels, lines, block = [], [], bytearray(size)
    for kind, name, n, at in members:
        for i in range(max(n, 1)):
            k = len(texels)
            texels.append((name, i))
            ref = "P.%s[%d]" % (name, i) if n else "P.%s" % name
            lines.append("  if (k == %d) { v = vec4(%s); }" % (k, ref))
            fmt = "<4f" if kind == "vec4" else "<4i"
            struct.pack_into(fmt, block, at + 16 * i, *[k * 4 + c for c in range(4)])
    src = "void main()\n{\n  int k = int(gl_GlobalInvocationID.x);\n  vec4 v = vec4(-1.0);\n%s\n" \
          "  imageStore(out_fields, ivec2(k, 0), v);\n}\n" % "\n".join(lines)

    def run(_depsgraph):
        info = gpu.types.GPUShaderCreateInfo()
        info.typedef_source(ft.shaders.params_struct())
        info.uniform_buf(0, 'FractalParams', 'P')
        info.image(0, 'RGBA32F', 'FLOAT_2D', 'out_fields', qualifiers={'WRITE'})
        info.local_group_size(1, 1)
        info.compute_source(src)
        shader = gpu.shader.create_from_info(info)
        out = ft.gpu_textures.new((len(texels), 1), 'RGBA32F')
        ubo = gpu.types.GPUUniformBuf(bytes(block))
        shader.bind()
        shader.uniform_block('P', ubo)
        shader.image('out_fields', out)
        gpu.compute.dispatch(shader, len(texels), 1, 1)
        res = np.empty((len(texels), 4), dtype=np.float32)
        fb = gpu.types.GPUFrameBuffer(color_slots=(out,))
        with fb.bind():
            fb.read_color(0, 0, len(texels), 1, 4, 0, 'FLOAT', data=gpu.types.Buffer('FLOAT', res.size, res.reshape(-1)))
        return res

    got = in_gpu_context(scene, run)
    want = np.arange(len(texels) * 4, dtype=np.float32).reshape(-1, 4)
    wrong = [texels[k] for k in range(len(texels)) if not np.array_equal(got[k], want[k])]
    assert not wrong, "the GPU reads these fields elsewhere: %s" % wrong[:8]
