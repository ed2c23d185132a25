// SPDX-License-Identifier: GPL-3.0-or-later
// Flamenco job type: a Fractal Tracer animation render in chunks of frames,
// the same job as farm/fractal_tracer_render.yaml (Open Job Description):
// a check task (the scene renders on a worker as its artist set it up: no
// missing or stale baked SDF), one render task per chunk, then a collect
// task (every frame exists; the chunks' performance logs merged).
// Install: copy this file into the Manager's `scripts/` folder and restart
// it (docs/farm.md). The chunking is fractalTracerChunks below, tested under
// Node (tests/test_farm.py); Flamenco's own globals (author, path, print)
// are only touched in compileJob.

const JOB_TYPE = {
  label: "Fractal Tracer Render",
  description: "Render a Fractal Tracer animation in chunks of frames",
  settings: [
    { key: "frames", type: "string", required: true,
      eval: "f'{C.scene.frame_start}-{C.scene.frame_end}'",
      description: "Frames to render: '47', '1-30', '3, 5-10, 47-327'" },
    { key: "chunk_size", type: "int32", default: 2, description: "Frames per render task" },
    { key: "render_output_path", type: "string", subtype: "file_path", required: true,
      eval: "C.scene.render.filepath",
      description: "Output path, #### for the frame number" },
    { key: "blendfile", type: "string", required: true, visible: "web",
      description: "The .blend to render" },
  ],
};

// Inside Blender on a worker: find the extension, then its farm step
// (engine/farm.py: the check before any frame, the collect after the last).
const FARM = "import importlib, sys; name = next((n for n in sys.modules if n.endswith('.fractal_tracer')), None); " +
  "assert name, 'the Fractal Tracer extension is not installed on this worker'; " +
  "importlib.import_module(name + '.engine.farm').";

// "3, 5-10" and a chunk size -> [[start, end], ...]: runs of consecutive
// frames, at most chunkSize long, in order, duplicates dropped.
function fractalTracerChunks(frames, chunkSize) {
  const size = Math.floor(Number(chunkSize));
  if (!(size >= 1)) {
    throw "chunk_size must be 1 or more, got " + chunkSize;
  }
  const all = [];
  for (const part of String(frames).split(",")) {
    const p = part.trim();
    if (!p) continue;
    const m = p.match(/^(-?\d+)(?:\s*-\s*(-?\d+))?$/);
    if (!m) {
      throw "frames: cannot read '" + p + "' (use '1-30' or '3, 5-10')";
    }
    const a = Number(m[1]);
    const b = m[2] === undefined ? a : Number(m[2]);
    if (b < a) {
      throw "frames: '" + p + "' ends before it starts";
    }
    for (let f = a; f <= b; f++) all.push(f);
  }
  const sorted = Array.from(new Set(all)).sort((x, y) => x - y);
  const chunks = [];
  for (const f of sorted) {
    const last = chunks[chunks.length - 1];
    if (last && f === last[1] + 1 && f - last[0] < size) {
      last[1] = f;
    } else {
      chunks.push([f, f]);
    }
  }
  return chunks;
}

function compileJob(job) {
  const settings = job.settings;
  const output = settings.render_output_path;
  const chunks = fractalTracerChunks(settings.frames, settings.chunk_size);
  if (!chunks.length) {
    throw "frames: no frame to render";
  }

  const check = author.Task("check-scene", "blender");
  check.addCommand(author.Command("blender-render", {
    exe: "{blender}", exeArgs: "{blenderArgs}", argsBefore: [], blendfile: settings.blendfile,
    args: ["--python-exit-code", "1", "--python-expr", FARM + "check()"],
  }));
  job.addTask(check);

  const renders = [];
  for (const [start, end] of chunks) {
    const task = author.Task(`render-${start}-${end}`, "blender");
    task.addCommand(author.Command("blender-render", {
      exe: "{blender}", exeArgs: "{blenderArgs}", argsBefore: [], blendfile: settings.blendfile,
      args: ["-o", output, "-s", String(start), "-e", String(end), "-a"],
    }));
    task.addDependency(check);
    job.addTask(task);
    renders.push(task);
  }

  // No .blend: Blender only runs the extension's collect step.
  const collect = author.Task("collect", "blender");
  collect.addCommand(author.Command("exec", {
    exe: "{blender}",
    args: ["-b", "--python-exit-code", "1", "--python-expr",
           FARM + "collect(*sys.argv[sys.argv.index('--') + 1:])",
           "--", output, String(settings.frames), path.join(path.dirname(output), "fractal_tracer_perf.csv")],
  }));
  for (const r of renders) collect.addDependency(r);
  job.addTask(collect);
}

// Under Node (the tests), the chunking and the compiler are exported; in
// Flamenco's JavaScript engine `module` does not exist.
if (typeof module !== "undefined") {
  module.exports = { JOB_TYPE, fractalTracerChunks, compileJob };
}
