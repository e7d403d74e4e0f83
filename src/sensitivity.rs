//! Exact sensitivity of the final state to the switch times and the final time, from the
//! piecewise-affine hybrid model of [`crate::simulation`].
//!
//! On a segment of constant input `u` and mode the state follows `x' = M x + c`
//! (sliding: `M = A`, `c = B (u - f_c sigma)`; stuck: `M = A^c`, `c = 0`), so a perturbation
//! `dx` is carried by the exact transition matrix `e^{M tau}` (eq. (51)). Writing `Phi(t_f, t)`
//! for the transition of perturbations from `t` to `t_f`:
//!
//! - **Control switch** at the fixed instant `T_i`, level `u_i -> u_{i+1}`: moving it later by
//!   `dT` keeps the old vector field `f^-` on `[T_i, T_i + dT)` instead of the new one `f^+`,
//!   so `d x(t_f) / d T_i = Phi(t_f, T_i+) (f^-(T_i) - f^+(T_i))`. `f^+` is the field of the
//!   mode after the switch, which covers a breakaway caused by the switch (stuck before,
//!   sliding after) and a switch while stuck that does not break the mass free (both fields
//!   `A^c x`: the column is 0). A fixed-time event passes `dx` through unchanged.
//! - **State event** with guard `g(x) = 0` (the hybrid-system saltation matrix): the event time
//!   moves by `-grad(g)^T dx / (grad(g)^T f^-)`, so
//!   `dx^+ = S dx^-`, `S = I + (f^+ - f^-) grad(g)^T / (grad(g)^T f^-)`.
//!   - velocity zero while sliding, `g = v_s = e_q^T x`, `grad(g)^T f^- = a^-` (the acceleration
//!     of mass `s` just before):
//!     - sticks: `f^+ - f^- = A^c x - f^- = -a^- e_q`, so `S = I - e_q e_q^T` exactly, whatever
//!       `a^-` (a stuck mass forgets its velocity perturbation);
//!     - reversal: `f^+ - f^- = 2 sigma f_c B`, parallel to `e_q`, so `S` only scales the
//!       `v_s` column by `a^+ / a^-` (post- over pre-stop acceleration; the costate jump of
//!       eq. (21)-(24) is the adjoint of this);
//!     - moves on in the same direction: `f^+ = f^-`, `S = I`.
//!   - spring breakaway while stuck, `g = F(x) + u - sigma (f_s + margin)` with `F` the
//!     spring and damper force on mass `s` (`grad(g) = m_s A^T e_q`), `grad(g)^T f^- = dF/dt`
//!     along the stuck arc: the sliding field's `v_s` component there is
//!     `(F + u - f_c sigma) / m_s = sigma (f_s - f_c + margin) / m_s`, so
//!     `S = I + sigma (f_s - f_c) / m_s e_q grad(g)^T / (dF/dt)`. With `f_s = f_c` (the
//!     paper's model) the field is continuous up to the simulation's margin of `1e-12 U` and
//!     `S = I`; the margin's term is always dropped (it is rounding-sized and would only blow
//!     up at a grazing breakaway), and so is the whole saltation at a grazing breakaway
//!     (`dF/dt ~ 0`, [`MAX_SALTATION_RATIO`]).
//! - **Final time**: `d x(t_f) / d t_f = f(t_f-)`, the field of the last segment of positive
//!   length at the final state.
//!
//! The Jacobian is assembled in one backward sweep `P <- P e^{M tau}` over the segments, with
//! `P <- P S` at each state event; each switch column is `P (f^- - f^+)` at its instant.

use nalgebra::{DMatrix, DVector};

use crate::simulation::{Input, Mode, Plant, Trajectory};

/// Largest `|f^+ - f^-| / |a^-|` for which a velocity-reversal saltation is applied. In the
/// simulation a reversal has `|a^-| > |f^+ - f^-|` (the applied force exceeds `f_c` in size),
/// so the ratio is below 1; a larger one can only be a grazing zero (`a^- ~ 0`), whose
/// saltation is unbounded.
pub const MAX_SALTATION_RATIO: f64 = 1e8;

/// `d x(t_f) / d theta` for `theta = [input.times.., t_f]`, exact for the piecewise-affine
/// hybrid model (see the module docs for the formulas): `2p` rows (state units per time unit),
/// `input.times.len() + 1` columns, the last one for `t_f = traj.end`.
///
/// `traj` must be the simulation of `input` on this plant up to `t_f`, by
/// [`Plant::simulate`] or [`Plant::simulate_sliding_after`] (the Jacobian is that of the
/// simulation that produced `traj`: with `slide_after` the untaken velocity zeros simply do not
/// appear among its segments). The sweep costs one `e^{M tau}` ([`Plant::transition`]: from the
/// modes for an undamped chain) and one small matrix product per segment of positive length.
///
/// Where the derivative does not exist the answer is the one-sided derivative named here, and
/// it is always finite for finite input:
/// - a switch time at or after `t_f` has a zero column (the simulation does not apply it);
/// - events exactly at `t_f` are treated as not yet taken (their saltation is skipped and the
///   `t_f` column is the field before them): the derivative of the runs in which they happen
///   just after `t_f`;
/// - coincident switch times (a zero-length level) get one column each, from the fields of
///   the consecutive levels at that instant; their sum is the derivative of moving them
///   together;
/// - a grazing velocity reversal (`a^- ~ 0`, see [`MAX_SALTATION_RATIO`]) gets `S = I`, the
///   derivative of the neighbouring runs that miss the zero; a grazing stop keeps
///   `S = I - e_q e_q^T`, which needs no division.
///
/// A trajectory or input that cannot belong to this plant (wrong state dimension, no
/// segments, `levels.len() != times.len() + 1`) gives a zero matrix of the stated shape.
pub fn final_state_jacobian(plant: &Plant, input: &Input, traj: &Trajectory) -> DMatrix<f64> {
    let sys = plant.system();
    let n = sys.dim();
    let q = sys.velocity_index();
    let switches = input.times.len();
    let mut jac = DMatrix::zeros(n, switches + 1);
    let segs = &traj.segments;
    if segs.is_empty() || traj.final_state.len() != n || segs.iter().any(|s| s.x0.len() != n) || input.levels.len() != switches + 1 {
        return jac;
    }
    let tf = traj.end;

    // d x / d t_f: the field just before t_f.
    let last = segs.iter().rev().find(|s| s.end > s.start).unwrap_or(&segs[segs.len() - 1]);
    jac.set_column(switches, &field(plant, last.mode, last.u, &traj.final_state));

    // Switch times still to place, taken from the latest one before t_f downwards:
    // indices 0..pending.
    let mut pending = input.times.partition_point(|&t| t < tf);
    let mut p = DMatrix::<f64>::identity(n, n);
    let mut tmp = DMatrix::<f64>::zeros(n, n);
    for k in (0..segs.len()).rev() {
        let seg = &segs[k];
        // Here p = Phi(t_f, seg.end). Switch times inside the segment did not change the
        // input there (equal levels, or coincident switches that cancel out).
        while pending > 0 && input.times[pending - 1] > seg.start {
            let (lo, hi) = group(&input.times, pending);
            pending = lo;
            let t = input.times[hi];
            if input.levels[lo..=hi + 1].iter().all(|&l| l == input.levels[lo]) {
                continue; // every column 0
            }
            let pt = &p * plant.transition(seg.mode, seg.end - t);
            let (phi, gamma) = plant.augmented(seg.mode, &plant.dynamics(seg.mode, seg.u).1, t - seg.start);
            let mut x = phi * &seg.x0 + gamma;
            if seg.mode == Mode::Stuck {
                x[q] = 0.0;
            }
            group_columns(plant, &mut jac, &pt, &x, input, lo, hi, seg.mode, None);
        }
        let tau = seg.end - seg.start;
        if tau > 0.0 {
            tmp.gemm(1.0, &p, &plant.transition(seg.mode, tau), 0.0);
            std::mem::swap(&mut p, &mut tmp);
        }
        // Now p = Phi(t_f, seg.start+).
        if k == 0 {
            // Switches at the start that did not change the input there.
            if pending > 0 {
                let (lo, hi) = group(&input.times, pending);
                group_columns(plant, &mut jac, &p, &seg.x0, input, lo, hi, seg.mode, None);
            }
            break;
        }
        let prev = &segs[k - 1];
        let t = seg.start;
        if t >= tf {
            continue; // an event at t_f: not taken (see the doc comment)
        }
        let is_switch = prev.u != seg.u;
        // The first boundary at this instant takes the switch times here that no boundary
        // of their own shows (a cancelling group coinciding with a state event).
        let earliest = prev.end > prev.start || k == 1;
        if pending > 0 && input.times[pending - 1] >= t && (is_switch || earliest) {
            let (lo, hi) = group(&input.times, pending);
            pending = lo;
            let (base, after) = if is_switch { (prev.mode, Some(seg.mode)) } else { (seg.mode, None) };
            group_columns(plant, &mut jac, &p, &seg.x0, input, lo, hi, base, after);
        }
        if !is_switch {
            saltation(plant, &mut p, prev.mode, seg.mode, seg.u, &seg.x0);
        }
        // Now p = Phi(t_f, seg.start-).
    }
    jac
}

/// The vector field `M x + c` of `mode` under input `u` at `x` (state units per time unit).
fn field(plant: &Plant, mode: Mode, u: f64, x: &DVector<f64>) -> DVector<f64> {
    let (m, mut c) = plant.dynamics(mode, u);
    crate::propagation::gemv(&mut c, m, x, 1.0);
    c
}

/// The indices `lo..=hi` of the switch times equal to `times[pending - 1]` (`pending > 0`).
fn group(times: &[f64], pending: usize) -> (usize, usize) {
    let hi = pending - 1;
    let mut lo = hi;
    while lo > 0 && times[lo - 1] == times[hi] {
        lo -= 1;
    }
    (lo, hi)
}

/// Columns `lo..=hi` for switch times at one instant with state `x` and `p = Phi(t_f, t+)`:
/// column `i` is `p (f(levels[i]) - f(levels[i + 1]))`. The first level has mode `base`, the
/// last `after` when known; any other level slides like `base` or, from rest, takes the mode
/// the simulation would give it.
#[allow(clippy::too_many_arguments)]
fn group_columns(plant: &Plant, jac: &mut DMatrix<f64>, p: &DMatrix<f64>, x: &DVector<f64>, input: &Input, lo: usize, hi: usize, base: Mode, after: Option<Mode>) {
    let mode_of = |i: usize| -> Mode {
        if i == lo {
            base
        } else if let (true, Some(m)) = (i == hi + 1, after) {
            m
        } else if base == Mode::Stuck {
            plant.rest_mode(x, input.levels[i])
        } else {
            base
        }
    };
    let mut before = field(plant, mode_of(lo), input.levels[lo], x);
    for i in lo..=hi {
        let next = field(plant, mode_of(i + 1), input.levels[i + 1], x);
        let jump = &before - &next;
        if jump.iter().any(|v| *v != 0.0) {
            let mut col = jac.column_mut(i);
            col.gemv(1.0, p, &jump, 0.0);
        }
        before = next;
    }
}

/// The field jump of a spring breakaway with `f_s > f_c` (see the module docs).
pub(crate) struct BreakawaySaltation {
    /// `grad(g) = m_s A^T e_q`.
    pub gradient: DVector<f64>,
    /// The jump of the acceleration of mass `s`, `sigma (f_s - f_c) / m_s` (`f^+ - f^- = jump e_q`).
    pub jump: f64,
    /// `dF/dt = grad(g)^T f^-` on the stuck arc just before.
    pub rate_before: f64,
    /// `grad(g)^T f^+` on the sliding arc just after.
    pub rate_after: f64,
}

/// The saltation data of a spring breakaway into sliding direction `sigma` at `x` under input
/// `u`, or `None` where the field is continuous (`f_s = f_c`) or the breakaway grazes
/// (`|jump| |grad(g)| > MAX_SALTATION_RATIO |dF/dt|`, where the event time is not
/// differentiable and the neighbouring runs that miss it are taken instead).
pub(crate) fn breakaway_saltation(plant: &Plant, x: &DVector<f64>, u: f64, sigma: f64) -> Option<BreakawaySaltation> {
    let sys = plant.system();
    if !sys.has_static_excess() {
        return None;
    }
    let gradient = sys.force_gradient();
    let rate_before = gradient.dot(&field(plant, Mode::Stuck, u, x));
    let jump = sigma * (sys.static_friction() - sys.friction()) / sys.actuated_mass();
    let rate_after = rate_before + gradient[sys.velocity_index()] * jump;
    let bounded = |rate: f64| jump.abs() * gradient.amax() <= MAX_SALTATION_RATIO * rate.abs();
    (bounded(rate_before) && bounded(rate_after)).then_some(BreakawaySaltation { gradient, jump, rate_before, rate_after })
}

/// `p <- p S` for the state event from mode `from` into mode `to` at `x` under input `u`
/// (see the module docs): a stop zeroes the `v_s` column, a reversal adds
/// `p (f^+ - f^-) / a^-` to it, a spring breakaway with `f_s > f_c` adds
/// `p (f^+ - f^-) grad(g)^T / (dF/dt)`, anything else (same direction, spring breakaway with
/// `f_s = f_c`) is `S = I`.
fn saltation(plant: &Plant, p: &mut DMatrix<f64>, from: Mode, to: Mode, u: f64, x: &DVector<f64>) {
    let sys = plant.system();
    let q = sys.velocity_index();
    match (from, to) {
        (Mode::Stuck, Mode::Sliding(sigma)) => {
            if let Some(b) = breakaway_saltation(plant, x, u, sigma) {
                // p S = p + (p e_q) jump grad^T / rate
                let w = p.column(q) * (b.jump / b.rate_before);
                p.ger(1.0, &w, &b.gradient, 1.0);
            }
        }
        (Mode::Sliding(_), Mode::Stuck) => p.column_mut(q).fill(0.0),
        (Mode::Sliding(s0), Mode::Sliding(s1)) if s0 != s1 => {
            let before = field(plant, from, u, x);
            let jump = field(plant, to, u, x) - &before;
            let a = before[q];
            if jump.amax() <= MAX_SALTATION_RATIO * a.abs() {
                let w = &*p * jump / a;
                let mut col = p.column_mut(q);
                col += w;
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{System, SystemParams};
    use crate::simulation::EventKind;
    use crate::solve;

    /// Which simulation a Jacobian is checked against.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Sim {
        Plain,
        /// `simulate_sliding_after` with `slide_after` = the last switch, as the solver's
        /// residual.
        SlideAfterLast,
    }

    fn run(plant: &Plant, levels: &[f64], theta: &[f64], sim: Sim) -> Option<(Input, Trajectory)> {
        let n = theta.len() - 1;
        let input = Input { times: theta[..n].to_vec(), levels: levels.to_vec() };
        let traj = match sim {
            Sim::Plain => plant.simulate(&input, theta[n]),
            Sim::SlideAfterLast => plant.simulate_sliding_after(&input, theta[n], theta.get(n.wrapping_sub(1)).copied().unwrap_or(f64::INFINITY)),
        }
        .ok()?;
        Some((input, traj))
    }

    fn kinds(traj: &Trajectory) -> Vec<EventKind> {
        traj.events.iter().map(|e| e.kind).collect()
    }

    /// Why finite differences could not be compared.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Skip {
        /// A run failed (e.g. a perturbed switch crossed its neighbour).
        Failed,
        /// A perturbed run has a different sequence of event kinds: finite differences
        /// straddle a kink.
        Structure,
        /// Same kinds, but an event instant moved by more than `1e3` times the step: the
        /// simulation itself is discontinuous there (an event found late), so finite
        /// differences measure that jump, not a derivative.
        Jump,
    }

    /// Largest difference between the exact Jacobian and central differences (step `1e-6`
    /// relative), relative to the Jacobian's largest entry, or why they cannot be compared.
    fn fd_error(plant: &Plant, levels: &[f64], theta: &[f64], sim: Sim) -> Result<f64, Skip> {
        let (input, traj) = run(plant, levels, theta, sim).ok_or(Skip::Failed)?;
        let exact = final_state_jacobian(plant, &input, &traj);
        assert!(exact.iter().all(|v| v.is_finite()), "{exact}");
        let structure = kinds(&traj);
        let mut fd = DMatrix::zeros(exact.nrows(), exact.ncols());
        for k in 0..theta.len() {
            let h = 1e-6 * theta[k].abs().max(1.0);
            let mut th = theta.to_vec();
            let mut sides = [DVector::zeros(0), DVector::zeros(0)];
            for (side, sign) in sides.iter_mut().zip([1.0, -1.0]) {
                th[k] = theta[k] + sign * h;
                let (_, pert) = run(plant, levels, &th, sim).ok_or(Skip::Failed)?;
                if kinds(&pert) != structure {
                    return Err(Skip::Structure);
                }
                if pert.events.iter().zip(&traj.events).any(|(a, b)| (a.time - b.time).abs() > 1e3 * h) {
                    return Err(Skip::Jump);
                }
                *side = pert.final_state;
            }
            fd.set_column(k, &((&sides[0] - &sides[1]) / (2.0 * h)));
        }
        Ok((&exact - &fd).amax() / exact.amax().max(1e-300))
    }

    const FD_TOLERANCE: f64 = 1e-5;

    fn bang_bang_levels(u: f64, switches: usize) -> Vec<f64> {
        Input::bang_bang(u, &vec![0.0; switches]).levels
    }

    #[test]
    fn matches_central_differences_at_the_papers_benchmark_solution() {
        // eq. (35): region I, two velocity reversals.
        let plant = Plant::new(&System::benchmark());
        let theta = [1.8164, 3.1498, 4.4047, 5.2298];
        let levels = bang_bang_levels(1.0, 3);
        for sim in [Sim::Plain, Sim::SlideAfterLast] {
            let (_, traj) = run(&plant, &levels, &theta, sim).unwrap();
            let reversals = traj.events.iter().filter(|e| matches!(e.kind, EventKind::VelocityZero { reversal: true, .. })).count();
            assert_eq!(reversals, 2, "{sim:?}: {:?}", kinds(&traj));
            let err = fd_error(&plant, &levels, &theta, sim).expect("same structure under the perturbation");
            assert!(err < FD_TOLERANCE, "{sim:?}: {err:e}");
        }
    }

    #[test]
    fn matches_central_differences_in_every_region_of_the_benchmark() {
        // d = 5: reversal then a stuck interval ended by a switch (region II); 8: stuck, freed
        // by the spring (region II); 11.6: stuck, no reversal (III); 13: no reversal (IV).
        // The solution's final time is moved by +-1e-3 so that the final stop is not at t_f
        // (with +1e-3 the plain simulation sticks just before t_f), and the switches by 1e-3.
        let sys = System::benchmark();
        let plant = Plant::new(&sys);
        let levels = bang_bang_levels(1.0, 3);
        let mut seen = Vec::new();
        for d in [5.0, 8.0, 11.6, 13.0] {
            let sol = solve(&sys, d, None).unwrap();
            let mut compared = 0;
            for (shift, dt) in [(1e-3, 1e-3), (-1e-3, -1e-3), (1e-3, -1e-3)] {
                let mut theta: Vec<f64> = sol.control_switches.iter().map(|t| t + shift).collect();
                theta.push(sol.final_time + dt);
                for sim in [Sim::Plain, Sim::SlideAfterLast] {
                    let (_, traj) = run(&plant, &levels, &theta, sim).unwrap();
                    seen.extend(kinds(&traj));
                    // A perturbation that changes the event sequence (an event a hair from a
                    // switch) has no derivative to compare with.
                    let Ok(err) = fd_error(&plant, &levels, &theta, sim) else { continue };
                    assert!(err < FD_TOLERANCE, "d = {d}, {sim:?}, {theta:?}: {err:e}");
                    compared += 1;
                }
            }
            assert!(compared >= 4, "d = {d}: only {compared} of 6 runs compared");
        }
        for kind in [
            EventKind::VelocityZero { reversal: true, sticks: false },
            EventKind::VelocityZero { reversal: false, sticks: true },
            EventKind::Breakaway { by_switch: false },
            EventKind::Breakaway { by_switch: true },
        ] {
            assert!(seen.contains(&kind), "{kind:?} not exercised");
        }
    }

    /// Small deterministic generator (64-bit LCG, top bits), so the random cases are fixed.
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    #[test]
    fn matches_central_differences_on_random_systems_and_inputs() {
        fd_on_random_cases(0x5eed_2008, false);
    }

    #[test]
    fn matches_central_differences_with_static_friction_above_sliding() {
        // Spring breakaways now carry a saltation (the acceleration jumps by (f_s - f_c) / m_s)
        // and stops with f_c < |F| <= f_s stick.
        fd_on_random_cases(0x5eed_2009, true);
    }

    /// Compares the Jacobian with central differences on 300 random systems and inputs, with
    /// `f_s = f_c` or, when `static_excess`, `f_s` = 1.1 to 1.8 `f_c` (below `0.95 U`).
    fn fd_on_random_cases(seed: u64, static_excess: bool) {
        let mut rng = Lcg(seed);
        let cases = 300;
        let mut compared = 0;
        let mut skipped = Vec::new();
        // Compared cases that contain each kind of event.
        let (mut reversals, mut stops, mut spring_breakaways, mut switch_breakaways) = (0, 0, 0, 0);
        for case in 0..cases {
            let p = if rng.next() < 0.5 { 2 } else { 3 };
            let u_max = rng.range(0.5, 2.0);
            let params = SystemParams {
                masses: (0..p).map(|_| rng.range(0.5, 2.0)).collect(),
                stiffness: (0..p - 1).map(|_| rng.range(0.3, 3.0)).collect(),
                damping: if rng.next() < 0.5 { vec![] } else { (0..p - 1).map(|_| rng.range(0.0, 0.5)).collect() },
                actuated: 1 + (rng.next() * p as f64) as usize % p,
                friction: rng.range(0.0, 0.8) * u_max,
                static_friction: None,
                u_max,
            };
            let params = if static_excess {
                let fs = (rng.range(1.1, 1.8) * params.friction).min(0.95 * u_max).max(params.friction);
                SystemParams { static_friction: Some(fs), ..params }
            } else {
                params
            };
            let sys = System::new(params.clone()).unwrap();
            let plant = Plant::new(&sys);
            let switches = 1 + (rng.next() * 5.0) as usize;
            let tf = rng.range(2.0, 10.0);
            let mut theta: Vec<f64> = (0..switches).map(|_| rng.range(0.0, tf)).collect();
            theta.sort_by(|a, b| a.total_cmp(b));
            theta.push(tf);
            // Half bang-bang, half arbitrary levels in [-U, U] (switches while stuck that do
            // or do not break the mass free).
            let levels = if rng.next() < 0.5 { bang_bang_levels(u_max, switches) } else { (0..=switches).map(|_| rng.range(-u_max, u_max)).collect() };
            let sim = if rng.next() < 0.5 { Sim::Plain } else { Sim::SlideAfterLast };
            let err = match fd_error(&plant, &levels, &theta, sim) {
                Ok(err) => err,
                Err(skip) => {
                    skipped.push(skip);
                    continue;
                }
            };
            assert!(err < FD_TOLERANCE, "case {case}: {params:?}, levels {levels:?}, theta {theta:?}, {sim:?}: {err:e}");
            compared += 1;
            let k = kinds(&run(&plant, &levels, &theta, sim).unwrap().1);
            reversals += k.contains(&EventKind::VelocityZero { reversal: true, sticks: false }) as usize;
            stops += k.contains(&EventKind::VelocityZero { reversal: false, sticks: true }) as usize;
            spring_breakaways += k.contains(&EventKind::Breakaway { by_switch: false }) as usize;
            switch_breakaways += k.contains(&EventKind::Breakaway { by_switch: true }) as usize;
        }
        let count = |s: Skip| skipped.iter().filter(|k| **k == s).count();
        eprintln!(
            "compared {compared} of {cases}; skipped: {} failed runs, {} structure changes, {} simulation jumps",
            count(Skip::Failed),
            count(Skip::Structure),
            count(Skip::Jump)
        );
        eprintln!("compared cases with reversals {reversals}, stops {stops}, spring breakaways {spring_breakaways}, switch breakaways {switch_breakaways}");
        assert!(compared >= cases * 9 / 10, "only {compared} of {cases} random cases kept their structure");
        assert!(reversals >= 20 && stops >= 20 && spring_breakaways >= 10 && switch_breakaways >= 10, "{reversals} {stops} {spring_breakaways} {switch_breakaways}");
    }

    #[test]
    fn final_time_column_is_the_vector_field_at_the_end() {
        let plant = Plant::new(&System::benchmark());
        let input = Input::bang_bang(1.0, &[1.8, 3.1]);
        let traj = plant.simulate(&input, 4.0).unwrap();
        let j = final_state_jacobian(&plant, &input, &traj);
        let last = traj.segments.last().unwrap();
        let f = field(&plant, last.mode, last.u, &traj.final_state);
        assert_eq!(j.column(2), f.column(0));
    }

    #[test]
    fn switch_at_or_after_the_final_time_has_a_zero_column() {
        let plant = Plant::new(&System::benchmark());
        for times in [vec![1.0, 2.5, 3.0], vec![1.0, 3.0, 7.0]] {
            let input = Input::bang_bang(1.0, &times);
            let traj = plant.simulate(&input, 3.0).unwrap();
            let j = final_state_jacobian(&plant, &input, &traj);
            for (i, t) in times.iter().enumerate() {
                assert_eq!(j.column(i).amax() == 0.0, *t >= 3.0, "switch {t}: {j}");
            }
        }
    }

    #[test]
    fn coincident_switch_columns_sum_to_the_derivative_of_moving_them_together() {
        // Levels U, -U, U with both switches at 2: the -U level has zero length and the input
        // does not change, yet each switch time has its own (opposite) column.
        let plant = Plant::new(&System::benchmark());
        let input = Input::bang_bang(1.0, &[2.0, 2.0]);
        let traj = plant.simulate(&input, 4.0).unwrap();
        let j = final_state_jacobian(&plant, &input, &traj);
        assert!(j.iter().all(|v| v.is_finite()));
        assert!(j.column(0).amax() > 0.1, "{j}");
        assert!((j.column(0) + j.column(1)).amax() < 1e-15, "{j}");
        // One-sided check: moving the first switch earlier opens the -U level.
        let h = 1e-6;
        let earlier = plant.simulate(&Input::bang_bang(1.0, &[2.0 - h, 2.0]), 4.0).unwrap();
        let fd = (&traj.final_state - earlier.final_state) / h;
        assert!((j.column(0) - &fd).amax() < 1e-5 * j.amax(), "{j} {fd}");
    }

    #[test]
    fn stop_exactly_at_the_final_time_gives_the_derivative_of_the_run_that_stops_after_it() {
        // At the optimum the actuated mass comes to rest at t_f: the plain simulation may take
        // that stop at t_f, the solver's residual does not. Either way the Jacobian is finite,
        // and the two agree when the stop falls on t_f.
        let sys = System::benchmark();
        let plant = Plant::new(&sys);
        let sol = solve(&sys, 1.0, None).unwrap();
        let mut theta = sol.control_switches.clone();
        theta.push(sol.final_time);
        let levels = bang_bang_levels(1.0, 3);
        let (input, plain) = run(&plant, &levels, &theta, Sim::Plain).unwrap();
        let (_, slide) = run(&plant, &levels, &theta, Sim::SlideAfterLast).unwrap();
        let jp = final_state_jacobian(&plant, &input, &plain);
        let js = final_state_jacobian(&plant, &input, &slide);
        assert!(jp.iter().chain(js.iter()).all(|v| v.is_finite()));
        if plain.events.last().is_some_and(|e| e.time >= sol.final_time) {
            assert!((&jp - &js).amax() <= 1e-12 * js.amax(), "{jp} {js}");
        }
    }

    #[test]
    fn mismatched_trajectory_or_input_gives_zeros_without_panicking() {
        let plant = Plant::new(&System::benchmark());
        let three = System::new(SystemParams { masses: vec![1.0, 1.0, 1.0], stiffness: vec![1.0, 1.0], ..Default::default() }).unwrap();
        let input = Input::bang_bang(1.0, &[1.0, 2.0, 3.0]);
        let other = Plant::new(&three).simulate(&input, 4.0).unwrap();
        assert_eq!(final_state_jacobian(&plant, &input, &other), DMatrix::zeros(4, 4));
        let bad = Input { times: vec![1.0], levels: vec![1.0] };
        let traj = plant.simulate(&input, 4.0).unwrap();
        assert_eq!(final_state_jacobian(&plant, &bad, &traj), DMatrix::zeros(4, 2));
        let empty = Trajectory { segments: vec![], events: vec![], final_state: DVector::zeros(4), end: 1.0, slid_through: None, grazes: vec![] };
        assert_eq!(final_state_jacobian(&plant, &input, &empty), DMatrix::zeros(4, 4));
        // Non-finite times inside a trajectory: no panic.
        let mut broken = traj.clone();
        broken.segments[1].end = f64::NAN;
        broken.end = f64::INFINITY;
        let _ = final_state_jacobian(&plant, &input, &broken);
    }
}
