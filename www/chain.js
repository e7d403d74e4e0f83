// The chain's controls: how many masses (2 to 5), each mass, each spring and damper, and
// which mass is pushed (the input and the friction act on the same mass, as in the model).
// The visible stiffness slider sets every spring at once; the per-spring boxes hold the truth.
//
// URL keys: `m` (list of masses), `k` (one value for all springs, or a list), `c` (dampers),
// `s` (pushed mass, 1-based); the paper's `m1`, `m2` keep working.

import { readValue, showValue } from './numbox.js';

const $ = (id) => document.getElementById(id);

export const MOST = 5; // masses the page offers (the library takes up to 6)
const DEFAULT = { masses: [1, 2, 1, 1, 1], stiffness: 1, damping: 0 };

const list = (text) => String(text).split(',').map((v) => parseFloat(v));
const count = () => parseInt($('count').value, 10);
const num = (id) => readValue($(id));

/** The chain as the solver's request names it: `masses`, `stiffness`, `damping`, `actuated`. */
export function readChain() {
  const n = count();
  const masses = Array.from({ length: n }, (_, i) => num(`m${i + 1}-num`));
  const stiffness = Array.from({ length: n - 1 }, (_, i) => num(`k${i + 1}-num`));
  const damping = Array.from({ length: n - 1 }, (_, i) => num(`c${i + 1}-num`));
  return {
    masses, stiffness, damping: damping.every((c) => c === 0) ? [] : damping, actuated: parseInt($('pushed').value, 10),
  };
}

/** Shows the rows of the first `n` masses and `n - 1` springs, and offers masses 1..n to push. */
function showCount(n) {
  document.querySelectorAll('.mass-row').forEach((row) => { row.hidden = Number(row.dataset.index) >= n; });
  document.querySelectorAll('#springs .cell, #dampers .cell').forEach((c) => { c.hidden = Number(c.dataset.index) >= n - 1; });
  const pushed = $('pushed');
  const keep = Math.min(parseInt(pushed.value, 10) || 1, n);
  pushed.replaceChildren(...Array.from({ length: n }, (_, i) => new Option(String(i + 1), String(i + 1))));
  pushed.value = String(keep);
  markPushed();
}

function markPushed() {
  const s = parseInt($('pushed').value, 10) - 1;
  document.querySelectorAll('.mass-row').forEach((row) => {
    row.querySelector('.pushed-mark').textContent = Number(row.dataset.index) === s ? '(pushed, with friction)' : '';
  });
}

/** Sets every spring to `k` (the visible stiffness slider). */
export function setAllSprings(k) {
  for (let i = 1; i < MOST; i += 1) showValue($(`k${i}-num`), k);
}

/** Puts `chain` (any of `masses`, `stiffness` (number or list), `damping`, `actuated`) on the controls. */
export function setChain(chain) {
  if (chain.masses) {
    const n = Math.min(Math.max(chain.masses.length, 2), MOST);
    $('count').value = String(n);
    showCount(n);
    chain.masses.slice(0, n).forEach((m, i) => { showValue($(`m${i + 1}-num`), m); $(`m${i + 1}`).value = m; });
  }
  if (chain.stiffness !== undefined) {
    const k = [].concat(chain.stiffness);
    if (k.length === 1) setAllSprings(k[0]);
    else k.slice(0, MOST - 1).forEach((v, i) => { showValue($(`k${i + 1}-num`), v); });
    showValue($('k-num'), k[0]);
    $('k').value = k[0];
  }
  if (chain.damping !== undefined) {
    const c = [].concat(chain.damping);
    for (let i = 0; i < MOST - 1; i += 1) showValue($(`c${i + 1}-num`), c.length === 1 ? c[0] : (c[i] ?? 0));
  }
  if (chain.actuated !== undefined) {
    $('pushed').value = String(Math.min(Math.max(chain.actuated, 1), count()));
    markPushed();
  }
}

/** The paper's two-mass benchmark (eq. (26)): m = 1, 2, k = 1, no dampers, mass 1 pushed. */
export function benchmarkChain() {
  return { masses: DEFAULT.masses.slice(0, 2), stiffness: DEFAULT.stiffness, damping: DEFAULT.damping, actuated: 1 };
}

/** The chain keys of a URL's query (`m`, `k`, `c`, `s`, and the paper's `m1`, `m2`). */
export function chainFromUrl(q) {
  const chain = {};
  if (q.has('m')) chain.masses = list(q.get('m'));
  else if (q.has('m1') || q.has('m2')) chain.masses = [q.get('m1') ?? 1, q.get('m2') ?? 2].map(Number);
  if (q.has('k')) chain.stiffness = list(q.get('k'));
  if (q.has('c')) chain.damping = list(q.get('c'));
  if (q.has('s')) chain.actuated = parseInt(q.get('s'), 10);
  return chain;
}

/** Writes `chain` into the query `q`: one `k` when all springs agree, `c` and `s` only when set. */
export function chainToUrl(q, chain) {
  q.set('m', chain.masses.join(','));
  const k = chain.stiffness;
  q.set('k', k.every((v) => v === k[0]) ? String(k[0]) : k.join(','));
  if (chain.damping.length) q.set('c', chain.damping.join(','));
  if (chain.actuated !== 1) q.set('s', String(chain.actuated));
}

/**
 * Where to show an error about `parameter` (`masses`, `stiffness`, `damping`, `actuated`),
 * element `index` (0-based) when known: `{slot, field}` (error text slot, input to mark), or
 * null when the parameter is not the chain's.
 */
export function chainControl(parameter, index) {
  const i = Number.isInteger(index) ? index : 0;
  switch (parameter) {
    case 'masses': return { slot: `m${i + 1}-error`, field: `m${i + 1}-num` };
    case 'stiffness': return { slot: 'springs-error', field: `k${i + 1}-num` };
    case 'damping': return { slot: 'dampers-error', field: `c${i + 1}-num` };
    case 'actuated': return { slot: 'dampers-error', field: 'pushed' };
    default: return null;
  }
}

/** The words for a chain control id (`m3` -> `mass 3`), for "try moving the ... slider". */
export function chainLabel(id) {
  const m = /^([mkc])(\d)$/.exec(id);
  if (!m) return null;
  return { m: 'mass', k: 'stiffness', c: 'damper' }[m[1]] + ` ${m[2]}`;
}

/**
 * Wires the chain's controls; `changed(id)` runs after any of them changed (`id` the control,
 * e.g. `m3`, `k2`, `count`).
 */
export function wireChain(changed) {
  for (let i = 1; i <= MOST; i += 1) {
    const slider = $(`m${i}`);
    const box = $(`m${i}-num`);
    slider.addEventListener('input', () => { showValue(box, slider.value); changed(`m${i}`); });
    box.addEventListener('input', () => { if (box.value !== '') slider.value = box.value; changed(`m${i}`); });
  }
  for (let i = 1; i < MOST; i += 1) {
    $(`k${i}-num`).addEventListener('input', () => changed(`k${i}`));
    $(`c${i}-num`).addEventListener('input', () => changed(`c${i}`));
  }
  $('count').addEventListener('change', () => {
    const n = count();
    // new masses and springs start at the defaults (the stiffness slider's value for springs)
    for (let i = 0; i < n; i += 1) if (!Number.isFinite(num(`m${i + 1}-num`))) $(`m${i + 1}-num`).value = DEFAULT.masses[i];
    showCount(n);
    changed('count');
  });
  $('pushed').addEventListener('change', () => { markPushed(); changed('pushed'); });
  showCount(count());
}
