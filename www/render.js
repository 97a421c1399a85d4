// Canvas drawing of the road and the vehicles. Units in: metres; the view fits the road's length.

const FLAG_EGO = 1, FLAG_CHANGING = 2, FLAG_BRAKING = 4, FLAG_REPLAYED = 8;

/** Colours of the skill labels (0 left, 1 keep, 2 right), as in the paper's figure. */
export const SKILL_COLOURS = ['#4f7dff', '#3fbf5f', '#ff4f4f'];

/** Draw `road` ({laneWidthM, lengthM, rampEndM, lanes}) and `cars` (6 floats each). */
export function draw(ctx, road, cars, opts = {}) {
  const { width, height } = ctx.canvas;
  const margin = 10;
  const roadW = road.lanes * road.laneWidthM;
  const sx = (width - 2 * margin) / road.lengthM;
  const sy = (height - 2 * margin) / roadW;
  const s = Math.min(sx, sy * 4); // lateral scale may stretch up to 4x for legibility
  const ly = Math.min(sy, s * 4);
  const X = (x) => margin + x * sx;
  const Y = (y) => margin + y * ly;
  ctx.fillStyle = '#2b2f33';
  ctx.fillRect(0, 0, width, height);
  // pavement: six through lanes plus the ramp up to its end
  ctx.fillStyle = '#50565c';
  ctx.fillRect(X(0), Y(0), road.lengthM * sx, 6 * road.laneWidthM * ly);
  ctx.fillRect(X(0), Y(6 * road.laneWidthM), road.rampEndM * sx, road.laneWidthM * ly);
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
  ctx.strokeRect(X(0), Y(0), road.lengthM * sx, 6 * road.laneWidthM * ly);
  const trail = opts.trail;
  if (trail && trail.length > 3) {
    ctx.strokeStyle = opts.trailColour || '#ffb000';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(X(trail[0]), Y(trail[1]));
    for (let k = 2; k < trail.length; k += 2) ctx.lineTo(X(trail[k]), Y(trail[k + 1]));
    ctx.stroke();
  }
  for (let k = 0; k + 5 < cars.length; k += 6) {
    const [x, y, h, len, wid, flags] = [cars[k], cars[k + 1], cars[k + 2], cars[k + 3], cars[k + 4], cars[k + 5]];
    ctx.save();
    ctx.translate(X(x), Y(y));
    ctx.scale(sx, ly);
    ctx.rotate(h);
    let fill = '#cfd8e3';
    if (flags & FLAG_REPLAYED) fill = '#aab6c4';
    if (flags & FLAG_CHANGING) fill = '#7fd4ff';
    if (flags & FLAG_BRAKING) fill = '#ff5a5a';
    if (flags & FLAG_EGO) fill = opts.egoColour || '#ffb000';
    ctx.fillStyle = fill;
    ctx.fillRect(-len / 2, -wid / 2, len, wid);
    if (flags & FLAG_EGO) {
      ctx.lineWidth = 0.4;
      ctx.strokeStyle = '#ffffff';
      ctx.strokeRect(-len / 2, -wid / 2, len, wid);
    }
    ctx.restore();
  }
}
