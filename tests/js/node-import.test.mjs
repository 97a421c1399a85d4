// The npm/Node path: import pkg/ directly, as the README documents.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { initSync, Simulator } from '../../pkg/triple_gail.js';

const wasm = new URL('../../pkg/triple_gail_bg.wasm', import.meta.url);
initSync({ module: readFileSync(wasm) });

test('Simulator runs an autopilot episode to the end of the road', () => {
  const sim = new Simulator({ seed: 3, density: 30 });
  assert.equal(sim.observation().length, sim.observationSize);
  let info;
  for (let k = 0; k < 2000; k++) {
    info = sim.step(sim.autopilotAction());
    if (info.done) break;
  }
  assert.equal(info.done, true);
  assert.equal(info.success, true);
  assert.ok(info.distanceM > 200, `distance ${info.distanceM}`);
  const cars = sim.vehicles();
  assert.ok(cars instanceof Float32Array);
  assert.equal(cars.length, 6 * sim.vehicleCount);
  sim.free();
});

test('same seed, same episode', () => {
  const run = (seed) => {
    const sim = new Simulator({ seed });
    const xs = [];
    for (let k = 0; k < 50; k++) { sim.step(sim.autopilotAction()); xs.push(...sim.observation()); }
    sim.free();
    return xs;
  };
  assert.deepEqual(run(8), run(8));
  assert.notDeepEqual(run(8), run(9));
});

test('bad input throws Error with a clear message', () => {
  const sim = new Simulator();
  assert.throws(() => sim.step(new Float32Array([NaN, 0])), { name: 'Error', message: /action\[0\] is not a finite number/ });
  assert.throws(() => sim.step(new Float32Array([1])), /action must have 2 values/);
  assert.throws(() => new Simulator({ density: 'lots' }), /field `density`/);
  assert.throws(() => new Simulator({ sped: 3 }), /unknown field `sped`/);
  assert.throws(() => new Simulator({ mode: 'fly' }), /fly/);
  // still usable
  assert.equal(typeof sim.step(new Float32Array([0, 0])).done, 'boolean');
});

test('Trainer.checkConfig resolves a form against its preset, or says what is wrong', async () => {
  const { Trainer } = await import('../../pkg/triple_gail.js');
  const c = Trainer.checkConfig({ preset: 'web', seed: 4, iterations: 7 });
  assert.equal(c.seed, 4);
  assert.equal(c.iterations, 7);
  assert.ok(c.bcEpochs > 0, 'the preset fills the rest');
  assert.throws(() => Trainer.checkConfig({ omega: 1.5 }), /omega/);
  assert.throws(() => Trainer.checkConfig({ iterations: 0 }), /iterations/);
  assert.throws(() => Trainer.checkConfig({ omgea: 0.5 }), /unknown field `omgea`/);
});

test('Trainer.train: the core loop, a callback per iteration, a pause between them, a stop by false', async () => {
  const { DemoSet, Trainer } = await import('../../pkg/triple_gail.js');
  const set = DemoSet.synthetic({ seed: 1, perSkill: 6, validationPerSkill: 2, testPerSkill: 2 });
  const config = { algorithm: 'triple-gail', preset: 'web', seed: 3, episodesPerIteration: 4, bcEpochs: 1 };
  const t = new Trainer(config, set);
  // a timer set before the run fires in the pause after the first iteration, not before it
  let timerFired = false;
  setTimeout(() => { timerFired = true; }, 0);
  const seen = [];
  const run = t.train(5, (m) => {
    seen.push({ m, iteration: t.iteration, timerFired });
    assert.throws(() => t.save(), /the trainer is training: wait for the promise/);
    assert.throws(() => t.evaluate({ episodes: 1 }), /the trainer is training/);
    assert.equal(t.task, 'driving');
    return m.iteration < 2;
  });
  assert.ok(run instanceof Promise);
  assert.deepEqual(await run, { iterations: 2, iteration: 2, stopped: true });
  assert.deepEqual(seen.map((s) => [s.m.iteration, s.iteration, s.timerFired]), [[1, 1, false], [2, 2, true]]);
  assert.ok(t.save().length > 0, 'usable again once the run has ended');
  // resumed to 3: one more iteration, and the callback's return value may be nothing
  assert.deepEqual(await t.train(3, () => {}), { iterations: 1, iteration: 3, stopped: false });
  assert.deepEqual(await t.train(3, () => assert.fail('nothing left to run')), { iterations: 0, iteration: 3, stopped: false });
  // the same iterations as iterate() on a twin (every field but the timings)
  const twin = new Trainer(config, set);
  const untimed = (m) => Object.fromEntries(Object.entries(m).filter(([k]) => !/seconds$/i.test(k)));
  for (const s of seen) assert.deepEqual(untimed(twin.iterate()), untimed(s.m));
  // what the callback throws rejects the run, and the trainer stays usable
  await assert.rejects(t.train(9, () => { throw new Error('chart failed'); }), /chart failed/);
  assert.equal(t.iteration, 4);
  t.iterate();
  assert.equal(t.iteration, 5);
  twin.free();
  t.free();
  set.free();
});

test('Trainer: iterate, evaluate, act, save and load in Node', async () => {
  const { DemoSet, Trainer } = await import('../../pkg/triple_gail.js');
  const set = DemoSet.synthetic({ seed: 1, perSkill: 6, validationPerSkill: 2, testPerSkill: 2 });
  const t = new Trainer({ algorithm: 'triple-gail', preset: 'web', seed: 1, episodesPerIteration: 4, bcEpochs: 1 }, set);
  const m = t.iterate();
  for (const k of ['discLoss', 'selectorLoss', 'valueLoss', 'meanReward', 'policyKl', 'selectionAccuracy', 'envSteps', 'seconds']) {
    assert.equal(typeof m[k], 'number', k);
    assert.ok(Number.isFinite(m[k]), k);
  }
  const r = t.evaluate({ episodes: 3 });
  assert.equal(r.episodes, 3);
  for (const k of ['successRate', 'meanDistanceM', 'selectionAccuracy']) assert.equal(typeof r[k], 'number', k);
  assert.deepEqual(Object.keys(r.klPerSkill).sort(), ['keep', 'left', 'right']);
  assert.throws(() => t.evaluate({ episodes: 0 }), /episodes must be at least 1/);
  const mix = t.evaluate({ episodes: 3, mixture: true });
  assert.equal(mix.episodes, 3);
  assert.throws(() => t.evaluate({ mixture: true, demoLabels: true }), /demoLabels and mixture exclude each other/);
  assert.throws(() => t.evaluate({ split: 'dev' }), /field `split`: unknown variant `dev`/);
  const state = Trainer.state(new Float32Array(37).fill(0.5), new Float32Array([5, 5.2]));
  assert.equal(state.length, t.stateSize);
  const now = t.agent();
  assert.equal(t.act, undefined, 'a decision is the agent\'s: trainer.agent().act');
  const d = now.act(state, new Float32Array([0, 0]));
  assert.ok(d.action instanceof Float32Array && d.action.length === 2);
  assert.ok(d.probabilities instanceof Float32Array && d.probabilities.length === 3);
  assert.ok([0, 1, 2].includes(d.label));
  const forced = now.act(state, new Float32Array([0, 0]), 2);   // the generator driven by label 2
  assert.deepEqual([...forced.probabilities], [...d.probabilities], 'the selector still reports');
  assert.throws(() => now.act(state, new Float32Array([0, 0]), 5), /label must be below 3/);
  const bytes = t.save();
  assert.ok(bytes instanceof Uint8Array);
  const u = Trainer.load(bytes, set);
  assert.deepEqual([...u.agent().act(state, new Float32Array([0, 0])).action], [...d.action]);
  const bad = bytes.slice();
  bad[100] ^= 0xff;
  assert.throws(() => Trainer.load(bad, set), { name: 'Error', message: /checksum/ });
  assert.throws(() => new Trainer({ omega: 7 }, set), /omega/);
  assert.throws(() => now.act(new Float32Array(3), new Float32Array(2)), /43/);
  now.free(); t.free(); u.free(); set.free();
});

test('compute: the CPU by default; the GPU option refuses clearly in a package without the gpu feature', async () => {
  const { DemoSet, Trainer, initGpu, gpuCompiled } = await import('../../pkg/triple_gail.js');
  assert.equal(gpuCompiled(), false, 'the default package is CPU-only');
  await assert.rejects(initGpu(), { name: 'Error', message: /--features gpu/ });
  const set = DemoSet.synthetic({ seed: 1, perSkill: 2, validationPerSkill: 1, testPerSkill: 1 });
  const t = new Trainer({ preset: 'web', episodesPerIteration: 2, bcEpochs: 1 }, set);
  assert.equal(t.compute, 'cpu');
  assert.equal(new Trainer({ preset: 'web', compute: 'cpu' }, set).compute, 'cpu');
  assert.throws(() => new Trainer({ preset: 'web', compute: 'gpu' }, set), { name: 'Error', message: /--features gpu/ });
  assert.throws(() => new Trainer({ preset: 'web', compute: 'tpu' }, set), /compute must be one of cpu, gpu, ndarray, got "tpu"/);
  assert.throws(() => new Trainer({ preset: 'web', compute: 1 }, set), /compute must be one of cpu, gpu, ndarray, got 1/);
  const bytes = t.save();
  assert.equal(Trainer.load(bytes, set).compute, 'cpu');
  assert.equal(Trainer.load(bytes, set, 'cpu').compute, 'cpu');
  assert.throws(() => Trainer.load(bytes, set, 'gpu'), /--features gpu/);
  t.free(); set.free();
});

test('Agent: a saved model drives a Simulator, with the deployment rule in the core', async () => {
  const { DemoSet, Trainer, Agent } = await import('../../pkg/triple_gail.js');
  const set = DemoSet.synthetic({ seed: 1, perSkill: 6, validationPerSkill: 2, testPerSkill: 2 });
  const t = new Trainer({ preset: 'web', seed: 2, iterations: 1, episodesPerIteration: 4, bcEpochs: 3 }, set);
  t.iterate();
  const agent = Agent.load(t.save());
  assert.equal(agent.stateSize, t.stateSize);
  assert.equal(agent.hysteresisSteps, t.config.hysteresisSteps);
  const sim = new Simulator();
  const demo = set.indices('test')[0];
  sim.resetFromDemo(set, demo);
  // the first step is the trainer's own decision for the same state and a zero previous action
  const ego = sim.ego();
  assert.ok(ego.speed > 1 && ego.lane >= 1 && ego.lane <= 7, JSON.stringify(ego));
  const first = agent.step(sim);
  const state = Trainer.state(sim.observation(), new Float32Array([ego.y]));
  const d = t.agent().act(state, new Float32Array([0, 0]));
  assert.deepEqual([...first.action], [...d.action]);
  assert.equal(first.argmax, d.label);
  assert.equal(first.label, d.label, 'the first step adopts the argmax');
  let info = sim.step(first.action);
  let steps = 1;
  const labels = new Set();
  while (!info.done) {
    const s = agent.step(sim);
    assert.ok([0, 1, 2].includes(s.label) && s.probabilities.length === 3);
    labels.add(s.label);
    info = sim.step(s.action);
    steps += 1;
  }
  assert.ok(steps <= set.info(demo).frames - 1, 'the demo\'s horizon, or an earlier end');
  assert.equal(steps, sim.info().steps);
  // stepping the simulator behind the agent's back is refused, a new episode restarts it
  sim.resetFromDemo(set, demo);
  agent.step(sim);
  sim.step(new Float32Array([0, 0]));
  sim.step(new Float32Array([0, 0]));
  assert.throws(() => agent.step(sim), /ask for an action at every step/);
  sim.resetFromDemo(set, demo);
  assert.deepEqual([...agent.step(sim).action], [...first.action]);
  assert.equal(first.driven, first.label, 'uncommanded, the generator drives with the selected label');
  // commanded: the generator acts for the told skill, the selector still says its own
  assert.equal(agent.isConditioned, true);
  for (const c of [0, 1, 2]) {
    sim.resetFromDemo(set, demo);
    const told = agent.step(sim, c);
    const want = t.agent().act(state, new Float32Array([0, 0]), c);
    assert.deepEqual([...told.action], [...want.action], `told ${c}`);
    assert.equal(told.driven, c);
    assert.equal(told.label, first.label, 'the selector\'s own choice is reported beside');
  }
  const actions = [0, 1, 2].map((c) => { sim.resetFromDemo(set, demo); return [...agent.step(sim, c).action]; });
  assert.notDeepEqual(actions[0], actions[2], 'left and right are told apart');
  sim.resetFromDemo(set, demo);
  assert.throws(() => agent.step(sim, 3), /label must be below 3/);
  assert.throws(() => Agent.load(new Uint8Array([1, 2, 3])), /too short/);
  assert.throws(() => sim.reset(-1), /invalid seed/);
  assert.throws(() => sim.reset(NaN), /not a finite number/);
  assert.throws(() => set.indices('dev'), /unknown variant `dev`/);
  agent.free(); t.free(); sim.free(); set.free();
});

test('every algorithm trains and evaluates from JS', async () => {
  const { DemoSet, Trainer } = await import('../../pkg/triple_gail.js');
  const set = DemoSet.synthetic({ seed: 1, perSkill: 6, validationPerSkill: 2, testPerSkill: 2 });
  for (const algorithm of ['bc', 'gail', 'cgail', 'triple-gail']) {
    const t = new Trainer({ algorithm, preset: 'web', seed: 1, episodesPerIteration: 4, bcEpochs: 1, selectorWarmEpochs: 1 }, set);
    const m = t.iterate();
    assert.equal(m.envSteps === 0, algorithm === 'bc', `${algorithm} env steps ${m.envSteps}`);
    const r = t.evaluate({ split: 'validation' });
    assert.equal(r.episodes, 6, algorithm);
    assert.ok(r.skillSuccessRate >= 0 && r.skillSuccessRate <= r.successRate, algorithm);
    const selects = algorithm === 'cgail' || algorithm === 'triple-gail';
    assert.equal(typeof r.selectionAccuracy === 'number', selects, `${algorithm}: ${r.selectionAccuracy}`);
    assert.equal(r.selectionAccuracyHysteresis === null, !selects, algorithm);
    assert.equal(t.config.algorithm, algorithm);
    t.free();
  }
  assert.throws(() => new Trainer({ algorithm: 'dagger' }, set), /algorithm is invalid: unknown variant `dagger`/);
  // the experiment's variants, as the page's algorithm form lists them, each a valid config
  const { variants } = await import('../../pkg/triple_gail.js');
  const vs = variants();
  assert.ok(vs.length >= 7 && vs.some((v) => v.name === 'triple-gail-no-re'));
  for (const v of vs) new Trainer({ ...v.overrides, preset: 'web', bcEpochs: 1, selectorWarmEpochs: 1 }, set).free();
  assert.throws(() => new Trainer({ algorithm: 'cgail', selectorWarmEpochs: 0 }, set), /selectorWarmEpochs/);
  set.free();
});

test('RtsGame: a game against a built-in AI, with observation, units, fog and outcome', async () => {
  const { RtsGame, benchRts, layout } = await import('../../pkg/triple_gail.js');
  const L = layout();
  const n = L.unitFields.length;
  const [OWNER, SEEN] = [L.unitFields.indexOf('owner'), L.unitFields.indexOf('visible')];
  const b = benchRts(4);
  assert.equal(b.games, 4);
  assert.ok(b.ticksPerS > 0 && b.meanTicks > 0);
  const play = (seed) => {
    const g = new RtsGame({ seed, opponent: 'hit-n-run', side: 1 });
    assert.equal(g.outcome, null);
    assert.equal(g.observation().length, 22 * 20 * 20);
    assert.equal(g.state().length, 824);
    assert.equal(g.memory().length, L.memoryFields.length);
    assert.deepEqual([...g.state().slice(810)], [...g.memory()], 'the state ends with the memory');
    assert.equal(g.visible().length, 400);
    const u = g.units();
    assert.ok(u instanceof Float32Array && u.length % n === 0 && u.length >= n * 4);
    for (let k = 0; k < u.length; k += n) {
      // the player's own units are always seen; what else is seen is what the fog shows
      if (u[k + OWNER] === g.side) assert.equal(u[k + SEEN], 1);
      assert.ok(u[k + SEEN] === 0 || u[k + SEEN] === 1);
    }
    let steps = 0;
    // DEFEND forever: the AI wins, the game ends
    while (!g.step(8)) steps++;
    assert.ok(['win', 'loss', 'tie'].includes(g.outcome), g.outcome);
    assert.throws(() => g.step(0), /the game is over/);
    const r = [g.outcome, g.tick, steps];
    g.free();
    return r;
  };
  assert.deepEqual(play(4), play(4), 'same seed, same game');
  const g = new RtsGame();
  assert.equal(g.opponent, 'simple');
  assert.throws(() => g.step(9), /action must be 0-8/);
  assert.throws(() => new RtsGame({ opponent: 'rush' }), /rush/);
  assert.throws(() => new RtsGame({ side: 2 }), /side must be 0 or 1/);
  assert.throws(() => g.resource(3), /player must be 0 or 1/);
  assert.equal(g.resource(0), 200);
  assert.throws(() => g.stepFlags(512), /9-bit set/);
  assert.equal(g.stepFlags((1 << 1) | (1 << 8)), false, 'BUILD_WORKER and DEFEND at once');
  // the instruction experts set flags through the same rule layer, several at once
  const e = new RtsGame({ seed: 6, opponent: 'simple' });
  const sets = new Set();
  let seenBefore = 0;
  while (e.outcome === null) {
    sets.add(e.stepExpert(0));
    const m = e.memory();
    // "ever seen" flags never turn off within a game
    assert.ok(m[0] + m[5] >= seenBefore);
    seenBefore = m[0] + m[5];
  }
  const all = [...sets];
  assert.ok(all.length >= 3 && all.every((f) => f >= 0 && f < 512), all.join());
  assert.ok(all.some((f) => (f & (f - 1)) !== 0), 'a set of several flags');
  assert.throws(() => new RtsGame().stepExpert(2), /label must be 0/);
  g.free(); e.free();
});

test('Trainer with task rts: Mini-RTS demonstrations, training, win rates and a model that plays', async () => {
  const { DemoSet, Trainer, Agent, RtsGame, Simulator: Sim } = await import('../../pkg/triple_gail.js');
  const set = DemoSet.minirts({ train: 3, validation: 1, test: 1 });
  assert.equal(set.task, 'rts');
  assert.equal(set.length, 10);
  for (const algorithm of ['bc', 'gail', 'cgail', 'triple-gail']) {
    const t = new Trainer({ task: 'rts', algorithm, preset: 'web', episodesPerIteration: 2, bcEpochs: 1, selectorWarmEpochs: 1 }, set);
    assert.equal(t.task, 'rts');
    assert.equal(t.stateSize, 824);
    const m = t.iterate();
    assert.ok(Number.isFinite(m.seconds), algorithm);
    if (algorithm === 'bc') {
      // the charts' lines for what learns nothing, on the validation games
      const refs = t.references();
      assert.deepEqual(refs.map((r) => r.label), ['chance', 'always anti-SIMPLE', 'sighting rule', 'fogged ceiling']);
      assert.ok(refs.every((r) => r.metric === 'selectionAccuracy' && r.value >= 0 && r.value <= 1));
      assert.ok(refs[3].value >= 0.5, 'the ceiling is at least a coin');
    }
    const e = t.evaluateRts({ split: 'validation', episodes: 4 });
    assert.throws(() => t.evaluate(), /evaluateRts/);
    for (const row of [e.vsSimple, e.vsHitNRun]) {
      assert.equal(row.report.games, 4, algorithm);
      assert.ok(row.selectionAccuracy >= 0 && row.selectionAccuracy <= 1, algorithm);
    }
    if (algorithm === 'triple-gail') {
      const d = t.agent().act(new RtsGame({ seed: 1 }).state(), new Float32Array(9));
      assert.equal(d.action.length, 9);
      assert.ok(d.action.every((x) => x === 0 || x === 1), 'flags');
      assert.equal(d.probabilities.length, 2);
      const agent = Agent.load(t.save());
      const g = new RtsGame({ seed: 5 });
      const s = agent.playRts(g);
      assert.ok(s.label === 0 || s.label === 1);
      assert.equal(g.tick, 50);
      assert.throws(() => agent.step(new Sim()), /Mini-RTS model/);
      const again = Trainer.load(t.save(), set);
      assert.equal(again.iteration, 1);
    }
    t.free();
  }
  // the ablations: one action (the primary flag) and the current frame alone
  const cat = new Trainer({ task: 'rts', algorithm: 'bc', preset: 'web', rtsInput: { head: 'categorical', memory: false } }, set);
  assert.equal(cat.stateSize, 810);
  cat.iterate();
  const one = cat.agent().act(new RtsGame({ seed: 1 }).state().slice(0, 810), new Float32Array(9));
  assert.equal(one.action.reduce((a, b) => a + b, 0), 1, 'one-hot');
  const back = Trainer.load(cat.save(), set);
  assert.equal(back.stateSize, 810, 'a saved ablation reloads as itself');
  const cg = new RtsGame({ seed: 2 });
  Agent.load(cat.save()).playRts(cg);
  assert.equal(cg.tick, 50, 'a current-frame model plays a game');
  back.free(); cat.free(); cg.free();
  assert.throws(() => new Trainer({ task: 'rts', rtsInput: { head: 'gaussian-ish' } }, set), /rtsInput/);
  const driving = DemoSet.synthetic({ seed: 1, perSkill: 2, validationPerSkill: 1, testPerSkill: 1 });
  assert.throws(() => new Trainer({ task: 'rts' }, driving), /DemoSet.minirts/);
  assert.throws(() => new Trainer({ task: 'driving' }, set), /the demonstrations are for 'rts'/);
  const implied = new Trainer({ preset: 'web' }, set);  // the demonstrations name the task
  assert.equal(implied.task, 'rts');
  implied.free();
  assert.throws(() => new Trainer({ task: 'chess' }, set), /task must be one of driving, rts, got "chess"/);
  assert.throws(() => DemoSet.minirts({ train: 0 }), /must each be at least one game/);
  assert.throws(() => DemoSet.minirts({ trian: 3 }), /trian/);
});

test('a recorded drive exports as NGSIM CSV that reads back into the demonstration pipeline', async () => {
  const { Simulator, DemoSet } = await import('../../pkg/triple_gail.js');
  const sim = new Simulator({ seed: 4, density: 20 });
  assert.throws(() => sim.recordingCsv(), /not recording/);
  sim.startRecording();
  let steps = 0;
  while (!sim.step(sim.autopilotAction()).done) steps++;
  assert.equal(sim.recordedFrames, steps + 1);
  const csv = sim.recordingCsv();
  assert.match(csv.split('\n')[0], /Vehicle_ID.*Frame_ID.*Local_X.*Local_Y/);
  const rows = csv.trim().split('\n').length - 1;
  assert.ok(rows > 20 * steps, `${rows} rows for ${steps} frames`);
  // the rules label what the file holds; a single short drive is too short for a window, and
  // the refusal says why
  assert.throws(() => DemoSet.fromNgsim(csv, { location: 'synthetic-i80' }),
    /no demonstrations in ngsim: none of its \d+ cars has a labelled window: one needs 13 s of driving/);
  sim.reset(5);
  assert.equal(sim.recordedFrames, 0, 'a reset ends the recording');
  sim.free();
});

test('a drive recorded on the I-80 road labels into demonstrations that train and are measured', async () => {
  const { Simulator, DemoSet, Trainer, layout } = await import('../../pkg/triple_gail.js');
  const road = layout().i80Road;
  assert.equal(road.lengthM, 503);
  // a slowish drive (15 m/s): 13 s windows with 1.5 times that of traffic after their start fit
  const sim = new Simulator({ seed: 4, density: 20, road, egoSpeed: 15 });
  sim.startRecording();
  let info;
  while (!(info = sim.step(sim.autopilotAction())).done);
  assert.equal(info.outcome, 'reachedEnd');
  assert.ok(info.distanceM > 400, `${info.distanceM} m driven`);
  const csv = sim.recordingCsv();
  // the default shares hold out periods too short for a window; the page's shares keep them all
  const all = DemoSet.fromNgsim(csv, { location: 'synthetic-i80', validationShare: 0, testShare: 0 });
  assert.ok(all.length >= 5, `${all.length} demonstrations`);
  assert.equal(all.indices('train').length, all.length);
  const trainer = new Trainer({ preset: 'web', algorithm: 'bc', iterations: 1 }, all);
  // nothing measured on validation demonstrations that do not exist: the chart draws chance alone
  assert.deepEqual(trainer.references().map((r) => r.label), ['chance']);
  trainer.iterate();
  assert.throws(() => trainer.evaluate({}), /the Test split has no demonstrations/);
  const r = trainer.evaluate({ split: 'train' });
  assert.equal(r.episodes, all.length);
  assert.ok(r.successRate >= 0 && r.successRate <= 1);
  trainer.free(); all.free(); sim.free();
});

test('DemoSet: bytes round-trip (as a Worker posts them), subsets, and corrupted bytes are refused', async () => {
  const { DemoSet, Simulator } = await import('../../pkg/triple_gail.js');
  const set = DemoSet.synthetic({ seed: 1, perSkill: 3, validationPerSkill: 1, testPerSkill: 1 });
  const bytes = set.toBytes();
  assert.ok(bytes instanceof Uint8Array && bytes.length > 1000);
  assert.ok(set.heapBytes > bytes.length / 4, `${set.heapBytes} bytes held, ${bytes.length} sent`);
  const back = DemoSet.fromBytes(bytes);
  assert.equal(back.length, set.length);
  assert.equal(back.sceneCount, set.sceneCount);
  for (let i = 0; i < set.length; i++) {
    assert.deepEqual(back.info(i), set.info(i));
    assert.deepEqual(back.actions(i), set.actions(i));
  }
  // the copy replays like the original
  const sim = new Simulator({ seed: 1 });
  sim.resetFromDemo(back, 0);
  assert.ok(sim.step(back.actions(0).slice(0, 2)).done === false);
  const sub = set.subset(Uint32Array.from([set.length - 1, 0]));
  assert.equal(sub.length, 2);
  assert.deepEqual(sub.info(0).skill, set.info(set.length - 1).skill);
  assert.throws(() => set.subset(Uint32Array.from([0, 0])), /picked twice/);
  assert.throws(() => set.subset(new Uint32Array(0)), /at least one/);
  const bad = bytes.slice();
  bad[bad.length >> 1] ^= 1;
  assert.throws(() => DemoSet.fromBytes(bad), /checksum does not match/);
  assert.throws(() => DemoSet.fromBytes(new Uint8Array(10)), /TGDEMOS3/);
  const rts = DemoSet.minirts({ train: 1, validation: 1, test: 1 });
  assert.throws(() => rts.toBytes(), /Mini-RTS/);
  sim.free(); set.free(); back.free(); sub.free(); rts.free();
});

test('DemoSet.benchmark builds a benchmark by its name, and the set names its task', async () => {
  const { DemoSet, layout } = await import('../../pkg/triple_gail.js');
  const rts = DemoSet.benchmark({ benchmark: 'minirts', train: 1, validation: 1, test: 1 });
  assert.equal(rts.task, 'rts');
  assert.equal(rts.length, 6);
  const direct = DemoSet.minirts({ train: 1, validation: 1, test: 1 });
  assert.equal(rts.checksum(), direct.checksum());
  rts.free(); direct.free();
  const intent = DemoSet.benchmark({ benchmark: 'i80-intent' });
  assert.equal(intent.task, 'driving');
  assert.ok(intent.info(0).intent, 'a benchmark of intents');
  intent.free();
  for (const b of layout().benchmarks) assert.ok(['driving', 'rts'].includes(b.task));
  assert.throws(() => DemoSet.benchmark({ benchmark: 'ngsim-101' }), /benchmark must be one of i80-synthetic, i80-intent, minirts, got "ngsim-101"/);
  assert.throws(() => DemoSet.benchmark({ benchmark: 7 }), /must be a benchmark's name/);
  assert.throws(() => DemoSet.benchmark('minirts'), /DemoSet.benchmark options: expected an object/);
  assert.throws(() => DemoSet.benchmark({ benchmark: 'minirts', games: 3 }), /games/);
});

test('layout: the core names what the page draws, once', async () => {
  const { layout } = await import('../../pkg/triple_gail.js');
  const L = layout();
  assert.deepEqual(L.skills, ['left', 'keep', 'right']);
  assert.deepEqual(L.rtsLabels, ['anti-simple', 'anti-hit-n-run']);
  assert.equal(L.rtsActions.length, 9);
  assert.equal(L.rtsActions[7], 'HIT_AND_RUN');
  assert.deepEqual(L.vehicleFields, ['x', 'y', 'heading', 'length', 'width', 'flags']);
  assert.deepEqual(L.vehicleFlags, { ego: 1, changingLane: 2, braking: 4, replayed: 8 });
  assert.equal(L.throughLanes, 6);
  assert.equal(L.rtsMap, 20);
  assert.equal(L.unitKinds.length, 6);
  assert.ok(L.algorithms.includes('triple-gail') && L.tasks.includes('rts'));
  // the benchmarks the page builds by name, each for its task with a title, the default first
  assert.deepEqual(L.benchmarks.map(({ name, task }) => ({ name, task })), [
    { name: 'i80-synthetic', task: 'driving' },
    { name: 'i80-intent', task: 'driving' },
    { name: 'minirts', task: 'rts' },
  ]);
  for (const b of L.benchmarks) assert.ok(b.title.length > 10, `${b.name} has a title`);
  // the omega bounds of the form are open: the core refuses 0 and 1
  assert.deepEqual(L.ranges.omega, { min: 0, max: 1, open: true });
  assert.equal(L.ranges.iterations.open, false);
});
