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
  // live traffic on the I-80 study area's road, whose recorded drives label into demonstrations
  sim = new Simulator({ seed, density, road: core.i80Road });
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
  Object.assign(drive, { k, index, current: -1, driven: -1, label: d.label, trail: demos.track(index), probs: null,
    startLane: sim.ego().lane, told: false, history: [], horizon: Math.ceil(1.5 * d.frames) });
  $('strip').hidden = !agent.hasSelector;
  $('demo-info').textContent = `model driving ${d.split} demo #${index} (expert: ${d.skill})`;
}

// Commanding a skill: while a model drives, the generator is told left, keep or right instead
// of the selector's label (buttons or the keys 1, 2, 3; 0 or the pressed button again gives
// the choice back to the selector), and the HUD shows the selector's own choice beside.
let command = null;
const COMMAND_IDS = ['command-left', 'command-keep', 'command-right'];
function setCommand(c) {
  command = c;
  COMMAND_IDS.forEach((id, i) => $(id).setAttribute('aria-pressed', String(c === i)));
  $('command-info').textContent = c == null ? 'the selector chooses' : `you command ${core.skills[c]}`;
}
function commandButtons() {
  const usable = drive != null && agent?.isConditioned;
  for (const id of COMMAND_IDS) $(id).disabled = !usable;
  if (!usable) setCommand(null);
  $('command-info').title = drive && !agent?.isConditioned ? 'this model\'s generator takes no label (GAIL, BC)' : '';
}
COMMAND_IDS.forEach((id, i) => $(id).addEventListener('click', () => setCommand(command === i ? null : i)));
window.addEventListener('keydown', (e) => {
  if (keyboard || !drive || !agent?.isConditioned || e.target.matches?.('input, select, textarea')) return;
  const c = { Digit1: 0, Digit2: 1, Digit3: 2, Digit0: null }[e.code];
  if (c !== undefined) setCommand(c);
});

// Outcomes of the model's episodes: a badge per episode and a running tally.
const tally = { episodes: 0, skill: 0, arrived: 0, collided: 0, offRoad: 0, timeLimit: 0, commanded: 0 };
/** The skill an episode of `s` from lane `startLane` did: 0 left, 1 keep, 2 right, or
 * undefined for more than one lane change (the core's realised label). */
const realisedSkill = (s, startLane) => ({ '-1': 0, 0: 1, 1: 2 })[s.ego().lane - startLane];
/** The interleaved test order, starting from demonstration `from` (any split) if given. */
function orderFrom(from) {
  const order = interleaved(demos);
  // a set without test demonstrations (a recorded drive) drives its training demos
  if (order.length === 0) order.push(...interleaved(demos, 'train'));
  if (from == null) return order;
  const at = order.indexOf(from);
  return at >= 0 ? [...order.slice(at), ...order.slice(0, at)] : [from, ...order];
}
function outcome(info) {
  const realised = realisedSkill(sim, drive.startLane);
  const skill = info.success && realised === drive.label;
  tally.episodes += 1;
  tally.skill += skill ? 1 : 0;
  tally.arrived += info.success ? 1 : 0;
  tally.collided += info.collided ? 1 : 0;
  tally.offRoad += info.offRoad ? 1 : 0;
  tally.timeLimit += !info.success && !info.collided && !info.offRoad ? 1 : 0;
  tally.commanded += drive.told ? 1 : 0;
  const did = realised == null ? 'no single lane change' : core.skills[realised];
  const text = `#${drive.index}: expert ${core.skills[drive.label]}, model ${did}, ${endReason(info)}`
    + (drive.told ? ' (commanded)' : '');
  const badge = document.createElement('li');
  badge.className = skill ? 'badge ok' : 'badge miss';
  badge.textContent = `${skill ? '✓' : '✗'} ${text}`;
  const list = $('outcome-list');
  list.prepend(badge);
  while (list.children.length > 8) list.lastChild.remove();
  const pct = (x) => `${x} (${(100 * x / tally.episodes).toFixed(0)}%)`;
  $('outcome-tally').textContent = `${tally.episodes} episodes: the expert's skill done and arrived ${pct(tally.skill)}; `
    + `arrived ${pct(tally.arrived)}; collisions ${tally.collided}, off the road ${tally.offRoad}, time limit ${tally.timeLimit}`
    + (tally.commanded ? `; ${tally.commanded} with a command (not the model's own choice)` : '');
  $('outcome-last').textContent = `last episode: ${text}`;
}

// The strip chart: the selector's probabilities at every step of the model's episode, against
// the expert's label and the label the generator drove with.
const strip = $('strip-chart');
function drawStrip() {
  const c = strip.getContext('2d');
  const { width: w, height: h } = strip;
  c.fillStyle = '#fff';
  c.fillRect(0, 0, w, h);
  const hist = drive?.history ?? [];
  const n = Math.max(drive?.horizon ?? 1, hist.length, 1);
  const px = (t) => 4 + (t / n) * (w - 8);
  const top = 4; const band = 8; const ph = h - top - band - 10;
  const py = (p) => top + (1 - p) * ph;
  for (let k = 0; k < 3; k++) {
    c.strokeStyle = SKILL_COLOURS[k];
    c.lineWidth = 1.5;
    c.beginPath();
    hist.forEach((e, t) => (t === 0 ? c.moveTo(px(t), py(e.p[k])) : c.lineTo(px(t), py(e.p[k]))));
    c.stroke();
  }
  for (const [t, e] of hist.entries()) {
    c.fillStyle = SKILL_COLOURS[e.driven];
    c.fillRect(px(t), top + ph + 2, Math.max(1, px(1) - px(0)), 3);
  }
  if (drive) {
    c.fillStyle = SKILL_COLOURS[drive.label];
    c.fillRect(px(0), h - band, px(n) - px(0), band - 1);
  }
}

function driveStep() {
  // the agent follows the episode and applies the deployment rule (hysteresis) itself
  const d = agent.step(sim, command ?? undefined);
  drive.current = d.label;
  drive.driven = d.driven;
  drive.probs = d.probabilities;
  if (agent.hasSelector) drive.history.push({ p: [...d.probabilities], driven: d.driven });
  if (command != null) drive.told = true;
  const info = sim.step(d.action);
  stepsThisSecond += 1;
  if (info.done) { episodes += 1; outcome(info); startDrive(drive.k + 1); }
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

// Compare: two models drive the same demonstration at once, each in a simulator of its own
// (the recorded traffic is the same in both); the second is drawn as a ghost on the first's road.
let compare = null; // { sides: [{ name, agent, sim, done, driven }], order, k, index, label, trail }
function startCompare(k) {
  const index = compare.order[k % compare.order.length];
  for (const side of compare.sides) {
    side.sim.resetFromDemo(demos, index);
    Object.assign(side, { done: null, driven: -1, startLane: side.sim.ego().lane });
  }
  sim = compare.sides[0].sim;
  road = sim.road();
  const d = demos.info(index);
  Object.assign(compare, { k, index, label: d.label, trail: demos.track(index) });
  $('demo-info').textContent = `comparing on ${d.split} demo #${index} (expert: ${d.skill})`;
}
function compareStep() {
  let info = null;
  for (const side of compare.sides) {
    if (side.done) continue;
    const d = side.agent.step(side.sim);
    side.driven = d.driven;
    info = side.sim.step(d.action);
    if (info.done) {
      const realised = realisedSkill(side.sim, side.startLane);
      side.done = `${info.success && realised === compare.label ? '✓' : '✗'} ${side.name}: `
        + `${realised == null ? 'no single lane change' : core.skills[realised]}, ${endReason(info)}`;
    }
  }
  stepsThisSecond += 1;
  if (compare.sides.every((s) => s.done)) {
    $('compare-info').textContent = `#${compare.index}, expert ${core.skills[compare.label]}: `
      + compare.sides.map((s) => s.done).join('; ');
    episodes += 1;
    startCompare(compare.k + 1);
  }
  return info ?? { done: false };
}
function endCompare() {
  if (!compare) return;
  for (const side of compare.sides) { side.agent.free(); if (side.sim !== sim) side.sim.free(); }
  compare = null;
}

function stepOnce() {
  if (compare) return compareStep();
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
  el.replaceChildren(...[...probs].flatMap((p, i) => {
    const b = document.createElement('span');
    b.className = 'skill-bar';
    b.title = `${core.skills[i]} ${(100 * p).toFixed(0)}%`;
    b.style.height = `${Math.max(1, Math.round(18 * p))}px`;
    b.style.background = SKILL_COLOURS[i];
    const l = document.createElement('span');
    l.className = 'skill-bar-label';
    l.textContent = `${core.skills[i][0].toUpperCase()} ${(100 * p).toFixed(0)}`;
    return [b, l];
  }));
}

/** The camera: metres of road across the view (the zoom), the whole road for 'all'. */
const view = () => ($('zoom').value === 'all' ? {} : { viewM: Number($('zoom').value) });

function render() {
  if (compare) {
    const [a, b] = compare.sides;
    const tag = (side) => `${side.name}${side.driven >= 0 ? `: ${core.skills[side.driven]}` : ''}${side.done ? ' (done)' : ''}`;
    draw(ctx, road, sim.vehicles(), { ...view(), egoColour: SKILL_COLOURS[Math.max(0, a.driven)], trail: compare.trail,
      trailColour: SKILL_COLOURS[compare.label], tag: tag(a),
      ghosts: [{ cars: b.sim.vehicles(), colour: SKILL_COLOURS[Math.max(0, b.driven)], tag: `${tag(b)} (ghost)` }] });
  } else if (drive) {
    if (agent.hasSelector) drawStrip();
    const c = SKILL_COLOURS[Math.max(0, drive.driven)];
    const told = command != null && drive.driven >= 0;
    const tag = drive.driven < 0 ? '' : told ? `told ${core.skills[drive.driven]}` : core.skills[drive.driven];
    draw(ctx, road, sim.vehicles(), { ...view(), egoColour: c, trail: drive.trail, trailColour: SKILL_COLOURS[drive.label], tag });
    const p = drive.probs ? ` (${[...drive.probs].map((x) => x.toFixed(2)).join(' / ')})` : '';
    skillBars(agent.hasSelector ? drive.probs : null);
    const own = !agent.hasSelector ? 'none (no selector)'
      : drive.current >= 0 ? `${core.skills[drive.current]}${p}` : '-';
    $('hud-skill').textContent = told ? `told ${core.skills[drive.driven]}; the selector's own: ${own}` : own;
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
  endCompare();
  drive = null;
  $('strip').hidden = true;
  $('hud-skill').textContent = '-';
  skillBars(null);
  commandButtons();
}
$('reset').addEventListener('click', () => { episodes = 0; replay = null; endDrive(); makeSim(); render(); });
$('replay').addEventListener('click', () => { endDrive(); startReplay(Number($('demo').value)); });
$('demo').addEventListener('change', () => { endDrive(); startReplay(Number($('demo').value)); });
$('traffic').addEventListener('click', () => { replay = null; endDrive(); $('demo-info').textContent = ''; makeSim(); });
$('density').addEventListener('input', () => { $('density-out').textContent = $('density').value; });
// Density is live traffic's: a replayed or model-driven demonstration keeps its recorded scene.
$('density').addEventListener('change', () => {
  if (replay || drive || compare) {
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
  $('touch-pad').classList.toggle('on', keyboard);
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

// Touch driving: the on-screen pad holds a key while pressed.
for (const b of document.querySelectorAll('#touch-pad button')) {
  const key = b.dataset.key;
  b.addEventListener('pointerdown', (e) => { keys.add(key); b.setPointerCapture?.(e.pointerId); e.preventDefault(); });
  for (const up of ['pointerup', 'pointercancel', 'pointerleave']) b.addEventListener(up, () => keys.delete(key));
}

/** The canvas's pixels follow its box (a phone's narrow road stays readable, a wide one sharp). */
function fitCanvas() {
  const dpr = Math.min(2, window.devicePixelRatio || 1);
  const w = Math.round(canvas.clientWidth * dpr); const h = Math.round(canvas.clientHeight * dpr);
  if (w > 0 && h > 0 && (canvas.width !== w || canvas.height !== h)) { canvas.width = w; canvas.height = h; }
}

/** Start the loop with live traffic; `models` returns the current model's bytes (or null).
 * With `prefers-reduced-motion` the view starts paused (Play starts it). */
export function startView(models) {
  modelSource = models;
  fitCanvas();
  window.addEventListener('resize', fitCanvas);
  if (window.matchMedia?.('(max-width: 600px)').matches) $('zoom').value = '60';
  if (window.matchMedia?.('(prefers-reduced-motion: reduce)').matches && playing) $('play').click();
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
/** The demonstrations of `split` (test by default) with their skills interleaved (left, keep,
 * right, left, ...), so that a visitor sees every skill within the first minutes. */
export function interleaved(set, split = 'test') {
  const by = [[], [], []];
  for (const i of set.indices(split)) by[set.info(i).label].push(i);
  const out = [];
  for (let k = 0; k < Math.max(...by.map((b) => b.length)); k++) for (const b of by) if (k < b.length) out.push(b[k]);
  return out;
}
/** Let the model in `bytes` drive the ego through the test demonstrations, one after another
 * in interleaved order, from demonstration `from` (any split) if given. */
export function driveModel(bytes, from = null) {
  if (agent) agent.free();
  agent = Agent.load(bytes);
  if (keyboard) $('drive-keyboard').click();
  replay = null;
  drive = { order: orderFrom(from) };
  startDrive(0);
  commandButtons();
}
/** Two models, `[{ name, bytes }, { name, bytes }]`, drive the same test demonstrations at once
 * (interleaved order, from demonstration `from` if given): the first on the road, the second as
 * its ghost, and each one's outcome after every demonstration. */
export function compareModels(models, from = null) {
  if (keyboard) $('drive-keyboard').click();
  endDrive();
  replay = null;
  compare = {
    order: orderFrom(from),
    sides: models.map((m, i) => ({ name: m.name, agent: Agent.load(m.bytes), sim: i === 0 ? sim : new Simulator() })),
  };
  $('compare-info').textContent = `${models[0].name} drives the car, ${models[1].name} its ghost`;
  startCompare(0);
}

/** The last recorded drive as NGSIM CSV, or null. */
export function recordedDrive() {
  return recordedCsv;
}
