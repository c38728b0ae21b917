// A static file server for the built app (dist/): `npm run serve` and the browser tests.
// Plain node:http so that serving needs nothing beyond Node.

import { createServer, type Server } from 'node:http';
import { readFile, stat } from 'node:fs/promises';
import { basename, extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { insideFolder } from './files.ts';
import { PAGE_CSP, SECURITY_HEADERS, WORKER_CSP } from '../security/policy.ts';

/** The built worker's file name (vite: assets/worker-[hash].js). */
const isWorkerScript = (file: string) => /^worker-[\w-]+\.js$/.test(basename(file));

const TYPES: Record<string, string> = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.png': 'image/png',
  '.jpg': 'image/jpeg',
  '.webp': 'image/webp',
  '.svg': 'image/svg+xml',
};

export interface RunningServer {
  url: string;
  close(): Promise<void>;
}

export function serveDirectory(root: string, port = 0, host = '127.0.0.1'): Promise<RunningServer> {
  const base = resolve(root);
  const server: Server = createServer(async (req, res) => {
    try {
      if (req.method !== 'GET' && req.method !== 'HEAD') {
        res.writeHead(405, { allow: 'GET, HEAD', 'content-type': 'text/plain', ...SECURITY_HEADERS }).end('method not allowed');
        return;
      }
      const path = decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname);
      let file = normalize(join(base, path));
      // Containment by path segments after symlinks: `/..%2fdist-x/` is not inside `dist`.
      if (path.includes('\0') || !insideFolder(base, file, true)) {
        res.writeHead(403, { 'content-type': 'text/plain', ...SECURITY_HEADERS }).end('forbidden');
        return;
      }
      // A folder is served as its index.html or not at all: no listings.
      if ((await stat(file).catch(() => null))?.isDirectory()) file = join(file, 'index.html');
      const body = await readFile(file);
      res.writeHead(200, {
        'content-type': TYPES[extname(file)] ?? 'application/octet-stream',
        'cache-control': 'no-cache',
        'content-security-policy': isWorkerScript(file) ? WORKER_CSP : PAGE_CSP,
        ...SECURITY_HEADERS,
      });
      res.end(req.method === 'HEAD' ? undefined : body);
    } catch {
      res.writeHead(404, { 'content-type': 'text/plain', ...SECURITY_HEADERS }).end('not found');
    }
  });
  return new Promise((resolveServer, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => {
      const addr = server.address();
      const p = typeof addr === 'object' && addr ? addr.port : port;
      resolveServer({ url: `http://${host === '0.0.0.0' ? 'localhost' : host}:${p}/`, close: () => new Promise((r) => server.close(() => r())) });
    });
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const dir = args.find((a) => !a.startsWith('--')) ?? 'dist';
  const port = Number(args.find((a) => a.startsWith('--port='))?.slice(7) ?? 5173);
  const query = args.includes('--demo') ? '?demo' : '';
  if (!(await stat(join(dir, 'index.html')).catch(() => null))) {
    console.error(`error: ${dir}/index.html not found: run \`npm run build\` first`);
    process.exit(1);
  }
  serveDirectory(dir, port, 'localhost').then(
    (s) => console.log(`dlo-shape app: ${s.url}${query}  (Ctrl+C to stop)`),
    (e: Error) => {
      console.error(`error: cannot serve on port ${port}: ${e.message}`);
      process.exit(1);
    },
  );
}
