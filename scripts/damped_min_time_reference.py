#!/usr/bin/env python3
"""Independent reference for the minimum-time manoeuvre of a linear chain, any number of switches.

Masses joined by springs and dampers, input |u| <= U on one of them, no friction (or a
constant bias of the net input, as friction is while the pushed mass slides forwards), rest
to rest over d. With damping, or with three or more masses, the optimal bang-bang input need
not have the 2p - 1 switches of the solver's multi-start, so this script does not assume a
number:

1. Direct transcription: the input piecewise constant on N intervals of [0, T], the final
   state x(T) = sum_i e^{A (T - t_i)} Gamma u_i, and a feasibility linear programme
   |u_i| <= U, x(T) = (d, d, 0, 0) (scipy's HiGHS); bisection on T gives the minimum time to
   O(T / N), and the sign changes of the LP's input give the number of switches and their
   approximate instants.
2. Exact refinement: with that structure, Newton's method (numpy, finite-difference
   Jacobian) on the Pontryagin conditions of the linear problem: unknowns the switch times
   t_1 < .. < t_n, T and the costate direction eta (normalised by eta . x_d = 1); equations
   the final state (2p), the switching function eta . e^{A (T - t_j)} B = 0 at every switch
   (n) and the normalisation (1): n + 2p + 1 of each. The matrix exponential is scipy's.

It shares no code with the Rust solver (src/reachable.rs minimises the support function of
the reachable set instead). Needs numpy and scipy (`pip install numpy scipy`).

Run:  python3 scripts/damped_min_time_reference.py
"""
import numpy as np
from scipy.linalg import expm
from scipy.optimize import linprog


def chain(m, k, c, pushed):
    """A and B of the chain (masses m, springs k, dampers c, mass `pushed` 1-based)."""
    p = len(m)
    a = np.zeros((2 * p, 2 * p))
    a[:p, p:] = np.eye(p)
    kk = np.zeros((p, p))
    cc = np.zeros((p, p))
    for i in range(p - 1):
        for mat, v in ((kk, k[i]), (cc, c[i])):
            mat[i, i] += v
            mat[i + 1, i + 1] += v
            mat[i, i + 1] -= v
            mat[i + 1, i] -= v
    minv = np.diag(1 / np.array(m))
    a[p:, :p] = -minv @ kk
    a[p:, p:] = -minv @ cc
    b = np.zeros(2 * p)
    b[p + pushed - 1] = 1 / m[pushed - 1]
    return a, b


def lp_feasible(a, b, umax, target, t, n, bias=0.0):
    dim = len(b)
    h = t / n
    big = np.zeros((dim + 1, dim + 1))
    big[:dim, :dim] = a * h
    big[:dim, dim] = b * h
    e = expm(big)
    phi, gamma = e[:dim, :dim], e[:dim, dim]
    cols = [None] * n
    p = np.eye(dim)
    for i in reversed(range(n)):
        cols[i] = p @ gamma
        p = p @ phi
    # the net input is u - bias: sum_i col_i (u_i - bias) = target
    aeq = np.array(cols).T
    res = linprog(np.zeros(n), A_eq=aeq, b_eq=target + bias * aeq.sum(axis=1), bounds=[(-umax, umax)] * n, method="highs")
    return res.status == 0, res.x


def lp_minimum_time(a, b, umax, target, n, lo, hi, bias=0.0):
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        if lp_feasible(a, b, umax, target, mid, n, bias)[0]:
            hi = mid
        else:
            lo = mid
    u = lp_feasible(a, b, umax, target, hi, n, bias)[1]
    h = hi / n
    switches = [i * h for i in range(1, n) if u[i] * u[i - 1] < 0 and abs(u[i] - u[i - 1]) > umax]
    return hi, switches


def final_state(a, b, umax, switches, t, bias=0.0):
    dim = len(b)
    x = np.zeros(dim)
    prev, level = 0.0, umax
    for s in list(switches) + [t]:
        big = np.zeros((dim + 1, dim + 1))
        big[:dim, :dim] = a * (s - prev)
        big[:dim, dim] = b * (s - prev) * (level - bias)
        e = expm(big)
        x = e[:dim, :dim] @ x + e[:dim, dim]
        prev, level = s, -level
    return x


def refine(a, b, umax, target, switches, t, bias=0.0):
    n = len(switches)
    dim = len(b)

    def residual(z):
        sw, tf, eta = z[:n], z[n], z[n + 1:]
        r = list(final_state(a, b, umax, sw, tf, bias) - target)
        r += [eta @ expm(a * (tf - s)) @ b for s in sw]
        r.append(eta @ target - 1.0)
        return np.array(r)

    # eta from the LP structure: least squares on the switching and normalisation conditions.
    rows = [expm(a * (t - s)) @ b for s in switches] + [target]
    rhs = [0.0] * n + [1.0]
    eta = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
    z = np.concatenate([switches, [t], eta])
    for _ in range(50):
        r = residual(z)
        if np.max(np.abs(r)) < 1e-13:
            break
        jac = np.zeros((len(r), len(z)))
        for j in range(len(z)):
            dz = np.zeros(len(z))
            dz[j] = 1e-7 * max(1.0, abs(z[j]))
            jac[:, j] = (residual(z + dz) - residual(z - dz)) / (2 * dz[j])
        z = z - np.linalg.solve(jac, r)
    return z[:n], z[n], np.max(np.abs(residual(z)))


def case(label, m, k, c, pushed, umax, d, bracket, n=1200, bias=0.0):
    """Minimum time of one chain, rest to rest over d: the LP's structure, then Newton."""
    a, b = chain(m, k, c, pushed)
    target = np.array([d] * len(m) + [0.0] * len(m))
    t_lp, sw_lp = lp_minimum_time(a, b, umax, target, n, bracket[0], bracket[1], bias)
    sw, t, err = refine(a, b, umax, target, np.array(sw_lp), t_lp, bias)
    print(f"{label}: LP (N = {n}) T = {t_lp:.5f}, {len(sw_lp)} switches; refined T = {t:.15f}")
    print("  switches", ", ".join(f"{s:.15f}" for s in sw), f"(residual {err:.1e})")


def main():
    # The chain where the Rust solver's continuation in damping used to end at a fold: the
    # second mass pushed; the damping of the test in src/reachable.rs.
    m, k = [0.4850768915175451, 2.9981420702426074], [3.0281845461718366]
    for c in [0.1654, 0.3308]:
        case(f"c = {c}", m, k, [c], 2, 0.386342351059731, 12.964333888738572, (5.0, 60.0))
    # With friction f_c, while the pushed mass slides forwards throughout the plant is linear
    # with the net input u - f_c: the friction-biased profile (the paper's region IV). A damped
    # chain where that profile has five switches (the Rust solver's test
    # `a_damped_chain_whose_optimum_has_five_switches_is_solved_cold_and_along_a_damping_path`
    # checks that the pushed mass never stops on it).
    fc = 0.2298631475359733
    case(f"biased by f_c = {fc}", [0.720218414904853, 1.5391316836269335], [2.4185831969151836], [0.3465301517298062], 2,
         0.47471138780681654, 8.796777392188359, (5.0, 60.0), bias=fc)
    # A long damped manoeuvre (U barely above f_c): the first arc lasts 261 s, over which the
    # damped mode's costate component grows by e^21 forwards (the Rust solver's test
    # `a_long_damped_manoeuvre_is_certified_to_its_end`; its costate is walked backwards).
    fc = 0.1676918152431042
    case(f"long, biased by f_c = {fc}", [4.13229430116621, 2.359026580615645], [2.455634675055992], [0.24221206687718377], 1,
         0.17044718929131694, 14.643088466870998, (200.0, 300.0), n=2400, bias=fc)
    # Undamped, three masses: the solver's multi-start Newton on five switches (2p - 1) found
    # 8.043 here, an extremal but not the optimum, which has seven switches.
    case("three masses", [0.4520127324123644, 3.24032584451719, 0.9791268134389436], [3.8466746731134425] * 2, [0.0, 0.0], 3,
         0.8209015705742091, 1.2199436348539794, (2.0, 12.0))


if __name__ == "__main__":
    main()
