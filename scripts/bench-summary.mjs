// Ratios of the figures `make bench` wrote to target/: wasm against native, measured in the same run.
import { readFileSync } from 'node:fs';

const load = (f) => JSON.parse(readFileSync(new URL(`../target/${f}`, import.meta.url)));
const [sn, sw, hw] = [load('bench-native.json'), load('bench-wasm.json'), load('bench-highway-env.json')];
console.log(`simulator: wasm/native vehicle-steps/s ${(sw.vehicleStepsPerS / sn.vehicleStepsPerS).toFixed(2)}; `
  + `native vs highway-env ${hw.highwayEnv} in the same run (${hw.baseline.toFixed(0)} vehicle-steps/s, the faster of its two loops) `
  + `${(sn.vehicleStepsPerS / hw.baseline).toFixed(0)}x, wasm ${(sw.vehicleStepsPerS / hw.baseline).toFixed(0)}x`);
const [tn, tw] = [load('bench-train-native.json'), load('bench-train-wasm.json')];
console.log(`training (${tn.preset}): wasm/native env-steps/s ${(tw.envStepsPerS / tn.envStepsPerS).toFixed(2)}, `
  + `iteration time wasm/native ${(tw.secondsPerIteration / tn.secondsPerIteration).toFixed(2)}; `
  + `training env-steps/s as a share of replay-only env-steps/s: native ${tn.ratioToReplay.toFixed(3)}, wasm ${tw.ratioToReplay.toFixed(3)}`);
const [rn, rw] = [load('bench-rts.json'), load('bench-rts-wasm.json')];
console.log(`mini-rts: native ${(rn.ticksPerS / 1e6).toFixed(2)} M ticks/s (${rn.ratioToElf.toFixed(0)}x ELF's 40,000 frames/s), `
  + `wasm ${(rw.ticksPerS / 1e6).toFixed(2)} M ticks/s, wasm/native ${(rw.ticksPerS / rn.ticksPerS).toFixed(2)}`);
const tr = load('bench-train-rts.json');
console.log(`training (${tr.preset}): a Mini-RTS iteration takes ${(tr.secondsPerIteration / tn.secondsPerIteration).toFixed(2)}x a driving one `
  + `(${tr.secondsPerIteration.toFixed(2)} s against ${tn.secondsPerIteration.toFixed(2)} s, native)`);
const mem = load('bench-memory.json');
console.log(`long run (wasm, ${mem.iterations} web-preset iterations): wasm memory ${mem.wasmMemoryMbAt[20].toFixed(0)} MB after iteration 20, `
  + `${mem.wasmMemoryMbAt[mem.iterations].toFixed(0)} MB at the end (growth ${(100 * mem.growthAfter20).toFixed(1)}%; the benchmark's demonstrations hold ${mem.demoSetMb.toFixed(0)} MB)`);
const page = load('bench-page-memory.json');
console.log(`long run (the page's Worker in Chromium, ${page.iterations} iterations): wasm memory ${page.wasmMemoryMbAt[20].toFixed(0)} MB after iteration 20, `
  + `${page.wasmMemoryMbAt[page.iterations].toFixed(0)} MB at the end (growth ${(100 * page.growthAfter20).toFixed(1)}%; the demonstrations hold ${page.demoSetMb.toFixed(1)} MB)`);
const tfjs = load('bench-tfjs.json');
console.log(`the web policy network (${tfjs.parameters} weights, batch ${tfjs.batch}, Adam): ours ${tfjs.oursStepsPerS.toFixed(0)} steps/s in wasm, `
  + `TensorFlow.js ${tfjs.tfjsBackend} ${tfjs.tfjsWasmStepsPerS.toFixed(0)} steps/s: ${tfjs.ratio.toFixed(2)}x `
  + `(median of ${tfjs.rounds - tfjs.warmRounds} alternating rounds after ${tfjs.warmRounds} warm-up ones, ${tfjs.ratioLowest.toFixed(2)}-${tfjs.ratioHighest.toFixed(2)}x; `
  + `${tfjs.coldRatio.toFixed(2)}x in the first, cold round)`);
