// The demo page in Debian's headless Chromium: traffic moves, play/pause works, no console errors.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import { spawn } from 'node:child_process';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch, openPage } from './browser.mjs';
import { serve } from '../../scripts/serve.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const PORT = 18080 + (process.pid % 1000);
let server, browser;

before(async () => {
  server = await serve(root, PORT);
  browser = await launch();
});

after(async () => {
  await browser?.close();
  server?.close();
});

const snap = (page) => page.evaluate(() => document.getElementById('road').toDataURL());

test('the page streams traffic and play/pause works', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 520 });
  const a = await snap(page);
  await page.waitForTimeout(600);
  const b = await snap(page);
  assert.notEqual(a, b, 'canvas changes while playing');
  await page.click('#play');
  assert.equal(await page.textContent('#play'), 'Play');
  await page.waitForTimeout(200);
  const c = await snap(page);
  await page.waitForTimeout(500);
  const d = await snap(page);
  assert.equal(c, d, 'canvas frozen while paused');
  await page.click('#play');
  await page.waitForTimeout(500);
  assert.notEqual(await snap(page), d, 'canvas moves again after play');
  // single step while paused: one step of 0.1 s
  await page.click('#play');
  const t0 = Number(await page.textContent('#hud-time'));
  await page.click('#step');
  assert.equal(Number(await page.textContent('#hud-time')), Math.round((t0 + 0.1) * 10) / 10);
  await page.click('#play');
  // turbo runs without drawing, far faster than real time (10 steps/s)
  await page.selectOption('#speed', 'turbo');
  await page.waitForTimeout(2500);
  const sps = Number(await page.textContent('#hud-sps'));
  assert.ok(sps > 200, `turbo: ${sps} steps/s`);
  await page.selectOption('#speed', '1');
  // a new seed resets the episode
  await page.fill('#seed', '42');
  await page.click('#reset');
  assert.ok(Number(await page.textContent('#hud-cars')) > 5);
  // the demonstration picker replays a labelled demo, the ego coloured by its label
  await page.click('#load-demos');
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('ready: 351 demos'), null, { timeout: 60000 });
  // the benchmark's demonstrations in the Worker: within the speed issue's 30 MB (28 MB, README)
  const inWorker = Number((await page.textContent('#status')).match(/(\d+) MB in the Worker/)[1]);
  assert.ok(inWorker <= 30, `${inWorker} MB in the Worker`);
  const options = await page.$$eval('#demo option', (os) => os.map((o) => o.textContent));
  assert.equal(options.length, 351);
  const right = options.findIndex((t) => t.includes('right'));
  await page.selectOption('#demo', String(right));
  await page.waitForTimeout(300);
  assert.match(await page.textContent('#demo-info'), /^right/);
  const e = await snap(page);
  await page.waitForTimeout(500);
  assert.notEqual(await snap(page), e, 'the demo replays');
  // the pretrained model drives the test demonstrations at once, its skill on the HUD
  await page.click('#pretrained');
  await page.waitForFunction(() => /^(left|keep|right) \(/.test(document.getElementById('hud-skill').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#demo-info'), /^model driving test demo #\d+/);
  assert.match(await page.textContent('#train-status'), /^pretrained model \(\d+ bytes\)/);
  assert.equal(await page.$$eval('#skill-bars .skill-bar', (bs) => bs.length), 3, 'the selector as three bars');
  // Density during a model's drive keeps the demonstration it drives
  await page.waitForFunction(() => Number(document.getElementById('hud-time').textContent) > 0.5, null, { timeout: 30000 });
  const driving = await page.textContent('#demo-info');
  const tBefore = Number(await page.textContent('#hud-time'));
  await page.$eval('#density', (el) => { el.value = '40'; el.dispatchEvent(new Event('change')); });
  await page.waitForTimeout(150);
  const tAfter = Number(await page.textContent('#hud-time'));
  assert.equal(await page.textContent('#demo-info'), driving, 'still the same demo');
  assert.ok(tAfter >= tBefore, `the same episode goes on (${tBefore} -> ${tAfter} s), not fresh traffic`);
  // leaving the drive for a replay or live traffic takes its skill readout with it
  await page.click('#replay');
  await page.waitForTimeout(200);
  assert.equal(await page.textContent('#hud-skill'), '-', 'no model skill on a replay');
  assert.equal(await page.$$eval('#skill-bars .skill-bar', (bs) => bs.length), 0);
  await page.click('#pretrained');
  await page.waitForFunction(() => /^(left|keep|right) \(/.test(document.getElementById('hud-skill').textContent), null, { timeout: 30000 });
  await page.click('#traffic');
  await page.waitForTimeout(200);
  assert.equal(await page.textContent('#hud-skill'), '-', 'no model skill in live traffic');
  await page.click('#pretrained');
  await page.waitForFunction(() => /^(left|keep|right) \(/.test(document.getElementById('hud-skill').textContent), null, { timeout: 30000 });
  // keyboard driving: the up arrow speeds the ego up, the down arrow slows it, and the selector of
  // the loaded (pretrained) model reads the driver's skill
  await page.click('#drive-keyboard');
  assert.equal(await page.getAttribute('#drive-keyboard', 'aria-pressed'), 'true');
  await page.waitForTimeout(300);
  const speed = async () => Number(await page.textContent('#hud-speed'));
  const v0 = await speed();
  await page.keyboard.down('ArrowUp');
  await page.waitForTimeout(1500);
  await page.keyboard.up('ArrowUp');
  const v1 = await speed();
  assert.ok(v1 > v0 + 1, `accelerates: ${v0} -> ${v1}`);
  await page.keyboard.down('KeyS');
  await page.waitForTimeout(1000);
  await page.keyboard.up('KeyS');
  const v2 = await speed();
  assert.ok(v2 < v1 - 1, `brakes: ${v1} -> ${v2}`);
  assert.match(await page.textContent('#hud-skill'), /^(left|keep|right) \(/);
  // record the drive, export it as NGSIM CSV, and send it through the labelling rules
  // (3.5 s of driving: NGSIM reading keeps vehicles with at least 30 rows)
  await page.click('#record');
  await page.keyboard.down('ArrowUp');
  await page.waitForTimeout(800);
  await page.keyboard.up('ArrowUp');
  await page.waitForTimeout(2700);
  await page.click('#record');
  assert.match(await page.textContent('#record-info'), /^recorded \d+ frames/);
  const [csvDl] = await Promise.all([page.waitForEvent('download'), page.click('#export-csv')]);
  const csvPath = join(root, 'target', 'my-drive.csv');
  await csvDl.saveAs(csvPath);
  const { readFileSync: readCsv } = await import('node:fs');
  assert.match(readCsv(csvPath, 'utf8').split('\n')[0], /Vehicle_ID.*Frame_ID/);
  // a few seconds of driving give no demonstration, and the page says why
  await page.click('#record-to-demos');
  await page.waitForFunction(() => /^the file was refused: no demonstrations in my-drive\.csv: /.test(document.getElementById('ngsim-summary').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#ngsim-summary'), /labelled window: one needs 13 s of driving|cross a boundary/);
  // an episode that ends while recording is counted once, and the recording says why it stopped
  await page.click('#record');
  await page.selectOption('#speed', '20');
  const before = Number(await page.textContent('#hud-episodes'));
  await page.keyboard.down('ArrowLeft');
  const after = await page.waitForFunction((n) => {
    const v = Number(document.getElementById('hud-episodes').textContent);
    return v !== n ? v : false;
  }, before, { timeout: 60000 });
  await page.keyboard.up('ArrowLeft');
  assert.equal(await after.jsonValue(), before + 1, 'one episode ended, one counted');
  assert.match(await page.textContent('#record-info'), /^recorded \d+ frames .*; the recording stopped because the episode ended: (a collision|the car left the road|the end of the road|the time limit)$/);
  await page.selectOption('#speed', '1');
  await page.click('#drive-keyboard');
  mkdirSync(join(root, 'target'), { recursive: true });
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: join(root, 'target', 'page.png') });
  assert.deepEqual(errors, [], 'no console errors');
  await page.close();
});

test('the trainer runs in a module Worker, and the page trains with it', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 560 });
  const out = await page.evaluate(() => new Promise((resolve, reject) => {
    const w = new Worker('./trainer-worker.js', { type: 'module' });
    const metrics = [];
    w.onerror = (e) => reject(new Error(e.message));
    w.onmessage = (e) => {
      const m = e.data;
      if (m.type === 'metrics') metrics.push(m.metrics);
      if (m.type === 'error') reject(new Error(m.message));
      if (m.type === 'done') {
        w.terminate();
        resolve({ metrics, report: m.report, bytes: m.model.length, isBytes: m.model instanceof Uint8Array });
      }
    };
    w.postMessage({
      type: 'train',
      config: { preset: 'web', seed: 1, iterations: 2, episodesPerIteration: 4, bcEpochs: 1 },
      demos: { seed: 1, perSkill: 6, validationPerSkill: 2, testPerSkill: 2 },
    });
  }));
  assert.equal(out.metrics.length, 2);
  for (const k of ['discLoss', 'selectorLoss', 'meanReward', 'selectionAccuracy', 'envSteps']) {
    assert.ok(Number.isFinite(out.metrics[1][k]), k);
  }
  assert.equal(out.report.episodes, 6);
  assert.ok(out.report.successRate >= 0 && out.report.successRate <= 1);
  assert.ok(out.isBytes && out.bytes > 1000);
  // every variant of the CLI can be picked; the page's own form trains the chosen one while the
  // canvas keeps drawing, with the progress bar and the charts following the iterations
  const algos = await page.$$eval('#algorithm option', (os) => os.map((o) => o.value));
  for (const a of ['bc', 'bc+label', 'gail', 'cgail', 'triple-gail', 'triple-gail-no-re', 'triple-gail-no-rg']) {
    assert.ok(algos.includes(a), `${a} in ${algos}`);
  }
  await page.selectOption('#algorithm', 'triple-gail');
  // enough iterations that Stop lands before the end (an iteration takes a fraction of a second)
  await page.fill('#iterations', '20');
  const blankChart = await page.evaluate(() => document.getElementById('chart-discLoss').toDataURL());
  await page.click('#train');
  await page.waitForFunction(() => document.getElementById('progress').value >= 2, null, { timeout: 120000 });
  const eta = (await page.textContent('#train-status')).match(/^iteration (\d+)\/20, [\d.]+ it\/s, (\d+) s left/);
  assert.ok(eta, await page.textContent('#train-status'));
  // the first ETA is the iterations', not the demonstrations' build (about 20 s) and the warm start
  assert.ok(Number(eta[2]) < 150, `an honest first ETA: ${eta[0]}`);
  assert.equal(await page.$$eval('#charts canvas', (cs) => cs.length), 6);
  assert.notEqual(await page.evaluate(() => document.getElementById('chart-discLoss').toDataURL()), blankChart, 'the chart draws');
  // the selection chart's lines for what learns nothing come from the core, on validation data
  const sel = await page.getAttribute('#chart-selectionAccuracy', 'aria-label');
  const line = (name) => Number((sel.match(new RegExp(`${name} ([\\d.]+)`)) ?? [])[1]);
  assert.ok(Math.abs(line('chance') - 1 / 3) < 1e-3, sel);
  assert.ok(line('most frequent label') > 0.33 && line('most frequent label') < 1, sel);
  assert.ok(line('displacement rule') > line('chance'), sel);
  await page.click('#stop');
  await page.waitForFunction(() => document.getElementById('train-status').textContent.startsWith('done'), null, { timeout: 120000 });
  assert.match(await page.textContent('#train-status'), /test success \d\.\d\d, skill success \d\.\d\d, selection accuracy \d\.\d{3}/);
  assert.equal(await page.isVisible('#metrics-table'), true);
  // resume continues the same run to the total
  const stoppedAt = await page.evaluate(() => document.getElementById('progress').value);
  assert.ok(stoppedAt < 20, `stopped at ${stoppedAt}`);
  assert.equal(await page.isEnabled('#resume'), true, 'a stopped run can be resumed');
  await page.click('#resume');
  await page.waitForFunction(() => /^done at iteration 20/.test(document.getElementById('train-status').textContent), null, { timeout: 120000 });
  // a finished run has nothing to resume, until the form asks for more iterations
  assert.equal(await page.isEnabled('#resume'), false, 'Resume after a finished run');
  await page.fill('#iterations', '21');
  assert.equal(await page.isEnabled('#resume'), true);
  // another algorithm is another run: Resume would continue the old one, so it waits and says why
  await page.selectOption('#algorithm', 'gail');
  assert.equal(await page.isEnabled('#resume'), false, 'no Resume for another algorithm');
  assert.match(await page.getAttribute('#resume', 'title'), /^Resume continues the last run \(triple-gail, seed 1, web\)/);
  await page.selectOption('#algorithm', 'triple-gail');
  assert.equal(await page.isEnabled('#resume'), true);
  await page.fill('#iterations', '20');
  assert.equal(await page.isEnabled('#resume'), false);
  // the model round-trips through Download and Load
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#save-model')]);
  assert.equal(dl.suggestedFilename(), 'triple-gail.bin', 'named by its algorithm, once');
  const saved = join(root, 'target', 'page-model.bin');
  await dl.saveAs(saved);
  await page.setInputFiles('#load-model', saved);
  await page.waitForFunction(() => document.getElementById('train-status').textContent.startsWith('loaded page-model.bin'), null, { timeout: 30000 });
  // a corrupted model file is refused in the error panel, and the page goes on
  const { readFileSync, writeFileSync } = await import('node:fs');
  const bad = readFileSync(saved); bad[bad.length >> 1] ^= 0xff;
  writeFileSync(join(root, 'target', 'corrupt.bin'), bad);
  await page.setInputFiles('#load-model', join(root, 'target', 'corrupt.bin'));
  await page.waitForSelector('#error-panel:not([hidden])', { timeout: 10000 });
  assert.match(await page.textContent('#error-panel'), /corrupt\.bin: .+/);
  // the last good model is kept across a reload (IndexedDB)
  await page.reload();
  await page.waitForFunction(() => document.getElementById('status').textContent === 'ready', null, { timeout: 30000 });
  assert.match(await page.textContent('#train-status'), /^restored the last model \(page-model\.bin, \d+ bytes\)/);
  assert.equal(await page.isDisabled('#drive'), false);
  // the trained model drives the ego through the test demos, its selected skill on the HUD
  await page.click('#drive');
  await page.waitForFunction(() => /^(left|keep|right) \(/.test(document.getElementById('hud-skill').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#demo-info'), /^model driving test demo #\d+/);
  // the Drive button sits below the road: the road is scrolled into view
  const seen = await page.evaluate(() => {
    const r = document.getElementById('road').getBoundingClientRect();
    return (Math.min(innerHeight, r.bottom) - Math.max(0, r.top)) / r.height;
  });
  assert.ok(seen >= 0.5, `${(100 * seen).toFixed(0)}% of the road in view`);
  const before = await snap(page);
  await page.waitForTimeout(500);
  assert.notEqual(await snap(page), before, 'the model drives');
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.waitForTimeout(300);
  await page.screenshot({ path: join(root, 'target', 'page-model.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('the Mini-RTS panel plays a game, trains a model in the Worker, and shows its selector', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 1100 });
  const rtsSnap = () => page.evaluate(() => document.getElementById('rts-canvas').toDataURL());
  // the expert plays against SIMPLE: the ticks advance and the map changes
  await page.selectOption('#rts-speed', '60');
  await page.waitForFunction(() => Number(document.getElementById('rts-tick').textContent) >= 500, null, { timeout: 30000 });
  const a = await rtsSnap();
  await page.waitForTimeout(600);
  assert.notEqual(await rtsSnap(), a, 'the game moves');
  assert.match(await page.textContent('#rts-action'), /^[A-Z_]+( \+ [A-Z_]+)*$/, 'a flag set by name');
  // the player's memory of the game, one line per value the core names
  const memory = await page.$$eval('#rts-memory li', (ls) => ls.map((l) => l.textContent));
  assert.equal(memory.length, 14, memory.join());
  assert.match(memory[0], /^melee ever seen: [01]$/);
  // the panel's algorithms and the form's bounds are the core's (omega: open at 0 and 1)
  const algos = await page.$$eval('#rts-algorithm option', (os) => os.map((o) => o.value));
  assert.ok(algos.includes('triple-gail') && algos.includes('bc') && algos.length >= 4, String(algos));
  const [lo, hi] = await page.$eval('#omega', (el) => [Number(el.min), Number(el.max)]);
  assert.ok(lo > 0 && hi < 1, `omega bounds ${lo}..${hi}`);
  // the outcome (a status region) is written when it changes, not every frame
  const writes = await page.evaluate(() => new Promise((resolve) => {
    let n = 0;
    const o = new MutationObserver((ms) => { n += ms.length; });
    o.observe(document.getElementById('rts-outcome'), { childList: true, characterData: true, subtree: true });
    setTimeout(() => { o.disconnect(); resolve(n); }, 1000);
  }));
  assert.ok(writes <= 1, `${writes} writes of #rts-outcome in 1 s`);
  // pause freezes it
  await page.click('#rts-pause');
  await page.waitForTimeout(200);
  const t = await page.textContent('#rts-tick');
  await page.waitForTimeout(400);
  assert.equal(await page.textContent('#rts-tick'), t, 'paused');
  await page.click('#rts-pause');
  // train Triple-GAIL for two iterations in the Worker, then the model plays with its selector
  await page.fill('#rts-iterations', '2');
  await page.click('#rts-train');
  await page.waitForFunction(() => document.getElementById('rts-train-status').textContent.startsWith('done'), null, { timeout: 180000 });
  assert.match(await page.textContent('#rts-train-status'), /wins \d+% vs SIMPLE, \d+% vs HIT_N_RUN \(50 validation games each\); the matched experts, deciding as often, win \d+% and \d+% of the same games$/);
  assert.equal(await page.inputValue('#rts-player'), 'model');
  await page.selectOption('#rts-opponent', 'hit-n-run');
  await page.click('#rts-start');
  await page.waitForFunction(() => /anti-(simple|hit-n-run) \d+%/.test(document.getElementById('rts-probs').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#rts-label'), /^anti-(simple|hit-n-run)$/);
  await page.locator('#rts').screenshot({ path: join(root, 'target', 'page-rts.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('live traffic runs on the I-80 road: a recorded drive labels into demonstrations, trains, and the model drives them', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 700 });
  // the autopilot's drive passes 320 m (on the 300 m default road it ended before 270 m)
  await page.selectOption('#speed', '20');
  await page.waitForFunction(() => Number(document.getElementById('hud-dist').textContent) > 320, null, { timeout: 30000 });
  // your own drive, slowed at the start so that it lasts the 20 s a demonstration needs
  await page.click('#reset');
  await page.click('#record');
  await page.keyboard.down('ArrowDown');
  await page.waitForTimeout(150);
  await page.keyboard.up('ArrowDown');
  await page.waitForFunction(() => /stopped because the episode ended/.test(document.getElementById('record-info').textContent), null, { timeout: 90000 });
  assert.match(await page.textContent('#record-info'), /the episode ended: (the end of the road|the time limit)$/);
  await page.selectOption('#speed', '1');
  await page.click('#record-to-demos');
  await page.waitForFunction(() => /^my-drive\.csv: \d+ demonstrations|refused/.test(document.getElementById('ngsim-summary').textContent), null, { timeout: 30000 });
  const summary = await page.textContent('#ngsim-summary');
  const n = Number((summary.match(/: (\d+) demonstrations/) ?? [])[1]);
  assert.ok(n >= 1, summary);
  assert.match(summary, new RegExp(`train ${n}, validation 0, test 0`));
  assert.match(summary, /Every car of the recording is labelled, yours among them: .*exactly one lane change/, 'why a drive can give none of its own');
  assert.equal(await page.inputValue('#demo-source'), 'uploaded');
  // trained on the drive, the model is measured and driven on its training demos (said so)
  await page.fill('#iterations', '1');
  await page.selectOption('#algorithm', 'bc');
  await page.click('#train');
  await page.waitForFunction(() => document.getElementById('train-status').textContent.startsWith('done'), null, { timeout: 120000 });
  assert.match(await page.textContent('#train-status'), /success on the training demos \(the set has no test demos\)/);
  await page.click('#drive');
  await page.waitForFunction(() => /^model driving train demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  assert.deepEqual(errors, []);
  await page.close();
});

test('an uploaded NGSIM file becomes demonstrations in the Worker, trains, and a bad one is refused with its line', async () => {
  const { execFileSync } = await import('node:child_process');
  const { readFileSync, writeFileSync } = await import('node:fs');
  mkdirSync(join(root, 'target'), { recursive: true });
  const csv = join(root, 'target', 'upload-scene.csv');
  // two minutes of synthetic I-80 traffic in the NGSIM CSV form, written by the CLI
  execFileSync('cargo', ['run', '--release', '--quiet', '--', 'scene', '--seed', '3', '--seconds', '120', '--density', '25', '--out', csv], { cwd: root, stdio: 'pipe' });
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 700 });
  await page.setInputFiles('#ngsim-file', csv);
  await page.waitForFunction(() => /demonstrations \(left/.test(document.getElementById('ngsim-summary').textContent), null, { timeout: 60000 });
  const summary = await page.textContent('#ngsim-summary');
  const n = Number(summary.match(/: (\d+) demonstrations/)[1]);
  assert.ok(n > 50, summary);
  assert.equal(await page.inputValue('#demo-source'), 'uploaded');
  // pick some of them: two of each split; the Worker keeps only those
  const texts = await page.$$eval('#ngsim-demos option', (os) => os.map((o) => o.textContent));
  assert.equal(texts.length, n);
  const picked = ['train', 'validation', 'test'].flatMap((split) =>
    texts.map((t, i) => [t, i]).filter(([t]) => t.includes(`(${split},`)).slice(0, 2).map(([, i]) => String(i)));
  assert.equal(picked.length, 6, texts.join('; '));
  await page.selectOption('#ngsim-demos', picked);
  await page.click('#ngsim-pick');
  await page.waitForFunction(() => /: 6 demonstrations/.test(document.getElementById('ngsim-summary').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#ngsim-summary'), /train 2, validation 2, test 2/);
  // the page stays responsive while the Worker works: the traffic keeps moving
  await page.fill('#iterations', '1');
  await page.selectOption('#algorithm', 'bc');
  await page.click('#train');
  await page.waitForFunction(() => document.getElementById('train-status').textContent.startsWith('done'), null, { timeout: 120000 });
  assert.match(await page.textContent('#train-status'), /test success/);
  // the model drives the set it was trained on: the uploaded file's test demonstrations
  await page.click('#drive');
  await page.waitForFunction(() => /^ready: 6 demos/.test(document.getElementById('status').textContent), null, { timeout: 30000 });
  await page.waitForFunction(() => /^model driving test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  assert.equal(await page.$$eval('#demo option', (os) => os.length), 6);
  // a malformed file: the error panel names the line, nothing freezes
  const lines = readFileSync(csv, 'utf8').split('\n');
  lines[50] = lines[50].replace(/^([^,]*),[^,]*,/, '$1,abc,');
  const bad = join(root, 'target', 'upload-bad.csv');
  writeFileSync(bad, lines.slice(0, 400).join('\n'));
  await page.setInputFiles('#ngsim-file', bad);
  await page.waitForSelector('#error-panel:not([hidden])', { timeout: 30000 });
  assert.match(await page.textContent('#error-panel'), /upload-bad\.csv: line 51: column 2 \(frame id\): `abc` is not a number/);
  assert.match(await page.textContent('#ngsim-summary'), /refused/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the web preset trained in the page reaches the documented quality while the page stays responsive', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 800 });
  // the form's defaults: Triple-GAIL, web preset, seed 1, 30 iterations, the synthetic benchmark
  assert.equal(await page.inputValue('#algorithm'), 'triple-gail');
  assert.equal(await page.inputValue('#preset'), 'web');
  assert.equal(await page.inputValue('#iterations'), '30');
  // the first screen's "Train your own": its progress line under the button, in view
  const line = () => page.textContent('#start-train + .hint');
  const inView = () => page.evaluate(() => {
    const r = document.querySelector('#start-train + .hint').getBoundingClientRect();
    return r.top >= 0 && r.bottom <= innerHeight && r.height > 0;
  });
  const t0 = Date.now();
  await page.click('#start-train');
  await page.waitForTimeout(500);
  assert.ok(await inView(), 'the progress line is in view');
  assert.match(await line(), /^(triple-gail: building the demonstrations|warm start|iteration)/);
  await page.waitForFunction(() => document.getElementById('progress').value >= 5, null, { timeout: 120000 });
  assert.ok(await inView(), 'still in view during the iterations');
  assert.match(await line(), /^iteration \d+\/30, \d+ s left$/);
  // responsive while the Worker trains: the road keeps moving and a click takes effect at once
  const a = await snap(page);
  await page.waitForTimeout(400);
  assert.notEqual(await snap(page), a, 'the view moves during training');
  const c0 = Date.now();
  await page.click('#play');
  assert.equal(await page.textContent('#play'), 'Play');
  assert.ok(Date.now() - c0 < 1000, `a click took ${Date.now() - c0} ms`);
  await page.click('#play');
  await page.waitForFunction(() => /^done at iteration 30/.test(document.getElementById('train-status').textContent), null, { timeout: 300000 });
  const text = await page.textContent('#train-status');
  const [, success, skill, sel] = text.match(/test success (\d\.\d\d), skill success (\d\.\d\d), selection accuracy (\d\.\d{3})/).map(Number);
  // README ("Training in the page"): a real quality bar, far above what learns nothing (chance and
  // the most frequent label select 0.333; the IDM lane keeper's skill success is about 0.33), not
  // one seed's figures (0.94 / 0.77 / 0.916 here, 0.947 / 0.827 / 0.914 natively)
  assert.ok(success >= 0.85 && skill >= 0.65 && sel >= 0.8, text);
  console.log(`web preset in Chromium: ${((Date.now() - t0) / 1000).toFixed(1)} s for 30 iterations; ${text}`);
  // the result where the progress was, and a button that lets the model drive
  assert.match(await line(), /^done: triple-gail, skill success \d+% on the test demos watch your model$/);
  assert.ok(await inView());
  await page.click('#watch-trained');
  await page.waitForFunction(() => /^model driving test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 60000 });
  assert.deepEqual(errors, []);
  await page.close();
});

/** WCAG's contrast ratio of two `rgb(...)` colours. */
function contrast(a, b) {
  const lum = (c) => {
    const [r, g, bl] = c.match(/\d+(\.\d+)?/g).slice(0, 3).map(Number).map((v) => {
      const s = v / 255;
      return s <= 0.03928 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
    });
    return 0.2126 * r + 0.7152 * g + 0.0722 * bl;
  };
  const [x, y] = [lum(a), lum(b)].sort((p, q) => q - p);
  return (x + 0.05) / (y + 0.05);
}

test('a first visit: the first screen explains and links, the pretrained model drives at once, a skill is commanded, outcomes are tallied', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 720 });
  assert.equal(await page.getAttribute('#paper-link', 'href'), 'https://arxiv.org/abs/2005.10622');
  assert.match(await page.getAttribute('#repo-link', 'href'), /^https:\/\/github\.com\/triple-gail\/triple-gail$/);
  assert.match(await page.textContent('header'), /selector.*generator.*discriminator/s);
  // the road and the three numbered actions are in the first screen
  for (const id of ['#road', '#start-watch', '#start-train', '#start-drive']) {
    const b = await page.locator(id).boundingBox();
    assert.ok(b && b.y + b.height <= 720, `${id} at ${JSON.stringify(b)}`);
  }
  assert.equal(await page.$$eval('ol.start > li', (li) => li.length), 3);
  // the HUD is not a live region (it changes every frame); the outcome line is
  assert.equal(await page.$$eval('[aria-live]', (els) => els.map((e) => e.id).join()), 'outcome-last');
  const [fg, bg] = await page.evaluate(() => [getComputedStyle(document.getElementById('status')).color,
    getComputedStyle(document.body).backgroundColor]);
  assert.ok(contrast(fg, bg) >= 4.5, `status text contrast ${contrast(fg, bg).toFixed(2)}`);
  // the training form is checked by the core before any work starts, the error beside the button
  await page.fill('#omega', '1.5');
  await page.click('#train');
  assert.match(await page.textContent('#train + .field-error'), /omega/);
  assert.equal(await page.textContent('#train-status'), 'not started: the form has an invalid value');
  assert.equal(await page.isEnabled('#train'), true, 'nothing started');
  await page.fill('#omega', '0.5');
  // a seed or a number of iterations that is not a whole number is refused in the form's words
  for (const [id, bad, words] of [['#train-seed', '-1', /^the seed must be a whole number of at least 0 \(got "-1"\)$/],
    ['#iterations', '2.5', /^the iterations must be a whole number of at least 1 \(got "2\.5"\)$/]]) {
    const was = await page.inputValue(id);
    await page.fill(id, bad);
    await page.click('#train');
    assert.match(await page.textContent('#train + .field-error'), words);
    assert.equal(await page.isEnabled('#train'), true, 'nothing started');
    await page.fill(id, was);
  }
  await page.click('#error-panel button');
  // the demonstrations are built in the background after the page is ready, not after a click
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('ready: 351 demos'), null, { timeout: 90000 });
  const commandY = async () => (await page.locator('#command-left').boundingBox()).y;
  const y0 = await commandY();
  const t0 = Date.now();
  await page.click('#start-watch');
  await page.waitForFunction(() => /^model driving test demo #\d+ \(expert: left\)/.test(document.getElementById('demo-info').textContent)
    && /^(left|keep|right) \(/.test(document.getElementById('hud-skill').textContent), null, { timeout: 30000 });
  console.log(`click to first movement of the pretrained model: ${Date.now() - t0} ms (target 3000 ms)`);
  assert.match(await page.textContent('#status'), /^ready: 351 demos/, 'nothing was built after the click');
  // the selector's probabilities: labelled bars, and a strip chart of every step so far
  assert.match(await page.textContent('#skill-bars'), /^L \d+K \d+R \d+$/);
  assert.equal(await page.isVisible('#strip'), true);
  const strip = () => page.evaluate(() => document.getElementById('strip-chart').toDataURL());
  const s0 = await strip();
  await page.waitForTimeout(500);
  assert.notEqual(await strip(), s0, 'the strip chart grows with the episode');
  // command a skill: the generator is told right, the selector's own choice is shown beside;
  // the shipped model's obedience was never measured (its benchmark has no counterfactual experts)
  assert.equal(await page.textContent('#command-measured'), 'how often it obeys is not measured for this model (the commanded runs need i80-intent)');
  assert.equal(await page.isEnabled('#command-right'), true);
  await page.click('#command-right');
  assert.equal(await page.getAttribute('#command-right', 'aria-pressed'), 'true');
  await page.waitForFunction(() => /^told right; the selector's own: (left|keep|right) \(/.test(document.getElementById('hud-skill').textContent), null, { timeout: 10000 });
  assert.equal(await page.textContent('#command-info'), 'you command right');
  // nothing jumps under the pointer: the strip's and the readout's room is reserved
  assert.equal(await commandY(), y0, 'the command buttons stay put');
  await page.keyboard.press('Digit1');
  assert.equal(await page.getAttribute('#command-left', 'aria-pressed'), 'true');
  assert.equal(await page.getAttribute('#command-right', 'aria-pressed'), 'false');
  // episodes end with a badge and a running tally; commanded ones say so
  await page.selectOption('#speed', '20');
  await page.waitForFunction(() => document.querySelectorAll('#outcome-list li').length >= 1, null, { timeout: 60000 });
  // a commanded episode is judged by the command (the last one given), the expert's skill beside
  assert.match(await page.textContent('#outcome-list li'), /^[✓✗] #\d+: told left \(expert left\): (changed (left|right)|stayed in lane|no single lane change), .+$/);
  const told = await page.textContent('#outcome-list li');
  assert.equal(told.startsWith('✓'), /: changed left, (the end of the road|the time limit)$/.test(told), told);
  await page.keyboard.press('Digit0');
  assert.equal(await page.textContent('#command-info'), 'the selector chooses');
  // the test demonstrations come in interleaved order: left, keep, right, left, ...
  await page.waitForFunction(() => document.querySelectorAll('#outcome-list li').length >= 3, null, { timeout: 120000 });
  const experts = await page.$$eval('#outcome-list li', (li) => li.map((l) => l.textContent.match(/expert (\w+)/)[1]).reverse());
  assert.deepEqual(experts.slice(0, 3), ['left', 'keep', 'right']);
  assert.match(await page.textContent('#outcome-tally'), /^\d+ episodes; on its own, the expert's skill done and arrived \d+ \(\d+%\) of \d+; commanded, obeyed without a collision \d+ \(\d+%\) of \d+; arrived \d+ \(\d+%\); collisions \d+, off the road \d+, time limit \d+$/);
  await page.selectOption('#speed', '1');
  // drive this demo: the picker's demonstration, whatever its split
  const keep = await page.$$eval('#demo option', (os) => os.findIndex((o) => /keep \(train\)/.test(o.textContent)));
  await page.selectOption('#demo', String(keep));
  await page.click('#drive-this');
  assert.equal(await page.textContent('#demo-info'), `model driving train demo #${keep} (expert: keep)`);
  // compare: Triple-GAIL drives the car and GAIL its ghost on the same demonstration, each
  // one's outcome after it
  const beforeCompare = await snap(page);
  // the tags drawn on the road, to see what the ghost's says
  await page.evaluate(() => {
    window.roadTags = new Set();
    const fill = CanvasRenderingContext2D.prototype.fillText;
    CanvasRenderingContext2D.prototype.fillText = function (text, ...rest) {
      if (this.canvas.id === 'road') window.roadTags.add(String(text));
      return fill.call(this, text, ...rest);
    };
  });
  await page.click('#compare');
  await page.waitForFunction(() => /^comparing on test demo #\d+ \(expert: left\)/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  assert.equal(await page.isDisabled('#command-left'), true, 'a comparison takes no command');
  await page.selectOption('#speed', '20');
  await page.waitForFunction(() => /^#\d+, expert left: [✓✗] Triple-GAIL: .+; [✓✗] GAIL: .+$/.test(document.getElementById('compare-info').textContent), null, { timeout: 60000 });
  // a paired badge per compared demonstration, and both models' counts
  assert.match(await page.textContent('#outcome-list li'), /^#\d+, expert left: [✓✗] Triple-GAIL: .+; [✓✗] GAIL: .+$/);
  // read in one frame: the tally and the badges as they stand after the sixth demonstration
  const [pairs, tally] = await (await page.waitForFunction(() => {
    const t = document.getElementById('outcome-tally').textContent;
    return /^compare, 6 demonstrations/.test(t) && [document.querySelectorAll('#outcome-list li.pair').length, t];
  }, null, { timeout: 120000 })).jsonValue();
  assert.equal(pairs, 6, 'six paired badges');
  assert.match(tally, /^compare, 6 demonstrations: the expert's skill done and arrived by Triple-GAIL \d, GAIL \d \((level|Triple-GAIL ahead|GAIL ahead)\)$/);
  // GAIL has no selector and takes no label: its ghost's tag names no skill
  const tags = await page.evaluate(() => [...window.roadTags]);
  const ghost = tags.filter((t) => t.startsWith('GAIL'));
  assert.ok(ghost.length > 0 && ghost.every((t) => /^GAIL( \(done\))? \(ghost\)$/.test(t)), ghost.join(' | '));
  assert.ok(tags.some((t) => /^Triple-GAIL: (left|keep|right)/.test(t)), tags.join(' | '));
  await page.selectOption('#speed', '1');
  assert.notEqual(await snap(page), beforeCompare);
  await page.screenshot({ path: join(root, 'target', 'page-compare.png') });
  // live traffic: no model, so nothing to command and no strip chart; the compare line goes
  await page.click('#traffic');
  assert.equal(await page.textContent('#compare-info'), '');
  assert.equal(await page.isDisabled('#command-keep'), true);
  assert.equal(await page.isHidden('#strip'), true);
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: join(root, 'target', 'page-first-screen.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('one view mode at a time: a recording is stopped and kept on leaving, Watch leaves Compare, the loop survives', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 800 });
  // a Watch click 2 s after load with the machine busy (a CPU hog beside the browser): the car
  // moves within 5 s (on the shipped first-drive demonstrations, before the Worker has built the
  // benchmark), and the text beside the button changes within 0.3 s and at least once a second
  // until then
  const hog = spawn(process.execPath, ['-e', 'for (;;) {}'], { stdio: 'ignore' });
  try {
    await page.waitForTimeout(2000);
    await page.evaluate(() => {
      const hint = document.querySelector('#start-watch + .hint');
      window.watchLog = { changes: [], clicked: 0, moved: 0 };
      new MutationObserver(() => window.watchLog.changes.push({ t: performance.now(), text: hint.textContent }))
        .observe(hint, { childList: true, characterData: true, subtree: true });
      const time = document.getElementById('hud-time');
      const info = document.getElementById('demo-info');
      const t0 = time.textContent;
      new MutationObserver(() => {
        if (!window.watchLog.moved && /^model driving/.test(info.textContent) && time.textContent !== t0) window.watchLog.moved = performance.now();
      }).observe(time, { childList: true, characterData: true, subtree: true });
      document.getElementById('start-watch').addEventListener('click', () => { window.watchLog.clicked = performance.now(); }, { capture: true });
    });
    const near = await page.evaluate(() => {
      const a = document.getElementById('start-watch').getBoundingClientRect();
      const b = document.querySelector('#start-watch + .hint').getBoundingClientRect();
      return Math.max(0, b.left - a.right, a.left - b.right, b.top - a.bottom, a.top - b.bottom);
    });
    assert.ok(near <= 50, `the hint is ${near} px from the button`);
    await page.click('#start-watch');
    await page.waitForFunction(() => window.watchLog.moved > 0, null, { timeout: 5000 });
    const log = await page.evaluate(() => window.watchLog);
    const moved = log.moved - log.clicked;
    console.log(`Watch click to the car moving, CPU hog beside: ${moved.toFixed(0)} ms (target 5000 ms)`);
    assert.ok(moved <= 5000, `the car moved ${moved.toFixed(0)} ms after the click`);
    const before = log.changes.filter((c) => c.t <= log.moved);
    assert.ok(before.length > 0 && before[0].t - log.clicked <= 300, `the hint changed ${before.length ? (before[0].t - log.clicked).toFixed(0) : '-'} ms after the click`);
    assert.match(before[0].text, /^starting: reading the model and its first test demonstrations \(\d+ s so far\)$/);
    const times = [log.clicked, ...before.map((c) => c.t), log.moved];
    const gap = Math.max(...times.slice(1).map((t, i) => t - times[i]));
    assert.ok(gap <= 1000, `the hint changed at least once a second until the car moved (longest gap ${gap.toFixed(0)} ms)`);
  } finally {
    hog.kill();
  }
  assert.match(await page.textContent('#demo-info'), /^model driving test demo #201 \(expert: left\)$/, 'the first test demo, named as in the picker');
  await page.waitForFunction(() => /^it drives the test demonstrations/.test(document.querySelector('#start-watch + .hint').textContent), null, { timeout: 3000 });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('ready: 351 demos'), null, { timeout: 90000 });
  // the benchmark replaced the first-drive set under the drive: it goes on in the same order
  await page.selectOption('#speed', '20');
  await page.waitForFunction(() => document.querySelectorAll('#outcome-list li').length >= 3, null, { timeout: 60000 });
  await page.selectOption('#speed', '1');
  const firstThree = (await page.$$eval('#outcome-list li', (li) => li.map((l) => l.textContent))).slice(-3).reverse();
  assert.deepEqual(firstThree.map((t) => t.match(/#(\d+): expert (\w+)/).slice(1).join(' ')), ['201 left', '251 keep', '301 right'], firstThree.join(' | '));
  await modeSequences(page);
  assert.deepEqual(errors, []);
  await page.close();
});

// The same sequences on a phone's screen (touch-sized layout; the keyboard still drives).
test('one view mode at a time at phone width: the same sequences, no page error, the loop survives', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 390, height: 844 });
  await page.click('#start-watch');
  await page.waitForFunction(() => /^model driving test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 5000 });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('ready: 351 demos'), null, { timeout: 90000 });
  await modeSequences(page, 5000); // the 20 s hold is checked at 1280x800
  assert.deepEqual(errors, []);
  await page.close();
});

/** Drive yourself -> Record -> Watch -> Drive yourself -> Stop recording; Record -> Compare ->
 * Drive yourself -> drive to the episode's end; Compare -> Watch: each with no error in the
 * page's panel and the HUD time still moving, and the model still driving `hold` ms after Watch
 * (20 s by default). */
async function modeSequences(page, hold = 20000) {
  const panelErrors = () => page.$$eval('#error-panel li', (li) => li.map((l) => l.textContent));
  const advancing = async (what) => {
    const t0 = Number(await page.textContent('#hud-time'));
    await page.waitForTimeout(5000);
    const t1 = Number(await page.textContent('#hud-time'));
    assert.ok(t1 !== t0, `${what}: the HUD time moves (${t0} -> ${t1} s)`);
  };
  // Drive yourself -> Record -> Watch -> Drive yourself -> Stop recording
  await page.click('#drive-keyboard');
  await page.click('#record');
  assert.equal(await page.textContent('#record'), 'Stop recording');
  await page.waitForTimeout(500);
  await page.click('#start-watch');
  await page.waitForFunction(() => /^model driving test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  assert.equal(await page.textContent('#record'), 'Record', 'no recording while the model drives');
  assert.match(await page.textContent('#record-info'), /^recorded \d+ frames .*; the recording stopped because you left driving yourself for the model's drive$/);
  assert.equal(await page.isEnabled('#export-csv'), true, 'the recording is kept');
  await page.click('#drive-keyboard');
  assert.equal(await page.textContent('#record'), 'Record');
  await page.click('#record');
  await page.waitForTimeout(300);
  await page.click('#record');
  assert.match(await page.textContent('#record-info'), /^recorded \d+ frames/);
  await advancing('after stopping a recording');
  assert.deepEqual(await panelErrors(), []);
  // Record -> Compare -> Drive yourself -> drive to the episode's end
  await page.click('#record');
  assert.equal(await page.getAttribute('#drive-keyboard', 'aria-pressed'), 'true', 'Record drives yourself');
  await page.click('#compare');
  await page.waitForFunction(() => /^comparing on test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  assert.equal(await page.textContent('#record'), 'Record');
  assert.equal(await page.getAttribute('#drive-keyboard', 'aria-pressed'), 'false');
  await page.click('#drive-keyboard');
  assert.equal(await page.textContent('#compare-info'), '', 'the compare line goes with Compare');
  await page.selectOption('#speed', '20');
  const before = Number(await page.textContent('#hud-episodes'));
  await page.keyboard.down('ArrowLeft');
  await page.waitForFunction((n) => Number(document.getElementById('hud-episodes').textContent) > n, before, { timeout: 60000 });
  await page.keyboard.up('ArrowLeft');
  await page.selectOption('#speed', '1');
  await advancing('after an episode of your own drive ended');
  assert.equal(await page.textContent('#record'), 'Record');
  // Compare -> Watch: the model drives and stays driving; its episodes add badges
  await page.click('#compare');
  await page.waitForFunction(() => /^comparing on/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  const badges = () => page.$$eval('#outcome-list li', (li) => li.length);
  await page.click('#start-watch');
  const watched = Date.now();
  await page.waitForFunction(() => /^model driving test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  const n0 = await badges();
  await page.selectOption('#speed', '20');
  await page.waitForFunction((n) => document.querySelectorAll('#outcome-list li').length > n, n0, { timeout: 60000 });
  assert.match(await page.textContent('#outcome-list li'), /^[✓✗] #\d+: expert (left|keep|right), model /, 'a drive badge, not a compare one');
  await page.waitForTimeout(Math.max(0, hold - (Date.now() - watched)));
  assert.match(await page.textContent('#demo-info'), /^model driving test demo #\d+/, `still driving ${hold / 1000} s later`);
  await page.selectOption('#speed', '1');
  assert.equal(await page.textContent('#compare-info'), '');
  assert.deepEqual(await panelErrors(), []);
}

test('at phone width the page fits, the road is readable and touch drives; reduced motion starts paused', async () => {
  const context = await browser.newContext({ viewport: { width: 390, height: 844 }, hasTouch: true, reducedMotion: 'reduce', deviceScaleFactor: 2 });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(`http://127.0.0.1:${PORT}/`);
  await page.waitForFunction(() => /^ready/.test(document.getElementById('status').textContent), null, { timeout: 30000 });
  assert.equal(await page.textContent('#play'), 'Play', 'reduced motion: nothing moves until asked');
  // the Mini-RTS too
  assert.equal(await page.textContent('#rts-pause'), 'Play');
  const tick = await page.textContent('#rts-tick');
  await page.waitForTimeout(600);
  assert.equal(await page.textContent('#rts-tick'), tick, 'the Mini-RTS waits for Play');
  // canvas text at its CSS size on a doubled screen: every road label at least 11 CSS px
  await page.evaluate(() => {
    window.fontSizes = [];
    const fill = CanvasRenderingContext2D.prototype.fillText;
    CanvasRenderingContext2D.prototype.fillText = function (...args) {
      if (this.canvas.id === 'road') window.fontSizes.push(Number(this.font.match(/(\d+)px/)[1]) * this.canvas.clientWidth / this.canvas.width);
      return fill.apply(this, args);
    };
  });
  const wide = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(wide <= 390, `no sideways scroll: ${wide} px wide`);
  const road = await page.locator('#road').boundingBox();
  assert.ok(road.height >= 150, `the road is ${road.height} px tall`);
  assert.equal(await page.inputValue('#zoom'), '60');
  await page.click('#play');
  await page.tap('#start-drive');
  assert.equal(await page.isVisible('#touch-pad'), true);
  await page.waitForTimeout(300);
  const v0 = Number(await page.textContent('#hud-speed'));
  const up = page.locator('#touch-pad [data-key=up]');
  await up.dispatchEvent('pointerdown', { pointerId: 1 });
  await page.waitForTimeout(1500);
  await up.dispatchEvent('pointerup', { pointerId: 1 });
  const v1 = Number(await page.textContent('#hud-speed'));
  assert.ok(v1 > v0 + 1, `the touch pad accelerates: ${v0} -> ${v1}`);
  const sizes = await page.evaluate(() => window.fontSizes);
  assert.ok(sizes.length > 0 && Math.min(...sizes) >= 11, `road labels at ${Math.min(...sizes)} CSS px`);
  await page.screenshot({ path: join(root, 'target', 'page-phone.png') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('a model trained on i80-intent in the page shows its executed skills against the experts\', and drives that set', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`, { width: 1280, height: 900 });
  assert.equal(await page.isHidden('#skill-frequencies'), true, 'no chart before a run on i80-intent');
  // the picker lists the core's driving benchmarks (layout().benchmarks), then an upload
  assert.deepEqual(await page.$$eval('#demo-source option', (os) => os.map((o) => o.value)),
    ['i80-synthetic', 'i80-intent', 'uploaded']);
  assert.equal(await page.inputValue('#demo-source'), 'i80-synthetic');
  await page.selectOption('#demo-source', 'i80-intent');
  await page.fill('#iterations', '1');
  await page.click('#train');
  await page.waitForFunction(() => document.getElementById('train-status').textContent.startsWith('done'), null, { timeout: 180000 });
  assert.equal(await page.isVisible('#skill-frequencies'), true);
  const label = await page.getAttribute('#skill-frequencies .freq-bars', 'aria-label');
  assert.match(label, /^left: model \d+%, experts \d+%; keep: model \d+%, experts \d+%; right: model \d+%, experts \d+%; modeTv 0\.\d{3}$/);
  assert.equal(await page.$$eval('#skill-frequencies .freq-row', (rows) => rows.length), 3);
  // it drives the benchmark it learned on, and the line beside the command buttons says how
  // often it obeyed a command in the core's commanded runs, beside the experts' law
  await page.click('#drive');
  await page.waitForFunction(() => /^ready: 681 demos/.test(document.getElementById('status').textContent), null, { timeout: 60000 });
  await page.waitForFunction(() => /^model driving test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 30000 });
  assert.match(await page.textContent('#command-measured'), /^commanded from \d+ test starts, it did as told and arrived: left (\d+%|-) \(the experts' law (\d+%|-)\), keep (\d+%|-) \(the experts' law (\d+%|-)\), right (\d+%|-) \(the experts' law (\d+%|-)\); a command against the situation often ends in a collision$/);
  // a run on the synthetic benchmark has no modes: the chart goes
  await page.selectOption('#demo-source', 'i80-synthetic');
  await page.click('#train');
  await page.waitForFunction(() => document.getElementById('train-status').textContent.startsWith('done'), null, { timeout: 180000 });
  assert.equal(await page.isHidden('#skill-frequencies'), true);
  assert.deepEqual(errors, []);
  await page.close();
});
