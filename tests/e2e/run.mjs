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
  ARTIFACTS, ROOT, SLIDERS, CANVASES, start, open, closePage, frames, sweepSettled, text, canvasImages, blankCanvas, drag,
  touchDrag, type, check,
} from './lib.mjs';

const args = process.argv.slice(2);
const UPDATE = args.includes('--update-screenshots');
const ONLY = args.includes('--only') ? args[args.indexOf('--only') + 1] : null;
const SCREENSHOTS = path.join(ROOT, 'www/screenshots');

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

async function screenshot(page, name, { fullPage = true } = {}) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const file = path.join(ARTIFACTS, `${name}.png`);
  await page.screenshot({ path: file, fullPage });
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
    for (const name of CANVASES) {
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

  const old = await open(env, 'index.html?m1=1&m2=2&k=1&fc=0.4&d=1&U=1');
  await benchmarkDefaults(old);
  await old.selectOption('#preset', 'damped');
  await frames(old);
  check(Number(await old.inputValue('#c1-num')) === 0.2, 'the damped preset does not show c_1 = 0.2');
  check((await text(old, '#tf')) === '6.5607', `damped preset: t_f ${await text(old, '#tf')}, native 6.560675`);
  await old.selectOption('#preset', 'chain3');
  await frames(old);
  check((await text(old, '#tf')) === '7.5313' && (await old.inputValue('#count')) === '3', 'the three-mass preset');
  await screenshot(old, 'chain');
  noProblems(old);
  await closePage(old);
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
