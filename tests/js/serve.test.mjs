// The demo server serves only files under its root: traversal attempts are refused.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, mkdirSync, writeFileSync, symlinkSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { request } from 'node:http';
import { serve } from '../../scripts/serve.mjs';

const parent = mkdtempSync(join(tmpdir(), 'tg-serve-'));
const root = join(parent, 'repo');
const sibling = join(parent, 'repo-secret'); // shares the root's name as a string prefix
const PORT = 19080 + (process.pid % 1000);
let server;

before(async () => {
  mkdirSync(join(root, 'www'), { recursive: true });
  mkdirSync(sibling);
  writeFileSync(join(root, 'www', 'index.html'), '<p>page</p>');
  writeFileSync(join(root, 'www', 'a.js'), 'export {}');
  writeFileSync(join(sibling, 'key.txt'), 'SECRET');
  writeFileSync(join(parent, 'outside.txt'), 'SECRET');
  symlinkSync(join(parent, 'outside.txt'), join(root, 'www', 'link.txt'));
  symlinkSync(sibling, join(root, 'dirlink'));
  server = await serve(root, PORT);
});

after(() => {
  server?.close();
  rmSync(parent, { recursive: true, force: true });
});

/** GET a raw request path (not normalised by a URL parser, as a hostile client would send it). */
const get = (path) => new Promise((ok, fail) => {
  const req = request({ host: '127.0.0.1', port: PORT, path, method: 'GET' }, (res) => {
    let body = '';
    res.on('data', (c) => { body += c; });
    res.on('end', () => ok({ status: res.statusCode, body, type: res.headers['content-type'] }));
  });
  req.on('error', fail);
  req.end();
});

test('files under the root are served with their type', async () => {
  const r = await get('/www/a.js');
  assert.equal(r.status, 200);
  assert.match(r.type, /javascript/);
  assert.equal((await get('/www/')).body, '<p>page</p>');
  assert.equal((await get('/www/missing.js')).status, 404);
  assert.equal((await get('/')).status, 302);
});

test('traversal attempts are refused and leak nothing', async () => {
  for (const path of [
    '/../repo-secret/key.txt',
    '/..%2frepo-secret/key.txt',
    '/%2e%2e/repo-secret/key.txt',
    '/%2E%2E%2Frepo-secret%2Fkey.txt',
    '/www/..%5c..%5crepo-secret%5ckey.txt',
    '/www/../../outside.txt',
    '/./www/a.js',
    '/www/%00a.js',
    '/www/link.txt',
    '/dirlink/key.txt',
    '/%E0%A4%A',
  ]) {
    const r = await get(path);
    assert.ok(r.status === 403 || r.status === 404, `${path}: ${r.status}`);
    assert.ok(!r.body.includes('SECRET'), `${path} leaked the file`);
  }
  assert.equal((await get('/..%2frepo-secret/key.txt')).status, 403);
  assert.equal((await get('/www/link.txt')).status, 403, 'a symlink out of the root');
});
