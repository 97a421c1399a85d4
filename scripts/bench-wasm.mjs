// Throughput of the wasm package in Node; prints JSON like `triple-gail bench sim --json`, with
// `train` like `triple-gail bench train --json`, with `rts` like `triple-gail bench rts --json`.
// `memory` trains the web preset for many iterations and reports how the wasm heap grows.
// Usage: node scripts/bench-wasm.mjs [sim [seconds] | train [preset] [iterations] | rts [games]
//        | memory [iterations]]
import { readFileSync } from 'node:fs';
import { initSync, benchSim, benchTrain, benchRts, DemoSet, Trainer } from '../pkg/triple_gail.js';

const wasm = initSync({ module: readFileSync(new URL('../pkg/triple_gail_bg.wasm', import.meta.url)) });
const [what = 'sim', a, b] = process.argv.slice(2);
if (what === 'memory') {
  // wasm memory only grows, so its size after iteration k is the high-water mark so far
  const iterations = Number(a || 300);
  const set = DemoSet.synthetic({ seed: 1 });
  const t = new Trainer({ preset: 'web', iterations }, set);
  const mb = () => wasm.memory.buffer.byteLength / 1e6;
  const at = {};
  const t0 = performance.now();
  for (let k = 1; k <= iterations; k++) {
    t.iterate();
    if (k === 1 || k === 20 || k % 50 === 0 || k === iterations) at[k] = mb();
  }
  const growth = (at[iterations] - at[20]) / at[20];
  console.log(JSON.stringify({
    iterations, wasmMemoryMbAt: at, growthAfter20: growth, demoSetMb: set.heapBytes / 1e6,
    secondsPerIteration: (performance.now() - t0) / 1000 / iterations,
  }));
  t.free(); set.free();
} else if (what === 'rts') {
  const r = benchRts(Number(a || 200));
  console.log(JSON.stringify({ ticksPerS: r.ticksPerS, games: r.games, meanTicks: r.meanTicks }));
} else if (what === 'train') {
  console.log(JSON.stringify(benchTrain(a || 'web', Number(b || 3))));
} else {
  console.log(JSON.stringify(benchSim(30, Number((what === 'sim' ? a : what) || 3))));
}
