// make bench: training steps per second of the web preset's policy network (the same layers,
// batch and Adam) with TensorFlow.js's wasm backend and with ours, in one Node run, and their
// ratio. The two take turns in rounds of steps/rounds steps (which goes first alternates), so
// drift in the machine's speed falls on both alike. V8 first runs WebAssembly from its baseline
// compiler and moves hot functions to its optimising one as they run, so the first `warm` rounds
// are reported apart (`coldRatio`: the first round's) and the ratio is the median of the rest,
// with their lowest and highest beside it.
// Usage: node scripts/bench-tfjs/bench.mjs [steps] [batch] [rounds] [warm]
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import * as tf from '@tensorflow/tfjs-core';
import * as tfl from '@tensorflow/tfjs-layers';
import { setWasmPaths } from '@tensorflow/tfjs-backend-wasm';
import { initSync, benchPolicySteps } from '../../pkg/triple_gail.js';

const steps = Number(process.argv[2] || 720);
const batch = Number(process.argv[3] || 256);
const rounds = Number(process.argv[4] || 12);
const warm = Number(process.argv[5] || 3);
if (!(warm >= 1 && rounds > warm)) throw new Error(`need 1 <= warm < rounds, got ${warm} and ${rounds}`);
const require = createRequire(import.meta.url);
const wasmDir = require.resolve('@tensorflow/tfjs-backend-wasm').replace(/[^/]*$/, '');
setWasmPaths(wasmDir);
await tf.setBackend('wasm');
await tf.ready();

// NetShape::web() as ConditionedNet builds it: state 43 -> 64 -> 64; label 3 -> 32 -> 64;
// concatenated -> 64 -> 32 -> 2, ReLU between; Adam lr 1e-3 on the mean squared error.
const s = tfl.input({ shape: [43] });
const c = tfl.input({ shape: [3] });
const dense = (units, x, act = 'relu') => tfl.layers.dense({ units, activation: act }).apply(x);
const x = dense(64, dense(64, s));
const cc = dense(64, dense(32, c));
const h = dense(32, dense(64, tfl.layers.concatenate().apply([x, cc])));
const model = tfl.model({ inputs: [s, c], outputs: dense(2, h, 'linear') });
model.compile({ optimizer: tf.train.adam(1e-3), loss: 'meanSquaredError' });
const xs = tf.randomUniform([batch, 43], -1, 1);
const labels = tf.oneHot(tf.tensor1d(Array.from({ length: batch }, (_, i) => i % 3), 'int32'), 3).cast('float32');
const ys = tf.randomUniform([batch, 2], -1, 1);
for (let i = 0; i < 5; i++) await model.trainOnBatch([xs, labels], ys);
initSync({ module: readFileSync(new URL('../../pkg/triple_gail_bg.wasm', import.meta.url)) });

// steps per second of one round of each (ours times its steps after 5 untimed ones)
const perRound = Math.max(1, Math.round(steps / rounds));
async function tfjsRound() {
  const t0 = performance.now();
  for (let i = 0; i < perRound; i++) await model.trainOnBatch([xs, labels], ys);
  return perRound / ((performance.now() - t0) / 1000);
}
const oursRound = () => benchPolicySteps(perRound, batch);
const ratios = [];
let [tfjsTime, oursTime, parameters, coldRatio] = [0, 0, 0, 0];
for (let r = 0; r < rounds; r++) {
  let t, o;
  if (r % 2 === 0) { t = await tfjsRound(); o = oursRound(); } else { o = oursRound(); t = await tfjsRound(); }
  parameters = o.parameters;
  if (process.env.BENCH_VERBOSE) console.error(`round ${r}: tfjs ${t.toFixed(1)} ours ${o.stepsPerS.toFixed(1)} steps/s`);
  if (r === 0) coldRatio = o.stepsPerS / t;
  if (r < warm) continue;
  ratios.push(o.stepsPerS / t);
  tfjsTime += perRound / t;
  oursTime += perRound / o.stepsPerS;
}
const sorted = [...ratios].sort((a, b) => a - b);
const timed = perRound * (rounds - warm);
console.log(JSON.stringify({
  steps: timed, batch, rounds, warmRounds: warm, parameters, tfjsParameters: model.countParams(),
  oursStepsPerS: timed / oursTime, tfjsWasmStepsPerS: timed / tfjsTime,
  ratio: sorted[Math.floor(sorted.length / 2)], ratioLowest: sorted[0], ratioHighest: sorted[sorted.length - 1],
  coldRatio, tfjsBackend: tf.getBackend(),
}));
