// Canvas drawing of the road and the vehicles: a camera that follows the ego (metres across the
// view set by the zoom), an overview inset of the whole road, fading trails, and the ego's tag.
import { SKILL_COLOURS, EGO, TRAFFIC, REPLAYED, BRAKING, CHANGING, ASPHALT, VERGE } from './palette.js';

export { SKILL_COLOURS };
import { core, field } from './core.js';

/** The vehicle buffer's layout and flag bits, from the core. */
function carLayout() {
  const f = core.vehicleFields;
  return { stride: f.length, flags: field(f, 'flags'), bits: core.vehicleFlags };
}

function roadPath(ctx, road, X, Y, sx, ly) {
  ctx.fillStyle = ASPHALT;
  const through = road.lanes - 1; // the last lane is the on-ramp
  ctx.fillRect(X(0), Y(0), road.lengthM * sx, through * road.laneWidthM * ly);
  ctx.fillRect(X(0), Y(through * road.laneWidthM), road.rampEndM * sx, road.laneWidthM * ly);
}

function egoOf(cars) {
  const { stride, flags, bits } = carLayout();
  const [fx, fy] = [field(core.vehicleFields, 'x'), field(core.vehicleFields, 'y')];
  for (let k = 0; k + stride <= cars.length; k += stride) if (cars[k + flags] & bits.ego) return [cars[k + fx], cars[k + fy]];
  return null;
}

/**
 * Draw `road` ({laneWidthM, lengthM, rampEndM, lanes}) and `cars` (`Simulator.vehicles()`, laid out
 * as `core.vehicleFields` says). Options:
 * `viewM` (metres of road across the main view; the whole road if absent or larger), `egoColour`,
 * `trail` (x, y pairs) and `trailColour`, `tag` (text over the ego), `ghosts` (`[{ cars, colour,
 * tag }]`: the egos of other simulators of the same scene, drawn translucent with their tag below).
 */
export function draw(ctx, road, cars, opts = {}) {
  const { width, height } = ctx.canvas;
  // backing-store pixels per CSS pixel (2 on a doubled screen): text keeps its CSS size
  const px = ctx.canvas.clientWidth > 0 ? width / ctx.canvas.clientWidth : 1;
  ctx.fillStyle = VERGE;
  ctx.fillRect(0, 0, width, height);
  const inset = 28; // the overview strip at the top
  const margin = 8;
  const roadW = road.lanes * road.laneWidthM;
  const ego = egoOf(cars);
  const viewM = Math.min(opts.viewM ?? road.lengthM, road.lengthM);
  let x0 = 0;
  if (ego && viewM < road.lengthM) x0 = Math.max(0, Math.min(road.lengthM - viewM, ego[0] - viewM / 3));
  const sx = (width - 2 * margin) / viewM;
  const ly = (height - inset - 2 * margin) / roadW;
  const X = (x) => margin + (x - x0) * sx;
  const Y = (y) => inset + margin + y * ly;
  ctx.save();
  ctx.beginPath();
  ctx.rect(0, inset, width, height - inset);
  ctx.clip();
  roadPath(ctx, road, X, Y, sx, ly);
  ctx.strokeStyle = '#e8e8e8';
  ctx.lineWidth = 1;
  for (let l = 1; l < road.lanes; l++) {
    const end = l === road.lanes - 1 ? road.rampEndM : road.lengthM;
    ctx.setLineDash(l === road.lanes - 1 ? [2, 6] : [8, 10]);
    ctx.beginPath();
    ctx.moveTo(X(0), Y(l * road.laneWidthM));
    ctx.lineTo(X(end), Y(l * road.laneWidthM));
    ctx.stroke();
  }
  ctx.setLineDash([]);
  ctx.strokeStyle = '#ffffff';
  ctx.lineWidth = 2;
  ctx.strokeRect(X(0), Y(0), road.lengthM * sx, (road.lanes - 1) * road.laneWidthM * ly); // the through lanes' edges
  // the trail fades from old (transparent) to recent (opaque)
  const trail = opts.trail;
  if (trail && trail.length > 3) {
    const n = trail.length / 2;
    ctx.lineWidth = 2;
    ctx.strokeStyle = opts.trailColour || EGO;
    for (let k = 1; k < n; k++) {
      ctx.globalAlpha = 0.15 + 0.85 * (k / n);
      ctx.beginPath();
      ctx.moveTo(X(trail[2 * k - 2]), Y(trail[2 * k - 1]));
      ctx.lineTo(X(trail[2 * k]), Y(trail[2 * k + 1]));
      ctx.stroke();
    }
    ctx.globalAlpha = 1;
  }
  const { stride, bits } = carLayout();
  const [fx, fy, fh, fl, fw, ff] = ['x', 'y', 'heading', 'length', 'width', 'flags'].map((n) => field(core.vehicleFields, n));
  for (let k = 0; k + stride <= cars.length; k += stride) {
    const [x, y, h, len, wid, flags] = [cars[k + fx], cars[k + fy], cars[k + fh], cars[k + fl], cars[k + fw], cars[k + ff]];
    if (X(x) < -50 || X(x) > width + 50) continue;
    ctx.save();
    ctx.translate(X(x), Y(y));
    ctx.scale(sx, ly);
    ctx.rotate(h);
    const isEgo = flags & bits.ego;
    ctx.fillStyle = isEgo ? (opts.egoColour || EGO) : flags & bits.replayed ? REPLAYED : TRAFFIC;
    ctx.fillRect(-len / 2, -wid / 2, len, wid);
    if (flags & bits.braking) { ctx.fillStyle = BRAKING; ctx.fillRect(-len / 2, -wid / 2, Math.min(0.8, len / 4), wid); }
    if ((flags & bits.changingLane) || isEgo) {
      ctx.lineWidth = 0.35;
      ctx.strokeStyle = isEgo ? '#ffffff' : CHANGING;
      ctx.strokeRect(-len / 2, -wid / 2, len, wid);
    }
    ctx.restore();
    if (isEgo && opts.tag) {
      ctx.font = `bold ${Math.round(12 * px)}px sans-serif`;
      ctx.fillStyle = '#ffffff';
      ctx.fillText(opts.tag, X(x) - 10 * px, Y(y) - wid * ly / 2 - 4 * px);
    }
  }
  // ghosts: the egos of other simulators of the same scene (`{ cars, colour, tag }`), translucent
  for (const g of opts.ghosts ?? []) {
    for (let k = 0; k + stride <= g.cars.length; k += stride) {
      if (!(g.cars[k + ff] & bits.ego)) continue;
      const [x, y, h, len, wid] = [g.cars[k + fx], g.cars[k + fy], g.cars[k + fh], g.cars[k + fl], g.cars[k + fw]];
      ctx.save();
      ctx.translate(X(x), Y(y));
      ctx.scale(sx, ly);
      ctx.rotate(h);
      ctx.globalAlpha = 0.55;
      ctx.fillStyle = g.colour;
      ctx.fillRect(-len / 2, -wid / 2, len, wid);
      ctx.globalAlpha = 1;
      ctx.setLineDash([0.6, 0.4]);
      ctx.lineWidth = 0.3;
      ctx.strokeStyle = '#ffffff';
      ctx.strokeRect(-len / 2, -wid / 2, len, wid);
      ctx.restore();
      if (g.tag) {
        ctx.font = `${Math.round(12 * px)}px sans-serif`;
        ctx.fillStyle = '#ffffff';
        ctx.fillText(g.tag, X(x) - 10 * px, Y(y) + wid * ly / 2 + 13 * px);
      }
    }
  }
  ctx.restore();
  // overview inset: the whole road, the camera's window, the ego
  const osx = (width - 2 * margin) / road.lengthM;
  const oly = (inset - 8) / roadW;
  const OX = (x) => margin + x * osx;
  const OY = (y) => 4 + y * oly;
  roadPath(ctx, road, OX, OY, osx, oly);
  ctx.strokeStyle = '#ffffff';
  ctx.lineWidth = 1;
  ctx.strokeRect(OX(x0), 3, viewM * osx, inset - 6);
  ctx.fillStyle = TRAFFIC;
  for (let k = 0; k + stride <= cars.length; k += stride) ctx.fillRect(OX(cars[k + fx]) - 1, OY(cars[k + fy]) - 1, 2, 2);
  if (ego) { ctx.fillStyle = opts.egoColour || EGO; ctx.fillRect(OX(ego[0]) - 2, OY(ego[1]) - 2, 4, 4); }
}
