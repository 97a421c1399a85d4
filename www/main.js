// The page: a requestAnimationFrame loop that steps the wasm simulator and draws it.
import init, { Simulator, DemoSet, Agent, variants } from '../pkg/triple_gail.js';
import { draw, SKILL_COLOURS } from './render.js';
import { initRts } from './rts.js';
import { Charts } from './charts.js';
import { catchAll, showError, download, keepModel, keptModel } from './ui.js';

catchAll();

const $ = (id) => document.getElementById(id);
const canvas = $('road');
const ctx = canvas.getContext('2d');
const status = $('status');

let sim = null;
let road = null;
let playing = true;
let episodes = 0;
let stepsThisSecond = 0;
let lastRate = performance.now();
let carry = 0;
let lastFrame = performance.now();
// Demo replay state: null while showing live traffic.
let demos = null;
let replay = null; // { index, actions, t, label, trail }
// Model driving state: null unless a trained model drives the ego through test demos.
let agent = null; // Agent loaded from the worker's model bytes
let drive = null; // { order, k, index, current, label, trail, probs }
const SKILL_NAMES = ['left', 'keep', 'right'];

function makeSim() {
  const seed = Math.max(0, Math.floor(Number($('seed').value) || 0));
  const density = Number($('density').value);
  if (sim) sim.free();
  sim = new Simulator({ seed, density });
  road = sim.road();
  episodes += 1;
}

function startReplay(index) {
  if (!sim) return;
  sim.resetFromDemo(demos, index);
  road = sim.road();
  const d = demos.info(index);
  replay = { index, actions: demos.actions(index), t: 0, label: d.label, trail: demos.track(index) };
  $('demo-info').textContent = `${d.skill} (${d.split}), vehicle ${d.vehicle}, frame ${d.startFrame}`;
}

function startDrive(k) {
  const index = drive.order[k % drive.order.length];
  sim.resetFromDemo(demos, index);
  road = sim.road();
  const d = demos.info(index);
  Object.assign(drive, { k, index, current: -1, label: d.label, trail: demos.track(index), probs: null });
  $('demo-info').textContent = `model driving test demo #${index} (expert: ${d.skill})`;
}

function driveStep() {
  // the agent follows the episode and applies the deployment rule (hysteresis) itself
  const d = agent.step(sim);
  drive.current = d.label;
  drive.probs = d.probabilities;
  const info = sim.step(d.action);
  stepsThisSecond += 1;
  if (info.done) { episodes += 1; startDrive(drive.k + 1); }
  return info;
}

// Keyboard driving: arrows or WASD give the ego's action in live traffic; a loaded model's
// selector says which skill it thinks the driver is doing.
let keyboard = false;
const keys = new Set();
const KEYMAP = { ArrowUp: 'up', KeyW: 'up', ArrowDown: 'down', KeyS: 'down', ArrowLeft: 'left', KeyA: 'left', ArrowRight: 'right', KeyD: 'right' };
let watcher = null; // Agent reading the driver's skill
function keyboardStep() {
  const ego = sim.ego();
  const accel = keys.has('up') ? 2.5 : keys.has('down') ? -5 : 0;
  const turn = (keys.has('right') ? 1 : 0) - (keys.has('left') ? 1 : 0);
  // steering returns to the road's direction when no arrow is held
  const steer = Math.max(-0.5, Math.min(0.5, 0.04 * turn - 0.8 * ego.heading));
  if (watcher) {
    const d = watcher.step(sim);
    $('hud-skill').textContent = watcher.hasSelector
      ? `${SKILL_NAMES[d.label]} (${[...d.probabilities].map((x) => x.toFixed(2)).join(' / ')})` : 'none (no selector)';
    skillBars(watcher.hasSelector ? d.probabilities : null);
  }
  const info = sim.step(new Float32Array([accel, steer]));
  stepsThisSecond += 1;
  if (recording) $('record-info').textContent = `recording: ${sim.recordedFrames} frames`;
  if (info.done) {
    if (recording) stopRecording(); // keep the drive before the next episode replaces it
    episodes += 1;
    makeSim();
  }
  return info;
}

// Recording a drive: every vehicle and the ego, exported as NGSIM CSV or sent to the Worker's
// labelling pipeline like an uploaded file.
let recording = false;
let recordedCsv = null;
function stopRecording() {
  recordedCsv = sim.recordingCsv();
  recording = false;
  $('record').textContent = 'Record';
  $('record').setAttribute('aria-pressed', 'false');
  $('export-csv').disabled = false;
  $('record-to-demos').disabled = false;
  $('record-info').textContent = `recorded ${sim.recordedFrames} frames (${recordedCsv.length} bytes of NGSIM CSV)`;
}
$('record').addEventListener('click', () => {
  if (recording) { stopRecording(); return; }
  if (!keyboard) $('drive-keyboard').click();
  sim.startRecording();
  recording = true;
  $('record').textContent = 'Stop recording';
  $('record').setAttribute('aria-pressed', 'true');
});
$('export-csv').addEventListener('click', () => download(new TextEncoder().encode(recordedCsv), 'my-drive.csv'));
$('record-to-demos').addEventListener('click', () => {
  $('ngsim-summary').textContent = 'labelling the recorded drive in the Worker...';
  getWorker().postMessage({ type: 'ngsim', text: recordedCsv, location: 'synthetic-i80', name: 'my-drive.csv' });
});

function stepOnce() {
  if (keyboard) return keyboardStep();
  if (drive) return driveStep();
  if (replay) {
    const t = replay.t;
    const info = sim.step(replay.actions.subarray(2 * t, 2 * t + 2));
    replay.t += 1;
    stepsThisSecond += 1;
    if (info.done) startReplay(replay.index); // loop the demonstration
    return info;
  }
  const info = sim.step(sim.autopilotAction());
  stepsThisSecond += 1;
  if (info.done) {
    // next episode with the next seed
    $('seed').value = String(Number($('seed').value) + 1);
    makeSim();
  }
  return info;
}

/** The selector's probabilities as three bars in the skill colours (empty without a selector). */
function skillBars(probs) {
  const el = $('skill-bars');
  if (!probs) { el.replaceChildren(); return; }
  el.replaceChildren(...[...probs].map((p, i) => {
    const b = document.createElement('span');
    b.className = 'skill-bar';
    b.title = `${SKILL_NAMES[i]} ${(100 * p).toFixed(0)}%`;
    b.style.height = `${Math.max(1, Math.round(18 * p))}px`;
    b.style.background = SKILL_COLOURS[i];
    return b;
  }));
}

/** The camera: metres of road across the view (the zoom), the whole road for 'all'. */
const view = () => ($('zoom').value === 'all' ? {} : { viewM: Number($('zoom').value) });

function render() {
  if (drive) {
    const c = SKILL_COLOURS[Math.max(0, drive.current)];
    draw(ctx, road, sim.vehicles(), { ...view(), egoColour: c, trail: drive.trail, trailColour: SKILL_COLOURS[drive.label], tag: drive.current >= 0 ? SKILL_NAMES[drive.current] : '' });
    const p = drive.probs ? ` (${[...drive.probs].map((x) => x.toFixed(2)).join(' / ')})` : '';
    skillBars(agent.hasSelector ? drive.probs : null);
    $('hud-skill').textContent = !agent.hasSelector ? 'none (no selector)'
      : drive.current >= 0 ? `${SKILL_NAMES[drive.current]}${p}` : '-';
  } else if (replay) draw(ctx, road, sim.vehicles(), { ...view(), egoColour: SKILL_COLOURS[replay.label], trail: replay.trail, trailColour: SKILL_COLOURS[replay.label], tag: `demo: ${SKILL_NAMES[replay.label]}` });
  else draw(ctx, road, sim.vehicles(), { ...view(), tag: keyboard ? 'you' : 'autopilot' });
  const ego = sim.ego();
  $('hud-time').textContent = sim.timeS.toFixed(1);
  $('hud-speed').textContent = ego.speed.toFixed(1);
  $('hud-lane').textContent = String(ego.lane);
  $('hud-dist').textContent = sim.info().distanceM.toFixed(0);
  $('hud-cars').textContent = String(sim.vehicleCount);
  $('hud-episodes').textContent = String(episodes);
}

function frame(now) {
  const elapsed = Math.min(0.25, (now - lastFrame) / 1000);
  lastFrame = now;
  const turbo = $('speed').value === 'turbo';
  if (playing && turbo) {
    // as many steps as fit in 12 ms of this frame, drawing nothing but the HUD's counters
    const until = performance.now() + 12;
    while (performance.now() < until) stepOnce();
    $('hud-episodes').textContent = String(episodes);
  } else if (playing) {
    carry += elapsed * Number($('speed').value) / 0.1;
    let n = Math.floor(carry);
    carry -= n;
    while (n-- > 0) stepOnce();
  }
  if (!(playing && turbo)) render();
  if (now - lastRate > 1000) {
    $('hud-sps').textContent = String(Math.round(stepsThisSecond * 1000 / (now - lastRate)));
    stepsThisSecond = 0;
    lastRate = now;
  }
  requestAnimationFrame(frame);
}

$('step').addEventListener('click', () => {
  if (playing) $('play').click();
  stepOnce();
  render();
});
$('play').addEventListener('click', () => {
  playing = !playing;
  $('play').textContent = playing ? 'Pause' : 'Play';
  $('play').setAttribute('aria-pressed', String(playing));
});
$('reset').addEventListener('click', () => { episodes = 0; replay = null; drive = null; makeSim(); render(); });
// The Worker builds the I-80 benchmark (about a second) and posts it as bytes; the page reads
// them back (DemoSet.fromBytes) and fills the demo picker.
let demosWanted = null; // { promise, resolve, reject } while the Worker builds the benchmark
function loadDemos() {
  if (demos) return Promise.resolve(demos);
  if (!demosWanted) {
    let resolve; let reject;
    const promise = new Promise((ok, fail) => { resolve = ok; reject = fail; });
    demosWanted = { promise, resolve, reject };
    status.textContent = 'building demonstrations in the Worker...';
    $('load-demos').disabled = true;
    getWorker().postMessage({ type: 'benchmark', options: { seed: 1 } });
  }
  return demosWanted.promise;
}
function benchmarkReady(m) {
  demos = DemoSet.fromBytes(m.bytes);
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
    $('load-demos').disabled = false;
  });
});
$('replay').addEventListener('click', () => { drive = null; startReplay(Number($('demo').value)); });
$('demo').addEventListener('change', () => { drive = null; startReplay(Number($('demo').value)); });
$('traffic').addEventListener('click', () => { replay = null; drive = null; $('demo-info').textContent = ''; makeSim(); });
$('density').addEventListener('input', () => { $('density-out').textContent = $('density').value; });
$('density').addEventListener('change', () => { makeSim(); });

let variantList = [];
let booted = false;
try {
  await init();
  variantList = variants();
  $('algorithm').replaceChildren(...variantList.map((v) => {
    const o = document.createElement('option');
    o.value = v.name;
    o.textContent = v.name;
    return o;
  }));
  $('algorithm').value = 'triple-gail';
  makeSim();
  initRts();
  requestAnimationFrame(frame);
  booted = true;
} catch (e) {
  status.textContent = `error: ${e.message}`;
  showError(e.message, 'start');
}

// Training runs in a module Worker so that the page keeps drawing.
let worker = null;
let modelBytes = null;
const charts = new Charts($('charts'));
const trainButtons = (busy) => {
  $('train').disabled = busy;
  $('stop').disabled = !busy;
  $('resume').disabled = busy || !worker;
};
let started = 0; let firstIt = 0;
function onWorker(e) {
  const m = e.data;
  if (m.type === 'ready') $('train-status').textContent = `training on ${m.demos} demos`;
  if (m.type === 'metrics') {
    const x = m.metrics;
    charts.push(x);
    const done = x.iteration - firstIt;
    const rate = done / ((performance.now() - started) / 1000);
    $('progress').max = m.total;
    $('progress').value = x.iteration;
    $('train-status').textContent = `iteration ${x.iteration}/${m.total}, ${rate.toFixed(2)} it/s, `
      + `${((m.total - x.iteration) / rate).toFixed(0)} s left; validation selection accuracy ${x.selectionAccuracy.toFixed(3)}`;
  }
  if (m.type === 'done') {
    const r = m.report;
    const acc = r.selectionAccuracy == null ? 'none (no selector)' : r.selectionAccuracy.toFixed(3);
    $('train-status').textContent = `done at iteration ${m.iteration}: test success ${r.successRate.toFixed(2)}, skill success `
      + `${r.skillSuccessRate.toFixed(2)}, selection accuracy ${acc}, mean distance ${r.meanDistanceM.toFixed(0)} m (${m.model.length} bytes)`;
    const rows = [['success', r.successRate], ['skill success', r.skillSuccessRate], ['selection accuracy', r.selectionAccuracy],
      ['mean distance (m)', r.meanDistanceM], ['collisions', r.collisionRate], ['episodes', r.episodes]];
    $('metrics-table').tBodies[0].replaceChildren(...rows.map(([k, v]) => {
      const tr = document.createElement('tr');
      tr.innerHTML = `<td>${k}</td><td>${v == null ? '-' : Number(v).toFixed(3)}</td>`;
      return tr;
    }));
    $('metrics-table').hidden = false;
    modelBytes = m.model;
    $('drive').disabled = false;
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
  if (m.type === 'error') {
    if (m.context === 'benchmark' && demosWanted) { demosWanted.reject(new Error(m.message)); demosWanted = null; return; }
    showError(m.message, m.context === 'ngsim' || m.context?.includes('.') ? m.context : 'training');
    if (m.context === 'train' || m.context === 'resume') { $('train-status').textContent = `error: ${m.message}`; trainButtons(false); }
    else $('ngsim-summary').textContent = m.context === 'pick' ? 'nothing kept (see the error panel)' : 'the file was refused (see the error panel)';
  }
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
  if (!worker) {
    worker = new Worker(new URL('./trainer-worker.js', import.meta.url), { type: 'module' });
    worker.onmessage = onWorker;
    worker.onerror = (e) => { showError(e.message, 'worker'); trainButtons(false); };
  }
  return worker;
}
$('ngsim-file').addEventListener('change', async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  $('ngsim-summary').textContent = `reading ${f.name} in the Worker...`;
  getWorker().postMessage({ type: 'ngsim', text: await f.text(), location: $('ngsim-location').value, name: f.name });
});
$('train').addEventListener('click', () => {
  getWorker();
  charts.reset();
  started = performance.now(); firstIt = 0;
  trainButtons(true);
  $('train-status').textContent = 'building demonstrations';
  const iterations = Math.max(1, Math.floor(Number($('iterations').value) || 1));
  const source = $('demo-source').value === 'uploaded' ? 'uploaded' : { seed: 1 };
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
    $('save-model').disabled = false;
    $('train-status').textContent = `loaded ${f.name} (${bytes.length} bytes)`;
    await keepModel(bytes, f.name);
  } catch (err) {
    showError(err.message, f.name);
  }
});
$('drive-keyboard').addEventListener('click', () => {
  keyboard = !keyboard;
  $('drive-keyboard').setAttribute('aria-pressed', String(keyboard));
  $('drive-keyboard').textContent = keyboard ? 'Stop driving' : 'Drive it yourself (arrows / WASD)';
  replay = null; drive = null;
  if (watcher) { watcher.free(); watcher = null; }
  if (keyboard) {
    makeSim();
    if (modelBytes) watcher = Agent.load(modelBytes);
    $('demo-info').textContent = modelBytes ? 'you drive; the model\'s selector reads your skill' : 'you drive (load or train a model to see its selector read your skill)';
    canvas.focus();
  } else $('demo-info').textContent = '';
});
window.addEventListener('keydown', (e) => {
  if (!keyboard || !KEYMAP[e.code]) return;
  keys.add(KEYMAP[e.code]);
  e.preventDefault();
});
window.addEventListener('keyup', (e) => { if (KEYMAP[e.code]) keys.delete(KEYMAP[e.code]); });

// A model trained by the documented command (www/models/README.md), so a visitor sees a good
// driver without training first.
$('pretrained').addEventListener('click', async () => {
  try {
    const r = await fetch(new URL('./models/triple-gail-web.bin', import.meta.url));
    if (!r.ok) throw new Error(`models/triple-gail-web.bin: HTTP ${r.status}`);
    modelBytes = new Uint8Array(await r.arrayBuffer());
    $('save-model').disabled = false;
    $('drive').disabled = false;
    $('train-status').textContent = `pretrained model (${modelBytes.length} bytes): Triple-GAIL, web preset, seed 1`;
    $('drive').click();
  } catch (e) {
    showError(e.message, 'pretrained model');
  }
});
$('drive').addEventListener('click', async () => {
  try {
    await loadDemos(); // the set the worker trained on
    if (agent) agent.free();
    agent = Agent.load(modelBytes);
    replay = null; keyboard = false;
    drive = { order: [...demos.indices('test')] };
    startDrive(0);
  } catch (e) {
    showError(e.message, 'drive');
  }
});

// The last model trained or loaded here survives a reload (IndexedDB); the page is ready after.
if (booted) {
  const kept = await keptModel().catch(() => null);
  if (kept) {
    try {
      Agent.load(kept.bytes).free();
      modelBytes = kept.bytes;
      $('drive').disabled = false;
      $('save-model').disabled = false;
      $('train-status').textContent = `restored the last model (${kept.label}, ${kept.bytes.length} bytes)`;
    } catch (e) {
      showError(e.message, 'the kept model');
    }
  }
  status.textContent = 'ready';
}
