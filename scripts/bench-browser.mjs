#!/usr/bin/env node
// Browser benchmark: drags the friction, stiffness and displacement sliders step by step in
// headless Chromium and reports the page's own timings per step: the wasm solve (`#solve-ms`,
// measured in JS around the solve call) and solve + redraw of all plots (`#total-ms`).
//
//   node scripts/bench-browser.mjs [--steps N] [--strict] [--soak SECONDS]
//                                  [--chain P] [--throttle R] [--matrix] [--robust]
//
// --steps N: mouse positions per end-to-end drag (default 150, about one per pixel of the
// 150 px wide sliders, which is what a slow hand drag produces; a fast drag skips pixels, so
// e.g. --steps 40 makes each step a larger parameter change and the solves a bit slower).
//
// --chain P: a chain of P equal masses and springs (URL `m`, `k`) instead of the paper's two.
// --throttle R: Chromium's CPU slowed R times (DevTools Emulation.setCPUThrottlingRate; 4 is a
// mid-range phone). --viewport desktop|tall|phone: 1280 x 900 (the default: sliders and the
// animation on screen, the charts below), 1280 x 4000 (every chart on screen: the page redraws
// all of them on every step, the worst case) or 390 x 844. The page redraws the charts on
// screen with every solve and the others once the sliders rest (index.js), so the
// viewport decides how many charts a step redraws; each run prints that number.
// --matrix: the configurations of the targets, with fewer steps per drag (default 40),
// one table row each.
// --robust: with the robust checkbox on (URL `robust=stiffness`): every step is a warm robust
// re-solve (no target; session 14, with z in closed form from the modes, see the README).
//
// Targets: solve median <= 0.5 ms, solve + redraw p95 <= 10 ms (well inside a 60 Hz frame) for
// the two-mass page; solve + redraw p95 <= 16 ms (one 60 Hz frame) for the four-mass chain, at
// 1x and at 4x throttling. Prints
// both; with --strict exits 1 when a target is missed. `--soak S` then drags every slider end to
// end repeatedly for S seconds and reports JS heap and wasm memory before and after (after a
// forced GC), and whether the page still answers. Needs www/pkg (bash scripts/wasm-env.sh build).
import { start, open, closePage, drag, sweepSettled, text, frames } from '../tests/e2e/lib.mjs';

const args = process.argv.slice(2);
const STEPS = args.includes('--steps') ? Number(args[args.indexOf('--steps') + 1]) : 150;
const STRICT = args.includes('--strict');
const SOAK = args.includes('--soak') ? Number(args[args.indexOf('--soak') + 1]) : 0;
const CHAIN = args.includes('--chain') ? Number(args[args.indexOf('--chain') + 1]) : 2;
const THROTTLE = args.includes('--throttle') ? Number(args[args.indexOf('--throttle') + 1]) : 1;
const MATRIX = args.includes('--matrix');
const VIEWPORTS = { desktop: [1280, 900], tall: [1280, 4000], phone: [390, 844] };
const VIEWPORT = args.includes('--viewport') ? args[args.indexOf('--viewport') + 1] : 'desktop';
const TARGETS = { solveMedian: 0.5, totalP95: 10, chainP95: 16 };
const SWEEPS = [ // slider, from, to: end to end and back
  ['fc', 0.05, 0.9], ['fc', 0.9, 0.4],
  ['k', 0.3, 4], ['k', 4, 1],
  ['d', 0.2, 15], ['d', 15, 1],
];

function quantile(sorted, q) {
  if (sorted.length === 0) return NaN;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.ceil(q * sorted.length) - 1));
  return sorted[i];
}

function summary(name, values) {
  const v = [...values].sort((a, b) => a - b);
  const mean = v.reduce((a, b) => a + b, 0) / v.length;
  return { name, n: v.length, median: quantile(v, 0.5), mean, p95: quantile(v, 0.95), max: v[v.length - 1] };
}

/** JS heap after a forced GC, and the wasm module's linear memory, in MB. */
async function memory(page, cdp) {
  await cdp.send('HeapProfiler.collectGarbage');
  const { usedSize } = await cdp.send('Runtime.getHeapUsage');
  const wasm = await page.evaluate(async () => {
    const m = await import('./www/pkg/frictopt.js');
    const exports = await m.default(); // already initialised by the page: returns its instance
    return exports.memory.buffer.byteLength;
  });
  return { heap: usedSize / 2 ** 20, wasm: wasm / 2 ** 20 };
}

async function soak(page, seconds) {
  const cdp = await page.context().newCDPSession(page);
  const before = await memory(page, cdp);
  const ranges = { fc: [0, 0.9], k: [0.1, 5], d: [0.1, 16], m1: [0.1, 5], m2: [0.1, 5] };
  await page.$eval('#more', (el) => { el.open = true; });
  const end = Date.now() + seconds * 1000;
  let drags = 0;
  while (Date.now() < end) {
    for (const [id, [lo, hi]] of Object.entries(ranges)) {
      await drag(page, id, hi, { steps: 15 });
      await drag(page, id, lo, { steps: 15 });
      drags += 2;
    }
  }
  await page.click('#reset');
  await sweepSettled(page);
  const t0 = Date.now();
  await page.evaluate(() => 1);
  const answer = Date.now() - t0;
  const after = await memory(page, cdp);
  console.log(`soak: ${drags} end-to-end drags in ${seconds} s; page answers in ${answer} ms; status ${await text(page, '#status')}`);
  console.log(`soak: JS heap ${before.heap.toFixed(1)} -> ${after.heap.toFixed(1)} MB, wasm memory ${before.wasm.toFixed(1)} -> ${after.wasm.toFixed(1)} MB`);
}

/** The page's URL for a chain of `p` equal masses (the paper's benchmark for p = 2). */
const ROBUST = args.includes('--robust');
const pageUrl = (p) => {
  const query = [p === 2 ? '' : `m=${Array(p).fill(1).join(',')}&k=1`, ROBUST ? 'robust=stiffness' : ''].filter(Boolean).join('&');
  return query ? `index.html?${query}` : 'index.html';
};

/** Drags every slider of SWEEPS with `steps` moves and returns the per-step timings. */
async function measure(env, { chain, throttle, steps, viewport = 'desktop', soakSeconds = 0 }) {
  const solve = [];
  const total = [];
  const perSlider = {};
  const [width, height] = VIEWPORTS[viewport];
  const page = await open(env, pageUrl(chain), { width, height });
  let redrawn = 0;
  let isolated = false;
  try {
    isolated = await page.evaluate(() => self.crossOriginIsolated === true);
    if (throttle > 1) {
      const cdp = await page.context().newCDPSession(page);
      await cdp.send('Emulation.setCPUThrottlingRate', { rate: throttle });
    }
    await sweepSettled(page);
    // charts the page redraws on every step: those on screen
    redrawn = await page.evaluate(() => [...document.querySelectorAll('canvas[data-chart]')].filter((c) => {
      const r = c.getBoundingClientRect();
      return r.bottom > 0 && r.top < innerHeight;
    }).length);
    for (const [id, from, to] of SWEEPS) {
      await drag(page, id, from, { steps: 4 });
      await sweepSettled(page);
      let last = await text(page, '#tf');
      await drag(page, id, to, {
        steps,
        onStep: async () => {
          await frames(page, 1);
          const tf = await text(page, '#tf');
          if (tf === last) return; // the move did not change the value (no new solve)
          last = tf;
          const s = Number(await text(page, '#solve-ms'));
          const t = Number(await text(page, '#total-ms'));
          solve.push(s);
          total.push(t);
          (perSlider[id] ??= []).push(t);
        },
      });
      const status = await text(page, '#status');
      if (status !== 'ok') console.log(`note: ${chain} masses, #${id} at ${to}: ${status}`);
    }
    if (soakSeconds > 0) await soak(page, soakSeconds);
    if (page.problems.length) console.log(`console/page errors:\n  ${page.problems.join('\n  ')}`);
  } finally {
    await closePage(page);
  }
  return { solve: summary('solve', solve), total: summary('solve+redraw', total), perSlider, redrawn, isolated };
}

const row = (r) => `${r.name.padEnd(22)} ${String(r.n).padStart(4)} ${r.median.toFixed(3).padStart(8)} ${r.mean.toFixed(3).padStart(8)} ${r.p95.toFixed(3).padStart(8)} ${r.max.toFixed(2).padStart(8)}`;

async function main() {
  const env = await start();
  let ok = true;
  try {
    if (MATRIX) {
      const steps = args.includes('--steps') ? STEPS : 40;
      console.log(`per slider step [ms], ${steps} moves per drag`);
      console.log('configuration                         charts  solve median    p95  solve+redraw median    p95  target');
      const configs = [
        [2, 1, 'desktop'], [2, 1, 'tall'], [2, 4, 'phone'],
        [4, 1, 'desktop'], [4, 4, 'desktop'], [4, 1, 'tall'], [4, 4, 'tall'], [4, 4, 'phone'],
      ];
      for (const [chain, throttle, viewport] of configs) {
        const m = await measure(env, { chain, throttle, steps, viewport });
        const target = chain === 2 ? (throttle === 1 ? TARGETS.totalP95 : null) : TARGETS.chainP95;
        const met = target === null ? '' : m.total.p95 <= target ? `<= ${target}: met` : `<= ${target}: MISSED`;
        if (target !== null && m.total.p95 > target) ok = false;
        const name = `${chain} masses, CPU ${throttle}x, ${viewport} ${VIEWPORTS[viewport].join('x')}`;
        console.log(`${name.padEnd(37)} ${String(m.redrawn).padStart(6)} ${m.solve.median.toFixed(2).padStart(13)} ${m.solve.p95.toFixed(2).padStart(6)}`
          + ` ${m.total.median.toFixed(2).padStart(20)} ${m.total.p95.toFixed(2).padStart(6)}  ${met}`);
      }
    } else {
      const m = await measure(env, { chain: CHAIN, throttle: THROTTLE, steps: STEPS, viewport: VIEWPORT, soakSeconds: SOAK });
      console.log(`${CHAIN} masses${ROBUST ? ', robust to the stiffness' : ''}, CPU throttled ${THROTTLE}x, viewport ${VIEWPORT} ${VIEWPORTS[VIEWPORT].join(' x ')}: ${m.redrawn} charts redrawn per step`);
      console.log(`timer: ${m.isolated ? 'cross-origin isolated, performance.now() to 5 us' : 'not cross-origin isolated, performance.now() to 100 us'}`);
      console.log('per slider step [ms]      n   median     mean      p95      max');
      for (const r of [m.solve, m.total, ...Object.entries(m.perSlider).map(([id, v]) => summary(`  solve+redraw #${id}`, v))]) console.log(row(r));
      if (ROBUST) {
        console.log('robust checkbox on: no target (the targets are the plain page\'s)');
      } else if (CHAIN === 2 && THROTTLE === 1) {
        const okSolve = m.solve.median <= TARGETS.solveMedian;
        const okTotal = m.total.p95 <= TARGETS.totalP95;
        console.log(`target solve median <= ${TARGETS.solveMedian} ms: ${okSolve ? 'met' : 'MISSED'} (${m.solve.median.toFixed(3)} ms)`);
        console.log(`target solve+redraw p95 <= ${TARGETS.totalP95} ms: ${okTotal ? 'met' : 'MISSED'} (${m.total.p95.toFixed(2)} ms)`);
        ok = okSolve && okTotal;
      } else if (CHAIN === 4) {
        ok = m.total.p95 <= TARGETS.chainP95;
        console.log(`target solve+redraw p95 <= ${TARGETS.chainP95} ms: ${ok ? 'met' : 'MISSED'} (${m.total.p95.toFixed(2)} ms)`);
      }
    }
  } finally {
    await env.close();
  }
  if (STRICT && !ok) process.exit(1);
}

main().catch((e) => {
  console.error(`bench-browser: ${e.stack || e}`);
  process.exit(2);
});
