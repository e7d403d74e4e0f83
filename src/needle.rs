//! Pontryagin's sign condition checked by needle variations, for problems whose costate jumps
//! are not derived (the robust problem with friction, [`crate::robust`]).
//!
//! A bang-bang profile `theta = [T_1 .. T_n, t_f]` solves `R(theta) = 0` (final state, and for
//! the robust problem the flexible part of `dx/dk`), as many equations as unknowns. Flipping
//! the input on a short interval of width `eps` at an instant `tau` (a needle variation)
//! changes the residual by `eps w(tau) + O(eps^2)`; bringing the profile back to `R = 0` with
//! its own unknowns (`J dtheta = -eps w`, `J = dR/dtheta`) changes the final time by
//! `dt_f = -eps e^T J^{-1} w = eps nu^T w(tau)`, with `nu` the solution of `J^T nu = -e`
//! (`e` picks `t_f`). So a profile can be optimal only if `nu^T w(tau) >= 0` at every `tau`:
//! this is Pontryagin's principle itself (its proof is this variation), with `nu` the costate at
//! `t_f` scaled by `H = 0` (the `t_f` column of `J^T nu = -e` reads `1 + nu^T R_tf = 0`) and the
//! switch columns `B^T lambda(T_i) = 0`. Where the costate is smooth,
//! `nu^T w(tau) = -2 u(tau) B^T lambda(tau)`, so [`switching_function`] reports
//! `B^T lambda(tau) = -nu^T w(tau) / (2 u(tau))`, on the plain certificate's scale (tested
//! against it on profiles with reversals and stuck intervals, where [`crate::certificate`]
//! propagates the costate with its derived jumps).
//!
//! `w(tau)` comes from a simulation with a pulse of width `h` centred at `tau`,
//! `w = (R(theta with the pulse) - R(theta)) / h`, accurate to first order in `h` (the
//! pulse's own second-order effect); with [`WIDTH`] the switching function agrees with the
//! costate's to about `2e-5` of its largest value on the tests' light pushed mass, and the sign
//! check allows [`SIGN_MARGIN`] for it. The limit `eps -> 0` is what counts, so a pulse must not change the run's
//! friction structure (just after a breakaway, where `v_s` is still tiny, a pulse of the
//! opposite input can stop the mass again): a run with the pulse must have exactly two events
//! more than the run without (its two switches); where it has not, the widths are divided by
//! [`NARROWER`], at most [`NARROWINGS`] times, and the instant is skipped after that. The check is sampled ([`SAMPLES_PER_SEGMENT`] instants on every sliding segment,
//! clear of its ends, where a pulse would straddle an event), not the plain certificate's exact
//! root search: a wrong-sign interval shorter than the spacing can slip through.

use nalgebra::{DMatrix, DVector};

use crate::simulation::{Mode, Trajectory};
use crate::solution::Certificate;

/// Width `h` of the needle pulses, relative to `t_f`.
const WIDTH: f64 = 1e-6;

/// Factor by which the pulse widths shrink where a pulse changes the friction structure.
const NARROWER: f64 = 16.0;

/// Most narrowings of the pulse widths at one instant.
const NARROWINGS: usize = 3;

/// A residual function for the needle check: `R(theta)` and the number of events of its run.
pub type Residual<'a> = &'a dyn Fn(&[f64]) -> Option<(DVector<f64>, usize)>;

/// Instants per sliding segment at which [`certify`] evaluates the switching function.
pub const SAMPLES_PER_SEGMENT: usize = 12;

/// Relative margin of the sign check: `B^T lambda` may be as far as this times its largest
/// sampled size on the wrong side (the finite differences are accurate to a few `1e-5` of it).
const SIGN_MARGIN: f64 = 1e-4;

/// `theta` with the input flipped on `[tau - h / 2, tau + h / 2]` (two switch times inserted),
/// or `None` when that interval is not strictly between two of its times.
pub(crate) fn with_pulse(theta: &[f64], tau: f64, h: f64) -> Option<Vec<f64>> {
    let n = theta.len() - 1;
    let (a, b) = (tau - 0.5 * h, tau + 0.5 * h);
    let i = theta[..n].partition_point(|&s| s < tau);
    let lo = if i > 0 { theta[i - 1] } else { 0.0 };
    if !(lo < a && b < theta[i]) {
        return None;
    }
    let mut out = Vec::with_capacity(theta.len() + 2);
    out.extend_from_slice(&theta[..i]);
    out.extend([a, b]);
    out.extend_from_slice(&theta[i..]);
    Some(out)
}

/// Largest `|J^T nu + e|` (`e` has size 1) at which a profile with more unknowns than
/// equations counts as stationary.
pub const STATIONARITY: f64 = 1e-6;

/// The multiplier `nu`: `J^T nu = -e` (`e` the unit vector of `t_f`), exactly for a square
/// problem; with more unknowns than equations in the least-squares sense, and then only where
/// the profile is stationary ([`STATIONARITY`]: the final time cannot be shortened to first
/// order by moving the switches along `R = 0`). `Err` says why not.
pub(crate) fn multiplier(jacobian: &DMatrix<f64>) -> Result<DVector<f64>, String> {
    let (rows, cols) = jacobian.shape();
    if rows == 0 || rows > cols {
        return Err(format!("it has {rows} equations for {cols} unknowns"));
    }
    let mut e = DVector::zeros(cols);
    e[cols - 1] = -1.0;
    let nu = if rows == cols {
        jacobian.transpose().lu().solve(&e).ok_or("its Jacobian is singular")?
    } else {
        let svd = jacobian.transpose().svd(true, true);
        let smax = svd.singular_values.max();
        let nu = svd.solve(&e, 1e-13 * smax).map_err(|_| "its Jacobian is singular")?;
        let off = (jacobian.transpose() * &nu - &e).amax();
        if !(off <= STATIONARITY) {
            return Err(format!("it is not stationary (the switches can still move along the conditions to shorten t_f: |J^T nu + e| = {off:.1e})"));
        }
        nu
    };
    if nu.iter().all(|v| v.is_finite()) {
        Ok(nu)
    } else {
        Err("its Jacobian is singular".into())
    }
}

/// `B^T lambda(tau)` at each of `taus` from needle variations of the profile `theta` of the
/// problem `residual(theta) = 0` with Jacobian `jacobian` (square, or with more unknowns at a
/// stationary profile; see the module docs);
/// `level(tau)` is the input there. `None` for an instant where a pulse does not fit between
/// the profile's times, a perturbed run fails or every width tried changes the friction
/// structure, and for all of them when `J` is singular.
pub fn switching_function(residual: Residual, theta: &[f64], jacobian: &DMatrix<f64>, level: &dyn Fn(f64) -> f64, taus: &[f64]) -> Vec<Option<f64>> {
    match multiplier(jacobian) {
        Ok(nu) => needle_values(residual, theta, &nu, level, taus, false),
        Err(_) => vec![None; taus.len()],
    }
}

/// [`switching_function`] with the multiplier `nu` ([`multiplier`]); with `extrapolated`, from
/// pulses of width `h` and `2h`, `w = 2 D(h) - D(2h)` (second order in `h`, one more run per
/// instant: for the tests that compare it with the derived costates).
fn needle_values(residual: Residual, theta: &[f64], nu: &DVector<f64>, level: &dyn Fn(f64) -> f64, taus: &[f64], extrapolated: bool) -> Vec<Option<f64>> {
    let none = vec![None; taus.len()];
    if theta.len() < 2 {
        return none;
    }
    let Some((r0, events)) = residual(theta) else { return none };
    let difference = |tau: f64, width: f64| -> Option<DVector<f64>> {
        let (r, e) = residual(&with_pulse(theta, tau, width)?)?;
        (e == events + 2).then(|| (r - &r0) / width)
    };
    taus.iter()
        .map(|&tau| {
            let mut h = WIDTH * theta[theta.len() - 1];
            for _ in 0..=NARROWINGS {
                let w = if extrapolated { difference(tau, h).zip(difference(tau, 2.0 * h)).map(|(one, two)| 2.0 * one - two) } else { difference(tau, h) };
                if let Some(w) = w {
                    let u = level(tau);
                    return (u != 0.0).then(|| -nu.dot(&w) / (2.0 * u));
                }
                h /= NARROWER;
            }
            None
        })
        .collect()
}

/// The instants at which [`certify`] samples `traj`: [`SAMPLES_PER_SEGMENT`] evenly spaced
/// ones on each sliding segment, each at least four pulse widths from the segment's ends.
pub fn sample_instants(traj: &Trajectory, final_time: f64) -> Vec<f64> {
    let clear = 4.0 * WIDTH * final_time;
    let mut out = Vec::new();
    for seg in traj.segments.iter().filter(|s| s.mode != Mode::Stuck && s.u != 0.0) {
        let (a, b) = (seg.start + clear, seg.end - clear);
        if !(a < b) {
            continue;
        }
        for j in 0..SAMPLES_PER_SEGMENT {
            out.push(a + (b - a) * (j as f64 + 0.5) / SAMPLES_PER_SEGMENT as f64);
        }
    }
    out
}

/// Pontryagin's sign condition `u = -U sign(B^T lambda)` checked by needle variations at the
/// [`sample_instants`] of `traj` (the run of `theta`), for the square problem
/// `residual(theta) = 0` with Jacobian `jacobian`. `max_abs_hamiltonian` is NaN: no costate is
/// propagated (`H = 0` at `t_f` holds by construction of `nu`). `what` names the problem in the
/// note.
pub fn certify(residual: Residual, theta: &[f64], jacobian: &DMatrix<f64>, traj: &Trajectory, what: &str) -> Certificate {
    let fail = |note: String| Certificate { certified: false, switching_function_ok: false, max_abs_hamiltonian: f64::NAN, note: Some(note), ..Default::default() };
    let nu = match multiplier(jacobian) {
        Ok(nu) => nu,
        Err(why) => return fail(format!("the needle check of {what} cannot be made: {why}")),
    };
    let n = theta.len() - 1;
    let input = crate::simulation::Input::bang_bang(1.0, &theta[..n]);
    let level = |t: f64| input.level_at(t);
    let taus = sample_instants(traj, theta[n]);
    let values = needle_values(residual, theta, &nu, &level, &taus, false);
    // (instants where no pulse width kept the friction structure are skipped; all of them is a
    // failure)
    let g: Vec<(f64, f64)> = taus.iter().zip(&values).filter_map(|(&t, v)| v.map(|v| (t, v))).collect();
    if g.len() * 2 < taus.len() {
        return fail(format!("the needle check of {what} cannot be made: {} of {} perturbed runs failed", taus.len() - g.len(), taus.len()));
    }
    let scale = g.iter().fold(0.0_f64, |m, v| m.max(v.1.abs()));
    // -sign(u) B^T lambda, most negative first.
    let worst = g.iter().map(|&(t, v)| (t, -level(t).signum() * v)).min_by(|a, b| a.1.total_cmp(&b.1));
    let note = match worst {
        Some((t, v)) if v < -SIGN_MARGIN * scale.max(1e-300) => Some(format!(
            "B^T lambda has the wrong sign at t = {} by needle variations of {what} (a pulse of the opposite input there shortens t_f to first order), so a faster manoeuvre exists",
            crate::error::human(t)
        )),
        _ => None,
    };
    Certificate { certified: note.is_none(), switching_function_ok: note.is_none(), max_abs_hamiltonian: f64::NAN, note, ..Default::default() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{System, SystemParams};
    use crate::sensitivity::final_state_jacobian;
    use crate::simulation::Plant;
    use crate::solver::{residual_run, simulate_theta};

    /// Needle values against the plain certificate's costate (with its derived jumps), on the
    /// plain optimum of `sys` at `d`; returns how many instants were compared.
    fn agrees_with_the_costate(sys: &System, d: f64) -> usize {
        let sol = crate::solve(sys, d, None).unwrap();
        assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
        agrees_on(sys, d, &sol)
    }

    /// [`agrees_with_the_costate`] on a given certified solution.
    fn agrees_on(sys: &System, d: f64, sol: &crate::Solution) -> usize {
        let plant = Plant::new(sys);
        let theta = sol.profile().unknowns();
        let target = sys.target(d);
        let residual = |th: &[f64]| residual_run(&plant, th).map(|(_, tr)| (&tr.final_state - &target, tr.events.len()));
        let (input, run) = residual_run(&plant, &theta).unwrap();
        let j = final_state_jacobian(&plant, &input, &run);
        let traj = simulate_theta(&plant, &theta).unwrap();
        // The exact switching function on a fine grid, and the needle values at the grid's
        // instants that are clear of the segment ends.
        let series = crate::sample(sys, sol, 600).unwrap();
        let clear = 4.0 * WIDTH * sol.final_time;
        let inside = |t: f64| traj.segments.iter().any(|s| s.mode != Mode::Stuck && s.start + clear < t && t < s.end - clear);
        let picked: Vec<(f64, f64)> = series.time.iter().zip(&series.switching_function).filter(|(t, _)| inside(**t)).map(|(t, g)| (*t, *g)).collect();
        let taus: Vec<f64> = picked.iter().map(|p| p.0).collect();
        let level = |t: f64| input.level_at(t);
        let scale = picked.iter().fold(0.0_f64, |m, p| m.max(p.1.abs()));
        // The extrapolated values to 1e-7 of the scale (second order in the pulse width),
        // the certificate's own to 1e-4 (first order: the margin of its sign check).
        let sharp = needle_values(&residual, &theta, &multiplier(&j).unwrap(), &level, &taus, true);
        let plain = switching_function(&residual, &theta, &j, &level, &taus);
        for (((t, exact), got), rough) in picked.iter().zip(&sharp).zip(&plain) {
            let got = got.unwrap_or_else(|| panic!("no needle value at {t}"));
            assert!((got - exact).abs() <= 1e-7 * scale, "t = {t}: needle {got} vs costate {exact} (scale {scale})");
            assert!((rough.unwrap() - exact).abs() <= SIGN_MARGIN * scale, "t = {t}: needle {rough:?} vs costate {exact} (scale {scale})");
        }
        let c = certify(&residual, &theta, &j, &traj, "the plain problem");
        assert!(c.certified, "{:?}", c.note);
        picked.len()
    }

    #[test]
    fn needle_variations_give_the_costate_switching_function_through_reversals_and_sticks() {
        // The paper's benchmark in region I (two velocity reversals, eq. (35)) and in region
        // III (a stuck interval, Figure 10), where the costate jumps at the velocity zeros and
        // the stuck interval's ends (eqs. (59)-(63)).
        let sys = System::benchmark();
        for d in [1.0, 5.0] {
            let sol = crate::solve(&sys, d, None).unwrap();
            assert!(!sol.velocity_zeros.is_empty() || !sol.stuck_intervals.is_empty(), "d = {d}: no event to jump at");
            assert!(agrees_with_the_costate(&sys, d) > 200);
        }
        // A light pushed mass: several reversals.
        let light = System::new(SystemParams { masses: vec![0.3, 2.0], stiffness: vec![2.0], u_max: 1.0, friction: 0.3, ..Default::default() }).unwrap();
        assert!(agrees_with_the_costate(&light, 3.0) > 200);
    }

    #[test]
    fn needle_variations_agree_with_the_costate_on_a_random_sample_with_static_friction() {
        // Independent of the derivation of the costate jumps (src/costate.rs, with static
        // friction above sliding friction too): a seeded sample of the slider box (m1, m2, k,
        // U in [0.1, 5], f_c below U and 0.99, f_s / f_c in [1, 2], d in [0.1, 16]); at every
        // certified answer the needle values equal the certificate's B^T lambda. An answer
        // certified at a grazing stop is a minimum on the kink of t_f there, not a stationary
        // point of the plain problem, which is what the needle check differentiates (since
        // session 34 the dip descent finds one at the draw m = 0.863, 4.034, d = 9.743:
        // 7.479128, faster than the smooth 7.498191 before): it is not compared.
        let mut state: u64 = 0x5eed_2026;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut points, mut compared, mut with_events) = (0, 0, 0);
        for _ in 0..30 {
            let mut r = |lo: f64, hi: f64| lo + (hi - lo) * next();
            let (m1, m2, k, u) = (r(0.1, 5.0), r(0.1, 5.0), r(0.1, 5.0), r(0.1, 5.0));
            let fc = r(0.0, 0.99f64.min(0.99 * u));
            let fs = (fc * r(1.0, 2.0)).min(0.99 * u).max(fc);
            let d = r(0.1, 16.0);
            let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, static_friction: Some(fs), ..Default::default() }).unwrap();
            let Ok(sol) = crate::solve(&sys, d, None) else { continue };
            if !sol.certificate.certified || !sol.certificate.grazes.is_empty() {
                continue;
            }
            points += 1;
            with_events += (!sol.velocity_zeros.is_empty() || !sol.stuck_intervals.is_empty()) as usize;
            compared += agrees_on(&sys, d, &sol);
        }
        assert!(points >= 25 && with_events >= 10 && compared > 25 * 200, "{points} points, {with_events} with events, {compared} instants");
    }

    #[test]
    fn a_profile_that_is_not_an_extremal_fails_the_needle_check() {
        // A light pushed mass, a heavy load: the friction-biased three-switch profile reaches
        // the target exactly but fails the plain certificate (its switching function has the
        // wrong sign in places); the needle check must fail it too, at an instant where the
        // costate's switching function has the wrong sign as well.
        let sys = System::new(SystemParams { masses: vec![0.10406956531645821, 3.730847695543465], stiffness: vec![3.0463745230626698], u_max: 0.5943723014466412, friction: 0.1, ..Default::default() }).unwrap();
        let d = 9.281550430873983;
        let plant = Plant::new(&sys);
        let sol = crate::solve(&sys, d, None).unwrap();
        // (the answer itself is now a faster five-switch profile certified at a grazing stop;
        // the three-switch candidate is still there, not certified)
        let c = sol.candidates.iter().find(|c| c.certified != Some(true) && c.control_switches.len() == 3).expect("an uncertified three-switch candidate");
        let mut theta = c.control_switches.clone();
        theta.push(c.final_time);
        let traj = simulate_theta(&plant, &theta).unwrap();
        let exact = crate::certificate::certify(&plant, &traj);
        assert!(!exact.certified && exact.note.as_ref().unwrap().contains("wrong sign"), "{exact:?}");
        let target = sys.target(d);
        let residual = |th: &[f64]| residual_run(&plant, th).map(|(_, tr)| (&tr.final_state - &target, tr.events.len()));
        let (input, run) = residual_run(&plant, &theta).unwrap();
        let j = final_state_jacobian(&plant, &input, &run);
        let needle = certify(&residual, &theta, &j, &traj, "the plain problem");
        assert!(!needle.certified && needle.note.as_ref().unwrap().contains("wrong sign"), "{needle:?}");
        // A singular Jacobian is refused.
        let zero = DMatrix::zeros(4, 4);
        let refused = certify(&residual, &theta, &zero, &traj, "the plain problem");
        assert!(!refused.certified && refused.note.as_ref().unwrap().contains("singular"), "{refused:?}");
    }
}
