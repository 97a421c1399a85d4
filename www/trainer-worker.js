// Module Worker that trains a model off the main thread, for either task.
//
// in:  { type: 'train', config, demos, iterations }  (config: the CLI's camelCase training
//      config, e.g. { preset: 'web', seed: 1 }; demos: DemoSet.benchmark options, a benchmark of
//      layout().benchmarks by name with its builder's options ({ benchmark: 'i80-intent', seed },
//      { benchmark: 'minirts', train: 40 }; the synthetic I-80 benchmark by default), or
//      'uploaded'; the task is the set's; iterations: the total, the config's by default)
//      { type: 'stop' }: finish the current iteration, then report 'done' (the trainer is kept)
//      { type: 'resume', iterations }: continue the kept trainer up to `iterations` in total
//      { type: 'ngsim', text, location, name, recipe? }: build demonstrations from an NGSIM file's
//      text (recipe: more NgsimRecipe fields, such as the shares) and keep them; a later 'train'
//      with demos: 'uploaded' trains on them
//      { type: 'pick', indices }: keep only these demonstrations of the uploaded set
//      { type: 'benchmark', options } (options 'trained': the set of the kept trainer): build a
//      driving benchmark (DemoSet.benchmark options) and send it to the page as bytes
// out: { type: 'ready', demos, heapBytes } after the demonstrations are built (heapBytes: what the
//      driving set holds, DemoSet.heapBytes),
//      { type: 'metrics', metrics, total, wasmBytes } after every iteration (wasmBytes: the
//      Worker's wasm memory, which only grows: its high-water mark),
//      { type: 'done', report, split, model, iteration } with the closing evaluation the core
//      picks (Trainer.evaluateRunEnd: for 'rts' win rates over 50 validation games per AI; on
//      i80-intent 60 test starts with their modes; split 'train' for a set without test
//      demonstrations, such as a recorded drive; the test split otherwise; on Mini-RTS `experts`,
//      the matched experts' win rates on the same games) and the model bytes,
//      { type: 'ngsim-ready', name, length, counts: { all, train, validation, test }, demos }
//      (demos: [{ skill, split, frames }] of each demonstration, for picking),
//      { type: 'benchmark-ready', bytes, length, heapBytes } (bytes: DemoSet.fromBytes input),
//      { type: 'error', message, context }
import init, { DemoSet, Trainer, layout } from '../pkg/triple_gail.js';

let stop = false;
let kept = null; // { set, trainer }
let uploaded = null; // DemoSet from an NGSIM file
const built = new Map(); // DemoSet.benchmark options (JSON) -> the set, built once
function benchmarkSet(options) {
  // the default benchmark named, so that the view's { seed: 1 } and a run's { benchmark, seed: 1 }
  // are one set, built and held once
  const named = { benchmark: layout().benchmarks[0].name, ...(options ?? { seed: 1 }) };
  const key = JSON.stringify(named);
  if (!built.has(key)) built.set(key, DemoSet.benchmark(named));
  return built.get(key);
}
let wasm = null; // the module's exports, once initialised
const ready = init().then((w) => (wasm = w));
let running = null; // the promise of the Trainer.train run in flight

async function run(total) {
  const { trainer } = kept;
  stop = false;
  // the core's training loop; it waits for the next task between iterations, so that a 'stop'
  // message arrives, and the callback's false ends the run there
  running = trainer.train(total, (metrics) => {
    postMessage({ type: 'metrics', metrics, total, wasmBytes: wasm.memory.buffer.byteLength });
    return !stop;
  });
  try {
    await running;
  } finally {
    running = null;
  }
  // the core picks the closing evaluation (Mini-RTS' validation games, i80-intent's executed
  // skills, a recorded drive's training demos) and says which split it read
  const { split, report, experts } = trainer.evaluateRunEnd();
  const model = trainer.save();
  postMessage({ type: 'done', report, split, experts, model, iteration: trainer.iteration }, [model.buffer]);
}

// a run in flight stopped at its current iteration (before its trainer is replaced).
async function stopRunning() {
  if (!running) return;
  stop = true;
  await running.catch(() => {});
}

async function train({ config, demos, iterations }) {
  await ready;
  await stopRunning();
  if (kept) {
    kept.trainer.free();
    if (kept.set !== uploaded && ![...built.values()].includes(kept.set)) kept.set.free();
    kept = null;
  }
  if (demos === 'uploaded' && !uploaded) throw new Error('no NGSIM file uploaded');
  const set = demos === 'uploaded' ? uploaded : benchmarkSet(demos);
  postMessage({ type: 'ready', demos: set.length, heapBytes: set.heapBytes });
  // the demonstrations name the task (DemoSet.task)
  const trainer = new Trainer({ ...(config ?? { preset: 'web' }), task: set.task }, set);
  kept = { set, trainer };
  // the charts' lines for what learns nothing, from the core, on the same validation data
  postMessage({ type: 'references', references: trainer.references() });
  await run(iterations ?? trainer.config.iterations);
}

function keepUploaded(set, name) {
  if (uploaded && kept?.set !== uploaded) uploaded.free();
  uploaded = set;
  const c = (split) => set.counts(split);
  const demos = [];
  for (let i = 0; i < set.length; i++) {
    const d = set.info(i);
    demos.push({ skill: d.skill, split: d.split, frames: d.frames });
  }
  postMessage({
    type: 'ngsim-ready', name, length: set.length, demos,
    counts: { all: c(), train: c('train'), validation: c('validation'), test: c('test') },
  });
}

async function ngsim({ text, location, name, recipe }) {
  await ready;
  keepUploaded(DemoSet.fromNgsim(text, { ...recipe, location: location || null, name: name || 'ngsim' }), name);
}

async function pick({ indices, name }) {
  await ready;
  if (!uploaded) throw new Error('no NGSIM file uploaded');
  keepUploaded(uploaded.subset(Uint32Array.from(indices)), name);
}

// The benchmark is built here, not on the page's thread; the page gets it as bytes.
async function benchmark({ options }) {
  await ready;
  // 'trained': the set the kept trainer learned on (an uploaded file, or a synthetic benchmark)
  const set = options === 'trained' ? (kept?.set ?? benchmarkSet(null)) : benchmarkSet(options);
  const bytes = set.toBytes();
  postMessage({ type: 'benchmark-ready', bytes, length: set.length, heapBytes: set.heapBytes }, [bytes.buffer]);
}

onmessage = (e) => {
  const msg = e.data;
  const fail = (err) => postMessage({ type: 'error', message: String(err?.message ?? err), context: msg.name ?? msg.type });
  if (msg.type === 'ngsim') ngsim(msg).catch(fail);
  if (msg.type === 'pick') pick(msg).catch(fail);
  if (msg.type === 'benchmark') benchmark(msg).catch(fail);
  if (msg.type === 'stop') { stop = true; return; }
  if (msg.type === 'train') train(msg).catch(fail);
  if (msg.type === 'resume') {
    if (!kept) fail(new Error('nothing to resume: train first'));
    else if (running) fail(new Error('already training: stop first'));
    else run(msg.iterations ?? kept.trainer.config.iterations).catch(fail);
  }
};
