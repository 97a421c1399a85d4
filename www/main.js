// The page's boot and wiring: the wasm package, the training form and its Worker, the charts,
// models (download, load, IndexedDB, the pretrained one), uploads, and the Mini-RTS panel; the
// simulation view itself is view.js.
import init, { DemoSet, Agent, Trainer, variants } from '../pkg/triple_gail.js';
import { $, startView, viewDemos, setViewDemos, driveModel, compareModels, recordedDrive } from './view.js';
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
function onWorker(m) {
  if (m.type === 'ready') {
    // the ETA counts iterations, not the demonstrations' build before them
    started = null;
    $('train-status').textContent = `training on ${m.demos} demos`;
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
    } else {
      const rate = (x.iteration - firstIt) / ((performance.now() - started) / 1000);
      $('train-status').textContent = `iteration ${x.iteration}/${m.total}, ${rate.toFixed(2)} it/s, `
        + `${((m.total - x.iteration) / rate).toFixed(0)} s left; ${acc}`;
    }
  }
  if (m.type === 'done') {
    const r = m.report;
    const acc = r.selectionAccuracy == null ? 'none (no selector)' : r.selectionAccuracy.toFixed(3);
    const on = m.split === 'train' ? 'success on the training demos (the set has no test demos)' : `${m.split} success`;
    $('train-status').textContent = `done at iteration ${m.iteration}: ${on} ${r.successRate.toFixed(2)}, skill success `
      + `${r.skillSuccessRate.toFixed(2)}, selection accuracy ${acc}, mean distance ${r.meanDistanceM.toFixed(0)} m (${m.model.length} bytes)`;
    const rows = [['success', r.successRate], ['skill success', r.skillSuccessRate], ['selection accuracy', r.selectionAccuracy],
      ['mean distance (m)', r.meanDistanceM], ['collisions', r.collisionRate], ['episodes', r.episodes]];
    $('metrics-table').tBodies[0].replaceChildren(...rows.map(([k, v]) => {
      const tr = document.createElement('tr');
      tr.innerHTML = `<td>${k}</td><td>${v == null ? '-' : Number(v).toFixed(3)}</td>`;
      return tr;
    }));
    $('metrics-table').hidden = false;
    skillFrequencies(r.modes?.skillFrequencies ?? null, r.modes?.modeTv);
    modelBytes = m.model;
    keptAt = m.iteration;
    $('drive').disabled = false;
    $('drive-this').disabled = viewDemos() == null;
    $('save-model').disabled = false;
    trainButtons(false);
    keepModel(modelBytes, `${$('algorithm').value}, trained in the page`).catch((e) => showError(e.message, 'keeping the model'));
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
  if (context === 'train' || context === 'resume') { $('train-status').textContent = `error: ${message}`; trainButtons(false); }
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
  $('train-status').textContent = 'building demonstrations';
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
$('save-model').addEventListener('click', () => download(modelBytes, `triple-gail-${$('algorithm').value}.bin`));
$('load-model').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try {
    const bytes = new Uint8Array(await f.arrayBuffer());
    const a = Agent.load(bytes); // throws on a corrupted or foreign file
    a.free();
    modelBytes = bytes;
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
$('pretrained').addEventListener('click', async () => {
  try {
    modelBytes = await shipped('triple-gail-web.bin');
    $('save-model').disabled = false;
    $('drive').disabled = false;
    $('drive-this').disabled = viewDemos() == null;
    $('train-status').textContent = `pretrained model (${modelBytes.length} bytes): Triple-GAIL, web preset, seed 1`;
    $('drive').click();
  } catch (e) {
    showError(e.message, 'pretrained model', $('pretrained'));
  }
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
$('drive').addEventListener('click', async () => {
  try {
    await loadDemos(true); // the set the model was trained on, if the page trained it
    driveModel(modelBytes);
  } catch (e) {
    showError(e.message, 'drive', $('drive'));
  }
});
$('drive-this').addEventListener('click', () => {
  try {
    driveModel(modelBytes, Number($('demo').value));
  } catch (e) {
    showError(e.message, 'drive this demo');
  }
});
// The first screen's three actions.
$('start-watch').addEventListener('click', () => $('pretrained').click());
$('start-train').addEventListener('click', () => {
  $('preset').value = 'web';
  $('iterations').value = '30';
  $('train-form').scrollIntoView({ block: 'nearest' });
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
  const hint = $('start-watch').nextElementSibling;
  const was = hint.textContent;
  hint.textContent = 'preparing the test demonstrations in the Worker (about 20 s)...';
  loadDemos(false, true).then(() => { hint.textContent = was; }, (e) => {
    hint.textContent = `the demonstrations could not be built: ${e.message}`;
    showError(e.message, 'demonstrations');
  });
}
