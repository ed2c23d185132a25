"""GLSL sources and the assembler that turns them into one shader variant.

Each variant is a list of defines plus an entry file; `#include "x.glsl"`
lines are resolved here (each file once, its include guard kept) and a
`#line` directive before every file lets a compile error be mapped back to
the file it came from (`describe_line`). Pure Python: no bpy, no gpu.
"""

import os
import re

from .. import fractals

SHADER_DIR = os.path.dirname(os.path.abspath(__file__))

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')


def read(name):
    """A file of this folder, or any file by its absolute path (a formula's)."""
    with open(os.path.join(SHADER_DIR, name), encoding="utf-8") as f:
        return f.read()


class Assembled:
    """A source string and the map of its files (index -> name) for #line."""

    def __init__(self):
        self.parts = []
        self.files = []
        self.texts = []  # each file's text as it was read (for the line map's tests)
        self.defines = []
        self._seen = set()

    def add(self, name, text=None, label=None):
        """Append a file (and its includes once each); text and label for
        generated code or a formula's file outside this folder."""
        if name in self._seen:
            return
        self._seen.add(name)
        index = len(self.files)
        self.files.append(label or os.path.basename(name))
        text = read(name) if text is None else text
        self.texts.append(text)
        self.parts.append("#line 1 %d\n" % index)
        for number, line in enumerate(text.splitlines(), start=1):
            m = _INCLUDE.match(line)
            if m:
                self.add(m.group(1))
                # Back in this file after the include.
                self.parts.append("#line %d %d\n" % (number + 1, index))
            else:
                self.parts.append(line + "\n")

    @property
    def source(self):
        return "".join(self.parts)

    def describe_line(self, file_index, line):
        """'pillars_lib.glsl:12' for a compiler's '(file_index):line' message."""
        if 0 <= file_index < len(self.files):
            return "%s:%d" % (self.files[file_index], line)
        return "?:%d" % line


# Temporal-cache variants of the compute trace: the define each one sets.
# REPROJECT_COLD: the second REPROJECT pass, tracing from the camera the
# pixels the first deferred (packed densely, see trace_comp.glsl).
CACHE_DEFINES = {'SEED': ("ACCEL_CACHE_SEED",), 'REPROJECT': ("ACCEL_CACHE_REPROJECT",),
                 'REPROJECT_COLD': ("ACCEL_CACHE_REPROJECT", "FT_COLD_PASS")}


# Compute rounds (trace_comp.glsl FT_ROUNDS): the first over every pixel,
# the later ones over the list of rays still going.
ROUND_DEFINES = {'FIRST': ("FT_ROUNDS",), 'LIST': ("FT_ROUNDS", "FT_ROUND_LIST")}


def trace_source(fractal, stage, cache=None, sdf=False, rounds=None, secant=False, eps_pixel=False, refine=False,
                 relax=False, shadows=False, de_ao=False, gradient=False, fog=False, light_pass=False,
                 sdf_surface=False, ao_taps=4, base_colour=False, specular=False, rim=False, glow=False,
                 emission=False, environment=False, reflect=False, literals=()):
    """The body of a trace shader: the fractal, the tracer, the entry point.

    stage is 'COMPUTE' or 'FRAGMENT'; cache None, 'SEED', 'REPROJECT' or
    'REPROJECT_COLD' (compute only); sdf False or True (march the baked grid,
    then the DE); rounds None (one pass), 'FIRST' or 'LIST' (compute, no
    cache or REPROJECT's under motion without the light passes, a 3D
    fractal); secant (FT_SECANT: the secant finish) and
    eps_pixel (FT_EPS_PIXEL: the pixel-footprint epsilon) compile the inner
    loop's switches in; shadows (FT_SHADOWS) and de_ao (FT_DE_AO) Lit
    shading's soft shadows and DE occlusion, gradient (FT_GRADIENT) the
    Colour setting's orbit-trap gradient, fog (FT_FOG) the fog, light_pass
    (FT_LIGHT_PASS) the AO, Shadow and Mist passes' image,
    sdf_surface (FT_SDF_SURFACE, with sdf) the grid as the surface where
    the pixel footprint allows; ao_taps (FT_AO_TAPS, with de_ao) DE Occlusion's
    taps besides the hit and the slope; the material's terms base_colour
    (FT_BASE_COLOUR), specular (FT_SPECULAR: GGX), rim (FT_RIM), glow
    (FT_GLOW) and emission (FT_EMISSION); environment (FT_ENV) the World's
    Environment Texture (sync/world.py), reflect (FT_REFLECT) one bounce;
    literals ((macro, int), ...: fractals.literals)
    the formula parameters compiled in as constants. pipeline/frame_plan.py
    ShaderKey holds these.
    Defines are returned with the source (`defines`)."""
    formula = fractals.registry()[fractal]
    if stage not in ('COMPUTE', 'FRAGMENT'):
        raise ValueError("unknown stage %r" % (stage,))
    if cache is not None and (stage != 'COMPUTE' or cache not in CACHE_DEFINES):
        raise ValueError("temporal cache %r needs the compute stage" % (cache,))
    if rounds is not None:
        if rounds not in ROUND_DEFINES:
            raise ValueError("unknown rounds variant %r" % (rounds,))
        if stage != 'COMPUTE' or cache not in (None, 'REPROJECT') or not formula.is_3d:
            raise ValueError("compute rounds need the compute stage, no temporal cache or REPROJECT's, and a 3D "
                             "fractal")
        if cache is not None and light_pass:
            # Their images with the cache's would pass the eight units a GPU must have.
            raise ValueError("a temporal cache's rounds cannot write the light passes' image")
    a = Assembled()
    add_formula(a, formula, literals)
    if sdf_surface and not sdf:
        raise ValueError("the grid as the surface needs the baked grid (sdf)")
    if sdf:
        a.add("sdf_lib.glsl")
        a.defines.append("ACCEL_SDF")
    if de_ao and int(ao_taps) != 4:
        if not 1 <= int(ao_taps) <= 64:
            raise ValueError("Occlusion Taps (de_ao_taps) must be 1-64, got %r" % (ao_taps,))
        a.add("ao_taps", "#define FT_AO_TAPS %d\n" % int(ao_taps), "<occlusion taps>")
    a.add("trace_lib.glsl")
    if cache is not None:
        a.add("cache_lib.glsl")
        a.defines.extend(CACHE_DEFINES[cache])
    if rounds is not None:
        a.defines.extend(ROUND_DEFINES[rounds])
    # The inner loop's and the shading's compiled switches.
    switches = (("FT_SECANT", secant), ("FT_EPS_PIXEL", eps_pixel), ("FT_REFINE", refine), ("FT_RELAX", relax),
                ("FT_SHADOWS", shadows), ("FT_DE_AO", de_ao), ("FT_GRADIENT", gradient),
                ("FT_FOG", fog), ("FT_LIGHT_PASS", light_pass),
                ("FT_SDF_SURFACE", sdf_surface), ("FT_BASE_COLOUR", base_colour), ("FT_SPECULAR", specular),
                ("FT_RIM", rim), ("FT_GLOW", glow), ("FT_EMISSION", emission), ("FT_ENV", environment),
                ("FT_REFLECT", reflect))
    a.defines.extend(name for name, on in switches if on)

    a.add("trace_comp.glsl" if stage == 'COMPUTE' else "trace_frag.glsl")
    return a


def add_formula(a, formula, literals=()):
    """The formula's parameter macros (those in literals as constants), its
    GLSL (a hybrid's members' first) and the contract the tracer calls
    (fractals.glsl_contract)."""
    reg = fractals.registry()
    a.add("formula_params", fractals.glsl_glue(reg, formula, literals), "<formula parameters>")
    for f in reg.uses(formula)[1:]:
        a.add(f.glsl_path, f.glsl, os.path.basename(f.glsl_path))
    if formula.members:
        a.add("formula_members", fractals.glsl_members(reg), "<hybrid members>")
    a.add(formula.glsl_path, formula.glsl, os.path.basename(formula.glsl_path))
    a.add("formula_contract", fractals.glsl_contract(formula), "<formula contract>")


def _distance_field(fractal, purpose):
    """An Assembled with a 3D formula's code, for a pass over its DE alone."""
    formula = fractals.registry()[fractal]
    if not formula.is_3d:
        raise ValueError("no distance field to %s for %s (a 2D formula)" % (purpose, formula.label))
    a = Assembled()
    add_formula(a, formula)
    return a


def points_source(fractal):
    """The bake's compute shader: the fractal's DE at a batch of points."""
    a = _distance_field(fractal, "bake")
    a.add("points_comp.glsl")
    return a


def reduce_source():
    a = Assembled()
    a.add("reduce_comp.glsl")
    return a


def accumulate_source():
    a = Assembled()
    a.add("accumulate_comp.glsl")
    return a


def reproject_source():
    a = Assembled()
    a.add("camera_lib.glsl")
    a.add("reproject_comp.glsl")
    return a


def params_struct():
    return read("params.glsl")
