// The generated declarations type every config, report and info object: no `any` outside the
// raw wasm exports. (tsc over tests/js/api.ts, run by `make test`, checks the API uses them.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

const dts = readFileSync(new URL('../../pkg/triple_gail.d.ts', import.meta.url), 'utf8');

test('no any in the declarations of the JS API', () => {
  // InitOutput describes the raw wasm exports (pointers and externrefs), not the API
  const api = dts.replace(/export interface InitOutput \{[\s\S]*?\n\}/, '');
  assert.ok(api.length < dts.length, 'the raw export interface was found and set aside');
  const code = api.replace(/\/\*[\s\S]*?\*\//g, '').replace(/\/\/.*$/gm, '');
  const anys = code.split('\n').filter((l) => /\bany\b/.test(l));
  assert.deepEqual(anys, [], 'declarations typed `any`');
});

test('every config, report and info type is declared and used by the API', () => {
  for (const name of ['SimConfig', 'StepInfo', 'EgoView', 'RoadView', 'SkillCounts', 'DemoInfo',
    'TrainConfig', 'IterationMetrics', 'EvalReport', 'PerSkill', 'SimBench', 'TrainBench',
    'SyntheticConfig', 'NgsimRecipe', 'LabelRules', 'Road', 'Idm', 'Mobil', 'Decision', 'AgentStep',
    'EvalOptions', 'Layout', 'TaskKind', 'RtsEvaluation', 'MatchReport', 'RunEnd', 'AnyReport', 'Trained']) {
    assert.match(dts, new RegExp(`export (interface|type) ${name}\\b`), name);
  }
  for (const name of ['Split', 'Preset', 'Algorithm', 'TrafficMode', 'Outcome', 'PolicyOptimizer', 'Compute']) {
    assert.match(dts, new RegExp(`export type ${name} = "`), `${name} is a string union`);
  }
  for (const sig of [
    /step\(action: Float32Array \| number\[\]\): StepInfo;/,
    /ego\(\): EgoView;/,
    /constructor\(config: Overrides<SimConfig> \| undefined\)/,
    /iterate\(\): IterationMetrics;/,
    /evaluate\(options: EvalOptions \| undefined\): EvalReport;/,
    /evaluateRunEnd\(\): RunEnd;/,
    /train\(until: number, onIteration: \(metrics: IterationMetrics\) => boolean \| void\): Promise<Trained>;/,
    /info\(index: number\): DemoInfo;/,
    /step\(sim: Simulator, command\?: number \| null\): AgentStep;/,
  ]) {
    assert.match(dts, sig);
  }
});
