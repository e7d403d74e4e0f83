#!/usr/bin/env node
// Tiny dependency-free static file server for the repository root.
//
//   node scripts/serve.mjs [--port N] [--root DIR] [--exit-after SECONDS]
//
// Binds 127.0.0.1 only. `--port 0` picks a free port. Prints
// `Serving http://127.0.0.1:PORT/` once listening. `--exit-after` makes a
// server started by a test stop by itself.
//
// Importable: `import { startServer } from './scripts/serve.mjs'`
//   const { url, port, close } = await startServer({ port: 0, root });
//   ...; await close();

import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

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

function send(res, status, body, headers = {}) {
  res.writeHead(status, {
    'Content-Type': 'text/plain; charset=utf-8',
    'Cache-Control': 'no-store',
    ...headers,
  });
  res.end(body);
}

function handler(root) {
  return (req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') {
      send(res, 405, 'method not allowed\n', { Allow: 'GET, HEAD' });
      return;
    }
    let pathname;
    try {
      pathname = decodeURIComponent(new URL(req.url, 'http://localhost').pathname);
    } catch {
      send(res, 400, 'bad request\n');
      return;
    }
    if (pathname.includes('\0')) {
      send(res, 400, 'bad request\n');
      return;
    }
    let file = path.join(root, path.normalize(pathname));
    // Never serve anything outside the root.
    if (file !== root && !file.startsWith(root + path.sep)) {
      send(res, 403, 'forbidden\n');
      return;
    }
    fs.stat(file, (err, st) => {
      if (!err && st.isDirectory()) {
        if (!pathname.endsWith('/')) {
          res.writeHead(301, { Location: pathname + '/' });
          res.end();
          return;
        }
        file = path.join(file, 'index.html');
      }
      fs.stat(file, (err2, st2) => {
        if (err2 || !st2.isFile()) {
          send(res, 404, `not found: ${pathname}\n`);
          return;
        }
        res.writeHead(200, {
          'Content-Type': mimeType(file),
          'Content-Length': st2.size,
          'Cache-Control': 'no-store',
        });
        if (req.method === 'HEAD') {
          res.end();
          return;
        }
        const stream = fs.createReadStream(file);
        stream.on('error', () => res.destroy());
        stream.pipe(res);
      });
    });
  };
}

/**
 * Start a static server on 127.0.0.1.
 * @param {{port?: number, root?: string}} [options]
 * @returns {Promise<{url: string, port: number, server: import('node:http').Server, close: () => Promise<void>}>}
 */
export function startServer({ port = 0, root = DEFAULT_ROOT } = {}) {
  const absRoot = path.resolve(root);
  const server = http.createServer(handler(absRoot));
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
  const { url, close } = await startServer({ port: opts.port, root: opts.root });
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
