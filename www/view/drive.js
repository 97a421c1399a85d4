// A model drives the ego through the test demonstrations, one after another: its selector's
// label (or a visitor's command) on the HUD, the strip chart of its probabilities, and a badge
// per episode with a running tally. A commanded episode is judged by the command.
import { Agent } from '../../pkg/triple_gail.js';
import { draw, SKILL_COLOURS } from '../render.js';
import { core } from '../core.js';
import { $, view, camera, endReason, realisedSkill, orderFrom, demoName } from './state.js';
import { skillBars, clearSkill } from './hud.js';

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
// What a command can be expected to do: the current model's commanded runs as the core measured
// them at the end of its training (on i80-intent), or null.
let measured = null;
/** The current model's commanded report (`EvalReport.commanded`), or null where none was made. */
export function setCommandMeasure(report) {
  measured = report ?? null;
}
const pct = (x) => (x == null ? '-' : `${(100 * x).toFixed(0)}%`);
/** The line beside the buttons: how often this model did what it was told, against the experts'. */
function measuredLine(usable) {
  if (!usable) return '';
  if (!measured) return 'how often it obeys is not measured for this model (the commanded runs need i80-intent)';
  const s = measured.success; const c = measured.ceiling;
  return `commanded from ${measured.starts} test starts, it did as told and arrived: `
    + core.skills.map((k) => `${k} ${pct(s[k])} (the experts' law ${pct(c[k])})`).join(', ')
    + '; a command against the situation often ends in a collision';
}
/** The command buttons usable only while a label-conditioned generator drives. */
function commandButtons(agent) {
  const usable = agent?.isConditioned === true;
  for (const id of COMMAND_IDS) $(id).disabled = !usable;
  if (!usable) setCommand(null);
  $('command-info').title = agent && !usable ? 'this model\'s generator takes no label (GAIL, BC)' : '';
  $('command-measured').textContent = measuredLine(usable);
}
const commandable = () => view.mode?.name === 'drive' && view.mode.agent.isConditioned;
COMMAND_IDS.forEach((id, i) => $(id).addEventListener('click', () => setCommand(command === i ? null : i)));
window.addEventListener('keydown', (e) => {
  if (!commandable() || e.target.matches?.('input, select, textarea')) return;
  const c = { Digit1: 0, Digit2: 1, Digit3: 2, Digit0: null }[e.code];
  if (c !== undefined) setCommand(c);
});

// Outcomes of the model's episodes: a badge per episode and a running tally, over every drive
// of the page's session.
const tally = { episodes: 0, skill: 0, arrived: 0, collided: 0, offRoad: 0, timeLimit: 0, commanded: 0, obeyed: 0 };
/** What an episode's ego did, in words. */
const didWords = (realised) => (realised == null ? 'no single lane change' : realised === 1 ? 'stayed in lane' : `changed ${core.skills[realised]}`);
/** A badge at the top of the outcome list (the last 8 kept), and the same line for screen
 * readers: a tick or a cross for `ok` true or false, neither for null (a pair of outcomes). */
export function badge(ok, text) {
  const li = document.createElement('li');
  li.className = ok == null ? 'badge pair' : ok ? 'badge ok' : 'badge miss';
  li.textContent = ok == null ? text : `${ok ? '✓' : '✗'} ${text}`;
  const list = $('outcome-list');
  list.prepend(li);
  while (list.children.length > 8) list.lastChild.remove();
  $('outcome-last').textContent = `last episode: ${text}`;
}
function outcome(d, info) {
  const realised = realisedSkill(view.sim, d.startLane);
  const safe = !info.collided && !info.offRoad;
  tally.episodes += 1;
  tally.arrived += info.success ? 1 : 0;
  tally.collided += info.collided ? 1 : 0;
  tally.offRoad += info.offRoad ? 1 : 0;
  tally.timeLimit += !info.success && safe ? 1 : 0;
  if (d.told != null) {
    // judged by what the model was told (its last command of the episode), not by the expert
    const obeyed = safe && realised === d.told;
    tally.commanded += 1;
    tally.obeyed += obeyed ? 1 : 0;
    badge(obeyed, `#${d.name}: told ${core.skills[d.told]} (expert ${core.skills[d.label]}): ${didWords(realised)}, ${endReason(info)}`);
  } else {
    const skill = info.success && realised === d.label;
    tally.skill += skill ? 1 : 0;
    badge(skill, `#${d.name}: expert ${core.skills[d.label]}, model ${didWords(realised)}, ${endReason(info)}`);
  }
  const pct = (x, n) => `${x} (${(100 * x / Math.max(1, n)).toFixed(0)}%)`;
  const own = tally.episodes - tally.commanded;
  $('outcome-tally').textContent = `${tally.episodes} episodes; `
    + (own ? `on its own, the expert's skill done and arrived ${pct(tally.skill, own)} of ${own}; ` : '')
    + (tally.commanded ? `commanded, obeyed without a collision ${pct(tally.obeyed, tally.commanded)} of ${tally.commanded}; ` : '')
    + `arrived ${pct(tally.arrived, tally.episodes)}; collisions ${tally.collided}, off the road ${tally.offRoad}, time limit ${tally.timeLimit}`;
}

// The strip chart: the selector's probabilities at every step of the model's episode, against
// the expert's label and the label the generator drove with.
const strip = $('strip-chart');
function drawStrip(d) {
  const c = strip.getContext('2d');
  const { width: w, height: h } = strip;
  c.fillStyle = '#fff';
  c.fillRect(0, 0, w, h);
  const hist = d.history;
  const n = Math.max(d.horizon, hist.length, 1);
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
  c.fillStyle = SKILL_COLOURS[d.label];
  c.fillRect(px(0), h - band, px(n) - px(0), band - 1);
}

/** The model in `bytes` drives the ego through the test demonstrations in interleaved order,
 * from demonstration `from` (any split) if given. Throws (and enters nothing) for a refused
 * model file or before the demonstrations exist. When the view's set is replaced while it
 * drives (the benchmark arriving after the shipped first-drive set, which is its first test
 * demonstrations in the same order), the next episode is the next of the new set's order. */
export function driveMode(bytes, from = null) {
  let set = view.demos;
  let order = orderFrom(from);
  const agent = Agent.load(bytes);
  const holdSteps = agent.hysteresisSteps; // read once: render runs every frame
  const d = { k: 0, index: -1, name: -1, label: 0 };
  const begin = (k) => {
    if (view.demos !== set) {
      set = view.demos;
      order = orderFrom(null);
    }
    const index = order[k % order.length];
    const { sim, demos } = view;
    sim.resetFromDemo(demos, index);
    view.road = sim.road();
    const info = demos.info(index);
    Object.assign(d, { k, index, name: demoName(index), current: -1, driven: -1, label: info.label, trail: demos.track(index), probs: null,
      startLane: sim.ego().lane, told: null, history: [], horizon: Math.ceil(1.5 * info.frames) });
    $('strip').hidden = !agent.hasSelector;
    if (!view.names && index < $('demo').options.length) $('demo').value = String(index); // the picker shows the demo driven
    $('demo-info').textContent = `model driving ${info.split} demo #${d.name} (expert: ${info.skill})`;
  };
  return {
    name: 'drive',
    agent,
    start() {
      begin(0);
      commandButtons(agent);
    },
    step() {
      // the agent follows the episode and applies the deployment rule (hysteresis) itself
      const s = agent.step(view.sim, command ?? undefined);
      d.current = s.label;
      d.driven = s.driven;
      d.probs = s.probabilities;
      if (agent.hasSelector) d.history.push({ p: [...s.probabilities], driven: s.driven });
      if (command != null) d.told = command;
      const info = view.sim.step(s.action);
      view.stepsThisSecond += 1;
      if (info.done) { view.episodes += 1; outcome(d, info); begin(d.k + 1); }
      return info;
    },
    render(ctx) {
      if (agent.hasSelector) drawStrip(d);
      const told = command != null && d.driven >= 0;
      const tag = d.driven < 0 ? '' : told ? `told ${core.skills[d.driven]}` : core.skills[d.driven];
      draw(ctx, view.road, view.sim.vehicles(), { ...camera(), egoColour: SKILL_COLOURS[Math.max(0, d.driven)], trail: d.trail,
        trailColour: SKILL_COLOURS[d.label], tag });
      const p = d.probs ? ` (${[...d.probs].map((x) => x.toFixed(2)).join(' / ')})` : '';
      skillBars(agent.hasSelector ? d.probs : null);
      // the deployment rule holds a label until the selector has preferred another for a few
      // steps, so the held label and the most likely one can differ for a moment: say so
      const likely = d.probs ? [...d.probs].indexOf(Math.max(...d.probs)) : d.current;
      const held = agent.hasSelector && d.current >= 0 && likely !== d.current
        ? `, held until ${core.skills[likely]} leads ${holdSteps} steps` : '';
      const own = !agent.hasSelector ? 'none (no selector)' : d.current >= 0 ? `${core.skills[d.current]}${p}${held}` : '-';
      $('hud-skill').textContent = told ? `told ${core.skills[d.driven]}; the selector's own: ${own}` : own;
    },
    leave() {
      agent.free();
      $('strip').hidden = true;
      clearSkill();
      commandButtons(null);
    },
  };
}
