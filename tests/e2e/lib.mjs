// Helpers for the end-to-end tests and the browser benchmark: a headless Chromium on the
// repository's static server, slider dragging with the real mouse, and page probes.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startServer } from '../../scripts/serve.mjs';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const ARTIFACTS = path.join(ROOT, 'artifacts');
export const SLIDERS = ['fc', 'k', 'd'];

const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const ARGS = ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
  '--disable-sync', '--no-first-run'];

/** Starts the server (port 0) and the browser; `close()` stops both. */
export async function start() {
  const pkg = path.join(ROOT, 'www/pkg/frictopt_bg.wasm');
  if (!fs.existsSync(pkg)) {
    throw new Error(`${path.relative(ROOT, pkg)} is missing: build it first (bash scripts/wasm-env.sh build)`);
  }
  if (!fs.existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} not found (apt-get install chromium)`);
  const server = await startServer({ port: 0, root: ROOT });
  let browser;
  try {
    browser = await chromium.launch({ executablePath: CHROMIUM, args: ARGS });
  } catch (e) {
    await server.close();
    throw e;
  }
  return {
    url: server.url,
    browser,
    async close() {
      await browser.close().catch(() => {});
      await server.close();
    },
  };
}

/**
 * A new page on `url` (relative to the server) that records console errors and page errors
 * in `page.problems` and console warnings in `page.warnings`; waits until the first solve has
 * been shown.
 */
export async function open(env, url = 'index.html', { deviceScaleFactor = 1, width = 1280, height = 900, touch = false } = {}) {
  const context = await env.browser.newContext({ viewport: { width, height }, deviceScaleFactor, hasTouch: touch, isMobile: touch });
  const page = await context.newPage();
  page.setDefaultTimeout(15000);
  page.problems = [];
  page.warnings = [];
  page.on('console', (m) => {
    if (m.type() === 'error') page.problems.push(`console error: ${m.text()}`);
    if (m.type() === 'warning') page.warnings.push(m.text());
  });
  page.on('pageerror', (e) => page.problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => page.problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  await page.goto(new URL(url, env.url).href);
  await page.waitForFunction(() => {
    const s = document.getElementById('status');
    return s && s.textContent !== 'loading…';
  });
  return page;
}

export async function closePage(page) {
  await page.context().close();
}

/** Resolves after two animation frames, so a scheduled solve and redraw have run. */
export async function frames(page, n = 2) {
  await page.evaluate((k) => new Promise((resolve) => {
    const step = (i) => (i === 0 ? resolve() : requestAnimationFrame(() => step(i - 1)));
    step(k);
  }), n);
}

/**
 * Waits until every chart shows the current result and says so in its summary (none marked
 * `data-stale` or `data-summary-stale`, see index.js).
 */
export async function chartsDrawn(page) {
  await page.waitForFunction(() => !document.querySelector('canvas[data-chart][data-stale], canvas[data-chart][data-summary-stale]'), null, { timeout: 20000 });
  await frames(page);
}

/**
 * Waits until no background result (the sweep, the robustness curves) is being recomputed
 * (`timeout` in ms).
 */
export async function sweepSettled(page, timeout = 20000) {
  await page.waitForFunction(() => !document.querySelector('#plots figure.pending'), null, { timeout });
  await chartsDrawn(page);
  await frames(page);
}

export async function text(page, selector) {
  return (await page.textContent(selector)).trim();
}

/** PNG data URLs of all chart canvases (`canvas[data-chart]`), by chart name. */
export async function canvasImages(page) {
  await chartsDrawn(page);
  return page.evaluate(() => Object.fromEntries(
    [...document.querySelectorAll('canvas[data-chart]')].map((c) => [c.dataset.chart, c.toDataURL()]),
  ));
}

/**
 * The accessible name and description Chromium computes for every chart canvas, by chart
 * name (from the accessibility tree, as a screen reader gets them).
 */
export async function chartAccessibility(page) {
  const cdp = await page.context().newCDPSession(page);
  try {
    const { root } = await cdp.send('DOM.getDocument', { depth: 0 });
    const { nodeIds } = await cdp.send('DOM.querySelectorAll', { nodeId: root.nodeId, selector: 'canvas[data-chart]' });
    const out = {};
    for (const nodeId of nodeIds) {
      const { node } = await cdp.send('DOM.describeNode', { nodeId });
      const attrs = {}; // `attributes` is a flat [name, value, name, value, ...] list
      for (let i = 0; i + 1 < node.attributes.length; i += 2) attrs[node.attributes[i]] = node.attributes[i + 1];
      const { nodes } = await cdp.send('Accessibility.getPartialAXTree', { nodeId, fetchRelatives: false });
      const ax = nodes[0] || {};
      out[attrs['data-chart']] = { role: ax.role?.value, name: ax.name?.value ?? '', description: ax.description?.value ?? '' };
    }
    return out;
  } finally {
    await cdp.detach();
  }
}

/** The data URL of an empty canvas, to compare drawn canvases with. */
export async function blankCanvas(page) {
  return page.evaluate(() => {
    const c = document.createElement('canvas');
    c.width = 10; c.height = 10;
    return c.toDataURL();
  });
}

/** Geometry of a range input: where the thumb is for a value. */
async function sliderGeometry(page, id) {
  // A slider scrolled out of view (after typing into a box further down) cannot be dragged.
  await page.locator(`#${id}`).scrollIntoViewIfNeeded();
  const box = await page.locator(`#${id}`).boundingBox();
  const range = await page.$eval(`#${id}`, (el) => ({ min: +el.min, max: +el.max, value: +el.value }));
  // Chromium's default thumb is 16 CSS px wide; on touch screens the page draws a 28 px one.
  const thumb = (await page.evaluate(() => matchMedia('(pointer: coarse)').matches)) ? 28 : 16;
  const xOf = (v) => box.x + thumb / 2 + ((v - range.min) / (range.max - range.min)) * (box.width - thumb);
  return { box, range, xOf, y: box.y + box.height / 2 };
}

/**
 * Drags slider `id` with the mouse from its thumb to `to` in `steps` moves, waiting
 * `onStep(i)` after each move (e.g. to measure). Returns the slider's value afterwards.
 */
export async function drag(page, id, to, { steps = 12, onStep } = {}) {
  const g = await sliderGeometry(page, id);
  await page.mouse.move(g.xOf(g.range.value), g.y);
  await page.mouse.down();
  const x0 = g.xOf(g.range.value);
  const x1 = g.xOf(Math.min(Math.max(to, g.range.min), g.range.max));
  for (let i = 1; i <= steps; i += 1) {
    await page.mouse.move(x0 + ((x1 - x0) * i) / steps, g.y);
    if (onStep) await onStep(i);
  }
  await page.mouse.up();
  await frames(page);
  return Number(await page.$eval(`#${id}`, (el) => el.value));
}

/**
 * Drags slider `id` with one finger (touch events through the DevTools protocol, as a phone
 * sends them) from its thumb to `to` in `steps` moves. Returns the slider's value afterwards.
 */
export async function touchDrag(page, id, to, { steps = 12 } = {}) {
  const g = await sliderGeometry(page, id);
  const cdp = await page.context().newCDPSession(page);
  const x0 = g.xOf(g.range.value);
  const x1 = g.xOf(Math.min(Math.max(to, g.range.min), g.range.max));
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x: x0, y: g.y }] });
  for (let i = 1; i <= steps; i += 1) {
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [{ x: x0 + ((x1 - x0) * i) / steps, y: g.y }] });
    await frames(page, 1);
  }
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
  await cdp.detach();
  await frames(page);
  return Number(await page.$eval(`#${id}`, (el) => el.value));
}

/** Types `value` into the number box of control `id` (fires `input`), opening its panel if folded. */
export async function type(page, id, value) {
  await page.$eval(`#${id}-num`, (el) => { const d = el.closest('details'); if (d) d.open = true; });
  await page.fill(`#${id}-num`, String(value));
  await frames(page);
}

export class Failure extends Error {}

export function check(condition, message) {
  if (!condition) throw new Failure(message);
}

/**
 * One finger on the page through the DevTools protocol, as a phone sends it: down at the first
 * of `points` (`[x, y]` in CSS px of the viewport), moved through the others, lifted after
 * the last unless `lift` is false.
 */
export async function touchPath(page, points, { lift = true } = {}) {
  const cdp = await page.context().newCDPSession(page);
  const [[x0, y0], ...rest] = points;
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x: x0, y: y0 }] });
  for (const [x, y] of rest) {
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [{ x, y }] });
    await frames(page, 1);
  }
  if (lift) await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
  await cdp.detach();
  await frames(page);
}
