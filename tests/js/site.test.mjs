// `make site` writes a self-contained folder that works from any static host: served here by a
// plain static file server (python3 -m http.server), the page loads, plays, the pretrained
// model drives and the two shipped models compare, with no console error.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { spawn } from 'node:child_process';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch, openPage } from './browser.mjs';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const site = join(root, 'target', 'site');
const PORT = 19080 + (process.pid % 1000);
let server, browser;

before(async () => {
  assert.ok(existsSync(join(site, 'www', 'index.html')), 'run `make site` first (make test-js does)');
  server = spawn('python3', ['-m', 'http.server', String(PORT), '--bind', '127.0.0.1', '--directory', site], { stdio: 'ignore' });
  // wait until it answers
  for (let k = 0; k < 100; k++) {
    try { if ((await fetch(`http://127.0.0.1:${PORT}/`)).ok) break; } catch { /* not yet */ }
    await new Promise((r) => setTimeout(r, 100));
  }
  browser = await launch();
});

after(async () => {
  await browser?.close();
  server?.kill();
});

test('the static site works from a plain file server', async () => {
  const { page, errors } = await openPage(browser, `http://127.0.0.1:${PORT}/`);
  assert.match(page.url(), /\/www\/$/, 'the site root leads to the page');
  await page.click('#pretrained');
  await page.waitForFunction(() => /^(left|keep|right) \(/.test(document.getElementById('hud-skill').textContent), null, { timeout: 60000 });
  assert.ok(Number(await page.textContent('#rts-tick')) >= 0);
  // both shipped models load from the static host: the comparison drives
  await page.click('#compare');
  await page.waitForFunction(() => /^comparing on test demo #\d+/.test(document.getElementById('demo-info').textContent), null, { timeout: 60000 });
  assert.deepEqual(errors, []);
  await page.close();
});
