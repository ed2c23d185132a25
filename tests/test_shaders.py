"""Shader assembly: every variant's #line map points at the right file line,
and the parameter block packs exactly the struct of shaders/params.glsl."""

import re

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
        original = ft.shaders.read(name).splitlines()[current[0] - 1]
        assert line == original, a.describe_line(current[1], current[0])
        current[0] += 1
        checked += 1
    assert checked > 50
    assert a.describe_line(0, 3) == "%s:3" % a.files[0]


def test_only_the_fractal_in_use_is_compiled(ft):
    a = ft.shaders.trace_source("HALL_OF_PILLARS", "COMPUTE")
    assert "pillars_lib.glsl" in a.files and "mandelbulb_lib.glsl" not in a.files


def test_parameter_block_matches_the_struct(ft, scene):
    import bpy
    bpy.ops.fractal_tracer.seed_view(view="mandelbulb/default")
    layout = ft.engine.params.layout()
    assert layout[0] == ("vec4", "eye") and ("ivec4", "icache") in layout
    view = ft.engine.params.View((0, 0, 3), (1, 0, 0), (0, 1, 0), (0, 0, -1), (0.5, 0.5, 0, 0), 0.1, 100, False, 64, 36)
    block = ft.engine.params.build(scene.fractal_tracer, view)
    assert len(block) == 16 * len(layout)  # std140: one vec4 per field
    with pytest.raises(ValueError, match="positive"):
        ft.engine.params.View((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, -1), (1, 1, 0, 0), 0.1, 1, False, 0, 10)
