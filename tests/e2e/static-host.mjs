// A plain static host for the e2e test of dist/, standing in for the web server of a course
// site: serves every file under `dir` at the URL prefix `prefix` (e.g. /course/frictopt/) with
// a fixed extension -> MIME table, as nginx or Apache with their default mime.types would;
// no allow-list, no knowledge of the page. Deliberately independent of scripts/serve.mjs.
// Records every request (`log`: { path, status, type }).
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';

const TYPES = {
  '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm',
  '.png': 'image/png', '.svg': 'image/svg+xml', '.json': 'application/json',
};

export async function startStaticHost(dir, prefix = '/') {
  const root = path.resolve(dir);
  const log = [];
  const server = http.createServer((req, res) => {
    const reply = (status, type, body, headers = {}) => {
      log.push({ path: req.url, status, type });
      res.writeHead(status, { 'Content-Type': type, ...headers });
      res.end(body);
    };
    const { pathname, search } = new URL(req.url, 'http://host');
    if (`${pathname}/` === prefix) return reply(301, 'text/plain', '', { Location: `${prefix}${search}` });
    if (!pathname.startsWith(prefix)) return reply(404, 'text/plain', 'not found\n');
    let file = path.join(root, decodeURIComponent(pathname.slice(prefix.length)));
    if (file !== root && !file.startsWith(root + path.sep)) return reply(403, 'text/plain', 'forbidden\n');
    if (fs.existsSync(file) && fs.statSync(file).isDirectory()) {
      if (!pathname.endsWith('/')) return reply(301, 'text/plain', '', { Location: `${pathname}/${search}` });
      file = path.join(file, 'index.html');
    }
    if (!fs.existsSync(file) || !fs.statSync(file).isFile()) return reply(404, 'text/plain', 'not found\n');
    return reply(200, TYPES[path.extname(file)] || 'application/octet-stream', fs.readFileSync(file));
  });
  await new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(0, '127.0.0.1', resolve);
  });
  const base = `http://127.0.0.1:${server.address().port}`;
  return {
    url: `${base}${prefix}`,
    base,
    log,
    close: () => new Promise((done) => { server.closeAllConnections?.(); server.close(() => done()); }),
  };
}
