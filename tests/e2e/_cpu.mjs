import { chromium } from 'playwright-core';
import { startServer } from '../../scripts/serve.mjs';
const server = await startServer({ port: 0, root: '/tmp/profroot' });
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu'] });
const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
await page.goto(server.url + 'index.html');
await page.waitForFunction(() => document.getElementById('status').textContent === 'ok');
await page.waitForTimeout(1500);
const cdp = await page.context().newCDPSession(page);
await cdp.send('Profiler.enable');
await cdp.send('Profiler.setSamplingInterval', { interval: 50 });
await cdp.send('Profiler.start');
await page.evaluate(() => new Promise((done) => {
  const d = document.getElementById('d-num');
  let i = 0;
  const step = () => { d.value = String(1 + 0.01 * i); d.dispatchEvent(new Event('input')); if (++i < 100) requestAnimationFrame(step); else setTimeout(done, 50); };
  step();
}));
const { profile } = await cdp.send('Profiler.stop');
const byId = new Map(profile.nodes.map((n) => [n.id, n]));
const parent = new Map();
for (const n of profile.nodes) for (const c of n.children || []) parent.set(c, n.id);
const dt = profile.timeDeltas;
const selfT = new Map(), incl = new Map();
const nm = (n) => (n.callFrame.functionName || `(${n.callFrame.url.split('/').pop()})`).replace(/::h[0-9a-f]{16}$/, '');
profile.samples.forEach((id, k) => {
  const us = dt[k + 1] || 0;
  const n = byId.get(id);
  selfT.set(nm(n), (selfT.get(nm(n)) || 0) + us);
  const seen = new Set();
  for (let cur = id; cur !== undefined; cur = parent.get(cur)) { const name = nm(byId.get(cur)); if (!seen.has(name)) { seen.add(name); incl.set(name, (incl.get(name) || 0) + us); } }
});
const show = (m, k) => { for (const [name, us] of [...m].sort((a, b) => b[1] - a[1]).slice(0, k)) console.log((us / 1000 / 100).toFixed(3).padStart(8), name.slice(0, 120)); };
console.log('--- self ms/step'); show(selfT, 25);
console.log('--- inclusive ms/step');
show(new Map([...incl].filter(([n]) => /frictopt|plot|update|draw|solve|sample|serde|setTime|showReadouts|Explorer|explorer/i.test(n))), 40);
await browser.close(); await server.close();
