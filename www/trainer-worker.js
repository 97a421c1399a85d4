// Module Worker that trains a model off the main thread, for either task.
//
// in:  { type: 'train', task, config, demos, iterations }  (task: 'driving' (default) or 'rts';
//      config: the CLI's camelCase training config, e.g. { preset: 'web', seed: 1 }; demos:
//      DemoSet.synthetic options, or DemoSet.minirts options for 'rts'; iterations: the total,
//      the config's by default)
//      { type: 'stop' }: finish the current iteration, then report 'done' (the trainer is kept)
//      { type: 'resume', iterations }: continue the kept trainer up to `iterations` in total
//      { type: 'ngsim', text, location, name }: build demonstrations from an NGSIM file's text and
//      keep them; a later 'train' with demos: 'uploaded' trains on them
// out: { type: 'ready', demos } after the demonstrations are built,
//      { type: 'metrics', metrics, total } after every iteration,
//      { type: 'done', report, model, iteration } with the test-split evaluation (for 'rts': win
//      rates over 50 validation games per AI) and the model bytes,
//      { type: 'ngsim-ready', name, length, counts: { all, train, validation, test } },
//      { type: 'error', message, context }
import init, { DemoSet, Trainer } from '../pkg/triple_gail.js';

let stop = false;
let kept = null; // { set, trainer, rts }
let uploaded = null; // DemoSet from an NGSIM file
const ready = init();

async function run(total) {
  const { trainer, rts } = kept;
  stop = false;
  while (trainer.iteration < total && !stop) {
    postMessage({ type: 'metrics', metrics: trainer.iterate(), total });
    // yield so that a 'stop' message can arrive
    await new Promise((r) => setTimeout(r, 0));
  }
  const report = rts ? trainer.evaluateRts({ games: 50, seed: 2 }) : trainer.evaluate({});
  const model = trainer.save();
  postMessage({ type: 'done', report, model, iteration: trainer.iteration }, [model.buffer]);
}

async function train({ task, config, demos, iterations }) {
  await ready;
  if (kept) {
    kept.trainer.free();
    if (kept.set !== uploaded) kept.set.free();
    kept = null;
  }
  const rts = task === 'rts';
  if (demos === 'uploaded' && !uploaded) throw new Error('no NGSIM file uploaded');
  const set = rts ? DemoSet.minirts(demos ?? {})
    : demos === 'uploaded' ? uploaded : DemoSet.synthetic(demos ?? { seed: 1 });
  postMessage({ type: 'ready', demos: set.length });
  const trainer = new Trainer({ ...(config ?? { preset: 'web' }), task: rts ? 'rts' : 'driving' }, set);
  kept = { set, trainer, rts };
  await run(iterations ?? trainer.config.iterations);
}

async function ngsim({ text, location, name }) {
  await ready;
  const set = DemoSet.fromNgsim(text, { location: location || null, name: name || 'ngsim' });
  if (uploaded && kept?.set !== uploaded) uploaded.free();
  uploaded = set;
  const c = (split) => set.counts(split);
  postMessage({
    type: 'ngsim-ready', name, length: set.length,
    counts: { all: c(), train: c('train'), validation: c('validation'), test: c('test') },
  });
}

onmessage = (e) => {
  const msg = e.data;
  const fail = (err) => postMessage({ type: 'error', message: String(err?.message ?? err), context: msg.name ?? msg.type });
  if (msg.type === 'ngsim') ngsim(msg).catch(fail);
  if (msg.type === 'stop') { stop = true; return; }
  if (msg.type === 'train') train(msg).catch(fail);
  if (msg.type === 'resume') {
    if (!kept) fail(new Error('nothing to resume: train first'));
    else run(msg.iterations ?? kept.trainer.config.iterations).catch(fail);
  }
};
