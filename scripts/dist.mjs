#!/usr/bin/env node
// Writes the publishable page into dist/: exactly the files of the site (scripts/site.mjs:
// index.html and everything it loads: the JS modules with the sweep worker, the wasm-bindgen
// JS and .wasm, the CSS), in the development layout (index.html, www/..., www/pkg/...), so
// every path in them stays relative and the folder works under any sub-path of any static
// host. Run by `bash scripts/wasm-env.sh build` (so by `npm run build` and `npm test`) after
// the wasm build.
//
//   node scripts/dist.mjs
//
// dist/ is emptied first, so nothing stale is left in it. Fails (exit 1) when the page refers
// to a file that does not exist, by a root-absolute path, to a dotfile or outside the root.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { siteFiles } from './site.mjs';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
export const DIST = path.join(ROOT, 'dist');

export class DistError extends Error {}

/** Copies the site of `root` into `out` (emptied first); returns the files and their total size. */
export function writeDist(root = ROOT, out = DIST) {
  const { files, problems } = siteFiles(root);
  if (problems.length > 0 || files.length === 0) {
    throw new DistError(`the page cannot be published:\n  ${(problems.length ? problems : ['no files']).join('\n  ')}`);
  }
  fs.rmSync(out, { recursive: true, force: true });
  let bytes = 0;
  for (const rel of files) {
    const to = path.join(out, rel);
    fs.mkdirSync(path.dirname(to), { recursive: true });
    fs.copyFileSync(path.join(root, rel), to);
    bytes += fs.statSync(to).size;
  }
  return { files, bytes };
}

if (process.argv[1] && import.meta.url === pathToFileURL(path.resolve(process.argv[1])).href) {
  if (process.argv.length > 2) {
    console.error('usage: node scripts/dist.mjs   (writes dist/; takes no arguments)');
    process.exit(2);
  }
  try {
    const { files, bytes } = writeDist();
    console.log(`[dist] ${files.length} files, ${(bytes / 1024).toFixed(1)} KB -> ${path.relative(process.cwd(), DIST) || '.'}/`);
    for (const f of files) console.log(`[dist]   ${f}`);
  } catch (e) {
    console.error(`[dist] ERROR: ${e.message}`);
    process.exit(1);
  }
}
