// Type-checked by `tsc -p tests/js` in `make test` (never run): the whole JS API of the wasm
// package against its generated declarations, pkg/triple_gail.d.ts. The @ts-expect-error lines
// prove the types are real: tsc fails if a wrong call type-checks.
import init, {
  initSync, Simulator, DemoSet, Trainer, Agent, benchSim, benchTrain, RtsGame, benchRts, variants,
  benchPolicySteps, initGpu, gpuCompiled, layout,
} from '../../pkg/triple_gail.js';
import type {
  Overrides, Complete, SimConfig, StepInfo, EgoView, RoadView, SkillCounts, DemoInfo, Split, Preset,
  TrainConfig, IterationMetrics, EvalReport, Decision, AgentStep, SimBench, TrainBench,
  SyntheticConfig, NgsimRecipe, EvalOptions, PerSkill, Outcome, TrafficMode, Algorithm,
  RtsEvaluation, MatchReport, Reference, TaskKind, RunEnd, AnyReport, PolicyStepsBench, Phases, Compute, Layout,
  IntentOptions, IntentDemo, ControllerOptions, ModeReport, Controller, LabelSource,
  Drive, EvalTraffic, CommandedReport, Controllability, PhaseReport, PhaseScore, SelectionByPhase,
  BenchmarkName, Trained,
} from '../../pkg/triple_gail.js';

declare const wasmBytes: Uint8Array;
declare const ngsimText: string;

export async function everything(): Promise<number> {
  await init();
  initSync({ module: wasmBytes });

  // the simulator
  const simConfig: Overrides<SimConfig> = { seed: 1, density: 30, idm: { timeHeadway: 1.2 }, road: { laneWidthM: 3.5 } };
  const sim = new Simulator(simConfig);
  new Simulator(undefined);
  sim.reset(3);
  sim.reset(undefined);
  const step: StepInfo = sim.step(sim.autopilotAction());
  const outcome: Outcome | null | undefined = step.outcome;
  const done: boolean = step.done && step.collided && step.offRoad && step.success;
  const dist: number = step.distanceM + step.steps + sim.info().distanceM;
  const obs: Float32Array = sim.observation();
  const cars: Float32Array = sim.vehicles();
  const n: number = sim.vehicleCount + sim.observationSize + sim.timeS + obs.length + cars.length;
  const ego: EgoView = sim.ego();
  const lane: number = ego.lane + ego.x + ego.y + ego.speed + ego.heading + ego.accel + ego.steering;
  const road: RoadView = sim.road();
  const w: number = road.laneWidthM + road.lengthM + road.rampEndM + road.lanes + road.rampLane;
  const full: Complete<SimConfig> = sim.config();
  const mode: TrafficMode = full.mode;
  const seed: number = full.seed + full.density + full.road.laneWidthM + full.speedRange[1];

  // demonstrations
  const synth: Overrides<SyntheticConfig> = { seed: 1, perSkill: 6, validationPerSkill: 2, testPerSkill: 2 };
  const demos = DemoSet.synthetic(synth);
  const opts: Overrides<NgsimRecipe> = { location: 'i-80', testShare: 0.25 };
  DemoSet.fromNgsim(ngsimText, opts);
  DemoSet.fromNgsim(ngsimText, undefined);
  const split: Split = 'test';
  const counts: SkillCounts = demos.counts(split);
  demos.counts(undefined);
  const total: number = counts.left + counts.keep + counts.right + demos.length + demos.sceneCount;
  const idx: Uint32Array = demos.indices('train');
  const info: DemoInfo = demos.info(idx[0]);
  const label: number = info.label + info.frames + info.startFrame + info.vehicle + info.scene;
  const skill: string = info.skill;
  const event: number | null | undefined = info.eventFrame;
  // i80-intent: the intents' records, the controllers and their modes
  const io: IntentOptions = { seed: 1, beta: 0, kappa: 0.5 };
  const intents = DemoSet.intent(io);
  DemoSet.intent(undefined);
  const rec: IntentDemo | null | undefined = intents.info(0).intent;
  const commit: number = rec ? rec.commitFrame + rec.probabilities[1] + rec.destinationM : 0;
  const co: ControllerOptions = { controller: 'intent-autopilot', label: 'sampled', modes: 10, commanded: true, traffic: 'reactive' };
  const ce: EvalReport = intents.evaluateController(co);
  const mr: ModeReport | undefined = ce.modes;
  const cr: CommandedReport | undefined = ce.commanded;
  const ctl: Controllability | undefined = cr?.controllability;
  const ctlMin: number | null | undefined = ctl?.min;
  const cross: number | null | undefined = cr?.crossingTimeErrorS.left;
  const tv: number = (mr ? mr.modeTv + mr.noiseFloor + mr.skillFrequencies.experts[0] : 0) + ce.successRate + commit
    + (cr ? cr.klPerCommandedSkill.keep + cr.trueLabelCeiling : 0) + (ctlMin ?? 0) + (cross ?? 0);
  // @ts-expect-error: not a traffic
  intents.evaluateController({ traffic: 'teleport' });
  const c2: Controller = 'zero';
  const l2: LabelSource = 'true';
  demos.evaluateController({ controller: c2, label: l2 });
  // @ts-expect-error: no such controller
  demos.evaluateController({ controller: 'fly' });
  const shortState: Float32Array = Trainer.state(new Float32Array(37), new Float32Array([1]), 41);
  // an i80-intent model's state ends with the route features, which need the front's position
  const intentState: Float32Array = Trainer.state(new Float32Array(37), new Float32Array([1]), 50, 240);
  const track: Float32Array = demos.track(0);
  const o2: Float32Array = demos.observations(0);
  const acts: Float32Array = demos.actions(0);
  const sum: string = demos.checksum();
  sim.resetFromDemo(demos, 0);
  sim.resetFromDemo(demos, 0, true);

  // training
  const preset: Preset = 'web';
  const algorithm: Algorithm = 'triple-gail';
  const trainConfig: Overrides<TrainConfig> = { algorithm, preset, seed: 1, trpo: { maxKl: 0.02 } };
  const t = new Trainer(trainConfig, demos);
  const m: IterationMetrics = t.iterate();
  const trained: Trained = await t.train(3, (metrics: IterationMetrics) => metrics.iteration < 2);
  const runs: number = trained.iterations + trained.iteration + (trained.stopped ? 1 : 0);
  await t.train(4, () => {});
  // @ts-expect-error the callback gets the metrics, not a number of iterations
  await t.train(4, (metrics: string) => metrics.length > 0);
  const loss: number = m.discLoss + m.selectorLoss + m.valueLoss + m.meanReward + m.policyKl
    + m.selectionAccuracy + m.envSteps + m.seconds + m.iteration;
  const evalOptions: EvalOptions = { episodes: 3, split: 'test', demoLabels: false, mixture: false };
  const r: EvalReport = t.evaluate(evalOptions);
  const drive: Drive = 'sample-commit';
  const traffic: EvalTraffic = 'reactive';
  const intentOptions: EvalOptions = { deploy: drive, sampleActions: false, traffic, modes: 10, commanded: true, phases: true };
  const ir: EvalReport = t.agent().evaluate(intents, intentOptions);
  const ph: PhaseReport | undefined = ir.phases;
  const byPhase: SelectionByPhase | null | undefined = ph?.closedLoop;
  const rulePhases: SelectionByPhase | undefined = intents.evaluateController({ phases: true }).phases?.hindsightRule;
  const ps1: PhaseScore | undefined = byPhase?.beforeDecision;
  const phaseScore: number = (ps1 ? ps1.accuracy + ps1.nll + ps1.calibrationError + ps1.steps : 0)
    + (rulePhases ? rulePhases.afterCrossing.accuracy : 0);
  // @ts-expect-error: not a deployment
  t.evaluate({ deploy: 'greedy' });
  t.evaluate(undefined);
  const end: RunEnd = t.evaluateRunEnd();
  const endSplit: Split = end.split;
  const experts: [number, number] | undefined = end.experts;
  const endReport: AnyReport = end.report;
  const endRate: number = 'vsSimple' in endReport ? endReport.vsSimple.report.winRate : endReport.skillSuccessRate;
  const kl: PerSkill = r.klPerSkill;
  const score: number = r.successRate + r.meanDistanceM + r.collisionRate + r.episodes + r.meanSteps
    + kl.left + kl.keep + kl.right + r.laneChangeCompletion.right;
  const sel: number | null | undefined = r.selectionAccuracy;
  const state: Float32Array = Trainer.state(obs, new Float32Array([5]));
  const d: Decision = t.agent().act(state, new Float32Array(2));
  const d2: Decision = t.agent().act(state, new Float32Array(2), 2);
  // @ts-expect-error: a decision is the agent's (trainer.agent().act)
  t.act(state, new Float32Array(2));
  const probs: Float32Array = d.probabilities;
  const a: Float32Array = d2.action;
  const cfg: Complete<TrainConfig> = t.config;
  const iters: number = cfg.iterations + cfg.omega + cfg.lambdaG.max + cfg.generator.input[0]
    + t.iteration + t.stateSize;
  const bytes: Uint8Array = t.save();
  const u: Trainer = Trainer.load(bytes, demos);

  // deployment
  const agent: Agent = Agent.load(bytes);
  const agent2: Agent = u.agent();
  const s: AgentStep = agent.step(sim);
  const told: AgentStep = agent.step(sim, 2);
  const driven: number | undefined = told.driven;
  const conditioned: boolean = agent.isConditioned;
  const checked: TrainConfig = Trainer.checkConfig({ preset: 'web', omega: 0.5 });
  const chosen: number = s.label + s.argmax + s.action[0] + s.probabilities[0];
  const d3: Decision = agent2.act(state, new Float32Array(2));
  const sizes: number = agent.stateSize + agent.hysteresisSteps + Number(agent.hasSelector);

  // benchmarks
  const sb: SimBench = benchSim(30, 1);
  const tb: TrainBench = benchTrain('web', 1);
  const speed: number = sb.vehicleStepsPerS + sb.ratioToIntegrationOnly + tb.secondsPerIteration
    + tb.ratioToReplay;
  const phases: Phases = tb.phases;
  const ps: PolicyStepsBench = benchPolicySteps(10, 256);
  const rates: number = phases.policy + phases.update + ps.stepsPerS + ps.parameters;

  // wrong types do not compile
  // @ts-expect-error an unknown field
  new Simulator({ dencity: 3 });
  // @ts-expect-error a string for a number
  new Simulator({ density: 'high' });
  // @ts-expect-error not a traffic mode
  new Simulator({ mode: 'teleport' });
  // @ts-expect-error a nested field of the wrong type
  new Simulator({ road: { laneWidthM: 'wide' } });
  // @ts-expect-error not a preset
  new Trainer({ preset: 'huge' }, demos);
  // where the networks run: the CPU by default, the GPU after initGpu() in a gpu build
  const where: Compute = gpuCompiled() ? 'gpu' : 'cpu';
  if (where === 'gpu') await initGpu();
  const onIt: Compute = new Trainer({ preset: 'web', compute: where }, demos).compute;
  Trainer.load(bytes, demos, onIt);
  // @ts-expect-error not a backend
  new Trainer({ compute: 'tpu' }, demos);
  // @ts-expect-error not a split
  demos.indices('dev');
  // @ts-expect-error reports are not strings
  const wrong: string = r.successRate;
  // @ts-expect-error metrics have no such field
  m.notAMetric;

  // Mini-RTS
  const game = new RtsGame({ seed: 2, opponent: 'hit-n-run', side: 1 });
  const over: boolean = game.step(5);
  const result: 'win' | 'loss' | 'tie' | null = game.outcome;
  const planes: Float32Array = game.observation();
  const units: Float32Array = game.units();
  const seen: Uint8Array = game.visible();
  const remembered: Float32Array = game.memory();
  const flagsOver: boolean = game.stepFlags(0b100000010);
  const memoryNames: string[] = layout().memoryFields;
  // @ts-expect-error not a built-in AI
  new RtsGame({ opponent: 'rush' });
  const rtsSet = DemoSet.minirts({ train: 3 });
  // a benchmark by its name, with its builder's options
  const byName = DemoSet.benchmark({ benchmark: 'minirts', train: 3 });
  const benchTask: TaskKind = byName.task;
  DemoSet.benchmark({ benchmark: 'i80-intent', beta: 0 });
  DemoSet.benchmark(undefined);
  const named: BenchmarkName[] = layout().benchmarks;
  // @ts-expect-error not a benchmark
  DemoSet.benchmark({ benchmark: 'ngsim-101' });
  new Trainer({ task: 'rts', rtsInput: { selector: 'opponent', clock: true } }, rtsSet).free();
  // @ts-expect-error not a selector
  new Trainer({ task: 'rts', rtsInput: { selector: 'oracle' } }, rtsSet);
  const rt = new Trainer({ task: 'rts', algorithm: 'bc' }, rtsSet);
  const lines: Reference[] = rt.references();
  const lineValue: number = lines[0].value;
  new Trainer({ task: 'rts', rtsInput: { head: 'categorical', memory: false } }, rtsSet).free();
  // @ts-expect-error not a head
  new Trainer({ task: 'rts', rtsInput: { head: 'softmax' } }, rtsSet);
  // @ts-expect-error not a task
  new Trainer({ task: 'chess' }, rtsSet);
  const rtsOpts: EvalOptions = { split: 'validation', episodes: 10 };
  const kind: TaskKind = rt.task;
  const ev: RtsEvaluation = rt.evaluateRts(rtsOpts);
  const rep: MatchReport = ev.vsSimple.report;
  const rate: number = rep.winRate + ev.vsHitNRun.selectionAccuracy;
  const played: AgentStep = Agent.load(rt.save()).playRts(game);
  const engine: MatchReport = benchRts(2);
  const vs = variants();
  const firstVariant = new Trainer({ ...vs[0].overrides, preset: 'web' }, demos);
  firstVariant.free();
  const rtsSum = [engine.ticksPerS, over, result, planes.length, units.length, seen.length, rate, played.label,
    remembered.length, flagsOver, memoryNames.length, lineValue].length;
  game.free(); rt.free(); rtsSet.free();

  agent.free(); agent2.free(); u.free(); t.free(); demos.free(); sim.free(); intents.free();
  return [done, runs, dist, n, lane, w, seed, total, label, loss, score, iters, chosen, sizes, speed, tv, phaseScore, endRate, endSplit.length, experts?.[0] ?? 0]
    .map(Number).reduce((x, y) => x + y, 0)
    + [outcome, mode, skill, event, sel, sum, wrong].length + track.length + o2.length + acts.length
    + probs.length + a.length + d3.label + rtsSum;
}

// the core's names and layouts, as the page reads them
const L: Layout = layout();
const flagBits: number = L.vehicleFlags.ego | L.vehicleFlags.changingLane;
const omegaOpen: boolean = L.ranges.omega.open;
const firstAction: string = L.rtsActions[0];
// @ts-expect-error the layout's lists are strings
const notANumber: number = L.skills[0];
