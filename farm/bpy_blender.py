"""Blender's command line for the parts a farm job uses, over Blender as a
Python module (bpy): where a worker (or CI) has bpy and no Blender binary.

    bpy_blender.py -b [FILE] [-o PATTERN] [-s START] [-e END] (-a | -f N) [--python-exit-code N]
                   [--python SCRIPT | --python-expr CODE] [-- SCRIPT ARGS]

Arguments act in order, as Blender's do. The extension is installed into a
private user folder from a fresh zip first (tools/session.py), as a worker
has it installed. A render that fails, or a script that raises or exits
non-zero, exits non-zero with the message."""

import os
import runpy
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
from tools import session  # noqa: E402


def main(argv):
    if "-b" not in argv:
        print("bpy_blender: -b comes first (background mode is the only mode)", file=sys.stderr)
        return 2
    user = os.environ.get("FRACTAL_TRACER_USER_DIR", os.path.join(ROOT, "out", "farm-user"))
    bpy, _module = session.start(user, session.build_zip(os.path.join(user, "dist")))
    args = list(argv)
    exit_code = 0
    while args:
        flag = args.pop(0)
        if flag == "--":
            break  # the rest is the scripts' (sys.argv), as Blender leaves it
        if flag == "-b":
            if args and not args[0].startswith("-"):
                bpy.ops.wm.open_mainfile(filepath=os.path.abspath(args.pop(0)))
        elif flag == "-o":
            bpy.context.scene.render.filepath = args.pop(0)
        elif flag == "-s":
            bpy.context.scene.frame_start = int(args.pop(0))
        elif flag == "-e":
            bpy.context.scene.frame_end = int(args.pop(0))
        elif flag == "-a":
            bpy.ops.render.render(animation=True)
        elif flag == "-f":
            bpy.context.scene.frame_set(int(args.pop(0)))
            bpy.ops.render.render(write_still=True)
        elif flag == "--python-exit-code":
            exit_code = int(args.pop(0))
        elif flag in ("--python", "--python-expr"):
            source = args.pop(0)
            try:
                if flag == "--python":
                    runpy.run_path(source, run_name="__main__")
                else:
                    exec(compile(source, "<--python-expr>", "exec"), {"__name__": "__main__"})
            except Exception as ex:  # as Blender: the message, then the exit code asked for
                print("bpy_blender: %s: %s" % (type(ex).__name__, ex), file=sys.stderr)
                if exit_code:
                    return exit_code
        else:
            print("bpy_blender: unsupported argument %r" % flag, file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except RuntimeError as ex:  # a failed render: Blender's message
        print("bpy_blender: %s" % ex, file=sys.stderr)
        sys.exit(1)
