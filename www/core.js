// The core's names and layouts (the wasm package's `layout()`: skill, label and action names,
// the vehicle and unit buffers' fields, flag bits, lanes, the map's size, algorithms and the
// training form's ranges), read once after `init()` so that no module of the page copies them.
import { layout } from '../pkg/triple_gail.js';

/** The layout, once `loadCore()` has run. */
export let core = null;

/** Read the layout (call after the package's `init()`). */
export function loadCore() {
  core = layout();
  return core;
}

/** The field index of `name` in a buffer whose fields `fields` lists. */
export const field = (fields, name) => {
  const i = fields.indexOf(name);
  if (i < 0) throw new Error(`the core's layout has no field ${name}`);
  return i;
};
