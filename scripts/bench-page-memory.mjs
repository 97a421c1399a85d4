// The page's training Worker over a long run, in Debian's headless Chromium: the page's own
// module Worker (www/trainer-worker.js) trains the web preset for N iterations on the synthetic
// I-80 benchmark and reports its wasm memory after every iteration; this prints the growth after
// iteration 20 (target < 10%) and what the benchmark's demonstrations hold.
// Usage: node scripts/bench-page-memory.mjs [iterations]   (make bench runs 300)
import { resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve } from './serve.mjs';
import { launch } from '../tests/js/browser.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const iterations = Number(process.argv[2] || 300);
const port = 19080 + (process.pid % 1000);
const server = await serve(root, port);
const browser = await launch();
try {
  const page = await browser.newPage();
  await page.goto(`http://127.0.0.1:${port}/www/`);
  const out = await page.evaluate((n) => new Promise((done, fail) => {
    const w = new Worker('./trainer-worker.js', { type: 'module' });
    const at = {};
    let heapBytes = null;
    const t0 = performance.now();
    w.onmessage = ({ data: m }) => {
      if (m.type === 'ready') heapBytes = m.heapBytes;
      if (m.type === 'metrics') {
        const k = m.metrics.iteration;
        if (k === 1 || k === 20 || k % 50 === 0 || k === n) at[k] = m.wasmBytes / 1e6;
      }
      if (m.type === 'done') {
        w.terminate();
        done({ at, heapBytes, seconds: (performance.now() - t0) / 1000 });
      }
      if (m.type === 'error') fail(new Error(m.message));
    };
    w.onerror = (e) => fail(new Error(e.message));
    w.postMessage({ type: 'train', config: { preset: 'web', seed: 1, iterations: n }, iterations: n });
  }), iterations);
  const growth = (out.at[iterations] - out.at[20]) / out.at[20];
  console.log(JSON.stringify({
    iterations,
    wasmMemoryMbAt: out.at,
    growthAfter20: growth,
    demoSetMb: out.heapBytes / 1e6,
    secondsPerIteration: out.seconds / iterations,
  }));
} finally {
  await browser.close();
  server.close();
}
