import { start, open, closePage, sweepSettled } from '../tests/e2e/lib.mjs';
const env = await start();
const page = await open(env, 'index.html', { width: 1280, height: 900 });
await sweepSettled(page);
const out = await page.evaluate(async () => {
  const m = await import('./www/pkg/frictopt.js');
  const ex = new m.Explorer();
  const base = { masses: [1, 2], stiffness: [1], friction: 0.4, u_max: 1, displacement: 1, samples: 400, effort: 'interactive' };
  const time = (req, n = 200) => { ex.solve(req); const t0 = performance.now(); for (let i = 0; i < n; i++) ex.solve({ ...req, displacement: 1 + 0.01 * (i % 10) }); return (performance.now() - t0) / n; };
  const chain = { ...base, masses: [1, 1, 1, 1], stiffness: [1, 1, 1], displacement: 2 };
  const r = {};
  r.two400 = time(base); r.two50 = time({ ...base, samples: 50 }); r.two2 = time({ ...base, samples: 10 });
  r.four400 = time(chain, 100); r.four50 = time({ ...chain, samples: 50 }, 100);
  let prev = m.solve(base, null); const t0 = performance.now(); for (let i = 0; i < 200; i++) prev = m.solve({ ...base, displacement: 1 + 0.01 * (i % 10) }, prev); r.fnSolve = (performance.now() - t0) / 200;
  { const t0 = performance.now(); for (let i = 0; i < 500; i++) m.limits(base); r.limits = (performance.now() - t0) / 500; }
  { const t0 = performance.now(); for (let i = 0; i < 500; i++) m.version(); r.version = (performance.now() - t0) / 500; }
  { const s = m.solve(base, null); const t0 = performance.now(); for (let i = 0; i < 100; i++) m.robustness(base, s.solution, 2); r.robust2 = (performance.now() - t0) / 100; }
  { const s = m.solve(base, null); r.solutionJson = JSON.stringify(s.solution).length; r.keys = Object.keys(s.solution).map((k) => `${k}:${JSON.stringify(s.solution[k]).length}`).join(' '); }
  return r;
});
console.log(JSON.stringify(out, null, 1));
await closePage(page);
process.exit(0);
