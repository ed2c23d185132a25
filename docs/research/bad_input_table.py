"""The bad-input table: what a user who sets something wrong gets.

    .venv/bin/python docs/research/bad_input_table.py docs/results/bad_input_table.md

Each case runs through real Blender (bpy, the extension installed from a
fresh zip) or the command line, and the table records the message (the
operator's or render's error, the render report's warnings, the command's
stderr), the image (none, or what the frame shows) and the files written
anywhere in a scratch folder or the working folder."""

import contextlib
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, ROOT)
from tools import session  # noqa: E402

WORK = tempfile.mkdtemp(prefix="ft-bad-input-")
os.chdir(WORK)
bpy, FT = session.start(os.path.join(WORK, "user"), session.build_zip(os.path.join(WORK, "dist")))
FT.pipeline.options.current = FT.pipeline.options.TraceOptions(keep_last_frame=True)


@contextlib.contextmanager
def captured():
    """Blender's C-level output (reports, warnings) into a string."""
    out = {"text": ""}
    with tempfile.TemporaryFile(mode="w+") as f:
        sys.stdout.flush()
        saved = os.dup(1), os.dup(2)
        os.dup2(f.fileno(), 1)
        os.dup2(f.fileno(), 2)
        try:
            yield out
        finally:
            sys.stdout.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            f.seek(0)
            out["text"] = f.read()


def files_now():
    return {os.path.join(r, n) for r, _d, ns in os.walk(WORK) for n in ns if "/user/" not in r and "/dist" not in r}


def fresh(view="mandelbulb/default", w=32, h=18):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'FRACTAL_TRACER'
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.render.resolution_percentage = 100
    scene.render.filepath = os.path.join(WORK, "frames", "f")
    bpy.ops.fractal_tracer.gallery_view(view=view)
    scene.view_layers[0].use_pass_z = True
    return scene, scene.fractal_tracer


def render_case(scene):
    """(message, image) of one F12 render."""
    try:
        with captured() as out:
            bpy.ops.render.render()
    except RuntimeError as ex:
        return str(ex).strip(), "none (refused)"
    msg = "; ".join(line.strip() for line in out["text"].splitlines() if "Fractal Tracer:" in line) or "(none)"
    _f, stats, passes = FT.engine.final.last_frame
    info = passes.get("info")
    if info is None:  # a tiled frame keeps its stats only
        return msg, "tiled: %.1f DE/px" % stats.mean_evaluations
    hits = float((info[..., 2] > 0).mean())
    depth = passes.get("geom")
    neg = "" if depth is None else ", no negative depth" if (depth[..., 3] >= 0).all() else ", NEGATIVE depths"
    return msg, "%.0f%% hits, %.1f DE/px%s" % (100 * hits, stats.mean_evaluations, neg)


def op_case(fn):
    try:
        with captured():
            result = fn()
    except RuntimeError as ex:
        return str(ex).strip().replace("\n", " "), "none"
    except (ValueError, KeyError, TypeError) as ex:
        return "%s: %s" % (type(ex).__name__, ex), "none"
    return "(no error: %s)" % (result,), "n/a"


CASES = []


def case(name):
    def add(fn):
        CASES.append((name, fn))
        return fn
    return add


def cli(*args):
    proc = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "render.py"), *args,
                           "--user-dir", os.path.join(WORK, "cli-user")], capture_output=True, text=True)
    lines = [l for l in proc.stderr.strip().splitlines() if "error" in l or "failed" in l]
    return "exit %d: %s" % (proc.returncode, " / ".join(lines) or proc.stderr.strip()[-200:]), \
        "none" if proc.returncode else "written"


@case("render.py --resolution 0 0")
def _():
    return cli("--resolution", "0", "0", "-o", os.path.join(WORK, "x.png"))


@case("render.py --frames 5 1")
def _():
    return cli("--frames", "5", "1", "-o", os.path.join(WORK, "x.png"))


@case("render.py -o below a file")
def _():
    open(os.path.join(WORK, "afile"), "w").close()
    return cli("-o", os.path.join(WORK, "afile", "x.png"))


@case("render.py -o unwritable folder")
def _():
    ro = os.path.join(WORK, "ro")
    os.makedirs(ro, exist_ok=True)
    os.chmod(ro, 0o500)
    return cli("-o", os.path.join(ro, "x.png")) if os.getuid() else ("(root can write anywhere: not tested)", "n/a")


@case("render.py --blend missing.blend")
def _():
    return cli("--blend", os.path.join(WORK, "missing.blend"))


@case("render.py --view no/such")
def _():
    return cli("--view", "no/such", "-o", os.path.join(WORK, "x.png"))


@case("render.py -o x.tif")
def _():
    return cli("-o", os.path.join(WORK, "x.tif"))


@case("render.py --blend without a camera")
def _():
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.context.scene.render.engine = 'FRACTAL_TRACER'
    path = os.path.join(WORK, "nocam.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return cli("--blend", path, "-o", os.path.join(WORK, "nocam.png"))


@case("camera inside the Mandelbulb")
def _():
    scene, s = fresh()
    scene.camera.location = (0.0, 0.0, 0.1)
    return render_case(scene)


@case("View Distance 0.5 (no ray reaches the bulb)")
def _():
    scene, s = fresh()
    s.view_distance = 0.5
    return render_case(scene)


@case("Max Steps 1")
def _():
    scene, s = fresh()
    s.max_steps = 1
    return render_case(scene)


@case("Hall of Pillars, Fold 3 and 64 iterations (maxima)")
def _():
    scene, s = fresh("hall_of_pillars/default")
    s.pillars_fold, s.pillars_iterations = 3.0, 64
    return render_case(scene)


@case("Fog Density NaN (set from a script)")
def _():
    scene, s = fresh()
    s.fog_density = float("nan")
    return render_case(scene)


@case("Juliabulb Julia Constant NaN")
def _():
    scene, s = fresh("juliabulb/overview")
    s.juliabulb_julia = (float("nan"), 0.0, 0.0)
    return render_case(scene)


@case("resolution wider than the GPU's largest image (traced in tiles)")
def _():
    scene, s = fresh()
    scene.render.resolution_x, scene.render.resolution_y = 16392, 4
    msg, image = render_case(scene)
    return msg, image + " (%d tiles)" % FT.engine.final.last_frame[1].tiles if FT.engine.final.last_frame else image


@case("the same with the temporal cache (needs the whole frame)")
def _():
    scene, s = fresh()
    scene.render.resolution_x, scene.render.resolution_y = 16392, 4
    s.acceleration = 'TEMPORAL_CACHE'
    return render_case(scene)


@case("Bake SDF, unsaved .blend, default //fractal_sdf.vdb")
def _():
    scene, s = fresh()
    return op_case(lambda: bpy.ops.fractal_tracer.bake_sdf(backend='CPU'))


@case("Bake SDF into a folder that is a file")
def _():
    scene, s = fresh()
    s.sdf_filepath = os.path.join(WORK, "afile", "b.vdb")
    return op_case(lambda: bpy.ops.fractal_tracer.bake_sdf(backend='CPU'))


@case("Bake SDF over an existing file without Overwrite")
def _():
    scene, s = fresh()
    s.sdf_filepath = os.path.join(WORK, "exists.vdb")
    open(s.sdf_filepath, "w").close()
    return op_case(lambda: bpy.ops.fractal_tracer.bake_sdf(backend='CPU'))


@case("Bake SDF of the 2D Mandelbrot")
def _():
    scene, s = fresh("mandelbrot_2d/default")
    s.sdf_filepath = os.path.join(WORK, "m.vdb")
    return op_case(lambda: bpy.ops.fractal_tracer.bake_sdf(backend='CPU'))


@case("Bake SDF, Fractal Bounds of the Hall of Pillars")
def _():
    scene, s = fresh("hall_of_pillars/default")
    s.sdf_filepath, s.sdf_region = os.path.join(WORK, "p.vdb"), 'BOUNDS'
    return op_case(lambda: bpy.ops.fractal_tracer.bake_sdf(backend='CPU'))


@case("Bake SDF, Object Bounds with no object")
def _():
    scene, s = fresh()
    s.sdf_filepath, s.sdf_region = os.path.join(WORK, "o.vdb"), 'OBJECT'
    return op_case(lambda: bpy.ops.fractal_tracer.bake_sdf(backend='CPU'))


@case("Load SDF of a missing file")
def _():
    scene, s = fresh()
    return op_case(lambda: bpy.ops.fractal_tracer.load_sdf(filepath=os.path.join(WORK, "none.vdb")))


@case("Load SDF of a file that is not OpenVDB")
def _():
    scene, s = fresh()
    bad = os.path.join(WORK, "bad.vdb")
    with open(bad, "w") as f:
        f.write("not a vdb")
    return op_case(lambda: bpy.ops.fractal_tracer.load_sdf(filepath=bad))


@case("Acceleration Baked SDF with no bake at the path")
def _():
    scene, s = fresh()
    s.sdf_filepath = os.path.join(WORK, "nobake.vdb")
    s.acceleration = 'SDF'
    return render_case(scene)


@case("Acceleration Baked SDF, bake stale (Power changed)")
def _():
    scene, s = fresh()
    s.sdf_filepath, s.sdf_levels = os.path.join(WORK, "stale.vdb"), 5
    bpy.ops.fractal_tracer.bake_sdf(backend='CPU')
    s.acceleration = 'SDF'
    s.mandelbulb_power = 7.0
    return render_case(scene)


@case("Clear Camera Path on the 2D Mandelbrot")
def _():
    scene, s = fresh("mandelbrot_2d/default")
    return op_case(lambda: bpy.ops.fractal_tracer.clear_camera_path())


@case("Gallery View with an unknown key (script)")
def _():
    fresh()
    return op_case(lambda: bpy.ops.fractal_tracer.gallery_view(view="no/such"))


@case("a formula spec whose ID repeats the Mandelbulb's")
def _():
    folder = os.path.join(WORK, "formulas")
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "twin.py"), "w") as f:
        f.write("ID = 'MANDELBULB'\nLABEL = 'Twin'\nPREFIX = 'twin'\ndef de(p, v):\n    return p[:, 0]\n")
    open(os.path.join(folder, "twin.glsl"), "w").close()
    return op_case(lambda: FT.fractals.scan([folder]))


@case("a formula spec without its GLSL file")
def _():
    folder = os.path.join(WORK, "formulas2")
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "lone.py"), "w") as f:
        f.write("ID = 'LONE'\nLABEL = 'Lone'\nPREFIX = 'lone'\ndef de(p, v):\n    return p[:, 0]\n")
    return op_case(lambda: FT.fractals.scan([folder]))


def main():
    out_path = os.path.abspath(os.path.join(ROOT, sys.argv[1])) if len(sys.argv) > 1 else None
    rows = ["| # | case | message | image | files written |", "|---|---|---|---|---|"]
    for i, (name, fn) in enumerate(CASES, 1):
        before = files_now()
        msg, image = fn()
        new = sorted(os.path.relpath(p, WORK) for p in files_now() - before)
        new = [n for n in new if not n.startswith(("cli-user", "frames/", "formulas", "afile", "ro", "exists.vdb",
                                                    "bad.vdb", "nocam.blend"))]
        rows.append("| %d | %s | %s | %s | %s |" % (i, name, msg.replace("|", "/").replace("\n", " ")[:300], image,
                                                   ", ".join(new) or "none"))
    text = "\n".join(rows) + "\n"
    if out_path:
        with open(out_path, "w") as f:
            f.write(text.replace(WORK, "<scratch>"))
    print(text)


if __name__ == "__main__":
    main()
