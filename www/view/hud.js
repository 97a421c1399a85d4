// The heads-up display beside the road: the selector's probabilities as bars, and the numbers
// of the episode on the road.
import { SKILL_COLOURS } from '../render.js';
import { core } from '../core.js';
import { $, view } from './state.js';

/** The selector's probabilities as three bars in the skill colours (empty without a selector). */
export function skillBars(probs) {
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

/** The HUD's skill readout and bars emptied (a mode without a model's selector). */
export function clearSkill() {
  $('hud-skill').textContent = '-';
  skillBars(null);
}

/** The episode's numbers: time, speed, lane, distance, cars and the episode count. */
export function hudNumbers() {
  const { sim } = view;
  const ego = sim.ego();
  $('hud-time').textContent = sim.timeS.toFixed(1);
  $('hud-speed').textContent = ego.speed.toFixed(1);
  $('hud-lane').textContent = String(ego.lane);
  $('hud-dist').textContent = sim.info().distanceM.toFixed(0);
  $('hud-cars').textContent = String(sim.vehicleCount);
  $('hud-episodes').textContent = String(view.episodes);
}
