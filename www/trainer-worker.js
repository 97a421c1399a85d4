// Module Worker that trains a Triple-GAIL model off the main thread.
//
// in:  { type: 'train', task, config, demos, iterations }  (task: 'driving' (default) or 'rts';
//      config: the CLI's camelCase training config, e.g. { preset: 'web', seed: 1 }; demos:
//      DemoSet.synthetic options, or DemoSet.minirts options for 'rts')
//      { type: 'stop' }
// out: { type: 'ready', demos } after the demonstrations are built,
//      { type: 'metrics', metrics } after every iteration,
//      { type: 'done', report, model } with the test-split evaluation (for 'rts': win rates over
//      50 validation games per AI) and the model bytes,
//      { type: 'error', message }
import init, { DemoSet, Trainer } from '../pkg/triple_gail.js';

let stop = false;
const ready = init();

async function train({ task, config, demos, iterations }) {
  await ready;
  const rts = task === 'rts';
  const set = rts ? DemoSet.minirts(demos ?? {}) : DemoSet.synthetic(demos ?? { seed: 1 });
  postMessage({ type: 'ready', demos: set.length });
  const trainer = new Trainer({ ...(config ?? { preset: 'web' }), task: rts ? 'rts' : 'driving' }, set);
  const n = iterations ?? trainer.config.iterations;
  stop = false;
  for (let i = 0; i < n && !stop; i++) {
    postMessage({ type: 'metrics', metrics: trainer.iterate() });
    // yield so that a 'stop' message can arrive
    await new Promise((r) => setTimeout(r, 0));
  }
  const report = rts ? trainer.evaluateRts({ games: 50, seed: 2 }) : trainer.evaluate({});
  const model = trainer.save();
  postMessage({ type: 'done', report, model }, [model.buffer]);
  trainer.free();
  set.free();
}

onmessage = (e) => {
  const msg = e.data;
  if (msg.type === 'stop') { stop = true; return; }
  if (msg.type === 'train') {
    train(msg).catch((err) => postMessage({ type: 'error', message: String(err?.message ?? err) }));
  }
};
