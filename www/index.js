// The page: reads the controls, asks the wasm Explorer to solve and draw, shows the readouts.
// No numerics here: every number shown comes from the library (the animation only interpolates
// the sampled series).
import init, { Explorer, charts as chartList, limits, solve, version } from './pkg/frictopt.js';
import { drawMasses } from './animation.js';
import { readValue, showValue } from './numbox.js';
import {
  readChain, setChain, setAllSprings, benchmarkChain, chainFromUrl, chainToUrl, chainControl, chainLabel, wireChain,
} from './chain.js';

const $ = (id) => document.getElementById(id);

// Controls: slider id -> URL key. Each slider has a number box `${id}-num` and an error slot
// `${id}-error`. The chain (masses, springs, dampers, pushed mass) is chain.js's; the stiffness
// slider `k` sets all its springs. The static friction `fs` is kept at least the sliding
// friction `fc`, and moves with it while the two are equal (the paper's model).
const CONTROLS = { fc: 'fc', fs: 'fs', k: 'k', d: 'd', umax: 'U' };
const BENCHMARK = { fc: 0.4, fs: 0.4, k: 1, d: 1, umax: 1, chain: benchmarkChain() }; // eq. (26)
const PRESETS = { // beyond the paper's situations (those only set d)
  chain3: { ...BENCHMARK, d: 2, chain: { masses: [1, 1, 1], stiffness: 1, damping: 0, actuated: 1 } },
  damped: { ...BENCHMARK, d: 2, chain: { ...benchmarkChain(), damping: 0.2 } },
};
const SWEEP = { from: 0.1, to: 16, steps: 120 };
const SAMPLES = 400;
const ROBUSTNESS_POINTS = 41; // ratios 0.5 to 1.5 in steps of 0.025
const REGION_TEXT = {
  I: 'Region I: the pushed mass moves backwards for a while (velocity reversal), no sticking.',
  II: 'Region II: the pushed mass reverses, then sticks until the input has turned.',
  III: 'Region III: the pushed mass sticks for a while but never moves backwards.',
  IV: 'Region IV: the pushed mass always moves forward; friction only biases the bang-bang input.',
};

// The charts: one `<canvas data-chart="name">` each, named as in the library's registry
// (`charts()`), with its text summary in the element its `aria-describedby` names.
const charts = [...document.querySelectorAll('canvas[data-chart]')].map((canvas) => ({
  name: canvas.dataset.chart, canvas, summary: $(canvas.getAttribute('aria-describedby')),
  info: null, cursor: null, frame: null, box: null, visible: false,
}));
const out = {
  status: $('status'), tf: $('tf'), region: $('region'), certOk: $('cert-ok'), certH: $('cert-h'),
  residual: $('residual'), solveMs: $('solve-ms'), totalMs: $('total-ms'), gs: $('gs'),
  regionText: $('region-text'), time: $('time'), timeValue: $('time-value'), play: $('play'),
  speed: $('speed'), eventName: $('event-name'), robustPrice: $('robust-price'),
};
const anim = $('anim');

let explorer;
let result = null; // last good solve: {solution, series (the animated columns), transfer_function, failure}
let resultParams = null;
let lastChanged = 'd';
let scheduled = false;
let sweepKey = null; // model the kept sweep belongs to
let urlTimer = 0;
const pixelRatio = new Map(); // canvas -> canvas pixels per CSS pixel
const player = { playing: false, t: 0, last: 0 };

// ---- parameters ------------------------------------------------------------------------------

function readParams() {
  const p = Object.fromEntries(Object.keys(CONTROLS).map((id) => [id, readValue($(`${id}-num`))]));
  p.chain = readChain();
  p.robust = $('robust').checked;
  return p;
}

function request(p) {
  return { ...p.chain, friction: p.fc, static_friction: p.fs, u_max: p.umax, displacement: p.d, robust: p.robust ? 'stiffness' : 'none', samples: SAMPLES };
}

/** The model the kept sweep belongs to: everything but the displacement. */
function modelKey(p) {
  return JSON.stringify([p.fc, p.fs, p.umax, p.chain]);
}

function setControls(p) {
  for (const id of Object.keys(CONTROLS)) {
    if (p[id] === undefined) continue;
    showValue($(`${id}-num`), p[id]);
    $(id).value = p[id];
  }
  if (p.k !== undefined) setAllSprings(p.k);
  if (p.fc !== undefined) previousFc = Number(p.fc);
  if (p.chain) setChain(p.chain);
  if (p.robust !== undefined) $('robust').checked = p.robust;
  syncLimits();
}

// Keeps each slider inside what the library accepts for the current model (`limits()`: for
// example the friction stays below the input bound), within the page's own slider range; an
// exclusive bound keeps the slider one step inside. The limits are the model's
// (`Limits::for_params` takes no displacement), so they are asked for again only when the
// model changed, and a bound is written only when it moved (each write restyles the slider).
let limitsKey = null;
const limitedSliders = [...document.querySelectorAll('.control[data-param]')]
  .map((control) => ({ param: control.dataset.param, slider: control.querySelector('input[type="range"]') }))
  .filter((c) => c.slider)
  .map((c) => ({ ...c, pageMin: Number(c.slider.min), pageMax: Number(c.slider.max), step: Number(c.slider.step) || 0 }));

function syncLimits() {
  const params = request(readParams());
  const key = JSON.stringify({ ...params, displacement: null });
  if (key === limitsKey) return;
  let bounds;
  try {
    bounds = limits(params);
  } catch {
    return; // a malformed value: the solve reports it
  }
  limitsKey = key;
  for (const { param, slider, pageMin, pageMax, step } of limitedSliders) {
    const b = bounds[param];
    if (!b) continue;
    const lo = b.min_inclusive ? b.min : b.min + step;
    const hi = b.max_inclusive ? b.max : b.max - step;
    if (Number.isFinite(lo)) setProperty(slider, 'min', String(Math.max(pageMin, lo)));
    if (Number.isFinite(hi)) setProperty(slider, 'max', String(Math.min(pageMax, hi)));
  }
}

/** Sets `el[name]` to `value` unless it already is (a DOM write invalidates style or layout). */
function setProperty(el, name, value) {
  if (el[name] !== value) el[name] = value;
}

function paramsFromUrl() {
  const q = new URLSearchParams(location.search);
  const p = {};
  for (const [id, key] of Object.entries(CONTROLS)) if (q.has(key) && id !== 'k') p[id] = q.get(key);
  if (p.fs === undefined && p.fc !== undefined) p.fs = p.fc; // links from before f_s: the paper's model
  p.chain = chainFromUrl(q); // `k` may be a list, one value per spring
  if (q.has('robust')) p.robust = q.get('robust') === 'stiffness';
  return p;
}

function writeUrl(p) {
  clearTimeout(urlTimer); // replaceState on every drag step would be throttled by the browser
  urlTimer = setTimeout(() => {
    const q = new URLSearchParams();
    for (const [id, key] of Object.entries(CONTROLS)) if (id !== 'k' && !(id === 'fs' && p.fs === p.fc)) q.set(key, String(p[id]));
    chainToUrl(q, p.chain);
    if (p.robust) q.set('robust', 'stiffness');
    history.replaceState(null, '', `${location.pathname}?${q}`);
  }, 200);
}

// ---- solve and draw ----------------------------------------------------------------------------

// A control being moved asks for an "interactive" solve: every start of the solver but its
// last resort, which can take a second or more in the stick-slip corner of the sliders and
// would freeze a drag. Where that leaves no certified answer, a "thorough" solve follows once
// the controls rest, so the answer at rest is the one a fresh page at this URL gives.
let thoroughTimer = 0;

function schedule() {
  clearTimeout(thoroughTimer);
  if (scheduled) return; // coalesce: the next frame reads the latest control values
  scheduled = true;
  requestAnimationFrame(() => {
    scheduled = false;
    update();
  });
}

// The thorough solve runs in a worker (`solveJobs`), so the page stays responsive while it
// searches (up to a few seconds in the stick-slip corner); its answer, if the controls have
// not moved since, warm-starts the page's own solve, which then tracks it at once.
function searchFurther() {
  const p = readParams();
  const params = request(p);
  out.status.textContent = 'no certified answer among the quick candidates: searching further in the background (this can take a few seconds)…';
  out.status.className = 'warning';
  solveJobs.request({ params: { ...params, effort: 'thorough' }, key: JSON.stringify(params) });
}

// A certified quick answer is an extremal, not necessarily the fastest: where the pushed mass
// reverses or sticks, the thorough solve has starts and descents that the quick one skips, and
// can find a faster certified profile (the solver's `descend_from_slower_landings`). There it
// runs in the worker once the controls rest, without a status message, and its answer is taken
// only where it is faster; so the answer at rest is the one the library and the CLI give.
function checkFaster() {
  const params = request(readParams());
  solveJobs.request({ params: { ...params, effort: 'thorough' }, key: JSON.stringify(params), faster: true });
}

function reversesOrSticks(s) {
  return s.velocity_zeros.length > 0 || s.stuck_intervals.length > 0;
}

// The page's own solve is always the quick one ("interactive": without the solver's slow last
// resort); the thorough search runs in the worker (`searchFurther`), whose answer comes back as
// `from` to warm-start it.
function update(from = null) {
  const p = readParams();
  writeUrl(p);
  const t0 = performance.now();
  let r;
  try {
    const params = { ...request(p), effort: 'interactive' };
    r = from ? explorer.solve_from(params, from) : explorer.solve(params);
  } catch (e) {
    showError(e);
    // A robust solve skips its slowest start in the quick solve: try it in the worker.
    if (!from && p.robust && e.parameter === 'robust') thoroughTimer = setTimeout(searchFurther, 2 * LAZY_DELAY_MS);
    return;
  }
  if (!from && (r.failure || !r.solution.certificate.certified)) {
    thoroughTimer = setTimeout(searchFurther, 2 * LAZY_DELAY_MS);
  } else if (!from && !p.robust && reversesOrSticks(r.solution)) {
    thoroughTimer = setTimeout(checkFaster, 2 * LAZY_DELAY_MS);
  }
  const t1 = performance.now();
  result = r;
  resultParams = p;
  clearError();
  showVerdict(r);
  try {
    drawCharts('solve');
    const key = modelKey(p);
    if (key !== sweepKey) requestSweep(p, key);
    else drawSweep();
    requestRobustness(p);
  } catch (e) {
    showError({ message: `drawing failed: ${e.message || e}` });
  }
  showReadouts(r, t1 - t0, performance.now() - t0);
}

// Draws every chart drawn from `source` ('solve' or 'sweep', from the registry) and keeps the
// frames of those with a time axis for the cursor. A chart on screen is redrawn with every
// result; one off screen is only marked stale (`data-stale`) and drawn as soon as it scrolls
// into view or when the sliders have been still for a moment, so a drag costs the solve and
// the charts a person can see (a chart just below the fold is not one of them). The text summaries (for screen readers, which read a
// chart's description when it gets the focus, not while a slider moves) are written once the
// sliders rest: until then the canvas is marked `data-summary-stale`.
const LAZY_DELAY_MS = 150;
let lazyTimer = 0;

function drawChart(c) {
  explorer.draw(c.name, c.canvas);
  if (c.info.time_axis || c.info.readout) c.frame = explorer.frame(c.name);
  if (reading.chart === c) hideValueBox(); // its values were of the previous result
  delete c.canvas.dataset.stale;
}

function drawCharts(source) {
  for (const c of charts) {
    if (c.info.source !== source) continue;
    if (c.visible) drawChart(c);
    else c.canvas.dataset.stale = '';
    if (c.summary) c.canvas.dataset.summaryStale = '';
  }
  if (source === 'solve') setTime(Math.min(player.t, result.solution.final_time));
  clearTimeout(lazyTimer);
  lazyTimer = setTimeout(drawStale, LAZY_DELAY_MS);
}

/**
 * Draws the charts marked stale (all of them, or only those on screen); with all of
 * them (the sliders rest) also writes the summaries marked stale.
 */
function drawStale(visibleOnly = false) {
  try {
    for (const c of charts) {
      if (!visibleOnly && 'summaryStale' in c.canvas.dataset) {
        c.summary.textContent = explorer.summary(c.name);
        delete c.canvas.dataset.summaryStale;
      }
      if (!('stale' in c.canvas.dataset) || (visibleOnly && !c.visible)) continue;
      drawChart(c);
      if (c.cursor && result) placeCursor(c.cursor, c.canvas, c.frame, player.t);
    }
  } catch (e) {
    showError({ message: `drawing failed: ${e.message || e}` });
  }
}

function watchCharts() {
  if (!('IntersectionObserver' in window)) {
    for (const c of charts) c.visible = true;
    return;
  }
  const byCanvas = new Map(charts.map((c) => [c.canvas, c]));
  const seen = new IntersectionObserver((entries) => {
    for (const e of entries) byCanvas.get(e.target).visible = e.isIntersecting;
    drawStale(true);
  });
  for (const c of charts) seen.observe(c.canvas);
}

function drawSweep() {
  if (sweepKey !== null) drawCharts('sweep');
}

// A certificate passed at grazing stops (the velocity of the pushed mass just touches zero
// between two switches, the optimum sits on the kink between two friction structures) says where.
// With static friction above sliding the mass sticks at that stop (a tangential stop; with
// f_s = f_c a stick there lasts an instant and is not named).
function certifiedText(c, stuck, staticExcess) {
  const grazes = c.grazes || [];
  if (!grazes.length) return 'yes';
  const at = grazes.map((w) => (0.5 * (w[0] + w[1])).toFixed(2)).join(', ');
  const sticks = staticExcess && (stuck || []).some(([a]) => grazes.some(([w0, w1]) => w0 <= a && a <= w1));
  return `yes, at a grazing stop: the pushed mass's velocity just touches zero near t = ${at}${sticks ? ' and it sticks there' : ''}`;
}

function showReadouts(r, solveMs, totalMs) {
  const s = r.solution;
  setText(out.tf, s.final_time.toFixed(4));
  setText(out.region, s.region);
  setText(out.regionText, REGION_TEXT[s.region] || '');
  setText(out.certOk, s.certificate.certified ? certifiedText(s.certificate, s.stuck_intervals, resultParams && resultParams.fs > resultParams.fc) : `no${s.certificate.note ? ` (${s.certificate.note})` : ''}`);
  const h = s.certificate.max_abs_hamiltonian;
  setText(out.certH, Number.isFinite(h) ? h.toExponential(1) : 'not propagated');
  setText(out.residual, s.residual.toExponential(1));
  setText(out.gs, r.transfer_function);
  setText(out.solveMs, solveMs.toFixed(2));
  setText(out.totalMs, totalMs.toFixed(1));
  setProperty(out.time, 'max', String(s.final_time));
  setText(out.robustPrice, s.robust ? robustPrice(s) : robustFallback(r) ? 'none found: the plain profile is shown' : 'off');
}

/** Sets `el`'s text unless it already is that (an unchanged text need not be laid out again). */
function setText(el, text) {
  if (el.textContent !== text) el.textContent = text;
}

/**
 * True when the robust profile asked for (in `p`, the controls `r` was solved for) was not found
 * and `r` is the plain one drawn instead.
 */
function robustFallback(r, p = resultParams) {
  return Boolean(r.failure) && !r.solution.robust && Boolean(p && p.robust);
}

/** `robust: t_f = X, plain Y (+Z%)`, as the sensitivity chart heads it. */
function robustPrice(s) {
  const plain = s.robust.plain_final_time;
  return `robust: t_f = ${s.final_time.toFixed(4)}, plain ${plain.toFixed(4)} (+${(100 * s.robust.price).toFixed(1)}%)`;
}

// ---- errors ------------------------------------------------------------------------------------

const LABELS = { robust: 'displacement', fc: 'friction', fs: 'static friction', k: 'stiffness', d: 'displacement', umax: 'input bound', count: 'stiffness', pushed: 'stiffness' };
const label = (id) => LABELS[id] || chainLabel(id) || 'displacement';

// A result that is not a certified answer is still drawn (the best candidate the solver has),
// marked, with the reason and the slider to move.
function showVerdict(r) {
  const cert = r.solution.certificate;
  if (robustFallback(r)) {
    // No robust profile here: the plain one is drawn, and the checkbox says why.
    errorShown = true; // cleared with the next answer
    setText($('robust-error'), r.failure);
    out.status.textContent = r.failure;
    out.status.className = 'warning';
    return;
  }
  if (!r.failure && r.solution.robust) {
    const exact = r.solution.robust.exactly_robust ? 'exactly robust' : 'not exactly robust: the pushed mass stops, so its stops move with the springs (rigid-body part of dx/dk left)';
    const how = Number.isFinite(cert.max_abs_hamiltonian) ? 'costate of the doubled system' : 'needle variations, with friction';
    const contact = r.solution.robust.contact;
    out.status.textContent = cert.certified && contact
      ? `robust profile, ${exact}; certified on a contact: the fastest robust profile that does not cross the point where ${contact} (Pontryagin's conditions by ${how} with the contact held); robust to one sign of the stiffness error only`
      : cert.certified
      ? `robust profile, ${exact}; certified: Pontryagin's conditions hold (${how})`
      : r.solution.robust.kink
        ? `robust profile, ${exact}; a converged extremal, not certified: the descent on t_f stopped where ${r.solution.robust.kink}, a kink of the robust conditions, so a faster robust profile may exist beyond it`
        : `robust profile, ${exact}; a converged extremal, not certified: its Pontryagin conditions fail (${how}), so a faster robust profile exists`;
    // Not certified: the plots are marked as a candidate's, as for a plain answer.
    out.status.className = cert.certified ? 'ok' : 'warning';
    if (!cert.certified) document.body.classList.add('uncertified');
    return;
  }
  if (!r.failure && cert.certified) return;
  const why = r.failure || `the fastest manoeuvre found is not certified optimal: ${cert.note}`;
  out.status.textContent = `${why}. The plots show this best candidate; try moving the ${label(lastChanged)} slider a little.`;
  out.status.className = 'warning';
  document.body.classList.add('uncertified');
}

/**
 * Where an error is shown: `{slot, field}`, the error text's slot and the input to mark. The
 * chain's lists (masses, springs, dampers) by the error's `index`; the stiffness slider, which
 * sets every spring, keeps the errors of equal springs and its own; otherwise the control whose `data-param` is the
 * error's `parameter`, else the last one moved.
 */
function controlFor(err) {
  if (err.parameter === 'robust') return { slot: 'robust-error', field: 'robust' };
  const springs = readChain().stiffness;
  const bySlider = lastChanged === 'k' || springs.every((k) => Object.is(k, springs[0]));
  if (!(err.parameter === 'stiffness' && bySlider)) {
    const place = chainControl(err.parameter, err.index);
    if (place) return place;
  }
  const controls = [...document.querySelectorAll('.control[data-param]')].filter((c) => c.dataset.param === err.parameter);
  const control = controls.find((c) => Number(c.dataset.index ?? 0) === (err.index ?? 0)) || controls[0];
  const id = control ? control.querySelector('input[type="range"]').id : (CONTROLS[lastChanged] ? lastChanged : 'd');
  return { slot: `${id}-error`, field: id };
}

let errorShown = false; // an error text or mark is on a control (showError)

function showError(err) {
  clearError();
  errorShown = true;
  const message = err.message || String(err);
  const { slot, field } = controlFor(err);
  $(slot).textContent = message;
  $(field).setAttribute('aria-invalid', 'true');
  if ($(field).closest('details')) $(field).closest('details').open = true;
  out.status.textContent = message;
  out.status.className = 'error';
  document.body.classList.add('stale');
}

function clearError() {
  if (errorShown) {
    for (const el of document.querySelectorAll('#controls .error')) el.textContent = '';
    for (const el of document.querySelectorAll('#controls [aria-invalid]')) el.removeAttribute('aria-invalid');
    errorShown = false;
  }
  setText(out.status, 'ok');
  setProperty(out.status, 'className', 'ok');
  for (const mark of ['stale', 'uncertified']) if (document.body.classList.contains(mark)) document.body.classList.remove(mark);
}

// ---- background jobs: the sweep (Figure 10) and the robustness curves, each in its own worker -----

/**
 * A queue of one job at a time of `kind` in a worker (or, without workers, here after a
 * pause): `request(payload)` replaces any job not yet started; an answer that a newer request
 * made stale is dropped. While a job runs its `figure` is marked `pending`; a failure is
 * shown on it (`data-error`); `receive(value, job)` takes a fresh answer.
 */
function backgroundQueue({ kind, figure, compute, receive, fail = null }) {
  const q = { worker: null, busy: false, next: null, id: 0 };
  // Without a figure (the thorough solve) nothing is marked; failures also go to `fail`.
  const fig = figure ? $(figure) : null;
  const failed = (message, job) => {
    if (fig) fig.dataset.error = message;
    if (fail) fail(message, job);
  };
  const deliver = (msg, job) => {
    q.busy = false;
    if (msg.id === q.id) {
      fig?.classList.remove('pending');
      if (msg.error) {
        failed(msg.error, job);
      } else {
        if (fig) delete fig.dataset.error;
        try {
          receive(msg.value, job);
        } catch (e) {
          failed(e.message || String(e), job);
        }
      }
    }
    send();
  };
  const send = () => {
    const job = q.next;
    q.next = null;
    if (!job) return;
    q.busy = true;
    if (q.worker) {
      q.worker.onmessage = (e) => deliver(e.data, job);
      q.worker.postMessage(job);
      return;
    }
    setTimeout(() => { // no worker: compute here, after the main solve has been drawn
      try {
        deliver({ id: job.id, value: compute(job) }, job);
      } catch (e) {
        deliver({ id: job.id, error: e.message || String(e) }, job);
      }
    }, 250);
  };
  try {
    q.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    q.worker.onerror = () => { q.worker = null; q.busy = false; send(); };
  } catch {
    q.worker = null;
  }
  return {
    request(payload) {
      fig?.classList.add('pending');
      q.next = { id: ++q.id, kind, ...payload };
      if (!q.busy) send();
    },
  };
}

let sweeps;
let robustnessJobs;
let solveJobs;
let robustnessCurves = null; // the last robustness curves, for the exports

function startBackground() {
  sweeps = backgroundQueue({
    kind: 'sweep',
    figure: 'fig-sweep',
    compute: (job) => explorer.sweep(job.params, job.from, job.to, job.steps),
    receive: (value, job) => {
      if (value) explorer.set_sweep(value);
      sweepKey = job.key;
      drawSweep();
    },
  });
  solveJobs = backgroundQueue({
    kind: 'solve',
    figure: null,
    compute: (job) => solve(job.params, null),
    // Taken only if the controls still ask for what was searched for.
    receive: (value, job) => {
      if (JSON.stringify(request(readParams())) !== job.key) return;
      // A check for a faster profile (checkFaster) changes nothing where it found none.
      if (job.faster && !(value.solution && result && value.solution.final_time < result.solution.final_time * (1 - 1e-9))) return;
      // No robust profile found by the thorough search either: the plain one is drawn already.
      if (robustFallback(value, readParams())) {
        out.status.textContent = `searching further found no robust profile either: ${value.failure}`;
        out.status.className = 'warning';
        return;
      }
      update(value);
    },
    fail: (message, job) => {
      if (job.faster || JSON.stringify(request(readParams())) !== job.key) return;
      out.status.textContent = `searching further found no answer either: ${message}`;
      out.status.className = 'warning';
    },
  });
  robustnessJobs = backgroundQueue({
    kind: 'robustness',
    figure: 'fig-sensitivity',
    compute: () => explorer.robustness(ROBUSTNESS_POINTS),
    receive: (value) => {
      explorer.set_robustness(value);
      robustnessCurves = value;
      drawCharts('robustness');
    },
  });
}

function requestSweep(p, key) {
  sweeps.request({ key, params: request(p), ...SWEEP });
}

/**
 * The robustness curves of the shown solution (input held fixed, real plant varied), asked
 * for once the sliders rest: each costs dozens of simulations, which a drag need not wait for.
 */
let robustnessTimer = 0;
function requestRobustness(p) {
  $('fig-sensitivity').classList.add('pending');
  clearTimeout(robustnessTimer);
  robustnessTimer = setTimeout(() => {
    // the whole solution (a slider step's result carries only what the page reads)
    robustnessJobs.request({ params: request(p), solution: explorer.solution(), points: ROBUSTNESS_POINTS });
  }, LAZY_DELAY_MS);
}

// ---- time cursor and animation -----------------------------------------------------------------

function setTime(t) {
  hideValueBox(); // a read-out shows one instant: readOut shows it again after moving the cursor
  player.t = t;
  out.time.value = String(t);
  out.timeValue.textContent = t.toFixed(2);
  showEventName(t);
  // a stale chart gets its cursor when it is drawn (drawStale)
  for (const c of charts) if (c.cursor && !('stale' in c.canvas.dataset)) placeCursor(c.cursor, c.canvas, c.frame, t);
  if (result) {
    const s = result.series;
    drawMasses(anim, {
      time: s.time, positions: s.positions, velocities: s.velocities, input: s.input,
      target: result.solution.displacement, stuck: result.solution.stuck_intervals,
      uMax: resultParams.umax, friction: resultParams.fc,
      pushed: resultParams.chain.actuated - 1, damping: resultParams.chain.damping,
    }, t, pixelRatio.get(anim) || 1);
  }
}

function placeCursor(el, canvas, f, t) {
  const ratio = pixelRatio.get(canvas);
  if (!f || !ratio || !(t > f.x_min && t <= f.x_max)) { // hidden at the start
    el.style.display = 'none';
    return;
  }
  const x = f.left + ((t - f.x_min) / (f.x_max - f.x_min)) * (f.right - f.left);
  Object.assign(el.style, {
    display: 'block', left: `${x / ratio}px`, top: `${f.top / ratio}px`, height: `${(f.bottom - f.top) / ratio}px`,
  });
}

/**
 * The events of the shown manoeuvre, in time order: `{t, name}` for every control switch,
 * velocity zero of the pushed mass, stick and breakaway (from the solution, no numerics here).
 */
function events() {
  if (!result) return [];
  const s = result.solution;
  const v = `v_${resultParams.chain.actuated}`;
  const near = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, s.final_time);
  const list = [
    ...s.control_switches.map((t, i) => ({ t, name: `control switch ${i + 1}` })),
    ...s.velocity_zeros.map((t) => ({
      t, name: s.stuck_intervals.some(([a]) => near(a, t)) ? `${v} = 0: the pushed mass sticks` : `${v} = 0: the pushed mass reverses`,
    })),
    ...s.stuck_intervals.filter(([a]) => !s.velocity_zeros.some((t) => near(a, t))).map(([t]) => ({ t, name: 'the pushed mass sticks' })),
    ...s.stuck_intervals.filter(([, b]) => b < s.final_time && !near(b, s.final_time)).map(([, t]) => ({ t, name: 'the pushed mass breaks away' })),
    { t: s.final_time, name: 'final time: at rest at the target' },
  ];
  return list.sort((a, b) => a.t - b.t);
}

/** Jumps the time cursor to the next (`dir` = 1) or previous (-1) event. */
function stepEvent(dir) {
  if (!result) return;
  if (player.playing) togglePlay();
  const list = events();
  const eps = 1e-9 * Math.max(1, result.solution.final_time);
  const e = dir > 0 ? list.find((x) => x.t > player.t + eps) : [...list].reverse().find((x) => x.t < player.t - eps);
  if (e) setTime(e.t);
  else if (dir < 0) setTime(0);
}

function showEventName(t) {
  const eps = 1e-9 * Math.max(1, result ? result.solution.final_time : 1);
  const here = events().filter((e) => Math.abs(e.t - t) <= eps);
  out.eventName.textContent = here.length ? `t = ${t.toFixed(4)}: ${here.map((e) => e.name).join('; ')}` : '';
}

function togglePlay() {
  if (!result) return;
  player.playing = !player.playing;
  out.play.textContent = player.playing ? 'Pause' : 'Play';
  if (player.playing) {
    if (player.t >= result.solution.final_time) player.t = 0;
    player.last = performance.now();
    requestAnimationFrame(tick);
  }
}

function tick(now) {
  if (!player.playing || !result) return;
  const tf = result.solution.final_time;
  // model time per second: 3 to 8 s per manoeuvre at 1x, times the chosen speed (0.1x to 2x)
  const speed = (tf / Math.min(Math.max(tf * 0.7, 3), 8)) * (parseFloat(out.speed.value) || 1);
  const t = Math.min(player.t + ((now - player.last) / 1000) * speed, tf);
  player.last = now;
  setTime(t);
  if (t >= tf) togglePlay();
  else requestAnimationFrame(tick);
}

// ---- hover and touch read-outs ------------------------------------------------------------------

// The chart being read out and the position read: the library snaps it to the nearest sample of
// the chart's own series, formats the numbers and names the series; this only places the box.
const reading = { chart: null };

/** The x-axis value under CSS pixel `offsetX` of chart `c`'s canvas, through its drawn frame. */
function axisValue(c, offsetX) {
  const f = c.frame;
  const ratio = pixelRatio.get(c.canvas);
  if (!f || !ratio || f.right <= f.left) return null;
  return f.x_min + ((offsetX * ratio - f.left) / (f.right - f.left)) * (f.x_max - f.x_min);
}

/**
 * Reads chart `c` out under the pointer of event `e`: on a time chart the shared time cursor
 * (every chart and the animation) moves to the instant read and playback pauses; the sweep's
 * x axis is the displacement, so it only shows its nearest point.
 */
function readOut(c, e) {
  if (!result) return;
  if ('stale' in c.canvas.dataset) drawChart(c); // read what is drawn, and draw what is read
  const x = axisValue(c, e.offsetX);
  if (x === null) return;
  let r;
  try {
    r = explorer.readout(c.name, x);
  } catch {
    hideValueBox(); // nothing to read yet (no sweep, say)
    return;
  }
  if (c.info.time_axis) {
    if (player.playing) togglePlay();
    setTime(Math.min(Math.max(r.x, 0), result.solution.final_time));
    // the friction-ignored run has its own grid and runs past t_f: its own cursor shows its instant
    placeCursor(c.cursor, c.canvas, c.frame, r.x);
  }
  showValueBox(c, r);
}

/** Fills chart `c`'s value box from read-out `r` and places it beside the crosshair, inside the plot. */
function showValueBox(c, r) {
  const box = c.box;
  const rows = [`${r.axis} = ${r.x_text}`, ...(r.note ? [r.note] : []), ...r.values.map((v) => `${v.label} = ${v.text}`)];
  box.replaceChildren(...rows.map((text) => Object.assign(document.createElement('div'), { textContent: text })));
  box.hidden = false;
  reading.chart = c;
  const ratio = pixelRatio.get(c.canvas);
  const f = c.frame;
  const left = f.left / ratio;
  const right = f.right / ratio;
  const at = (f.left + ((r.x - f.x_min) / (f.x_max - f.x_min)) * (f.right - f.left)) / ratio;
  const w = box.offsetWidth;
  const gap = 8;
  // right of the crosshair where it fits, else left of it, and never outside the plotting area
  let bx = at + gap + w <= right ? at + gap : at - gap - w;
  bx = Math.max(left, Math.min(bx, right - w));
  Object.assign(box.style, { left: `${bx}px`, top: `${f.top / ratio + 4}px` });
}

function hideValueBox() {
  if (!reading.chart) return;
  reading.chart.box.hidden = true;
  reading.chart = null;
}

// Mouse: hovering reads out, leaving hides. Touch: a finger on the plot reads out, a sideways
// drag keeps reading (`touch-action: pan-y` leaves vertical scrolling to the page), and the box
// stays after the finger lifts until the page is touched elsewhere.
function wireReadout(c) {
  const read = (e) => readOut(c, e);
  c.canvas.addEventListener('pointermove', read);
  c.canvas.addEventListener('pointerdown', read);
  c.canvas.addEventListener('pointerleave', (e) => { if (e.pointerType !== 'touch' && reading.chart === c) hideValueBox(); });
  c.canvas.addEventListener('pointercancel', () => { if (reading.chart === c) hideValueBox(); });
}

// ---- layout, export, wiring ----------------------------------------------------------------------

function sizeCanvases() {
  const dpr = window.devicePixelRatio || 1;
  for (const c of [...charts.map((chart) => chart.canvas), anim]) {
    c.width = Math.max(1, Math.round(c.clientWidth * dpr));
    c.height = Math.max(1, Math.round(c.clientHeight * dpr));
    // canvas pixels per CSS pixel, kept so that drawing never reads layout (a forced reflow)
    pixelRatio.set(c, c.clientWidth > 0 ? c.width / c.clientWidth : 0);
  }
}

function redrawAll() {
  sizeCanvases();
  if (!result) return;
  drawCharts('solve');
  drawSweep();
  if (robustnessCurves) drawCharts('robustness');
}

function download(name, type, text) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function exportJson() {
  if (!result) return;
  const doc = {
    parameters: request(resultParams), solution: explorer.solution(), transfer_function: result.transfer_function,
    robustness: robustnessCurves && robustnessCurves.final_time === result.solution.final_time ? robustnessCurves : null,
  };
  download('frictopt-solution.json', 'application/json', JSON.stringify(doc, null, 2));
}

function exportRobustnessCsv() {
  if (robustnessCurves) download('frictopt-robustness.csv', 'text/csv', explorer.robustness_csv());
}

function exportCsv() {
  if (result) download('frictopt-series.csv', 'text/csv', explorer.series_csv());
}

// The static friction follows the sliding friction while they are equal, and is pushed up
// when the sliding friction passes it.
let previousFc = BENCHMARK.fc;
function followFriction(fc) {
  const f = parseFloat(fc);
  if (!Number.isFinite(f)) return; // a number box being typed in
  const fs = $('fs-num');
  const s = readValue(fs);
  if (s === previousFc || s < f) {
    showValue(fs, fc);
    $('fs').value = fc;
  }
  previousFc = f;
}

function wire() {
  for (const id of Object.keys(CONTROLS)) {
    const slider = $(id);
    const num = $(`${id}-num`);
    slider.addEventListener('input', () => {
      if (id === 'fc') followFriction(slider.value);
      showValue(num, slider.value);
      lastChanged = id;
      if (id === 'k') setAllSprings(slider.value);
      syncLimits(); // the limits of one parameter may depend on another (friction < U)
      schedule();
    });
    num.addEventListener('input', () => {
      if (id === 'fc') followFriction(num.value);
      if (num.value !== '') slider.value = num.value;
      lastChanged = id;
      if (id === 'k') setAllSprings(num.value);
      syncLimits(); // the limits of one parameter may depend on another (friction < U)
      schedule();
    });
  }
  $('reset').addEventListener('click', () => { setControls({ ...BENCHMARK, robust: false }); schedule(); });
  $('robust').addEventListener('change', () => { lastChanged = 'robust'; schedule(); });
  $('preset').addEventListener('change', (e) => {
    if (e.target.value) {
      setControls(PRESETS[e.target.value] || { ...BENCHMARK, d: parseFloat(e.target.value) });
      schedule();
    }
    e.target.value = '';
  });
  $('export-json').addEventListener('click', exportJson);
  $('export-csv').addEventListener('click', exportCsv);
  $('export-robustness').addEventListener('click', exportRobustnessCsv);
  document.addEventListener('pointerdown', (e) => { if (reading.chart && e.target !== reading.chart.canvas) hideValueBox(); });
  wireChain((id) => { lastChanged = id; schedule(); });
  out.play.addEventListener('click', togglePlay);
  $('next-event').addEventListener('click', () => stepEvent(1));
  $('prev-event').addEventListener('click', () => stepEvent(-1));
  document.addEventListener('keydown', (e) => {
    // arrows step through events unless a control that uses them has the focus
    if (e.altKey || e.ctrlKey || e.metaKey || !['ArrowRight', 'ArrowLeft'].includes(e.key)) return;
    if (e.target.closest && e.target.closest('input, select, textarea')) return;
    e.preventDefault();
    stepEvent(e.key === 'ArrowRight' ? 1 : -1);
  });
  out.time.addEventListener('input', () => {
    if (player.playing) togglePlay();
    setTime(parseFloat(out.time.value));
  });
  let resizeFrame = 0;
  window.addEventListener('resize', () => {
    cancelAnimationFrame(resizeFrame);
    resizeFrame = requestAnimationFrame(redrawAll);
  });
}

// Joins each canvas to its registry entry, gives the charts with a time axis a cursor and those
// with a read-out a value box.
function setUpCharts() {
  const registry = new Map(chartList().map((c) => [c.name, c]));
  for (const c of charts) {
    c.info = registry.get(c.name);
    if (!c.info) throw new Error(`the page has a chart "${c.name}" the library does not know`);
    if (c.info.time_axis) {
      c.cursor = document.createElement('div');
      c.cursor.className = 'cursor';
      c.canvas.parentElement.append(c.cursor);
    }
    if (c.info.readout) {
      c.box = Object.assign(document.createElement('div'), { className: 'readout', hidden: true });
      c.box.setAttribute('aria-live', 'polite');
      c.box.setAttribute('aria-atomic', 'true');
      c.canvas.parentElement.append(c.box);
      c.canvas.classList.add('readable');
      wireReadout(c);
    }
  }
}

async function main() {
  await init();
  explorer = new Explorer();
  setUpCharts();
  watchCharts();
  $('version').textContent = version();
  setControls({ ...BENCHMARK, ...paramsFromUrl() });
  wire();
  startBackground();
  sizeCanvases();
  // The quick solve, as for a slider step: where it leaves no certified answer the thorough
  // search runs in the worker (a page opened at a hard point, for example from a shared link,
  // would otherwise freeze for as long as that search takes).
  update();
}

main().catch((e) => {
  out.status.textContent = `failed to start: ${e.message || e}`;
  out.status.className = 'error';
});
