#!/usr/bin/env node
// End-to-end tests of the page in headless Chromium (playwright-core), on the repository's
// static server started in-process.
//
//   node tests/e2e/run.mjs [--update-screenshots] [--only NAME]
//
// Needs www/pkg and dist/ (bash scripts/wasm-env.sh build). Screenshots go to artifacts/ (gitignored);
// with --update-screenshots also to www/screenshots/ for the README. Exits non-zero on failure.
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { spawn } from 'node:child_process';
import { pathToFileURL } from 'node:url';
import { siteFiles } from '../../scripts/site.mjs';
import { startServer } from '../../scripts/serve.mjs';
import { startStaticHost } from './static-host.mjs';
import {
  ARTIFACTS, ROOT, SLIDERS, start, open, closePage, frames, sweepSettled, text, canvasImages, chartAccessibility, chartsDrawn, blankCanvas,
  drag, touchDrag, touchPath, type, check,
} from './lib.mjs';

const args = process.argv.slice(2);
const UPDATE = args.includes('--update-screenshots');
const ONLY = args.includes('--only') ? args[args.indexOf('--only') + 1] : null;
const SCREENSHOTS = path.join(ROOT, 'www/screenshots');

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

async function screenshot(page, name, { fullPage = true, element = null } = {}) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const file = path.join(ARTIFACTS, `${name}.png`);
  if (element) { // one element, scrolled into view and drawn
    await page.$eval(element, (el) => el.scrollIntoView({ block: 'center' }));
    await frames(page, 3);
    await chartsDrawn(page);
    await page.locator(element).screenshot({ path: file });
    if (UPDATE) {
      fs.mkdirSync(SCREENSHOTS, { recursive: true });
      fs.copyFileSync(file, path.join(SCREENSHOTS, `${name}.png`));
    }
    return;
  }
  // A full-page capture resizes the page, which clears the canvases and leaves the charts off
  // screen to be redrawn a moment later (index.js): make the whole page the viewport instead,
  // let every chart be drawn, capture, and restore.
  const viewport = page.viewportSize();
  if (fullPage) {
    const height = await page.evaluate(() => document.documentElement.scrollHeight);
    await page.setViewportSize({ width: viewport.width, height });
    await frames(page, 3);
  }
  await chartsDrawn(page);
  await page.screenshot({ path: file });
  if (fullPage) {
    await page.setViewportSize(viewport);
    await frames(page, 3);
    await chartsDrawn(page);
  }
  if (UPDATE) {
    fs.mkdirSync(SCREENSHOTS, { recursive: true });
    fs.copyFileSync(file, path.join(SCREENSHOTS, `${name}.png`));
  }
}

function noProblems(page) {
  check(page.problems.length === 0, `console/page errors:\n  ${page.problems.join('\n  ')}`);
}

async function benchmarkDefaults(page) {
  check((await text(page, '#status')) === 'ok', `#status is "${await text(page, '#status')}", not "ok"`);
  check((await text(page, '#tf')) === '5.2298', `#tf is ${await text(page, '#tf')}, expected 5.2298 (eq. (35))`);
  check((await text(page, '#region')) === 'I', `#region is ${await text(page, '#region')}, expected I`);
}

test('loads with the paper benchmark: t_f = 5.2298, region I, status ok', async (env) => {
  const page = await open(env);
  await benchmarkDefaults(page);
  await sweepSettled(page);
  const gs = await text(page, '#gs');
  check(gs.startsWith('G(s) = 0.6 - 2e^{-1.8164s}'), `G(s) is "${gs}"`);
  check((await text(page, '#cert-ok')) === 'yes', 'certificate: switching function not consistent');
  const blank = await blankCanvas(page);
  for (const [name, url] of Object.entries(await canvasImages(page))) {
    check(url.length > 5000 && url !== blank, `#plot-${name} looks empty`);
  }
  const v = await text(page, '#version');
  check(/\d+\.\d+\.\d+/.test(v), `version "${v}"`);
  await screenshot(page, 'defaults');
  noProblems(page);
  await closePage(page);
});

test('the development page is cross-origin isolated (microsecond timers) and loads its workers', async (env) => {
  // serve.mjs's ISOLATION headers: performance.now() resolves 5 us instead of 100 us there,
  // which the solve-time read-out and scripts/bench-browser.mjs rely on; the page loads only
  // its own files, so nothing is refused (the sweep runs in its worker, no console errors).
  const page = await open(env);
  check(await page.evaluate(() => self.crossOriginIsolated === true), 'the page is not cross-origin isolated');
  await sweepSettled(page);
  await benchmarkDefaults(page);
  noProblems(page);
  await closePage(page);
});

test('dragging each slider re-solves and redraws', async (env) => {
  const page = await open(env);
  await sweepSettled(page);
  const targets = { fc: 0.25, k: 1.8, d: 2.5 };
  for (const id of SLIDERS) {
    const tf = await text(page, '#tf');
    const before = await canvasImages(page);
    const value = await drag(page, id, targets[id]);
    check(Math.abs(value - targets[id]) < 0.1, `#${id} ended at ${value}, dragged to ${targets[id]}`);
    check((await text(page, '#status')) === 'ok', `after dragging #${id}: status ${await text(page, '#status')}`);
    check((await text(page, '#tf')) !== tf, `dragging #${id} left #tf at ${tf}`);
    await sweepSettled(page); // the robustness curves (and, for a new model, the sweep) follow
    const after = await canvasImages(page);
    for (const name of Object.keys(after)) {
      check(after[name] !== before[name], `dragging #${id} left #plot-${name} unchanged`);
    }
  }
  noProblems(page);
  await closePage(page);
});

test('an impossible input is reported at its control, plots marked stale, then recovers', async (env) => {
  const page = await open(env);
  await sweepSettled(page);
  for (const [id, bad, restore, shownAt] of [['fc', 1.2, 0.4, 'fc'], ['umax', 0.3, 1, 'fc'], ['k', -1, 1, 'k'],
    ['d', 0, 1, 'd'], ['m2', 0, 2, 'm2']]) {
    await type(page, id, bad);
    const status = await text(page, '#status');
    check(status !== 'ok', `${id} = ${bad} accepted`);
    const expected = { fc: 'friction', k: 'stiffness', d: 'displacement', m2: 'mass' }[shownAt];
    check(status.includes(expected), `${id} = ${bad}: status "${status}" does not name ${expected}`);
    const slot = await text(page, `#${shownAt}-error`);
    check(slot.includes(expected), `${id} = ${bad}: no message next to #${shownAt} ("${slot}")`);
    check(await page.evaluate(() => document.body.classList.contains('stale')), `${id} = ${bad}: plots not marked stale`);
    check((await text(page, '#tf')) === '5.2298', `${id} = ${bad}: the last good t_f is not kept`);
    await type(page, id, restore);
    await benchmarkDefaults(page);
    check(!(await page.evaluate(() => document.body.classList.contains('stale'))), `${id}: still stale after recovery`);
    check((await text(page, `#${shownAt}-error`)) === '', `${id}: error message left after recovery`);
  }
  await sweepSettled(page);
  noProblems(page);
  await closePage(page);
});

test('a huge number in the URL is reported in plain words at its control', async (env) => {
  const page = await open(env, 'index.html?k=1e308');
  const status = await text(page, '#status');
  const slot = await text(page, '#k-error');
  check(status.includes('1e308') && status.includes('stiffness'), `?k=1e308: status "${status}"`);
  check(slot.includes('1e308'), `?k=1e308: the stiffness control shows "${slot}"`);
  check(!/\d{10}/.test(status), `?k=1e308: a number written out in full: "${status}"`);
  for (const id of ['fc', 'd', 'm1', 'm2', 'umax']) {
    check((await text(page, `#${id}-error`)) === '', `?k=1e308: the error is also shown at #${id}`);
  }
  // A list element is marked at its own control: mass 2 (index 1 of masses).
  await type(page, 'm2', -1);
  check((await text(page, '#m2-error')).includes('mass 2'), `m2 = -1: #m2-error is "${await text(page, '#m2-error')}"`);
  check((await text(page, '#m1-error')) === '', 'm2 = -1: the error is also shown at #m1');
  await type(page, 'm2', 2);
  await type(page, 'k', 1);
  await benchmarkDefaults(page);
  noProblems(page);
  await closePage(page);
});

test('every chart has an accessible name and a summary with the current t_f', async (env) => {
  const page = await open(env);
  await sweepSettled(page);
  const checkCharts = async (when) => {
    const tf = await text(page, '#tf');
    const charts = await chartAccessibility(page);
    const headings = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll('canvas[data-chart]')]
      .map((c) => [c.dataset.chart, document.getElementById(c.getAttribute('aria-labelledby')).textContent.trim()])));
    const canvases = Object.keys(headings).length;
    check(canvases >= 7 && Object.keys(charts).length === canvases, `${when}: ${Object.keys(charts).length} of ${canvases} charts in the accessibility tree`);
    for (const [name, ax] of Object.entries(charts)) {
      check(ax.role === 'image' || ax.role === 'img', `${when}: #plot-${name} has role ${ax.role}`);
      check(ax.name.length > 0 && ax.name.startsWith(headings[name]), `${when}: #plot-${name} is named "${ax.name}", its heading is "${headings[name]}"`);
      check(ax.description.includes(`t_f = ${tf}`), `${when}: #plot-${name} description does not contain t_f = ${tf}: "${ax.description}"`);
    }
    return charts;
  };
  const before = await checkCharts('benchmark');
  check(before.input.description.includes('1.8164, 3.1498 and 4.4047'), `input summary: "${before.input.description}"`);
  check(/I to II at d = 3\.4/.test(before.sweep.description), `sweep summary: "${before.sweep.description}"`);
  await type(page, 'd', 2.5);
  await sweepSettled(page);
  check((await text(page, '#tf')) !== '5.2298', 'd = 2.5 did not re-solve');
  const after = await checkCharts('d = 2.5');
  check(after.states.description !== before.states.description, 'the summaries were not updated by the solve');
  noProblems(page);
  await closePage(page);
});

test('parameters round-trip through the URL', async (env) => {
  const page = await open(env);
  const values = { fc: 0.3, k: 1.5, d: 2.5, m2: 2.5, umax: 1.2 };
  for (const [id, v] of Object.entries(values)) await type(page, id, v);
  await page.waitForFunction(() => location.search.includes('U=1.2') && location.search.includes('d=2.5'));
  const url = page.url();
  const tf = await text(page, '#tf');
  check((await text(page, '#status')) === 'ok', `status ${await text(page, '#status')}`);
  noProblems(page);
  await closePage(page);

  const again = await open(env, url);
  for (const [id, v] of Object.entries(values)) {
    const shown = Number(await again.inputValue(`#${id}-num`));
    check(shown === v, `reloaded #${id}-num is ${shown}, expected ${v} (url ${url})`);
  }
  check((await text(again, '#tf')) === tf, `reloaded t_f ${await text(again, '#tf')} != ${tf}`);
  await again.click('#reset');
  await frames(again);
  await benchmarkDefaults(again);
  noProblems(again);
  await closePage(again);

  const bad = await open(env, 'index.html?fc=1.5&d=1');
  const status = await text(bad, '#status');
  check(status.includes('friction') && (await text(bad, '#fc-error')).includes('friction'), `a bad URL shows "${status}"`);
  await type(bad, 'fc', 0.4);
  await benchmarkDefaults(bad);
  await sweepSettled(bad);
  noProblems(bad);
  await closePage(bad);
});

test('static friction: the f_s slider changes t_f, the structure and the plots; kept >= f_c; URL round-trip', async (env) => {
  // Figure 10 with f_s = 1.5 f_c (tests/static_friction.rs): at d = 4.2 the benchmark is region
  // II with f_s = f_c, region III with f_s = 0.6 (the first stop sticks instead of reversing).
  const page = await open(env, 'index.html?d=4.2');
  await sweepSettled(page);
  check((await text(page, '#region')) === 'II' && Number(await page.inputValue('#fs-num')) === 0.4, 'd = 4.2 opens in region II with f_s = f_c');
  const tf = await text(page, '#tf');
  const before = await canvasImages(page);
  const value = await drag(page, 'fs', 0.6);
  check(Math.abs(value - 0.6) < 0.02, `#fs ended at ${value}`);
  await type(page, 'fs', 0.6);
  await sweepSettled(page);
  check((await text(page, '#status')) === 'ok', `status ${await text(page, '#status')}`);
  check((await text(page, '#region')) === 'III' && (await text(page, '#tf')) !== tf, `f_s = 0.6: region ${await text(page, '#region')}, t_f ${await text(page, '#tf')} (was ${tf})`);
  const after = await canvasImages(page);
  for (const name of ['input', 'switching', 'states', 'sweep', 'sensitivity']) {
    check(after[name] !== before[name], `f_s = 0.6 left #plot-${name} unchanged`);
  }
  await page.waitForFunction(() => location.search.includes('fs=0.6'));
  await screenshot(page, 'static-friction', { element: '#fig-sweep' }); // Figure 10 with f_s = 1.5 f_c
  const url = page.url();
  const held = await text(page, '#tf');
  // The slider cannot go below f_c; a typed value below it is named at its control.
  check(Number(await page.getAttribute('#fs', 'min')) >= 0.4, `#fs min is ${await page.getAttribute('#fs', 'min')}`);
  await type(page, 'fs', 0.3);
  check((await text(page, '#fs-error')).includes('sliding friction'), `f_s < f_c shows "${await text(page, '#fs-error')}"`);
  await type(page, 'fs', 0.6);
  // f_c passing f_s pushes f_s up with it.
  await type(page, 'fc', 0.7);
  check(Number(await page.inputValue('#fs-num')) === 0.7, `f_c = 0.7 left f_s at ${await page.inputValue('#fs-num')}`);
  noProblems(page);
  await closePage(page);

  const again = await open(env, url);
  check(Number(await again.inputValue('#fs-num')) === 0.6 && (await text(again, '#tf')) === held, `reloaded ${url}: f_s ${await again.inputValue('#fs-num')}, t_f ${await text(again, '#tf')} vs ${held}`);
  // A link without fs is the paper's model, f_s = f_c, and f_s follows f_c while equal.
  await closePage(again);
  const old = await open(env, 'index.html?fc=0.3&d=4.2');
  check(Number(await old.inputValue('#fs-num')) === 0.3, `an old link gives f_s = ${await old.inputValue('#fs-num')}`);
  await type(old, 'fc', 0.2);
  check(Number(await old.inputValue('#fs-num')) === 0.2, `f_s did not follow f_c: ${await old.inputValue('#fs-num')}`);
  noProblems(old);
  await closePage(old);
});

test('presets reproduce the paper situations; exports carry the solution', async (env) => {
  const page = await open(env);
  for (const [d, region] of [['3.6', 'II'], ['14', 'IV'], ['1', 'I']]) {
    await page.selectOption('#preset', d);
    await frames(page);
    check((await text(page, '#region')) === region, `preset d = ${d}: region ${await text(page, '#region')}, expected ${region}`);
    check(Number(await page.inputValue('#d-num')) === Number(d), `preset d = ${d} not shown in #d-num`);
  }
  const [json] = await Promise.all([page.waitForEvent('download'), page.click('#export-json')]);
  const doc = JSON.parse(fs.readFileSync(await json.path(), 'utf8'));
  check(Math.abs(doc.solution.final_time - 5.2298) < 1e-4, `exported final_time ${doc.solution.final_time}`);
  check(doc.parameters.friction === 0.4 && doc.transfer_function.startsWith('G(s)'), 'exported parameters / G(s)');
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-csv')]);
  const lines = fs.readFileSync(await csv.path(), 'utf8').trim().split('\n');
  check(lines[0].startsWith('t,u,u_net,switching_function,hamiltonian,x_1,x_2,v_1,v_2'), `CSV header "${lines[0]}"`);
  check(lines.length > 400 && lines.every((l) => l.split(',').length === 9), `CSV has ${lines.length} lines`);
  noProblems(page);
  await closePage(page);
});

test('chains: three masses from the controls and from a URL, dampers, the pushed mass; old links still work', async (env) => {
  // Reference t_f from the native CLI (the same library, compiled natively):
  // `frictopt solve --masses 1,1,1 --stiffness 1,1 --displacement 2` -> 7.531276;
  // `frictopt solve --damping 0.2 --displacement 2` -> 6.560675.
  const page = await open(env);
  await sweepSettled(page);
  const before = await canvasImages(page);
  await page.$eval('#more', (el) => { el.open = true; });
  await page.selectOption('#count', '3');
  await type(page, 'd', 2);
  await type(page, 'm2', 1);
  check((await text(page, '#status')) === 'ok', `three masses: status ${await text(page, '#status')}`);
  check((await text(page, '#tf')) === '7.5313', `three masses 1, 1, 1, d = 2: t_f ${await text(page, '#tf')}, native 7.531276`);
  check(await page.isVisible('#m3') && !(await page.isVisible('#m4')), 'mass rows shown do not follow the count');
  check(await page.isVisible('#k2-num') && !(await page.isVisible('#k3-num')), 'spring boxes shown do not follow the count');
  const after = await canvasImages(page);
  check(after.states !== before.states && after.input !== before.input, 'plots did not follow the chain');
  await page.waitForFunction(() => /m=1%2C1%2C1/.test(location.search));
  // the pushed mass and one spring of its own
  await page.selectOption('#pushed', '3');
  await frames(page);
  const pushedLabel = await text(page, '.mass-row[data-index="2"] .pushed-mark');
  check(pushedLabel.includes('pushed'), `mass 3 not labelled as pushed ("${pushedLabel}")`);
  check((await text(page, '#status')) === 'ok', `mass 3 pushed: status ${await text(page, '#status')}`);
  await type(page, 'k2', -1);
  const springError = await text(page, '#springs-error');
  check(springError.includes('stiffness 2'), `k_2 = -1: springs error "${springError}"`);
  check((await page.getAttribute('#k2-num', 'aria-invalid')) === 'true', 'k_2 = -1: its box is not marked');
  await type(page, 'k2', 2);
  check((await text(page, '#springs-error')) === '' && (await text(page, '#status')) === 'ok', 'k_2 error left after recovery');
  await page.waitForFunction(() => /[?&]k=1%2C2/.test(location.search) && /[?&]s=3/.test(location.search));
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-csv')]);
  const header = fs.readFileSync(await csv.path(), 'utf8').split('\n')[0];
  check(header.includes('x_3') && header.includes('v_3'), `CSV header "${header}" has no third mass`);
  // the stiffness slider sets every spring
  await drag(page, 'k', 1.5, { steps: 3 });
  const springs = await page.$$eval('#springs input', (els) => els.filter((e) => !e.closest('[hidden]')).map((e) => Number(e.value)));
  check(springs.length === 2 && springs.every((v) => v === springs[0] && Math.abs(v - 1.5) < 0.05), `springs after the slider: ${springs}`);
  noProblems(page);
  await closePage(page);

  const linked = await open(env, 'index.html?m=1,1,1&k=1&d=2');
  check((await linked.inputValue('#count')) === '3', 'a URL with three masses does not set the count');
  check((await text(linked, '#tf')) === '7.5313', `URL m=1,1,1: t_f ${await text(linked, '#tf')}`);
  noProblems(linked);
  await closePage(linked);

  // A damper whose optimum has five switches (tests/solver.rs, reference
  // scripts/damped_min_time_reference.py: t_f = 15.267160); this link opened a page with no
  // answer before the support-function optimum (src/reachable.rs).
  const damped = await open(env, 'index.html?m=0.720218414904853,1.5391316836269335&k=2.4185831969151836&c=0.3465301517298062&s=2&fc=0.2298631475359733&U=0.47471138780681654&d=8.796777392188359');
  check((await text(damped, '#tf')) === '15.2672', `damped five-switch link: t_f ${await text(damped, '#tf')}, native 15.267160`);
  check((await text(damped, '#cert-ok')).startsWith('yes'), `damped five-switch link: certified "${await text(damped, '#cert-ok')}"`);
  noProblems(damped);
  await closePage(damped);

  const old = await open(env, 'index.html?m1=1&m2=2&k=1&fc=0.4&d=1&U=1');
  await benchmarkDefaults(old);
  await old.selectOption('#preset', 'damped');
  await frames(old);
  check(Number(await old.inputValue('#c1-num')) === 0.2, 'the damped preset does not show c_1 = 0.2');
  check((await text(old, '#tf')) === '6.5607', `damped preset: t_f ${await text(old, '#tf')}, native 6.560675`);
  await old.selectOption('#preset', 'chain3');
  await frames(old);
  check((await text(old, '#tf')) === '7.5313' && (await old.inputValue('#count')) === '3', 'the three-mass preset');
  await sweepSettled(old);
  await screenshot(old, 'chain');
  noProblems(old);
  await closePage(old);
});

test('the robustness chart follows the stiffness; its curves are exported as CSV and in the JSON', async (env) => {
  // Native reference at the benchmark, d = 1 (`frictopt sensitivity --points 41 --csv`): the
  // input leaves nothing at ratio 1 and a vibration of 0.7053 when the real springs are half as stiff.
  const page = await open(env);
  await sweepSettled(page);
  const image = () => page.$eval('#plot-sensitivity', (c) => c.toDataURL());
  const blank = await blankCanvas(page);
  const before = await image();
  check(before !== blank && before.length > 5000, '#plot-sensitivity looks empty');
  const summary = await text(page, '#plot-sensitivity-summary');
  check(summary.includes('t_f = 5.2298') && summary.includes('0.5 to 1.5 times'), `summary "${summary}"`);
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-robustness')]);
  const rows = fs.readFileSync(await csv.path(), 'utf8').trim().split('\n');
  check(rows[0] === 'ratio,stiffness_residual_vibration,stiffness_position_error,friction_residual_vibration,friction_position_error', `CSV header "${rows[0]}"`);
  check(rows.length === 42, `CSV has ${rows.length} lines, expected 41 ratios + header`);
  const at = (r) => rows.slice(1).map((l) => l.split(',').map(Number)).find((v) => Math.abs(v[0] - r) < 1e-12);
  check(at(1).slice(1).every((v) => v < 1e-9), `at ratio 1: ${at(1)}`);
  check(Math.abs(at(0.5)[1] - 0.7052756520459307) < 1e-9, `stiffness vibration at 0.5: ${at(0.5)[1]}, native 0.7052756520459307`);
  const [json] = await Promise.all([page.waitForEvent('download'), page.click('#export-json')]);
  const doc = JSON.parse(fs.readFileSync(await json.path(), 'utf8'));
  check(doc.robustness && doc.robustness.stiffness.points.length === 41 && doc.robustness.final_time === doc.solution.final_time,
    'the JSON export does not carry the robustness curves of its solution');
  await type(page, 'k', 2);
  await sweepSettled(page);
  const after = await image();
  check(after !== before, 'the robustness chart did not change with the stiffness');
  const summary2 = await text(page, '#plot-sensitivity-summary');
  check(summary2 !== summary && summary2.includes(`t_f = ${await text(page, '#tf')}`), `summary after k = 2: "${summary2}"`);
  noProblems(page);
  await closePage(page);
});

test('in the stick-slip corner the page at rest gives the thorough answer: a faster certified profile than the quick one', async (env) => {
  // Native reference (tests/solver.rs, where_a_slower_extremal_fails_its_certificate_...):
  // the cold solve gives the certified five-switch t_f = 8.7166102898; the quick solve,
  // without the descents, answers the certified three-switch extremal 8.8180, no optimum.
  const q = 'm1=0.448755028947719&m2=2.927961045161198&k=4.694370168995773&U=2.375103905312941&fc=0.6676802861743899&d=12.144830895603844';
  const page = await open(env, `index.html?${q}`);
  await page.waitForFunction(() => document.getElementById('tf').textContent === '8.7166', null, { timeout: 30000 });
  check((await text(page, '#status')) === 'ok', `status ${await text(page, '#status')}`);
  check((await text(page, '#cert-ok')).startsWith('yes'), `certified: ${await text(page, '#cert-ok')}`);
  noProblems(page);
  await closePage(page);
});

test('a phone shows a long URL value rounded, in its box; the page solves the exact value; an edited box reads what it shows', async (env) => {
  // The stick-slip corner URL of the test above: 16-17 significant digits per value, cut at
  // the edge of a 390 px phone's number box before the boxes showed 6 (www/numbox.js).
  const exact = { m1: 0.448755028947719, m2: 2.927961045161198, k: 4.694370168995773, umax: 2.375103905312941, fc: 0.6676802861743899, fs: 0.6676802861743899, d: 12.144830895603844 };
  const q = 'm1=0.448755028947719&m2=2.927961045161198&k=4.694370168995773&U=2.375103905312941&fc=0.6676802861743899&d=12.144830895603844';
  const phone = await open(env, `index.html?${q}`, { width: 390, height: 844, deviceScaleFactor: 3, touch: true });
  await phone.waitForFunction(() => document.getElementById('tf').textContent === '8.7166', null, { timeout: 30000 });
  await phone.$eval('#more', (d) => { d.open = true; });
  await frames(phone);
  for (const [id, v] of Object.entries(exact)) {
    const shown = await phone.inputValue(`#${id}-num`);
    check(shown === String(Number(v.toPrecision(6))), `#${id}-num shows "${shown}" for ${v}`);
    const [scroll, client] = await phone.$eval(`#${id}-num`, (el) => [el.scrollWidth, el.clientWidth]);
    check(client > 0 && scroll <= client, `#${id}-num: "${shown}" is ${scroll} px wide in a ${client} px box`);
  }
  const exported = async () => {
    const [json] = await Promise.all([phone.waitForEvent('download'), phone.click('#export-json')]);
    return JSON.parse(fs.readFileSync(await json.path(), 'utf8')).parameters;
  };
  const p = await exported();
  const solved = { m1: p.masses[0], m2: p.masses[1], k: p.stiffness[0], umax: p.u_max, fc: p.friction, fs: p.static_friction, d: p.displacement };
  for (const [id, v] of Object.entries(exact)) check(solved[id] === v, `solved with ${id} = ${solved[id]}, the URL says ${v}`);
  await type(phone, 'd', 12.5);
  await phone.waitForFunction(() => document.getElementById('tf').textContent !== '8.7166', null, { timeout: 30000 });
  const edited = await exported();
  check(edited.displacement === 12.5 && edited.friction === exact.fc, `after typing d = 12.5: solved d = ${edited.displacement}, f_c = ${edited.friction}`);
  noProblems(phone);
  await closePage(phone);
});

test('the robust checkbox: more switches, a longer t_f with its price, both profiles on the robustness chart; URL round-trip', async (env) => {
  // Native reference (`frictopt solve --robust stiffness`, benchmark d = 1): t_f = 7.1002
  // against 5.2298 for the plain optimum (+35.8%), five switches.
  const page = await open(env);
  await sweepSettled(page);
  await benchmarkDefaults(page);
  const images = async () => Object.fromEntries(await Promise.all(['plot-input', 'plot-states', 'plot-sensitivity'].map(async (id) => [id, await page.$eval(`#${id}`, (c) => c.toDataURL())])));
  const before = await images();
  check((await text(page, '#robust-price')) === 'off', `price before: ${await text(page, '#robust-price')}`);
  await page.check('#robust');
  await page.waitForFunction(() => document.getElementById('tf').textContent === '7.1002', null, { timeout: 20000 });
  await sweepSettled(page);
  await page.waitForFunction(() => document.getElementById('plot-sensitivity-summary').textContent.includes('robust: t_f = 7.1'), null, { timeout: 20000 });
  await chartsDrawn(page);
  const price = await text(page, '#robust-price');
  check(price === 'robust: t_f = 7.1002, plain 5.2298 (+35.8%)', `price "${price}"`);
  // Certified with friction by needle variations (`frictopt solve --robust stiffness`:
  // "Pontryagin's sign condition of the robust problem holds by needle variations").
  const status = await text(page, '#status');
  check(status.startsWith('robust profile') && status.includes('certified: Pontryagin') && status.includes('needle'), `status "${status}"`);
  const after = await images();
  for (const id of Object.keys(before)) check(after[id] !== before[id], `#${id} did not change with the robust checkbox`);
  const summary = await text(page, '#plot-sensitivity-summary');
  check(summary.includes('The plain time-optimal input leaves'), `sensitivity summary "${summary}"`);
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-robustness')]);
  const rows = fs.readFileSync(await csv.path(), 'utf8').trim().split('\n');
  check(rows[0].endsWith(',plain_friction_position_error'), `robust CSV header "${rows[0]}"`);
  const at = (r) => rows.slice(1).map((l) => l.split(',').map(Number)).find((v) => Math.abs(v[0] - r) < 1e-12);
  // At 10% stiffness error the robust input leaves far less vibration than the plain one.
  check(at(1.1)[1] < 0.1 * at(1.1)[5], `ratio 1.1: robust ${at(1.1)[1]}, plain ${at(1.1)[5]}`);
  await page.waitForFunction(() => location.search.includes('robust=stiffness'));
  const url = page.url();
  await page.$eval('#fig-sensitivity', (e) => e.scrollIntoView({ block: 'center' }));
  await frames(page, 3);
  await screenshot(page, 'robust', { fullPage: false });
  noProblems(page);
  await closePage(page);

  const again = await open(env, url);
  check(await again.isChecked('#robust'), `reloaded ${url}: the checkbox is not ticked`);
  check((await text(again, '#tf')) === '7.1002', `reloaded t_f ${await text(again, '#tf')}`);
  await again.uncheck('#robust');
  await again.waitForFunction(() => document.getElementById('tf').textContent === '5.2298', null, { timeout: 20000 });
  await again.waitForFunction(() => !location.search.includes('robust'));
  await benchmarkDefaults(again);
  check((await text(again, '#robust-price')) === 'off', 'price after unticking');
  await sweepSettled(again);
  noProblems(again);
  await closePage(again);

  // A point where the quick solve finds no robust profile (the one point of the 200-point
  // robust coverage sample where every structured start fails, a light pushed mass on a stiff
  // spring; since session 25 the thorough solve, in the worker, reaches one from seeded random
  // starts after 15 s natively: `frictopt solve --robust stiffness --masses 0.1243,3.3559
  // --stiffness 4.188 --u-max 2.9011 --friction 0.5304 --displacement 8.2183`): named at the
  // checkbox by the page's quick solve while the thorough one searches in the background. The page is not left empty: it
  // draws the plain time-optimal profile and says so, and unticking the checkbox gives that
  // same answer, now as the one asked for.
  const failing = await open(env, 'index.html?fc=0.5304&k=4.188&d=8.2183&U=2.9011&m=0.1243,3.3559&robust=stiffness');
  await failing.waitForFunction(() => document.getElementById('robust-error').textContent !== '', null, { timeout: 30000 });
  const why = await text(failing, '#robust-error');
  check(why.includes('no profile robust to the stiffness was found here'), `robust error "${why}"`);
  check(why.includes('the plots show the plain time-optimal profile instead'), `robust error "${why}" does not say what is drawn`);
  const fallbackTf = await text(failing, '#tf');
  check(/^\d+\.\d{4}$/.test(fallbackTf), `no t_f drawn where no robust profile is found: "${fallbackTf}"`);
  check((await text(failing, '#robust-price')).startsWith('none found'), `robust price "${await text(failing, '#robust-price')}"`);
  await failing.uncheck('#robust');
  await failing.waitForFunction(() => document.getElementById('robust-error').textContent === '' && document.getElementById('status').textContent === 'ok', null, { timeout: 20000 });
  check((await text(failing, '#tf')) === fallbackTf, `unticked t_f ${await text(failing, '#tf')} is not the plain profile drawn before, ${fallbackTf}`);
  // (the Figure 10 sweep of this stick-slip corner runs the cold starts at many of its points:
  // 7-11 s natively on the 2-core machine, longer in wasm, so more than the usual 20 s)
  await sweepSettled(failing, 60000);
  noProblems(failing);
  await closePage(failing);
});

test('high-DPI canvases are drawn at device resolution', async (env) => {
  const page = await open(env, 'index.html', { deviceScaleFactor: 2 });
  await benchmarkDefaults(page);
  const sizes = await page.evaluate(() => [...document.querySelectorAll('canvas')].map((c) => [c.id, c.width, c.clientWidth]));
  for (const [id, w, css] of sizes) check(w === Math.round(css * 2), `#${id}: ${w} px for ${css} CSS px at ratio 2`);
  noProblems(page);
  await closePage(page);
});

test('animation plays and the time cursor moves', async (env) => {
  const page = await open(env);
  await page.click('#play');
  await page.waitForTimeout(600);
  const t = Number(await page.inputValue('#time'));
  check(t > 0, `time did not advance (t = ${t})`);
  const cursor = await page.$eval('#fig-input .cursor', (el) => [el.style.display, parseFloat(el.style.left)]);
  check(cursor[0] === 'block' && cursor[1] > 0, `cursor not shown: ${cursor}`);
  await page.click('#play');
  noProblems(page);
  await closePage(page);
});

// ---- hover read-outs ----------------------------------------------------------------------------

/** The exported CSV (`#export-csv`) as `{header, rows}`, rows of numbers. */
async function exportedCsv(page) {
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-csv')]);
  const [head, ...lines] = fs.readFileSync(await csv.path(), 'utf8').trim().split('\n');
  return { header: head.split(','), rows: lines.map((l) => l.split(',').map(Number)) };
}

/** The CSV column a read-out label of the main-series charts is exported as. */
const CSV_COLUMN = { 'B^T λ': 'switching_function', H: 'hamiltonian' };

/** Half a unit of the last printed digit of `text` (`0` is exact). */
function halfUlp(text) {
  if (text === '0') return 0;
  const [mantissa, exp] = text.split('e');
  return 0.5 * 10 ** -((mantissa.split('.')[1] || '').length) * 10 ** Number(exp || 0);
}

/** Whether `value` prints as `text`, to the precision `text` is printed with. */
const agrees = (text, value) => Math.abs(Number(text) - value) <= halfUlp(text) * (1 + 1e-9);

/** The rows of chart `chart`'s value box, parsed: `{t, values: [[label, text]]}`, or null when hidden. */
async function valueBox(page, chart) {
  const rows = await page.$eval(`#fig-${chart} .readout`, (el) => (el.hidden ? null : [...el.children].map((d) => d.textContent)));
  if (!rows) return null;
  const pairs = rows.map((r) => r.split(' = '));
  check(pairs[0][0] === 't', `#fig-${chart}: the read-out starts with "${rows[0]}", not the time`);
  return { t: pairs[0][1], values: pairs.slice(1), text: rows.join('; ') };
}

/** Checks read-out `box` against the CSV: some row at its t has every value as printed. */
function matchesCsv(box, csv, where) {
  const col = (label) => {
    const j = csv.header.indexOf(CSV_COLUMN[label] || label);
    check(j >= 0, `${where}: the read-out label "${label}" is no CSV column (${csv.header})`);
    return j;
  };
  const at = csv.rows.filter((row) => agrees(box.t, row[0]));
  check(at.length > 0, `${where}: no CSV row at t = ${box.t}`);
  const same = at.filter((row) => box.values.every(([label, text]) => agrees(text, row[col(label)])));
  check(same.length > 0, `${where}: "${box.text}" matches no CSV row at t = ${box.t}: ${at.map((r) => r.join(',')).join(' | ')}`);
  return Number(box.t);
}

/** The animation canvas as a data URL. */
const animImage = (page) => page.$eval('#anim', (c) => c.toDataURL());

/** Moves the time slider to `t` as a user would (an `input` event). */
async function setSlider(page, t) {
  await page.$eval('#time', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input')); }, t);
  await frames(page);
}

test('hover read-outs equal the exported CSV at that instant; the cursor and the animation follow; touch at 390 x 844', async (env) => {
  // Region II (Figures 8, 9): reversal and a stuck interval, so every series moves.
  const page = await open(env, 'index.html?d=3.6');
  await sweepSettled(page);
  const csv = await exportedCsv(page);
  const tf = Number(await text(page, '#tf'));
  await page.click('#play'); // hovering pauses playback
  for (const chart of ['input', 'states', 'switching']) {
    await page.locator(`#plot-${chart}`).scrollIntoViewIfNeeded();
    const box = await page.locator(`#plot-${chart}`).boundingBox();
    let last = -Infinity;
    for (const frac of [0.2, 0.4, 0.6, 0.8]) {
      await page.mouse.move(box.x + frac * box.width, box.y + box.height / 2);
      await frames(page);
      const where = `#plot-${chart} at ${frac} of its width`;
      const read = await valueBox(page, chart);
      check(read, `${where}: no read-out shown`);
      const t = matchesCsv(read, csv, where);
      check(t > last && t >= 0 && t <= tf, `${where}: t = ${t} after ${last} (t_f = ${tf}): does not follow the pointer`);
      last = t;
      // The shared time cursor: the slider, every time chart's cursor, the animation.
      const slider = Number(await page.inputValue('#time'));
      check(agrees(read.t, slider), `${where}: the time slider is at ${slider}, the read-out at t = ${read.t}`);
      check((await text(page, '#play')) === 'Play', `${where}: playback goes on while the pointer reads out`);
      const cursors = await page.$$eval('.plot-wrap .cursor', (els) => els.map((e) => e.style.display));
      check(cursors.length === 5 && cursors.every((d) => d === 'block'), `${where}: time cursors ${cursors}`);
    }
    check(last > 0.5 * tf, `#plot-${chart}: the read-outs stop at t = ${last}`);
  }
  // The animation shows the instant read: the same picture as the time slider at that t.
  const shown = await animImage(page);
  const t = Number(await page.inputValue('#time'));
  await page.mouse.move(5, 5); // leaving the plot hides the box
  await frames(page);
  check((await valueBox(page, 'switching')) === null, 'the read-out stays after the pointer left the plot');
  await setSlider(page, 0);
  check((await animImage(page)) !== shown, 'the animation does not change with the time');
  await setSlider(page, t);
  check((await animImage(page)) === shown, `the animation after the read-out is not the one at t = ${t}`);
  noProblems(page);
  await closePage(page);

  // A phone: a sideways finger drag on a plot reads out and does not scroll the page sideways.
  const phone = await open(env, 'index.html?d=3.6', { width: 390, height: 844, deviceScaleFactor: 3, touch: true });
  await sweepSettled(phone);
  const pcsv = await exportedCsv(phone);
  for (const chart of ['states', 'input']) {
    await phone.locator(`#plot-${chart}`).evaluate((el) => el.scrollIntoView({ block: 'center' }));
    await frames(phone);
    const before = await phone.evaluate(() => [scrollX, scrollY]);
    const b = await phone.locator(`#plot-${chart}`).boundingBox();
    const y = b.y + b.height / 2;
    const path = [0.15, 0.3, 0.45, 0.6, 0.7].map((f) => [b.x + f * b.width, y]);
    await touchPath(phone, path);
    const where = `touch on #plot-${chart} at 390 px`;
    const read = await valueBox(phone, chart);
    check(read, `${where}: no read-out after the finger lifted`);
    const tRead = matchesCsv(read, pcsv, where);
    check(agrees(read.t, Number(await phone.inputValue('#time'))), `${where}: the time slider did not follow (t = ${read.t})`);
    check(tRead > 0.4 * Number(await text(phone, '#tf')), `${where}: t = ${tRead} is not where the finger ended`);
    const after = await phone.evaluate(() => [scrollX, scrollY, document.documentElement.scrollWidth]);
    check(after[0] === 0 && after[2] === 390, `${where}: scrolled sideways (scrollX ${after[0]}, width ${after[2]})`);
    check(after[1] === before[1], `${where}: the page scrolled from ${before[1]} to ${after[1]} during a sideways drag`);
    // The box stays inside the plot on a narrow screen.
    const boxRect = await phone.locator(`#fig-${chart} .readout`).boundingBox();
    check(boxRect.x >= b.x && boxRect.x + boxRect.width <= b.x + b.width + 0.5 && boxRect.y >= b.y
      && boxRect.y + boxRect.height <= b.y + b.height + 0.5, `${where}: the value box ${JSON.stringify(boxRect)} leaves the plot ${JSON.stringify(b)}`);
  }
  // Touching elsewhere hides it.
  await phone.locator('#tf').tap();
  await frames(phone);
  check((await valueBox(phone, 'input')) === null, 'the touch read-out stays after touching elsewhere');
  noProblems(phone);
  await closePage(phone);
});

// A point of the slider box where the fastest candidate fails Pontryagin's conditions (one of
// the three of the long coverage run, tests/coverage.rs; natively the quick solve and the
// thorough one, 0.5 s, both give 11.0218, not certified: its switching function has the wrong
// sign at t = 9.5330). (Session 20's point, m = 0.232, 4.084, is certified since session 21,
// and session 28's, m = 0.110, 1.655, since session 29, whose descent reaches a certified
// 5.6798 there.)
const UNCERTIFIED = 'm1=0.9505309885550819&m2=4.3818075935328205&k=2.1321760567588495&U=2.9547786675058796&fc=0.21023318722449597&d=15.752909947268206';
// A displacement beside it where the quick solve is not certified either and the thorough
// one, natively 0.36 s, finds nothing certified either (11.0208).
const UNCERTIFIED_NEXT_D = '15.75';

// A point of the stick-slip corner whose fastest manoeuvre is certified at a grazing stop
// (tests/solver.rs, rounded as a shared link rounds it; 11.3071 natively).
const GRAZING = 'm1=0.5554&m2=2.5761&k=2.9278&U=1.2853&fc=0.7454&d=8.6483';

test('a point certified at a grazing stop says so, after the further search', async (env) => {
  const page = await open(env, `index.html?${GRAZING}`);
  await page.waitForFunction(() => document.getElementById('cert-ok').textContent.startsWith('yes'), null, { timeout: 30000 })
    .catch(async () => check(false, `#cert-ok is "${await text(page, '#cert-ok')}", status "${await text(page, '#status')}"`));
  const cert = await text(page, '#cert-ok');
  check(/grazing stop.*near t = 9\.5/.test(cert), `#cert-ok "${cert}" does not name the grazing stop near t = 9.5`);
  check(await text(page, '#tf') === '11.3071', `t_f ${await text(page, '#tf')}, expected 11.3071`);
  check(!(await page.evaluate(() => document.body.classList.contains('uncertified'))), 'plots marked "not certified"');
  noProblems(page);
  await closePage(page);
});

// The same point with static friction 0.8636 (1.1585 f_c): the fastest manoeuvre stops the
// pushed mass with no deceleration near t = 9.54 and it sticks there until the spring pulls
// it free (a tangential stop, crate::graze; 11.3151 natively, `frictopt solve`).
test('a point certified at a tangential stop with static friction says so', async (env) => {
  const page = await open(env, `index.html?${GRAZING}&fs=0.8636`);
  await page.waitForFunction(() => document.getElementById('cert-ok').textContent.startsWith('yes'), null, { timeout: 30000 })
    .catch(async () => check(false, `#cert-ok is "${await text(page, '#cert-ok')}", status "${await text(page, '#status')}"`));
  const cert = await text(page, '#cert-ok');
  check(/grazing stop.*near t = 9\.54 and it sticks there/.test(cert), `#cert-ok "${cert}" does not name the tangential stop near t = 9.54`);
  check(await text(page, '#tf') === '11.3151', `t_f ${await text(page, '#tf')}, expected 11.3151`);
  noProblems(page);
  await closePage(page);
});

test('playback speed 0.1x to 2x; events stepped with the buttons and the arrow keys', async (env) => {
  const page = await open(env);
  // model time per wall-clock second while playing at `speed`
  const rate = async (speed) => {
    await page.selectOption('#speed', speed);
    await page.evaluate(() => { document.getElementById('time').value = '0'; document.getElementById('time').dispatchEvent(new Event('input')); });
    const w0 = await page.evaluate(() => performance.now());
    await page.click('#play');
    await page.waitForTimeout(700);
    await page.click('#play');
    const w1 = await page.evaluate(() => performance.now());
    return Number(await page.inputValue('#time')) / ((w1 - w0) / 1000);
  };
  const slow = await rate('0.1');
  const fast = await rate('2');
  check(slow > 0 && fast / slow > 8, `0.1x plays at ${slow.toFixed(3)}/s, 2x at ${fast.toFixed(3)}/s: not about 20 times faster`);
  // Events of the benchmark, eq. (35): switches at 1.8164, 3.1498, 4.4047; v_1 = 0 at 2.1177, 3.5918.
  await page.evaluate(() => { document.getElementById('time').value = '0'; document.getElementById('time').dispatchEvent(new Event('input')); });
  await page.focus('#play');
  await page.keyboard.press('ArrowRight');
  const expected = [[1.8164, 'control switch 1'], [2.1177, 'v_1 = 0: the pushed mass reverses'], [3.1498, 'control switch 2']];
  const at = async () => [Number(await page.inputValue('#time')), await text(page, '#event-name')];
  let [t, name] = await at();
  check(Math.abs(t - expected[0][0]) < 5e-5 && name.includes(expected[0][1]), `ArrowRight from 0: t = ${t} "${name}"`);
  await page.keyboard.press('ArrowRight');
  [t, name] = await at();
  check(Math.abs(t - expected[1][0]) < 5e-5 && name.includes(expected[1][1]), `second ArrowRight: t = ${t} "${name}"`);
  await page.click('#next-event');
  [t, name] = await at();
  check(Math.abs(t - expected[2][0]) < 5e-5 && name.includes(expected[2][1]), `next-event button: t = ${t} "${name}"`);
  const cursor = await page.$eval('#fig-input .cursor', (el) => parseFloat(el.style.left));
  await page.click('#prev-event');
  [t] = await at();
  check(Math.abs(t - expected[1][0]) < 5e-5, `prev-event button: t = ${t}`);
  check((await page.$eval('#fig-input .cursor', (el) => parseFloat(el.style.left))) < cursor, 'the plot cursor did not follow the event step');
  // region II (Figures 8, 9): the stick and the breakaway are events too
  await type(page, 'd', 3.6);
  await page.focus('#play');
  const names = [];
  for (let i = 0; i < 8; i += 1) {
    await page.keyboard.press('ArrowRight');
    names.push(await text(page, '#event-name'));
  }
  check(names.some((n) => n.includes('sticks')) && names.some((n) => n.includes('breaks away')) && names.some((n) => n.includes('final time')),
    `region II events: ${names.join(' | ')}`);
  noProblems(page);
  await closePage(page);
});

test('an uncertified robust answer names the kink its descent stopped at and is marked as a candidate', async (env) => {
  // The point of `robust::tests::an_uncertified_robust_answer_names_the_kink_its_descent_stopped_at`
  // (native, cold: t_f = 8.8544 from the nearby-displacement resort, whose nine-switch descent
  // stops where two velocity reversals of the pushed mass meet and vanish; the page's quick
  // solve warm-started from the worker's answer descends a little further, to 8.8521, and
  // stops where a dip of the pushed mass's velocity reaches zero. Before session 23 both
  // were 8.8638. Since session 26's longer event steps the page reaches the native answer
  // of session 25, 8.8527, which stops where two switches meet: a pulse shrinks to nothing.)
  const q = 'm=4.3695256233960444,4.333637545238634&k=2.7866083413398046&U=4.598295967216049&fc=0.8708175606515389&d=5.289144694704509&robust=stiffness';
  const page = await open(env, `index.html?${q}`);
  await page.waitForFunction(() => document.getElementById('status').textContent.includes('kink of the robust conditions'), null, { timeout: 120000 });
  const status = await text(page, '#status');
  check(status.includes('not certified') && /the descent on t_f stopped where (two velocity reversals|a dip of the pushed mass's velocity|two switches meet)/.test(status), `status "${status}"`);
  check(await page.evaluate(() => document.body.classList.contains('uncertified') && document.getElementById('status').className === 'warning'), 'the robust candidate is not marked "not certified"');
  const tf = Number(await text(page, '#tf'));
  check(tf > 8.8 && tf < 8.8638, `t_f ${tf}`);
  noProblems(page);
  await closePage(page);
});

test('a point without a certified answer draws its best candidate, marked, and says what to do', async (env) => {
  const page = await open(env, `index.html?${UNCERTIFIED}`);
  // 300 ms after the quick answer the page starts the further search and says so; it finds
  // nothing certified either here. Read the verdict once that search has ended (the status
  // recorded from the first look, which on a loaded machine can come after the search began),
  // so that the worker is idle when d is typed below.
  await page.evaluate(() => {
    const el = document.getElementById('status');
    window.firstSearch = [el.textContent];
    new MutationObserver(() => window.firstSearch.push(el.textContent)).observe(el, { childList: true, characterData: true, subtree: true });
  });
  const ended = () => {
    const log = window.firstSearch;
    const began = log.findIndex((t) => t.includes('searching further'));
    return began >= 0 && log.length > began + 1 && !log[log.length - 1].includes('searching further') && log[log.length - 1];
  };
  const status = await (await page.waitForFunction(ended, null, { timeout: 30000 })).jsonValue();
  check(/not certified|no manoeuvre/.test(status), `status "${status}" does not say the answer is not certified`);
  check(status.includes('slider'), `status "${status}" does not say which slider to move`);
  check(await page.evaluate(() => document.body.classList.contains('uncertified')), 'plots not marked "not certified"');
  check((await text(page, '#cert-ok')).startsWith('no'), `#cert-ok is ${await text(page, '#cert-ok')}`);
  check(Number(await text(page, '#tf')) > 0, `no final time shown: ${await text(page, '#tf')}`);
  const blank = await blankCanvas(page);
  for (const [name, url] of Object.entries(await canvasImages(page))) {
    if (name !== 'sweep') check(url.length > 5000 && url !== blank, `#plot-${name} is empty`);
  }
  // A control being moved asks for a quick ("interactive") solve; once the controls rest and
  // the answer is still not certified, the page says so and searches further.
  await page.evaluate(() => {
    window.statusLog = [];
    window.ticks = [];
    setInterval(() => window.ticks.push(performance.now()), 20);
    new MutationObserver(() => {
      const t = document.getElementById('status').textContent;
      window.statusLog.push(t);
      if (t.includes('searching further')) window.searchStarted = performance.now();
      else if (window.searchStarted && !window.searchEnded) window.searchEnded = performance.now();
    }).observe(document.getElementById('status'), { childList: true, characterData: true, subtree: true });
  });
  await type(page, 'd', UNCERTIFIED_NEXT_D);
  await page.waitForFunction(() => window.searchEnded, null, { timeout: 30000 });
  // The further search (a few tenths of a second here) runs in a worker: the page's own timer kept
  // ticking every 20 ms meanwhile (a search on the main thread would leave a gap as long as
  // it; what remains is the page's own solve warm-started from the worker's answer).
  const { gap, searched } = await page.evaluate(() => {
    const [from, to] = [window.searchStarted, window.searchEnded];
    const ticks = window.ticks.filter((t) => t >= from && t <= to);
    const gaps = ticks.slice(1).map((t, i) => t - ticks[i]);
    const edges = ticks.length ? [ticks[0] - from, to - ticks[ticks.length - 1]] : [to - from];
    return { gap: Math.max(...gaps, ...edges), searched: to - from };
  });
  check(searched > 200, `the further search took only ${searched} ms: too short to tell whether it blocks the page`);
  check(gap < 0.5 * searched, `the page stopped for ${gap} ms while searching further (${searched} ms)`);
  const log = await page.evaluate(() => window.statusLog);
  const quick = log.findIndex((t) => /not certified/.test(t)); // the quick answer (it tracks the extremals it knew)
  const further = log.findIndex((t) => t.includes('searching further'));
  check(quick >= 0 && further > quick, `status sequence after typing d: ${JSON.stringify(log)}`);
  // The further search found nothing certified either: the page keeps the best candidate,
  // marked, and says why (the certificate's reason) and what to try.
  const after = await text(page, '#status');
  check(after.includes('not certified optimal') && after.includes('a faster manoeuvre exists') && after.includes('slider'), `status after the further search "${after}"`);
  check(await page.evaluate(() => document.body.classList.contains('uncertified')), 'plots not marked "not certified" after the further search');
  await screenshot(page, 'uncertified');
  await page.click('#reset');
  await frames(page);
  await benchmarkDefaults(page);
  check(!(await page.evaluate(() => document.body.classList.contains('uncertified'))), 'still marked after reset');
  noProblems(page);
  await closePage(page);
});

/** Page width, the widest element, and every plot canvas's CSS width and backing-store size. */
async function layout(page) {
  return page.evaluate(() => {
    const vw = document.documentElement.clientWidth;
    const over = [...document.querySelectorAll('body *')].filter((el) => el.getBoundingClientRect().right > vw + 0.5)
      .map((el) => `${el.tagName.toLowerCase()}${el.id ? `#${el.id}` : ''}`);
    const canvases = [...document.querySelectorAll('#plots canvas')].map((c) => ({
      id: c.id, css: c.getBoundingClientRect().width, width: c.width,
    }));
    const slider = document.getElementById('d').getBoundingClientRect();
    return { vw, scrollWidth: document.documentElement.scrollWidth, over, canvases, dpr: devicePixelRatio, sliderHeight: slider.height };
  });
}

for (const [device, width, height, dpr] of [['phone', 390, 844, 3], ['tablet', 768, 1024, 2]]) {
  test(`${device} at ${width} x ${height} with touch: no sideways scrolling, crisp full-width plots, touch drag re-solves`, async (env) => {
    const page = await open(env, 'index.html', { width, height, deviceScaleFactor: dpr, touch: true });
    await benchmarkDefaults(page);
    await sweepSettled(page);
    const l = await layout(page);
    check(l.scrollWidth === width && l.vw === width, `scrollWidth ${l.scrollWidth}, viewport ${l.vw}: wider than the screen (${l.over.slice(0, 5)})`);
    for (const c of l.canvases) {
      check(c.css > 0.9 * width - 40, `#${c.id} is ${c.css} CSS px wide on a ${width} px screen`);
      check(Math.abs(c.width - Math.round(c.css * l.dpr)) <= 2, `#${c.id} has ${c.width} device px for ${c.css} CSS px at ratio ${l.dpr}: blurred`);
    }
    check(l.sliderHeight >= 32, `sliders are ${l.sliderHeight} px tall: too small for a thumb`);
    const tf0 = await text(page, '#tf');
    const d = await touchDrag(page, 'd', 4);
    check(Math.abs(d - 4) < 0.1, `touch drag left #d at ${d}, expected about 4`);
    const tf1 = await text(page, '#tf');
    check(tf1 !== tf0 && (await text(page, '#status')) === 'ok', `touch drag of #d: #tf ${tf0} -> ${tf1}, status ${await text(page, '#status')}`);
    check((await page.$eval('#d-num', (el) => Number(el.value))) === d, 'the number box did not follow the touch drag');
    // One screen's worth, scrolled to the first plot: what a student sees after dragging.
    await page.locator('#fig-input').evaluate((el) => el.scrollIntoView({ block: 'end' }));
    await frames(page);
    await screenshot(page, device, { fullPage: false });
    noProblems(page);
    await closePage(page);
  });
}

test('each region of Figure 10 is reached (screenshots)', async (env) => {
  const page = await open(env);
  await sweepSettled(page);
  const boundaries = await page.evaluate(async () => {
    const m = await import('./www/pkg/frictopt.js');
    await m.default();
    return m.sweep({}, 0.1, 16, 120).boundaries;
  });
  const at = (from, to) => boundaries.find((b) => b.from === from && b.to === to)?.displacement;
  const [b12, b23, b34] = [at('I', 'II'), at('II', 'III'), at('III', 'IV')];
  check(b12 && b23 && b34, `sweep boundaries incomplete: ${JSON.stringify(boundaries)}`);
  check(Math.abs(b12 - 3.4) < 0.05, `I -> II at d = ${b12}, the paper says d ~ 3.4`);
  const regions = { II: (b12 + b23) / 2, III: (b23 + b34) / 2, IV: Math.min(b34 + 1.5, 15.5) };
  for (const [region, d] of Object.entries(regions)) {
    await type(page, 'd', d.toFixed(3));
    check((await text(page, '#status')) === 'ok', `d = ${d}: ${await text(page, '#status')}`);
    check((await text(page, '#region')) === region, `d = ${d}: region ${await text(page, '#region')}, expected ${region}`);
    await frames(page);
    await screenshot(page, `region-${region}`);
  }
  noProblems(page);
  await closePage(page);
});

// ---- publishing: dist/ on a plain static host, and what the development server serves ------------

const DIST = path.join(ROOT, 'dist');

/** All files under `dir`, relative, '/'-separated, sorted. */
function listFiles(dir, base = dir) {
  return fs.readdirSync(dir, { withFileTypes: true }).flatMap((e) => {
    const full = path.join(dir, e.name);
    return e.isDirectory() ? listFiles(full, base) : [path.relative(base, full).split(path.sep).join('/')];
  }).sort();
}

/** GET (or HEAD) `pathAsIs` exactly as written (no client-side normalisation of `..`). */
function rawRequest(base, pathAsIs, method = 'GET') {
  const { hostname, port } = new URL(base);
  return new Promise((resolve, reject) => {
    const req = http.request({ host: hostname, port, path: pathAsIs, method }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
    });
    req.on('error', reject);
    req.end();
  });
}

test('dist/ on a plain static host under a sub-path works like the development page', async (env) => {
  check(fs.existsSync(path.join(DIST, 'index.html')), 'dist/ is missing: run npm run build (or node scripts/dist.mjs)');
  // dist/ is exactly the page as the sources describe it now: the same files, the same bytes.
  const { files, problems } = siteFiles(ROOT);
  check(problems.length === 0, `the page's references: ${problems.join('; ')}`);
  const published = listFiles(DIST);
  check(JSON.stringify(published) === JSON.stringify(files),
    `dist/ holds [${published}] but the page is [${files}]: rebuild it (node scripts/dist.mjs)`);
  for (const f of files) {
    check(fs.readFileSync(path.join(DIST, f)).equals(fs.readFileSync(path.join(ROOT, f))),
      `dist/${f} differs from ${f}: rebuild it (node scripts/dist.mjs)`);
  }
  const host = await startStaticHost(DIST, '/course/frictopt/');
  try {
    // Without the trailing slash the host redirects, as static hosts do for a folder.
    const page = await open(env, `${host.base}/course/frictopt?d=1`);
    check(page.url().startsWith(host.url), `page at ${page.url()}, not under ${host.url}`);
    await benchmarkDefaults(page);
    await sweepSettled(page);
    check((await text(page, '#cert-ok')) === 'yes', 'certificate: switching function not consistent');
    const blank = await blankCanvas(page);
    for (const [name, url] of Object.entries(await canvasImages(page))) {
      check(url.length > 5000 && url !== blank, `#plot-${name} looks empty`);
    }
    // The background worker was loaded from dist/ and answers with the wasm sweep (I -> II near d = 3.4).
    const worker = page.workers().find((w) => w.url() === `${host.url}www/worker.js`);
    check(worker, `no background worker from ${host.url}www/worker.js (workers: ${page.workers().map((w) => w.url())})`);
    const probe = await worker.evaluate(() => new Promise((resolve) => {
      const post = self.postMessage.bind(self);
      self.postMessage = (m) => { self.postMessage = post; resolve(m); };
      self.onmessage({ data: { id: -1, kind: 'sweep', params: {}, from: 0.1, to: 16, steps: 120 } });
    }));
    check(!probe.error, `the worker's sweep failed: ${probe.error}`);
    const b12 = probe.value.boundaries.find((b) => b.from === 'I' && b.to === 'II')?.displacement;
    check(Math.abs(b12 - 3.4) < 0.05, `worker sweep: I -> II at d = ${b12}, the paper says d ~ 3.4`);
    // Still live: a new displacement re-solves.
    await type(page, 'd', '8');
    check((await text(page, '#status')) === 'ok', `d = 8: ${await text(page, '#status')}`);
    check((await text(page, '#region')) === 'II', `d = 8: region ${await text(page, '#region')}, expected II (Figure 10)`);
    noProblems(page);
    check(!page.warnings.some((w) => /instantiateStreaming|MIME/i.test(w)), `wasm MIME warning: ${page.warnings.join('; ')}`);
    await closePage(page);
    // Every file of dist/ was loaded from under the sub-path, and nothing else was asked for.
    const bad = host.log.filter((r) => r.status >= 400);
    check(bad.length === 0, `the host answered ${bad.map((r) => `${r.status} ${r.path}`).join(', ')}`);
    const asked = new Set(host.log.filter((r) => r.status === 200).map((r) => new URL(r.path, host.base).pathname));
    const unused = files.filter((f) => !asked.has(`/course/frictopt/${f}`) && !(f === 'index.html' && asked.has('/course/frictopt/')));
    check(unused.length === 0, `dist/ files the page never loaded: ${unused}`);
    const wasm = host.log.filter((r) => r.path.endsWith('/frictopt_bg.wasm'));
    check(wasm.length >= 2, `frictopt_bg.wasm requested ${wasm.length} time(s): expected page and worker`);
  } finally {
    await host.close();
  }
});

const NOT_SERVED = ['/.git/config', '/.git', '/.git/HEAD', '/.gitignore', '/.env', '/src/', '/src/lib.rs', '/tests/',
  '/tests/e2e/run.mjs', '/Cargo.toml', '/Cargo.lock', '/package.json', '/README.md', '/target/toolchain.env',
  '/node_modules/playwright-core/package.json', '/scripts/serve.mjs', '/www/', '/www/pkg/package.json',
  '/www/pkg/.gitignore', '/www/screenshots/defaults.png', '/dist/index.html'];
const TRAVERSAL = ['/www/../Cargo.toml', '/www/%2e%2e/Cargo.toml', '/www/..%2fCargo.toml', '/..%2f..%2fsecret.txt',
  '/www/..%5c..%5csecret.txt', '/..\\secret.txt', '/%2e%2e/%2e%2e/secret.txt', '/www%00/index.js'];
const SERVED = { '/': 'text/html', '/index.html': 'text/html', '/www/index.js': 'text/javascript',
  '/www/worker.js': 'text/javascript', '/www/style.css': 'text/css', '/www/pkg/frictopt.js': 'text/javascript',
  '/www/pkg/frictopt_bg.wasm': 'application/wasm' };

/** Checks a development server at `base`: only the page's files, with their MIME types. */
async function onlyThePage(base, where, secret) {
  for (const [p, type] of Object.entries(SERVED)) {
    const r = await rawRequest(base, p, 'HEAD');
    check(r.status === 200, `${where}: HEAD ${p} answered ${r.status}`);
    check(r.headers['content-type'].split(';')[0] === type, `${where}: ${p} is ${r.headers['content-type']}, expected ${type}`);
  }
  for (const p of NOT_SERVED) {
    const r = await rawRequest(base, p);
    check(r.status === 404, `${where}: ${p} answered ${r.status}, expected 404`);
  }
  for (const p of TRAVERSAL) {
    const r = await rawRequest(base, p);
    check(r.status >= 400 && !r.body.includes(secret), `${where}: ${p} answered ${r.status} ${r.body.toString().slice(0, 60)}`);
  }
}

test('the development server serves only the page: /.git/config, /src/, sources 404, traversal refused', async (env) => {
  // 1. The server the tests and `npm start` use, on the repository itself (in a git worktree
  // .git is a file, so the fixture below plants a real .git/config too).
  for (const p of ['Cargo.toml', 'src/lib.rs', 'tests/e2e/run.mjs', '.gitignore', 'www/pkg/package.json']) {
    check(fs.existsSync(path.join(ROOT, p)), `${p} should exist in the repository for this test`);
  }
  check(env.url.startsWith('http://127.0.0.1:'), `the test server is on ${env.url}`);
  await onlyThePage(env.url, 'repository', Buffer.from('[package]'));
  // 2. A root holding the page next to planted secrets, one level below a planted secret file.
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'frictopt-serve-'));
  const root = path.join(tmp, 'site');
  const secret = 'SECRET-do-not-serve';
  try {
    for (const f of siteFiles(ROOT).files) {
      fs.mkdirSync(path.dirname(path.join(root, f)), { recursive: true });
      fs.copyFileSync(path.join(ROOT, f), path.join(root, f));
    }
    const plant = (rel) => {
      fs.mkdirSync(path.dirname(path.join(root, rel)), { recursive: true });
      fs.writeFileSync(path.join(root, rel), `${secret}\n`);
    };
    ['.git/config', '.git/HEAD', '.gitignore', '.env', 'src/lib.rs', 'tests/e2e/run.mjs', 'Cargo.toml', 'Cargo.lock',
      'package.json', 'README.md', 'target/toolchain.env', 'node_modules/playwright-core/package.json',
      'scripts/serve.mjs', 'www/pkg/package.json', 'www/pkg/.gitignore', 'www/screenshots/defaults.png',
      'dist/index.html', 'www/index.html'].forEach(plant);
    fs.writeFileSync(path.join(tmp, 'secret.txt'), `${secret}\n`);
    const server = await startServer({ port: 0, root });
    try {
      await onlyThePage(server.url, 'fixture', Buffer.from(secret));
      const r = await rawRequest(server.url, '/www/index.js');
      check(r.body.equals(fs.readFileSync(path.join(ROOT, 'www/index.js'))), 'fixture: /www/index.js is not the page\'s');
    } finally {
      await server.close();
    }
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  // 3. The command line (`npm start`, `npm run serve`) binds 127.0.0.1 by default.
  const child = spawn(process.execPath, [path.join(ROOT, 'scripts/serve.mjs'), '--port', '0', '--exit-after', '30'],
    { stdio: ['ignore', 'pipe', 'inherit'] });
  try {
    const url = await new Promise((resolve, reject) => {
      let out = '';
      child.stdout.on('data', (c) => {
        out += c;
        const m = out.match(/Serving (http:\/\/\S+)/);
        if (m) resolve(m[1]);
      });
      child.on('exit', (code) => reject(new Error(`serve.mjs exited with ${code}: ${out}`)));
      setTimeout(() => reject(new Error(`serve.mjs printed no URL: ${out}`)), 10000);
    });
    check(url.startsWith('http://127.0.0.1:'), `serve.mjs listens on ${url}`);
    check((await rawRequest(url, '/.git/config')).status === 404, 'serve.mjs: /.git/config is served');
    check((await rawRequest(url, '/src/lib.rs')).status === 404, 'serve.mjs: /src/lib.rs is served');
    check((await rawRequest(url, '/index.html')).status === 200, 'serve.mjs: /index.html is not served');
  } finally {
    child.kill('SIGTERM');
  }
});

test('file:// cannot load the page (ES modules and wasm need http), as the README says', async (env) => {
  const context = await env.browser.newContext();
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  page.on('requestfailed', (r) => problems.push(`${r.url()} ${r.failure()?.errorText}`));
  await page.goto(pathToFileURL(path.join(DIST, 'index.html')).href);
  await page.waitForTimeout(1500);
  const status = await text(page, '#status');
  check(status === 'loading…', `over file:// the page got to "${status}"`);
  check(problems.some((p) => /index\.js/.test(p) && /CORS|blocked|origin/i.test(p)),
    `no CORS refusal of the module reported: ${problems.join('; ')}`);
  await context.close();
});

async function main() {
  const started = Date.now();
  let env;
  try {
    env = await start();
  } catch (e) {
    console.error(`e2e: cannot start: ${e.message}`);
    process.exit(2);
  }
  let passed = 0;
  let failed = 0;
  try {
    for (const t of tests) {
      if (ONLY && !t.name.includes(ONLY)) continue;
      const t0 = Date.now();
      try {
        await t.fn(env);
        passed += 1;
        console.log(`ok   ${t.name} (${Date.now() - t0} ms)`);
      } catch (e) {
        failed += 1;
        console.log(`FAIL ${t.name} (${Date.now() - t0} ms)\n     ${(e.stack || String(e)).split('\n').slice(0, 4).join('\n     ')}`);
      }
    }
  } finally {
    await env.close();
  }
  console.log(`e2e: finished in ${((Date.now() - started) / 1000).toFixed(1)} s`);
  console.log(`e2e: ${passed} passed, ${failed} failed`);
  if (UPDATE) console.log(`e2e: screenshots updated in ${path.relative(ROOT, SCREENSHOTS)}/`);
  process.exit(failed === 0 && passed > 0 ? 0 : 1);
}

main();
