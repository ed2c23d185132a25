"""The formula registry: every fractal the engine draws, one file pair each.

A formula is `<name>.glsl` (its distance estimator on the GLSL contract
below) beside `<name>.py` (its spec: plain module-level names, no import of
this package, so a spec in any folder loads the same way). Everything else
is derived from the spec here: property names and ranges, the Fractal
panel, the packing of the parameter block, the cache's invalidation key,
a bake's metadata, the BOUNDS region, the gallery's views and the tests'
parametrisation. Pure Python (numpy): no bpy, no gpu.

Spec names (a module):
  ID            enum identifier ('MANDELBOX'); LABEL, DESCRIPTION
  PREFIX        property prefix: parameter `scale` is `mandelbox_scale`, its
                GLSL macro MANDELBOX_SCALE and its functions mandelbox_*()
  DIMENSIONS    3 (a distance field) or 2 (a plane coloured by escape count)
  PARAMETERS    (dict(name, label, type 'FLOAT' | 'INT' | 'VECTOR' | 'ENUM',
                 default, min, max, soft_min, soft_max, size (VECTOR),
                 items (ENUM: 'FORMULAS' = the hybrid members), reference
                 (the value of the formula's usual reference; default:
                 default), group (panel heading), description), ...)
  STEP_FACTOR   1.0, or the factor that makes the DE a lower bound of the
                distance (applied in GLSL and on the CPU alike)
  REFERENCE_PRESETS  optional: the quality presets (names, e.g. "Final")
                that take the formula's reference rules (TERMINATION, the
                Float32 Guard on) instead of their own, where those are as
                accurate for less warp DE (the Mandelbulb's)
  TERMINATION   the formula's reference rules: dict(max_steps, hit_epsilon,
                view_distance)
  VIEW_GROUP    prefix of its gallery keys (default PREFIX)
  FAMILY        the formula browser's category (FAMILIES), default "Other"
  VIEWS         (dict(name, eye, front[, up][, label][, parameters][, look]), ...);
                look: the settings (scene.fractal_tracer names) an artist
                would touch first for this picture (the Gallery sets them)
  REPORT_VIEWS  instead of VIEWS: a group of the MSc report's views in
                data/seed-scenes.json ('mandelbulb', 'hall_of_pillars')
  HYBRID_DE     'LOG' or 'LINEAR' when it offers <prefix>_iterate() to hybrids
  SIGNED_DE     True where the estimate is negative inside the solid, so an
                over-relaxed step that lands inside is caught (Over-Relaxation
                is used only then)
  MEMBERS       True for a formula that calls the hybrid members (hybrid.py)
  bound(v)      radius of a ball about the origin holding the whole surface,
                or None (v: {parameter name: value})
  de(p, v)      float64 numpy DE, p (N, 3) -> (N,)
  CPU_DE        False for a 3D formula without de(p, v) (one imported from
                Fragmentarium: frag_import.py): cpu_de() is None for it, so
                no camera-inside test, Fractal Fly, Clear Camera Path or bake
  inside(p, v)  optional: mask of points where the DE is no distance

GLSL contract (3D): float <prefix>_de(vec3 p), vec3 <prefix>_albedo(vec3 p),
optionally bool <prefix>_bounded(vec3 p), void <prefix>_orbit(vec3 p, inout
FtTraps traps) (each orbit point to ft_trap, common_lib.glsl; without it the
Colour gradient traps p alone) and, with HYBRID_DE,
void <prefix>_iterate(inout vec3 z, inout float dr, vec3 c). 2D:
int <prefix>_escape_count(vec2 c), vec3 <prefix>_colour(int n) and
optionally void <prefix>_orbit(vec2 c, inout FtTraps traps).
Parameters are read through the generated macros, never from P directly.
"""

import importlib.util
import math
import os
import re

import numpy as np

BUILTIN_DIR = os.path.dirname(os.path.abspath(__file__))
# Folders of more formula pairs, os.pathsep separated (a render farm's or a
# test's); the user's own folder is added by the extension (register()).
ENV_FOLDERS = "FRACTAL_TRACER_FORMULAS"
# vec4 slots of the parameter block's `formula` array (shaders/params.glsl):
# the hybrid reads every member's parameters, so it grows with the library
# (16 held the first five members; 64 leaves room for about 24 more).
BLOCK_SLOTS = 64
# The formula browser's categories, in its order (a spec's FAMILY; others after).
FAMILIES = ("Bulbs", "Boxes and Folds", "Kaleidoscopic IFS", "Kleinian and Inversion", "4D and Hypercomplex",
            "Hybrids", "2D Sets")
# Formulas first in the menu, in this order; the rest follow by label.
FIRST = ('MANDELBULB', 'HALL_OF_PILLARS', 'MANDELBROT')

# The numbers a .blend stores for the formula menus (Blender saves an enum
# as its number, not its name): the formulas of 2026-12 keep the numbers
# their menu positions gave them then (Fractal, and a Hybrid's members);
# any other formula is numbered by its ID's crc32, so that a formula added
# to the library or imported later never renumbers a saved scene.
SAVED_NUMBERS = {'MANDELBULB': 0, 'HALL_OF_PILLARS': 1, 'MANDELBROT': 2, 'HYBRID': 3, 'JULIABULB': 4,
                 'MANDELBOX': 5, 'MENGER': 6, 'PSEUDO_KLEINIAN': 7, 'QUATERNION_JULIA': 8, 'SIERPINSKI': 9}
SAVED_MEMBER_NUMBERS = {'MANDELBULB': 0, 'JULIABULB': 1, 'MANDELBOX': 2, 'MENGER': 3, 'SIERPINSKI': 4}


def enum_number(fid, member=False):
    """The number a formula's menu item is saved as (SAVED_NUMBERS)."""
    import zlib
    saved = (SAVED_MEMBER_NUMBERS if member else SAVED_NUMBERS).get(fid)
    return saved if saved is not None else 1000 + zlib.crc32(fid.encode()) % (1 << 30)


# Modules of this package beside the specs: never loaded as a formula.
TOOLS = ("frag_import.py",)

_TYPES = ('FLOAT', 'INT', 'VECTOR', 'ENUM')
_NAME = re.compile(r'^[a-z][a-z0-9_]*$')


class SpecError(ValueError):
    """A formula spec that cannot be registered; the message names the file."""


class Param:
    def __init__(self, formula, spec):
        self.formula = formula
        d = dict(spec)
        self.name = d.pop("name")
        if not _NAME.match(self.name):
            raise SpecError("%s: parameter name %r is not lower_case" % (formula, self.name))
        self.type = d.pop("type", 'FLOAT')
        if self.type not in _TYPES:
            raise SpecError("%s: parameter %s has unknown type %r" % (formula, self.name, self.type))
        self.label = d.pop("label", self.name.replace("_", " ").title())
        self.description = d.pop("description", "")
        self.group = d.pop("group", "Shape")
        self.size = int(d.pop("size", 1 if self.type != 'VECTOR' else 3))
        self.items = d.pop("items", None)
        self.default = d.pop("default")
        self.reference = d.pop("reference", self.default)
        self.min = d.pop("min", None)
        self.max = d.pop("max", None)
        self.soft_min = d.pop("soft_min", None)
        self.soft_max = d.pop("soft_max", None)
        self.subtype = d.pop("subtype", 'NONE')
        if d:
            raise SpecError("%s: parameter %s has unknown keys %s" % (formula, self.name, sorted(d)))
        if self.type in ('FLOAT', 'INT', 'VECTOR') and (self.min is None or self.max is None):
            raise SpecError("%s: parameter %s needs min and max (the range the tests render)" % (
                formula, self.name))
        if not 1 <= self.size <= 4:
            raise SpecError("%s: parameter %s: size must be 1 to 4" % (formula, self.name))

    def extremes(self):
        """The values at the ends of the range (for the stability tests)."""
        if self.type == 'VECTOR':
            return [(self.min,) * self.size, (self.max,) * self.size]
        if self.type == 'ENUM':
            return []
        return [self.min, self.max]


class Formula:
    def __init__(self, module, path):
        self.path = path
        self.module = module
        self.glsl_path = os.path.splitext(path)[0] + ".glsl"
        name = os.path.basename(path)
        get = lambda key, default=None: getattr(module, key, default)  # noqa: E731
        try:
            self.id = module.ID
            self.label = module.LABEL
            self.prefix = module.PREFIX
        except AttributeError as ex:
            raise SpecError("%s: a formula spec needs ID, LABEL and PREFIX (%s)" % (name, ex)) from None
        if not re.match(r'^[A-Z][A-Z0-9_]*$', self.id):
            raise SpecError("%s: ID %r must be UPPER_CASE" % (name, self.id))
        if not _NAME.match(self.prefix):
            raise SpecError("%s: PREFIX %r must be lower_case" % (name, self.prefix))
        if not os.path.isfile(self.glsl_path):
            raise SpecError("%s: its GLSL %s is missing" % (name, os.path.basename(self.glsl_path)))
        self.description = get("DESCRIPTION", self.label)
        self.dimensions = int(get("DIMENSIONS", 3))
        # The formula browser's category (FAMILIES' names, or any other).
        self.family = str(get("FAMILY", "2D Sets" if self.dimensions == 2 else "Other"))
        self.params = tuple(Param(name, p) for p in get("PARAMETERS", ()))
        self.step_factor = float(get("STEP_FACTOR", 1.0))
        if not 0.0 < self.step_factor <= 1.0:
            raise SpecError("%s: STEP_FACTOR must be in (0, 1]" % name)
        self.termination = dict(get("TERMINATION", {}))
        self.reference_presets = tuple(get("REFERENCE_PRESETS", ()))
        self.view_group = get("VIEW_GROUP", self.prefix)
        self.views = tuple(dict(v) for v in get("VIEWS", ()))
        if get("REPORT_VIEWS"):
            looks = get("REPORT_LOOKS", {})
            self.views += tuple(dict(v, look=looks[v["name"]]) if v["name"] in looks else v
                                for v in report_views(get("REPORT_VIEWS"), self.label))
        self.hybrid_de = get("HYBRID_DE")
        if self.hybrid_de and get("step") is None:
            raise SpecError("%s: a hybrid member (HYBRID_DE) needs its numpy step(z, dr, c, v)" % name)
        self.members = bool(get("MEMBERS", False))
        self.signed_de = bool(get("SIGNED_DE", False))
        self._bound = get("bound")
        self._de = get("de")
        self._inside = get("inside")
        self.has_cpu_de = self.dimensions == 3 and bool(get("CPU_DE", True))
        if self.has_cpu_de and self._de is None:
            raise SpecError("%s: a 3D formula needs its float64 de(p, v) (or CPU_DE = False)" % name)
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise SpecError("%s: parameter names repeat" % name)

    # -- names derived from the spec -----------------------------------------
    def prop(self, param):
        """The scene property of a parameter: '<prefix>_<name>'."""
        return "%s_%s" % (self.prefix, param.name)

    def macro(self, param):
        return ("%s_%s" % (self.prefix, param.name)).upper()

    def props(self):
        return [self.prop(p) for p in self.params]

    @property
    def is_3d(self):
        return self.dimensions == 3

    @property
    def glsl(self):
        with open(self.glsl_path, encoding="utf-8") as f:
            return f.read()

    # -- values ------------------------------------------------------------------
    def values(self, settings):
        """{parameter name: value} from anything with the scene properties; a
        hybrid's also "members": {member ID: (its numpy step, its values)}."""
        out = {}
        for p in self.params:
            v = getattr(settings, self.prop(p))
            out[p.name] = tuple(float(x) for x in v) if p.type == 'VECTOR' else v
        if self.members:
            out["members"] = {m.id: (m.module.step, m.values(settings)) for m in registry().members()}
        return out

    def reference_values(self):
        return {p.name: p.reference for p in self.params}

    def bound(self, values):
        """Radius of a ball about the origin holding the surface, or None."""
        if self._bound is None:
            return None
        r = self._bound(values)
        return None if r is None else float(r)

    def cpu_de(self, values):
        """p (N, 3) -> float64 distances, the STEP_FACTOR applied."""
        de, k = self._de, self.step_factor
        return lambda p: k * de(np.atleast_2d(np.asarray(p, dtype=np.float64)), values)

    def cpu_inside(self, values):
        if self._inside is None:
            return lambda p: np.zeros(len(np.atleast_2d(p)), dtype=bool)
        return lambda p: self._inside(np.atleast_2d(np.asarray(p, dtype=np.float64)), values)

    def view_keys(self):
        return ["%s/%s" % (self.view_group, v["name"]) for v in self.views]


REPORT_DATA = os.path.join(os.path.dirname(BUILTIN_DIR), "data", "seed-scenes.json")


def report_views(group, label):
    """The MSc report's views of one group, as gallery views."""
    import json
    with open(REPORT_DATA, encoding="utf-8") as f:
        views = json.load(f)["views"][group]
    return tuple(dict(name=v["name"], eye=tuple(v["eye"]), front=tuple(v["front"]), report=True,
                      label="%s: %s" % (label, v["name"].replace("_", " ").capitalize())) for v in views)


class Registry:
    """The formulas, by ID, in menu order."""

    def __init__(self, formulas):
        self.formulas = formulas

    def __iter__(self):
        return iter(self.formulas.values())

    def __getitem__(self, fid):
        try:
            return self.formulas[fid]
        except KeyError:
            raise KeyError("no formula %r (have: %s)" % (fid, ", ".join(self.formulas))) from None

    def __contains__(self, fid):
        return fid in self.formulas

    def ids(self):
        return list(self.formulas)

    def of(self, settings):
        return self[settings.fractal]

    def members(self):
        """The formulas a hybrid can alternate (they offer <prefix>_iterate)."""
        return [f for f in self if f.hybrid_de and f.is_3d]

    def uses(self, formula):
        """The formulas whose parameters a formula's shader reads: itself, and
        every hybrid member for a hybrid."""
        return [formula] + (self.members() if formula.members else [])

    def view(self, key):
        for f in self:
            for v, k in zip(f.views, f.view_keys()):
                if k == key:
                    return f, v
        raise KeyError("no gallery view %r (have: %s)" % (key, ", ".join(self.view_keys())))

    def view_keys(self):
        return [k for f in self for k in f.view_keys()]


def _load_module(path):
    name = "fractal_tracer_formula_" + re.sub(r'\W', '_', os.path.splitext(path)[0])
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as ex:
        raise SpecError("%s: the spec fails to load: %s" % (path, ex)) from ex
    return module


def folders(extra=()):
    out = [BUILTIN_DIR]
    for f in list(extra) + os.environ.get(ENV_FOLDERS, "").split(os.pathsep):
        if f and os.path.isdir(f) and os.path.abspath(f) not in out:
            out.append(os.path.abspath(f))
    return out


def scan(extra=()):
    """A Registry of the formula pairs in the built-in folder and the extra
    ones (and $FRACTAL_TRACER_FORMULAS). A spec whose ID or PREFIX repeats
    one already registered is an error naming both files."""
    found = {}
    prefixes = {}
    for folder in folders(extra):
        for entry in sorted(os.listdir(folder)):
            if not entry.endswith(".py") or entry.startswith("_") or (folder == BUILTIN_DIR and entry in TOOLS):
                continue
            path = os.path.join(folder, entry)
            f = Formula(_load_module(path), path)
            for key, table in ((f.id, found), (f.prefix, prefixes)):
                if key in table:
                    other = table[key].path if key in found else table[key]
                    raise SpecError("%s: %s %s is already registered by %s" % (path, "ID" if table is found
                                                                                else "PREFIX", key, other))
            found[f.id] = f
            prefixes[f.prefix] = path
    order = [i for i in FIRST if i in found] + sorted((i for i in found if i not in FIRST),
                                                      key=lambda i: found[i].label)
    reg = Registry({i: found[i] for i in order})
    for f in reg:
        layout(reg, f)  # a spec that cannot be packed fails here, not at draw time
    return reg


_current = None


def registry():
    """The registry the extension registered its properties from."""
    global _current
    if _current is None:
        _current = scan()
    return _current


def reload(extra=()):
    global _current
    _current = scan(extra)
    return _current


# -- the parameter block ------------------------------------------------------
def layout(reg, formula):
    """[(formula, param, slot, component)] for every parameter the formula's
    shader reads: scalars fill a vec4's components in order, a vector starts
    a vec4 of its own; each formula starts on a fresh vec4."""
    out = []
    slot = 0
    for f in reg.uses(formula):
        comp = 0
        for p in f.params:
            if p.size > 1 and comp:
                slot, comp = slot + 1, 0
            if comp + p.size > 4:
                slot, comp = slot + 1, 0
            out.append((f, p, slot, comp))
            comp += p.size
        if comp:
            slot, comp = slot + 1, 0
    if slot > BLOCK_SLOTS:
        raise SpecError("%s: its parameters need %d vec4 slots; the block has %d" % (
            formula.path, slot, BLOCK_SLOTS))
    return out


def _enum_code(param, value, reg):
    if param.items == 'FORMULAS':
        ids = [f.id for f in reg.members()]
        return ids.index(value) if value in ids else 0
    return [i[0] for i in param.items].index(value)


def pack(reg, formula, settings):
    """The `formula` array (BLOCK_SLOTS x 4 floats) for these settings. Ints
    and enum codes travel as floats (exact below 2^24)."""
    out = [0.0] * (BLOCK_SLOTS * 4)
    for f, p, slot, comp in layout(reg, formula):
        v = getattr(settings, f.prop(p))
        if p.type == 'ENUM':
            vals = (float(_enum_code(p, v, reg)),)
        elif p.type == 'VECTOR':
            vals = tuple(float(x) for x in v)
        else:
            vals = (float(v),)
        for i, x in enumerate(vals):
            if not math.isfinite(x):
                raise ValueError("%s (%s) is not finite: %r" % (p.label, f.prop(p), x))
            out[slot * 4 + comp + i] = x
    return tuple(out)


def literals(reg, formula, settings):
    """((macro, int), ...): the formula's integer and enum parameters as
    they stand, to compile into the shader variant (glsl_glue). They set
    trip counts (DE Iterations) and branches (the hybrid's sequence): read
    from the parameter block, a compiler can neither unroll nor fold them,
    and the trace paid 1.2-1.4x for it on an H100 (the pillars' iteration
    count 1.23x, the quaternion Julia's 1.43x; docs/speed.md). Floats stay
    in the block: a changed float then needs no recompile."""
    out = []
    for f, p, _slot, _comp in layout(reg, formula):
        if p.type == 'INT':
            out.append((f.macro(p), int(getattr(settings, f.prop(p)))))
        elif p.type == 'ENUM':
            out.append((f.macro(p), _enum_code(p, getattr(settings, f.prop(p)), reg)))
    return tuple(out)


def all_literals(reg, formula, settings):
    """((macro, value), ...) of every parameter the formula reads, floats and
    vectors too (as pack() puts them in the block): the bare yardstick's
    variant with nothing read from the block (bench/bare.py)."""
    vals = pack(reg, formula, settings)
    out = []
    for f, p, slot, comp in layout(reg, formula):
        v = vals[slot * 4 + comp: slot * 4 + comp + p.size]
        out.append((f.macro(p), int(v[0]) if p.type in ('INT', 'ENUM') else (v[0] if p.size == 1 else v)))
    return tuple(out)


def _glsl_literal(value):
    """An int, a float (exact: 9 significant digits round-trip float32) or
    a vector as GLSL."""
    if isinstance(value, int):
        return "%d" % value
    if isinstance(value, float):
        return "float(%.9g)" % value
    return "vec%d(%s)" % (len(value), ", ".join("float(%.9g)" % float(x) for x in value))


def glsl_glue(reg, formula, constants=()):
    """GLSL before the formula libraries: the parameter macros, each a read
    of the parameter block or, for those in constants ((macro, value), ...:
    literals()), its value. After them (glsl_contract): the fractal
    contract the tracer calls."""
    swz = "xyzw"
    constants = dict(constants)
    lines = ["/* Generated from the formula specs (fractals/__init__.py). */"]
    for f, p, slot, comp in layout(reg, formula):
        access = "P.formula[%d].%s" % (slot, swz[comp:comp + p.size])
        if f.macro(p) in constants:
            access = _glsl_literal(constants[f.macro(p)])
        elif p.type in ('INT', 'ENUM'):
            access = "int(%s)" % access
        lines.append("#define %s (%s)" % (f.macro(p), access))
    if formula.members:
        for i, m in enumerate(reg.members()):
            lines.append("#define FT_MEMBER_%s %d" % (m.prefix.upper(), i))
    return "\n".join(lines) + "\n"


def glsl_members(reg):
    """ft_hybrid_step(m, z, dr, c): member m's <prefix>_iterate (after the
    members' files, before the hybrid's)."""
    lines = ["void ft_hybrid_step(int member, inout vec3 z, inout float dr, vec3 c)", "{"]
    for i, m in enumerate(reg.members()):
        lines.append("  %sif (member == %d) {\n    %s_iterate(z, dr, c);\n  }" % ("else " if i else "", i, m.prefix))
    lines.append("}")
    return "\n".join(lines) + "\n"


def glsl_contract(formula):
    p = formula.prefix
    src = formula.glsl
    # The orbit traps' types (FtTraps), for a formula file that did not include them.
    lines = ['#include "common_lib.glsl"']
    vec = "vec3" if formula.is_3d else "vec2"
    if re.search(r'\bvoid\s+%s_orbit\s*\(' % p, src):
        lines.append("#define fractal_orbit %s_orbit" % p)
    else:
        lines.append("void fractal_orbit(%s p, inout FtTraps t) { ft_trap(t, %s); } /* no orbit: p itself */" % (
            vec, "p" if formula.is_3d else "vec3(p, 0.0)"))
    if not formula.is_3d:
        lines += ["#define FRACTAL_2D", "#define fractal_escape_count %s_escape_count" % p,
                  "#define fractal_2d_colour %s_colour" % p]
        return "\n".join(lines) + "\n"
    if formula.step_factor != 1.0:
        lines.append("float fractal_de(vec3 p) { return %r * %s_de(p); }" % (formula.step_factor, p))
    else:
        lines.append("#define fractal_de %s_de" % p)
    lines.append("#define fractal_albedo %s_albedo" % p)
    if re.search(r'\bbool\s+%s_bounded\s*\(' % p, src):
        lines.append("#define fractal_bounded %s_bounded" % p)
    else:
        lines.append("bool fractal_bounded(vec3 p) { return false; } /* the DE is a distance everywhere */")
    return "\n".join(lines) + "\n"


# -- what a formula's settings decide -----------------------------------------
def surface_props(settings):
    """Scene properties whose change moves the current formula's surface."""
    reg = registry()
    return ["fractal"] + [f.prop(p) for f in reg.uses(reg.of(settings)) for p in f.params]


def no_cpu_de_reason(settings):
    """Why the scene's formula has no float64 distance field to work with
    (cpu_de() is None), for a message."""
    f = registry().of(settings)
    if not f.is_3d:
        return "%s is 2D: it has no distance field" % f.label
    return "%s has no CPU distance estimate (its DE is GLSL only, as an imported one's)" % f.label


def label_of(prop):
    """'Power (mandelbulb_power)': a formula property as the user sees it."""
    if prop == "fractal":
        return "Fractal"
    for f in registry():
        for p in f.params:
            if f.prop(p) == prop:
                return "%s %s (%s)" % (f.label, p.label, prop)
    return prop


def bake_meta(settings):
    """The settings a bake depends on, as OpenVDB metadata (ft_<property>)."""
    meta = {"ft_fractal": settings.fractal}
    for name in surface_props(settings)[1:]:
        v = getattr(settings, name)
        if isinstance(v, bool):
            v = int(v)
        elif isinstance(v, float):
            v = float(v)
        elif isinstance(v, int):
            v = int(v)
        elif not isinstance(v, str):
            v = [float(x) for x in v]
        meta["ft_" + name] = v
    return meta


def cpu_de(settings):
    """p (N, 3) -> float64 distances for the scene's formula, or None for a
    2D one (no distance field) or one without a CPU DE (CPU_DE = False)."""
    f = registry().of(settings)
    return f.cpu_de(f.values(settings)) if f.has_cpu_de else None


def cpu_de_inside(settings):
    """p -> (distances, inside mask): inside is where the DE is no distance
    (the Mandelbulb's bounded orbits); None for a 2D formula or one without
    a CPU DE."""
    f = registry().of(settings)
    if not f.has_cpu_de:
        return None
    v = f.values(settings)
    de, inside = f.cpu_de(v), f.cpu_inside(v)
    return lambda p: (de(p), inside(p))
