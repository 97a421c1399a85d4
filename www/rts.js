// The Mini-RTS panel: a game against a built-in AI on a canvas (units by type and owner, health
// bars, fog shading), played by an instruction expert, random actions or a model trained in the
// Worker; the model's selector label and probabilities are shown as it plays, beside the
// player's memory of the game (what its selector reads about the opponent).
import { RtsGame, Agent } from '../pkg/triple_gail.js';
import { core, field } from './core.js';
import { openWorker } from './worker-client.js';

const $ = (id) => document.getElementById(id);
const CELL = 20; // pixels per map cell
// owner colours (player / enemy), distinct from the label colours of the bars
const OWNER = ['#3b82f6', '#ef4444'];
const LABEL_COLOURS = ['#a855f7', '#f59e0b'];

let game = null;
let agent = null;
let running = false;
let last = 0;
let info = { action: '-', label: null, probs: null };

/** Draw `g` (an RtsGame) onto the 2D context `ctx` of a canvas `core.rtsMap * CELL` square. */
export function drawRts(ctx, g) {
  const n = core.rtsMap;
  const F = core.unitFields;
  const [OWNER_, KIND, X, Y, HP, SEEN] = ['owner', 'kind', 'x', 'y', 'hp', 'visible'].map((f) => field(F, f));
  const kind = (name) => core.unitKinds.indexOf(name);
  const [RESOURCE, WORKER, RANGE, BARRACKS, BASE] = ['resource', 'worker', 'range', 'barracks', 'base'].map(kind);
  ctx.fillStyle = '#6b8f5e';
  ctx.fillRect(0, 0, n * CELL, n * CELL);
  const seen = g.visible();
  ctx.fillStyle = 'rgba(20, 24, 28, 0.55)';
  for (let i = 0; i < n * n; i++) {
    if (!seen[i]) ctx.fillRect((i % n) * CELL, Math.floor(i / n) * CELL, CELL, CELL);
  }
  const u = g.units();
  const me = g.side;
  for (let k = 0; k + F.length <= u.length; k += F.length) {
    if (!u[k + SEEN]) continue; // the fog hides enemy units (and their resource); the core says which
    const [owner, kd, x, y, hp] = [u[k + OWNER_], u[k + KIND], u[k + X], u[k + Y], u[k + HP]];
    const mine = owner === me;
    const cx = (x + 0.5) * CELL; const cy = (y + 0.5) * CELL;
    ctx.fillStyle = kd === RESOURCE ? '#facc15' : OWNER[mine ? 0 : 1];
    ctx.strokeStyle = '#111';
    ctx.beginPath();
    if (kd === RESOURCE || kd === BARRACKS || kd === BASE) { // squares
      const s = kd === BASE ? 16 : kd === BARRACKS ? 13 : 10;
      ctx.rect(cx - s / 2, cy - s / 2, s, s);
    } else if (kd === RANGE) { // triangle
      ctx.moveTo(cx, cy - 6); ctx.lineTo(cx + 6, cy + 5); ctx.lineTo(cx - 6, cy + 5); ctx.closePath();
    } else { // worker small circle, melee big circle
      ctx.arc(cx, cy, kd === WORKER ? 4 : 6.5, 0, 2 * Math.PI);
    }
    ctx.fill(); ctx.stroke();
    if (kd !== RESOURCE) { // health bar
      ctx.fillStyle = '#111'; ctx.fillRect(cx - 8, cy - 12, 16, 3);
      ctx.fillStyle = hp > 0.5 ? '#22c55e' : hp > 0.25 ? '#eab308' : '#dc2626';
      ctx.fillRect(cx - 8, cy - 12, 16 * Math.max(0, hp), 3);
    }
  }
}

function drawProbs(probs, label) {
  const el = $('rts-probs');
  if (!probs) { el.textContent = 'no selector'; return; }
  el.replaceChildren(...core.rtsLabels.map((name, i) => {
    const row = document.createElement('div');
    row.className = 'prob';
    const bar = document.createElement('span');
    bar.className = 'bar';
    bar.style.width = `${(100 * probs[i]).toFixed(0)}%`;
    bar.style.background = LABEL_COLOURS[i];
    row.append(`${i === label ? '▶ ' : ''}${name} ${(100 * probs[i]).toFixed(0)}% `, bar);
    return row;
  }));
}

/** The names of the actions in a flag set (bit i = action i); an empty set is START. */
export function flagNames(flags) {
  const names = core.rtsActions.filter((_, i) => flags & (1 << i));
  return names.length ? names.join(' + ') : core.rtsActions[0];
}

/** The player's memory of the game, one line per remembered value. */
function drawMemory() {
  const el = $('rts-memory');
  if (!game) { el.replaceChildren(); return; }
  const m = game.memory();
  el.replaceChildren(...core.memoryFields.map((name, i) => {
    const row = document.createElement('li');
    row.textContent = `${name}: ${Number.isInteger(m[i]) ? m[i] : m[i].toFixed(2)}`;
    row.className = m[i] > 0 ? 'on' : '';
    return row;
  }));
}

function hud() {
  $('rts-tick').textContent = game ? game.tick : 0;
  $('rts-res').textContent = game ? `${game.resource(game.side)} / ${game.resource(1 - game.side)}` : '-';
  $('rts-action').textContent = info.action;
  $('rts-label').textContent = info.label === null ? '-' : core.rtsLabels[info.label];
  // a status region: written only when the outcome changes, not every frame
  const outcome = game?.outcome ?? 'playing';
  if ($('rts-outcome').textContent !== outcome) $('rts-outcome').textContent = outcome;
  drawMemory();
}

/** Start a new game with the panel's seed and opponent. */
export function newGame() {
  if (game) game.free();
  const seed = Math.max(0, Math.floor(Number($('rts-seed').value) || 0));
  game = new RtsGame({ seed, opponent: $('rts-opponent').value });
  info = { action: '-', label: null, probs: null };
  drawProbs(null, null);
  running = true;
  $('rts-pause').textContent = 'Pause';
  hud();
}

function decide() {
  const who = $('rts-player').value;
  if (who === 'model' && agent) {
    const s = agent.playRts(game);
    const flags = s.action.reduce((f, x, i) => (x > 0.5 ? f | (1 << i) : f), 0);
    info = { action: flagNames(flags), label: s.label, probs: s.probabilities };
    drawProbs(agent.hasSelector ? s.probabilities : null, s.label);
  } else if (who === 'random') {
    const a = Math.floor(Math.random() * 9);
    game.step(a);
    info = { action: core.rtsActions[a], label: null, probs: null };
  } else {
    const label = who === 'expert-simple' ? 0 : 1;
    info = { action: flagNames(game.stepExpert(label)), label: null, probs: null };
  }
}

/** One animation frame: decisions at the chosen rate, then a redraw. */
export function rtsFrame(now, ctx) {
  if (!game) return;
  const perSecond = Number($('rts-speed').value);
  if (running && game.outcome === null && now - last >= 1000 / perSecond) {
    last = now;
    decide();
  }
  drawRts(ctx, game);
  hud();
}

/** Keep the model bytes a Worker trained on the RTS task. */
export function setModel(bytes) {
  if (agent) agent.free();
  agent = Agent.load(bytes);
  const opt = $('rts-player').querySelector('option[value=model]');
  opt.disabled = false;
  $('rts-player').value = 'model';
}

export function pause() { running = !running; return running; }

/** Wire the panel's controls; training runs in the module Worker. */
export function initRts() {
  $('rts-algorithm').replaceChildren(...core.algorithms.map((a) => {
    const o = document.createElement('option');
    o.value = a; o.textContent = a; o.selected = a === 'triple-gail';
    return o;
  }));
  const canvas = $('rts-canvas');
  const ctx = canvas.getContext('2d');
  $('rts-start').addEventListener('click', newGame);
  $('rts-pause').addEventListener('click', () => {
    $('rts-pause').textContent = pause() ? 'Pause' : 'Play';
  });
  let worker = null;
  $('rts-train').addEventListener('click', () => {
    if (worker) return;
    $('rts-train').disabled = true;
    $('rts-train-stop').disabled = false;
    $('rts-train-status').textContent = 'recording the experts\' games';
    const done = () => {
      worker.terminate(); worker = null;
      $('rts-train').disabled = false; $('rts-train-stop').disabled = true;
    };
    worker = openWorker((m) => {
      if (m.type === 'ready') $('rts-train-status').textContent = `training on ${m.demos} games`;
      if (m.type === 'metrics') {
        const x = m.metrics;
        $('rts-train-status').textContent = `iteration ${x.iteration}: rollout selection accuracy `
          + `${x.selectionAccuracy.toFixed(3)}, D(expert) ${x.dExpert.toFixed(2)}, ${x.seconds.toFixed(1)} s`;
      }
      if (m.type === 'done') {
        const r = m.report;
        const pct = (x) => `${(100 * x).toFixed(0)}%`;
        const [es, eh] = m.experts ?? [];
        $('rts-train-status').textContent = `done: wins ${pct(r.vsSimple.report.winRate)} vs SIMPLE, `
          + `${pct(r.vsHitNRun.report.winRate)} vs HIT_N_RUN (${r.vsSimple.report.games} validation games each)`
          + (m.experts ? `; the matched experts, deciding as often, win ${pct(es)} and ${pct(eh)} of the same games` : '');
        setModel(m.model);
        done();
      }
    }, (message) => { $('rts-train-status').textContent = `error: ${message}`; done(); });
    const iterations = Math.max(1, Math.floor(Number($('rts-iterations').value) || 1));
    worker.postMessage({
      type: 'train', iterations,
      config: { preset: 'web', seed: 1, algorithm: $('rts-algorithm').value },
      demos: { benchmark: core.benchmarks.find((b) => b.task === 'rts').name, train: 40, validation: 10, test: 10 },
    });
  });
  $('rts-train-stop').addEventListener('click', () => worker?.postMessage({ type: 'stop' }));
  newGame();
  // with prefers-reduced-motion the first game waits for Play, as the road does
  if (window.matchMedia?.('(prefers-reduced-motion: reduce)').matches) $('rts-pause').click();
  const loop = (now) => { rtsFrame(now, ctx); requestAnimationFrame(loop); };
  requestAnimationFrame(loop);
}
