// The page's boot and wiring: the wasm package, the training form and its Worker, the charts,
// models (download, load, IndexedDB, the pretrained one), uploads, and the Mini-RTS panel; the
// simulation view itself is view/.
import init, { DemoSet, Agent, Trainer, variants } from '../pkg/triple_gail.js';
import { $, startView, viewDemos, setViewDemos, driveModel, compareModels, recordedDrive } from './view/index.js';
import { initRts } from './rts.js';
import { Charts } from './charts.js';
import { catchAll, showError, clearError, download, keepModel, keptModel } from './ui.js';
import { openWorker } from './worker-client.js';
import { loadCore } from './core.js';

catchAll();
const status = $('status');

// The Worker builds the I-80 benchmark (about a second) and posts it as bytes; the page reads
// them back (DemoSet.fromBytes) and fills the demo picker.
let demosWanted = null; // { promise, resolve, reject, key } while the Worker builds the benchmark
let viewKey = null; // which set the view holds: 'synthetic', or 'trained #k' for the k-th page run
let trainedKey = null; // the set the page's last training run learned on
let runs = 0;
/** The view's demonstrations: the synthetic benchmark, or with `trained` the set the page's
 * last training run learned on (an uploaded file's, kept in the Worker). */
function loadDemos(trained = false, quiet = false) {
  const key = trained && trainedKey ? trainedKey : 'synthetic';
  if (viewDemos() && viewKey === key) return Promise.resolve(viewDemos());
  if (demosWanted && demosWanted.key !== key) return demosWanted.promise.then(() => loadDemos(trained));
  if (!demosWanted) {
    let resolve; let reject;
    const promise = new Promise((ok, fail) => { resolve = ok; reject = fail; });
    demosWanted = { promise, resolve, reject, key };
    getWorker().postMessage({ type: 'benchmark', options: key === 'synthetic' ? { seed: 1 } : 'trained' });
  }
  if (!quiet) status.textContent = 'building demonstrations in the Worker...';
  return demosWanted.promise;
}
function benchmarkReady(m) {
  const demos = DemoSet.fromBytes(m.bytes);
  const old = viewDemos();
  setViewDemos(demos);
  viewKey = demosWanted.key;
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
  $('drive-this').disabled = modelBytes == null;
  const c = demos.counts();
  status.textContent = `ready: ${demos.length} demos (left ${c.left}, keep ${c.keep}, right ${c.right}; `
    + `${(m.heapBytes / 1e6).toFixed(0)} MB in the Worker, ${(m.bytes.length / 1e6).toFixed(0)} MB sent)`;
  demosWanted.resolve(demos);
  demosWanted = null;
}
$('load-demos').addEventListener('click', () => {
  loadDemos().catch((e) => {
    status.textContent = `error: ${e.message}`;
    showError(e.message, 'demonstrations');
  });
});

let variantList = [];
let booted = false;
try {
  await init();
  const core = loadCore();
  formRanges(core.ranges);
  variantList = variants();
  $('algorithm').replaceChildren(...variantList.map((v) => {
    const o = document.createElement('option');
    o.value = v.name;
    o.textContent = v.name;
    return o;
  }));
  $('algorithm').value = 'triple-gail';
  startView(() => modelBytes);
  initRts();
  booted = true;
} catch (e) {
  status.textContent = `error: ${e.message}`;
  showError(e.message, 'start');
}

// Training runs in a module Worker so that the page keeps drawing.
let worker = null;
let modelBytes = null;
// What the current model is called (its algorithm, or a loaded file's name): its download's name.
let modelName = null;
let trainingAlgo = null; // the algorithm of the run the Worker's trainer holds
const charts = new Charts($('charts'));
// The iteration the Worker's kept trainer stopped at (null before any run): Resume continues it
// only while it is short of the iterations the form asks for.
let keptAt = null;
let training = false;
const resumable = () => !training && worker != null && keptAt != null
  && keptAt < Math.floor(Number($('iterations').value) || 0);
const trainButtons = (busy) => {
  training = busy;
  $('train').disabled = busy;
  $('stop').disabled = !busy;
  $('resume').disabled = !resumable();
};
$('iterations').addEventListener('input', () => { $('resume').disabled = !resumable(); });
let started = null; let firstIt = 0; // when and at which iteration the ETA's timing began
// The run's progress also under "Train your own" in the first screen, where the eyes are; at the
// end its result and a button that lets the model drive.
const trainHint = $('start-train').nextElementSibling;
function startLine(text, done = false) {
  trainHint.textContent = text;
  if (!done) return;
  const b = document.createElement('button');
  b.type = 'button';
  b.id = 'watch-trained';
  b.textContent = 'watch your model';
  b.addEventListener('click', () => $('drive').click());
  trainHint.append(' ', b);
}
function onWorker(m) {
  if (m.type === 'ready') {
    // the ETA counts iterations, not the demonstrations' build before them
    started = null;
    $('train-status').textContent = `training on ${m.demos} demos`;
    startLine(`warm start (behaviour cloning) on ${m.demos} demos, then the iterations...`);
  }
  if (m.type === 'references') charts.setReferences(m.references);
  if (m.type === 'metrics') {
    const x = m.metrics;
    charts.push(x);
    $('progress').max = m.total;
    $('progress').value = x.iteration;
    const acc = `validation selection accuracy ${x.selectionAccuracy.toFixed(3)}`;
    if (started == null) {
      // the first iteration of a run carries the warm start: the rate is timed from its end
      started = performance.now(); firstIt = x.iteration;
      $('train-status').textContent = `iteration ${x.iteration}/${m.total}, estimating the time left; ${acc}`;
      startLine(`iteration ${x.iteration}/${m.total} (warm start done), estimating the time left`);
    } else {
      const rate = (x.iteration - firstIt) / ((performance.now() - started) / 1000);
      const left = `${((m.total - x.iteration) / rate).toFixed(0)} s left`;
      $('train-status').textContent = `iteration ${x.iteration}/${m.total}, ${rate.toFixed(2)} it/s, ${left}; ${acc}`;
      startLine(`iteration ${x.iteration}/${m.total}, ${left}`);
    }
  }
  if (m.type === 'done') {
    const r = m.report;
    const acc = r.selectionAccuracy == null ? 'none (no selector)' : r.selectionAccuracy.toFixed(3);
    const on = m.split === 'train' ? 'success on the training demos (the set has no test demos)' : `${m.split} success`;
    $('train-status').textContent = `done at iteration ${m.iteration}: ${on} ${r.successRate.toFixed(2)}, skill success `
      + `${r.skillSuccessRate.toFixed(2)}, selection accuracy ${acc}, mean distance ${r.meanDistanceM.toFixed(0)} m (${m.model.length} bytes)`;
    // shares as percentages, the distance in metres, the count as a count
    const pct = (v) => `${(100 * v).toFixed(1)}%`;
    const rows = [['success', r.successRate, pct], ['skill success', r.skillSuccessRate, pct],
      ['selection accuracy', r.selectionAccuracy, pct], ['mean distance', r.meanDistanceM, (v) => `${v.toFixed(0)} m`],
      ['collisions', r.collisionRate, pct], ['episodes', r.episodes, String]];
    $('metrics-table').tBodies[0].replaceChildren(...rows.map(([k, v, f]) => {
      const tr = document.createElement('tr');
      tr.innerHTML = `<td>${k}</td><td>${v == null ? '-' : f(Number(v))}</td>`;
      return tr;
    }));
    $('metrics-table').hidden = false;
    skillFrequencies(r.modes?.skillFrequencies ?? null, r.modes?.modeTv);
    startLine(`done: ${trainingAlgo}, skill success ${(100 * r.skillSuccessRate).toFixed(0)}% on the ${m.split} demos`, true);
    modelBytes = m.model;
    modelName = trainingAlgo;
    keptAt = m.iteration;
    $('drive').disabled = false;
    $('drive-this').disabled = viewDemos() == null;
    $('save-model').disabled = false;
    trainButtons(false);
    keepModel(modelBytes, `${trainingAlgo}, trained in the page`).catch((e) => showError(e.message, 'keeping the model'));
  }
  if (m.type === 'benchmark-ready') {
    try { benchmarkReady(m); } catch (e) { demosWanted?.reject(e); demosWanted = null; }
  }
  if (m.type === 'ngsim-ready') {
    showPicker(m);
    const c = m.counts;
    $('ngsim-summary').textContent = `${m.name}: ${m.length} demonstrations (left ${c.all.left}, keep ${c.all.keep}, right ${c.all.right}; `
      + `train ${c.train.left + c.train.keep + c.train.right}, validation ${c.validation.left + c.validation.keep + c.validation.right}, `
      + `test ${c.test.left + c.test.keep + c.test.right})`;
    const opt = $('demo-source').querySelector('option[value=uploaded]');
    opt.disabled = m.length === 0;
    if (m.length > 0) $('demo-source').value = 'uploaded';
  }
}
function onWorkerError(message, context) {
  if (context === 'worker') { showError(message, 'worker'); trainButtons(false); return; }
  if (context === 'benchmark' && demosWanted) { demosWanted.reject(new Error(message)); demosWanted = null; return; }
  const near = context === 'train' || context === 'resume' ? $('train') : $('ngsim-file');
  showError(message, context === 'ngsim' || context?.includes('.') ? context : 'training', near);
  if (context === 'train' || context === 'resume') {
    $('train-status').textContent = `error: ${message}`;
    startLine(`training stopped by an error: ${message}`);
    trainButtons(false);
  }
  else $('ngsim-summary').textContent = context === 'pick' ? `nothing kept: ${message}` : `the file was refused: ${message}`;
}
/** On i80-intent: the model's executed-skill frequencies beside the experts', as paired bars
 * (hidden for a report without modes). */
function skillFrequencies(f, tv) {
  const fig = $('skill-frequencies');
  fig.hidden = f == null;
  if (!f) return;
  const box = fig.querySelector('.freq-bars');
  const pct = (x) => `${(100 * x).toFixed(0)}%`;
  box.replaceChildren(...['left', 'keep', 'right'].map((skill, i) => {
    const row = document.createElement('div');
    row.className = 'freq-row';
    row.innerHTML = `<span class="freq-skill">${skill}</span>`
      + `<span class="freq-bar model" style="width:${(100 * f.agent[i]).toFixed(1)}%"></span> <span>model ${pct(f.agent[i])}</span>`
      + `<span class="freq-bar experts" style="width:${(100 * f.experts[i]).toFixed(1)}%"></span> <span>experts ${pct(f.experts[i])}</span>`;
    return row;
  }));
  box.setAttribute('aria-label', ['left', 'keep', 'right'].map((s, i) => `${s}: model ${pct(f.agent[i])}, experts ${pct(f.experts[i])}`).join('; ')
    + (tv == null ? '' : `; modeTv ${tv.toFixed(3)}`));
}
/** The training form's bounds, as the core validates them (an open bound is one step inside). */
function formRanges(r) {
  const set = (id, range) => {
    const el = $(id);
    const step = Number(el.step) || 1;
    el.min = String(range.open ? range.min + step : range.min);
    el.max = String(range.open ? range.max - step : range.max);
  };
  set('iterations', r.iterations);
  set('omega', r.omega);
}
function trainConfig() {
  const v = variantList.find((x) => x.name === $('algorithm').value);
  return {
    ...v.overrides,
    preset: $('preset').value,
    seed: Math.max(0, Math.floor(Number($('train-seed').value) || 0)),
    omega: Number($('omega').value),
  };
}
$('record-to-demos').addEventListener('click', () => {
  $('ngsim-summary').textContent = 'labelling the recorded drive in the Worker...';
  // one drive is too short to hold out validation and test periods (each needs 13 s windows
  // with their time limit after them): its demonstrations all train, and the model is measured on them
  getWorker().postMessage({ type: 'ngsim', text: recordedDrive(), location: 'synthetic-i80', name: 'my-drive.csv',
    recipe: { validationShare: 0, testShare: 0 } });
});

// The uploaded set's demonstrations, all selected; "Keep" makes the Worker drop the others.
function showPicker(m) {
  const list = $('ngsim-demos');
  list.replaceChildren(...m.demos.map((d, i) => {
    const o = document.createElement('option');
    o.value = String(i);
    o.selected = true;
    o.textContent = `#${i} ${d.skill} (${d.split}, ${d.frames} frames)`;
    return o;
  }));
  $('ngsim-pick-label').hidden = m.length === 0;
  $('ngsim-pick').hidden = m.length === 0;
  $('ngsim-pick').dataset.name = m.name;
}
$('ngsim-pick').addEventListener('click', () => {
  const indices = [...$('ngsim-demos').selectedOptions].map((o) => Number(o.value));
  $('ngsim-summary').textContent = `keeping ${indices.length} demonstrations...`;
  getWorker().postMessage({ type: 'pick', indices, name: $('ngsim-pick').dataset.name });
});
function getWorker() {
  if (!worker) worker = openWorker(onWorker, onWorkerError);
  return worker;
}
$('ngsim-file').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  $('ngsim-summary').textContent = `reading ${f.name} in the Worker...`;
  getWorker().postMessage({ type: 'ngsim', text: await f.text(), location: $('ngsim-location').value, name: f.name });
});
$('train').addEventListener('click', () => {
  // the form is checked by the core before any work starts
  const iterations = Math.floor(Number($('iterations').value));
  try {
    Trainer.checkConfig({ ...trainConfig(), iterations });
    clearError($('train'));
  } catch (e) {
    $('train-status').textContent = 'not started: the form has an invalid value';
    showError(e.message, 'training form', $('train'));
    return;
  }
  getWorker();
  charts.reset();
  started = null;
  trainButtons(true);
  trainingAlgo = $('algorithm').value;
  $('train-status').textContent = 'building demonstrations';
  startLine(`${trainingAlgo}: building the demonstrations in the Worker...`);
  const picked = $('demo-source').value;
  const source = picked === 'uploaded' ? 'uploaded' : picked === 'intent' ? { benchmark: 'i80-intent', seed: 1 } : { seed: 1 };
  runs += 1;
  trainedKey = picked === 'synthetic' ? 'synthetic' : `trained #${runs}`;
  worker.postMessage({ type: 'train', config: trainConfig(), demos: source, iterations });
});
$('stop').addEventListener('click', () => worker?.postMessage({ type: 'stop' }));
$('resume').addEventListener('click', () => {
  const iterations = Math.max(1, Math.floor(Number($('iterations').value) || 1));
  started = performance.now(); firstIt = Number($('progress').value);
  trainButtons(true);
  worker.postMessage({ type: 'resume', iterations });
});
$('save-model').addEventListener('click', () => download(modelBytes, `${modelName ?? 'model'}.bin`));
$('load-model').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try {
    const bytes = new Uint8Array(await f.arrayBuffer());
    const a = Agent.load(bytes); // throws on a corrupted or foreign file
    a.free();
    modelBytes = bytes;
    modelName = f.name.replace(/\.bin$/, '');
    $('drive').disabled = false;
    $('drive-this').disabled = viewDemos() == null;
    $('save-model').disabled = false;
    $('train-status').textContent = `loaded ${f.name} (${bytes.length} bytes)`;
    await keepModel(bytes, f.name);
  } catch (err) {
    showError(err.message, f.name, $('load-model'));
  }
});

// A model trained by the documented command (www/models/README.md), so a visitor sees a good
// driver without training first.
async function watchPretrained() {
  modelBytes = await shipped('triple-gail-web.bin');
  modelName = 'triple-gail-web';
  $('save-model').disabled = false;
  $('drive').disabled = false;
  $('drive-this').disabled = viewDemos() == null;
  $('train-status').textContent = `pretrained model (${modelBytes.length} bytes): Triple-GAIL, web preset, seed 1`;
  await driveCurrent();
}
$('pretrained').addEventListener('click', () => {
  watchPretrained().catch((e) => showError(e.message, 'pretrained model', $('pretrained')));
});
/** A shipped model's bytes (www/models/, see its README). */
async function shipped(file) {
  const r = await fetch(new URL(`./models/${file}`, import.meta.url));
  if (!r.ok) throw new Error(`models/${file}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}
// Compare: the two shipped models on the same test demonstrations, Triple-GAIL on the road and
// GAIL as its ghost.
$('compare').addEventListener('click', async () => {
  try {
    const [tg, gail] = await Promise.all([shipped('triple-gail-web.bin'), shipped('gail-web.bin')]);
    await loadDemos();
    compareModels([{ name: 'Triple-GAIL', bytes: tg }, { name: 'GAIL', bytes: gail }]);
  } catch (e) {
    showError(e.message, 'compare', $('compare'));
  }
});
/** The current model drives the set it was trained on (if the page trained it), from the
 * first test demonstration. */
async function driveCurrent() {
  await loadDemos(true);
  driveModel(modelBytes);
}
$('drive').addEventListener('click', () => {
  driveCurrent().catch((e) => showError(e.message, 'drive', $('drive')));
});
$('drive-this').addEventListener('click', () => {
  try {
    driveModel(modelBytes, Number($('demo').value));
  } catch (e) {
    showError(e.message, 'drive this demo');
  }
});
// The first screen's three actions.
// A click before the demonstrations exist is acknowledged beside the button, with the seconds
// it has waited, until the car moves.
const watchHint = $('start-watch').nextElementSibling;
const watchHintText = watchHint.textContent;
let watchWaiting = false;
$('start-watch').addEventListener('click', async () => {
  if (watchWaiting) return;
  watchWaiting = true;
  const t0 = performance.now();
  const tick = () => {
    watchHint.textContent = `starting: the car moves once the test demonstrations are built in the Worker `
      + `(${((performance.now() - t0) / 1000).toFixed(0)} s so far)`;
  };
  const ready = viewDemos() != null && demosWanted == null;
  if (!ready) tick();
  const timer = ready ? null : setInterval(tick, 250);
  try {
    await watchPretrained();
  } catch (e) {
    showError(e.message, 'pretrained model', $('start-watch'));
  } finally {
    clearInterval(timer);
    watchWaiting = false;
    watchHint.textContent = watchHintText;
  }
});
$('start-train').addEventListener('click', () => {
  $('preset').value = 'web';
  $('iterations').value = '30';
  // no scroll: the run's progress shows under this button, beside the road
  if (!training) $('train').click();
});
$('start-drive').addEventListener('click', () => {
  if ($('drive-keyboard').getAttribute('aria-pressed') !== 'true') $('drive-keyboard').click();
});

// The last model trained or loaded here survives a reload (IndexedDB); the page is ready after.
if (booted) {
  const kept = await keptModel().catch(() => null);
  if (kept) {
    try {
      Agent.load(kept.bytes).free();
      modelBytes = kept.bytes;
      modelName = String(kept.label).split(',')[0].replace(/\.bin$/, '');
      $('drive').disabled = false;
      $('drive-this').disabled = viewDemos() == null;
      $('save-model').disabled = false;
      $('train-status').textContent = `restored the last model (${kept.label}, ${kept.bytes.length} bytes)`;
    } catch (e) {
      showError(e.message, 'the kept model');
    }
  }
  status.textContent = 'ready';
  // the demonstrations the first action needs are built now, in the Worker, not after its click
  watchHint.textContent = 'preparing the test demonstrations in the Worker (about 20 s)...';
  loadDemos(false, true).then(() => { if (!watchWaiting) watchHint.textContent = watchHintText; }, (e) => {
    watchHint.textContent = `the demonstrations could not be built: ${e.message}`;
    showError(e.message, 'demonstrations');
  });
}
