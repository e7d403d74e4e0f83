//! The frictionless time-optimal rest-to-rest solution of the same chain (`f_c = 0`), the
//! starting point of the friction continuation and the "friction ignored" case of Figure 5.
//!
//! Unknowns are the `2p - 1` switch times of a bang-bang input starting at `+U` and the final
//! time. For the undamped chain the optimum is symmetric about `t_f / 2`; its time-delay filter
//! (eq. (9) with `f_c = 0`) multiplied by `e^{s t_f / 2}` is real at `s = i omega`, which reduces
//! the pole-cancellation conditions (11)-(12) to one equation per mode,
//! `cos(omega t_f / 2) + 2 sum_i (-1)^i cos(omega tau_i) + (-1)^p = 0` with
//! `tau_i = t_f / 2 - T_i`, and the displacement (eq. (13), the rigid-body second moment) to
//! `d = U / (2M) [t_f^2 + sum_i 2 (-1)^i (t_f^2 / 2 + 2 tau_i^2) + (-1)^p t_f^2 / 2]`.
//! For two masses this is solved in closed form for `tau(t_f)` and a scalar root search in
//! `t_f`. Every other chain (damped, or three masses and more) gets its optimum, with as many
//! switches as it has, from the support function of its reachable set ([`crate::reachable`]);
//! only where that fails, from multi-start Newton on the symmetric conditions with damping
//! brought in by continuation (which assumes `2p - 1` switches and can stop at an extremal
//! that is not the optimum, or at a fold). Either is then polished by Newton on the exact
//! final state.

use nalgebra::{DMatrix, DVector};

use crate::error::SolveError;
use crate::model::{System, MAX_MASSES};
use crate::newton::{forward_jacobian, newton};
use crate::propagation::augmented_exp;

/// Final state of the linear plant (no friction) under a bang-bang input, and optionally the
/// exact Jacobian with respect to `theta = [T_1 .. T_n, t_f]`:
/// `dx_f/dT_i = e^{A (t_f - T_i)} B (u_{i-1} - u_i)` and `dx_f/dt_f = A x_f + B u_n`.
pub fn linear_final_state(system: &System, theta: &[f64], with_jacobian: bool) -> (DVector<f64>, Option<DMatrix<f64>>) {
    biased_final_state(system, theta, 0.0, with_jacobian)
}

/// [`linear_final_state`] with the net input `u - bias` (the plant with friction while the
/// actuated mass slides forwards throughout, `bias = f_c`).
pub fn biased_final_state(system: &System, theta: &[f64], bias: f64, with_jacobian: bool) -> (DVector<f64>, Option<DMatrix<f64>>) {
    match Modes::new(system) {
        Some(modes) => modes.final_state(system, theta, bias, with_jacobian),
        None => expm_final_state(system, theta, bias, with_jacobian),
    }
}

/// [`biased_final_state`] by matrix exponentials (any chain, damped or not).
fn expm_final_state(system: &System, theta: &[f64], bias: f64, with_jacobian: bool) -> (DVector<f64>, Option<DMatrix<f64>>) {
    let n = theta.len() - 1;
    let (a, b, umax) = (system.a(), system.b(), system.u_max());
    let level = |i: usize| if i % 2 == 0 { umax - bias } else { -umax - bias };
    let mut x = DVector::zeros(system.dim());
    let mut phis = Vec::with_capacity(n + 1);
    let mut prev = 0.0;
    for (i, &t) in theta.iter().enumerate() {
        let (phi, gb) = augmented_exp(a, b, t - prev);
        x = &phi * x + gb * level(i);
        phis.push(phi);
        prev = t;
    }
    if !with_jacobian {
        return (x, None);
    }
    let mut j = DMatrix::zeros(system.dim(), n + 1);
    j.set_column(n, &(a * &x + b * level(n)));
    let mut p = DMatrix::identity(system.dim(), system.dim());
    for i in (1..=n).rev() {
        p = &p * &phis[i];
        j.set_column(i - 1, &(&p * b * (level(i - 1) - level(i))));
    }
    (x, Some(j))
}

/// The modes of an undamped chain: `M^{-1/2} K M^{-1/2} = Q diag(omega^2) Q^T`, so that in the
/// coordinates `eta = Q^T M^{1/2} q` every mode is `eta'' = -omega^2 eta + b u` with
/// `b = Q^T M^{-1/2} e_s`, and the flow over `tau` is closed-form (`cos`, `sin(omega tau) /
/// omega`, `2 sin^2(omega tau / 2) / omega^2`; the rigid mode `omega = 0` gives `1, tau,
/// tau^2 / 2`): O(p) per segment instead of a matrix exponential.
struct Modes {
    omega: Vec<f64>,
    /// `M^{-1/2} Q`: modal to physical coordinates (positions and velocities alike).
    to_physical: DMatrix<f64>,
    b: Vec<f64>,
}

impl Modes {
    /// `None` for a damped chain (its modes are not real).
    fn new(system: &System) -> Option<Self> {
        if !system.is_undamped() {
            return None;
        }
        let p = system.masses();
        let m = &system.params().masses;
        let eig = system.symmetric_stiffness().symmetric_eigen();
        let omega: Vec<f64> = eig.eigenvalues.iter().map(|l| l.max(0.0).sqrt()).collect();
        let mut to_physical = eig.eigenvectors.clone();
        for (i, mut row) in to_physical.row_iter_mut().enumerate() {
            row /= m[i].sqrt();
        }
        let s = system.actuated();
        let b = (0..p).map(|k| eig.eigenvectors[(s, k)] / m[s].sqrt()).collect();
        Some(Self { omega, to_physical, b })
    }

    /// `(cos, sin(w t) / w, 2 sin^2(w t / 2) / w^2)` of one mode.
    fn functions(w: f64, t: f64) -> (f64, f64, f64) {
        if w * t.abs() < 1e-300 {
            (1.0, t, 0.5 * t * t)
        } else {
            let h = (0.5 * w * t).sin();
            ((w * t).cos(), (w * t).sin() / w, 2.0 * h * h / (w * w))
        }
    }

    fn final_state(&self, system: &System, theta: &[f64], bias: f64, with_jacobian: bool) -> (DVector<f64>, Option<DMatrix<f64>>) {
        let p = self.omega.len();
        let n = theta.len() - 1;
        let umax = system.u_max();
        let level = |i: usize| if i % 2 == 0 { umax - bias } else { -umax - bias };
        // Modal state: (eta, eta') per mode, from rest (on the stack: Newton on the biased
        // problem calls this for every seed of every cold start).
        let mut eta = [0.0; MAX_MASSES];
        let mut rate = [0.0; MAX_MASSES];
        let mut prev = 0.0;
        for (i, &t) in theta.iter().enumerate() {
            let tau = t - prev;
            let u = level(i);
            for k in 0..p {
                let (c, sn, g) = Self::functions(self.omega[k], tau);
                let w2 = self.omega[k] * self.omega[k];
                let (e, r) = (eta[k], rate[k]);
                eta[k] = c * e + sn * r + g * self.b[k] * u;
                rate[k] = -w2 * sn * e + c * r + sn * self.b[k] * u;
            }
            prev = t;
        }
        let mut x = DVector::zeros(2 * p);
        self.physical_into(&eta[..p], &rate[..p], x.as_mut_slice());
        if !with_jacobian {
            return (x, None);
        }
        let mut j = DMatrix::zeros(2 * p, n + 1);
        j.set_column(n, &(system.a() * &x + system.b() * level(n)));
        let tf = theta[n];
        let columns = j.as_mut_slice();
        for i in 1..=n {
            // e^{A (t_f - T_i)} B in modal coordinates: (sin(w tau) / w, cos(w tau)) b.
            let tau = tf - theta[i - 1];
            let jump = level(i - 1) - level(i);
            let (mut e, mut r) = ([0.0; MAX_MASSES], [0.0; MAX_MASSES]);
            for k in 0..p {
                let (c, sn, _) = Self::functions(self.omega[k], tau);
                (e[k], r[k]) = (sn * self.b[k] * jump, c * self.b[k] * jump);
            }
            self.physical_into(&e[..p], &r[..p], &mut columns[2 * p * (i - 1)..2 * p * i]);
        }
        (x, Some(j))
    }

    /// Physical positions and velocities `(M^{-1/2} Q e, M^{-1/2} Q r)` of the modal ones
    /// into `out`, summed over the modes in order (as nalgebra's product does).
    fn physical_into(&self, e: &[f64], r: &[f64], out: &mut [f64]) {
        let p = e.len();
        for i in 0..p {
            let (mut q, mut v) = (self.to_physical[(i, 0)] * e[0], self.to_physical[(i, 0)] * r[0]);
            for k in 1..p {
                q += self.to_physical[(i, k)] * e[k];
                v += self.to_physical[(i, k)] * r[k];
            }
            (out[i], out[p + i]) = (q, v);
        }
    }
}

fn ordered(theta: &[f64]) -> bool {
    theta[0] > 0.0 && theta.windows(2).all(|w| w[0] < w[1]) && theta.iter().all(|t| t.is_finite())
}

/// True for the chains whose frictionless optimum comes in closed form (two undamped masses,
/// see the module docs); the others get theirs from [`crate::reachable`].
pub fn has_closed_form(system: &System) -> bool {
    system.masses() == 2 && system.is_undamped()
}

/// Newton on the exact final state of the frictionless plant from `guess`.
pub fn polish(system: &System, d: f64, guess: Vec<f64>, max_iter: usize) -> Result<(Vec<f64>, usize), SolveError> {
    polish_biased(system, d, 0.0, guess, max_iter)
}

/// [`polish`] for the net input `u - bias` ([`biased_final_state`]).
fn polish_biased(system: &System, d: f64, bias: f64, guess: Vec<f64>, max_iter: usize) -> Result<(Vec<f64>, usize), SolveError> {
    let target = system.target(d);
    let tol = 1e-13 * d.max(1.0);
    let modes = Modes::new(system);
    let out = newton(
        |th, jac| {
            if !ordered(th) {
                return None;
            }
            let (x, j) = match &modes {
                Some(m) => m.final_state(system, th, bias, jac),
                None => expm_final_state(system, th, bias, jac),
            };
            Some((x - &target, j))
        },
        guess,
        tol,
        max_iter,
        false,
        None,
    );
    if out.converged {
        Ok((out.theta, out.iterations))
    } else {
        Err(SolveError::NotConverged { iterations: out.iterations, residual: out.residual })
    }
}

/// Expands the symmetric parameters `tau_1 > .. > tau_{p-1}` and `t_f` into
/// `[T_1 .. T_{2p-1}, t_f]`.
fn expand(taus: &[f64], tf: f64) -> Vec<f64> {
    let h = 0.5 * tf;
    let mut out: Vec<f64> = taus.iter().map(|t| h - t).collect();
    out.push(h);
    out.extend(taus.iter().rev().map(|t| h + t));
    out.push(tf);
    out
}

/// Symmetric frictionless optimum of the undamped chain (see the module docs).
fn symmetric_undamped(system: &System, d: f64) -> Result<Vec<f64>, SolveError> {
    let p = system.masses();
    let m = system.total_mass();
    let umax = system.u_max();
    let omegas = system.flexible_frequencies();
    let t_rigid = 2.0 * (m * d / umax).sqrt();
    let parity = if p % 2 == 0 { 1.0 } else { -1.0 };
    let displacement = |taus: &[f64], tf: f64| {
        let mut s = tf * tf + parity * tf * tf / 2.0;
        for (i, t) in taus.iter().enumerate() {
            let sign = if (i + 1) % 2 == 0 { 1.0 } else { -1.0 };
            s += 2.0 * sign * (tf * tf / 2.0 + 2.0 * t * t);
        }
        umax * s / (2.0 * m)
    };
    if p == 2 {
        // cos(w tau) = (1 + cos(w tf / 2)) / 2 = cos^2(w tf / 4): the principal branch gives the
        // smallest tau, hence the largest displacement for a given tf.
        let w = omegas[0];
        let tau = |tf: f64| ((w * tf / 4.0).cos().powi(2)).clamp(-1.0, 1.0).acos() / w;
        let g = |tf: f64| displacement(&[tau(tf)], tf) - d;
        // Scan upwards in steps of at most 1/64 of the current time and of the period
        // (geometric while t_f is shorter than the period), then bisect.
        let period = 2.0 * std::f64::consts::PI / w;
        let dt = |t: f64| t.min(period) / 64.0;
        let mut lo = t_rigid;
        let limit = (t_rigid * t_rigid + 8.0 * (std::f64::consts::PI / w).powi(2)).sqrt() + dt(t_rigid);
        while g(lo + dt(lo)) < 0.0 {
            lo += dt(lo);
            if lo > limit {
                return Err(SolveError::Infeasible { reason: "no symmetric frictionless solution found".into() });
            }
        }
        let mut hi = lo + dt(lo);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if g(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-15 * hi {
                break;
            }
        }
        let tf = 0.5 * (lo + hi);
        // Keep the three switches distinct when the notch degenerates (tau -> 0).
        let t = tau(tf).max(1e-9 * tf);
        return Ok(expand(&[t], tf));
    }
    // p >= 3: multi-start Newton on the reduced system, keeping the admissible root with the
    // smallest final time.
    let reduced = |y: &[f64]| -> Option<DVector<f64>> {
        let (taus, tf) = (&y[..p - 1], y[p - 1]);
        let admissible = tf > 0.0 && taus[0] < tf / 2.0 && taus.windows(2).all(|w| w[0] > w[1]) && taus[p - 2] > 0.0;
        if !admissible {
            return None;
        }
        let mut r = DVector::zeros(p);
        for (mu, w) in omegas.iter().enumerate() {
            let mut s = (w * tf / 2.0).cos() + parity;
            for (i, t) in taus.iter().enumerate() {
                let sign = if (i + 1) % 2 == 0 { 1.0 } else { -1.0 };
                s += 2.0 * sign * (w * t).cos();
            }
            r[mu] = s;
        }
        r[p - 1] = (displacement(taus, tf) - d) / d.max(1e-300);
        Some(r)
    };
    let mut best: Option<Vec<f64>> = None;
    for scale in [1.05, 1.15, 1.3, 1.5, 1.75, 2.0, 2.5, 3.0, 4.0] {
        for spread in [0.2, 0.4, 0.6, 0.8, 0.95] {
            let tf = t_rigid * scale;
            let mut y: Vec<f64> = (1..p).map(|i| 0.5 * tf * spread * (p - i) as f64 / p as f64).collect();
            y.push(tf);
            let out = newton(
                |y, jac| {
                    let r = reduced(y)?;
                    let j = if jac { forward_jacobian(reduced, y, &r, 1e-8) } else { None };
                    Some((r, j))
                },
                y,
                1e-12,
                40,
                false,
                None,
            );
            if out.converged && best.as_ref().map_or(true, |b| out.theta[p - 1] < b[p - 1]) {
                best = Some(out.theta);
            }
        }
    }
    let y = best.ok_or_else(|| SolveError::Infeasible { reason: "no symmetric frictionless solution found".into() })?;
    Ok(expand(&y[..p - 1], y[p - 1]))
}

/// Frictionless time-optimal `[T_1 .. T_{2p-1}, t_f]` for displacement `d` (the friction of
/// `system` is ignored). Damped chains are reached by continuation in the damping from the
/// undamped symmetric optimum.
pub fn frictionless_optimum(system: &System, d: f64) -> Result<(Vec<f64>, usize), SolveError> {
    let free = system.with_friction(0.0)?;
    // Beyond the closed form (two undamped masses): the optimum from the reachable set's
    // support function, with as many switches as it has, polished on the exact final state;
    // the multi-start below and its continuation in damping only where that fails. Damped,
    // the continuation can end at a fold where a pulse pair is born; with three or more
    // masses the multi-start's symmetric extremal with 2p - 1 switches is often not the
    // optimum (20 of 100 random undamped three-mass chains; at `m = 0.452, 3.240, 0.979`,
    // `k = 3.85`, `U = 0.821`, `d = 1.22`, the third mass pushed: 8.043 with five switches,
    // the optimum 5.856 with seven).
    if !has_closed_form(&free) {
        if let Ok(guess) = crate::reachable::minimum_time_profile(&free, d, 0.0, None) {
            if let Ok(out) = polish(&free, d, guess, 30) {
                return Ok(out);
            }
        }
    }
    if free.is_undamped() {
        return polish(&free, d, symmetric_undamped(&free, d)?, 30);
    }
    let undamped = free.with_damping_scaled(0.0);
    let (mut theta, mut iters) = polish(&undamped, d, symmetric_undamped(&undamped, d)?, 30)?;
    let mut lambda: f64 = 0.0;
    let mut step: f64 = 1.0;
    while lambda < 1.0 {
        let next = (lambda + step).min(1.0);
        match polish(&free.with_damping_scaled(next), d, theta.clone(), 30) {
            Ok((t, k)) => {
                theta = t;
                iters += k;
                lambda = next;
                step *= 2.0;
            }
            Err(e) => {
                step *= 0.5;
                if step < 1e-4 {
                    return Err(e);
                }
            }
        }
    }
    Ok((theta, iters))
}

/// The friction-biased profile: the bang-bang `[T_1 .. T_{2p-1}, t_f]` that brings the linear
/// plant with net input `u - bias` to rest at `d`, by continuation in the bias from the
/// frictionless optimum `start` (all linear: no simulation). With `bias = f_c` it is the
/// time-optimal candidate in which the actuated mass slides forwards throughout (no reversal,
/// no stuck interval: the paper's region IV).
pub fn biased_optimum(system: &System, d: f64, bias: f64, start: &[f64]) -> Result<(Vec<f64>, usize), SolveError> {
    // Beyond the closed form: from the support function of the biased plant's reachable set,
    // with as many switches as its optimum has (see `frictionless_optimum`).
    if !has_closed_form(system) {
        if let Ok(guess) = crate::reachable::minimum_time_profile(system, d, bias, None) {
            if let Ok(out) = polish_biased(&system.with_friction(0.0)?, d, bias, guess, 30) {
                return Ok(out);
            }
        }
    }
    let mut theta = start.to_vec();
    let mut iters = 0;
    let mut done = 0.0;
    let mut step = bias;
    while done < bias {
        let next = (done + step).min(bias);
        match polish_biased(system, d, next, theta.clone(), 30) {
            Ok((t, k)) => {
                theta = t;
                iters += k;
                done = next;
                step *= 2.0;
            }
            Err(e) => {
                step *= 0.25;
                if step < 1e-4 * bias {
                    return Err(e);
                }
            }
        }
    }
    Ok((theta, iters))
}

/// The rigid-body bang-bang of the biased plant (accelerate with `U - bias` until `t_1`, brake
/// with `U + bias` for `t_2`): `(t_1, t_2)` for a displacement `d`.
fn rigid_body_switch(system: &System, d: f64, bias: f64) -> (f64, f64) {
    let m = system.total_mass();
    let umax = system.u_max();
    let (acc, dec) = ((umax - bias) / m, (umax + bias) / m);
    // acc t1 = dec t2 and acc t1^2 / 2 + dec t2^2 / 2 = d.
    let t1 = (2.0 * d * dec / (acc * (acc + dec))).sqrt();
    (t1, acc * t1 / dec)
}

/// Pulse placements of [`pulse_pair_seeds`] in the accelerating or braking arc: where the
/// first pulse starts, as a fraction of the room left, and the pulse width in periods of the
/// first flexible mode.
const PULSE_PLACES: [f64; 3] = [0.2, 0.5, 0.8];
const PULSE_WIDTHS: [f64; 2] = [0.15, 0.35];

/// The rigid-body bang-bang of the biased plant ([`rigid_body_switch`]) with the `p - 1` pulse
/// pairs that cancel the vibration placed in its accelerating arc (`before` its switch) or in
/// its braking arc, at the [`PULSE_PLACES`] and [`PULSE_WIDTHS`], each once: starting
/// profiles, not solutions of anything.
fn pulse_pair_seeds(system: &System, d: f64, bias: f64, before: bool) -> Vec<Vec<f64>> {
    let p = system.masses();
    let (t1, t2) = rigid_body_switch(system, d, bias);
    let Some(&w) = system.flexible_frequencies().first() else { return Vec::new() };
    let period = 2.0 * std::f64::consts::PI / w;
    let mut seeds = Vec::new();
    for &s in &PULSE_PLACES {
        for &width in &PULSE_WIDTHS {
            let pulse = (width * period).min(0.3 * if before { t1 } else { t2 } / (p - 1) as f64);
            let pairs = 2 * (p - 1);
            let room = if before { t1 } else { t2 } - pulse * pairs as f64;
            let mut theta = Vec::with_capacity(2 * p);
            if before {
                theta.extend((0..pairs).map(|j| s * room + pulse * j as f64));
                theta.push(t1);
            } else {
                theta.push(t1);
                theta.extend((0..pairs).map(|j| t1 + s * room + pulse * (j + 1) as f64));
            }
            theta.push(t1 + t2);
            // (two widths give the same seed where both are capped by the arc's length)
            if !seeds.contains(&theta) {
                seeds.push(theta);
            }
        }
    }
    seeds
}

/// Starts with the vibration-cancelling pulse pairs in the braking arc of the rigid-body
/// bang-bang with bias `f_c` ([`pulse_pair_seeds`]), for Newton on the plant with friction
/// itself: where the pushed mass reverses or sticks while braking (a light pushed mass, strong
/// friction), such extremals exist on the plant with friction but not on the linear biased
/// plant, so [`biased_branches`] cannot polish them (see [`crate::solver`]).
pub fn braking_pulse_seeds(system: &System, d: f64, bias: f64) -> Vec<Vec<f64>> {
    pulse_pair_seeds(system, d, bias, false).into_iter().filter(|t| crate::profile::admissible(t)).collect()
}

/// Other branches of the friction-biased problem: the rigid-body bang-bang of the biased plant
/// (accelerate with `U - bias`, brake with `U + bias`) with the `p - 1` pulse pairs that cancel
/// the vibration placed before or after its main switch, at several positions, each polished by
/// Newton on the linear plant. Returns every distinct converged profile (the continuation of
/// [`biased_optimum`] reaches only one of them, not always the fastest).
pub fn biased_branches(system: &System, d: f64, bias: f64) -> Vec<Vec<f64>> {
    let p = system.masses();
    let (t1, t2) = rigid_body_switch(system, d, bias);
    let Some(&w) = system.flexible_frequencies().first() else { return Vec::new() };
    let period = 2.0 * std::f64::consts::PI / w;
    let mut seeds = pulse_pair_seeds(system, d, bias, true);
    seeds.extend(pulse_pair_seeds(system, d, bias, false));
    // A certified profile has every zero of its switching function (`c0 + c1 t` plus the
    // modes' oscillations) within about a period of the rigid-body switch: clusters of switches
    // there, at several centres and spacings.
    for c in [-0.5, -0.25, 0.0, 0.25, 0.5] {
        for (a, b) in [(0.1, 0.1), (0.1, 0.3), (0.3, 0.1), (0.3, 0.3)] {
            let n = 2 * p - 1;
            let span = (0..n - 1).map(|j| if j % 2 == 0 { a } else { b }).sum::<f64>() * period;
            let mut t = t1 + c * period - 0.5 * span;
            let mut theta = Vec::with_capacity(2 * p);
            for j in 0..n {
                theta.push(t);
                t += if j % 2 == 0 { a } else { b } * period;
            }
            theta.push((t1 + t2).max(t + 0.1 * period));
            seeds.push(theta);
        }
    }
    let mut out: Vec<Vec<f64>> = Vec::new();
    for theta in seeds.into_iter().filter(|t| crate::profile::admissible(t)) {
        if let Ok((t, _)) = polish_biased(system, d, bias, theta, 8) {
            if !out.iter().any(|o| o.iter().zip(&t).all(|(a, b)| (a - b).abs() <= 1e-7 * t[t.len() - 1])) {
                out.push(t);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::SystemParams;

    #[test]
    fn benchmark_frictionless_is_symmetric_and_exact() {
        let s = System::benchmark();
        let (theta, _) = frictionless_optimum(&s, 1.0).unwrap();
        assert_eq!(theta.len(), 4);
        let tf = theta[3];
        assert!((theta[1] - tf / 2.0).abs() < 1e-10);
        assert!((theta[0] + theta[2] - tf).abs() < 1e-10);
        let (x, _) = linear_final_state(&s, &theta, false);
        assert!((x - s.target(1.0)).amax() < 1e-12);
        // Lower bound: the rigid body alone needs 2 sqrt(M d / U) = 2 sqrt(3).
        assert!(tf > 2.0 * 3f64.sqrt());
    }

    #[test]
    fn modal_flow_matches_the_matrix_exponential() {
        // The closed-form modes of an undamped chain against expm, with a bias and its Jacobian.
        let s = System::new(SystemParams { masses: vec![0.3, 2.0, 1.1], stiffness: vec![4.0, 0.7], actuated: 2, ..Default::default() }).unwrap();
        let theta = vec![0.4, 1.3, 1.9, 2.2, 3.5, 4.1];
        let (x0, j0) = Modes::new(&s).unwrap().final_state(&s, &theta, 0.3, true);
        let (x1, j1) = expm_final_state(&s, &theta, 0.3, true);
        assert!((&x0 - &x1).amax() < 1e-12, "{x0} {x1}");
        assert!((j0.unwrap() - j1.unwrap()).amax() < 1e-12);
    }

    #[test]
    fn exact_jacobian_matches_finite_differences() {
        let s = System::new(SystemParams { damping: vec![0.1], ..Default::default() }).unwrap();
        let theta = vec![1.0, 2.2, 3.1, 4.5];
        let (x0, j) = linear_final_state(&s, &theta, true);
        let fd = forward_jacobian(|t| Some(linear_final_state(&s, t, false).0), &theta, &x0, 1e-7).unwrap();
        assert!((j.unwrap() - fd).amax() < 1e-5);
    }

    #[test]
    fn three_masses_and_damping_converge() {
        let s = System::new(SystemParams {
            masses: vec![1.0, 1.0, 1.0],
            stiffness: vec![1.0, 1.0],
            damping: vec![0.05, 0.05],
            friction: 0.0,
            ..Default::default()
        })
        .unwrap();
        let (theta, _) = frictionless_optimum(&s, 1.0).unwrap();
        assert_eq!(theta.len(), 6);
        let (x, _) = linear_final_state(&s, &theta, false);
        assert!((x - s.target(1.0)).amax() < 1e-11);
    }
}
