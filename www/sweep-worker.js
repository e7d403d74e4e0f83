// Computes the sweep (Figure 10) off the main thread, so dragging a slider stays smooth.
import init, { sweep } from './pkg/frictopt.js';

const ready = init();

self.onmessage = async (e) => {
  const { id, key, params, from, to, steps } = e.data;
  try {
    await ready;
    self.postMessage({ id, key, sweep: sweep(params, from, to, steps) });
  } catch (err) {
    self.postMessage({ id, key, error: err && err.message ? err.message : String(err) });
  }
};
