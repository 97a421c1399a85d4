// The npm package: `npm pack` on pkg/, installed from the tarball into a fresh project, imports
// by its name in Node (no path into this repository) and type-checks there with tsc.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, readdirSync, rmSync } from 'node:fs';
import { join, resolve, dirname } from 'node:path';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const tsc = join(root, 'tests/js/node_modules/typescript/bin/tsc');

test('the packed tarball installs, imports and type-checks in a fresh project', () => {
  const dir = mkdtempSync(join(tmpdir(), 'tg-npm-'));
  try {
    execFileSync('npm', ['pack', join(root, 'pkg'), '--pack-destination', dir, '--silent'], { stdio: 'pipe' });
    const tarball = readdirSync(dir).find((f) => f.endsWith('.tgz'));
    assert.ok(tarball, 'npm pack wrote a tarball');
    const app = join(dir, 'app');
    execFileSync('mkdir', ['-p', app]);
    writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'app', private: true, type: 'module' }));
    execFileSync('npm', ['install', join(dir, tarball), '--no-audit', '--no-fund', '--prefer-offline', '--silent'], { cwd: app, stdio: 'pipe' });
    writeFileSync(join(app, 'main.mjs'), `
import { readFileSync } from 'node:fs';
import { initSync, Simulator, DemoSet } from 'triple-gail';
initSync({ module: readFileSync(new URL('./node_modules/triple-gail/triple_gail_bg.wasm', import.meta.url)) });
const sim = new Simulator({ seed: 2 });
let info;
do { info = sim.step(sim.autopilotAction()); } while (!info.done);
const demos = DemoSet.synthetic({ seed: 1, perSkill: 2, validationPerSkill: 1, testPerSkill: 1 });
console.log(JSON.stringify({ success: info.success, steps: info.steps, demos: demos.length, lane: sim.ego().lane }));
`);
    const out = JSON.parse(execFileSync('node', ['main.mjs'], { cwd: app, encoding: 'utf8' }));
    assert.equal(out.success, true);
    assert.ok(out.steps > 50 && out.demos === 12 && out.lane >= 1, JSON.stringify(out));
    writeFileSync(join(app, 'main.ts'), `
import { Simulator, type StepInfo, type Overrides, type SimConfig } from 'triple-gail';
const config: Overrides<SimConfig> = { seed: 1, density: 20 };
const sim = new Simulator(config);
const info: StepInfo = sim.step(sim.autopilotAction());
export const done: boolean = info.done;
// @ts-expect-error a typed config refuses a string density
new Simulator({ density: 'dense' });
`);
    writeFileSync(join(app, 'tsconfig.json'), JSON.stringify({
      compilerOptions: { target: 'es2022', module: 'es2022', moduleResolution: 'bundler', strict: true, noEmit: true, lib: ['es2022', 'esnext.disposable', 'dom'] },
      files: ['main.ts'],
    }));
    execFileSync('node', [tsc, '-p', app], { cwd: app, stdio: 'pipe' });
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
