// Background jobs off the main thread, so dragging a slider stays smooth: the sweep over the
// displacement (Figure 10), the robustness curves of a solution, and the thorough solve that
// searches further where the quick one found no certified answer. One job at a time; the
// page keeps one worker per kind and drops answers that a newer request made stale.
import init, { solve, sweep, robustness } from './pkg/frictopt.js';

const ready = init();

const JOBS = {
  solve: ({ params }) => solve(params, null),
  sweep: ({ params, from, to, steps }) => sweep(params, from, to, steps),
  robustness: ({ params, solution, points }) => robustness(params, solution, points),
};

self.onmessage = async (e) => {
  const { id, kind } = e.data;
  try {
    await ready;
    const run = JOBS[kind];
    if (!run) throw new Error(`unknown job "${kind}"`);
    self.postMessage({ id, kind, value: run(e.data) });
  } catch (err) {
    self.postMessage({ id, kind, error: err && err.message ? err.message : String(err) });
  }
};
