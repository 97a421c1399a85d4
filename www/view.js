// The simulation view: the wasm simulator stepped by a requestAnimationFrame loop at the chosen
// speed (pause, single step, real time, 4x, 20x, a no-draw turbo), drawn by render.js; live
// traffic, demonstration replay, a model driving the test demonstrations, keyboard driving and
// recording. main.js wires the rest of the page to it through the exports at the end.
import { Simulator, Agent } from '../pkg/triple_gail.js';
import { draw, SKILL_COLOURS } from './render.js';
import { download } from './ui.js';
import { core } from './core.js';

export const $ = (id) => document.getElementById(id);
const canvas = $('road');
const ctx = canvas.getContext('2d');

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
      ? `${core.skills[d.label]} (${[...d.probabilities].map((x) => x.toFixed(2)).join(' / ')})` : 'none (no selector)';
    skillBars(watcher.hasSelector ? d.probabilities : null);
  }
  const info = sim.step(new Float32Array([accel, steer]));
  stepsThisSecond += 1;
  if (recording) $('record-info').textContent = `recording: ${sim.recordedFrames} frames`;
  if (info.done) {
    if (recording) stopRecording(endReason(info)); // keep the drive before the next episode replaces it
    makeSim(); // counts the new episode
  }
  return info;
}

// Recording a drive: every vehicle and the ego, exported as NGSIM CSV or sent to the Worker's
// labelling pipeline like an uploaded file.
let recording = false;
let recordedCsv = null;
function stopRecording(ended = null) {
  recordedCsv = sim.recordingCsv();
  recording = false;
  $('record').textContent = 'Record';
  $('record').setAttribute('aria-pressed', 'false');
  $('export-csv').disabled = false;
  $('record-to-demos').disabled = false;
  $('record-info').textContent = `recorded ${sim.recordedFrames} frames (${recordedCsv.length} bytes of NGSIM CSV)`
    + (ended ? `; the recording stopped because the episode ended: ${ended}` : '');
}
/** Why an episode ended, in words. */
function endReason(info) {
  if (info.collided) return 'a collision';
  if (info.offRoad) return 'the car left the road';
  if (info.success) return 'the end of the road';
  return 'the time limit';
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
    b.title = `${core.skills[i]} ${(100 * p).toFixed(0)}%`;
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
    draw(ctx, road, sim.vehicles(), { ...view(), egoColour: c, trail: drive.trail, trailColour: SKILL_COLOURS[drive.label], tag: drive.current >= 0 ? core.skills[drive.current] : '' });
    const p = drive.probs ? ` (${[...drive.probs].map((x) => x.toFixed(2)).join(' / ')})` : '';
    skillBars(agent.hasSelector ? drive.probs : null);
    $('hud-skill').textContent = !agent.hasSelector ? 'none (no selector)'
      : drive.current >= 0 ? `${core.skills[drive.current]}${p}` : '-';
  } else if (replay) draw(ctx, road, sim.vehicles(), { ...view(), egoColour: SKILL_COLOURS[replay.label], trail: replay.trail, trailColour: SKILL_COLOURS[replay.label], tag: `demo: ${core.skills[replay.label]}` });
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
/** Leave a model's drive: its skill readout and bars go with it. */
function endDrive() {
  drive = null;
  $('hud-skill').textContent = '-';
  skillBars(null);
}
$('reset').addEventListener('click', () => { episodes = 0; replay = null; endDrive(); makeSim(); render(); });
$('replay').addEventListener('click', () => { endDrive(); startReplay(Number($('demo').value)); });
$('demo').addEventListener('change', () => { endDrive(); startReplay(Number($('demo').value)); });
$('traffic').addEventListener('click', () => { replay = null; endDrive(); $('demo-info').textContent = ''; makeSim(); });
$('density').addEventListener('input', () => { $('density-out').textContent = $('density').value; });
// Density is live traffic's: a replayed or model-driven demonstration keeps its recorded scene.
$('density').addEventListener('change', () => {
  if (replay || drive) {
    $('density-out').title = 'applies to live traffic; the demonstration keeps its recorded traffic';
    return;
  }
  makeSim();
});

// Where keyboard driving gets the model whose selector reads the driver (main.js sets it).
let modelSource = () => null;
$('drive-keyboard').addEventListener('click', () => {
  keyboard = !keyboard;
  $('drive-keyboard').setAttribute('aria-pressed', String(keyboard));
  $('drive-keyboard').textContent = keyboard ? 'Stop driving' : 'Drive it yourself (arrows / WASD)';
  replay = null; endDrive();
  if (watcher) { watcher.free(); watcher = null; }
  if (keyboard) {
    makeSim();
    if (modelSource()) watcher = Agent.load(modelSource());
    $('demo-info').textContent = modelSource() ? 'you drive; the model\'s selector reads your skill' : 'you drive (load or train a model to see its selector read your skill)';
    canvas.focus();
  } else $('demo-info').textContent = '';
});
window.addEventListener('keydown', (e) => {
  if (!keyboard || !KEYMAP[e.code]) return;
  keys.add(KEYMAP[e.code]);
  e.preventDefault();
});
window.addEventListener('keyup', (e) => { if (KEYMAP[e.code]) keys.delete(KEYMAP[e.code]); });

/** Start the loop with live traffic; `models` returns the current model's bytes (or null). */
export function startView(models) {
  modelSource = models;
  makeSim();
  requestAnimationFrame(frame);
}
/** The demonstrations the picker replays and a model drives (a DemoSet), or null. */
export function viewDemos() {
  return demos;
}
/** Use `set` for replay and model driving. */
export function setViewDemos(set) {
  demos = set;
}
/** Let the model in `bytes` drive the ego through the test demonstrations, one after another. */
export function driveModel(bytes) {
  if (agent) agent.free();
  agent = Agent.load(bytes);
  replay = null; keyboard = false;
  drive = { order: [...demos.indices('test')] };
  startDrive(0);
}
/** The last recorded drive as NGSIM CSV, or null. */
export function recordedDrive() {
  return recordedCsv;
}
