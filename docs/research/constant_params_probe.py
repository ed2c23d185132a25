"""Probe: what the formula's parameters cost when the shader reads them from
the parameter block (as the engine and bench/bare.py do) against the same
bare trace with them compiled in as literals (as a hand-written bare loop
has them: the Mandelbulb's power and iteration count constant, so the
compiler can unroll and fold the orbit loop).

Why: on the H200 (session 17, `bench/views.py --batch 16`, 1280x720) ours is
within 0.87-1.10x of bench/bare.py on 16 of 17 views, but bench/bare.py
itself takes 0.318 ms on mandelbulb/default where the issue's 40-line bare
loop took 0.226 ms on an H200 (pillars default 2.275 against 1.605): the gap
the issue measured lies in the DE's code, not in the trace around it.

    .venv/bin/python docs/research/constant_params_probe.py --views mandelbulb/default hall_of_pillars/default

Prints per view: the bare trace with the block's parameters, with literals
(all of them, the ints and enums only, the floats only), the ratios and DE
evaluations per pixel (the same in all: the same values). Times on llvmpipe say what LLVM folds, not what a GPU's compiler
does; on the GPU machine it runs unchanged."""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
import measure  # noqa: E402
import bare  # noqa: E402


def literal_glue(ft, glue, settings, kinds=("int", "float")):
    """The engine's parameter macros (glue: fractals.glsl_glue) with each
    parameter of `kinds` ("int": ints and enums, "float": scalars and
    vectors) the literal value of `settings` (fractals.pack's) in place of
    its read of P.formula."""
    fr = ft.fractals
    reg = fr.registry()
    formula = reg.of(settings)
    packed = fr.pack(reg, formula, settings)
    literal = {}
    for f, p, slot, comp in fr.layout(reg, formula):
        vals = packed[slot * 4 + comp:slot * 4 + comp + p.size]
        is_int = p.type in ('INT', 'ENUM')
        if ("int" if is_int else "float") not in kinds:
            continue
        if is_int:
            literal[f.macro(p)] = "%d" % int(vals[0])
        elif p.size == 1:
            literal[f.macro(p)] = repr(float(vals[0]))
        else:
            literal[f.macro(p)] = "vec%d(%s)" % (p.size, ", ".join(repr(float(x)) for x in vals))
    lines = []
    for line in glue(reg, formula).splitlines():
        name = line.split()[1] if line.startswith("#define ") else None
        lines.append("#define %s (%s)" % (name, literal[name]) if name in literal else line)
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--views", nargs="+", default=["mandelbulb/default", "hall_of_pillars/default"])
    ap.add_argument("--resolution", type=int, nargs=2, default=(320, 180))
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--batch", type=int, default=2)
    args = ap.parse_args()
    bpy, ft, scene, _user = measure.start("ft-probe-")
    measure.init_gpu(bpy, scene)
    scene.render.resolution_percentage = 100
    w, h = args.resolution
    glue = ft.fractals.glsl_glue
    for view in args.views:
        bpy.ops.fractal_tracer.gallery_view(view=view)
        s = scene.fractal_tracer
        out = {}
        kinds = {"literal": ("int", "float"), "ints": ("int",), "floats": ("float",)}
        for mode in ("block", "literal", "ints", "floats", "block again"):
            bare._shaders.clear()
            if mode in kinds:
                ft.fractals.glsl_glue = lambda reg, formula, k=kinds[mode]: literal_glue(ft, glue, s, k)
            try:
                bare.time_view(bpy, ft, scene, w, h, 1, args.batch)  # compile, warm
                out[mode] = bare.time_view(bpy, ft, scene, w, h, args.frames, args.batch)
            finally:
                ft.fractals.glsl_glue = glue
        b, lit, b2 = out["block"], out["literal"], out["block again"]
        block_ms = min(b[1], b2[1])
        print("%-36s %dx%d  block %8.3f ms (again %8.3f)  literal %8.3f ms  block/literal x%.2f  "
              "ints only x%.2f  floats only x%.2f  DE/px %.1f / %.1f"
              % (view, w, h, b[1], b2[1], lit[1], block_ms / lit[1], block_ms / out["ints"][1],
                 block_ms / out["floats"][1], b[3], lit[3]))
    bare._shaders.clear()


if __name__ == "__main__":
    main()
