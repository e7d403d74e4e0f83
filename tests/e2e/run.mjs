#!/usr/bin/env node
// End-to-end tests of the page in headless Chromium (playwright-core), on the repository's
// static server started in-process.
//
//   node tests/e2e/run.mjs [--update-screenshots] [--only NAME]
//
// Needs www/pkg (bash scripts/wasm-env.sh build). Screenshots go to artifacts/ (gitignored);
// with --update-screenshots also to www/screenshots/ for the README. Exits non-zero on failure.
import fs from 'node:fs';
import path from 'node:path';
import {
  ARTIFACTS, ROOT, SLIDERS, start, open, closePage, frames, sweepSettled, text, canvasImages, chartAccessibility, blankCanvas,
  drag, type, check,
} from './lib.mjs';

const args = process.argv.slice(2);
const UPDATE = args.includes('--update-screenshots');
const ONLY = args.includes('--only') ? args[args.indexOf('--only') + 1] : null;
const SCREENSHOTS = path.join(ROOT, 'www/screenshots');

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

async function screenshot(page, name) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const file = path.join(ARTIFACTS, `${name}.png`);
  await page.screenshot({ path: file, fullPage: true });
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
    if (id !== 'd') await sweepSettled(page); // the sweep is recomputed for a new model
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
    check(Object.keys(charts).length === 6, `${when}: ${Object.keys(charts).length} charts in the accessibility tree`);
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

// A point of the slider box where no candidate passes Pontryagin's conditions (found by the
// long coverage run, tests/coverage.rs): light pushed mass, heavy load, strong friction.
const UNCERTIFIED = 'm1=0.1842538814970801&m2=4.5037742000710095&k=1.1139484015983292&U=0.8227707682216371&fc=0.3995608691941383&d=8.060966843058775';

test('a point without a certified answer draws its best candidate, marked, and says what to do', async (env) => {
  const page = await open(env, `index.html?${UNCERTIFIED}`);
  const status = await text(page, '#status');
  check(/not certified|no manoeuvre/.test(status), `status "${status}" does not say the answer is not certified`);
  check(status.includes('slider'), `status "${status}" does not say which slider to move`);
  check(await page.evaluate(() => document.body.classList.contains('uncertified')), 'plots not marked "not certified"');
  check((await text(page, '#cert-ok')).startsWith('no'), `#cert-ok is ${await text(page, '#cert-ok')}`);
  check(Number(await text(page, '#tf')) > 0, `no final time shown: ${await text(page, '#tf')}`);
  const blank = await blankCanvas(page);
  for (const [name, url] of Object.entries(await canvasImages(page))) {
    if (name !== 'sweep') check(url.length > 5000 && url !== blank, `#plot-${name} is empty`);
  }
  await screenshot(page, 'uncertified');
  await page.click('#reset');
  await frames(page);
  await benchmarkDefaults(page);
  check(!(await page.evaluate(() => document.body.classList.contains('uncertified'))), 'still marked after reset');
  noProblems(page);
  await closePage(page);
});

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
