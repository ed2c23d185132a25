"""Importing Fragmentarium .frag files (fractals/frag_import.py, the
operator in ui/frag_import.py): the import renders what a hand-written pair
of the same DE renders, its sliders are the formula's settings, and a file
it cannot translate is refused by name with nothing written. The .frag
files are written here, in Fragmentarium's format."""

import os
import re
import textwrap

import addon_utils
import bpy
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import in_gpu_context, on_llvmpipe, render_passes

MODULE = "bl_ext.user_default.fractal_tracer"

# A folding IFS of balls, rotated by MathUtils' rotationMatrix3 each fold.
FRAG = r'''
#info A test IFS (written for Fractal Tracer's import tests)
#include "MathUtils.frag"
#include "DE-Raytracer.frag"
#group Fold
// Scale of each fold
uniform float Scale; slider[1.5,2.0,3.0]
// Centre of the scaling
uniform vec3 Offset; slider[(0,0,0),(1,1,1),(2,2,2)]
uniform float Angle; slider[-180,0,180]
uniform int Iterations; slider[1,5,12]
#group Look (colors: "1")
uniform bool Mirror; checkbox[true]
uniform vec3 BaseColor; color[0.9,0.5,0.2]

#define BALL 1.0
#define providesInit

float radius;

void init() {
  radius = BALL; // the ball is 0 unless init() runs
}

float DE(vec3 p) {
  mat3 rot = rotationMatrix3(vec3(0.0, 0.0, 1.0), Angle);
  float k = 1.0;
  for (int i = 0; i < Iterations; i++) {
    if (Mirror) p = abs(p);
    p = rot * p;
    p = p * Scale - Offset * (Scale - 1.0);
    k *= Scale;
    orbitTrap = min(orbitTrap, vec4(abs(p), dot(p, p)));
  }
  return (length(p) - radius) / k;
}

#preset Default
FOV = 0.4
Eye = 0.2,0.15,2.0
Target = 0,0,0
Up = 0,1,0
Scale = 2.2
Offset = 1,0.7,0.4
Angle = 30
Iterations = 4
#endpreset

#preset Twisted
Angle = 90
#endpreset
'''

# The same DE written by hand as a formula pair: the rotation spelled out,
# as Fragmentarium's rotationMatrix3(axis z, a) * p turns p (by -a).
HAND_SPEC = '''
import numpy as np
ID = 'TEST_HAND_IFS'
LABEL = "Test Hand IFS"
PREFIX = "test_hand_ifs"
PARAMETERS = (
    dict(name="scale", default=2.2, min=1.5, max=3.0),
    dict(name="offset", type='VECTOR', default=(1.0, 0.7, 0.4), min=0.0, max=2.0),
    dict(name="angle", default=30.0, min=-180.0, max=180.0),
    dict(name="iterations", type='INT', default=4, min=1, max=12),
    dict(name="mirror", type='INT', default=1, min=0, max=1),
    dict(name="base_color", type='VECTOR', default=(0.9, 0.5, 0.2), min=0.0, max=1.0),
)
TERMINATION = dict(max_steps=999, hit_epsilon=1e-4, view_distance=32.0)

def de(p, v):
    a = np.radians(v["angle"])
    c, s = np.cos(a), np.sin(a)
    k = 1.0
    for _ in range(v["iterations"]):
        if v["mirror"]:
            p = np.abs(p)
        p = np.stack([c * p[:, 0] + s * p[:, 1], -s * p[:, 0] + c * p[:, 1], p[:, 2]], 1)
        p = p * v["scale"] - np.asarray(v["offset"]) * (v["scale"] - 1.0)
        k *= v["scale"]
    return (np.linalg.norm(p, axis=1) - 1.0) / k
'''

HAND_GLSL = '''
float test_hand_ifs_de(vec3 p)
{
  float a = radians(TEST_HAND_IFS_ANGLE);
  float c = cos(a);
  float s = sin(a);
  float k = 1.0;
  for (int i = 0; i < TEST_HAND_IFS_ITERATIONS; i++) {
    if (TEST_HAND_IFS_MIRROR != 0) {
      p = abs(p);
    }
    p = vec3(c * p.x + s * p.y, -s * p.x + c * p.y, p.z);
    p = p * TEST_HAND_IFS_SCALE - TEST_HAND_IFS_OFFSET * (TEST_HAND_IFS_SCALE - 1.0);
    k *= TEST_HAND_IFS_SCALE;
  }
  return (length(p) - 1.0) / k;
}
vec3 test_hand_ifs_albedo(vec3 p) { return TEST_HAND_IFS_BASE_COLOR; }
'''


def _frag(tmp_path, text, name="test_ifs.frag"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return str(path)


def _files(folder):
    return sorted(os.listdir(folder)) if os.path.isdir(folder) else []


@pytest.fixture
def user_folder(ft):
    """The user's formula folder (inside the test session's own
    BLENDER_USER_RESOURCES, tests/conftest.py): empty before, emptied and
    the properties rebuilt after."""
    folder = ft.engine.properties.user_formula_folder()
    assert folder.startswith(os.environ["BLENDER_USER_RESOURCES"]) and not _files(folder)
    yield folder
    if _files(folder):
        for name in _files(folder):
            os.remove(os.path.join(folder, name))
        addon_utils.disable(MODULE)
        addon_utils.enable(MODULE)


@pytest.fixture
def hand_pair(tmp_path, monkeypatch):
    folder = tmp_path / "hand"
    folder.mkdir()
    (folder / "test_hand_ifs.py").write_text(HAND_SPEC)
    (folder / "test_hand_ifs.glsl").write_text(HAND_GLSL)
    monkeypatch.setenv("FRACTAL_TRACER_FORMULAS", str(folder))
    addon_utils.disable(MODULE)
    addon_utils.enable(MODULE)
    yield folder
    monkeypatch.delenv("FRACTAL_TRACER_FORMULAS")
    addon_utils.disable(MODULE)
    addon_utils.enable(MODULE)


def _render(scene):
    scene.view_layers[0].use_pass_z = True
    p = render_passes(scene)
    return p["Combined"][..., :3], p["Depth"][..., 0]


def test_the_import_renders_as_the_hand_written_pair(hand_pair, user_folder, scene, tmp_path, ft):
    path = _frag(tmp_path, FRAG)
    assert bpy.ops.fractal_tracer.import_frag(filepath=path) == {'FINISHED'}
    assert _files(user_folder) == ["frag_test_ifs.glsl", "frag_test_ifs.py"]
    s = scene.fractal_tracer
    # Selectable at once, and the scene's formula now; its Default preset's camera is its view.
    assert s.fractal == 'FRAG_TEST_IFS'
    bpy.ops.fractal_tracer.gallery_view(view="frag_test_ifs/default")
    assert tuple(scene.camera.location) == pytest.approx((0.2, 0.15, 2.0))
    s.shading = 'LIT'
    imported, imported_depth = _render(scene)

    s.fractal = 'TEST_HAND_IFS'
    hand, hand_depth = _render(scene)
    hit = hand_depth < 1e9
    assert 0.1 < hit.mean() < 0.9
    assert ((imported_depth < 1e9) == hit).mean() >= 0.99
    both = hit & (imported_depth < 1e9)
    assert np.allclose(imported_depth[both], hand_depth[both], rtol=1e-3)
    diff = np.abs(imported - hand).max(axis=-1)
    assert np.mean(diff < 0.02) >= 0.99 and diff.mean() < 0.005
    # The comparison tells the rotation's sense apart: turned the other way
    # the hand-written pair renders another picture.
    s.test_hand_ifs_angle = -30.0
    other, other_depth = _render(scene)
    assert ((other_depth < 1e9) != hit).mean() > 0.05


def test_sliders_checkbox_and_color_become_its_settings(user_folder, scene, tmp_path, ft):
    result = bpy.ops.fractal_tracer.import_frag(filepath=_frag(tmp_path, FRAG))
    assert result == {'FINISHED'}
    s = scene.fractal_tracer
    rna = s.bl_rna.properties
    f = ft.fractals.registry()['FRAG_TEST_IFS']
    assert [(p.name, p.type, p.group) for p in f.params] == [
        ("scale", 'FLOAT', "Fold"), ("offset", 'VECTOR', "Fold"), ("angle", 'FLOAT', "Fold"),
        ("iterations", 'INT', "Fold"), ("mirror", 'INT', "Look colors 1"), ("base_color", 'VECTOR', "Look colors 1")]
    # slider[min, default, max], the Default preset's value as the default.
    scale = rna["frag_test_ifs_scale"]
    assert (scale.name, scale.hard_min, scale.hard_max, scale.default) == (
        "Scale", 1.5, 3.0, pytest.approx(2.2))
    it = rna["frag_test_ifs_iterations"]
    assert (it.type, it.hard_min, it.hard_max, it.default) == ('INT', 1, 12, 4)
    offset = rna["frag_test_ifs_offset"]
    assert offset.array_length == 3 and tuple(offset.default_array) == pytest.approx((1.0, 0.7, 0.4))
    assert (offset.hard_min, offset.hard_max) == (0.0, 2.0)
    # checkbox[true]: INT 0..1, 1 on; color[...]: a 0..1 COLOR vector.
    mirror = rna["frag_test_ifs_mirror"]
    assert (mirror.type, mirror.hard_min, mirror.hard_max, mirror.default) == ('INT', 0, 1, 1)
    colour = rna["frag_test_ifs_base_color"]
    assert colour.subtype == 'COLOR' and tuple(colour.default_array) == pytest.approx((0.9, 0.5, 0.2))
    assert (colour.hard_min, colour.hard_max) == (0.0, 1.0)
    for name in ("frag_test_ifs_scale", "frag_test_ifs_base_color"):
        assert 0 < len(rna[name].description) <= 180
    # Keyframable as every formula parameter.
    s.frag_test_ifs_scale = 2.0
    s.keyframe_insert("frag_test_ifs_scale", frame=1)
    s.frag_test_ifs_scale = 2.8
    s.keyframe_insert("frag_test_ifs_scale", frame=11)
    scene.frame_set(6)
    assert s.frag_test_ifs_scale == pytest.approx(2.4, abs=0.01)
    # No CPU DE: the camera-inside test stays quiet, the Fly says why it cannot.
    assert ft.fractals.cpu_de(s) is None and ft.fractals.cpu_de_inside(s) is None
    assert "no CPU distance estimate" in ft.fractals.no_cpu_de_reason(s)
    # Importing it again needs Replace; then the same formula, values kept.
    with pytest.raises(RuntimeError, match="imported already.*tick Replace"):
        bpy.ops.fractal_tracer.import_frag(filepath=_frag(tmp_path, FRAG))
    assert bpy.ops.fractal_tracer.import_frag(filepath=_frag(tmp_path, FRAG), replace=True) == {'FINISHED'}
    # (The settings were registered again: a reference held from before is stale.)
    s = scene.fractal_tracer
    assert s.frag_test_ifs_scale == pytest.approx(2.4, abs=0.01)
    assert _files(user_folder) == ["frag_test_ifs.glsl", "frag_test_ifs.py"]
    # Clear Camera Path needs the CPU DE it has not, and says so.
    bpy.ops.fractal_tracer.gallery_view(view="frag_test_ifs/default")
    scene.camera.keyframe_insert("location", frame=1)
    with pytest.raises(RuntimeError, match="Test Ifs .Fragmentarium. has no CPU distance estimate.*to keep clear of"):
        bpy.ops.fractal_tracer.clear_camera_path()


def test_the_spec_holds_only_names_and_numbers(tmp_path, ft):
    fi = ft.fractals.frag_import
    imported = fi.translate(textwrap.dedent(FRAG), "test_ifs.frag")
    # Nothing of the .frag's text but checked names and numbers reaches the spec.
    for text in ("rotationMatrix3", "orbitTrap", "#include", "Twisted", "written for", "Scale of each fold"):
        assert text not in imported.spec
    assert "frag_test_ifs_fr_rotationMatrix3" in imported.glsl and "Scale of each fold" not in imported.glsl
    assert any("DE-Raytracer.frag dropped" in n for n in imported.notes)
    assert any("'Twisted'" in n for n in imported.notes)


BAD = {
    "no DE": ("uniform float Scale; slider[0,1,2]\nfloat de(vec3 p) { return length(p) - Scale; }\n",
              r"no `float DE\(vec3 p\)"),
    "unknown include": ('#include "Sunsky.frag"\nfloat DE(vec3 p) { return length(p) - 1.0; }\n',
                        r"line 1: #include 'Sunsky.frag' is not a raytracer"),
    "quote in a name": ('uniform float Sc"ale; slider[0,1,2]\nfloat DE(vec3 p) { return length(p) - 1.0; }\n',
                        r"line 1: uniform name 'Sc\"ale' is not an identifier"),
    "newline in a name": ("uniform float Sc\nale; slider[0,1,2]\nfloat DE(vec3 p) { return length(p) - 1.0; }\n",
                          r"line 1: a uniform must be .* on one line"),
    "expression bound": ("uniform float Scale; slider[0,1,2*3]\nfloat DE(vec3 p) { return length(p) - Scale; }\n",
                         r"line 1: uniform Scale slider max '2\*3' is not a number"),
    "huge line": ("float DE(vec3 p) { return length(p) - 1.0; }\n//" + "x" * 5000 + "\n",
                  r"line 2 is 5002 characters long"),
    "providesColor": ("#define providesColor\nvec3 baseColor(vec3 p, vec3 n) { return n; }\n"
                      "float DE(vec3 p) { return length(p) - 1.0; }\n",
                      r"#define providesColor needs the functions Fragmentarium's renderer calls"),
    "providesInit without init()": ("#define providesInit\nfloat DE(vec3 p) { return length(p) - 1.0; }\n",
                                    r"line 1: #define providesInit, but no void init\(\)"),
    "time": ("uniform float time;\nfloat DE(vec3 p) { return length(p) - time; }\n",
             r"line 1: uniform time is Fragmentarium's clock"),
    "backbuffer": ("uniform sampler2D backbuffer;\nfloat DE(vec3 p) { return length(p) - 1.0; }\n",
                   r"uniform backbuffer: type 'sampler2D' cannot be a parameter"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_file_it_cannot_translate_is_refused_by_name_and_nothing_written(case, user_folder, tmp_path, ft):
    text, message = BAD[case]
    path = _frag(tmp_path, text, "bad.frag")
    with pytest.raises(RuntimeError, match=r"bad\.frag(?s:.*)" + message):
        bpy.ops.fractal_tracer.import_frag(filepath=path)
    assert _files(user_folder) == []
    assert 'FRAG_BAD' not in ft.fractals.registry()


def test_every_problem_is_named_in_one_message(tmp_path, ft):
    text = ('#include "Sunsky.frag"\n#buffer RGBA32F\nuniform float A; slider[0,x,1]\n'
            'uniform float B;\nvoid main() { gl_FragColor = vec4(1.0); }\n')
    with pytest.raises(ft.fractals.frag_import.FragError) as err:
        ft.fractals.frag_import.translate(text, "many.frag")
    message = str(err.value)
    for part in ("line 1: #include", "line 2: #buffer", "line 3: uniform A slider default 'x'",
                 "line 4: uniform B has no slider", "no `float DE", "gl_FragColor", "defines main()"):
        assert part in message


def test_a_huge_file_is_refused_before_it_is_read(tmp_path, ft):
    path = tmp_path / "huge.frag"
    path.write_bytes(b"float DE(vec3 p) { return 1.0; }\n" + b" " * (ft.fractals.frag_import.MAX_BYTES + 1))
    with pytest.raises(ft.fractals.frag_import.FragError, match=r"huge\.frag is \d+ bytes"):
        ft.fractals.frag_import.read_text(str(path))


GLSL_ERROR = '''
#include "DE-Raytracer.frag"
uniform float Radius; slider[0.1,1,2]

float DE(vec3 p) {
  float r = length(p) - Radius
  return r;
}
'''


def test_a_glsl_error_is_found_by_the_gpu_before_anything_is_written(user_folder, scene, tmp_path, ft):
    from bl_ext.user_default.fractal_tracer.ui import frag_import as op
    path = _frag(tmp_path, GLSL_ERROR, "broken.frag")
    bpy.ops.fractal_tracer.gallery_view(view="menger/overview")  # a camera: the probe renders

    def run(_depsgraph):
        try:
            op.import_frag(path, op.compile_check)
        except ft.fractals.frag_import.FragError as ex:
            return str(ex)
        return None

    message = in_gpu_context(scene, run)
    # The compiler's error at the .frag's own line (7: the return after the missing ';').
    assert message is not None and "broken.frag cannot be imported" in message and "does not compile" in message
    if not in_gpu_context(scene, lambda _d: on_llvmpipe()):
        # The H200's run (driver 580) showed no compiler log in the captured
        # output: the refusal names where Blender put the messages.
        assert "syntax error" in message or "Blender's console" in message, message
        return
    assert "syntax error" in message, message
    # Blender 5.0's log gives the line (4.x's gives the message alone): the .frag's own.
    if bpy.app.version[:2] == (5, 0):
        assert "broken.frag line 7: " in message, message
    assert "broken.frag line" not in message or "broken.frag line 7: " in message, message
    assert _files(user_folder) == []
    assert 'FRAG_BROKEN' not in ft.fractals.registry()
    # The same file fixed compiles and is written.
    fixed = _frag(tmp_path, GLSL_ERROR.replace("Radius\n", "Radius;\n"), "broken.frag")
    assert in_gpu_context(scene, lambda _dg: op.import_frag(fixed, op.compile_check).id) == 'FRAG_BROKEN'
    assert _files(user_folder) == ["frag_broken.glsl", "frag_broken.py"]


def test_file_import_menu_has_the_entry(ft):
    from bl_ext.user_default.fractal_tracer.ui import frag_import as op
    assert op.menu_import in bpy.types.TOPBAR_MT_file_import._dyn_ui_initialize()


HELPERS_FRAG = '''
#include "Fast-Raytracer.frag"
#include "MathUtils.frag"
#include "Complex.frag"
uniform vec2 C; slider[(-1,-1),(0.3,0.2),(1,1)]
uniform vec4 Tint; color[0.2,0.4,0.6,1.0]

float DE(vec3 p) {
  vec4 q = translate(vec3(0.1)) * scale4(1.0) * rotationMatrix(vec3(1.0, 0.0, 0.0), 10.0) * vec4(p, 1.0);
  p = rotationMatrixXYZ(vec3(5.0, 10.0, 15.0)) * q.xyz;
  vec2 z = cMul(p.xy, C) + cInverse(vec2(1.0, 1.0)) + cPower(p.xy + 2.0, 2.0) + cLog(p.xy + 2.0)
           + cSin(C) + cCos(C);
  return length(p) - 1.0 + 1e-3 * length(z);
}
'''


def test_the_helper_libraries_compile_on_the_gpu(user_folder, scene, tmp_path, ft):
    """MathUtils.frag and Complex.frag as written for the engine, every
    function of both, compile with the formula (CRLF line ends read too)."""
    from bl_ext.user_default.fractal_tracer.ui import frag_import as op
    path = tmp_path / "helpers.frag"
    path.write_bytes(textwrap.dedent(HELPERS_FRAG).replace("\n", "\r\n").encode("utf-8"))
    bpy.ops.fractal_tracer.gallery_view(view="menger/overview")
    imported = in_gpu_context(scene, lambda _dg: op.import_frag(str(path), op.compile_check))
    assert imported.id == 'FRAG_HELPERS'
    f = ft.fractals.registry()['FRAG_HELPERS']
    assert [(p.name, p.size, p.subtype) for p in f.params] == [("c", 2, 'NONE'), ("tint", 4, 'COLOR')]
    # A vec4 color named otherwise is no albedo: the default grey.
    assert "return vec3(0.8, 0.8, 0.8);" in imported.glsl


def _spec_is_only_names_and_numbers(spec):
    """The spec's syntax tree: assignments of literals and dict(...) calls,
    every string one of the checked names or the fixed text."""
    import ast
    tree = ast.parse(spec)
    allowed = (ast.Module, ast.Expr, ast.Assign, ast.Name, ast.Store, ast.Load, ast.Tuple, ast.Call, ast.keyword,
               ast.Constant, ast.UnaryOp, ast.USub)
    for node in ast.walk(tree):
        assert isinstance(node, allowed), ast.dump(node)
        if isinstance(node, ast.Call):
            assert isinstance(node.func, ast.Name) and node.func.id == "dict"
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and node is not tree.body[0].value:
            assert re.match(r"^[A-Za-z0-9 _().',]*$", node.value), node.value
        if isinstance(node, ast.Constant):
            assert isinstance(node.value, (str, int, float, bool))


@settings(max_examples=150, deadline=None)
@given(name=st.one_of(st.sampled_from(("Scale", "a_b", "Z9", "BaseColor")),
                      st.text(alphabet=st.sampled_from("aZ_9\"'\\\n;[](),.+* #{}"), min_size=1, max_size=12)),
       bounds=st.one_of(st.sampled_from(("0,1,2", "-1.5,0,1e3", "(0,0,0),(1,1,1),(2,2,2)", "true", "0.1,0.2,0.3")),
                        st.text(alphabet=st.sampled_from("0123456789.,-+e()*/ xPI[]\"'\n"), max_size=24)),
       kind=st.sampled_from(("float", "int", "vec3", "bool")), tag=st.sampled_from(("slider", "checkbox", "color")))
def test_whatever_the_uniform_line_the_spec_is_names_and_numbers(name, bounds, kind, tag):
    import importlib
    fi = importlib.import_module(MODULE + ".fractals.frag_import")
    text = "uniform %s %s; %s[%s]\nfloat DE(vec3 p) { return length(p) - 1.0; }\n" % (kind, name, tag, bounds)
    try:
        imported = fi.translate(text, "fuzz.frag")
    except fi.FragError as ex:
        assert str(ex).startswith("fuzz.frag cannot be imported (nothing was written):")
        return
    _spec_is_only_names_and_numbers(imported.spec)


def test_a_formula_registered_from_another_folder_is_never_shadowed(tmp_path, ft):
    fi = ft.fractals.frag_import
    path = _frag(tmp_path, FRAG)
    first, second = tmp_path / "farm", tmp_path / "user"
    fi.import_file(path, str(first))
    reg = ft.fractals.scan([str(first)])
    with pytest.raises(fi.FragError, match=r"formula FRAG_TEST_IFS is registered already by .*farm.*rename the \.frag"):
        fi.import_file(path, str(second), reg, replace=True)
    assert not os.path.exists(second)  # not even the folder


def test_compile_logs_of_each_blender_name_the_error(ft):
    """Blender 5.0 reports a compiler error with its line (placed at the
    .frag's line where the quoted source is the formula's); 4.3 without one
    (its message alone). Both logs as those Blenders wrote them for a
    syntax error and a misspelt function."""
    fi = ft.fractals.frag_import
    imported = fi.translate(textwrap.dedent(GLSL_ERROR.replace("Radius\n", "Radius;\n")), "broken.frag")
    line = imported.glsl.split("\n").index("  return r;") + 1
    log50 = ("00:00.674  gpu.shader       | ERROR pyGPU_Shader ComputeShader: \n"
             "                            |       | \n"
             "                            |   468 |   return r;\n"
             "                            |       |   ^\n"
             "                            |       | :%d:3: Error: syntax error, unexpected RETURN\n" % line)
    assert fi.compile_errors(log50, imported, imported.glsl) == ["broken.frag line 7: syntax error, unexpected RETURN"]
    log43 = ("ERROR (gpu.shader): pyGPU_Shader ComputeShader: \n      | \n   34 | #define float4x2 mat4x2\n"
             "      |      ^\n      | Error: no function with name 'lenth'\n"
             "      | Error: no function with name 'lenth'\n")
    assert fi.compile_errors(log43, imported, imported.glsl) == ["no function with name 'lenth'"]
