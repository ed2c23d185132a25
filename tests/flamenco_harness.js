// Runs a Flamenco job type's compileJob under Node with stand-ins for the
// Manager's globals (author, path, print), and prints the tasks it authored
// as JSON: tests/test_farm.py then runs their commands as a worker would.
//   node flamenco_harness.js JOB_TYPE.js '{"frames": "1-8", ...}'
const nodePath = require("path");
const jobType = require(nodePath.resolve(process.argv[2]));
global.author = {
  Task: (name, type) => ({
    name, type, commands: [], deps: [],
    addCommand(c) { this.commands.push(c); },
    addDependency(t) { this.deps.push(t.name); },
  }),
  Command: (type, params) => ({ type, params }),
};
global.path = nodePath.posix; // Flamenco's path module is POSIX-style
global.print = (...a) => console.error(...a);
const job = { settings: JSON.parse(process.argv[3]), tasks: [], addTask(t) { this.tasks.push(t); } };
try {
  jobType.compileJob(job);
} catch (e) {
  console.error(String(e));
  process.exit(3);
}
console.log(JSON.stringify(job.tasks.map(t => ({ name: t.name, type: t.type, deps: t.deps, commands: t.commands }))));
