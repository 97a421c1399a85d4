// Throughput of the wasm package in Node; prints JSON like `triple-gail bench sim --json`, with
// `train` like `triple-gail bench train --json`, with `rts` like `triple-gail bench rts --json`.
// Usage: node scripts/bench-wasm.mjs [sim [seconds] | train [preset] [iterations] | rts [games]]
import { readFileSync } from 'node:fs';
import { initSync, benchSim, benchTrain, benchRts } from '../pkg/triple_gail.js';

initSync({ module: readFileSync(new URL('../pkg/triple_gail_bg.wasm', import.meta.url)) });
const [what = 'sim', a, b] = process.argv.slice(2);
if (what === 'rts') {
  const r = benchRts(Number(a || 200));
  console.log(JSON.stringify({ ticksPerS: r.ticksPerS, games: r.games, meanTicks: r.meanTicks }));
} else if (what === 'train') {
  console.log(JSON.stringify(benchTrain(a || 'web', Number(b || 3))));
} else {
  console.log(JSON.stringify(benchSim(30, Number((what === 'sim' ? a : what) || 3))));
}
