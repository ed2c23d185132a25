specificationVersion: 'jobtemplate-2023-09'
# Fractal Tracer animation render as an Open Job Description job: what AWS
# Deadline Cloud runs, and what `openjd run` runs on one machine. Three
# steps: Check (the scene renders on a worker as its artist set it up: no
# missing or stale baked SDF), Render (one task per chunk of frames,
# `blender -b FILE -o PATTERN -s START -e END -a`, the extension installed
# on the worker) and Collect (every frame exists; the chunks' performance
# logs merged into one CSV). Check and Collect run engine/farm.py inside
# Blender. docs/farm.md says how to submit it.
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
- name: MergedLog
  type: PATH
  dataFlow: OUT
  default: 'fractal_tracer_perf.csv'
  description: "The chunks' performance logs merged into one CSV, one row per frame."
steps:
- name: Check
  # Inside Blender on the worker, before any frame: a scene that would
  # render otherwise than its artist set it up (a missing or stale baked
  # SDF) fails the job with the reason (engine/farm.py check).
  script:
    actions:
      onRun:
        command: '{{Param.Blender}}'
        args: ['-b', '{{Param.BlendFile}}', '--python-exit-code', '1', '--python-expr', 
               "import importlib, sys; name = next((n for n in sys.modules if n.endswith('.fractal_tracer')), None); assert name, 'the Fractal Tracer extension is not installed on this worker'; importlib.import_module(name + '.engine.farm').check()"]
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
  # Every frame exists; the chunks' performance logs merged into one CSV,
  # one row per frame (engine/farm.py collect, in Blender: no other Python
  # is needed on the worker).
  dependencies:
  - dependsOn: Render
  script:
    actions:
      onRun:
        command: '{{Param.Blender}}'
        args: ['-b', '--python-exit-code', '1', '--python-expr',
               "import importlib, sys; name = next((n for n in sys.modules if n.endswith('.fractal_tracer')), None); assert name, 'the Fractal Tracer extension is not installed on this worker'; importlib.import_module(name + '.engine.farm').collect(*sys.argv[sys.argv.index('--') + 1:])",
               '--', '{{Param.OutputPattern}}', '{{Param.FrameStart}}-{{Param.FrameEnd}}', '{{Param.MergedLog}}']
