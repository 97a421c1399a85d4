// Live training charts: one small canvas line chart per metric, redrawn as iterations arrive,
// with its axes (iterations along x), a fixed range for rates, and reference lines where a
// metric has one that learns nothing.

/** The metrics charted: key, title, what the value is measured on, a fixed range (rates), and
 * reference lines `[value, label]` that learn nothing. */
export const CHARTED = [
  ['discLoss', 'discriminator loss', 'training batch', null, []],
  ['selectorLoss', 'selector loss', 'training batch', null, []],
  ['valueLoss', 'value loss', 'training batch', null, []],
  ['meanReward', 'mean reward -log D', 'generated steps', null, []],
  ['policyKl', 'policy KL', 'policy step', null, []],
  // its reference lines (chance, the most frequent label, the rule-based label readers) come
  // from the core once a trainer exists (`setReferences`)
  ['selectionAccuracy', 'selection accuracy', 'validation demonstrations', [0, 1], []],
];

const W = 260; const H = 130;
const LEFT = 34; const TOP = 8; const BOTTOM = 20; const RIGHT = 6;

/** `x` for an axis label: integers as integers, the rest to three figures. */
const tick = (x) => (Number.isInteger(x) ? String(x) : Math.abs(x) >= 100 ? x.toFixed(0) : x.toPrecision(3));

/** Charts inside `container` (one canvas each, ids `chart-<metric>`). */
export class Charts {
  constructor(container) {
    this.container = container;
    this.series = new Map();
    container.replaceChildren(...CHARTED.map(([key, title, on]) => {
      const fig = document.createElement('figure');
      const cap = document.createElement('figcaption');
      cap.textContent = `${title} (${on}) by iteration`;
      const c = document.createElement('canvas');
      c.id = `chart-${key}`;
      c.width = W;
      c.height = H;
      c.setAttribute('role', 'img');
      c.setAttribute('aria-label', `${title}: no iterations yet`);
      fig.append(cap, c);
      this.series.set(key, []);
      return fig;
    }));
    this.draw();
  }

  /** Replace the reference lines with the core's `[{ metric, value, label }]` and redraw. */
  setReferences(references) {
    this.refs = new Map();
    for (const r of references) {
      if (!this.refs.has(r.metric)) this.refs.set(r.metric, []);
      this.refs.get(r.metric).push([r.value, r.label]);
    }
    this.draw();
  }

  /** Clear every series. */
  reset() {
    for (const v of this.series.values()) v.length = 0;
    this.draw();
  }

  /** Add one iteration's metrics and redraw. */
  push(metrics) {
    for (const [key] of CHARTED) {
      const v = metrics[key];
      if (Number.isFinite(v)) this.series.get(key).push([metrics.iteration, v]);
    }
    this.draw();
  }

  draw() {
    for (const [key, title, , fixed, fixedRefs] of CHARTED) {
      const refs = this.refs?.get(key) ?? fixedRefs;
      const c = document.getElementById(`chart-${key}`);
      const ctx = c.getContext('2d');
      const pts = this.series.get(key);
      ctx.fillStyle = '#fff';
      ctx.fillRect(0, 0, c.width, c.height);
      ctx.font = '10px sans-serif';
      let [lo, hi] = fixed ?? [Math.min(...pts.map((p) => p[1])), Math.max(...pts.map((p) => p[1]))];
      if (!Number.isFinite(lo)) [lo, hi] = [0, 1];
      if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
      const first = pts.length ? pts[0][0] : 0; const last = pts.length ? pts[pts.length - 1][0] : 1;
      const x1 = Math.max(last, first + 1);
      const px = (i) => LEFT + (i - first) / (x1 - first) * (W - LEFT - RIGHT);
      const py = (y) => TOP + (1 - (y - lo) / (hi - lo)) * (H - TOP - BOTTOM);
      // axes and their ticks: the range's ends up the side, the first and last iteration along
      ctx.strokeStyle = '#888';
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(LEFT, TOP); ctx.lineTo(LEFT, H - BOTTOM); ctx.lineTo(W - RIGHT, H - BOTTOM);
      ctx.stroke();
      ctx.fillStyle = '#333';
      ctx.textAlign = 'right';
      ctx.fillText(tick(hi), LEFT - 3, TOP + 7);
      ctx.fillText(tick(lo), LEFT - 3, H - BOTTOM);
      ctx.textAlign = 'left';
      ctx.fillText(tick(first), LEFT, H - 6);
      ctx.textAlign = 'right';
      ctx.fillText(`iteration ${tick(x1)}`, W - RIGHT, H - 6);
      ctx.textAlign = 'left';
      // reference lines at the same value share one label ("chance = most frequent label 0.333");
      // a label that would touch the one above it goes below its line
      const merged = [];
      for (const [y, label] of refs) {
        const same = merged.find(([v]) => tick(v) === tick(y));
        if (same) same[1] += ` = ${label}`; else merged.push([y, label]);
      }
      let above = -Infinity;
      for (const [y, label] of [...merged].sort((a, b) => py(a[0]) - py(b[0]))) {
        ctx.strokeStyle = '#b45309';
        ctx.setLineDash([4, 3]);
        ctx.beginPath(); ctx.moveTo(LEFT, py(y)); ctx.lineTo(W - RIGHT, py(y)); ctx.stroke();
        ctx.setLineDash([]);
        ctx.fillStyle = '#92400e';
        const at = py(y) - 3 - above < 11 ? py(y) + 11 : py(y) - 3;
        ctx.fillText(`${label} ${tick(y)}`, LEFT + 4, at);
        above = at;
      }
      const named = refs.length ? `; lines for what learns nothing: ${refs.map(([y, l]) => `${l} ${tick(y)}`).join(', ')}` : '';
      if (pts.length === 0) {
        c.setAttribute('aria-label', `${title}: no iterations yet${named}`);
        continue;
      }
      ctx.strokeStyle = '#2563eb';
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      pts.forEach(([i, y], k) => (k === 0 ? ctx.moveTo(px(i), py(y)) : ctx.lineTo(px(i), py(y))));
      ctx.stroke();
      const now = pts[pts.length - 1][1];
      ctx.fillStyle = '#1e3a8a';
      ctx.textAlign = 'right';
      ctx.fillText(`now ${tick(now)}`, W - RIGHT, TOP + 7);
      ctx.textAlign = 'left';
      c.setAttribute('aria-label', `${title}: ${tick(now)} at iteration ${tick(last)} (range ${tick(lo)} to ${tick(hi)})${named}`);
    }
  }
}
