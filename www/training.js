// The driving panel's training form: the run in the Worker (train, stop, resume), its progress
// (the bar, the ETA, the charts, and a compact line under "Train your own" in the first screen),
// its result (the metrics table, the executed skills on i80-intent) and the model it gives.
import { Trainer } from '../pkg/triple_gail.js';
import { $ } from './view/index.js';
import { Charts } from './charts.js';
import { core } from './core.js';
import { showError, clearError } from './ui.js';
import { pageWorker, workerStarted, handle, handleError } from './page-worker.js';
import { trainingOn } from './demos.js';
import { setModel } from './models.js';

let variantList = [];
const charts = new Charts($('charts'));
let algorithm = null; // the algorithm of the run the Worker's trainer holds
// The iteration the Worker's kept trainer stopped at (null before any run): Resume continues it
// only while it is short of the iterations the form asks for.
let keptAt = null;
let training = false;
let started = null; let firstIt = 0; // when and at which iteration the ETA's timing began

/** Whether a run is going on. */
export const isTraining = () => training;

// The run the Worker's trainer holds, as the form described it: Resume continues that run only
// while the form still describes it (another algorithm or seed is a new run: Train).
let keptRun = null;
const formRun = () => ({ algorithm: $('algorithm').value, preset: $('preset').value, seed: $('train-seed').value,
  omega: $('omega').value, source: $('demo-source').value });
const sameRun = () => keptRun != null && Object.entries(formRun()).every(([k, v]) => keptRun[k] === v);
const resumable = () => !training && workerStarted() && keptAt != null && sameRun()
  && keptAt < Math.floor(Number($('iterations').value) || 0);
const trainButtons = (busy) => {
  training = busy;
  $('train').disabled = busy;
  $('stop').disabled = !busy;
  $('resume').disabled = !resumable();
  $('resume').title = keptRun && !sameRun()
    ? `Resume continues the last run (${keptRun.algorithm}, seed ${keptRun.seed}, ${keptRun.preset}): the form now describes another one, which Train starts`
    : '';
};
for (const id of ['iterations', 'algorithm', 'preset', 'train-seed', 'omega', 'demo-source']) {
  $(id).addEventListener('input', () => trainButtons(training));
  $(id).addEventListener('change', () => trainButtons(training));
}

/** What is wrong with the form before the core sees it, in the form's words (null if nothing):
 * the seed and the iterations are whole numbers. */
function formProblem() {
  const whole = (id, what, min) => {
    const text = $(id).value.trim();
    const v = Number(text);
    return text === '' || !Number.isInteger(v) || v < min ? `${what} must be a whole number of at least ${min} (got "${text}")` : null;
  };
  return whole('train-seed', 'the seed', 0) ?? whole('iterations', 'the iterations', 1);
}

// The run's progress also under "Train your own" in the first screen, where the eyes are; at the
// end its result and a button that lets the model drive.
const startHint = $('start-train').nextElementSibling;
function startLine(text, done = false) {
  startHint.textContent = text;
  if (!done) return;
  const b = document.createElement('button');
  b.type = 'button';
  b.id = 'watch-trained';
  b.textContent = 'watch your model';
  b.addEventListener('click', () => $('drive').click());
  startHint.append(' ', b);
}

handle('ready', (m) => {
  // the ETA counts iterations, not the demonstrations' build before them
  started = null;
  $('train-status').textContent = `training on ${m.demos} demos`;
  startLine(`warm start (behaviour cloning) on ${m.demos} demos, then the iterations...`);
});
handle('references', (m) => charts.setReferences(m.references));
handle('metrics', (m) => {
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
});
handle('done', (m) => {
  const r = m.report;
  const acc = r.selectionAccuracy == null ? 'none (no selector)' : r.selectionAccuracy.toFixed(3);
  const on = m.split === 'train' ? 'success on the training demos (the set has no test demos)' : `${m.split} success`;
  setModel(m.model, algorithm, `done at iteration ${m.iteration}: ${on} ${r.successRate.toFixed(2)}, skill success `
    + `${r.skillSuccessRate.toFixed(2)}, selection accuracy ${acc}, mean distance ${r.meanDistanceM.toFixed(0)} m (${m.model.length} bytes)`,
  `${algorithm}, trained in the page`, r.commanded ?? null);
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
  startLine(`done: ${algorithm}, skill success ${(100 * r.skillSuccessRate).toFixed(0)}% on the ${m.split} demos`, true);
  keptAt = m.iteration;
  trainButtons(false);
});
handleError((context) => context === 'worker', (message) => { showError(message, 'worker'); trainButtons(false); });
handleError((context) => context === 'train' || context === 'resume', (message) => {
  showError(message, 'training', $('train'));
  $('train-status').textContent = `error: ${message}`;
  startLine(`training stopped by an error: ${message}`);
  trainButtons(false);
});

/** On i80-intent: the model's executed-skill frequencies beside the experts', as paired bars
 * (hidden for a report without modes). */
function skillFrequencies(f, tv) {
  const fig = $('skill-frequencies');
  fig.hidden = f == null;
  if (!f) return;
  const box = fig.querySelector('.freq-bars');
  const pct = (x) => `${(100 * x).toFixed(0)}%`;
  box.replaceChildren(...core.skills.map((skill, i) => {
    const row = document.createElement('div');
    row.className = 'freq-row';
    row.innerHTML = `<span class="freq-skill">${skill}</span>`
      + `<span class="freq-bar model" style="width:${(100 * f.agent[i]).toFixed(1)}%"></span> <span>model ${pct(f.agent[i])}</span>`
      + `<span class="freq-bar experts" style="width:${(100 * f.experts[i]).toFixed(1)}%"></span> <span>experts ${pct(f.experts[i])}</span>`;
    return row;
  }));
  box.setAttribute('aria-label', core.skills.map((s, i) => `${s}: model ${pct(f.agent[i])}, experts ${pct(f.experts[i])}`).join('; ')
    + (tv == null ? '' : `; modeTv ${tv.toFixed(3)}`));
}

/** The form's algorithms (the core's variants) and bounds (as the core validates them; an open
 * bound is one step inside). */
export function initTraining(ranges, variants) {
  variantList = variants;
  $('algorithm').replaceChildren(...variants.map((v) => {
    const o = document.createElement('option');
    o.value = v.name;
    o.textContent = v.name;
    return o;
  }));
  $('algorithm').value = 'triple-gail';
  // the driving benchmarks the core builds by name (the first is its default), then an upload
  const source = $('demo-source');
  source.prepend(...core.benchmarks.filter((b) => b.task === 'driving').map((b) => {
    const o = document.createElement('option');
    o.value = b.name;
    o.textContent = b.title;
    return o;
  }));
  source.value = core.benchmarks[0].name;
  const set = (id, range) => {
    const el = $(id);
    const step = Number(el.step) || 1;
    el.min = String(range.open ? range.min + step : range.min);
    el.max = String(range.open ? range.max - step : range.max);
  };
  set('iterations', ranges.iterations);
  set('omega', ranges.omega);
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
$('train').addEventListener('click', () => {
  // the form is checked by the core before any work starts
  const iterations = Math.floor(Number($('iterations').value));
  try {
    const problem = formProblem();
    if (problem) throw new Error(problem);
    Trainer.checkConfig({ ...trainConfig(), iterations });
    clearError($('train'));
  } catch (e) {
    $('train-status').textContent = 'not started: the form has an invalid value';
    showError(e.message, 'training form', $('train'));
    return;
  }
  charts.reset();
  started = null;
  trainButtons(true);
  algorithm = $('algorithm').value;
  keptRun = formRun();
  keptAt = null;
  $('train-status').textContent = 'building demonstrations';
  startLine(`${algorithm}: building the demonstrations in the Worker...`);
  const picked = $('demo-source').value;
  const source = picked === 'uploaded' ? 'uploaded' : { benchmark: picked, seed: 1 };
  trainingOn(picked);
  pageWorker().postMessage({ type: 'train', config: trainConfig(), demos: source, iterations });
});
$('stop').addEventListener('click', () => { if (workerStarted()) pageWorker().postMessage({ type: 'stop' }); });
$('resume').addEventListener('click', () => {
  const iterations = Math.max(1, Math.floor(Number($('iterations').value) || 1));
  started = performance.now(); firstIt = Number($('progress').value);
  trainButtons(true);
  pageWorker().postMessage({ type: 'resume', iterations });
});
