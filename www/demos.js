// The view's demonstrations: the Worker builds a benchmark (or keeps the set the page's last run
// trained on) and posts it as bytes; the page reads them back (DemoSet.fromBytes), hands them to
// the view and fills the demo picker. Until the benchmark is built, Watch drives the shipped
// first-drive set (www/models/first-demos.bin: the benchmark's first six test demonstrations in
// the view's order, checked against their checksum), so that the first drive starts at once.
import { DemoSet } from '../pkg/triple_gail.js';
import { $, viewDemos, setViewDemos } from './view/index.js';
import { showError } from './ui.js';
import { pageWorker, handle, handleError } from './page-worker.js';
import { core } from './core.js';

const status = $('status');
let wanted = null; // { promise, resolve, reject, key } while the Worker builds the benchmark
let viewKey = null; // which set the view holds: 'default' (the core's default benchmark), 'first' or 'trained #k' for the k-th page run
let trainedKey = null; // the set the page's last training run learned on
let runs = 0;

/** Record that a training run starts on `picked` (a benchmark of `layout().benchmarks` by name,
 * or 'uploaded'): a model it trains drives that set. */
export function trainingOn(picked) {
  runs += 1;
  trainedKey = picked === core.benchmarks[0].name ? 'default' : `trained #${runs}`;
}

let firstFiles = null; // the shipped first-drive set's bytes and manifest, once fetched

/** The shipped first-drive set and each of its demonstrations' index in the benchmark; throws
 * when a file is missing or its checksum is not the manifest's. */
async function firstDemos() {
  const url = (f) => new URL(`./models/${f}`, import.meta.url);
  if (!firstFiles) {
    firstFiles = Promise.all([fetch(url('first-demos.json')), fetch(url('first-demos.bin'))]).then(async ([m, b]) => {
      if (!m.ok || !b.ok) throw new Error(`models/first-demos: HTTP ${m.ok ? b.status : m.status}`);
      return { manifest: await m.json(), bytes: new Uint8Array(await b.arrayBuffer()) };
    });
    firstFiles.catch(() => { firstFiles = null; });
  }
  const { manifest, bytes } = await firstFiles;
  const set = DemoSet.fromBytes(bytes);
  if (set.checksum() !== manifest.checksum) {
    set.free();
    throw new Error('models/first-demos.bin does not match the checksum in first-demos.json');
  }
  return { set, names: manifest.indices };
}

/** The demonstrations the pretrained model drives: the synthetic benchmark once built, before
 * that the shipped first-drive set (the benchmark replaces it when it arrives, and a drive goes
 * on from the same place of the same order); the benchmark's build starts if it has not. */
export async function demosForWatch() {
  if (viewDemos() && (viewKey === 'default' || viewKey === 'first')) return viewDemos();
  const full = loadDemos(false, true);
  if (!wanted || wanted.key !== 'default') return full;
  let first;
  try {
    first = await firstDemos();
  } catch (e) {
    showError(e.message, 'first-drive demonstrations');
    return full; // the benchmark, once built
  }
  if (viewKey === 'default' || viewKey === 'first') { first.set.free(); return viewDemos(); }
  const old = viewDemos();
  setViewDemos(first.set, first.names);
  viewKey = 'first';
  if (old) old.free();
  return first.set;
}

/** The view's demonstrations: the synthetic benchmark, or with `trained` the set the page's
 * last training run learned on (an uploaded file's, kept in the Worker); `quiet` leaves the
 * status line alone. */
export function loadDemos(trained = false, quiet = false) {
  const key = trained && trainedKey ? trainedKey : 'default';
  if (viewDemos() && viewKey === key) return Promise.resolve(viewDemos());
  if (wanted && wanted.key !== key) return wanted.promise.then(() => loadDemos(trained));
  if (!wanted) {
    let resolve; let reject;
    const promise = new Promise((ok, fail) => { resolve = ok; reject = fail; });
    wanted = { promise, resolve, reject, key };
    pageWorker().postMessage({ type: 'benchmark', options: key === 'default' ? { seed: 1 } : 'trained' });
  }
  if (!quiet) status.textContent = 'building demonstrations in the Worker...';
  return wanted.promise;
}

function ready(m) {
  const demos = DemoSet.fromBytes(m.bytes);
  const old = viewDemos();
  setViewDemos(demos);
  viewKey = wanted.key;
  if (old && old !== demos) old.free();
  const sel = $('demo');
  sel.innerHTML = '';
  for (let i = 0; i < demos.length; i++) {
    const d = demos.info(i);
    const o = document.createElement('option');
    o.value = String(i);
    o.textContent = `#${i} ${d.skill} (${d.split})`;
    sel.append(o);
  }
  sel.disabled = false;
  $('replay').disabled = false;
  // "drive this demo" needs a model too: the Drive button is enabled exactly when there is one
  $('drive-this').disabled = $('drive').disabled;
  const c = demos.counts();
  status.textContent = `ready: ${demos.length} demos (left ${c.left}, keep ${c.keep}, right ${c.right}; `
    + `${(m.heapBytes / 1e6).toFixed(0)} MB in the Worker, ${(m.bytes.length / 1e6).toFixed(0)} MB sent)`;
  wanted.resolve(demos);
  wanted = null;
}
handle('benchmark-ready', (m) => {
  try { ready(m); } catch (e) { wanted?.reject(e); wanted = null; }
});
handleError((context) => context === 'benchmark', (message) => {
  if (wanted) { wanted.reject(new Error(message)); wanted = null; } else showError(message, 'demonstrations');
});
$('load-demos').addEventListener('click', () => {
  loadDemos().catch((e) => {
    status.textContent = `error: ${e.message}`;
    showError(e.message, 'demonstrations');
  });
});
