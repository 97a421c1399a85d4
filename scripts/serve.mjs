// Static server for the demo: serves the repository root so that www/ can import ../pkg/, with
// the right MIME types (browsers refuse to compile wasm sent as anything but application/wasm, and
// ES modules do not load from file://). Usage: node scripts/serve.mjs [port]
import { createServer } from 'node:http';
import { readFile, realpath, stat } from 'node:fs/promises';
import { extname, join, resolve, dirname, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.wasm': 'application/wasm', '.json': 'application/json', '.png': 'image/png',
  '.svg': 'image/svg+xml', '.csv': 'text/csv', '.bin': 'application/octet-stream', '.ts': 'text/plain',
};

/**
 * The file under `base` (a real path) that the request path `raw` names, or null if it names
 * anything else: encoded separators, backslashes, NUL bytes and dot segments are refused outright,
 * and the resolved real path (symlinks followed) must lie inside `base`, compared by path
 * components, not by string prefix (so `/repo-secret` is not inside `/repo`).
 */
export async function resolveInside(base, raw) {
  const pathname = raw.split('?')[0].split('#')[0];
  if (/%(2f|5c|00)|\\|\0/i.test(pathname)) return null;
  let decoded;
  try { decoded = decodeURIComponent(pathname); } catch { return null; }
  const parts = decoded.split('/').filter((s) => s !== '');
  if (parts.some((s) => s === '.' || s === '..')) return null;
  let path = join(base, ...parts);
  try {
    path = await realpath(path);
    if ((await stat(path)).isDirectory()) path = await realpath(join(path, 'index.html'));
  } catch {
    return undefined; // inside, but missing
  }
  return path === base || path.startsWith(base + sep) ? path : null;
}

/** Serve `root` on 127.0.0.1:`port`; resolves to the http.Server once listening. */
export async function serve(root, port = 8080) {
  const base = await realpath(resolve(root));
  const server = createServer(async (req, res) => {
    const raw = req.url || '/';
    if (raw === '/') {
      res.writeHead(302, { Location: '/www/' });
      return res.end();
    }
    const path = await resolveInside(base, raw);
    if (path === null) {
      res.writeHead(403, { 'Content-Type': 'text/plain' });
      return res.end('forbidden');
    }
    try {
      if (path === undefined) throw new Error('missing');
      const body = await readFile(path);
      res.writeHead(200, { 'Content-Type': TYPES[extname(path)] || 'application/octet-stream', 'Cache-Control': 'no-store' });
      res.end(body);
    } catch {
      res.writeHead(404, { 'Content-Type': 'text/plain' });
      res.end('not found');
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, '127.0.0.1', () => ok(server));
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const port = Number(process.argv[2] || 8080);
  const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
  await serve(root, port);
  console.log(`triple-gail demo: http://127.0.0.1:${port}/www/  (Ctrl-C to stop)`);
}
