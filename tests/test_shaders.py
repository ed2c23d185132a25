"""Shader assembly: every variant's #line map points at the right file line,
and the parameter block packs exactly the struct of shaders/params.glsl."""

import os
import re
import struct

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
    layout = ft.engine.params.layout()
    assert layout[0] == ("vec4", "eye", 1) and ("ivec4", "icache", 1) in layout
    assert ("vec4", "formula", ft.fractals.BLOCK_SLOTS) in layout
    s = scene.fractal_tracer
    s.mandelbulb_power, s.mandelbulb_iterations, s.mandelbulb_escape_radius = 7.5, 9, 3.25
    view = ft.engine.params.View((0, 0, 3), (1, 0, 0), (0, 1, 0), (0, 0, -1), (0.5, 0.5, 0, 0), 0.1, 100, False, 64, 36)
    block = ft.engine.params.build(s, view)
    # The formula's parameters where the shader's macros read them: the
    # spec's order in the first vec4 of `formula` (std140: 16 bytes a vec4).
    offset = 16 * sum(count for _k, name, count in layout[:[n for _k, n, _c in layout].index("formula")])
    assert struct.unpack_from("<4f", block, offset) == (7.5, 9.0, 3.25, 0.0)
    glue = ft.fractals.glsl_glue(ft.fractals.registry(), ft.fractals.registry()["MANDELBULB"])
    assert "#define MANDELBULB_POWER (P.formula[0].x)" in glue
    assert "#define MANDELBULB_ITERATIONS (int(P.formula[0].y))" in glue
    with pytest.raises(ValueError, match="positive"):
        ft.engine.params.View((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, -1), (1, 1, 0, 0), 0.1, 1, False, 0, 10)
