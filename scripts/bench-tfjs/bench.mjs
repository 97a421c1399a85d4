// make bench: training steps per second of the web preset's policy network (the same layers,
// batch and Adam) with TensorFlow.js's wasm backend and with ours, in one Node run, and their
// ratio. Usage: node scripts/bench-tfjs/bench.mjs [steps] [batch]
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import * as tf from '@tensorflow/tfjs-core';
import * as tfl from '@tensorflow/tfjs-layers';
import { setWasmPaths } from '@tensorflow/tfjs-backend-wasm';
import { initSync, benchPolicySteps } from '../../pkg/triple_gail.js';

const steps = Number(process.argv[2] || 300);
const batch = Number(process.argv[3] || 256);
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
const t0 = performance.now();
for (let i = 0; i < steps; i++) await model.trainOnBatch([xs, labels], ys);
const tfjs = steps / ((performance.now() - t0) / 1000);

initSync({ module: readFileSync(new URL('../../pkg/triple_gail_bg.wasm', import.meta.url)) });
const ours = benchPolicySteps(steps, batch);
console.log(JSON.stringify({
  steps, batch, parameters: ours.parameters, tfjsParameters: model.countParams(),
  oursStepsPerS: ours.stepsPerS, tfjsWasmStepsPerS: tfjs, ratio: ours.stepsPerS / tfjs,
  tfjsBackend: tf.getBackend(),
}));
