"""Fragmentarium's .frag files as formula pairs (issue 52): a .frag that
defines `float DE(vec3 p)` becomes `<prefix>.py` + `<prefix>.glsl` in a
formula folder, its sliders the spec's parameters. Pure Python: no bpy, no
gpu (ui/frag_import.py is the operator, and the GPU compile check).

What a .frag may hold, and what becomes of it:
  uniform float|int|bool|vec2|vec3|vec4 X; slider[min,default,max] (a vector's
      bounds as (x,y,z) tuples), checkbox[true|false], color[r,g,b]
      -> PARAMETERS: FLOAT, INT (a checkbox: INT 0..1, read as `!= 0`),
         VECTOR (a color: subtype COLOR, 0..1)
  #group Name            -> the group (panel heading) of the uniforms after it
  #preset Default ... #endpreset
                         -> its values become the defaults; its Eye, Target and
                            Up the gallery view "default". Other presets are
                            named in a note, not imported.
  #include "DE-Raytracer.frag" (any of RAYTRACERS)
                         -> dropped: the engine traces; its look settings
                            (lights, AO, glow, orbit-trap colours) are not
                            imported, a note says so. Its orbitTrap global stays
                            (the DE may write it; nothing reads it)
  #include "MathUtils.frag", "Complex.frag"
                         -> frag_include/<name>.glsl, written for this engine
  #define providesInit with void init()
                         -> init() is called before each DE evaluation
                            (Fragmentarium: once a pixel; it reads only the
                            sliders, so the values are the same)
  #info, #camera, #donotrun  -> ignored
Anything else that needs Fragmentarium's own renderer (buffers, textures,
its `main`, `#define providesColor / providesBackground ...`, vertex
blocks, an unknown include or directive) is refused: every problem in one
message, and nothing written.

The spec written is Python the registry imports: it holds only identifiers
checked against strict patterns, numbers written by repr(float()) / repr(int())
and this module's fixed text. The .frag's code goes to the .glsl alone, its
comments removed (a commented `#include` never reaches the assembler), every
name it declares at file scope prefixed (<prefix>_fr_<name>), its uniforms
replaced by the registry's parameter macros.

The imported formula has no float64 CPU DE (CPU_DE = False): the camera-inside
warning, Fractal Fly, Clear Camera Path and SDF bakes need one and say so.
"""

import math
import os
import re
import sys

from . import Formula, SpecError, _load_module, layout, Registry

MAX_BYTES = 1 << 20   # a .frag is a few kB; 1 MB is far past any real one
MAX_LINE = 4000       # characters a line (minified code stays under this)
MAX_PARAMS = 32
INCLUDE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "frag_include")

# Fragmentarium's DE raytracers (Examples/Include): dropped, ours traces.
RAYTRACERS = frozenset((
    "DE-Raytracer.frag", "DE-Raytracer-v0.9.1.frag", "DE-Raytracer-v0.9.10.frag", "DE-RaytracerX.frag",
    "DE-Raytracer-Slicer.frag", "Fast-Raytracer.frag", "Soft-Raytracer.frag", "Subblue-Raytracer.frag",
    "IBL-Raytracer.frag", "Env-DE-Raytracer.frag", "Path-Raytracer.frag", "Sky-Pathtracer.frag",
    "IBL-Pathtracer.frag", "DE-Kn2.frag", "DE-Kn2cr11.frag", "DE-Kn8.frag",
))
# Helper libraries this module provides (frag_include/<stem>.glsl).
HELPERS = {"MathUtils.frag": "MathUtils.glsl", "Complex.frag": "Complex.glsl"}

_IDENT = re.compile(r'^[A-Za-z][A-Za-z0-9_]{0,39}$')
_NUMBER = re.compile(r'^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$')
_INT = re.compile(r'^[+-]?\d{1,7}$')
_GROUP = re.compile(r'^[A-Za-z0-9][A-Za-z0-9 _\-]{0,39}$')
_LABEL = re.compile(r'^[A-Za-z0-9][A-Za-z0-9 ()]*$')
_TOKEN = re.compile(r'(?<![\w.])([A-Za-z_]\w*)')
_GLSL_DIRECTIVES = ("define", "undef", "if", "ifdef", "ifndef", "else", "elif", "endif")
_TYPES = {"float": ('FLOAT', 1), "int": ('INT', 1), "bool": ('BOOL', 1),
          "vec2": ('VECTOR', 2), "vec3": ('VECTOR', 3), "vec4": ('VECTOR', 4)}
# Fragmentarium's own renderer: a .frag that uses these draws by itself.
_RENDERER_NAMES = ("gl_FragColor", "gl_FragCoord", "gl_FragData", "backbuffer", "pixelSize", "subframe")
# Names of the engine's shader a .frag's own identifiers must not shadow.
_ENGINE_NAME = re.compile(r'^(?:P|ft_\w*|FT_\w*|fractal_\w*)$')
DEFAULT_ALBEDO = (0.8, 0.8, 0.8)
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)


class FragError(ValueError):
    """A .frag that cannot be imported; the message names the file and
    every problem found, with its line."""


class Param:
    """One uniform of the .frag as a formula parameter."""

    def __init__(self, uniform, name, kind, size, default, lo, hi, group, line, colour=False):
        self.uniform, self.name, self.kind, self.size = uniform, name, kind, size
        self.default, self.min, self.max = default, lo, hi
        self.group, self.line, self.colour = group, line, colour


class Imported:
    """A translated .frag: the spec's and the GLSL's text, and what to tell
    the user (notes)."""

    def __init__(self, source, prefix, fid, label, params, spec, glsl, notes, line_map):
        self.source, self.prefix, self.id, self.label = source, prefix, fid, label
        self.params, self.spec, self.glsl, self.notes = params, spec, glsl, notes
        # line_map[i]: the .frag line of the .glsl's line i + 1 (0: generated).
        self.line_map = line_map

    def frag_line(self, glsl_line):
        if 1 <= glsl_line <= len(self.line_map):
            return self.line_map[glsl_line - 1]
        return 0


# -- reading -----------------------------------------------------------------
def read_text(path):
    """The .frag's text, refused past MAX_BYTES, not UTF-8, or with a line
    past MAX_LINE characters (before anything is parsed)."""
    name = os.path.basename(path)
    if not path.lower().endswith(".frag"):
        raise FragError("%s: not a Fragmentarium .frag file" % name)
    try:
        size = os.path.getsize(path)
        if size > MAX_BYTES:
            raise FragError("%s is %d bytes: a .frag to import may have %d at most" % (name, size, MAX_BYTES))
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as ex:
        raise FragError("%s cannot be read (%s)" % (name, ex.strerror or ex)) from None
    if len(data) > MAX_BYTES:
        raise FragError("%s is over %d bytes: a .frag to import may have %d at most" % (name, MAX_BYTES, MAX_BYTES))
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as ex:
        raise FragError("%s is not UTF-8 text (byte %d)" % (name, ex.start)) from None
    if "\0" in text:
        raise FragError("%s holds a NUL character: not a text file" % name)
    for number, line in enumerate(text.splitlines(), start=1):
        if len(line) > MAX_LINE:
            raise FragError("%s line %d is %d characters long: a line may have %d at most"
                            % (name, number, len(line), MAX_LINE))
    return text


def _strip_comments(text):
    """The text with // and /* */ comments blanked (newlines kept, so line
    numbers hold). Fragmentarium's annotations follow the `;` outside any
    comment, so they survive."""
    out = []
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', " ", text[i:j]))
            i = j
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def _shown(text, limit=40):
    """A piece of the user's file quoted in a message (never in the spec)."""
    text = text.strip()
    return repr(text if len(text) <= limit else text[:limit] + "...")


# -- names ---------------------------------------------------------------------
def prefix_for(path):
    """'frag_<file stem in snake_case>': the file's name reduced to
    [a-z0-9_] (24 characters at most)."""
    stem = os.path.splitext(os.path.basename(path))[0]
    stem = re.sub(r'(?<=[a-z0-9])(?=[A-Z])', '_', stem)
    stem = re.sub(r'[^a-z0-9]+', '_', stem.lower()).strip("_")[:18].strip("_") or "imported"
    return "frag_" + stem


def _snake(name):
    s = re.sub(r'(?<=[a-z0-9])(?=[A-Z])', '_', name)
    s = re.sub(r'(?<=[A-Z])(?=[A-Z][a-z])', '_', s)
    s = re.sub(r'_+', '_', s.lower()).strip("_")
    return s if re.match(r'^[a-z]', s) else "u_" + s


def _label(name):
    s = re.sub(r'(?<=[a-z0-9])(?=[A-Z])', ' ', name)
    s = re.sub(r'(?<=[A-Z])(?=[A-Z][a-z])', ' ', s).replace("_", " ").strip()
    s = re.sub(r' +', ' ', s)
    return (s[:1].upper() + s[1:]) or name


# -- numbers -------------------------------------------------------------------
def _number(text, what, problems, line, integer=False):
    t = text.strip()
    if integer:
        if not _INT.match(t):
            problems.append("line %d: %s %s is not a whole number" % (line, what, _shown(t)))
            return None
        return int(t)
    if not _NUMBER.match(t):
        problems.append("line %d: %s %s is not a number" % (line, what, _shown(t)))
        return None
    v = float(t)
    if not math.isfinite(v) or abs(v) > 1e30:
        problems.append("line %d: %s %s is out of range" % (line, what, _shown(t)))
        return None
    return v


def _vector(text, size, what, problems, line):
    t = text.strip()
    if size > 1:
        if not (t.startswith("(") and t.endswith(")")):
            problems.append("line %d: %s %s is not a (x,y...) tuple" % (line, what, _shown(t)))
            return None
        t = t[1:-1]
    parts = t.split(",")
    if len(parts) != size:
        problems.append("line %d: %s %s needs %d components" % (line, what, _shown(text), size))
        return None
    vals = [_number(x, what, problems, line) for x in parts]
    return None if any(v is None for v in vals) else tuple(vals)


def _split_top(text):
    """Split at commas outside parentheses."""
    out, depth, cur = [], 0, []
    for ch in text:
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        if ch == "," and depth == 0:
            out.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    out.append("".join(cur))
    return out


_UNIFORM = re.compile(r'^\s*uniform\b(.*)$')
_UNIFORM_DECL = re.compile(r'^\s+(\w+)\s+([^;]*?)\s*;(.*)$')
_ANNOTATION = re.compile(r'^\s*(slider|checkbox|color)\s*\[(.*)\]\s*;?\s*$')


def _uniform(rest, line, group, problems):
    """A Param from the text after `uniform`, or None (a problem noted)."""
    m = _UNIFORM_DECL.match(rest)
    if not m:
        problems.append("line %d: a uniform must be `uniform <type> <Name>; <annotation>` on one line" % line)
        return None
    gtype, name, annotation = m.groups()
    if not _IDENT.match(name):
        problems.append("line %d: uniform name %s is not an identifier (a letter, then letters, digits, _; 40 at "
                        "most)"
                        % (line, _shown(name)))
        return None
    if gtype not in _TYPES:
        problems.append("line %d: uniform %s: type %s cannot be a parameter (float, int, bool, vec2-4 can; "
                        "textures and buffers need Fragmentarium's renderer)" % (line, name, _shown(gtype)))
        return None
    kind, size = _TYPES[gtype]
    a = _ANNOTATION.match(annotation)
    if not a and name == "time":
        problems.append("line %d: uniform time is Fragmentarium's clock, not a setting: make it a slider (and key "
                        "it) instead" % line)
        return None
    if not a:
        what = "has no slider, checkbox or color annotation" if not annotation.strip() else \
            "annotation %s is not slider[...], checkbox[...] or color[...]" % _shown(annotation)
        problems.append("line %d: uniform %s %s" % (line, name, what))
        return None
    tag, body = a.groups()
    n = len(problems)
    pname = _snake(name)
    if tag == "checkbox":
        if kind != 'BOOL':
            problems.append("line %d: uniform %s: checkbox[...] needs a bool" % (line, name))
            return None
        v = body.strip().lower()
        if v not in ("true", "false"):
            problems.append("line %d: uniform %s: checkbox value %s is not true or false" % (line, name, _shown(body)))
            return None
        return Param(name, pname, 'BOOL', 1, int(v == "true"), 0, 1, group, line)
    if tag == "color":
        if kind != 'VECTOR' or size not in (3, 4):
            problems.append("line %d: uniform %s: color[...] needs a vec3 or vec4" % (line, name))
            return None
        vals = _vector("(%s)" % body, size, "uniform %s color" % name, problems, line)
        if vals is None:
            return None
        return Param(name, pname, 'VECTOR', size, vals, 0.0, max(1.0, max(vals)), group, line, colour=True)
    if kind == 'BOOL':
        problems.append("line %d: uniform %s: a bool takes checkbox[true|false]" % (line, name))
        return None
    bounds = _split_top(body)
    if len(bounds) != 3:
        problems.append("line %d: uniform %s: slider[...] needs min, default and max, got %s"
                        % (line, name, _shown(body)))
        return None
    what = ["uniform %s slider %s" % (name, w) for w in ("min", "default", "max")]
    if kind == 'VECTOR':
        vals = [_vector(b, size, w, problems, line) for b, w in zip(bounds, what)]
    else:
        vals = [_number(b, w, problems, line, integer=kind == 'INT') for b, w in zip(bounds, what)]
    if len(problems) > n:
        return None
    lo, default, hi = vals
    if kind == 'VECTOR':
        # The registry's vector range is one min and one max for every component.
        lo, hi = min(lo + default), max(hi + default)
    else:
        lo, hi = min(lo, default), max(hi, default)
    if not lo < hi:
        problems.append("line %d: uniform %s: slider min must be below its max" % (line, name))
        return None
    return Param(name, pname, kind, size, default, lo, hi, group, line)


# -- presets -------------------------------------------------------------------
def _preset_values(lines):
    """{key: value text} of a preset block's `Key = value` lines."""
    out = {}
    for number, text in lines:
        if "=" not in text:
            continue
        key, value = text.split("=", 1)
        value = re.sub(r'\s+(?:Locked|NotLocked)\s*$', "", value.strip())
        out[key.strip()] = (number, value)
    return out


def _apply_preset(params, values, problems):
    by_uniform = {p.uniform: p for p in params}
    for key, (line, text) in values.items():
        p = by_uniform.get(key)
        if p is None:
            continue  # the raytracer's or the camera's
        what = "preset Default: %s" % key
        if p.kind == 'BOOL':
            if text.lower() not in ("true", "false"):
                problems.append("line %d: %s = %s is not true or false" % (line, what, _shown(text)))
                continue
            p.default = int(text.lower() == "true")
        elif p.kind == 'VECTOR':
            v = _vector("(%s)" % text if p.size > 1 else text, p.size, what, problems, line)
            if v is not None:
                p.default = v
                p.min, p.max = min(p.min, min(v)), max(p.max, max(v))
        else:
            v = _number(text, what, problems, line, integer=p.kind == 'INT')
            if v is not None:
                p.default = v
                p.min, p.max = min(p.min, v), max(p.max, v)


def _view(values, problems):
    """The gallery view of the Default preset's camera (Eye, Target, Up),
    or a view from +z."""
    eye, target, up = values.get("Eye"), values.get("Target"), values.get("Up")
    if eye is None or target is None:
        return dict(name="default", eye=(0.0, 0.0, 4.0), front=(0.0, 0.0, -1.0), up=(0.0, 1.0, 0.0))
    n = len(problems)
    e = _vector("(%s)" % eye[1], 3, "preset Default: Eye", problems, eye[0])
    t = _vector("(%s)" % target[1], 3, "preset Default: Target", problems, target[0])
    u = _vector("(%s)" % up[1], 3, "preset Default: Up", problems, up[0]) if up else (0.0, 1.0, 0.0)
    if len(problems) > n:
        return None
    d = [b - a for a, b in zip(e, t)]
    length = math.sqrt(sum(x * x for x in d))
    if length == 0.0:
        problems.append("line %d: preset Default: Eye and Target are the same point" % eye[0])
        return None
    return dict(name="default", eye=e, front=tuple(x / length for x in d), up=u)


# -- the GLSL ------------------------------------------------------------------
_DECL_FN = re.compile(r'^\s*(?:(?:const|highp|mediump|lowp|in|out)\s+)*\w+(?:\s*\[\s*\d*\s*\])?\s+(\w+)\s*\(', re.S)
_DECL_STRUCT = re.compile(r'^\s*struct\s+(\w+)', re.S)
_DECL_VAR = re.compile(r'^\s*(?:(?:const|highp|mediump|lowp)\s+)*(\w+)(?:\s*\[\s*\w*\s*\])?\s+(.*)$', re.S)
_DE = re.compile(r'\bfloat\s+DE\s*\(\s*(?:in\s+)?vec3\s+\w+\s*\)\s*\{')


def _top_level_names(code):
    """Names the code declares at file scope: functions, structs, globals
    (their declarators), in order of appearance."""
    names = []
    depth, start = 0, 0
    chunks = []
    paren = 0
    for i, ch in enumerate(code):
        if ch == "(":
            paren += 1
        elif ch == ")":
            paren -= 1
        elif ch == "{":
            if depth == 0:
                chunks.append(code[start:i] + "{")
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                start = i + 1
        elif ch == ";" and depth == 0 and paren == 0:
            chunks.append(code[start:i] + ";")
            start = i + 1
    for chunk in chunks:
        chunk = "\n".join(x for x in chunk.splitlines() if not x.lstrip().startswith("#"))
        m = _DECL_STRUCT.match(chunk)
        if m:
            names.append(m.group(1))
            continue
        m = _DECL_FN.match(chunk)
        if m:
            names.append(m.group(1))
            continue
        m = _DECL_VAR.match(chunk)
        if m and m.group(1) not in ("return", "uniform", "precision"):
            for declarator in _split_top(m.group(2).rstrip(";{")):
                d = re.match(r'\s*(\w+)', declarator)
                if d:
                    names.append(d.group(1))
    return names


def _balanced(code, problems):
    """The parse check without a GPU: braces, parentheses and brackets pair."""
    pairs = {")": "(", "}": "{", "]": "["}
    stack = []
    for number, line in enumerate(code.splitlines(), start=1):
        if line.lstrip().startswith("#"):
            continue
        for ch in line:
            if ch in "({[":
                stack.append((ch, number))
            elif ch in pairs:
                if not stack or stack[-1][0] != pairs[ch]:
                    problems.append("line %d: %r closes nothing open" % (number, ch))
                    return
                stack.pop()
    if stack:
        problems.append("line %d: %r is never closed" % (stack[-1][1], stack[-1][0]))


def translate(text, path):
    """Imported from a .frag's text (path names it and gives the prefix).
    Raises FragError naming every problem."""
    name = os.path.basename(path)
    prefix = prefix_for(path)
    fid = prefix.upper()
    label = _label(re.sub(r'^frag_', "", prefix).title().replace("_", " ")) + " (Fragmentarium)"
    code = _strip_comments(text.replace("\r\n", "\n").replace("\r", "\n"))
    lines = code.split("\n")
    problems, notes = [], []
    params = []
    helpers = []            # frag_include files, in include order
    dropped = []
    group = "Shape"
    presets = []            # [(name, [(line, text)])]
    in_preset = None
    provides_init = 0       # the line of #define providesInit
    keep = []               # (frag line, text) of the code kept, uniforms and directives blanked
    for number, line in enumerate(lines, start=1):
        stripped = line.strip()
        if in_preset is not None:
            if re.match(r'^#endpreset\b', stripped):
                in_preset = None
            else:
                presets[-1][1].append((number, stripped))
            keep.append((number, ""))
            continue
        if stripped.startswith("#"):
            m = re.match(r'^#\s*(\w+)\s*(.*)$', stripped)
            word, arg = (m.group(1), m.group(2)) if m else ("", stripped)
            out = ""
            if word == "include":
                inc = re.match(r'^"([^"]*)"$', arg.strip())
                inc_name = os.path.basename(inc.group(1)) if inc else None
                if inc_name in RAYTRACERS:
                    dropped.append(inc_name)
                elif inc_name in HELPERS:
                    if inc_name not in helpers:
                        helpers.append(inc_name)
                else:
                    problems.append("line %d: #include %s is not a raytracer this engine replaces (DE-Raytracer.frag, "
                                    "Fast-Raytracer.frag, DE-Kn2.frag, ...) or a helper it provides (%s)"
                                    % (number, _shown(inc_name or arg), ", ".join(sorted(HELPERS))))
            elif word == "group":
                # A panel heading: its letters, digits, spaces, _ and - (a
                # name of other characters alone heads "Shape").
                group = re.sub(r' +', ' ', re.sub(r'[^A-Za-z0-9 _\-]', '', arg)).strip()[:40].strip() or "Shape"
                group = group if _GROUP.match(group) else "Shape"
            elif word == "preset":
                presets.append((arg.strip(), []))
                in_preset = True
            elif word in ("info", "camera", "donotrun"):
                pass
            elif word == "version":
                notes.append("#version dropped (the engine sets its own)")
            elif word == "define" and re.match(r'^providesInit\b', arg):
                provides_init = number
                out = line
            elif word == "define" and re.match(r'^provides\w*', arg):
                problems.append("line %d: #define %s needs the functions Fragmentarium's renderer calls for it "
                                "(only DE(vec3) is imported)" % (number, arg.split()[0]))
            elif word in _GLSL_DIRECTIVES:
                out = line
            else:
                problems.append("line %d: #%s is Fragmentarium's or GLSL's and cannot be imported" % (number, word))
            keep.append((number, out))
            continue
        m = _UNIFORM.match(line)
        if m:
            p = _uniform(m.group(1), number, group, problems)
            if p is not None:
                params.append(p)
            keep.append((number, ""))
            continue
        keep.append((number, line))
    if in_preset is not None:
        problems.append("#preset %s has no #endpreset" % _shown(presets[-1][0]))
    body = "\n".join(t for _n, t in keep)
    if not _DE.search(body):
        problems.append("no `float DE(vec3 p) { ... }`: the distance estimator to import")
    for word in _RENDERER_NAMES:
        if re.search(r'\b%s\b' % word, body):
            problems.append("uses %s: Fragmentarium's own rendering, not a distance estimator" % word)
    top = _top_level_names(body)
    if "main" in top:
        problems.append("defines main(): its own renderer (only DE(vec3) is imported)")
    if provides_init and not re.search(r'\bvoid\s+init\s*\(\s*(?:void\s*)?\)\s*\{', body):
        problems.append("line %d: #define providesInit, but no void init() { ... } to call" % provides_init)
    _balanced(body, problems)
    # Parameters: their names, their count, defaults from the Default preset.
    seen = {}
    for p in params:
        if len(prefix) + 1 + len(p.name) > 60:
            problems.append("line %d: uniform %s: its setting's name %s_%s would pass Blender's 63 characters"
                            % (p.line, p.uniform, prefix, p.name))
        if p.name in seen:
            problems.append("line %d: uniform %s is parameter %s, as %s is (line %d)" % (
                p.line, p.uniform, p.name, seen[p.name].uniform, seen[p.name].line))
        seen[p.name] = p
        if p.uniform in top:
            problems.append("line %d: uniform %s is declared again in the code" % (p.line, p.uniform))
    if len(params) > MAX_PARAMS:
        problems.append("%d uniforms: a formula takes %d at most" % (len(params), MAX_PARAMS))
    default = next((b for n, b in presets if n.lower() == "default"), None)
    values = _preset_values(default) if default is not None else {}
    _apply_preset(params, values, problems)
    view = _view(values, problems)
    if problems:
        raise FragError("%s cannot be imported (nothing was written):\n  %s" % (name, "\n  ".join(problems)))

    if dropped:
        notes.append("%s dropped: Fractal Tracer traces and lights it (its light, AO, glow and orbit-trap color "
                     "settings are not imported)" % ", ".join(sorted(set(dropped))))
    others = [n or "(unnamed)" for n, _b in presets if n.lower() != "default"]
    if others:
        notes.append("%d presets not imported (only Default): %s" % (
            len(others), ", ".join(_shown(n, 24) for n in others[:8])))
    if provides_init:
        notes.append("init() runs before each DE evaluation (in Fragmentarium once a pixel: the same values)")
    albedo = _preset_colour(values)
    glsl, line_map = _glsl(prefix, body, params, helpers, top, bool(provides_init), albedo)
    spec = _spec(prefix, fid, label, params, view)
    return Imported(name, prefix, fid, label, params, spec, glsl, notes, line_map)


def _preset_colour(values):
    """The Default preset's BaseColor (the raytracer's setting, where the
    .frag declares none) as the albedo, or the default grey."""
    entry = values.get("BaseColor")
    if entry is None:
        return DEFAULT_ALBEDO
    quiet = []
    v = _vector("(%s)" % entry[1], 3, "preset Default: BaseColor", quiet, entry[0])
    return v if v is not None and all(0.0 <= x <= 1.0 for x in v) else DEFAULT_ALBEDO


def _glsl(prefix, body, params, helpers, top, call_init=False, default_albedo=DEFAULT_ALBEDO):
    """The .glsl: the helpers, the .frag's code renamed, the contract."""
    helper_text = []
    for h in helpers:
        with open(os.path.join(INCLUDE_DIR, HELPERS[h]), encoding="utf-8") as f:
            helper_text.append(_strip_comments(f.read()))
    helper_names = _top_level_names("\n".join(helper_text))
    rename = {}
    for p in params:
        macro = ("%s_%s" % (prefix, p.name)).upper()
        rename[p.uniform] = "(%s != 0)" % macro if p.kind == 'BOOL' else macro
    declared = set(top) | set(helper_names)
    declared |= {m for m in re.findall(r'^\s*#\s*define\s+(\w+)', body, re.M)}
    uses_trap = "orbitTrap" in set(_TOKEN.findall(body)) and "orbitTrap" not in declared
    if uses_trap:
        declared.add("orbitTrap")
    for n in declared:
        rename.setdefault(n, "%s_fr_%s" % (prefix, n.lstrip("_") or "x"))

    def sub(text):
        return _TOKEN.sub(lambda m: rename.get(m.group(1)) or (
            "%s_fr_%s" % (prefix, m.group(1)) if _ENGINE_NAME.match(m.group(1)) else m.group(1)), text)

    out, line_map = [], []

    def emit(text, frag_line=0):
        for t in text.split("\n"):
            out.append(t)
            line_map.append(frag_line)

    emit("/* Imported from a Fragmentarium .frag by Fractal Tracer (fractals/frag_import.py): import the .frag "
         "again to change it. */")
    for h, text in zip(helpers, helper_text):
        emit("/* %s (fractals/frag_include/%s) */" % (h, HELPERS[h]))
        emit("\n".join(x.rstrip() for x in sub(text).split("\n") if x.strip()))
    if uses_trap:
        emit("vec4 %s = vec4(10000.0); /* the raytracer's orbitTrap: the DE may write it */" % rename["orbitTrap"])
    emit("/* The .frag's code. */")
    body_lines = body.split("\n")
    while body_lines and not body_lines[-1].strip():
        body_lines.pop()
    for number, text in enumerate(body_lines, start=1):
        emit(sub(text).rstrip(), number)
    reset = ("  %s = vec4(10000.0);\n" % rename["orbitTrap"]) if uses_trap else ""
    if call_init:
        reset += "  %s();\n" % rename["init"]
    emit("float %s_de(vec3 p)\n{\n%s  return %s(p);\n}" % (prefix, reset, rename["DE"]))
    colour = next((p for p in params if p.colour and re.match(r'^(Base)?Colou?r$', p.uniform)), None)
    albedo = ("(%s).rgb" % rename[colour.uniform] if colour.size == 4 else rename[colour.uniform]) if colour \
        else "vec3(%s)" % ", ".join(repr(float(x)) for x in default_albedo)
    emit("vec3 %s_albedo(vec3 p)\n{\n  return %s;\n}" % (prefix, albedo))
    return "\n".join(out) + "\n", line_map


# -- the spec -------------------------------------------------------------------
def _q(text, pattern):
    """A string literal of text that matches pattern (nothing else is ever
    written into the spec)."""
    if not pattern.match(text):
        raise FragError("internal: %r is not a safe name for the spec" % (text,))
    return "'%s'" % text


def _num(v, integer=False):
    if integer:
        return repr(int(v))
    v = float(v)
    if not math.isfinite(v):
        raise FragError("internal: %r is not finite" % (v,))
    return repr(v)


def _vec(vals):
    return "(%s)" % ", ".join(_num(x) for x in vals)


_SPEC_NAME = re.compile(r'^[a-z][a-z0-9_]*$')
_SPEC_ID = re.compile(r'^[A-Z][A-Z0-9_]*$')


def _spec(prefix, fid, label, params, view):
    rows = []
    for p in params:
        kind = 'INT' if p.kind == 'BOOL' else p.kind
        integer = kind == 'INT'
        fields = ["name=%s" % _q(p.name, _SPEC_NAME), "label=%s" % _q(_label(p.uniform), _LABEL),
                  "type=%s" % _q(kind, _SPEC_ID)]
        if kind == 'VECTOR':
            fields += ["size=%s" % _num(p.size, True), "default=%s" % _vec(p.default)]
            if p.colour:
                fields.append("subtype='COLOR'")
        else:
            fields.append("default=%s" % _num(p.default, integer))
        fields += ["min=%s" % _num(p.min, integer), "max=%s" % _num(p.max, integer),
                   "group=%s" % _q(p.group, _GROUP)]
        what = "checkbox (0 off, 1 on)" if p.kind == 'BOOL' else "color" if p.colour else "slider"
        fields.append('description="The .frag\'s %s %s"' % (what, _q(p.uniform, _IDENT)[1:-1]))
        rows.append("    dict(%s)," % ", ".join(fields))
    views = ""
    if view is not None:
        views = "VIEWS = (dict(name='default', eye=%s, front=%s, up=%s),)\n" % (
            _vec(view["eye"]), _vec(view["front"]), _vec(view["up"]))
    return ('"""Imported from a Fragmentarium .frag by Fractal Tracer (fractals/frag_import.py): its\n'
            'distance estimator in %s.glsl. Import the .frag again to change it."""\n\n'
            "ID = %s\nLABEL = %s\nPREFIX = %s\nDESCRIPTION = 'Imported from Fragmentarium'\n"
            "# Its DE is GLSL only: no float64 de(p, v) (fractals/__init__.py CPU_DE).\n"
            "CPU_DE = False\n"
            "PARAMETERS = (\n%s\n)\n"
            "TERMINATION = dict(max_steps=%s, hit_epsilon=%s, view_distance=%s)\n%s") % (
        _q(prefix, _SPEC_NAME)[1:-1], _q(fid, _SPEC_ID), _q(label, _LABEL), _q(prefix, _SPEC_NAME),
        "\n".join(rows), _num(TERMINATION["max_steps"], True), _num(TERMINATION["hit_epsilon"]),
        _num(TERMINATION["view_distance"]), views)


# -- writing ---------------------------------------------------------------------
def _remove(*paths):
    for path in paths:
        try:
            os.remove(path)
        except FileNotFoundError:
            pass


def write_pair(imported, folder, registry=None, check=None, replace=False):
    """Write the pair into folder, or nothing: the spec is loaded and checked
    by the registry's own Formula (and its parameter block layout), then
    check(formula, imported) runs (the GPU compile check; it raises
    FragError), both before the files take their names. registry: the formulas now
    registered, whose IDs and prefixes it must not repeat (its own earlier
    import in this folder is replaced only with replace). Returns the .py's
    path."""
    folder = os.path.abspath(folder)
    py = os.path.join(folder, imported.prefix + ".py")
    glsl = os.path.join(folder, imported.prefix + ".glsl")
    if not replace and (os.path.exists(py) or os.path.exists(glsl)):
        raise FragError("%s is imported already (%s): tick Replace to import it again" % (imported.source, py))
    for f in registry or ():
        if (f.id == imported.id or f.prefix == imported.prefix) and os.path.abspath(f.path) != py:
            raise FragError("%s: formula %s is registered already by %s: rename the .frag" % (
                imported.source, imported.id, f.path))
    created = not os.path.isdir(folder)
    os.makedirs(folder, exist_ok=True)
    # Staged under names the registry never loads (it skips _*.py).
    tmp_py = os.path.join(folder, "_importing_" + imported.prefix + ".py")
    tmp_glsl = os.path.join(folder, "_importing_" + imported.prefix + ".glsl")
    try:
        with open(tmp_glsl, "w", encoding="utf-8", newline="\n") as f:
            f.write(imported.glsl)
        with open(tmp_py, "w", encoding="utf-8", newline="\n") as f:
            f.write(imported.spec)
        formula = _staged_formula(tmp_py, tmp_glsl, py)
        if check is not None:
            check(formula, imported)
        os.replace(tmp_glsl, glsl)
        os.replace(tmp_py, py)
    finally:
        _remove(tmp_py, tmp_glsl)
        if created and not os.listdir(folder):
            os.rmdir(folder)  # a refusal leaves no folder of its own either
    return py


def _staged_formula(tmp_py, tmp_glsl, py):
    """The registry's Formula of the staged pair (its GLSL read from the
    staged file), refused as a FragError where the registry would refuse it."""
    keep, sys.dont_write_bytecode = sys.dont_write_bytecode, True  # no __pycache__ of the staged spec
    try:
        module = _load_module(tmp_py)
        formula = Formula(module, tmp_py)
        formula.path = py
        layout(Registry({formula.id: formula}), formula)
    except SpecError as ex:
        raise FragError("the formula written from it does not register: %s" % ex) from None
    finally:
        sys.dont_write_bytecode = keep
    return formula


def import_file(path, folder, registry=None, check=None, replace=False):
    """(Imported, path of the .py written): read, translate, write."""
    imported = translate(read_text(path), path)
    return imported, write_pair(imported, folder, registry, check, replace)


_LOG_SOURCE = re.compile(r'^\s*\|?\s*(\d+)\s*\|\s?(.*)$')
_LOG_ERROR = (
    re.compile(r':(\d+):\d+:\s*Error:\s*(.*)$'),              # Blender's own report of the log
    re.compile(r'^\s*(?:ERROR:\s*)?\d+:(\d+)\(\d+\):\s*error:\s*(.*)$', re.I),  # Mesa
    re.compile(r'^\s*\d+\((\d+)\)\s*:\s*error\s*\w*:\s*(.*)$', re.I),         # NVIDIA
    re.compile(r'^\s*\|?\s*()Error:\s*(.*)$'),                 # Blender 4.x: no line number
)


def compile_errors(log, imported, glsl):
    """The error lines of a compiler log, each placed at its .frag line
    where its line number and source text are those of the formula's .glsl
    (the log does not say which file of the shader an error is in)."""
    lines = glsl.split("\n")
    out, quoted = [], None
    for text in log.splitlines():
        m = _LOG_SOURCE.match(text)
        if m and not any(e.search(text) for e in _LOG_ERROR):
            quoted = m.group(2)
            continue
        for pattern in _LOG_ERROR:
            e = pattern.search(text)
            if e:
                break
        else:
            continue
        number, message = int(e.group(1) or 0), e.group(2).strip()[:200]
        ours = 1 <= number <= len(lines) and (quoted is None or quoted.strip() == lines[number - 1].strip())
        frag = imported.frag_line(number) if ours else 0
        if frag:
            out.append("%s line %d: %s" % (imported.source, frag, message))
        elif ours:
            out.append("%s (its generated code, .glsl line %d): %s" % (imported.source, number, message))
        elif message not in out:
            out.append(message)
        quoted = None
    return out
