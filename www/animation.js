// The chain of masses, springs and dampers at time t, drawn from the sampled series (linear interpolation
// between samples only; the physics is the library's).

const INK = '#1e1e1e';
const BLUE = '#0072b2';
const RED = '#d55e00';
const PUSHED = '#56b4e9';
const MASS = ['#e69f00', '#f0c05a', '#cc79a7', '#d9a35e', '#b8b8b8'];

/** Index k with time[k] <= t < time[k + 1] (clamped), by bisection. */
function bracket(time, t) {
  let lo = 0;
  let hi = time.length - 1;
  if (t <= time[0]) return 0;
  if (t >= time[hi]) return Math.max(hi - 1, 0);
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (time[mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

/** `values` linearly interpolated at `t` on the grid `time`. */
export function valueAt(time, values, t) {
  const k = bracket(time, t);
  const t0 = time[k];
  const t1 = time[k + 1] ?? t0;
  const w = t1 > t0 ? Math.min(Math.max((t - t0) / (t1 - t0), 0), 1) : 0;
  return values[k] + w * ((values[k + 1] ?? values[k]) - values[k]);
}

function arrow(g, x, y, length, colour, label, px) {
  if (Math.abs(length) < 2 * px) return;
  const head = 7 * px * Math.sign(length);
  g.strokeStyle = colour;
  g.fillStyle = colour;
  g.lineWidth = 3 * px;
  g.beginPath();
  g.moveTo(x, y);
  g.lineTo(x + length - head, y);
  g.stroke();
  g.beginPath();
  g.moveTo(x + length, y);
  g.lineTo(x + length - head * 1.6, y - 6 * px);
  g.lineTo(x + length - head * 1.6, y + 6 * px);
  g.closePath();
  g.fill();
  g.font = `${12 * px}px sans-serif`;
  g.textAlign = 'center';
  g.fillText(label, x + length / 2, y - 8 * px);
}

function spring(g, x0, x1, y, px) {
  const coils = 9;
  const lead = Math.min(10 * px, (x1 - x0) / 4);
  const amp = 9 * px;
  g.strokeStyle = INK;
  g.lineWidth = 2 * px;
  g.beginPath();
  g.moveTo(x0, y);
  g.lineTo(x0 + lead, y);
  const step = (x1 - x0 - 2 * lead) / (2 * coils);
  for (let i = 1; i <= 2 * coils; i += 1) {
    g.lineTo(x0 + lead + (i - 0.5) * step, y + (i % 2 ? -amp : amp));
  }
  g.lineTo(x1 - lead, y);
  g.lineTo(x1, y);
  g.stroke();
}

function dashpot(g, x0, x1, y, px) {
  const len = x1 - x0;
  if (len < 12 * px) return;
  const cyl = Math.min(18 * px, len / 3);
  const mid = x0 + len / 2;
  g.strokeStyle = INK;
  g.lineWidth = 1.5 * px;
  g.beginPath();
  g.moveTo(x0, y);
  g.lineTo(mid - 2 * px, y); // piston rod and plate
  g.moveTo(mid - 2 * px, y - 5 * px);
  g.lineTo(mid - 2 * px, y + 5 * px);
  g.moveTo(mid - cyl / 2, y - 7 * px); // cylinder, open towards the rod
  g.lineTo(mid + cyl / 2, y - 7 * px);
  g.lineTo(mid + cyl / 2, y + 7 * px);
  g.lineTo(mid - cyl / 2, y + 7 * px);
  g.moveTo(mid + cyl / 2, y);
  g.lineTo(x1, y);
  g.stroke();
}

/**
 * Draws the chain at time `t`; `px` is canvas pixels per CSS pixel.
 * data: {time, positions: [x_1[], .., x_p[]], velocities, input, target, stuck: [[a, b]], uMax,
 *        friction, pushed (0-based index of the mass with the input and friction), damping: [c_i]}
 */
export function drawMasses(canvas, data, t, px) {
  const g = canvas.getContext('2d');
  const w = canvas.width;
  const h = canvas.height;
  g.clearRect(0, 0, w, h);
  const { time, positions } = data;
  const p = positions ? positions.length : 0;
  if (!time || time.length === 0 || p < 2) return;
  const s = Math.min(Math.max(data.pushed || 0, 0), p - 1);
  const damping = data.damping || [];

  const margin = 14 * px;
  const box = Math.min(46 * px, (w - 2 * margin) / (2.4 * p));
  let lo = 0;
  let hi = data.target;
  for (const x of positions) for (const v of x) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  // largest compression x_i - x_{i+1} of each spring
  const squeeze = Array.from({ length: p - 1 }, (_, i) => {
    let m = 0;
    for (let k = 0; k < time.length; k += 1) m = Math.max(m, positions[i][k] - positions[i + 1][k]);
    return m;
  });
  // All masses on one length scale; each spring's drawn rest length leaves room for its
  // largest compression, so the boxes never overlap.
  const free = w - 2 * margin - box * p;
  const span = hi > lo ? hi - lo : 1;
  const least = Math.min(30 * px, box);
  let gaps = squeeze.map(() => Math.min(120 * px, (free * 0.6) / (p - 1)));
  let scale = (free - gaps.reduce((a, b) => a + b, 0)) / span;
  if (squeeze.some((q, i) => q * scale + least > gaps[i]) || scale <= 0) {
    scale = (free - (p - 1) * least) / (span + squeeze.reduce((a, b) => a + b, 0));
    gaps = squeeze.map((q) => least + q * scale);
  }
  const offset = [0];
  for (let i = 0; i < p - 1; i += 1) offset.push(offset[i] + box + gaps[i]);
  const leftOf = (i, x) => margin + (x - lo) * scale + offset[i]; // left edge of mass i
  const floor = h - 26 * px;
  const top = floor - box;

  // floor, start and target marks (labelled on the pushed mass, and on the others when few)
  g.fillStyle = '#eeeeee';
  g.fillRect(0, floor, w, h - floor);
  g.strokeStyle = INK;
  g.lineWidth = 1.5 * px;
  g.beginPath();
  g.moveTo(0, floor);
  g.lineTo(w, floor);
  g.stroke();
  g.font = `${11 * px}px sans-serif`;
  g.textAlign = 'center';
  g.setLineDash([5 * px, 4 * px]);
  for (let i = 0; i < p; i += 1) {
    for (const [x, label, colour] of [[leftOf(i, 0) + box / 2, 'start', '#888'], [leftOf(i, data.target) + box / 2, 'target', INK]]) {
      g.strokeStyle = colour;
      g.beginPath();
      g.moveTo(x, top - 20 * px);
      g.lineTo(x, floor + 6 * px);
      g.stroke();
      if (p <= 2 || i === s) {
        g.fillStyle = colour;
        g.fillText(label, x, floor + 18 * px);
      }
    }
  }
  g.setLineDash([]);

  const xs = positions.map((x) => valueAt(time, x, t));
  const vs = valueAt(time, data.velocities[s], t);
  const u = data.input[bracket(time, t)];
  const stuck = data.stuck.some(([a, b]) => t >= a && t <= b);
  const lefts = xs.map((x, i) => leftOf(i, x));

  for (let i = 0; i < p - 1; i += 1) {
    const damped = damping[i] > 0;
    spring(g, lefts[i] + box, lefts[i + 1], top + box * (damped ? 0.32 : 0.5), px);
    if (damped) dashpot(g, lefts[i] + box, lefts[i + 1], top + box * 0.74, px);
  }
  let other = 0;
  for (let i = 0; i < p; i += 1) {
    const colour = i === s ? (stuck ? '#aaaaaa' : PUSHED) : MASS[other++ % MASS.length];
    g.fillStyle = colour;
    g.fillRect(lefts[i], top, box, box);
    g.strokeStyle = INK;
    g.lineWidth = 1.5 * px;
    g.strokeRect(lefts[i], top, box, box);
    g.fillStyle = INK;
    g.font = `${Math.min(13 * px, box / 3)}px sans-serif`;
    g.textAlign = 'center';
    g.fillText(`m${i + 1}`, lefts[i] + box / 2, top + box / 2 + 5 * px);
  }
  const a = lefts[s];
  const reach = 50 * px;
  const uMax = data.uMax > 0 ? data.uMax : 1;
  arrow(g, a + box / 2, top - 44 * px, (u / uMax) * reach, BLUE, 'u', px);
  if (stuck) {
    g.fillStyle = '#555';
    g.font = `${12 * px}px sans-serif`;
    g.fillText('stuck', a + box / 2, top - 10 * px);
  } else if (Math.abs(vs) > 1e-9) {
    arrow(g, a + box / 2, top - 14 * px, -Math.sign(vs) * (data.friction / uMax) * reach, RED, 'friction', px);
  }
  g.textAlign = 'left';
  g.fillStyle = INK;
  g.font = `${12 * px}px sans-serif`;
  g.fillText(`t = ${t.toFixed(2)}`, margin, 16 * px);
}
