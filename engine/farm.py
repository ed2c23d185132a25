"""What the farm jobs (farm/: the Open Job Description template and the
Flamenco job type) run on a worker, inside Blender: the check before any
frame and the collect step after the last. One place for both jobs; each
calls these through --python-expr (docs/farm.md)."""

import csv
import glob
import os
import re

from ..sync import bakes


def problems(scenes):
    """What would make a render on a machine that only renders (a farm
    worker) differ from the one its artist set up: a scene set to trace a
    baked SDF whose file is missing, unreadable or stale. A render there
    would fall back to the DE with a warning, never bake; a farm job checks
    this first and fails with these messages instead."""
    from ..sdf import grid
    bakes.sync_bakes(scenes)
    found = []
    for scene in scenes:
        s = scene.fractal_tracer
        if scene.render.engine != 'FRACTAL_TRACER' or s.acceleration != 'SDF':
            continue
        path = bakes.path_of(s)
        entry = grid.stored(path)
        if entry is None or entry.error is not None:
            why = "cannot be read (%s)" % (entry.error if entry is not None else "not found")
        else:
            why = grid.stale_reason(entry.meta, s)
            why = None if why is None else "is stale (%s)" % why
        if why:
            found.append("scene %r traces the baked SDF %s, which %s: bake it again (Baked SDF > Bake SDF) "
                         "and submit the .vdb with the job" % (scene.name, path, why))
    return found


def check():
    """The jobs' first step: print each problem of the open .blend and fail
    (RuntimeError; Blender's --python-exit-code makes it the exit code)."""
    import bpy
    found = problems(bpy.data.scenes)
    for p in found:
        print("Fractal Tracer farm check: " + p)
    if found:
        raise RuntimeError("%d problem(s) before rendering (above)" % len(found))
    print("Fractal Tracer farm check: ok")


def frame_list(frames):
    """'1-8' or '3, 5-10' -> the sorted frames, duplicates dropped."""
    out = set()
    for part in str(frames).split(","):
        part = part.strip()
        if not part:
            continue
        m = re.fullmatch(r"(-?\d+)(?:\s*-\s*(-?\d+))?", part)
        if not m:
            raise ValueError("frames: cannot read %r (use '1-30' or '3, 5-10')" % part)
        a, b = int(m.group(1)), int(m.group(2) or m.group(1))
        out.update(range(a, b + 1))
    return sorted(out)


def frame_file(pattern, frame):
    """The file Blender wrote for `frame` of an output pattern (#### for the
    number, or appended; an extension Blender added), or None."""
    h = re.search(r"#+", pattern)
    base = (pattern[:h.start()] + "%0*d" % (len(h.group()), frame) + pattern[h.end():]) if h \
        else pattern + "%04d" % frame
    if os.path.exists(base):
        return base
    return next(iter(glob.glob(glob.escape(base) + ".*")), None)


def collect(pattern, frames, merged):
    """The jobs' last step: every frame exists, and the chunks' performance
    logs (fractal_tracer_perf_SSSS-EEEE.csv beside the frames, engine/
    perf_log.py) become one CSV at `merged`, one row per frame."""
    wanted = frame_list(frames)
    missing = [f for f in wanted if frame_file(pattern, f) is None]
    if missing:
        raise RuntimeError("Fractal Tracer collect: frames missing: %s" % missing)
    rows, header = {}, None
    for log in sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(pattern)),
                                             "fractal_tracer_perf_*.csv"))):
        with open(log, newline="") as fh:
            reader = csv.DictReader(fh)
            header = header or reader.fieldnames
            rows.update((int(r["frame"]), r) for r in reader)
    if header is None:
        print("Fractal Tracer collect: %d frames; no performance logs (Log Performance off)" % len(wanted))
        return
    absent = [f for f in wanted if f not in rows]
    if absent:
        raise RuntimeError("Fractal Tracer collect: no performance log row for frames %s" % absent)
    with open(merged, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=header)
        w.writeheader()
        w.writerows(rows[f] for f in wanted)
    print("Fractal Tracer collect: %d frames, log %s" % (len(wanted), merged))
