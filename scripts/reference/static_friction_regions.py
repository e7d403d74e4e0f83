#!/usr/bin/env python3
"""Independent reference computation: friction-region structure vs displacement
(Kim, Kased & Singh 2008, Figure 10) with static friction fs >= sliding friction fc.

Model: m1 = 1, m2 = 2, spring k = 1 (undamped), |u| <= U = 1, friction on mass 1 only.
  m1 v1' = u + k (x2 - x1) + f,   m2 v2' = k (x1 - x2)
  sliding (v1 != 0):  f = -fc sign(v1), fc = 0.4
  v1 = 0:  stick while |F| <= fs, F = u + k (x2 - x1) (then f = -F, v1 = 0, x1 fixed);
           break away / continue / reverse in the direction of F when |F| > fs.
Input u = +U, -U, +U, -U with switches t1 < t2 < t3 and final time tf.
Rest-to-rest: x1(tf) = x2(tf) = d, v1(tf) = v2(tf) = 0.

Method
------
* Simulator: EXACT closed-form solution per segment (no ODE integrator).
  Sliding segment (constant net force G = u - fc s on mass 1): centre of mass moves with
  constant acceleration G/(m1+m2); relative coordinate z = x2 - x1 obeys
  z'' = -w^2 z - G/m1, w^2 = k (1/m1 + 1/m2), solved with cos/sin.
  Stuck segment: x1 fixed, v1 = 0, z'' = -(k/m2) z.
  Events: v1 = 0 in sliding -- the extrema of v1 (zeros of a1 = c + R cos(w t - phi)) are found
  analytically, v1 is monotone between them, so every sign change is bracketed exactly and
  refined with brentq (xtol 1e-15).  Break-away in stuck segments: |F(t)| = fs solved
  analytically (arccos), first outward crossing.  Input switches while stuck: break away at
  once if |F| > fs after the switch.  At a v1 zero: |F| <= fs -> stick, else slide in
  direction sign(F) (a "reversal" if opposite to the previous direction).
* Shooting: scipy.optimize.root (hybr, finite-difference Jacobian; fallback lm) on the four
  residuals (x1-d, x2-d, v1, v2) at tf, unknowns (t1, t2, t3, tf).  During the solve a v1 zero
  within 1e-7 of tf is ignored (the sliding motion is continued to tf) so that the residual is
  smooth at the rest-to-rest solution; every accepted solution is then re-simulated with the
  strict hybrid rules and must have max |residual| < 1e-10.
* Continuation in d from d = 1 (paper eq. (35) as initial guess) to 14 in steps of 0.05
  (step halved on failure, min 1e-4), each solve started from the previous solution
  (linearly extrapolated from the last two).
* Classification (events within 1e-9 of t = 0 and tf ignored; stuck interval of positive
  length > 1e-9): I = reversal, no stick; II = reversal + stick; III = stick, no reversal;
  IV = neither.  "Reversal" = v1 takes negative values (a sliding segment with s = -1);
  direct sliding->sliding reversals at v1 zeros are recorded as well.
* Region changes between grid points are located by bisection in d to 1e-5, each midpoint
  solved from the bracketing solutions.  With fs > fc the final state is a DISCONTINUOUS
  function of the switch times on the surface where |F| = fs at a zero of v1 (a reversal
  starts with acceleration (|F| - fc)/m1 >= (fs - fc)/m1 > 0, sticking gives none), so
  bisection alone can fail or be meaningless there.  Therefore each region's solution branch
  is also followed on its own (continuation steps <= 1e-3, halved down to 1e-8) until it stops
  existing; equal end points = continuous boundary, a GAP (no solution of either branch; a
  300-start multi-start Newton search is run in the gap) or an OVERLAP (two solutions; t_f of
  both is printed).
* Cross-check: the table solutions are re-simulated with an independent solve_ivp (DOP853,
  rtol 1e-12, atol 1e-13, terminal events) implementation of the same hybrid rules.

Run (numpy and scipy in any Python 3 environment, e.g. `python3 -m venv venv && venv/bin/pip install numpy scipy`):
    venv/bin/python scripts/reference/static_friction_regions.py > scripts/reference/static_friction_regions.out
It does not use the Rust crate; tests/static_friction.rs checks the crate against its output.
(needs numpy, scipy; about 1-2 minutes on one core).  Optional arguments: fs values,
e.g. `... static_friction_regions.py 0.6` (default: 0.4 then 0.6).
"""
import math
import sys
import numpy as np
from scipy.optimize import brentq, root

M1, M2, K, U, FC = 1.0, 2.0, 1.0, 1.0, 0.4
MT = M1 + M2
W = math.sqrt(K * (1.0 / M1 + 1.0 / M2))      # sliding relative-mode frequency
WS = math.sqrt(K / M2)                         # stuck-mode frequency
EDGE = 1e-9                                    # ignore events this close to 0 and tf


# ---------------------------------------------------------------- sliding segment (closed form)
class Slide:
    def __init__(self, x, u, s):
        x1, x2, v1, v2 = x
        self.G = u - FC * s
        self.xc0 = (M1 * x1 + M2 * x2) / MT
        self.vc0 = (M1 * v1 + M2 * v2) / MT
        zeq = -self.G / (M1 * W * W)
        self.zeq = zeq
        self.A = (x2 - x1) - zeq
        self.B = (v2 - v1) / W

    def state(self, t):
        c, s = math.cos(W * t), math.sin(W * t)
        z = self.zeq + self.A * c + self.B * s
        zd = W * (-self.A * s + self.B * c)
        xc = self.xc0 + self.vc0 * t + 0.5 * self.G / MT * t * t
        vc = self.vc0 + self.G / MT * t
        return np.array([xc - M2 / MT * z, xc + M1 / MT * z, vc - M2 / MT * zd, vc + M1 / MT * zd])

    def v1(self, t):
        c, s = math.cos(W * t), math.sin(W * t)
        zd = W * (-self.A * s + self.B * c)
        return self.vc0 + self.G / MT * t - M2 / MT * zd

    def extrema(self, T):
        """zeros of a1(t) = G/MT + (M2/MT) W^2 (A cos + B sin) in (0, T)."""
        c = self.G / MT
        R = M2 / MT * W * W * math.hypot(self.A, self.B)
        if R <= abs(c):
            return []
        phi = math.atan2(self.B, self.A)
        th = math.acos(-c / R)
        out = []
        for base in (th, -th):
            # W t - phi = base + 2 pi n
            n0 = math.floor((phi - base) / (2 * math.pi)) - 1
            n = n0
            while True:
                t = (base + 2 * math.pi * n + phi) / W
                if t >= T:
                    break
                if t > 0:
                    out.append(t)
                n += 1
        return sorted(out)

    def first_zero(self, T, s):
        """first t in (0, T] where s*v1 goes from > 0 to <= 0 (mass 1 moving in direction s
        comes to rest), or None.  v1 is monotone between the analytic extrema, so each piece
        holds at most one zero.  A segment that starts at v1 = 0 (break-away / reversal) is
        first required to depart (s*v1 > 1e-13); with fs = fc the break-away acceleration is 0
        and v1 ~ t^2, so rounding-level sign flips right after the start are not events."""
        g = lambda t: s * self.v1(t)
        pts = [0.0] + [e for e in self.extrema(T) if e < T] + [T]
        departed = abs(self.v1(0.0)) >= 1e-13
        for i in range(len(pts) - 1):
            a, b = pts[i], pts[i + 1]
            if b <= a:
                continue
            ga, gb = g(a), g(b)
            if ga > 0 and gb <= 0 and (departed or ga > 1e-13 or i > 0):
                if gb == 0.0:
                    return b
                return brentq(g, a, b, xtol=1e-15, rtol=1e-15, maxiter=200)
            if gb > 1e-13:
                departed = True
        return None


# ---------------------------------------------------------------- stuck segment (closed form)
class Stick:
    def __init__(self, x, u):
        x1, x2, v1, v2 = x
        self.x1 = x1
        self.u = u
        self.z0 = x2 - x1
        self.zd0 = v2

    def state(self, t):
        c, s = math.cos(WS * t), math.sin(WS * t)
        z = self.z0 * c + self.zd0 / WS * s
        zd = -self.z0 * WS * s + self.zd0 * c
        return np.array([self.x1, self.x1 + z, 0.0, zd])

    def F(self, t):
        c, s = math.cos(WS * t), math.sin(WS * t)
        return self.u + K * (self.z0 * c + self.zd0 / WS * s)

    def breakaway(self, T, fs):
        """first t in [0, T] with |F| = fs crossing outward; returns (t, sign) or None."""
        R = math.hypot(self.z0, self.zd0 / WS) * K
        phi = math.atan2(self.zd0 / WS, self.z0)
        best = None
        for sgn in (1.0, -1.0):
            target = sgn * fs - self.u          # K z = target ; K z = R cos(WS t - phi)
            if R <= abs(target) or R == 0:
                continue
            th = math.acos(target / R)
            for base in (th, -th):
                n = math.floor((phi - base) / (2 * math.pi)) - 1
                while True:
                    t = (base + 2 * math.pi * n + phi) / WS
                    if t > T:
                        break
                    if t >= -1e-15:
                        # outward crossing: d(K z)/dt has sign sgn ; dz/dt ~ -R sin(WS t - phi)
                        dz = -R * math.sin(WS * t - phi)
                        if dz * sgn > 0 and (best is None or t < best[0]):
                            best = (max(t, 0.0), sgn)
                    n += 1
        return best


# ---------------------------------------------------------------- hybrid simulation
def simulate(p, fs, tail=0.0, record=False):
    t1, t2, t3, tf = p
    sw = [t1, t2, t3]
    us = [U, -U, U, -U]
    x = np.zeros(4)
    t = 0.0
    k_in = 0                     # index of current input interval
    u = us[0]
    ev = []                      # (time, kind, info)
    stuck_iv = []
    neg_slide = []               # (start, end) of sliding segments with s = -1
    F = u + K * (x[1] - x[0])
    if abs(F) > fs:
        mode, s = 'slide', (1.0 if F > 0 else -1.0)
    else:
        mode, s, st0 = 'stick', 0.0, 0.0
    guard = 0
    while t < tf:
        guard += 1
        if guard > 1000:
            raise RuntimeError('too many events')
        tb = min(sw[k_in], tf) if k_in < 3 else tf
        if tb < t:
            tb = t
        T = tb - t
        if mode == 'slide':
            seg = Slide(x, u, s)
            tz = seg.first_zero(T, s) if T > 0 else None
            if tz is not None and t + tz >= tf - tail:
                tz = None
            if tz is not None and tz < T:
                seg_start = t
                x = seg.state(tz)
                t = t + tz
                if s < 0:
                    neg_slide.append((seg_start, t))
                x[2] = 0.0
                F = u + K * (x[1] - x[0])
                if abs(F) > fs:
                    snew = 1.0 if F > 0 else -1.0
                    ev.append((t, 'reversal' if snew != s else 'zero-continue', F))
                    s = snew
                else:
                    ev.append((t, 'stick', F))
                    mode, st0 = 'stick', t
                continue
            seg_start = t
            x = seg.state(T)
            t = tb
            if s < 0 and T > 0:
                neg_slide.append((seg_start, t))
        else:
            seg = Stick(x, u)
            br = seg.breakaway(T, fs) if T > 0 else None
            if br is not None and br[0] < T:
                x = seg.state(br[0])
                t = t + br[0]
                s = br[1]
                mode = 'slide'
                stuck_iv.append((st0, t))
                ev.append((t, 'breakaway', s))
                continue
            x = seg.state(T)
            t = tb
        # reached input boundary tb
        if t >= tf:
            break
        k_in += 1
        u = us[k_in]
        if mode == 'stick':
            F = u + K * (x[1] - x[0])
            if abs(F) > fs:
                s = 1.0 if F > 0 else -1.0
                stuck_iv.append((st0, t))
                ev.append((t, 'breakaway@switch', s))
                mode = 'slide'
    if mode == 'stick':
        stuck_iv.append((st0, tf))
    if record:
        return x, dict(events=ev, stuck=stuck_iv, neg=neg_slide, final_mode=mode)
    return x


# ---------------------------------------------------------------- independent check: solve_ivp
def simulate_ivp(p, fs, rtol=1e-12, atol=1e-13):
    """Same hybrid rules, integrated numerically (DOP853 + terminal events).  Used only to
    cross-check the closed-form simulator on the reported solutions."""
    from scipy.integrate import solve_ivp
    t1, t2, t3, tf = p
    bnd = [0.0, t1, t2, t3, tf]
    us = [U, -U, U, -U]
    y = np.zeros(4)
    F = us[0]
    mode, s = ('slide', np.sign(F)) if abs(F) > fs else ('stick', 0.0)
    ev = []
    for i in range(4):
        u = us[i]
        t, tb = bnd[i], bnd[i + 1]
        if mode == 'stick' and i > 0:
            F = u + K * (y[1] - y[0])
            if abs(F) > fs:
                mode, s = 'slide', np.sign(F)
                ev.append((t, 'breakaway@switch'))
        while t < tb - 1e-15:
            if mode == 'slide':
                def rhs(_, Y, s=s):
                    return [Y[2], Y[3], (u + K * (Y[1] - Y[0]) - FC * s) / M1, K * (Y[0] - Y[1]) / M2]
                def g(_, Y, s=s):
                    return Y[2] * s
                g.terminal, g.direction = True, -1
            else:
                x1 = y[0]
                def rhs(_, Y):
                    return [0.0, Y[3], 0.0, K * (Y[0] - Y[1]) / M2]
                def g(_, Y):
                    return fs - abs(u + K * (Y[1] - Y[0]))
                g.terminal, g.direction = True, -1
            sol = solve_ivp(rhs, (t, tb), y, method='DOP853', rtol=rtol, atol=atol, events=g)
            if sol.status == 1 and sol.t_events[0][0] < tb - 1e-12:
                te = sol.t_events[0][0]
                y = sol.y_events[0][0].copy()
                t = te
                if mode == 'slide':
                    y[2] = 0.0
                    F = u + K * (y[1] - y[0])
                    if abs(F) > fs:
                        snew = np.sign(F)
                        ev.append((te, 'reversal' if snew != s else 'zero-continue'))
                        s = snew
                    else:
                        ev.append((te, 'stick'))
                        mode = 'stick'
                else:
                    F = u + K * (y[1] - y[0])
                    mode, s = 'slide', np.sign(F)
                    ev.append((te, 'breakaway'))
            else:
                y = sol.y[:, -1].copy()
                t = tb
    return y, ev


def residual(p, d, fs, tail):
    p = np.asarray(p, float)
    x = simulate(p, fs, tail=tail)
    return x - np.array([d, d, 0.0, 0.0])


def solve(d, fs, guess):
    best = None
    for method, opts in (('hybr', dict(xtol=1e-14, maxfev=4000)),
                         ('lm', dict(xtol=1e-15, ftol=1e-15, maxiter=4000))):
        try:
            sol = root(residual, guess, args=(d, fs, 1e-7), method=method, options=opts)
        except Exception:
            continue
        p = sol.x
        if not (0 < p[0] < p[1] < p[2] < p[3]):
            continue
        r = np.max(np.abs(residual(p, d, fs, 0.0)))
        if best is None or r < best[1]:
            best = (p, r)
        if r < 1e-10:
            return p, r
    if best is None:
        return None, np.inf
    return best


def track(d0, p0, dirn, reg, fs, dstop, hmax=1e-3, hmin=1e-8):
    """follow the solution branch of region `reg` from d0 in direction dirn until it ends
    (no solution of that region found by continuation with step >= hmin).  Returns (d_end, path)."""
    d, p = d0, np.asarray(p0, float)
    path = [(d, p)]
    h = hmax
    while h >= hmin:
        dn = d + dirn * h
        if (dn - dstop) * dirn > 0:
            break
        if len(path) >= 2:
            (dA, pA), (dB, pB) = path[-2], path[-1]
            g = pB + (pB - pA) * (dn - dB) / (dB - dA)
        else:
            g = p
        pn, r = solve(dn, fs, g)
        if pn is None or r > 1e-10 or classify(pn, fs)[0] != reg:
            pn, r = solve(dn, fs, p)
        if pn is not None and r < 1e-10 and classify(pn, fs)[0] == reg:
            d, p = dn, pn
            path.append((d, p))
            h = min(h * 1.5, hmax)
        else:
            h /= 2
    return d, path


def classify(p, fs):
    tf = p[3]
    x, info = simulate(p, fs, record=True)
    ev = [e for e in info['events'] if EDGE < e[0] < tf - EDGE]
    stuck = [(a, b) for a, b in info['stuck']
             if b - a > EDGE and a < tf - EDGE and b > EDGE]
    neg = [(a, b) for a, b in info['neg'] if b - a > EDGE]
    rev = any(e[1] == 'reversal' for e in ev) or len(neg) > 0
    if rev and not stuck:
        reg = 'I'
    elif rev and stuck:
        reg = 'II'
    elif stuck:
        reg = 'III'
    else:
        reg = 'IV'
    return reg, ev, stuck, neg, info


def fmt_events(ev):
    return ', '.join('%s@%.6f(F=%+.4f)' % (k, t, F) if 'break' not in k else '%s@%.6f' % (k, t)
                     for t, k, F in ev)


def run(fs, out):
    P = lambda *a: print(*a, file=out, flush=True)
    P('=' * 100)
    P('fs = %.3f  (fc = %.3f)' % (fs, FC))
    P('=' * 100)
    guess = np.array([1.8164, 3.1498, 4.4047, 5.2298])
    d = 1.0
    p, r = solve(d, fs, guess)
    assert p is not None and r < 1e-10, (p, r)
    sols = [(d, p, r)]
    h = 0.05
    dmax = 14.0
    fails = []
    while d < dmax - 1e-12:
        dn = min(d + h, dmax)
        if len(sols) >= 2:
            (da, pa, _), (db, pb, _) = sols[-2], sols[-1]
            g = pb + (pb - pa) * (dn - db) / (db - da)
        else:
            g = sols[-1][1]
        pn, rn = solve(dn, fs, g)
        if pn is None or rn > 1e-10:
            pn, rn = solve(dn, fs, sols[-1][1])
        if pn is None or rn > 1e-10:
            fails.append((dn, rn))
            h /= 2
            if h < 1e-4:
                P('CONTINUATION FAILED at d = %.6f' % dn)
                break
            continue
        d = dn
        sols.append((d, pn, rn))
        # restore the step on grid points
        if h < 0.05:
            h = min(0.05, h * 2)
    if fails:
        P('continuation step failures (d tried, residual): ' +
          ', '.join('%.4f:%.1e' % f for f in fails))
    regs = [classify(p, fs)[0] for _, p, _ in sols]
    maxres = max(r for _, _, r in sols)
    P('solved %d points d = %.3f .. %.3f, max final residual %.2e' % (len(sols), sols[0][0], sols[-1][0], maxres))
    # boundaries
    P('\nRegion sequence along the grid:')
    runs = []
    for (d_, p_, _), rg in zip(sols, regs):
        if runs and runs[-1][0] == rg:
            runs[-1][2] = d_
        else:
            runs.append([rg, d_, d_])
    for rg, a, b in runs:
        P('   %-4s d in [%.4f, %.4f]' % (rg, a, b))
    P('\nBoundaries.  For every region change between grid points: (a) bisection in d to 1e-5,'
      '\n  each midpoint solved from the bracketing solution; (b) because with fs > fc the map'
      '\n  (t1,t2,t3,tf) -> final state is DISCONTINUOUS where the force at a v1 zero equals fs'
      '\n  (reversal starts with a finite acceleration (|F|-fc)/m1), each region is also tracked'
      '\n  as its own branch (steps <= 1e-3, halved down to 1e-8) until it stops existing:'
      '\n  coincident limits = continuous boundary; limit_left < limit_right = GAP (no'
      '\n  solution of either branch); limit_left > limit_right = OVERLAP (two solutions).')
    bounds = []
    for i in range(len(sols) - 1):
        if regs[i] == regs[i + 1]:
            continue
        (da, pa, _), (db, pb, _) = sols[i], sols[i + 1]
        ra, rb = regs[i], regs[i + 1]
        da0, pa0, db0, pb0 = da, pa, db, pb
        ok = True
        while db - da > 1e-5:
            dm = 0.5 * (da + db)
            g = pa + (pb - pa) * (dm - da) / (db - da)
            pm, rm = solve(dm, fs, g)
            if pm is None or rm > 1e-10:
                pm, rm = solve(dm, fs, pa)
            if pm is None or rm > 1e-10:
                pm, rm = solve(dm, fs, pb)
            if pm is None or rm > 1e-10:
                P('   bisection: no solution found at d = %.6f (best res %.1e)' % (dm, rm))
                ok = False
                break
            rgm = classify(pm, fs)[0]
            if rgm == ra:
                da, pa = dm, pm
            elif rgm == rb:
                db, pb = dm, pm
            else:
                P('   third region %s at d = %.6f between %s and %s' % (rgm, dm, ra, rb))
                db, pb, rb = dm, pm, rgm
        bd = 0.5 * (da + db)
        P('\n   %s -> %s : bisection d = %.5f  (bracket [%.6f, %.6f])%s' % (
            ra, rb, bd, da, db, '' if ok else '  INCOMPLETE: no solution in the bracket'))
        for dd, pp in ((da, pa), (db, pb)):
            rg, ev, st, ng, _ = classify(pp, fs)
            P('      d=%.6f %-3s t=(%.6f, %.6f, %.6f, %.6f) events: %s; stuck: %s' % (
                dd, rg, *pp, fmt_events(ev), ', '.join('[%.5f,%.5f]' % s for s in st) or '-'))
        # branch tracking
        LA, pathA = track(da0, pa0, +1, ra, fs, db0 + 0.1)
        LB, pathB = track(db0, pb0, -1, rb, fs, da0 - 0.1)
        P('      branch %-3s exists up to   d = %.7f  (tf = %.7f)' % (ra, LA, pathA[-1][1][3]))
        P('      branch %-3s exists down to d = %.7f  (tf = %.7f)' % (rb, LB, pathB[-1][1][3]))
        for nm, path in ((ra, pathA), (rb, pathB)):
            rg, ev, st, ng, _ = classify(path[-1][1], fs)
            P('        end of %-3s branch: t=(%.7f, %.7f, %.7f, %.7f) events: %s' % (
                nm, *path[-1][1], fmt_events(ev)))
        if abs(LA - LB) < 2e-5:
            kind = 'continuous'
            P('      => continuous boundary %s -> %s at d = %.5f' % (ra, rb, 0.5 * (LA + LB)))
        elif LA < LB:
            kind = 'gap'
            P('      => GAP (%.5f, %.5f), width %.2e: neither branch has a rest-to-rest solution' % (LA, LB, LB - LA))
            dm = 0.5 * (LA + LB)
            rng = np.random.default_rng(1)
            found = []
            for trial in range(300):
                base = pathA[-1][1] if trial % 2 == 0 else pathB[-1][1]
                g = base + rng.normal(0, 0.3 if trial < 200 else 1.0, 4)
                g = np.sort(np.abs(g))
                try:
                    pm, rm = solve(dm, fs, g)
                except Exception:
                    continue
                if pm is not None and rm < 1e-10 and not any(np.allclose(pm, q, atol=1e-6) for q in found):
                    found.append(pm)
            P('      multi-start search at d = %.6f (300 starts around both branch ends): %d solution(s)' % (dm, len(found)))
            for q in found:
                rg, ev, st, ng, _ = classify(q, fs)
                P('        %-3s t=(%.6f, %.6f, %.6f, %.6f) events: %s' % (rg, *q, fmt_events(ev)))
        else:
            kind = 'overlap'
            P('      => OVERLAP [%.5f, %.5f], width %.2e: both %s and %s solutions exist' % (LB, LA, LA - LB, ra, rb))
            for dq in np.linspace(LB, LA, 5):
                qa = min(pathA, key=lambda e: abs(e[0] - dq))[1]
                qb = min(pathB, key=lambda e: abs(e[0] - dq))[1]
                sa, ra_ = solve(dq, fs, qa)
                sb, rb_ = solve(dq, fs, qb)
                ga = classify(sa, fs)[0] if sa is not None and ra_ < 1e-10 else None
                gb = classify(sb, fs)[0] if sb is not None and rb_ < 1e-10 else None
                P('        d=%.6f  tf(%s)=%s  tf(%s)=%s' % (
                    dq, ra, '%.7f' % sa[3] if ga == ra else 'n/a', rb, '%.7f' % sb[3] if gb == rb else 'n/a'))
        bounds.append((ra, rb, bd, LA, LB, kind))
    # event-sequence (sub-structure) along the grid
    P('\nEvent sequence (sub-structure) along the grid:')
    runs = []
    for d_, p_, _ in sols:
        rg, ev, st, ng, _ = classify(p_, fs)
        sig = rg + ': ' + (' > '.join(e[1] for e in ev) or 'no events')
        if runs and runs[-1][0] == sig:
            runs[-1][2] = d_
        else:
            runs.append([sig, d_, d_])
    for sig, a, b in runs:
        P('   d in [%.3f, %.3f]  %s' % (a, b, sig))
    # table
    P('\nTable (d, region, t1, t2, t3, tf, final residual closed-form / solve_ivp re-simulation):')
    for dq in (1.0, 3.0, 4.0, 4.5, 5.0, 8.0, 11.5, 12.0, 14.0):
        j = min(range(len(sols)), key=lambda i: abs(sols[i][0] - dq))
        if abs(sols[j][0] - dq) > 1e-9:
            p, r = solve(dq, fs, sols[j][1])
        else:
            p, r = sols[j][1], sols[j][2]
        rg, ev, st, ng, info = classify(p, fs)
        yi, evi = simulate_ivp(p, fs)
        ri = np.max(np.abs(yi - np.array([dq, dq, 0, 0])))
        P('  d=%5.2f %-3s t1=%.6f t2=%.6f t3=%.6f tf=%.6f res=%.1e ivp_res=%.1e' % (dq, rg, *p, r, ri))
        P('           events: %s' % (fmt_events(ev) or '-'))
        P('           stuck : %s   negative-velocity sliding: %s' % (
            ', '.join('[%.6f, %.6f]' % s for s in st) or '-',
            ', '.join('[%.6f, %.6f]' % s for s in ng) or '-'))
    P('\nSUMMARY fs = %.3f:' % fs)
    for ra, rb, bd, LA, LB, kind in bounds:
        if kind == 'continuous':
            P('   %-3s -> %-3s continuous at d = %.5f' % (ra, rb, 0.5 * (LA + LB)))
        elif kind == 'gap':
            P('   %-3s -> %-3s GAP: %s ends at d = %.5f, %s starts at d = %.5f (no solution between)' % (ra, rb, ra, LA, rb, LB))
        else:
            P('   %-3s -> %-3s OVERLAP: %s starts at d = %.5f, %s ends at d = %.5f (two solutions between)' % (ra, rb, rb, LB, ra, LA))
    # full grid dump (compact)
    P('\nFull grid (d, region, t1, t2, t3, tf, residual):')
    for (d_, p_, r_), rg in zip(sols, regs):
        if abs(round(d_ / 0.25) * 0.25 - d_) < 1e-9:
            P('  %6.3f %-3s %.6f %.6f %.6f %.6f %.1e' % (d_, rg, *p_, r_))
    return bounds, sols


def main():
    out = sys.stdout
    fss = [float(a) for a in sys.argv[1:]] or [0.4, 0.6]
    # sanity check at the known point (eq. 35)
    p0 = np.array([1.8164, 3.1498, 4.4047, 5.2298])
    x, info = simulate(p0, 0.4, record=True)
    print('eq.(35) guess, fs=0.4: final state', np.round(x, 5), 'events', fmt_events(info['events']), file=out)
    for fs in fss:
        run(fs, out)


if __name__ == '__main__':
    main()
