// Live training charts: one small canvas line chart per metric, redrawn as iterations arrive.

/** The metrics charted, with their titles. */
export const CHARTED = [
  ['discLoss', 'discriminator loss'],
  ['selectorLoss', 'selector loss'],
  ['valueLoss', 'value loss'],
  ['meanReward', 'mean reward -log D'],
  ['policyKl', 'policy KL'],
  ['selectionAccuracy', 'selection accuracy'],
];

/** Charts inside `container` (one canvas each, ids `chart-<metric>`). */
export class Charts {
  constructor(container) {
    this.container = container;
    this.series = new Map();
    container.replaceChildren(...CHARTED.map(([key, title]) => {
      const fig = document.createElement('figure');
      const cap = document.createElement('figcaption');
      cap.textContent = title;
      const c = document.createElement('canvas');
      c.id = `chart-${key}`;
      c.width = 240;
      c.height = 110;
      fig.append(cap, c);
      this.series.set(key, []);
      return fig;
    }));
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
      if (Number.isFinite(v)) this.series.get(key).push(v);
    }
    this.draw();
  }

  draw() {
    for (const [key] of CHARTED) {
      const c = document.getElementById(`chart-${key}`);
      const ctx = c.getContext('2d');
      const ys = this.series.get(key);
      ctx.fillStyle = '#fff';
      ctx.fillRect(0, 0, c.width, c.height);
      ctx.strokeStyle = '#ccc';
      ctx.strokeRect(0.5, 0.5, c.width - 1, c.height - 1);
      if (ys.length === 0) continue;
      let lo = Math.min(...ys); let hi = Math.max(...ys);
      if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
      const px = (i) => 4 + (ys.length === 1 ? 0 : i / (ys.length - 1)) * (c.width - 8);
      const py = (y) => 18 + (1 - (y - lo) / (hi - lo)) * (c.height - 24);
      ctx.strokeStyle = '#2563eb';
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ys.forEach((y, i) => (i === 0 ? ctx.moveTo(px(i), py(y)) : ctx.lineTo(px(i), py(y))));
      ctx.stroke();
      ctx.fillStyle = '#333';
      ctx.font = '10px sans-serif';
      ctx.fillText(`${ys[ys.length - 1].toPrecision(3)} (${lo.toPrecision(3)}..${hi.toPrecision(3)})`, 4, 12);
    }
  }
}
