specificationVersion: 'jobtemplate-2023-09'
# Fractal Tracer animation render as an Open Job Description job: what AWS
# Deadline Cloud runs, and what `openjd run` runs on one machine. Three
# steps: Check (the scene renders on a worker as its artist set it up: no
# missing or stale baked SDF), Render (one task per chunk of frames,
# `blender -b FILE -o PATTERN -s START -e END -a`, the extension installed
# on the worker) and Collect (every frame exists; the chunks' performance
# logs merged into one CSV). docs/farm.md says how to submit it.
name: 'Fractal Tracer render'
description: 'Render a .blend drawn with the Fractal Tracer engine, in chunks of frames.'
parameterDefinitions:
- name: BlendFile
  type: PATH
  objectType: FILE
  dataFlow: IN
  description: 'The .blend to render.'
- name: OutputPattern
  type: PATH
  dataFlow: OUT
  description: "Output image path, #### for the frame number (Blender's -o)."
- name: FrameStart
  type: INT
  default: 1
- name: FrameEnd
  type: INT
  default: 8
- name: ChunkSize
  type: INT
  default: 2
  minValue: 1
  description: 'Frames per task.'
- name: Blender
  type: STRING
  default: 'blender'
  description: "The worker's Blender command (farm/bpy-blender where only the bpy module is installed)."
- name: Python
  type: STRING
  default: 'python3'
  description: 'A Python 3 for the Collect step (standard library only).'
- name: MergedLog
  type: PATH
  dataFlow: OUT
  default: 'fractal_tracer_perf.csv'
  description: "The chunks' performance logs merged into one CSV, one row per frame."
steps:
- name: Check
  script:
    embeddedFiles:
    - name: CheckScene
      type: TEXT
      filename: check_scene.py
      data: |
        # Runs inside Blender on the worker: fail the job, before any frame,
        # where a render would differ from the artist's (engine/core.py).
        import sys
        import bpy
        ext = next((m for n, m in sys.modules.items()
                    if n.endswith(".fractal_tracer") and hasattr(m, "engine")), None)
        if ext is None:
            raise RuntimeError("the Fractal Tracer extension is not installed on this worker")
        problems = ext.engine.core.farm_problems(bpy.data.scenes)
        for p in problems:
            print("Fractal Tracer farm check: " + p, file=sys.stderr)
        if problems:
            raise RuntimeError("%d problem(s) before rendering (above)" % len(problems))
        print("Fractal Tracer farm check: ok")
    actions:
      onRun:
        command: '{{Param.Blender}}'
        args: ['-b', '{{Param.BlendFile}}', '--python-exit-code', '1', '--python', '{{Task.File.CheckScene}}']
- name: Render
  dependencies:
  - dependsOn: Check
  parameterSpace:
    taskParameterDefinitions:
    - name: ChunkStart
      type: INT
      range: '{{Param.FrameStart}}-{{Param.FrameEnd}}:{{Param.ChunkSize}}'
  script:
    embeddedFiles:
    - name: Chunk
      type: TEXT
      runnable: true
      filename: render_chunk.sh
      data: |
        #!/usr/bin/env bash
        # One chunk: ChunkStart .. ChunkStart + ChunkSize - 1, not past FrameEnd.
        set -euo pipefail
        start={{Task.Param.ChunkStart}}
        end=$(( start + {{Param.ChunkSize}} - 1 ))
        if [ "$end" -gt {{Param.FrameEnd}} ]; then end={{Param.FrameEnd}}; fi
        exec {{Param.Blender}} -b '{{Param.BlendFile}}' -o '{{Param.OutputPattern}}' -s "$start" -e "$end" -a
    actions:
      onRun:
        command: '{{Task.File.Chunk}}'
- name: Collect
  dependencies:
  - dependsOn: Render
  script:
    embeddedFiles:
    - name: Collect
      type: TEXT
      filename: collect.py
      data: |
        # Every frame of the range exists, and the chunks' performance logs
        # (fractal_tracer_perf_SSSS-EEEE.csv beside the frames) become one
        # CSV with one row per frame. Standard library only.
        import csv, glob, os, re, sys
        pattern, first, last, merged = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
        hashes = re.search(r"#+", pattern)
        def frame_path(f):
            base = pattern[:hashes.start()] + "%0*d" % (len(hashes.group()), f) + pattern[hashes.end():] \
                if hashes else pattern + "%04d" % f
            return base if os.path.exists(base) else next(iter(glob.glob(glob.escape(base) + ".*")), None)
        missing = [f for f in range(first, last + 1) if not frame_path(f)]
        if missing:
            sys.exit("Fractal Tracer collect: frames missing: %s" % missing)
        rows, header = {}, None
        for log in sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(pattern)),
                                                 "fractal_tracer_perf_*.csv"))):
            with open(log, newline="") as fh:
                reader = csv.DictReader(fh)
                header = header or reader.fieldnames
                for row in reader:
                    if first <= int(row["frame"]) <= last:
                        rows[int(row["frame"])] = row
        if header is None:
            print("Fractal Tracer collect: %d frames; no performance logs (Log Performance off)" % (last - first + 1))
            sys.exit(0)
        absent = [f for f in range(first, last + 1) if f not in rows]
        if absent:
            sys.exit("Fractal Tracer collect: no performance log row for frames %s" % absent)
        with open(merged, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=header)
            w.writeheader()
            w.writerows(rows[f] for f in sorted(rows))
        print("Fractal Tracer collect: %d frames, log %s" % (last - first + 1, merged))
    actions:
      onRun:
        command: '{{Param.Python}}'
        args: ['{{Task.File.Collect}}', '{{Param.OutputPattern}}', '{{Param.FrameStart}}', '{{Param.FrameEnd}}',
               '{{Param.MergedLog}}']
