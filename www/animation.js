// The two masses and the spring at time t, drawn from the sampled series (linear interpolation
// between samples only; the physics is the library's).

const INK = '#1e1e1e';
const BLUE = '#0072b2';
const RED = '#d55e00';
const MASS = ['#56b4e9', '#e69f00'];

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

/**
 * Draws the masses at time `t`; `px` is canvas pixels per CSS pixel.
 * data: {time, positions: [x1[], x2[]], velocities, input, target, stuck: [[a, b]], uMax, friction}
 */
export function drawMasses(canvas, data, t, px) {
  const g = canvas.getContext('2d');
  const w = canvas.width;
  const h = canvas.height;
  g.clearRect(0, 0, w, h);
  const { time, positions } = data;
  if (!time || time.length === 0 || positions.length < 2) return;

  const box = 46 * px;
  const margin = 14 * px;
  let lo = 0;
  let hi = data.target;
  let squeeze = 0; // largest compression x1 - x2 of the spring
  for (const x of positions) for (const v of x) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  for (let k = 0; k < time.length; k += 1) squeeze = Math.max(squeeze, positions[0][k] - positions[1][k]);
  // Both masses on one length scale; the spring's drawn rest length leaves room for its
  // largest compression, so the boxes never overlap.
  const free = w - 2 * margin - box * 2;
  const span = hi > lo ? hi - lo : 1;
  let gap = 120 * px;
  let scale = (free - gap) / span;
  if (squeeze * scale + 30 * px > gap) {
    scale = (free - 30 * px) / (span + squeeze);
    gap = 30 * px + squeeze * scale;
  }
  const left1 = (x) => margin + (x - lo) * scale; // left edge of mass 1
  const left2 = (x) => left1(x) + box + gap; // left edge of mass 2
  const floor = h - 26 * px;
  const top = floor - box;

  // floor, start and target marks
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
  for (const [x, label, colour] of [
    [left1(0) + box / 2, 'start', '#888'], [left2(0) + box / 2, 'start', '#888'],
    [left1(data.target) + box / 2, 'target', INK], [left2(data.target) + box / 2, 'target', INK],
  ]) {
    g.strokeStyle = colour;
    g.beginPath();
    g.moveTo(x, top - 20 * px);
    g.lineTo(x, floor + 6 * px);
    g.stroke();
    g.fillStyle = colour;
    g.fillText(label, x, floor + 18 * px);
  }
  g.setLineDash([]);

  const x1 = valueAt(time, positions[0], t);
  const x2 = valueAt(time, positions[1], t);
  const v1 = valueAt(time, data.velocities[0], t);
  const u = data.input[bracket(time, t)];
  const stuck = data.stuck.some(([a, b]) => t >= a && t <= b);
  const a = left1(x1);
  const b = left2(x2);

  spring(g, a + box, b, top + box / 2, px);
  for (const [x, colour, name] of [[a, stuck ? '#aaaaaa' : MASS[0], 'm1'], [b, MASS[1], 'm2']]) {
    g.fillStyle = colour;
    g.fillRect(x, top, box, box);
    g.strokeStyle = INK;
    g.lineWidth = 1.5 * px;
    g.strokeRect(x, top, box, box);
    g.fillStyle = INK;
    g.font = `${13 * px}px sans-serif`;
    g.textAlign = 'center';
    g.fillText(name, x + box / 2, top + box / 2 + 5 * px);
  }
  const reach = 50 * px;
  const uMax = data.uMax > 0 ? data.uMax : 1;
  arrow(g, a + box / 2, top - 44 * px, (u / uMax) * reach, BLUE, 'u', px);
  if (stuck) {
    g.fillStyle = '#555';
    g.font = `${12 * px}px sans-serif`;
    g.fillText('stuck', a + box / 2, top - 10 * px);
  } else if (Math.abs(v1) > 1e-9) {
    arrow(g, a + box / 2, top - 14 * px, -Math.sign(v1) * (data.friction / uMax) * reach, RED, 'friction', px);
  }
  g.textAlign = 'left';
  g.fillStyle = INK;
  g.font = `${12 * px}px sans-serif`;
  g.fillText(`t = ${t.toFixed(2)}`, margin, 16 * px);
}
