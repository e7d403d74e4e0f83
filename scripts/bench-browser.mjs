#!/usr/bin/env node
// Browser benchmark: drags the friction, stiffness and displacement sliders step by step in
// headless Chromium and reports the page's own timings per step: the wasm solve (`#solve-ms`,
// measured in JS around the solve call) and solve + redraw of all plots (`#total-ms`).
//
//   node scripts/bench-browser.mjs [--steps N] [--strict] [--soak SECONDS]
//
// --steps N: mouse positions per end-to-end drag (default 150, about one per pixel of the
// 150 px wide sliders, which is what a slow hand drag produces; a fast drag skips pixels, so
// e.g. --steps 40 makes each step a larger parameter change and the solves a bit slower).
//
// Targets: solve median <= 0.5 ms, solve + redraw p95 <= 10 ms (well inside a 60 Hz frame). Prints
// both; with --strict exits 1 when a target is missed. `--soak S` then drags every slider end to
// end repeatedly for S seconds and reports JS heap and wasm memory before and after (after a
// forced GC), and whether the page still answers. Needs www/pkg (bash scripts/wasm-env.sh build).
import { start, open, closePage, drag, sweepSettled, text, frames } from '../tests/e2e/lib.mjs';

const args = process.argv.slice(2);
const STEPS = args.includes('--steps') ? Number(args[args.indexOf('--steps') + 1]) : 150;
const STRICT = args.includes('--strict');
const SOAK = args.includes('--soak') ? Number(args[args.indexOf('--soak') + 1]) : 0;
const TARGETS = { solveMedian: 0.5, totalP95: 10 };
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
  return { name, n: v.length, median: quantile(v, 0.5), p95: quantile(v, 0.95), max: v[v.length - 1] };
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

async function main() {
  const env = await start();
  const solve = [];
  const total = [];
  const perSlider = {};
  let page;
  try {
    page = await open(env);
    await sweepSettled(page);
    for (const [id, from, to] of SWEEPS) {
      await drag(page, id, from, { steps: 4 });
      await sweepSettled(page);
      let last = await text(page, '#tf');
      await drag(page, id, to, {
        steps: STEPS,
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
      if (status !== 'ok') console.log(`note: #${id} at ${to}: ${status}`);
    }
    if (SOAK > 0) await soak(page, SOAK);
    if (page.problems.length) console.log(`console/page errors:\n  ${page.problems.join('\n  ')}`);
  } finally {
    if (page) await closePage(page);
    await env.close();
  }

  const rows = [summary('solve', solve), summary('solve+redraw', total),
    ...Object.entries(perSlider).map(([id, v]) => summary(`  solve+redraw #${id}`, v))];
  console.log('per slider step [ms]      n   median      p95      max');
  for (const r of rows) {
    console.log(`${r.name.padEnd(22)} ${String(r.n).padStart(4)} ${r.median.toFixed(2).padStart(8)} ${r.p95.toFixed(2).padStart(8)} ${r.max.toFixed(2).padStart(8)}`);
  }
  const s = rows[0];
  const t = rows[1];
  const okSolve = s.median <= TARGETS.solveMedian;
  const okTotal = t.p95 <= TARGETS.totalP95;
  console.log(`target solve median <= ${TARGETS.solveMedian} ms: ${okSolve ? 'met' : 'MISSED'} (${s.median.toFixed(2)} ms)`);
  console.log(`target solve+redraw p95 <= ${TARGETS.totalP95} ms: ${okTotal ? 'met' : 'MISSED'} (${t.p95.toFixed(2)} ms)`);
  if (STRICT && !(okSolve && okTotal)) process.exit(1);
}

main().catch((e) => {
  console.error(`bench-browser: ${e.stack || e}`);
  process.exit(2);
});
