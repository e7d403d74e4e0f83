#!/usr/bin/env python3
"""Independent reference for the frictionless robust time-optimal profile (no dependencies).

Two undamped masses m1 = 1, m2 = 2 joined by k = 1, input |u| <= U = 1 on mass 1, no friction,
rest-to-rest displacement d. A bang-bang input starting at +U with switches T1..T5 and final
time tf is the step response of the time-delay filter (TDF)

    G(s) = 1 - 2 e^{-s T1} + 2 e^{-s T2} - 2 e^{-s T3} + 2 e^{-s T4} - 2 e^{-s T5} + e^{-s tf}

(times U). The robust time-optimal profile of the TDF literature (Singh and Vadali 1994,
Liu and Wie 1992) places zeros of G at s = 0 (rigid body; G(0) = 0 holds by the alternating
amplitudes) and *double* zeros at the flexible poles s = +-i w, w = sqrt(k (1/m1 + 1/m2)):

    rigid velocity:  sum_j a_j (tf - t_j)            = 0
    rigid position:  U/M sum_j a_j (tf - t_j)^2 / 2  = d          (M = m1 + m2)
    G(i w) = 0        (2 real equations)
    G'(i w) = 0       (2 real equations: -sum_j a_j t_j e^{-i w t_j} = 0)

Six equations in six unknowns, solved here by Newton's method with a central-difference
Jacobian (plain Python floats and complex numbers) from a grid of antisymmetric starting
guesses (T3 = tf/2, T4 = tf - T2, T5 = tf - T1); the fastest admissible root (0 < T1 < ... < T5
< tf) is printed to 15 digits. This shares no code with the Rust solver, which solves the
same manoeuvre by Newton on the exact simulation and on the analytic sensitivity dx/dr of
the final state to a common scale r of the springs (src/robust/mod.rs).

Run:  python3 scripts/robust_tdf_reference.py [d]
"""
import cmath
import math
import sys

M1, M2, K, U = 1.0, 2.0, 1.0, 1.0
W = math.sqrt(K * (1.0 / M1 + 1.0 / M2))
MT = M1 + M2


def residual(th, d):
    sw, tf = th[:-1], th[-1]
    times = [0.0] + sw + [tf]
    amps = [1.0] + [2.0 * (-1) ** (i + 1) for i in range(len(sw))] + [1.0 if len(sw) % 2 == 1 else -1.0]
    vel = sum(a * (tf - t) for a, t in zip(amps, times))
    pos = U / MT * sum(a * (tf - t) ** 2 / 2.0 for a, t in zip(amps, times)) - d
    g = sum(a * cmath.exp(-1j * W * t) for a, t in zip(amps, times))
    dg = sum(-a * t * cmath.exp(-1j * W * t) for a, t in zip(amps, times))
    return [vel, pos, g.real, g.imag, dg.real, dg.imag]


def solve_linear(a, b):
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(m[r][c]))
        if abs(m[piv][c]) < 1e-300:
            raise ZeroDivisionError
        m[c], m[piv] = m[piv], m[c]
        for r in range(n):
            if r != c:
                f = m[r][c] / m[c][c]
                m[r] = [x - f * y for x, y in zip(m[r], m[c])]
    return [m[i][n] / m[i][i] for i in range(n)]


def newton(th, d, iters=60):
    for _ in range(iters):
        r = residual(th, d)
        if max(abs(x) for x in r) < 1e-14:
            return th
        h = 1e-7
        cols = []
        for k in range(len(th)):
            tp, tm = th[:], th[:]
            tp[k] += h
            tm[k] -= h
            rp, rm = residual(tp, d), residual(tm, d)
            cols.append([(p - q) / (2 * h) for p, q in zip(rp, rm)])
        jac = [[cols[k][i] for k in range(len(th))] for i in range(len(r))]
        try:
            step = solve_linear(jac, [-x for x in r])
        except ZeroDivisionError:
            return None
        alpha = 1.0
        n0 = max(abs(x) for x in r)
        while alpha > 1e-4:
            trial = [t + alpha * s for t, s in zip(th, step)]
            if max(abs(x) for x in residual(trial, d)) < n0:
                th = trial
                break
            alpha /= 2
        else:
            return None
    return th if max(abs(x) for x in residual(th, d)) < 1e-12 else None


def admissible(th):
    return th[0] > 0 and all(a < b for a, b in zip(th, th[1:]))


def main():
    d = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
    best = None
    for ia in range(1, 12):
        for ib in range(ia + 1, 24):
            a, b = ia / 48.0, ib / 48.0
            if b >= 0.5:
                continue
            for tf in [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0]:
                th = [a * tf, b * tf, 0.5 * tf, (1 - b) * tf, (1 - a) * tf, tf]
                sol = newton(th, d)
                if sol and admissible(sol) and (best is None or sol[-1] < best[-1] - 1e-12):
                    best = sol
    if best is None:
        print("no admissible root found")
        return 1
    print("switches", " ".join(f"{t:.15f}" for t in best[:-1]))
    print("final_time", f"{best[-1]:.15f}")
    print("max residual", max(abs(x) for x in residual(best, d)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
