// The page: a requestAnimationFrame loop that steps the wasm simulator and draws it.
import init, { Simulator } from '../pkg/triple_gail.js';
import { draw } from './render.js';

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

function makeSim() {
  const seed = Math.max(0, Math.floor(Number($('seed').value) || 0));
  const density = Number($('density').value);
  if (sim) sim.free();
  sim = new Simulator({ seed, density });
  road = sim.road();
  episodes += 1;
}

function stepOnce() {
  const info = sim.step(sim.autopilotAction());
  stepsThisSecond += 1;
  if (info.done) {
    // next episode with the next seed
    $('seed').value = String(Number($('seed').value) + 1);
    makeSim();
  }
  return info;
}

function render() {
  draw(ctx, road, sim.vehicles());
  const obs = sim.observation();
  $('hud-time').textContent = sim.timeS.toFixed(1);
  $('hud-speed').textContent = (obs[0] * 30).toFixed(1);
  const lane = obs.slice(3, 10).indexOf(1) + 1;
  $('hud-lane').textContent = lane > 0 ? String(lane) : '-';
  $('hud-dist').textContent = sim.info().distanceM.toFixed(0);
  $('hud-cars').textContent = String(sim.vehicleCount);
  $('hud-episodes').textContent = String(episodes);
}

function frame(now) {
  const elapsed = Math.min(0.25, (now - lastFrame) / 1000);
  lastFrame = now;
  if (playing) {
    carry += elapsed * Number($('speed').value) / 0.1;
    let n = Math.floor(carry);
    carry -= n;
    while (n-- > 0) stepOnce();
  }
  render();
  if (now - lastRate > 1000) {
    $('hud-sps').textContent = String(Math.round(stepsThisSecond * 1000 / (now - lastRate)));
    stepsThisSecond = 0;
    lastRate = now;
  }
  requestAnimationFrame(frame);
}

$('play').addEventListener('click', () => {
  playing = !playing;
  $('play').textContent = playing ? 'Pause' : 'Play';
  $('play').setAttribute('aria-pressed', String(playing));
});
$('reset').addEventListener('click', () => { episodes = 0; makeSim(); render(); });
$('density').addEventListener('input', () => { $('density-out').textContent = $('density').value; });
$('density').addEventListener('change', () => { makeSim(); });

try {
  await init();
  makeSim();
  status.textContent = 'ready';
  requestAnimationFrame(frame);
} catch (e) {
  status.textContent = `error: ${e.message}`;
  console.error(e);
}
