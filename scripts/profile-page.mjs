// CPU profile of a slider drag on the page, in headless Chromium (DevTools' sampling profiler):
// where the page's time per step goes, by function, inclusive (each sample counted once for
// every distinct function on its stack) and self. For the question the browser benchmark
// (scripts/bench-browser.mjs) cannot answer: which part of solve + redraw to make faster.
//
//   node scripts/profile-page.mjs [MASSES [THROTTLE]]     e.g. `4 4`: four masses, CPU 4x
//
// Drags `#d` from 0.2 to 15 in 150 moves, one frame apart, at 1280 x 900. Needs www/pkg (bash
// scripts/wasm-env.sh build). The wasm functions show as `wasm-function[N]` (the page build
// keeps no names); "(program)" is the browser's own work (style, layout, paint).
// PROFILE_FILTER=REGEX keeps only the functions whose name matches (e.g. '\.js:' for the page's
// JavaScript), PROFILE_TOP=N prints N of them (default 30).
import { start, open, closePage, drag, sweepSettled, frames } from '../tests/e2e/lib.mjs';

const masses = Number(process.argv[2] || 2);
const throttle = Number(process.argv[3] || 1);
const url = masses === 2 ? 'index.html' : `index.html?m=${Array(masses).fill(1).join(',')}&k=1`;

const env = await start();
const page = await open(env, url, { width: 1280, height: 900 });
try {
  const cdp = await page.context().newCDPSession(page);
  if (throttle > 1) await cdp.send('Emulation.setCPUThrottlingRate', { rate: throttle });
  await sweepSettled(page);
  await drag(page, 'd', 0.2, { steps: 4 });
  await sweepSettled(page);
  await cdp.send('Profiler.enable');
  await cdp.send('Profiler.setSamplingInterval', { interval: 100 });
  await cdp.send('Profiler.start');
  await drag(page, 'd', 15, { steps: 150, onStep: async () => { await frames(page, 1); } });
  const { profile } = await cdp.send('Profiler.stop');

  const node = new Map(profile.nodes.map((n) => [n.id, n]));
  const parent = new Map();
  for (const n of profile.nodes) for (const c of n.children || []) parent.set(c, n.id);
  const name = (id) => {
    const f = node.get(id).callFrame;
    return `${f.functionName || '(anonymous)'} ${f.url.split('/').pop()}:${f.lineNumber}`;
  };
  const self = new Map();
  const inclusive = new Map();
  const add = (m, k, v) => m.set(k, (m.get(k) || 0) + v);
  profile.samples.forEach((id, i) => {
    const dt = profile.timeDeltas[i] || 0;
    add(self, name(id), dt);
    const seen = new Set();
    for (let x = id; x !== undefined; x = parent.get(x)) {
      const k = name(x);
      if (!seen.has(k)) {
        seen.add(k);
        add(inclusive, k, dt);
      }
    }
  });
  const print = (title, m) => {
    console.log(`--- ${title} (ms over the drag)`);
    for (const [k, v] of [...m.entries()].sort((a, b) => b[1] - a[1]).filter(([k]) => !process.env.PROFILE_FILTER || new RegExp(process.env.PROFILE_FILTER).test(k)).slice(0, Number(process.env.PROFILE_TOP || 30))) console.log(`${(v / 1000).toFixed(1).padStart(9)}  ${k}`);
  };
  console.log(`${masses} masses, CPU ${throttle}x, #d dragged 0.2 -> 15 in 150 moves`);
  print('inclusive', inclusive);
  print('self', self);
} finally {
  await closePage(page);
  await env.close();
}
process.exit(0);
