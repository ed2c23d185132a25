"""File > Import > Fragmentarium (.frag): a .frag's DE as a formula pair in
the user's formula folder (fractals/frag_import.py translates), compiled on
the GPU before it is written where Blender has a GPU context (not in
background mode: there the parse check alone, and a compile error shows at
the first render), then registered at once: the properties are rebuilt
from the registry as the add-on's register() builds them (a scene's values
and keyframes are kept: Blender keeps them by name)."""

import os
import tempfile

import bpy
from bpy.props import BoolProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from .. import fractals, shaders
from ..engine import properties
from ..pipeline import gpu_resources
from ..fractals import frag_import

# The compile check's entry: every function of the contract the tracer calls.
_CHECK_MAIN = """
void main()
{
  vec3 p = vec3(gl_GlobalInvocationID);
  FtTraps t = ft_traps(vec3(0.0), vec3(0.0, 0.0, 1.0));
  fractal_orbit(p, t);
  float inside = fractal_bounded(p) ? 1.0 : 0.0;
  imageStore(out_check, ivec2(0), vec4(fractal_albedo(p), fractal_de(p) + inside + t.to_point));
}
"""


class _CapturedOutput:
    """The process's stdout and stderr (file descriptors 1 and 2) into a
    file while open: Blender writes a shader's compiler log there, not to
    Python."""

    def __enter__(self):
        import sys
        sys.stdout.flush()
        sys.stderr.flush()
        self._file = tempfile.TemporaryFile(mode="w+b")
        self._saved = [os.dup(1), os.dup(2)]
        os.dup2(self._file.fileno(), 1)
        os.dup2(self._file.fileno(), 2)
        return self

    def __exit__(self, *_exc):
        import sys
        sys.stdout.flush()
        sys.stderr.flush()
        for fd, saved in zip((1, 2), self._saved):
            os.dup2(saved, fd)
            os.close(saved)
        self._file.seek(0)
        self.text = self._file.read().decode("utf-8", "replace")
        self._file.close()
        return False


def compile_check(formula, imported):
    """The check of frag_import.write_pair: the staged formula's GLSL with
    the parameter macros and the contract, compiled as a compute shader (it
    needs a GPU context); a failure raises FragError with the compiler's
    errors at their .frag lines."""
    import gpu
    a = shaders.Assembled()
    shaders.add_formula(a, formula)
    a.add("frag_import_check", _CHECK_MAIN, "<import check>")
    info = gpu.types.GPUShaderCreateInfo()
    info.typedef_source(shaders.params_struct())
    info.uniform_buf(0, 'FractalParams', 'P')
    info.image(0, 'RGBA32F', 'FLOAT_2D', 'out_check', qualifiers={'WRITE'})
    info.local_group_size(1, 1)
    info.compute_source(a.source)
    failed = None
    with _CapturedOutput() as log:
        try:
            gpu.shader.create_from_info(info)
        except Exception as ex:  # Blender raises a bare Exception; the log went to stdout/stderr
            failed = ex
    if failed is not None:
        errors = frag_import.compile_errors(log.text, imported, formula.glsl)
        # Where the log gave no error line (the NVIDIA driver's run showed
        # none in the captured output), say where Blender put the messages.
        detail = "\n  ".join(errors[:8]) or "%s (the compiler's messages are in Blender's console)" % (
            str(failed).strip() or "Shader Compile Error")
        raise frag_import.FragError("%s cannot be imported (nothing was written): its GLSL does not compile:\n  %s"
                                    % (imported.source, detail))


def gpu_available():
    """Whether shaders can be compiled here (not in background mode)."""
    return not bpy.app.background


def import_frag(path, check=None, replace=False):
    """Translate, write into the user's formula folder and register; returns
    the Imported. Raises FragError (frag_import's, the check's or the
    registry's refusal) with nothing left written."""
    folder = properties.user_formula_folder()
    if not folder:
        raise frag_import.FragError("no user folder for formulas: install Fractal Tracer as an extension")
    name = os.path.basename(path)
    try:
        # The formulas as they are on disk now (what register() will find
        # besides the new pair): the IDs and prefixes it must not repeat.
        reg = fractals.scan(extra=[folder])
    except Exception as ex:
        raise frag_import.FragError("%s cannot be imported (nothing was written): a formula already in the "
                                    "folders does not load: %s" % (name, ex)) from None
    imported, py = frag_import.import_file(path, folder, reg, check, replace)
    try:
        fractals.scan(extra=[folder])  # checked before the properties are touched
    except Exception as ex:
        for p in (py, os.path.splitext(py)[0] + ".glsl"):
            os.remove(p)
        raise frag_import.FragError("%s cannot be imported (its pair was removed): %s" % (name, ex)) from None
    reregister()
    # A replaced formula's variants were compiled from its old GLSL.
    gpu_resources.forget(imported.id)
    return imported


def reregister():
    """The scene settings rebuilt from a fresh registry scan (a new
    formula's properties), as the add-on's register() builds them."""
    properties.unregister()
    properties.register()


class FRACTAL_TRACER_OT_import_frag(bpy.types.Operator, ImportHelper):
    """Import a Fragmentarium .frag that defines float DE(vec3 p) as a formula: its sliders become its settings"""
    bl_idname = "fractal_tracer.import_frag"
    bl_label = "Import Fragmentarium .frag"
    # REGISTER: the redo panel; UNDO: selecting the new formula is undone with it.
    bl_options = {'REGISTER', 'UNDO'}

    filename_ext = ".frag"
    filter_glob: StringProperty(default="*.frag", options={'HIDDEN'}, maxlen=255,
                                description="Files shown: Fragmentarium .frag files")
    replace: BoolProperty(
        name="Replace", default=False,
        description="Import a .frag imported before again (same file name): its formula is replaced")

    def execute(self, context):
        check = compile_check if gpu_available() else None
        try:
            imported = import_frag(self.filepath, check, self.replace)
        except frag_import.FragError as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        except Exception as ex:  # a fault of the importer itself: said, never raised into Blender's UI
            self.report({'ERROR'}, "Importing %s failed: %s: %s" % (os.path.basename(self.filepath),
                                                                    type(ex).__name__, ex))
            return {'CANCELLED'}
        context.scene.fractal_tracer.fractal = imported.id
        notes = list(imported.notes)
        if check is None:
            notes.append("not compile-checked (no GPU in background mode): a GLSL error shows at the first render")
        self.report({'INFO'}, "Imported %s as %s, now the scene's formula (%s.py in %s)%s" % (
            imported.source, imported.label, imported.prefix, properties.user_formula_folder(),
            "".join("; " + n for n in notes)))
        return {'FINISHED'}


def menu_import(self, _context):
    self.layout.operator(FRACTAL_TRACER_OT_import_frag.bl_idname, text="Fragmentarium (.frag)")


classes = (FRACTAL_TRACER_OT_import_frag,)


def register():
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
