// Simulator throughput of the wasm package in Node; prints JSON like `triple-gail bench sim --json`.
import { readFileSync } from 'node:fs';
import { initSync, benchSim } from '../pkg/triple_gail.js';

initSync({ module: readFileSync(new URL('../pkg/triple_gail_bg.wasm', import.meta.url)) });
const seconds = Number(process.argv[2] || 3);
console.log(JSON.stringify(benchSim(30, seconds)));
