// Driving yourself: arrows or WASD (or the touch pad) give the ego's action in live traffic; a
// loaded model's selector reads which skill the driver is doing. Recording a drive (every
// vehicle and the ego, exported as NGSIM CSV or labelled into demonstrations) belongs to this
// mode: leaving it stops the recording and keeps what was recorded.
import { Agent } from '../../pkg/triple_gail.js';
import { draw } from '../render.js';
import { core } from '../core.js';
import { showError } from '../ui.js';
import { $, view, makeSim, camera, endReason } from './state.js';
import { skillBars, clearSkill } from './hud.js';

const keys = new Set();
const KEYMAP = { ArrowUp: 'up', KeyW: 'up', ArrowDown: 'down', KeyS: 'down', ArrowLeft: 'left', KeyA: 'left', ArrowRight: 'right', KeyD: 'right' };
const driving = () => view.mode?.name === 'keyboard';
window.addEventListener('keydown', (e) => {
  if (!driving() || !KEYMAP[e.code]) return;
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

// The recording: on while `recording`, of the simulator on the road (a new episode ends it).
let recording = false;
let recordedCsv = null;
/** Whether a drive is being recorded. */
export const isRecording = () => recording;
/** Start recording the drive on the road (driving yourself must be on). */
export function startRecording() {
  view.sim.startRecording();
  recording = true;
  $('record').textContent = 'Stop recording';
  $('record').setAttribute('aria-pressed', 'true');
}
/** Stop the recording and keep it (CSV export and labelling enabled); `why`, if given, says
 * why it stopped without being asked. */
export function stopRecording(why = null) {
  if (!recording) return;
  recording = false;
  $('record').textContent = 'Record';
  $('record').setAttribute('aria-pressed', 'false');
  recordedCsv = view.sim.recordingCsv();
  $('export-csv').disabled = false;
  $('record-to-demos').disabled = false;
  $('record-info').textContent = `recorded ${view.sim.recordedFrames} frames (${recordedCsv.length} bytes of NGSIM CSV)`
    + (why ? `; the recording stopped because ${why}` : '');
}
/** The last recorded drive as NGSIM CSV, or null. */
export const recordedDrive = () => recordedCsv;

/** Driving yourself in fresh live traffic; with model `bytes` (or null) its selector reads the
 * driver's skill (a model that cannot be loaded is reported, and the drive goes on without it). */
export function keyboardMode(bytes) {
  let watcher = null;
  if (bytes) {
    try { watcher = Agent.load(bytes); } catch (e) { showError(e.message, 'the model reading your skill'); }
  }
  const button = (on) => {
    $('drive-keyboard').setAttribute('aria-pressed', String(on));
    $('drive-keyboard').textContent = on ? 'Stop driving' : 'Drive it yourself (arrows / WASD)';
    $('touch-pad').classList.toggle('on', on);
  };
  return {
    name: 'keyboard',
    start() {
      makeSim();
      button(true);
      $('demo-info').textContent = watcher ? 'you drive; the model\'s selector reads your skill'
        : 'you drive (load or train a model to see its selector read your skill)';
      $('road').focus();
    },
    step() {
      const { sim } = view;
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
      view.stepsThisSecond += 1;
      if (recording) $('record-info').textContent = `recording: ${sim.recordedFrames} frames`;
      if (info.done) {
        // keep the drive before the next episode replaces it; a "Stop recording" click that
        // arrives just after must not start a new recording
        if (recording) {
          stopRecording(`the episode ended: ${endReason(info)}`);
          $('record').disabled = true;
          setTimeout(() => { $('record').disabled = false; }, 1000);
        }
        view.episodes += 1;
        makeSim();
      }
      return info;
    },
    render(ctx) {
      draw(ctx, view.road, view.sim.vehicles(), { ...camera(), tag: 'you' });
    },
    leave(next) {
      const words = { traffic: 'live traffic', replay: 'a replay', drive: 'the model\'s drive', compare: 'Compare', keyboard: 'a reset' };
      stopRecording(`you left driving yourself for ${words[next] ?? next}`);
      watcher?.free();
      keys.clear();
      button(false);
      clearSkill();
      $('demo-info').textContent = '';
    },
  };
}
