// The simulation view: the wasm simulator stepped by a requestAnimationFrame loop at the chosen
// speed (pause, single step, real time, 4x, 20x, a no-draw turbo) and drawn by render.js, in one
// mode at a time (mode.js): live traffic, a demonstration's replay, a model driving the test
// demonstrations (drive.js), two models compared (compare.js), driving yourself and recording
// (keyboard.js). main.js wires the rest of the page to it through the exports at the end.
import { showError, download } from '../ui.js';
import { $, view } from './state.js';
import { hudNumbers } from './hud.js';
import { enter, modeName, trafficMode, replayMode } from './mode.js';
import { driveMode } from './drive.js';
import { compareMode } from './compare.js';
import { keyboardMode, isRecording, startRecording, stopRecording, recordedDrive } from './keyboard.js';

export { $, recordedDrive };
export { interleaved } from './state.js';
export { setCommandMeasure } from './drive.js';

const canvas = $('road');
const ctx = canvas.getContext('2d');
let playing = true;
let carry = 0;
let lastFrame = performance.now();
let lastRate = performance.now();
// Where driving yourself gets the model whose selector reads the driver (main.js sets it).
let modelSource = () => null;

function render() {
  view.mode.render(ctx);
  hudNumbers();
}

function advance(now) {
  const elapsed = Math.min(0.25, (now - lastFrame) / 1000);
  lastFrame = now;
  const turbo = $('speed').value === 'turbo';
  if (playing && turbo) {
    // as many steps as fit in 12 ms of this frame, drawing nothing but the HUD's counters
    const until = performance.now() + 12;
    while (performance.now() < until) view.mode.step();
    $('hud-episodes').textContent = String(view.episodes);
  } else if (playing) {
    carry += elapsed * Number($('speed').value) / 0.1;
    let n = Math.floor(carry);
    carry -= n;
    while (n-- > 0) view.mode.step();
  }
  if (!(playing && turbo)) render();
}

// An exception in a frame is reported (once while it repeats) and the view falls back to live
// traffic; the loop keeps running whatever happens.
let lastError = null;
function frame(now) {
  requestAnimationFrame(frame);
  try {
    advance(now);
    lastError = null;
  } catch (e) {
    const message = e?.message ?? String(e);
    if (message !== lastError) showError(message, `the view (${modeName()})`);
    lastError = message;
    try { enter(trafficMode()); } catch (again) { showError(again?.message ?? String(again), 'the view (live traffic)'); }
  }
  if (now - lastRate > 1000) {
    $('hud-sps').textContent = String(Math.round(view.stepsThisSecond * 1000 / (now - lastRate)));
    view.stepsThisSecond = 0;
    lastRate = now;
  }
}

/** Enter a mode from a control, the error beside the control if it is refused. */
function from(control, make) {
  try {
    enter(make());
    return true;
  } catch (e) {
    showError(e.message, control.id, control);
    return false;
  }
}

$('step').addEventListener('click', () => {
  if (playing) $('play').click();
  view.mode.step();
  render();
});
$('play').addEventListener('click', () => {
  playing = !playing;
  $('play').textContent = playing ? 'Pause' : 'Play';
  $('play').setAttribute('aria-pressed', String(playing));
});
// Reset: a fresh episode of live traffic (of driving yourself, while it is on), the count from 0.
$('reset').addEventListener('click', () => {
  view.episodes = 0;
  from($('reset'), () => (modeName() === 'keyboard' ? keyboardMode(modelSource()) : trafficMode()));
  render();
});
$('replay').addEventListener('click', () => from($('replay'), () => replayMode(Number($('demo').value))));
$('demo').addEventListener('change', () => from($('demo'), () => replayMode(Number($('demo').value))));
$('traffic').addEventListener('click', () => from($('traffic'), trafficMode));
$('density').addEventListener('input', () => { $('density-out').textContent = $('density').value; });
// Density is live traffic's: a replayed or model-driven demonstration keeps its recorded scene,
// and your own drive takes it from its next episode.
$('density').addEventListener('change', () => {
  if (modeName() === 'traffic') { from($('density'), trafficMode); return; }
  $('density-out').title = modeName() === 'keyboard' ? 'applies from your next episode'
    : 'applies to live traffic; the demonstration keeps its recorded traffic';
});
$('drive-keyboard').addEventListener('click', () => {
  from($('drive-keyboard'), () => (modeName() === 'keyboard' ? trafficMode() : keyboardMode(modelSource())));
});
$('record').addEventListener('click', () => {
  if (isRecording()) { stopRecording(); return; }
  if (modeName() !== 'keyboard' && !from($('record'), () => keyboardMode(modelSource()))) return;
  startRecording();
});
$('export-csv').addEventListener('click', () => download(new TextEncoder().encode(recordedDrive()), 'my-drive.csv'));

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
  enter(trafficMode());
  requestAnimationFrame(frame);
}
/** The demonstrations the picker replays and a model drives (a DemoSet), or null. */
export const viewDemos = () => view.demos;
/** Use `set` for replay and model driving; `names`, for a part of the benchmark (the shipped
 * first-drive set), gives each of its demonstrations' index in the whole. */
export function setViewDemos(set, names = null) {
  view.demos = set;
  view.names = names;
}
/** Let the model in `bytes` drive the ego through the test demonstrations, one after another
 * in interleaved order, from demonstration `from` (any split) if given. Throws for a refused
 * model file (the view goes on as it was). */
export function driveModel(bytes, start = null) {
  enter(driveMode(bytes, start));
  canvas.scrollIntoView({ block: 'nearest' }); // the road in view, wherever the click was
}
/** Two models, `[{ name, bytes }, { name, bytes }]`, drive the same test demonstrations at once
 * (interleaved order, from demonstration `from` if given): the first on the road, the second as
 * its ghost, and each one's outcome after every demonstration. */
export function compareModels(models, start = null) {
  enter(compareMode(models, start));
  canvas.scrollIntoView({ block: 'nearest' });
}
