//! More switches than the state dimension minus one: when no candidate with `2p - 1` switches
//! is certified, a pair of switches is inserted where the switching function has the wrong
//! sign, and Newton solves the larger problem with the extra Pontryagin conditions.
//!
//! With `n` switches the unknowns `theta = [T_1 .. T_n, t_f]` are `n + 1`; the final state
//! gives `2p` equations, so `e = n + 1 - 2p` more are needed. They come from the costate: the
//! conditions on `z = [lambda(t_f); nu]` ([`crate::costate`]: `B^T lambda(T_i) = 0` at each
//! switch, `lambda_{p+s}(T^-) = 0` at each of the `m` stick starts) are `n + m` homogeneous
//! rows in `2p + m` unknowns, and an extremal needs a non-zero solution. Smoothly:
//! - `e` of the switch rows are set aside (the *residual switches*, fixed for one Newton run);
//!   the other `2p - 1 + m` rows have a one-dimensional null space, spanned by `v`;
//! - `z = -v / (lambda_v(0)^T f_0)`, so that `H(0) = 1 + lambda(0)^T f_0 = 0` (which also
//!   fixes the sign of the SVD's vector);
//! - the residuals are `U max(d, 1) B^T lambda(T_i)` at the residual switches, `lambda` from
//!   that `z` (dimensionless, scaled like the final-state residual, so that Newton's one
//!   tolerance [`super::RESIDUAL_TOLERANCE`] serves both).
//!
//! Where they and the final-state residual vanish, the whole conditions matrix has the null
//! vector `z`: the profile is an extremal with `n` switches, which [`crate::certificate`]
//! then checks like any other. The Jacobian's final-state rows are the exact ones
//! ([`crate::sensitivity`]); the costate rows are forward differences (this path is rare).
//! The residual is evaluated on whatever friction structure the simulation finds (the stick
//! count `m` may change between iterations); a finite-difference step that changes it is
//! retried on the other side, and fails the Jacobian if both sides change it.

use nalgebra::{DMatrix, DVector};

use super::{newton_friction, residual_run, residual_run_near, simulate_theta, MAX_NEWTON_ITERATIONS, RESIDUAL_TOLERANCE};
use crate::certificate::{certify, wrong_signs, WrongSign};
use crate::costate::{normalise, null_vector, tagged_conditions, Condition, Conditions};
use crate::newton::{forward_jacobian_parallel, newton, NewtonOutcome};
use crate::parallel::share;
use crate::profile::admissible;
use crate::sensitivity::final_state_jacobian;
use crate::simulation::{Input, Plant, Trajectory};
use crate::solution::Certificate;

/// Relative step of the forward differences of the costate rows.
const FD_STEP: f64 = 1e-7;

/// Most combinations of residual switches compared when they are chosen by conditioning.
const MAX_COMBINATIONS: usize = 256;

/// Most switches a profile may have (`2p - 1` plus two inserted pairs).
pub(crate) fn max_switches(plant: &Plant) -> usize {
    plant.system().dim() + 3
}

/// The extra conditions of a profile with more than `2p - 1` switches, on its residual run
/// `traj`: `U max(d, 1) B^T lambda(T_i)` for each switch `i` of `residual_switches`, with
/// `z = [lambda(t_f); nu]` the null vector of the other condition rows scaled by `H(0) = 0`.
/// Also returns the rows' tags (the friction structure the conditions saw). `None` when a
/// residual switch has no row (it falls in a stuck interval), the other rows do not leave
/// exactly one free direction, or `H(0) = 0` cannot be met.
pub(crate) fn extra_conditions(plant: &Plant, d: f64, traj: &Trajectory, residual_switches: &[usize]) -> Option<(DVector<f64>, Vec<Condition>)> {
    let Conditions { matrix: c, tags, initial } = tagged_conditions(plant, traj).ok()?;
    let cols = c.ncols();
    let mut basis: Vec<usize> = Vec::with_capacity(tags.len());
    let mut residual: Vec<Option<usize>> = vec![None; residual_switches.len()];
    for (row, tag) in tags.iter().enumerate() {
        let slot = match tag {
            Condition::Switch(s) => residual_switches.iter().position(|r| r == s),
            Condition::Stick(_) => None,
        };
        match slot {
            Some(j) => residual[j] = Some(row),
            None => basis.push(row),
        }
    }
    if basis.len() + 1 != cols {
        return None;
    }
    let residual: Vec<usize> = residual.into_iter().collect::<Option<_>>()?;
    let v = null_vector(&c.select_rows(&basis)).ok()?;
    let z = normalise(plant, traj, &initial, v).ok()?;
    let scale = plant.system().u_max() * d.max(1.0);
    let r = DVector::from_iterator(residual.len(), residual.iter().map(|&i| scale * (c.row(i) * &z)[0]));
    r.iter().all(|v| v.is_finite()).then_some((r, tags))
}

/// The residual switches whose set-aside leaves the best-conditioned null space (largest
/// second-smallest over largest singular value of the other rows) on `traj`; `None` when
/// no choice leaves a single free direction.
fn residual_switches_by_conditioning(plant: &Plant, traj: &Trajectory, switches: usize, extra: usize) -> Option<Vec<usize>> {
    let Conditions { matrix: c, tags, .. } = tagged_conditions(plant, traj).ok()?;
    let cols = c.ncols();
    let mut best: Option<(f64, Vec<usize>)> = None;
    let mut pick: Vec<usize> = (0..extra).collect();
    for _ in 0..MAX_COMBINATIONS {
        if pick.len() > switches {
            break;
        }
        let basis: Vec<usize> = (0..tags.len()).filter(|&r| !matches!(tags[r], Condition::Switch(s) if pick.contains(&s))).collect();
        let excluded = tags.len() - basis.len();
        if excluded == extra && basis.len() + 1 == cols {
            let mut sq = DMatrix::zeros(cols, cols);
            sq.view_mut((0, 0), (basis.len(), cols)).copy_from(&c.select_rows(&basis));
            let mut sv: Vec<f64> = sq.singular_values().iter().copied().collect();
            sv.sort_by(|a, b| a.total_cmp(b));
            let quality = sv.get(1).copied().unwrap_or(0.0) / sv.last().copied().unwrap_or(1.0).max(1e-300);
            if quality.is_finite() && best.as_ref().map_or(true, |(q, _)| quality > *q) {
                best = Some((quality, pick.clone()));
            }
        }
        // Next combination in lexicographic order.
        let Some(i) = (0..extra).rev().find(|&i| pick[i] < switches - extra + i) else { break };
        pick[i] += 1;
        for j in i + 1..extra {
            pick[j] = pick[j - 1] + 1;
        }
    }
    best.filter(|(q, _)| *q >= 1e-9).map(|(_, p)| p)
}

/// Newton on the final state and the extra conditions, for a profile with more than `2p - 1`
/// switches (with exactly `2p - 1` it is [`newton_friction`]). `residual_switches`: which
/// switch rows are residuals (chosen by conditioning at `theta0` when `None` or of the wrong
/// size).
pub(crate) fn newton_augmented(plant: &Plant, d: f64, theta0: Vec<f64>, residual_switches: Option<Vec<usize>>) -> NewtonOutcome {
    let dim = plant.system().dim();
    let fail = |theta: Vec<f64>| NewtonOutcome { theta, residual: f64::INFINITY, iterations: 0, converged: false, jacobian: None };
    if theta0.len() < 2 {
        return fail(theta0);
    }
    let n = theta0.len() - 1;
    if n < dim {
        return newton_friction(plant, d, theta0, None);
    }
    if n > max_switches(plant) {
        return fail(theta0);
    }
    let extra = n + 1 - dim;
    let residual = match residual_switches.filter(|r| r.len() == extra && r.iter().all(|&s| s < n)) {
        Some(r) => r,
        None => match residual_run(plant, &theta0).and_then(|(_, traj)| residual_switches_by_conditioning(plant, &traj, n, extra)) {
            Some(r) => r,
            None => return fail(theta0),
        },
    };
    let target = plant.system().target(d);
    let tol = RESIDUAL_TOLERANCE * d.max(1.0);
    let mut last: Option<(Vec<f64>, Input, Trajectory)> = None;
    newton(
        |th, jac| {
            let (input, traj) = match last.take() {
                Some((t, input, traj)) if t == th => (input, traj),
                _ => residual_run(plant, th)?,
            };
            let (costate_rows, tags) = extra_conditions(plant, d, &traj, &residual)?;
            let mut r = DVector::zeros(n + 1);
            r.rows_mut(0, dim).copy_from(&(&traj.final_state - &target));
            r.rows_mut(dim, extra).copy_from(&costate_rows);
            let j = if jac {
                let fd = forward_jacobian_parallel(
                    &|p: &[f64]| {
                        let t = residual_run_near(plant, p, (th, &input, &traj))?;
                        let (e, g) = extra_conditions(plant, d, &t, &residual)?;
                        (g == tags).then_some(e)
                    },
                    th,
                    &costate_rows,
                    FD_STEP,
                );
                fd.map(|fd| {
                    let mut j = DMatrix::zeros(n + 1, n + 1);
                    j.view_mut((0, 0), (dim, n + 1)).copy_from(&final_state_jacobian(plant, &input, &traj));
                    j.view_mut((dim, 0), (extra, n + 1)).copy_from(&fd);
                    j
                })
            } else {
                None
            };
            last = Some((th.to_vec(), input, traj));
            Some((r, j))
        },
        theta0,
        tol,
        MAX_NEWTON_ITERATIONS,
        false,
        None,
    )
}

/// Most projected-gradient steps of [`descend`].
const DESCENT_STEPS: usize = 60;

/// Most simulations one [`descend`] may run (its restorations included).
const DESCENT_SIMULATIONS: usize = 400;

/// Most Gauss-Newton iterations of one [`restore`].
const RESTORE_ITERATIONS: usize = 8;

/// Equations that hold on a manifold of profiles: `R(theta)`, and its Jacobian when asked (the
/// evaluation of [`crate::newton::newton`]): the final state minus the target for the plain
/// problem ([`plain_constraints`]), with the flexible part of `dx/dk` for the robust one.
pub(crate) type Constraints<'a> = &'a mut dyn FnMut(&[f64], bool) -> Evaluation;

/// What a [`Constraints`] evaluation gives: `R(theta)` and, when asked, its Jacobian; `None`
/// where `theta` cannot be evaluated.
pub(crate) type Evaluation = Option<(DVector<f64>, Option<DMatrix<f64>>)>;

/// A second evaluator of the same [`Constraints`], for the helper thread
/// ([`crate::parallel::share`]).
pub(crate) type SpareConstraints<'a> = &'a mut (dyn FnMut(&[f64], bool) -> Evaluation + Send);

/// The plain problem's [`Constraints`]: final state minus target, exact Jacobian
/// ([`final_state_jacobian`]); the run of the last evaluation is kept, so that its Jacobian
/// costs no second simulation.
fn plain_constraints<'a>(plant: &'a Plant, d: f64) -> impl FnMut(&[f64], bool) -> Option<(DVector<f64>, Option<DMatrix<f64>>)> + 'a {
    let target = plant.system().target(d);
    let mut last: Option<(Vec<f64>, Input, Trajectory)> = None;
    move |th: &[f64], jac: bool| {
        let (input, traj) = match last.take() {
            Some((t, input, traj)) if t == th => (input, traj),
            _ => residual_run(plant, th)?,
        };
        let r = &traj.final_state - &target;
        let j = jac.then(|| final_state_jacobian(plant, &input, &traj));
        last = Some((th.to_vec(), input, traj));
        Some((r, j))
    }
}

/// [`restore_on`] for the plain problem.
fn restore(plant: &Plant, d: f64, theta: Vec<f64>, tol: f64, budget: &mut usize) -> Option<(Vec<f64>, DMatrix<f64>)> {
    restore_on(&mut plain_constraints(plant, d), theta, tol, budget)
}

/// `R(theta)` without its Jacobian, spending one of `budget`.
fn value(eval: Constraints, theta: &[f64], budget: &mut usize) -> Option<DVector<f64>> {
    *budget = budget.checked_sub(1)?;
    eval(theta, false).map(|(r, _)| r)
}

/// The Jacobian of `eval` at `theta` (not counted in any budget: the plain problem's comes
/// from the run just made).
fn jacobian_at(eval: Constraints, theta: &[f64]) -> Option<DMatrix<f64>> {
    eval(theta, true).and_then(|(_, j)| j)
}

/// Brings `theta` back to `R = 0` (every residual within `tol`) by minimum-norm Gauss-Newton
/// steps with the Jacobian of `eval`; returns the point and its Jacobian. Each evaluation of
/// `R` spends one of `budget`.
pub(crate) fn restore_on(eval: Constraints, theta: Vec<f64>, tol: f64, budget: &mut usize) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let theta = restore_point(eval, theta, tol, budget)?;
    let j = jacobian_at(eval, &theta)?;
    Some((theta, j))
}

/// [`restore_on`] without the Jacobian at the restored point (`eval` was last evaluated
/// there, so [`jacobian_at`] gives it without a new run): for trial points that may be
/// dropped, as most of [`Compass`]'s are.
fn restore_point(eval: Constraints, mut theta: Vec<f64>, tol: f64, budget: &mut usize) -> Option<Vec<f64>> {
    let mut r = value(eval, &theta, budget)?;
    for _ in 0..RESTORE_ITERATIONS {
        if r.amax() <= tol {
            return Some(theta);
        }
        let j = jacobian_at(eval, &theta)?;
        let svd = j.svd(true, true);
        let smax = svd.singular_values.max();
        let delta = svd.solve(&(-&r), 1e-13 * smax).ok()?;
        let mut accepted = false;
        let mut alpha = 1.0;
        for _ in 0..6 {
            let trial: Vec<f64> = theta.iter().zip(delta.iter()).map(|(t, s)| t + alpha * s).collect();
            if let Some(rt) = value(eval, &trial, budget) {
                if rt.amax() < r.amax() {
                    (theta, r) = (trial, rt);
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            return None;
        }
    }
    (r.amax() <= tol).then_some(theta)
}

/// [`descend_on`] for the plain problem (restored to `1e3` times the solver's tolerance:
/// Newton polishes the end point).
fn descend(plant: &Plant, d: f64, theta0: Vec<f64>, iterations: &mut usize) -> Option<Vec<f64>> {
    descend_on(&mut plain_constraints(plant, d), theta0, 1e3 * RESIDUAL_TOLERANCE * d.max(1.0), iterations)
}

/// Descends on `t_f` along the manifold `R = 0` of `eval` (for the plain problem, the profiles
/// that reach the target) by projected gradient: the step is minus the final-time direction
/// projected on the null space of the Jacobian, then [`restore_on`] brings the point back to
/// `R = 0` within `tol`. A wrong-sign switching
/// function means that a needle variation there shortens `t_f` to first order, so from a thin
/// inserted pulse this widens it and moves the other switches accordingly, towards an
/// extremal with these switches (where the projected gradient vanishes); Newton then
/// polishes. Bounded by [`DESCENT_STEPS`] and [`DESCENT_SIMULATIONS`]; it stops early where
/// `t_f` is not smooth (a grazing event), returning the last point. `None` when the start
/// cannot be brought to the target.
fn descend_on(eval: Constraints, theta0: Vec<f64>, tol: f64, iterations: &mut usize) -> Option<Vec<f64>> {
    let mut budget = DESCENT_SIMULATIONS;
    let (mut theta, mut j) = restore_on(eval, theta0, tol, &mut budget)?;
    let n = theta.len() - 1;
    let mut alpha = f64::NAN;
    for _ in 0..DESCENT_STEPS {
        *iterations += 1;
        let mut e = DVector::zeros(n + 1);
        e[n] = 1.0;
        let Some(g) = project(&j, &e).map(|p| -p) else { break };
        let gmax = g.amax();
        if !(gmax > 1e-10) {
            break;
        }
        if !alpha.is_finite() {
            // First step: move the times by at most a fiftieth of the smallest gap.
            let gap = theta.windows(2).map(|w| w[1] - w[0]).fold(theta[0], f64::min);
            alpha = 0.02 * gap.max(1e-6 * theta[n]) / gmax;
        }
        let mut accepted = false;
        for _ in 0..8 {
            let trial: Vec<f64> = theta.iter().zip(g.iter()).map(|(t, s)| t + alpha * s).collect();
            if admissible(&trial) {
                if let Some((t, jt)) = restore_on(eval, trial, tol, &mut budget) {
                    if t[n] < theta[n] - 1e-4 * alpha * g.norm_squared() {
                        (theta, j) = (t, jt);
                        accepted = true;
                        break;
                    }
                }
            }
            if budget == 0 {
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
        alpha *= 2.0;
    }
    Some(theta)
}

/// Most simulations one [`Compass`] may run (its restorations included).
const COMPASS_SIMULATIONS: usize = 1500;

/// Simulations after which [`descend_starts`] pauses a compass search to polish where it got
/// to (the slider box's slowest solves are compass searches that run out of budget).
const COMPASS_PAUSE: usize = 500;

/// First and smallest step of [`Compass`], relative to `t_f`.
const COMPASS_STEPS: (f64, f64) = (0.02, 1e-7);

/// Descends on `t_f` along the manifold `R = 0` of `eval` by a compass search: from the
/// current profile it tries steps of length `h` along the downhill direction (minus the
/// final-time direction projected on the null space of the Jacobian) and along both signs of
/// every null-space direction ([`null_basis`]), each brought back to `R = 0` by
/// [`restore_on`], and moves to the first that shortens `t_f`; where none does, `h` halves.
/// Unlike [`descend_on`], which stops at the first kink of `t_f` (a change of the friction
/// structure: a stop that appears, a stuck interval that ends), a step here only has to land
/// on a shorter profile, so it crosses kinks. A step that would close a pulse (two switches
/// crossing) is tried as the profile without that pulse instead (once per point and pulse),
/// taken when it lands below both the current profile and `ceiling`: where the descent drives
/// a pulse shut, the search otherwise crawls along the edge of the admissible profiles, the
/// pulse a little thinner at each of hundreds of steps (in the bench's slider-box sample,
/// point 509, 1,500 simulations ended at 5.74776 with a pulse `1.6e-4 t_f` wide, above the
/// certified 5.74669 it was closing on; with the pulse taken out, 19 simulations reach it).
/// The ceiling keeps a descent from a pulse opened at a certified extremal (a dip descent,
/// whose start is slower than the extremal) from falling straight back onto it.
/// Stops when `h` falls below [`COMPASS_STEPS`]`.1 t_f` or after [`COMPASS_SIMULATIONS`]
/// ([`Compass::run`], which can also pause on the way and go on exactly where it paused).
struct Compass {
    /// The point reached, on `R = 0`, and the Jacobian there.
    theta: Vec<f64>,
    j: DMatrix<f64>,
    /// The step length.
    h: f64,
    /// The pulses whose closing was tried from the current point (the profile without one
    /// does not depend on `h`).
    closings: Vec<usize>,
    /// Simulations left of [`COMPASS_SIMULATIONS`].
    budget: usize,
}

impl Compass {
    /// The search from `theta0` brought back to `R = 0` of `eval` (within `tol`).
    fn start(eval: Constraints, theta0: Vec<f64>, tol: f64) -> Option<Self> {
        let mut budget = COMPASS_SIMULATIONS;
        let (theta, j) = restore_on(eval, theta0, tol, &mut budget)?;
        let h = COMPASS_STEPS.0 * theta[theta.len() - 1];
        Some(Self { theta, j, h, closings: Vec::new(), budget })
    }

    /// Runs the search until it stops, or pauses before a step once it has run `pause`
    /// simulations in all; true when it paused. Going on after a pause takes the very steps
    /// that a run without one would have taken.
    fn run(&mut self, eval: Constraints, mut spare: Option<SpareConstraints>, tol: f64, ceiling: f64, pause: usize, iterations: &mut usize) -> bool {
        let Self { theta, j, h, closings, budget } = self;
        let (first, last) = COMPASS_STEPS;
        while *h > last * theta[theta.len() - 1] && *budget > 0 {
            if COMPASS_SIMULATIONS - *budget >= pause {
                return true;
            }
            *iterations += 1;
            let n = theta.len() - 1;
            let Some(basis) = null_basis(j) else { break };
            let mut e = DVector::zeros(n + 1);
            e[n] = 1.0;
            let mut directions: Vec<DVector<f64>> = Vec::with_capacity(1 + 2 * basis.ncols());
            if let Some(g) = project(j, &e).filter(|g| g.norm() > 1e-12) {
                directions.push(-g.normalize());
            }
            for c in basis.column_iter() {
                let c = c.normalize();
                directions.push(-&c);
                directions.push(c);
            }
            // The step's trial points in order (a closing once per point and pulse), each with
            // the level it must end below.
            let mut trials: Vec<(Vec<f64>, f64)> = Vec::with_capacity(directions.len());
            for v in &directions {
                let trial: Vec<f64> = theta.iter().zip(v.iter()).map(|(t, s)| t + *h * s).collect();
                if admissible(&trial) {
                    trials.push((trial, theta[n] * (1.0 - 1e-12)));
                } else if let Some(k) = closed_pulse(&trial).filter(|k| !closings.contains(k)) {
                    closings.push(k);
                    trials.push(([&theta[..k], &theta[k + 2..]].concat(), theta[n].min(ceiling * (1.0 - 1e-7))));
                }
            }
            // The first trial that lands below its level is the step. With a spare evaluator
            // the trials are shared out between this thread and the helper, each from the
            // budget left at the step's start ([`share`]; those after one that lands are given
            // up): a trial's outcome is the one it would have had in turn wherever it used no
            // more than the budget left after the trials before it (else it runs again, in
            // turn, as does every trial given up).
            let now = *budget;
            let mut ready = match spare.as_deref_mut() {
                Some(spare) if trials.len() > 1 => share(
                    trials.len(),
                    &mut |i, cancelled| attempt(&mut |th: &[f64], jac| if cancelled() { None } else { eval(th, jac) }, &trials[i], tol, now),
                    &mut |i, cancelled| attempt(&mut |th: &[f64], jac| if cancelled() { None } else { spare(th, jac) }, &trials[i], tol, now),
                    &|(found, _)| found.is_some(),
                ),
                _ => Vec::new(),
            };
            let mut moved = false;
            for (k, trial) in trials.iter().enumerate() {
                if moved || *budget == 0 {
                    break;
                }
                let (found, used) = match ready.get_mut(k).and_then(Option::take) {
                    Some((found, used)) if used <= *budget => (found, used),
                    _ => attempt(eval, trial, tol, *budget),
                };
                *budget -= used;
                if let Some((t, jt)) = found {
                    (*theta, *j) = (t, jt);
                    moved = true;
                    closings.clear();
                }
            }
            *h = if moved { (2.0 * *h).min(first * theta[theta.len() - 1]) } else { 0.5 * *h };
        }
        false
    }
}

/// One trial point of [`Compass`]: `trial` brought back to `R = 0` of `eval` ([`restore_point`],
/// from a budget of `budget` simulations), kept with its Jacobian when it is admissible and ends
/// below `below`; with the simulations it used.
#[inline(never)]
fn attempt(eval: Constraints, (trial, below): &(Vec<f64>, f64), tol: f64, mut budget: usize) -> (Option<(Vec<f64>, DMatrix<f64>)>, usize) {
    let start = budget;
    let found = restore_point(eval, trial.clone(), tol, &mut budget).filter(|t| admissible(t) && t[t.len() - 1] < *below).and_then(|t| jacobian_at(eval, &t).map(|jt| (t, jt)));
    (found, start - budget)
}

/// The first switch `k` of `trial` (its switches, then `t_f`) whose pulse with the next one
/// has closed (`trial[k + 1] <= trial[k]`, both switches); `None` where none has (a first
/// switch before 0 or a last one after `t_f` closes no pulse).
fn closed_pulse(trial: &[f64]) -> Option<usize> {
    let n = trial.len() - 1;
    (0..n.saturating_sub(1)).find(|&k| trial[k + 1] <= trial[k])
}

/// `v` projected on the null space of `j` (the directions that keep `R = 0` to first order).
pub(crate) fn project(j: &DMatrix<f64>, v: &DVector<f64>) -> Option<DVector<f64>> {
    let svd = j.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let along = svd.solve(&(j * v), 1e-13 * smax).ok()?;
    Some(v - along)
}

/// [`descend_on`] with quasi-Newton steps: the projected gradient scaled by a BFGS estimate
/// of the inverse reduced Hessian (reset to a gradient step when it stops pointing downhill
/// or its line search fails), so that it reaches a stationary point in tens of steps where
/// the plain descent zig-zags down a curved valley. Stops when the projected gradient falls
/// below `1e-10`, a gradient step's line search fails (a kink of `t_f`: a change of the
/// friction structure) or the budgets run out; returns the last [`TRAIL`] points reached, the
/// last one last (near a kink the last one can be where the restoration to a tighter
/// tolerance fails).
pub(crate) fn descend_quasi_newton(eval: Constraints, theta0: Vec<f64>, tol: f64, iterations: &mut usize) -> Option<Vec<Vec<f64>>> {
    let mut budget = DESCENT_SIMULATIONS;
    let (mut theta, mut j) = restore_on(eval, theta0, tol, &mut budget)?;
    let n = theta.len() - 1;
    let mut e = DVector::zeros(n + 1);
    e[n] = 1.0;
    let Some(mut g) = project(&j, &e) else { return Some(vec![theta]) };
    let gap = theta.windows(2).map(|w| w[1] - w[0]).fold(theta[0], f64::min);
    // First step: move the times by at most a fiftieth of the smallest gap. The length of the
    // gradient steps (`scale`) then doubles after every one taken whole and halves with every
    // halving of the line search: a first step sized by a narrow pulse's gap would otherwise
    // stay that short wherever no curvature is measured (`s^T y <= 0`, no BFGS update).
    let mut scale = 0.02 * gap.max(1e-6 * theta[n]) / g.amax().max(1e-300);
    let identity = DMatrix::<f64>::identity(n + 1, n + 1);
    let mut hinv = &identity * scale;
    let mut fresh = true;
    let mut trail = vec![theta.clone()];
    for _ in 0..DESCENT_STEPS {
        *iterations += 1;
        if !(g.amax() > 1e-10) {
            break;
        }
        let mut p = match project(&j, &(-(&hinv * &g))) {
            Some(p) if p.dot(&g) < 0.0 => p,
            _ => {
                (hinv, fresh) = (&identity * scale, true);
                -(&g * scale)
            }
        };
        let mut accepted = None;
        let mut halvings = 0;
        for _ in 0..8 {
            let trial: Vec<f64> = theta.iter().zip(p.iter()).map(|(t, s)| t + s).collect();
            if admissible(&trial) {
                if let Some((t, jt)) = restore_on(eval, trial, tol, &mut budget) {
                    if t[n] < theta[n] + 1e-4 * p.dot(&g) {
                        accepted = Some((t, jt));
                        break;
                    }
                }
            }
            if budget == 0 {
                break;
            }
            p *= 0.5;
            halvings += 1;
        }
        let Some((t, jt)) = accepted else {
            if fresh || budget == 0 {
                break;
            }
            // The quasi-Newton step failed: a gradient step from the same point before giving up.
            (hinv, fresh) = (&identity * scale, true);
            continue;
        };
        if fresh {
            scale *= if halvings == 0 { 2.0 } else { 0.5f64.powi(halvings) };
        }
        let Some(g_new) = project(&jt, &e) else { break };
        let step = DVector::from_iterator(n + 1, t.iter().zip(&theta).map(|(a, b)| a - b));
        let y = &g_new - &g;
        let sy = step.dot(&y);
        if sy > 1e-12 * step.norm() * y.norm() {
            if fresh {
                // Shanno's scaling before the first update.
                (hinv, fresh) = (&identity * (sy / y.norm_squared()), false);
            }
            let rho = 1.0 / sy;
            let hy = &hinv * &y;
            hinv += (&step * step.transpose()) * (rho * (1.0 + rho * y.dot(&hy))) - (&hy * step.transpose() + &step * hy.transpose()) * rho;
        } else if fresh {
            hinv = &identity * scale;
        }
        if trail.len() == TRAIL {
            trail.remove(0);
        }
        trail.push(t.clone());
        (theta, j, g) = (t, jt, g_new);
    }
    Some(trail)
}

/// Points of its path [`descend_quasi_newton`] returns.
const TRAIL: usize = 6;

/// Relative step of the second differences in [`reduced_hessian`].
const HESSIAN_STEP: f64 = 1e-4;

/// An orthonormal basis (columns) of the null space of the final-state Jacobian `j`
/// (`2p x (n + 1)`, assumed of full rank): the directions in which the times can move, to first
/// order, without leaving the target.
fn null_basis(j: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (rows, cols) = j.shape();
    if cols <= rows {
        return None;
    }
    let mut sq = DMatrix::zeros(cols, cols);
    sq.view_mut((0, 0), (rows, cols)).copy_from(j);
    let svd = sq.svd(false, true);
    let v_t = svd.v_t.as_ref()?;
    let sv = &svd.singular_values;
    let mut order: Vec<usize> = (0..cols).collect();
    order.sort_by(|&a, &b| sv[a].total_cmp(&sv[b]));
    // Full rank: the smallest of the kept singular values must be clearly non-zero.
    if !(sv[order[cols - rows]] > 1e-10 * sv.max()) {
        return None;
    }
    // The singular vectors of a null space of dimension two or more are any orthonormal basis
    // of it, chosen by rounding (a change of `j` in the last digit rotates them), and a search
    // along them would go where rounding says. The basis returned is canonical instead: Gram-
    // Schmidt on the projections `P e_k` of the unit vectors, in order, onto the null space
    // (`P = N N^T` does not depend on the choice of `N`).
    let n = DMatrix::from_columns(&order[..cols - rows].iter().map(|&k| v_t.row(k).transpose()).collect::<Vec<_>>());
    let projector = &n * n.transpose();
    let mut basis: Vec<DVector<f64>> = Vec::with_capacity(cols - rows);
    for k in 0..cols {
        if basis.len() == cols - rows {
            break;
        }
        let mut v = projector.column(k).into_owned();
        for b in &basis {
            v -= b * b.dot(&v);
        }
        if v.norm() > CANONICAL_PIVOT {
            basis.push(v.normalize());
        }
    }
    (basis.len() == cols - rows).then(|| DMatrix::from_columns(&basis))
}

/// Least norm of a projected unit vector, orthogonalised against those before it, taken into
/// the canonical basis of [`null_basis`] (the projections have norm at most 1, and their
/// squares sum to the null space's dimension).
const CANONICAL_PIVOT: f64 = 0.1;

/// Second-order check of an extremal with more than `2p - 1` switches: the Hessian of
/// `t_f` restricted to the profiles that reach the target, in the coordinates of
/// [`null_basis`]: `phi(s) = t_f(restore(theta + N s))`, by central second differences of
/// step [`HESSIAN_STEP`]` t_f`. At an extremal `phi` is stationary; it is a local minimum
/// only if this matrix is positive semi-definite. (Pontryagin's conditions are first-order:
/// an extremal that passes them can still be a saddle, with a faster profile next to it.)
/// Returns the Hessian and the basis, or `None` when a restoration fails.
pub(crate) fn reduced_hessian(plant: &Plant, d: f64, theta: &[f64]) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    reduced_hessian_on(&mut plain_constraints(plant, d), theta, RESIDUAL_TOLERANCE * d.max(1.0))
}

/// [`reduced_hessian`] on the manifold `R = 0` of `eval`, restored to `tol`.
fn reduced_hessian_on(eval: Constraints, theta: &[f64], tol: f64) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let basis = null_basis(&jacobian_at(eval, theta)?)?;
    let e = basis.ncols();
    let n = theta.len() - 1;
    // (smaller than a quarter of the shortest interval, so that a thin pulse keeps its order)
    let gap = theta.windows(2).map(|w| w[1] - w[0]).fold(theta[0], f64::min);
    let eps = (HESSIAN_STEP * theta[n]).min(0.25 * gap);
    if !(eps >= 1e-7 * theta[n]) {
        return None;
    }
    let mut budget = 4 * (e * e + e) * RESTORE_ITERATIONS;
    let mut phi = |v: &DVector<f64>| -> Option<f64> {
        let trial: Vec<f64> = theta.iter().zip(v.iter()).map(|(t, s)| t + eps * s).collect();
        if !admissible(&trial) {
            return None;
        }
        restore_point(eval, trial, tol, &mut budget).map(|t| t[n])
    };
    let phi0 = theta[n];
    // second(v) = v^T H v from phi(+v) + phi(-v) - 2 phi(0).
    let mut second = |v: DVector<f64>| -> Option<f64> { Some((phi(&v)? + phi(&(-&v))? - 2.0 * phi0) / (eps * eps)) };
    let mut h = DMatrix::zeros(e, e);
    for i in 0..e {
        h[(i, i)] = second(basis.column(i).into_owned())?;
    }
    for i in 0..e {
        for k in i + 1..e {
            let both = second(basis.column(i) + basis.column(k))?;
            h[(i, k)] = 0.5 * (both - h[(i, i)] - h[(k, k)]);
            h[(k, i)] = h[(i, k)];
        }
    }
    Some((h, basis))
}

/// What the second-order check ([`reduced_hessian`]) says about an extremal with more than
/// `2p - 1` switches.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum SecondOrder {
    /// The reduced Hessian is positive semi-definite (to [`SADDLE_MARGIN`]): a local minimum
    /// among the profiles with these switches.
    Minimum,
    /// It has the negative `eigenvalue` along `direction` (in `theta`, unit length): a saddle,
    /// with faster profiles on both sides of it along that direction.
    Saddle { eigenvalue: f64, direction: DVector<f64> },
    /// The check could not be made (a restoration failed).
    Unknown,
}

/// A negative eigenvalue of the reduced Hessian counts when it is below `-SADDLE_MARGIN`
/// times the largest of its eigenvalues' sizes and `1 / t_f` (second differences of `t_f`
/// restored to the solver's tolerance are accurate to a few `1e-5` of that scale).
const SADDLE_MARGIN: f64 = 1e-3;

/// The second-order check of `theta` (more than `2p - 1` switches; [`SecondOrder::Minimum`]
/// for fewer, where the profiles reaching the target are isolated points).
pub(crate) fn second_order(plant: &Plant, d: f64, theta: &[f64]) -> SecondOrder {
    if theta.len() <= plant.system().dim() {
        return SecondOrder::Minimum;
    }
    classify(reduced_hessian(plant, d, theta), theta)
}

/// The verdict of a reduced Hessian and its basis ([`reduced_hessian`]).
fn classify(hessian: Option<(DMatrix<f64>, DMatrix<f64>)>, theta: &[f64]) -> SecondOrder {
    let Some((h, basis)) = hessian else { return SecondOrder::Unknown };
    // (all zero: the steps were below the resolution of the restored t_f)
    if h.iter().any(|v| !v.is_finite()) || h.iter().all(|v| *v == 0.0) {
        return SecondOrder::Unknown;
    }
    let eig = h.symmetric_eigen();
    let tf = theta[theta.len() - 1];
    let scale = eig.eigenvalues.amax().max(1.0 / tf);
    let (k, lowest) = eig.eigenvalues.iter().copied().enumerate().fold((0, f64::INFINITY), |m, (k, v)| if v < m.1 { (k, v) } else { m });
    if lowest < -SADDLE_MARGIN * scale {
        let direction = (&basis * eig.eigenvectors.column(k)).normalize();
        SecondOrder::Saddle { eigenvalue: lowest, direction }
    } else {
        SecondOrder::Minimum
    }
}

/// The certificate of an exact profile with any number of switches: Pontryagin's conditions
/// ([`certify`]) and, with more than `2p - 1` switches, the [`second_order`] check (a saddle,
/// or a check that cannot be made, is not certified; the note says which).
pub(crate) fn certify_profile(plant: &Plant, d: f64, theta: &[f64], traj: &Trajectory) -> (Certificate, SecondOrder) {
    let mut c = certify(plant, traj);
    if !c.certified || theta.len() <= plant.system().dim() {
        return (c, SecondOrder::Minimum);
    }
    let order = if c.grazes.is_empty() {
        second_order(plant, d, theta)
    } else {
        // Along the kink: branch A's profiles that reach the target with the grazes touched.
        let tol = RESIDUAL_TOLERANCE * d.max(1.0);
        classify(reduced_hessian_on(&mut graze_equations(plant, d, &c.grazes, None, stop_margin(plant, traj)), theta, tol), theta)
    };
    match &order {
        SecondOrder::Minimum => {}
        SecondOrder::Saddle { eigenvalue, .. } => {
            c.certified = false;
            c.note = Some(format!(
                "Pontryagin's conditions hold, but t_f has a saddle here among the profiles with these {} switches (reduced Hessian eigenvalue {eigenvalue:.3e}): a faster profile lies next to it",
                theta.len() - 1
            ));
        }
        SecondOrder::Unknown => {
            c.certified = false;
            c.note = Some("Pontryagin's conditions hold, but the second-order check (needed with more than 2p - 1 switches) could not be made".into());
        }
    }
    (c, order)
}

/// A profile that the augmented Newton brought to the target exactly.
#[derive(Debug, Clone)]
pub(crate) struct Inserted {
    pub theta: Vec<f64>,
    pub certified: bool,
}

/// The starts tried from an inserted pulse, in order: its width as a fraction of the interval
/// on which the switching function has the wrong sign (centred on its most negative value),
/// and whether [`descend`] goes first.
const STARTS: [(f64, bool); 3] = [(0.05, true), (0.5, false), (1.0, false)];

/// Shortest interval between consecutive times of an accepted profile, relative to `t_f`.
const MIN_PULSE: f64 = 1e-6;

/// A pulse that [`descend`] left shorter than this (relative to `t_f`) is taken out before
/// Newton: the descent says the profile is better without it.
const COLLAPSED_PULSE: f64 = 1e-4;

/// Step off a saddle along its negative direction, relative to `t_f`, before descending.
const SADDLE_STEP: f64 = 1e-3;

/// Removes pulses (pairs of consecutive switches) shorter than `COLLAPSED_PULSE t_f`.
fn without_collapsed_pulses(theta: &[f64]) -> Vec<f64> {
    without_pulses_shorter_than(theta, COLLAPSED_PULSE)
}

/// `theta` without its pulses narrower than [`MIN_PULSE`]` t_f` when the profile without them
/// still meets the target to the solver's tolerance; `None` when it has none or without them
/// it misses. Newton on a profile with an inserted pair can converge onto a pulse shrunk to
/// rounding (two switches `1e-15` apart): the same input as without it, but a profile that
/// carries two switch conditions at one instant, whose costate is then not the input's, and
/// that the kink descent cannot start from.
pub(crate) fn without_empty_pulses(plant: &Plant, d: f64, theta: &[f64]) -> Option<Vec<f64>> {
    let tf = theta[theta.len() - 1];
    if !theta.windows(2).any(|w| w[1] - w[0] < MIN_PULSE * tf) {
        return None;
    }
    let short = without_pulses_shorter_than(theta, MIN_PULSE);
    let run = simulate_theta(plant, &short).ok()?;
    (short.len() < theta.len() && (&run.final_state - plant.system().target(d)).amax() <= RESIDUAL_TOLERANCE * d.max(1.0)).then_some(short)
}

/// Removes pulses (pairs of consecutive switches) shorter than `width t_f`.
fn without_pulses_shorter_than(theta: &[f64], width: f64) -> Vec<f64> {
    let n = theta.len() - 1;
    let tf = theta[n];
    let mut out: Vec<f64> = Vec::with_capacity(theta.len());
    let mut k = 0;
    while k < n {
        if k + 1 < n && theta[k + 1] - theta[k] < width * tf {
            k += 2;
        } else {
            out.push(theta[k]);
            k += 1;
        }
    }
    out.push(tf);
    out
}

/// What [`insert_pair`] does with one start: Newton (after a descent for some), then, if it
/// converged to a new exact profile, its certificate; a saddle is left along its negative
/// direction both ways ([`SADDLE_STEP`], descent, Newton; not recursively). Every new exact
/// profile goes into `out`; returns true when one of them is certified.
fn solve_from(plant: &Plant, d: f64, start: Vec<f64>, residual: Option<Vec<usize>>, descent: bool, escape: bool, out: &mut Vec<Inserted>, iterations: &mut usize) -> bool {
    let start = if descent {
        let Some(t) = descend(plant, d, start, iterations) else { return false };
        let short = without_collapsed_pulses(&t);
        if short.len() == t.len() {
            t
        } else {
            return solve_from(plant, d, short, None, false, escape, out, iterations);
        }
    } else {
        start
    };
    let outcome = newton_augmented(plant, d, start, residual);
    *iterations += outcome.iterations;
    let theta = outcome.theta;
    if !outcome.converged || out.iter().any(|o| super::same(&o.theta, &theta)) {
        return false;
    }
    // A pulse that collapsed onto a zero of the switching function is the old profile
    // again, not a new extremal.
    let tf = theta[theta.len() - 1];
    let Some(exact) = exact_run(plant, d, &theta) else { return false };
    let (certificate, order) = certify_profile(plant, d, &theta, &exact);
    out.push(Inserted { theta: theta.clone(), certified: certificate.certified });
    if certificate.certified {
        return true;
    }
    if let (true, SecondOrder::Saddle { direction, .. }) = (escape, order) {
        for sign in [1.0, -1.0] {
            let off: Vec<f64> = theta.iter().zip(direction.iter()).map(|(t, v)| t + sign * SADDLE_STEP * tf * v).collect();
            if admissible(&off) && solve_from(plant, d, off, None, true, false, out, iterations) {
                return true;
            }
        }
    }
    false
}

/// Inserts a pulse of the opposite input where the switching function of the exact extremal
/// `theta` (plain simulation `traj`) is on the wrong side (`wrong`, from
/// [`crate::certificate::wrong_signs`]), and
/// solves the augmented problem from a few starts ([`STARTS`]). Returns every distinct
/// profile that converged and is exact on re-simulation (final-state error at most
/// `10 RESIDUAL_TOLERANCE max(d, 1)`), with its verdict ([`certify_profile`]: Pontryagin's
/// conditions and the second-order check); it stops at the first certified one.
/// `iterations` counts the Newton iterations and descent steps.
pub(crate) fn insert_pair(plant: &Plant, d: f64, theta: &[f64], wrong: &WrongSign, iterations: &mut usize) -> Vec<Inserted> {
    let mut out: Vec<Inserted> = Vec::new();
    if theta.len() < 2 || theta.len() + 1 > max_switches(plant) || !admissible(theta) {
        return out;
    }
    let n = theta.len() - 1;
    let dim = plant.system().dim();
    let t_star = wrong.time;
    // The pulse goes between the switches (or 0, t_f) around t*.
    let i = theta[..n].partition_point(|&s| s < t_star);
    let lo = if i > 0 { theta[i - 1] } else { 0.0 };
    let hi = theta[i];
    if !(lo < t_star && t_star < hi) {
        return out;
    }
    // The residual switches of the profile it starts from, renumbered after the insertion.
    let mut residual: Vec<usize> = Vec::new();
    if n + 1 > dim {
        let Some((_, run)) = residual_run(plant, theta) else { return out };
        let Some(old) = residual_switches_by_conditioning(plant, &run, n, n + 1 - dim) else { return out };
        residual = old.into_iter().map(|s| if s >= i { s + 2 } else { s }).collect();
    }
    residual.extend([i, i + 1]);
    let [a, b] = wrong.interval;
    let room = 1e-6 * theta[n];
    for (fraction, descent) in STARTS {
        let half = 0.5 * fraction * (b - a);
        let (p0, p1) = ((t_star - half).max(lo + room), (t_star + half).min(hi - room));
        if !(p0 < p1) {
            continue;
        }
        let mut start = theta[..i].to_vec();
        start.extend([p0, p1]);
        start.extend_from_slice(&theta[i..]);
        if solve_from(plant, d, start, Some(residual.clone()), descent, true, &mut out, iterations) {
            break;
        }
    }
    out
}

/// The equations of a minimum of `t_f` on the kink of the grazing stop in `window`
/// ([`crate::graze`]): the final state of [`crate::graze::branch_run`] minus the target
/// (branch A's, the dip slid through; with `f_s > f_c` the run stopped at the dip's bottom),
/// the depth `min sigma v_s` in the window minus `offset` ([`stop_margin`]), and with
/// `residual` switches the costate conditions ([`extra_conditions`] on that run, with the
/// graze's free jump). Jacobian by forward differences (a fallback, run rarely).
fn graze_equations<'a>(plant: &'a Plant, d: f64, windows: &'a [[f64; 2]], residual: Option<Vec<usize>>, offset: f64) -> impl FnMut(&[f64], bool) -> Option<(DVector<f64>, Option<DMatrix<f64>>)> + 'a {
    let target = plant.system().target(d);
    let dim = plant.system().dim();
    let value = move |th: &[f64]| -> Option<DVector<f64>> {
        if th.len() < 2 || !admissible(th) {
            return None;
        }
        let n = th.len() - 1;
        let input = Input::bang_bang(plant.system().u_max(), &th[..n]);
        let (run, depth) = crate::graze::branch_run(plant, &input, th[n], th[n] * (1.0 - super::SLIDE_WINDOW), windows)?;
        let costate = match &residual {
            Some(r) if !r.is_empty() => Some(extra_conditions(plant, d, &run, r)?.0),
            _ => None,
        };
        let extra = costate.as_ref().map_or(0, |c| c.len());
        let g = depth.len();
        let mut out = DVector::zeros(dim + g + extra);
        out.rows_mut(0, dim).copy_from(&(&run.final_state - &target));
        out.rows_mut(dim, g).iter_mut().zip(&depth).for_each(|(o, v)| *o = v - offset);
        if let Some(c) = costate {
            out.rows_mut(dim + g, extra).copy_from(&c);
        }
        Some(out)
    };
    // The last point asked for, its value and (once asked for) its Jacobian: Newton and the
    // restorations ask for the Jacobian where the line search just evaluated, and the
    // certificate's restorations ask again where a restoration ended, each `n + 2` runs here.
    let mut last: Option<(Vec<f64>, DVector<f64>, Option<DMatrix<f64>>)> = None;
    move |th: &[f64], jac: bool| {
        let (r, j) = match last.take() {
            Some((t, r, j)) if t == th => (r, j),
            _ => (value(th)?, None),
        };
        let j = if jac && j.is_none() { forward_jacobian_parallel(&value, th, &r, FD_STEP) } else { j };
        last = Some((th.to_vec(), r.clone(), j.clone()));
        Some((r, if jac { j } else { None }))
    }
}

/// Newton for a minimum of `t_f` on the kink of a grazing stop near `theta` (an end point of
/// the kink descent, which stops there): for each graze window of its run, the square system
/// of [`graze_equations`] (`n - 2p` costate conditions, the depth and the final state for the
/// `n + 1` unknowns). A solution counts when it is exact on the plain simulation, passes the
/// certificate at a graze ([`certify`]) and is a local minimum along the kink (the reduced
/// Hessian on branch A's profiles that reach the target with the depth 0; across the kink
/// `t_f` grows at first order wherever `rho` is inside `(0, 1)`).
pub(crate) fn graze_solve(plant: &Plant, d: f64, theta: &[f64], iterations: &mut usize) -> Option<Inserted> {
    let dim = plant.system().dim();
    let n = theta.len().checked_sub(1)?;
    if n < dim || n > max_switches(plant) || !admissible(theta) {
        return None;
    }
    let extra = n - dim;
    // (the costate rows of branch A's split run are noisy at ~1e-9 of their scale, so Newton
    // stops at 1e3 times the solver's tolerance; what counts is checked after it: the final
    // state on the plain simulation by `exact_run`, the depth and the signs by the certificate)
    let tol = 1e3 * RESIDUAL_TOLERANCE * d.max(1.0);
    let traj = simulate_theta(plant, theta).ok()?;
    let offset = stop_margin(plant, &traj);
    let mut tried: Vec<[f64; 2]> = Vec::new();
    for window in crate::graze::window_sets(plant, &traj).into_iter().flatten() {
        if tried.contains(&window) {
            continue;
        }
        tried.push(window);
        let Some((run, _)) = crate::graze::branch_run(plant, &Input::bang_bang(plant.system().u_max(), &theta[..n]), theta[n], f64::INFINITY, &[window]) else { continue };
        let residual = if extra == 0 {
            None
        } else {
            match residual_switches_by_conditioning(plant, &run, n, extra) {
                Some(r) => Some(r),
                None => continue,
            }
        };
        let windows = [window];
        let outcome = newton(graze_equations(plant, d, &windows, residual, offset), theta.to_vec(), tol, MAX_NEWTON_ITERATIONS, false, None);
        *iterations += outcome.iterations;
        if !outcome.converged {
            continue;
        }
        // The final state and the depth to the solver's tolerance (a minimum-norm step).
        let mut budget = 4 * RESTORE_ITERATIONS;
        let Some((found, _)) = restore_on(&mut graze_equations(plant, d, &windows, None, offset), outcome.theta, RESIDUAL_TOLERANCE * d.max(1.0), &mut budget) else { continue };
        let Some(exact) = exact_run(plant, d, &found) else { continue };
        if certify_profile(plant, d, &found, &exact).0.certified {
            return Some(Inserted { theta: found, certified: true });
        }
    }
    None
}

/// Depth below zero, relative to the largest `|v_s|`, at which [`graze_solve`] puts a
/// tangential stop with `f_s > f_c`: the plain simulation must see the stop (a dip that ends a
/// rounding error above zero is slid through, and the stick of finite length is lost).
const STOP_MARGIN: f64 = 1e-12;

/// The depth [`graze_equations`] solves for on the run `traj`: 0 with `f_s = f_c`, else
/// [`STOP_MARGIN`] below zero.
fn stop_margin(plant: &Plant, traj: &Trajectory) -> f64 {
    if !plant.system().has_static_excess() {
        return 0.0;
    }
    let q = plant.system().velocity_index();
    -STOP_MARGIN * traj.segments.iter().fold(0.0_f64, |m, s| m.max(s.x0[q].abs()))
}

/// Wrong-sign sites of one profile from which [`kink_descent`] starts a pulse.
const KINK_SITES: usize = 2;

/// `theta` brought to the target to the solver's tolerance by [`restore`] and checked on an
/// exact re-simulation (final-state error at most `10 RESIDUAL_TOLERANCE max(d, 1)`), with no
/// two times closer than [`MIN_PULSE`]` t_f`: a feasible profile, not necessarily an extremal.
pub(crate) fn exact_profile(plant: &Plant, d: f64, theta: Vec<f64>) -> Option<Vec<f64>> {
    let mut budget = 8 * RESTORE_ITERATIONS;
    let (exact, _) = restore(plant, d, theta, RESIDUAL_TOLERANCE * d.max(1.0), &mut budget)?;
    (admissible(&exact) && exact_run(plant, d, &exact).is_some()).then_some(exact)
}

/// The plain simulation of `theta` when it is an exact profile: no two times closer than
/// [`MIN_PULSE`]` t_f`, and the final state at the target to `10 RESIDUAL_TOLERANCE max(d, 1)`.
fn exact_run(plant: &Plant, d: f64, theta: &[f64]) -> Option<Trajectory> {
    let tf = theta[theta.len() - 1];
    if theta.windows(2).any(|w| w[1] - w[0] < MIN_PULSE * tf) {
        return None;
    }
    let run = simulate_theta(plant, theta).ok()?;
    ((&run.final_state - plant.system().target(d)).amax() <= 10.0 * RESIDUAL_TOLERANCE * d.max(1.0)).then_some(run)
}

/// A descent that crosses the kinks of `t_f`, from an exact profile `theta` (plain run
/// `traj`) whose certificate failed: a thin pulse where its switching function has the wrong
/// sign (at most [`KINK_SITES`] sites; and `theta` itself when it already has more than
/// `2p - 1` switches), then [`Compass`] on the profiles that reach the target, then
/// Newton with the extra Pontryagin conditions from where it stopped. Where Newton finds no
/// extremal there (in the stick-slip corner the search mostly stops where a stop of the pushed
/// mass appears or vanishes, a kink where no smooth extremal is), the end point itself is
/// returned: a feasible profile, not certified. Returns every distinct profile found that is
/// faster than `theta`, and stops at the first certified one.
pub(crate) fn kink_descent(plant: &Plant, d: f64, theta: &[f64], traj: &Trajectory, certificate: &Certificate, iterations: &mut usize) -> Vec<Inserted> {
    if theta.len() < 2 || !admissible(theta) {
        return Vec::new();
    }
    let n = theta.len() - 1;
    let tf0 = theta[n];
    let mut starts: Vec<Vec<f64>> = Vec::new();
    if theta.len() > plant.system().dim() {
        starts.push(theta.to_vec());
    }
    if theta.len() + 1 <= max_switches(plant) {
        let room = 1e-6 * tf0;
        for wrong in wrong_signs(plant, traj, certificate, KINK_SITES) {
            let i = theta[..n].partition_point(|&s| s < wrong.time);
            let lo = if i > 0 { theta[i - 1] } else { 0.0 };
            let half = 0.5 * STARTS[0].0 * (wrong.interval[1] - wrong.interval[0]);
            let (p0, p1) = ((wrong.time - half).max(lo + room), (wrong.time + half).min(theta[i] - room));
            if p0 < p1 {
                starts.push([&theta[..i], &[p0, p1], &theta[i..]].concat());
            }
        }
    }
    descend_starts(plant, d, starts, tf0, false, iterations)
}

/// Relative widths (of `t_f`) of the pulses [`dip_descent`] opens at a dip, tried in turn: the
/// descent's end depends on the width (at the example of [`dip_descent`], 5%, 6% and 10%
/// reach the faster extremal, 1-3.4% and 8% shrink back to the certified one).
const DIP_PULSES: [f64; 2] = [0.05, 0.1];

/// How close to zero, relative to the largest value of the switching function, an interior
/// dip must come for [`dip_descent`] to open a pulse there.
const DIP_FRACTION: f64 = 0.25;

/// A descent from a certified extremal `theta` (plain run `traj`) through a pulse of the
/// opposite input, [`DIP_PULSES`]` t_f` wide (clipped to its arc), at the deepest interior dip
/// of its switching function ([`crate::certificate::deepest_dip`]), then as in
/// [`kink_descent`]. Pontryagin's conditions hold there, so a thin pulse only shrinks back; a
/// wide one can cross to another extremal: at `m = 0.424, 2.599`, `k = 4.31`, `U = 3.17`,
/// `f_c = 0.608`, `d = 12.91` (the 5,000-point slider-box run) the certified three-switch
/// 7.3294, which sticks twice, has `g` dipping to a fifth of its largest value at `t = 6.87`,
/// and a pulse there descends to a certified five-switch 7.2709 that sticks once. Where the
/// pulses certify nothing, each is tried again from where a quasi-Newton descent from it ends
/// ([`descend_starts`] with `settled`): at two of the bench seed's first 3,000 slider-box
/// points (2429: `m = 0.389, 1.814`, `k = 3.30`, `U = 4.65`, `f_c = 0.238`, `d = 14.23`; and
/// 2858) that reaches a faster certified five-switch extremal than the three-switch answer
/// (5.3437 instead of 5.3505, 5.4405 instead of 5.4529). Returns what is faster than `theta`.
pub(crate) fn dip_descent(plant: &Plant, d: f64, theta: &[f64], traj: &Trajectory, certificate: &Certificate, iterations: &mut usize) -> Vec<Inserted> {
    if theta.len() < 2 || theta.len() + 1 > max_switches(plant) || !admissible(theta) {
        return Vec::new();
    }
    let n = theta.len() - 1;
    let tf0 = theta[n];
    let Some(dip) = crate::certificate::deepest_dip(plant, traj, certificate, DIP_FRACTION) else { return Vec::new() };
    let i = theta[..n].partition_point(|&s| s < dip.time);
    let room = 1e-6 * tf0;
    let lo = dip.arc[0].max(if i > 0 { theta[i - 1] } else { 0.0 }) + room;
    let hi = dip.arc[1].min(theta[i]) - room;
    let mut starts: Vec<Vec<f64>> = Vec::with_capacity(DIP_PULSES.len());
    for w in DIP_PULSES {
        let half = 0.5 * w * tf0;
        let (p0, p1) = ((dip.time - half).max(lo), (dip.time + half).min(hi));
        // (both widths clipped to the arc give one pulse, descended once)
        if p0 < p1 && !starts.iter().any(|s| s[i] == p0 && s[i + 1] == p1) {
            starts.push([&theta[..i], &[p0, p1], &theta[i..]].concat());
        }
    }
    descend_starts(plant, d, starts, tf0, true, iterations)
}

/// [`Compass`] from each of `starts`, then Newton with the extra Pontryagin conditions
/// from where it stopped (or the graze solve, or the end point itself, feasible but not
/// certified): every distinct profile found faster than `tf0`, stopping at the first certified.
/// A search still going after [`COMPASS_PAUSE`] simulations is polished there first (Newton,
/// then the graze solve), and goes on, unchanged by the pause, only when that certifies
/// nothing. The starts are put on a grid first ([`on_grid`]): a search is sensitive to the
/// last bits of its start, which two routes to the same extremal need not share (in the
/// damped 1,000-point coverage run, at `m = 0.362, 2.334`, the cold solve and the slider path
/// descended from copies of 7.42328359009 differing in the last bits, and only one of the
/// two searches reached the certified 7.4232830954). With `settled`, where no start certified
/// anything, each is tried again from where [`descend_quasi_newton`] from it ends (when that
/// is below `tf0`), put on the grid too.
fn descend_starts(plant: &Plant, d: f64, starts: Vec<Vec<f64>>, tf0: f64, settled: bool, iterations: &mut usize) -> Vec<Inserted> {
    let mut out: Vec<Inserted> = Vec::new();
    let tol = 1e3 * RESIDUAL_TOLERANCE * d.max(1.0);
    let faster = |out: &mut Vec<Inserted>| out.retain(|o| o.theta[o.theta.len() - 1] < tf0);
    let plain = starts.len();
    for k in 0..if settled { 2 * plain } else { plain } {
        let start = if k < plain {
            on_grid(&starts[k], tf0)
        } else {
            let trail = descend_quasi_newton(&mut plain_constraints(plant, d), on_grid(&starts[k - plain], tf0), tol, iterations);
            match trail.and_then(|mut t| t.pop()).filter(|t| t[t.len() - 1] < tf0) {
                Some(end) => on_grid(&end, tf0),
                None => continue,
            }
        };
        let mut eval = plain_constraints(plant, d);
        let mut spare = plain_constraints(plant, d);
        let Some(mut compass) = Compass::start(&mut eval, start, tol) else { continue };
        if compass.run(&mut eval, Some(&mut spare), tol, tf0, COMPASS_PAUSE, iterations) {
            // Most of the budget spent (a long crawl along a kink): polish where the search
            // got to, and go on only if that gives nothing certified.
            let mut early = Vec::new();
            if polish(plant, d, &without_collapsed_pulses(&compass.theta), &mut early, iterations) {
                out.extend(early);
                faster(&mut out);
                return out;
            }
            compass.run(&mut eval, Some(&mut spare), tol, tf0, usize::MAX, iterations);
        }
        let t = compass.theta;
        let short = without_collapsed_pulses(&t);
        let known = out.len();
        if polish(plant, d, &short, &mut out, iterations) {
            faster(&mut out);
            return out;
        }
        if out.len() == known {
            if let Some(exact) = exact_profile(plant, d, short.clone()) {
                // (from the end brought to the target, Newton on the kink converges more often;
                // an end already there was tried above)
                if exact != short {
                    if let Some(found) = graze_solve(plant, d, &exact, iterations) {
                        out.push(found);
                        faster(&mut out);
                        return out;
                    }
                }
                if !out.iter().any(|o| super::same(&o.theta, &exact)) {
                    out.push(Inserted { theta: exact, certified: false });
                }
            }
        }
    }
    faster(&mut out);
    out
}

/// `theta` rounded to multiples of a power of two near `2^-34 tf` (about `6e-11 tf`): starts
/// that differ in their last bits (an extremal reached by two routes, or computed with
/// another `libm`) become the same start, and so the same search.
fn on_grid(theta: &[f64], tf: f64) -> Vec<f64> {
    // (2^(e - 34) for the exponent e of tf, from its bits: exact, and no exp2 in wasm)
    let exponent = ((tf.to_bits() >> 52) & 0x7ff).max(35);
    let q = f64::from_bits((exponent - 34) << 52);
    theta.iter().map(|t| (t / q).round() * q).collect()
}

/// The polish of [`descend_starts`] at a point a search got to: Newton with the extra
/// Pontryagin conditions from `short`, and where that adds nothing to `out`, the graze solve.
/// True when it found a certified extremal (in `out`).
fn polish(plant: &Plant, d: f64, short: &[f64], out: &mut Vec<Inserted>, iterations: &mut usize) -> bool {
    let known = out.len();
    if solve_from(plant, d, short.to_vec(), None, false, false, out, iterations) {
        return true;
    }
    if out.len() == known {
        if let Some(found) = graze_solve(plant, d, short, iterations) {
            out.push(found);
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::{worst_wrong_sign, WrongSign};
    use crate::model::{System, SystemParams};
    use crate::solution::Origin;

    fn two_masses(m1: f64, m2: f64, k: f64, u: f64, fc: f64) -> System {
        System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap()
    }

    /// A slider-box point (light pushed mass, heavy second mass) where no extremal with three
    /// switches is certified, and inserting a pair gives a certified one with five switches,
    /// 4.7661293194 instead of 4.8229490509 (a local minimum: see the second-order test).
    fn five_switch_point() -> (System, f64) {
        (two_masses(0.1283377226800529, 4.232169155270042, 4.2768026817868305, 3.155856296843995, 0.7796074380011032), 3.823335551595268)
    }

    /// Another one, where the friction-biased extremal, 11.9145, has a switching function of
    /// the wrong sign by 0.24 on [8.395, 9.247], and the five-switch extremal that Newton
    /// reaches from a pulse there, 11.8199, passes Pontryagin's conditions but is a saddle.
    fn saddle_point() -> (System, f64) {
        (two_masses(0.5268307709194487, 4.477807070711133, 4.063033969981269, 2.281031239079532, 0.9829820758244056), 12.15713257488775)
    }

    fn theta_of(switches: &[f64], tf: f64) -> Vec<f64> {
        let mut t = switches.to_vec();
        t.push(tf);
        t
    }

    #[test]
    fn a_pulse_shrunk_to_rounding_is_taken_out_and_a_real_one_kept() {
        // The benchmark's certified three-switch profile (eq. (35)) with a pair of switches
        // 1e-15 t_f apart inserted: the same input, so the profile without them is returned.
        let sys = System::new(SystemParams::default()).unwrap();
        let plant = Plant::new(&sys);
        let sol = crate::solver::solve(&sys, 1.0, None).unwrap();
        let theta = theta_of(&sol.control_switches, sol.final_time);
        let tf = sol.final_time;
        let with_pair = |t: f64, width: f64| {
            let i = theta.partition_point(|&s| s < t);
            [&theta[..i], &[t, t + width * tf], &theta[i..]].concat()
        };
        assert_eq!(without_empty_pulses(&plant, 1.0, &with_pair(0.9, 1e-15)), Some(theta.clone()));
        assert_eq!(without_empty_pulses(&plant, 1.0, &with_pair(4.5, 1e-15)), Some(theta.clone()));
        // A pulse 1e-3 t_f wide is a real part of the input: kept.
        assert_eq!(without_empty_pulses(&plant, 1.0, &with_pair(0.9, 1e-3)), None);
        // None to take out.
        assert_eq!(without_empty_pulses(&plant, 1.0, &theta), None);
    }

    #[test]
    fn augmented_equations_vanish_at_a_certified_five_switch_solution() {
        let (sys, d) = five_switch_point();
        let plant = Plant::new(&sys);
        // (The answer there is a faster profile the descents below this one reach; the
        // inserted extremal stays among the candidates.)
        let sol = crate::solver::solve(&sys, d, None).unwrap();
        let inserted = sol.candidates.iter().find(|c| c.origin == Origin::SwitchPairInserted).expect("the inserted extremal");
        assert_eq!(inserted.control_switches.len(), 5);
        let theta = theta_of(&inserted.control_switches, inserted.final_time);
        let (_, run) = residual_run(&plant, &theta).unwrap();
        assert!((&run.final_state - sys.target(d)).amax() <= RESIDUAL_TOLERANCE * d.max(1.0));
        assert!(certify_profile(&plant, d, &theta, &run).0.certified);
        // Whichever two switch rows are set aside, the others give the same costate and the
        // two residuals vanish (to the solver's tolerance, a little more for the worse
        // conditioned choices).
        let mut evaluated = 0;
        for i in 0..5 {
            for j in i + 1..5 {
                if let Some((r, _)) = extra_conditions(&plant, d, &run, &[i, j]) {
                    evaluated += 1;
                    assert!(r.amax() <= 1e-8, "rows {i}, {j}: {r}");
                }
            }
        }
        assert!(evaluated >= 5, "{evaluated}");
        let chosen = residual_switches_by_conditioning(&plant, &run, 5, 2).unwrap();
        assert!(extra_conditions(&plant, d, &run, &chosen).unwrap().0.amax() <= 10.0 * RESIDUAL_TOLERANCE * d.max(1.0));
        // Newton from a perturbed profile comes back to it.
        let start: Vec<f64> = theta.iter().enumerate().map(|(k, t)| t + 1e-4 * (k as f64 - 2.0)).collect();
        let out = newton_augmented(&plant, d, start, None);
        assert!(out.converged, "{out:?}");
        assert!(crate::solver::same(&out.theta, &theta), "{:?} vs {theta:?}", out.theta);
        // And it is a local minimum among five-switch profiles.
        assert_eq!(second_order(&plant, d, &theta), SecondOrder::Minimum);
    }

    #[test]
    fn a_thin_pulse_has_the_switching_function_there_as_its_residuals() {
        // At an uncertified three-switch extremal, a pulse of width 1e-7 at the worst instant
        // t* barely changes the trajectory, so the costate from the other rows is the old one
        // and the two residuals are U max(d, 1) B^T lambda(t*), the value worst_wrong_sign
        // found (with the sign of the input there undone).
        let (sys, d) = saddle_point();
        let plant = Plant::new(&sys);
        let theta = vec![7.743699055918359, 11.186769802772343, 11.446855196260438, 11.914500091184072];
        let traj = simulate_theta(&plant, &theta).unwrap();
        assert!((&traj.final_state - sys.target(d)).amax() <= 10.0 * RESIDUAL_TOLERANCE * d);
        let cert = certify(&plant, &traj);
        assert!(!cert.certified);
        let WrongSign { time, value, interval } = worst_wrong_sign(&plant, &traj, &cert).unwrap();
        // (the minimum, g' = 0 at 8.65565 where g = -0.2399757; it lies 1.3e-3 after the start of
        // an exact step, 8.654373, where g = -0.2399744: the best sample may fall on the end of
        // the step before, and the search goes on into the next step)
        assert!((value + 0.2399757).abs() < 1e-6 && (time - 8.65565).abs() < 1e-4, "{value} at {time}");
        assert!((interval[0] - 8.395045).abs() < 1e-5 && (interval[1] - 9.246896).abs() < 1e-5, "{interval:?}");
        let i = theta[..3].partition_point(|&s| s < time);
        let mut pulsed = theta[..i].to_vec();
        pulsed.extend([time - 5e-8, time + 5e-8]);
        pulsed.extend_from_slice(&theta[i..]);
        let (_, run) = residual_run(&plant, &pulsed).unwrap();
        let (r, _) = extra_conditions(&plant, d, &run, &[i, i + 1]).unwrap();
        let u = crate::simulation::Input::bang_bang(sys.u_max(), &theta[..3]).level_at(time);
        let expect = sys.u_max() * d * (-u.signum() * value);
        for k in 0..2 {
            assert!((r[k] - expect).abs() <= 1e-5 * expect.abs(), "{r} vs {expect}");
        }
    }

    #[test]
    fn a_five_switch_extremal_that_passes_pontryagin_can_be_a_saddle() {
        // Newton from a pulse at the worst instant of the 11.9145 extremal converges to this
        // five-switch profile: exact, Pontryagin's conditions hold, but t_f decreases to
        // second order along one direction of the profiles that reach the target. Leaving it
        // along that direction and descending leads to a faster three-switch extremal that the
        // cold starts missed, 11.7858503, which is certified.
        let (sys, d) = saddle_point();
        let plant = Plant::new(&sys);
        let theta = vec![7.525884054011194, 8.75202787497411, 9.002711556971748, 11.292877597274165, 11.386713699460989, 11.819900459012313];
        let traj = simulate_theta(&plant, &theta).unwrap();
        assert!((&traj.final_state - sys.target(d)).amax() <= 10.0 * RESIDUAL_TOLERANCE * d);
        assert!(certify(&plant, &traj).certified);
        let (c, order) = certify_profile(&plant, d, &theta, &traj);
        assert!(!c.certified && c.switching_function_ok, "{c:?}");
        assert!(c.note.as_ref().unwrap().contains("saddle"), "{:?}", c.note);
        let SecondOrder::Saddle { eigenvalue, .. } = order else { panic!("{order:?}") };
        assert!((eigenvalue + 1.03).abs() < 0.02, "{eigenvalue}");
        let sol = crate::solver::solve(&sys, d, None).unwrap();
        let three = sol.candidates.iter().find(|c| c.origin == Origin::SwitchPairInserted && c.control_switches.len() == 3).expect("the extremal below the saddle");
        assert!((three.final_time - 11.7858503).abs() < 1e-6, "{:.10}", three.final_time);
        let theta = theta_of(&three.control_switches, three.final_time);
        assert!(certify(&plant, &simulate_theta(&plant, &theta).unwrap()).certified);
        // (The answer is faster still: the descents below it; tests/solver.rs checks it.)
        assert!(sol.certificate.certified && sol.final_time < three.final_time, "{:.10}", sol.final_time);
    }

    #[test]
    fn worst_wrong_sign_finds_nothing_on_a_certified_extremal() {
        let sys = System::benchmark();
        let plant = Plant::new(&sys);
        let sol = crate::solver::solve(&sys, 1.0, None).unwrap();
        let traj = simulate_theta(&plant, &theta_of(&sol.control_switches, sol.final_time)).unwrap();
        let cert = certify(&plant, &traj);
        assert!(cert.certified);
        assert_eq!(worst_wrong_sign(&plant, &traj, &cert), None);
    }

    #[test]
    fn malformed_profiles_are_refused_without_panicking() {
        let (sys, d) = saddle_point();
        let plant = Plant::new(&sys);
        for theta in [vec![], vec![1.0], vec![3.0, 2.0, 4.0, 5.0, 6.0, 7.0], vec![1.0, 2.0, 3.0, 4.0, 5.0, f64::NAN], (1..=12).map(f64::from).collect()] {
            let out = newton_augmented(&plant, d, theta.clone(), None);
            assert!(!out.converged, "{theta:?}");
            let mut it = 0;
            let wrong = WrongSign { time: 2.5, value: -1.0, interval: [2.2, 2.8] };
            assert!(insert_pair(&plant, d, &theta, &wrong, &mut it).is_empty());
            if theta.len() > 4 {
                assert_eq!(second_order(&plant, d, &theta), SecondOrder::Unknown, "{theta:?}");
            }
        }
        // Residual switches that do not exist are replaced by a choice by conditioning.
        let out = newton_augmented(&plant, d, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0], Some(vec![7, 9]));
        assert!(!out.converged);
    }

    #[test]
    fn the_null_basis_depends_on_the_null_space_only() {
        // A 4 x 7 Jacobian (a three-dimensional null space, as for seven switches): the basis
        // spans the null space and is orthonormal; and the rows mixed by an invertible matrix
        // (the same null space, other singular vectors) give the same basis, where the SVD's
        // own vectors of the null space turn with the matrix (and with its rounding).
        let j = DMatrix::from_fn(4, 7, |r, c| ((r * 7 + c) as f64 * 0.37).sin() + if r == c { 2.0 } else { 0.0 });
        let n = null_basis(&j).unwrap();
        assert_eq!(n.shape(), (7, 3));
        assert!((&j * &n).amax() < 1e-12, "{}", &j * &n);
        assert!((n.transpose() * &n - DMatrix::identity(3, 3)).amax() < 1e-12);
        let mix = DMatrix::from_fn(4, 4, |r, c| if r == c { 1.0 } else { 0.3 * (r as f64 - c as f64) });
        let m = null_basis(&(mix * &j)).unwrap();
        assert!((&m - &n).amax() < 1e-10, "{n} vs {m}");
    }

    /// The point of tests/solver.rs' wide-pulse test (the 5,000-point slider-box run's `m =
    /// 0.424, 2.599`), its plant and its certified three-switch 7.3294153357 (the quick solve's
    /// answer).
    fn dip_point() -> (Plant, f64, Vec<f64>) {
        let sys = two_masses(0.42373254452311115, 2.5994550216000563, 4.308665325050668, 3.165440055940594, 0.6079533953807464);
        let d = 12.914518526706575;
        let quick = crate::solver::solve_with(&sys, d, None, crate::solver::Effort::Interactive).unwrap();
        assert!((quick.final_time - 7.3294153357).abs() <= 1e-9 && quick.certificate.certified, "{:.10}", quick.final_time);
        (Plant::new(&sys), d, theta_of(&quick.control_switches, quick.final_time))
    }

    /// [`dip_point`] (the plant, `d` and the certified 7.3294) with the dip descent's start: a
    /// pulse 5% of `t_f` wide opened at `t = 6.87`.
    fn dip_start() -> (Plant, f64, Vec<f64>, Vec<f64>) {
        let (plant, d, theta) = dip_point();
        let n = theta.len() - 1;
        let i = theta[..n].partition_point(|&s| s < 6.87);
        let half = 0.025 * theta[n];
        let start = [&theta[..i], &[6.87 - half, 6.87 + half], &theta[i..]].concat();
        assert!(admissible(&start), "{start:?}");
        (plant, d, theta, start)
    }

    #[test]
    fn a_compass_search_paused_and_resumed_takes_the_steps_of_one_that_was_not() {
        // descend_starts polishes where a search got to after COMPASS_PAUSE simulations and,
        // when that gives nothing certified, goes on: the answer must not depend on whether it
        // paused. From the certified three-switch 7.3294 of `dip_point` with a pulse 5% of
        // t_f wide opened at t = 6.87 (the dip descent's start), searches paused after 3, 30
        // and 300 simulations and resumed end on the same bits, with the same simulations
        // spent, as one that ran through.
        let (plant, d, theta, start) = dip_start();
        let n = theta.len() - 1;
        let tol = 1e3 * RESIDUAL_TOLERANCE * d;
        let mut iterations = 0;
        let mut eval = plain_constraints(&plant, d);
        let mut whole = Compass::start(&mut eval, start.clone(), tol).unwrap();
        assert!(!whole.run(&mut eval, None, tol, theta[n], usize::MAX, &mut iterations));
        let used = COMPASS_SIMULATIONS - whole.budget;
        assert!(used > 300 && whole.theta[whole.theta.len() - 1] < theta[n] + 0.1, "{used} simulations to {:?}", whole.theta);
        for pause in [3, 30, 300] {
            let mut eval = plain_constraints(&plant, d);
            let mut compass = Compass::start(&mut eval, start.clone(), tol).unwrap();
            assert!(compass.run(&mut eval, None, tol, theta[n], pause, &mut iterations), "no pause at {pause}");
            assert!(!compass.run(&mut eval, None, tol, theta[n], usize::MAX, &mut iterations));
            assert_eq!(compass.theta, whole.theta, "paused at {pause}");
            assert_eq!(compass.budget, whole.budget, "paused at {pause}");
        }
    }

    #[test]
    fn a_compass_search_with_a_spare_evaluator_takes_the_steps_of_one_without() {
        // With a spare evaluator each trial point is tried beside the next one (on the helper
        // thread, when it is free); the search must still take the first trial that lands
        // below, with the budget spent as in turn: from the dip descent's start of `dip_point`,
        // paused after 300 simulations (where descend_starts polishes) and run to its end, it
        // ends on the same bits with the same budget left.
        let (plant, d, theta, start) = dip_start();
        let n = theta.len() - 1;
        let tol = 1e3 * RESIDUAL_TOLERANCE * d;
        let mut iterations = 0;
        let search = |spare: bool, pause: usize, iterations: &mut usize| {
            let mut eval = plain_constraints(&plant, d);
            let mut other = plain_constraints(&plant, d);
            let mut compass = Compass::start(&mut eval, start.clone(), tol).unwrap();
            let paused = compass.run(&mut eval, spare.then_some(&mut other as SpareConstraints), tol, theta[n], pause, iterations);
            (paused, compass.theta, compass.budget)
        };
        for pause in [300, usize::MAX] {
            let alone = search(false, pause, &mut iterations);
            assert_eq!(search(true, pause, &mut iterations), alone, "paused at {pause}");
            assert_eq!(alone.0, pause == 300);
        }
    }

    #[test]
    fn descents_from_starts_that_differ_in_their_last_bits_are_the_same_search() {
        // Two routes to one extremal (a cold solve and a slider path, or native and wasm
        // libm) can differ in its last bits, and a compass search is sensitive to them: from
        // the dip descent's start of `dip_point` and the same start a few ulps away, the plain
        // searches end on different bits. descend_starts puts its starts on a grid
        // (`on_grid`), so both give the same profiles, bit for bit.
        let (plant, d, theta, start) = dip_start();
        let n = theta.len() - 1;
        let nudged: Vec<f64> = start.iter().enumerate().map(|(k, t)| f64::from_bits(t.to_bits() + 1 + k as u64 % 3)).collect();
        assert_ne!(start, nudged);
        let tol = 1e3 * RESIDUAL_TOLERANCE * d;
        let mut iterations = 0;
        let end = |from: &[f64], iterations: &mut usize| {
            let mut eval = plain_constraints(&plant, d);
            let mut compass = Compass::start(&mut eval, from.to_vec(), tol).unwrap();
            compass.run(&mut eval, None, tol, theta[n], usize::MAX, iterations);
            compass.theta
        };
        assert_ne!(end(&start, &mut iterations), end(&nudged, &mut iterations), "the search does not depend on the last bits here");
        let a = descend_starts(&plant, d, vec![start], theta[n], false, &mut iterations);
        let b = descend_starts(&plant, d, vec![nudged], theta[n], false, &mut iterations);
        assert!(!a.is_empty());
        assert_eq!(a.iter().map(|r| (&r.theta, r.certified)).collect::<Vec<_>>(), b.iter().map(|r| (&r.theta, r.certified)).collect::<Vec<_>>());
    }

    #[test]
    fn a_wide_pulse_at_the_dip_of_a_certified_extremal_descends_to_a_faster_certified_one() {
        // The point of tests/solver.rs' wide-pulse test: the certified three-switch
        // 7.3294153357 has a switching function that dips to a fifth of its largest value at
        // t = 6.87; the dip descent from it ends at the certified five-switch 7.2709043127
        // (which the cold solve may also reach first by a kink descent from a slower landing,
        // as it does since session 26's longer event steps).
        let (plant, d, theta) = dip_point();
        let run = crate::solver::simulate_theta(&plant, &theta).unwrap();
        let certificate = crate::certificate::certify(&plant, &run);
        assert!(certificate.certified);
        let mut iterations = 0;
        let found = dip_descent(&plant, d, &theta, &run, &certificate, &mut iterations);
        let faster = found.iter().find(|r| r.certified && r.theta.len() == 6).expect("a certified five-switch profile");
        assert!((faster.theta[5] - 7.2709043127).abs() <= 1e-9, "{:.10}", faster.theta[5]);
    }

    #[test]
    fn a_dip_descent_whose_pulses_certify_nothing_tries_them_again_from_a_quasi_newton_end() {
        // Point 2429 of the bench seed's slider-box sample (tests/common/slider_box.rs, seed
        // 11): the braking-pulse start lands on a certified three-switch 5.3504582675 that
        // sticks, and the dip descent's two pulses from it certify nothing. Tried again from
        // where a quasi-Newton descent from each ends, the first reaches a faster certified
        // five-switch extremal, which the cold solve returns (before session 34 it returned the
        // three-switch one). The answer is checked on an exact re-simulation, and the slower
        // certified extremal is still among the candidates.
        let sys = two_masses(0.3893051441142268, 1.8141394387582195, 3.3011988056100656, 4.64926186615029, 0.23804258455014382);
        let d = 14.232971804910953;
        let sol = crate::solver::solve(&sys, d, None).unwrap();
        assert!(sol.certificate.certified && sol.origin == Origin::DipDescent && sol.control_switches.len() == 5, "{:.10} {:?} {:?}", sol.final_time, sol.origin, sol.certificate.note);
        let plant = Plant::new(&sys);
        let slower = sol.candidates.iter().find(|c| c.control_switches.len() == 3).expect("the three-switch extremal");
        assert!((slower.final_time - 5.3504582675).abs() <= 1e-9, "{:.10}", slower.final_time);
        let slower_run = crate::solver::simulate_theta(&plant, &theta_of(&slower.control_switches, slower.final_time)).unwrap();
        assert!(crate::certificate::certify(&plant, &slower_run).certified);
        assert!(sol.final_time < slower.final_time - 5e-3, "{:.10}", sol.final_time);
        let run = plant.simulate(&sol.profile().input(sys.u_max()), sol.final_time).unwrap();
        assert!((&run.final_state - sys.target(d)).amax() <= 1e-9);
    }
}
