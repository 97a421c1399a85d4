// The one mode switch: every control that starts a view (live traffic, a replay, a model's
// drive, Compare, driving yourself) enters its mode here, which ends the one before (it stops
// and keeps a recording, frees its agents, clears its lines). A mode is an object
// `{ name, start(), step() -> info, render(ctx), leave(nextName) }`; this module also holds the
// two modes that need no model, live traffic and a demonstration's replay.
import { draw, SKILL_COLOURS } from '../render.js';
import { core } from '../core.js';
import { $, view, makeSim, camera } from './state.js';

/** End the active mode and start `next` (a mode object whose constructor did the work that can
 * fail, such as loading a model, so that a refused model leaves the old mode running). If
 * `next` fails to start, the view falls back to live traffic and the error is thrown on. */
export function enter(next) {
  const old = view.mode;
  view.mode = null;
  old?.leave(next.name);
  view.episodes = 0; // the HUD counts the new mode's episodes
  try {
    next.start();
    view.mode = next;
  } catch (e) {
    try { next.leave('traffic'); } catch { /* the error thrown below is the one to report */ }
    const traffic = trafficMode();
    traffic.start();
    view.mode = traffic;
    throw e;
  }
}

/** The name of the active mode ('traffic', 'replay', 'drive', 'compare', 'keyboard'). */
export const modeName = () => view.mode?.name ?? null;

/** Live traffic on a fresh simulator, the ego on the autopilot; each ended episode starts the
 * next with the next seed. */
export function trafficMode() {
  return {
    name: 'traffic',
    start() {
      makeSim();
      $('demo-info').textContent = '';
    },
    step() {
      const info = view.sim.step(view.sim.autopilotAction());
      view.stepsThisSecond += 1;
      if (info.done) {
        view.episodes += 1;
        $('seed').value = String(Number($('seed').value) + 1);
        makeSim();
      }
      return info;
    },
    render(ctx) {
      draw(ctx, view.road, view.sim.vehicles(), { ...camera(), tag: 'autopilot' });
    },
    leave() {},
  };
}

/** Demonstration `index` of the view's set replayed as recorded (its actions on its scene), in
 * a loop. */
export function replayMode(index) {
  const { demos } = view;
  if (!demos) throw new Error('no demonstrations yet: load them first');
  const d = demos.info(index);
  let t = 0;
  const actions = demos.actions(index);
  const trail = demos.track(index);
  const reset = () => {
    view.sim.resetFromDemo(demos, index);
    view.road = view.sim.road();
    t = 0;
  };
  return {
    name: 'replay',
    start() {
      reset();
      $('demo-info').textContent = `${d.skill} (${d.split}), vehicle ${d.vehicle}, frame ${d.startFrame}`;
    },
    step() {
      const info = view.sim.step(actions.subarray(2 * t, 2 * t + 2));
      t += 1;
      view.stepsThisSecond += 1;
      if (info.done) { view.episodes += 1; reset(); } // loop the demonstration
      return info;
    },
    render(ctx) {
      const colour = SKILL_COLOURS[d.label];
      draw(ctx, view.road, view.sim.vehicles(), { ...camera(), egoColour: colour, trail, trailColour: colour, tag: `demo: ${core.skills[d.label]}` });
    },
    leave() {},
  };
}
