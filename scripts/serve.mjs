#!/usr/bin/env node
// Tiny dependency-free development server for the page.
//
//   node scripts/serve.mjs [--port N] [--root DIR] [--exit-after SECONDS]
//
// Serves only the files of the page (scripts/site.mjs: index.html and what it loads, the same
// files scripts/dist.mjs copies into dist/); everything else answers 404, so `.git/`, dotfiles,
// `src/`, `tests/`, `Cargo.toml`, `target/` and `node_modules/` are never served. Encoded
// slashes, backslashes and `..` segments are refused before the file system is touched.
// `--root` defaults to the repository root (the development layout); `--root dist` serves a
// built dist/ (same layout). Binds 127.0.0.1 only. `--port 0` picks a free port. Prints
// `Serving http://127.0.0.1:PORT/` once listening. `--exit-after` makes a server started by a
// test stop by itself.
//
// Importable: `import { startServer } from './scripts/serve.mjs'`
//   const { url, port, close } = await startServer({ port: 0, root });
//   ...; await close();

import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { ENTRY, siteFiles } from './site.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
export const DEFAULT_ROOT = path.resolve(HERE, '..');
export const HOST = '127.0.0.1';

export const MIME_TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.htm': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.cjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.map': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.jpg': 'image/jpeg',
  '.jpeg': 'image/jpeg',
  '.gif': 'image/gif',
  '.ico': 'image/x-icon',
  '.webp': 'image/webp',
  '.txt': 'text/plain; charset=utf-8',
  '.md': 'text/plain; charset=utf-8',
  '.csv': 'text/csv; charset=utf-8',
  '.pdf': 'application/pdf',
  '.woff': 'font/woff',
  '.woff2': 'font/woff2',
};

export function mimeType(file) {
  return MIME_TYPES[path.extname(file).toLowerCase()] || 'application/octet-stream';
}

/**
 * Headers that make the page cross-origin isolated (it loads only its own files, so nothing
 * it uses is refused): there Chromium's `performance.now()` resolves 5 us instead of 100 us,
 * so the page's solve-time read-out and `scripts/bench-browser.mjs` measure the sub-millisecond
 * solves instead of rounding them to a tenth of a millisecond.
 */
export const ISOLATION = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

function send(res, status, body, headers = {}) {
  res.writeHead(status, {
    'Content-Type': 'text/plain; charset=utf-8',
    'Cache-Control': 'no-store',
    'X-Content-Type-Options': 'nosniff',
    ...headers,
  });
  res.end(body);
}

/**
 * The request's path as a site file (relative, '/'-separated), or an HTTP error. Refuses, before
 * any file system access, encoded slashes or backslashes, NUL, and `.`/`..` segments (the URL
 * parser already folds literal ones, so any left were smuggled in encoded).
 */
export function requestedFile(url) {
  let raw;
  try {
    raw = new URL(url, 'http://localhost').pathname;
  } catch {
    return { status: 400 };
  }
  if (/%2f|%5c|%00/i.test(raw)) return { status: 400 };
  let pathname;
  try {
    pathname = decodeURIComponent(raw);
  } catch {
    return { status: 400 };
  }
  if (pathname.includes('\\') || pathname.includes('\0')) return { status: 400 };
  const segments = pathname.split('/').slice(1);
  if (segments.some((seg) => seg === '.' || seg === '..')) return { status: 403 };
  const rel = segments.join('/');
  return { pathname, rel: rel === '' || rel.endsWith('/') ? `${rel}${ENTRY}` : rel };
}

function handler(root, log) {
  const logged = new Set();
  return (req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      send(res, 405, 'method not allowed\n', { Allow: 'GET, HEAD' });
      return;
    }
    const asked = requestedFile(req.url);
    if (asked.status) {
      send(res, asked.status, asked.status === 403 ? 'forbidden\n' : 'bad request\n');
      return;
    }
    // Only the files the page loads (scripts/site.mjs), recomputed per request so that a module
    // added to the page is served without a restart. Dotfiles, sources, target/ and
    // node_modules/ are never among them.
    const { files, problems } = siteFiles(root);
    for (const p of problems) {
      if (!logged.has(p)) log(`serve.mjs: ${p}`);
      logged.add(p);
    }
    const site = new Set(files);
    if (!site.has(asked.rel)) {
      send(res, 404, `not found: ${asked.pathname}\n`);
      return;
    }
    const file = path.join(root, asked.rel);
    fs.stat(file, (err, st) => {
      if (err || !st.isFile()) {
        send(res, 404, `not found: ${asked.pathname}\n`);
        return;
      }
      res.writeHead(200, {
        'Content-Type': mimeType(file),
        'Content-Length': st.size,
        'Cache-Control': 'no-store',
        'X-Content-Type-Options': 'nosniff',
        ...ISOLATION,
      });
      if (req.method === 'HEAD') {
        res.end();
        return;
      }
      const stream = fs.createReadStream(file);
      stream.on('error', () => res.destroy());
      stream.pipe(res);
    });
  };
}

/**
 * Start a static server on 127.0.0.1.
 * @param {{port?: number, root?: string}} [options]
 * @returns {Promise<{url: string, port: number, server: import('node:http').Server, close: () => Promise<void>}>}
 */
export function startServer({ port = 0, root = DEFAULT_ROOT, log = () => {} } = {}) {
  const absRoot = path.resolve(root);
  const server = http.createServer(handler(absRoot, log));
  const sockets = new Set();
  server.on('connection', (s) => {
    sockets.add(s);
    s.on('close', () => sockets.delete(s));
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, HOST, () => {
      server.off('error', reject);
      const actual = server.address().port;
      const close = () =>
        new Promise((done) => {
          for (const s of sockets) s.destroy();
          server.close(() => done());
        });
      resolve({ url: `http://${HOST}:${actual}/`, port: actual, server, close });
    });
  });
}

function parseArgs(argv) {
  const opts = { port: 8080, root: DEFAULT_ROOT, exitAfter: null };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const [key, inline] = a.includes('=') ? a.split(/=(.*)/s) : [a, undefined];
    const value = () => {
      const v = inline ?? argv[++i];
      if (v === undefined) throw new Error(`${key} needs a value`);
      return v;
    };
    switch (key) {
      case '--port':
      case '-p': {
        const n = Number(value());
        if (!Number.isInteger(n) || n < 0 || n > 65535) throw new Error(`bad --port: ${n}`);
        opts.port = n;
        break;
      }
      case '--root':
        opts.root = path.resolve(value());
        break;
      case '--exit-after': {
        const s = Number(value());
        if (!(s > 0)) throw new Error(`bad --exit-after: ${s}`);
        opts.exitAfter = s;
        break;
      }
      case '--help':
      case '-h':
        console.log('usage: node scripts/serve.mjs [--port N] [--root DIR] [--exit-after SECONDS]');
        process.exit(0);
        break;
      default:
        throw new Error(`unknown argument: ${a}`);
    }
  }
  return opts;
}

async function main() {
  let opts;
  try {
    opts = parseArgs(process.argv.slice(2));
  } catch (e) {
    console.error(`serve.mjs: ${e.message}`);
    process.exit(2);
  }
  const { files, problems } = siteFiles(opts.root);
  for (const p of problems) console.error(`serve.mjs: ${p}`);
  if (files.length === 0) process.exit(1);
  const { url, close } = await startServer({ port: opts.port, root: opts.root, log: (m) => console.error(m) });
  console.log(`Serving ${url}`);
  const stop = async () => {
    await close();
    process.exit(0);
  };
  process.on('SIGINT', stop);
  process.on('SIGTERM', stop);
  if (opts.exitAfter) {
    setTimeout(() => {
      console.log(`serve.mjs: --exit-after ${opts.exitAfter}s reached, stopping`);
      stop();
    }, opts.exitAfter * 1000).unref?.();
    // Keep the process alive until the timer fires (the server keeps it alive anyway).
  }
}

if (process.argv[1] && import.meta.url === pathToFileURL(path.resolve(process.argv[1])).href) {
  main().catch((e) => {
    console.error(`serve.mjs: ${e.message}`);
    process.exit(1);
  });
}
