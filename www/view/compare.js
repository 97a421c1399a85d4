// Compare: two models drive the same demonstration at once, each in a simulator of its own (the
// recorded traffic is the same in both); the second is drawn as a ghost on the first's road.
// Each demonstration adds a paired badge, and a running tally says who did the expert's skill.
import { Agent, Simulator } from '../../pkg/triple_gail.js';
import { draw, SKILL_COLOURS } from '../render.js';
import { EGO } from '../palette.js';
import { core } from '../core.js';
import { $, view, camera, endReason, realisedSkill, orderFrom } from './state.js';
import { badge } from './drive.js';

/** Two models, `[{ name, bytes }, { name, bytes }]`, on the view's test demonstrations
 * (interleaved order, from demonstration `from` if given): the first on the road, the second as
 * its ghost. Throws (entering nothing) for a refused model file or without demonstrations. */
export function compareMode(models, from = null) {
  const order = orderFrom(from);
  const sides = [];
  try {
    for (const m of models) sides.push({ name: m.name, agent: Agent.load(m.bytes), sim: null, wins: 0 });
  } catch (e) {
    for (const s of sides) s.agent.free();
    throw e;
  }
  const c = { k: 0, index: -1, label: 0, trail: null, episodes: 0 };
  const begin = (k) => {
    const index = order[k % order.length];
    for (const side of sides) {
      side.sim.resetFromDemo(view.demos, index);
      Object.assign(side, { done: null, ok: false, driven: -1, startLane: side.sim.ego().lane });
    }
    view.road = view.sim.road();
    const d = view.demos.info(index);
    Object.assign(c, { k, index, label: d.label, trail: view.demos.track(index) });
    if (index < $('demo').options.length) $('demo').value = String(index); // the picker shows the demo driven
    $('demo-info').textContent = `comparing on ${d.split} demo #${index} (expert: ${d.skill})`;
  };
  // a model without a selector drives no label: its car and tag name no skill
  const colour = (side) => (side.agent.hasSelector || side.agent.isConditioned ? SKILL_COLOURS[Math.max(0, side.driven)] : EGO);
  const tag = (side) => `${side.name}${side.agent.isConditioned && side.driven >= 0 ? `: ${core.skills[side.driven]}` : ''}${side.done ? ' (done)' : ''}`;
  const finished = () => {
    c.episodes += 1;
    for (const s of sides) s.wins += s.ok ? 1 : 0;
    const line = `#${c.index}, expert ${core.skills[c.label]}: ${sides.map((s) => s.done).join('; ')}`;
    $('compare-info').textContent = line;
    badge(null, line);
    $('outcome-tally').textContent = `compare, ${c.episodes} demonstrations: the expert's skill done and arrived by `
      + sides.map((s) => `${s.name} ${s.wins}`).join(', ')
      + (sides[0].wins === sides[1].wins ? ' (level)' : ` (${sides[0].wins > sides[1].wins ? sides[0].name : sides[1].name} ahead)`);
  };
  return {
    name: 'compare',
    start() {
      sides.forEach((s, i) => { s.sim = i === 0 ? view.sim : new Simulator(); });
      $('compare-info').textContent = `${sides[0].name} drives the car, ${sides[1].name} its ghost`;
      begin(0);
    },
    step() {
      let info = null;
      for (const side of sides) {
        if (side.done) continue;
        const s = side.agent.step(side.sim);
        side.driven = s.driven;
        info = side.sim.step(s.action);
        if (info.done) {
          const realised = realisedSkill(side.sim, side.startLane);
          side.ok = info.success && realised === c.label;
          side.done = `${side.ok ? '✓' : '✗'} ${side.name}: `
            + `${realised == null ? 'no single lane change' : core.skills[realised]}, ${endReason(info)}`;
        }
      }
      view.stepsThisSecond += 1;
      if (sides.every((s) => s.done)) {
        view.episodes += 1;
        finished();
        begin(c.k + 1);
      }
      return info ?? { done: false };
    },
    render(ctx) {
      const [a, b] = sides;
      draw(ctx, view.road, view.sim.vehicles(), { ...camera(), egoColour: colour(a), trail: c.trail,
        trailColour: SKILL_COLOURS[c.label], tag: tag(a),
        ghosts: [{ cars: b.sim.vehicles(), colour: colour(b), tag: `${tag(b)} (ghost)` }] });
    },
    leave() {
      for (const side of sides) {
        side.agent.free();
        if (side.sim && side.sim !== view.sim) side.sim.free();
      }
      $('compare-info').textContent = '';
    },
  };
}
