// The files that make up the published page: everything `index.html` loads, found by following
// its references, and nothing else. `scripts/dist.mjs` copies exactly these files into `dist/`,
// and the development server `scripts/serve.mjs` serves exactly these files (so `.git/`,
// `src/`, `Cargo.toml`, `target/`, `node_modules/` are never on the wire).
//
//   import { siteFiles } from './scripts/site.mjs';
//   const { files, problems } = siteFiles(root);   // files: sorted, '/'-separated, relative to root
//
// References followed, relative to the file that holds them:
//   HTML   src="..." and href="..." of any element, and the JS of inline <script> elements
//   JS     import ... from '...', export ... from '...', import('...') with a literal,
//          new URL('...', import.meta.url) (how wasm-bindgen finds its .wasm and how the page
//          starts its worker), importScripts('...')
//   CSS    url(...) and @import '...'
// URLs with a scheme (https:, data:, blob:) or starting with `//` or `#` are not files of the
// site and are skipped. Everything else must be a relative path to an existing file inside the
// root; anything else is a problem (`problems`): a root-absolute path (`/www/x.js` breaks when
// the page is published under a sub-path), a path leaving the root, a dotfile, a bare module
// specifier (`import 'foo'`, which browsers cannot resolve without an import map) or a missing
// file. A reference the patterns cannot see (a computed `import(name)`, a `fetch` of a data file)
// is not published: the e2e test of `dist/` fails on any request it does not serve.
import fs from 'node:fs';
import path from 'node:path';

export const ENTRY = 'index.html';

const SCHEME = /^[a-z][a-z0-9+.-]*:/i;

const url = (ref) => ({ ref, specifier: false });

/**
 * The references in one file, by its extension, as written: `{ ref, specifier }`, where
 * `specifier` marks a JS module specifier (which must start with "./" or "../" to be relative).
 */
export function references(rel, text) {
  const ext = path.posix.extname(rel).toLowerCase();
  if (ext === '.html' || ext === '.htm') return htmlReferences(text);
  if (ext === '.js' || ext === '.mjs') return jsReferences(text);
  if (ext === '.css') return cssReferences(text);
  return [];
}

function matches(text, re, groups = [1]) {
  const out = [];
  for (const m of text.matchAll(re)) {
    const g = groups.map((i) => m[i]).find((v) => v !== undefined);
    if (g !== undefined) out.push(g);
  }
  return out;
}

function htmlReferences(text) {
  const html = text.replace(/<!--[\s\S]*?-->/g, '');
  const refs = matches(html, /\b(?:src|href)\s*=\s*(?:"([^"]*)"|'([^']*)'|([^\s>"']+))/gi, [1, 2, 3]).map(url);
  // Inline scripts may import modules too (a module's src= is covered above).
  for (const m of html.matchAll(/<script\b([^>]*)>([\s\S]*?)<\/script>/gi)) {
    if (!/\bsrc\s*=/i.test(m[1])) refs.push(...jsReferences(m[2]));
  }
  return refs;
}

function jsReferences(text) {
  const lit = String.raw`(?:"([^"\n]*)"|'([^'\n]*)'|\x60([^\x60$\n]*)\x60)`;
  const find = (re) => matches(text, new RegExp(re, 'g'), [1, 2, 3]);
  const specifiers = [
    // import x from '...', import {a, b} from '...', import * as m from '...', import '...'
    ...find(String.raw`\bimport\s*(?:[\w$*{}\s,]+?\s*from\s*)?${lit}`),
    // export {a} from '...', export * from '...'
    ...find(String.raw`\bexport\s*(?:\*(?:\s*as\s+[\w$]+)?|\{[^}]*\})\s*from\s*${lit}`),
    // import('...')
    ...find(String.raw`\bimport\s*\(\s*${lit}\s*[,)]`),
  ];
  const urls = [
    // new URL('...', import.meta.url)
    ...find(String.raw`\bnew\s+URL\s*\(\s*${lit}\s*,\s*import\.meta\.url\s*\)`),
    // importScripts('...') in classic workers
    ...find(String.raw`\bimportScripts\s*\(\s*${lit}\s*\)`),
  ];
  return [...specifiers.map((ref) => ({ ref, specifier: true })), ...urls.map(url)];
}

function cssReferences(text) {
  const css = text.replace(/\/\*[\s\S]*?\*\//g, '');
  return [
    ...matches(css, /url\(\s*(?:"([^"]*)"|'([^']*)'|([^)'"\s]+))\s*\)/gi, [1, 2, 3]),
    ...matches(css, /@import\s+(?:"([^"]*)"|'([^']*)')/gi, [1, 2]),
  ].map(url);
}

/**
 * Resolves reference `ref` written in file `from` (both relative to the root, '/'-separated).
 * Returns `{ skip: true }` for URLs that are not files of the site, `{ file }` for a file of the
 * site, or `{ problem }`.
 */
export function resolveReference(from, ref, { specifier = false } = {}) {
  const raw = ref.trim();
  if (raw === '' || raw.startsWith('#') || raw.startsWith('//') || SCHEME.test(raw)) return { skip: true };
  if (raw.startsWith('/')) {
    return { problem: `${from}: "${raw}" is a root-absolute path; use a relative one so the page works under any sub-path` };
  }
  if (specifier && !raw.startsWith('./') && !raw.startsWith('../')) {
    return { problem: `${from}: "${raw}" is a bare module specifier; browsers need "./" or "../"` };
  }
  let decoded;
  try {
    decoded = decodeURIComponent(raw.replace(/[?#].*$/s, ''));
  } catch {
    return { problem: `${from}: "${raw}" is not a valid URL path` };
  }
  const joined = path.posix.normalize(path.posix.join(path.posix.dirname(from), decoded));
  if (joined === '..' || joined.startsWith('../') || path.posix.isAbsolute(joined)) {
    return { problem: `${from}: "${raw}" leaves the site's root` };
  }
  if (joined.split('/').some((seg) => seg.startsWith('.'))) {
    return { problem: `${from}: "${raw}" names a dotfile or dot-directory, which is never published` };
  }
  return { file: joined };
}

/** True when `rel` names a regular file inside `root` (after resolving symbolic links). */
function isFileInside(root, rel) {
  try {
    const real = fs.realpathSync(path.join(root, rel));
    const realRoot = fs.realpathSync(root);
    return real.startsWith(realRoot + path.sep) && fs.statSync(real).isFile();
  } catch {
    return false;
  }
}

/**
 * The files of the site under `root`: `ENTRY` and everything it references, transitively.
 * @param {string} root
 * @returns {{ files: string[], problems: string[] }}
 */
export function siteFiles(root) {
  const absRoot = path.resolve(root);
  const files = new Set();
  const problems = [];
  const queue = [ENTRY];
  if (!isFileInside(absRoot, ENTRY)) {
    return { files: [], problems: [`${ENTRY} not found in ${absRoot}`] };
  }
  while (queue.length > 0) {
    const rel = queue.shift();
    if (files.has(rel)) continue;
    files.add(rel);
    const ext = path.posix.extname(rel).toLowerCase();
    if (!['.html', '.htm', '.js', '.mjs', '.css'].includes(ext)) continue;
    let text;
    try {
      text = fs.readFileSync(path.join(absRoot, rel), 'utf8');
    } catch (e) { // e.g. removed by a rebuild between the check and the read
      problems.push(`${rel}: cannot be read (${e.code || e.message})`);
      continue;
    }
    for (const { ref, specifier } of references(rel, text)) {
      const r = resolveReference(rel, ref, { specifier });
      if (r.skip) continue;
      if (r.problem) {
        problems.push(r.problem);
      } else if (!isFileInside(absRoot, r.file)) {
        problems.push(`${rel}: "${ref}" -> ${r.file} does not exist${r.file.startsWith('www/pkg/') ? ' (build the page first: bash scripts/wasm-env.sh build)' : ''}`);
      } else if (!files.has(r.file)) {
        queue.push(r.file);
      }
    }
  }
  return { files: [...files].sort(), problems: [...new Set(problems)] };
}
