// What every mode of the view shares: the simulator on the road, its road, the demonstrations,
// the active mode, and the counters the HUD shows; the rules the modes judge an episode by.
import { Simulator } from '../../pkg/triple_gail.js';
import { core } from '../core.js';

export const $ = (id) => document.getElementById(id);

/** The view's shared state. `mode` is the one active mode (see mode.js); the others hold
 * nothing while it runs. */
export const view = {
  sim: null,
  road: null,
  demos: null, // the DemoSet the picker replays and a model drives, or null
  names: null, // for a first-drive set, each demonstration's index in the full benchmark
  mode: null,
  episodes: 0, // episodes ended in the active mode, whoever drove (the HUD's count)
  stepsThisSecond: 0,
};

/** A fresh live-traffic simulator on the I-80 study area's road (whose recorded drives label
 * into demonstrations), from the seed and density inputs. */
export function makeSim() {
  const seed = Math.max(0, Math.floor(Number($('seed').value) || 0));
  const density = Number($('density').value);
  if (view.sim) view.sim.free();
  view.sim = new Simulator({ seed, density, road: core.i80Road });
  view.road = view.sim.road();
}

/** The number a demonstration of the view's set goes by: its index in the full benchmark (the
 * picker's), also while the view holds the shipped first-drive set. */
export const demoName = (i) => (view.names ? view.names[i] : i);

/** Why an episode ended, in words. */
export function endReason(info) {
  if (info.collided) return 'a collision';
  if (info.offRoad) return 'the car left the road';
  if (info.success) return 'the end of the road';
  return 'the time limit';
}

/** The skill an episode of simulator `s` from lane `startLane` did: 0 left, 1 keep, 2 right,
 * or undefined for more than one lane change (the core's realised label). */
export const realisedSkill = (s, startLane) => s.realisedLabel(startLane);

/** The demonstrations of `split` (test by default) with their skills interleaved (left, keep,
 * right, left, ...), so that a visitor sees every skill within the first minutes. */
export function interleaved(set, split = 'test') {
  const by = [[], [], []];
  for (const i of set.indices(split)) by[set.info(i).label].push(i);
  const out = [];
  for (let k = 0; k < Math.max(...by.map((b) => b.length)); k++) for (const b of by) if (k < b.length) out.push(b[k]);
  return out;
}

/** The interleaved test order of the view's demonstrations, starting from demonstration `from`
 * (any split) if given; a set without test demonstrations (a recorded drive) drives its
 * training demos. */
export function orderFrom(from) {
  if (!view.demos) throw new Error('no demonstrations yet: load them first');
  const order = interleaved(view.demos);
  if (order.length === 0) order.push(...interleaved(view.demos, 'train'));
  if (from == null) return order;
  const at = order.indexOf(from);
  return at >= 0 ? [...order.slice(at), ...order.slice(0, at)] : [from, ...order];
}

/** The camera: metres of road across the view (the zoom), the whole road for 'all'. */
export const camera = () => ($('zoom').value === 'all' ? {} : { viewM: Number($('zoom').value) });
