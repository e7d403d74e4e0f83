//! Robust (desensitised) time-optimal profiles: the fastest bang-bang manoeuvre whose final
//! state is also insensitive, to first order, to a common scale `r` of every spring stiffness
//! (the paper's references [5], [6]: Liu and Wie 1992, Singh and Vadali 1994, where the
//! time-delay filter gets double zeros at the flexible poles).
//!
//! ## The sensitivity `z = dx/dr`
//!
//! With every stiffness scaled by `r`, `A(r) = A_0 + r A_r`, where `A_r` is the spring block of
//! `A` (rows of the velocities, columns of the positions: `-M^{-1} K`), taken at `r = 1`. On an
//! arc of constant input and friction mode the state obeys `x' = A_m x + c`, so
//! `z = dx/dr` obeys `z' = A_m z + A_{m,r} x` with `z(0) = 0` (sliding: `A_m = A`; stuck:
//! `A_m = A^c`, whose `v_s` row is zero, and `A_{m,r}` is `A_r` with that row zeroed too). The
//! pair `[x; z]` is propagated exactly by the matrix exponential of `[[A_m, 0], [A_{m,r}, A_m]]`
//! (eq. (51) on the doubled state); for an undamped chain in closed form from its modes instead
//! ([`crate::modal::Modes::advance_with_stiffness_derivative`]: scaling the springs scales every
//! squared frequency, so `z` is the derivative of each mode's motion in its frequency). At a
//! state event with guard `g(x, r) = 0` the event time moves with `r` by `dtau/dr = -(g_x z^- + g_r) / (g_x f^-)` and
//! `z^+ = z^- + (f^- - f^+) dtau/dr`:
//! - velocity zero while sliding, `g = v_s` (`g_r = 0`): a reversal has `f^- - f^+ = -2 f_c
//!   sigma B`, a stick zeroes the `v_s` component of `z` (the saltation of
//!   [`crate::sensitivity`], applied to `z`); moving on in the same direction changes nothing;
//! - breakaway by the springs while stuck: the guard `F(x, r) + u = sigma f_s` depends on `r`
//!   through the spring force (`g_r = m_s (A_r x)_q`). With `f_s = f_c` the field is continuous
//!   there (the applied force equals `f_c`), so `f^+ = f^-` up to the simulation's breakaway
//!   margin of `1e-12 U` and `z` passes unchanged; with static friction above sliding the
//!   acceleration of mass `s` jumps by `sigma (f_s - f_c) / m_s` and `z_q` with it;
//! - control switches (and breakaways they cause) sit at fixed times: `z` passes unchanged.
//!
//! ## Which conditions
//!
//! Split `z(t_f)` into the rigid-body part (the mass-weighted mean position `Z_X` and velocity
//! `Z_V` of the chain) and the flexible part (the `2(p - 1)` differences of neighbouring
//! positions and of neighbouring velocities). The springs are internal forces: without friction
//! the rigid-body motion does not depend on `r` at all, so `Z_X = Z_V = 0` identically and
//! only the `2(p - 1)` flexible components are conditions. The same holds with friction while
//! the actuated mass never stops (the friction force is then the constant `-f_c`). Where it
//! reverses or sticks, the instants move with `r` and the friction impulse with them, so the
//! rigid part couples in: `Z_V = sum_j (jump of the net input at velocity zero j) dtau_j/dr /
//! M`, in general not zero.
//!
//! The robust problem solved here is therefore square: unknowns are `4p - 3` switch times and
//! `t_f` (`4p - 2`: five switches for two masses, as the time-delay-filter literature has it),
//! equations are the final state at the target at rest (`2p`) and the flexible part of `z(t_f)`
//! zero (`2(p - 1)`). Residual vibration after `t_f` on a real plant with `r != 1` is then
//! second order in `r - 1`.
//!
//! At the optimum the actuated mass comes to rest exactly at `t_f`. That last stop is not taken
//! as an event (as in the plain solver's residual, the run slides through a stop in the last
//! `1e-4 t_f`): `z(t_f)` is the derivative of the runs in which the stop comes just after
//! `t_f`. Where `Z_V != 0` the stop moves with `r` (`dtau/dr = -Z_V / a^-`), and on the other
//! side (the stop before `t_f`, then stuck) the `v_s` component of `z` is cut to zero: the
//! derivative is one-sided there, by `Z_V`. The rigid part `(Z_X, Z_V)` is reported
//! ([`RobustReport::rigid_sensitivity`]): zero without velocity zeros (exactly robust), else
//! the first-order final position and velocity error per unit `r - 1` that remains (the note
//! says "not exactly robust"). Killing it too would take two more switches (`4p - 1`), not done.
//!
//! ## Solver and certificate
//!
//! Newton's method ([`crate::newton`]) on the residual above, with the exact Jacobian of the
//! final state ([`crate::sensitivity`]) and central differences of the (analytic) `z` for the
//! flexible rows. Starts: the warm start's robust profile when it has `4p - 3` switches; cold,
//! the frictionless undamped robust profile from antisymmetric guesses (`u(t_f - t) = -u(t)`,
//! each scaled so that its rigid-body motion ends at `d`; where none converges: from the
//! uniform chain continued in masses and springs, or from a larger displacement continued down
//! to `d`), then continuation in damping and in friction (sliding and static scaled together)
//! up to the model's; where the friction continuation stalls, Newton on the real plant from
//! the stalled profile and from guesses ranked by their residual there (the fastest converged
//! one wins); where none converges, from the plain time-optimal profile with a pulse pair
//! inserted; the last resort is the same at smaller displacements, continued in `d`. Every
//! answer is re-simulated with the plain simulation, and its residual and flexible
//! sensitivity are re-measured.
//!
//! Why the friction continuation stalls: the branch followed from the frictionless profile
//! ends at a fold before the model's friction. At the 14 points of the 200-point slider-box
//! sample (`tests/coverage.rs`) where it stalls at `d` itself: at 9, Newton at the refused
//! step ends where the Jacobian is nearly singular (smallest singular value `2e-7` to `3e-6`
//! of the largest, against `3e-5`-`2e-4` at the last converged step: a smooth fold; at 6
//! the final stop of the pushed mass, at `t_f`, is about to move into the manoeuvre); at
//! 4, a velocity zero of the pushed mass reaches a control switch (at two of them the
//! reversal just before the switch turns into a stick at it); at 1, a short stick of the
//! pushed mass shrinks to nothing. Where a velocity zero meets a switch the robust residual,
//! which contains `z`, a derivative of the trajectory, has a kink: a scan of the switch
//! across the reversal (at one of the four) shows the flexible rows' slopes of opposite sign
//! on either side, so the solutions on the two sides meet and vanish (a non-smooth fold).
//! Steps a thousand times smaller pass none of the 14. A robust profile of another shape
//! exists there all the same: at 13 of the 14, near the plain optimum with a pulse inserted
//! (most often a braking pulse in its long first arc).
//!
//! Certificate: without friction the robust problem is a linear time-optimal problem on
//! `[x; z]`, and [`augmented_certificate`] checks Pontryagin's conditions for it (costate of
//! the doubled system, `4p - 3` switching conditions, `H = 0`, the sign of the switching
//! function on every arc, sampled); a robust answer that passes is `certified` (a necessary
//! condition, as for the plain solver). With friction the augmented costate would jump at the
//! velocity zeros by terms with second derivatives in `r`; those jumps are not derived here.
//! Instead [`needle_certificate`] checks the same sign condition by needle variations
//! ([`crate::needle`]): the first-order change of `t_f` when the input is flipped on a short
//! interval and the profile is brought back to the robust conditions with its own switches,
//! from simulations with and without such pulses at 12 instants of every sliding arc (a
//! sampled check; where it passes the answer is `certified`, and the note says how it was
//! checked). Where every five-switch candidate fails it, two switches more are tried
//! ([`with_inserted_pulse`]: a pulse where the check fails, then a quasi-Newton descent on
//! `t_f` among the profiles that meet the robust conditions); a stationary end point is
//! checked the same way (no second-order check: it is reached going down), and where it
//! fails too, one more pulse is inserted the same way, up to three times (`4p + 3` switches
//! at most, eleven for two masses). A pulse is
//! tried in up to three sliding arcs (the most wrong instant of each) until a descent ends
//! certified; a descent that ends where a pulse has shrunk to nothing gives the profile
//! without it. Where a descent stops short of stationary, it stopped at a kink of the robust
//! conditions, a change of the pushed mass's motion (two reversals begin or end at a dip of
//! its velocity that just reaches zero, a stick begins or ends, a velocity zero crosses a switch),
//! where `z` is not smooth (at such a dip not even bounded); the note and
//! [`RobustReport::kink`] name it. Where that kink is a contact of the velocity with zero
//! (a dip's bottom or a switch touching it), [`kink::on_contact`] continues the descent with
//! the contact held and checks the conditions of a minimum there (module docs there); its end
//! replaces the answer where it is certified or faster. The other kinks (a velocity zero
//! crossing a switch, a stick beginning or ending) have no derived conditions.
//!
//! The needle check is first order: it says that no narrow pulse helps, not that no finite
//! one does, and several robust extremals coexist. So last, where the answer is still not
//! certified (thorough solves of undamped chains), a pulse pair goes in at instants spread
//! over it and the same descent runs from each ([`across_the_answer`]); a faster exact
//! profile replaces it. Random starts at the coverage sample (`multistart`, a test) find no
//! certified profile where the solver has none.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::SolveError;
use crate::filter::net_input;
use crate::model::{validate_displacement, System, SystemParams};
use crate::newton::{newton, NewtonOutcome};
use crate::propagation::augmented_exp;
use crate::sensitivity::{breakaway_saltation, final_state_jacobian, MAX_SALTATION_RATIO};
use crate::series::{check_samples, sample_trajectory};
use crate::simulation::{Mode, Plant, Trajectory};
use crate::solution::{Candidate, Certificate, Origin, Sampled, Solution};
use crate::solver::{residual_run_windowed, simulate_theta, LAST_ARC_WINDOW, MAX_NEWTON_ITERATIONS, RESIDUAL_TOLERANCE, SLIDE_WINDOW};
use crate::structure::{structure, Structure};

mod kink;
#[cfg(test)]
mod multistart;

/// Which modelling error a profile is made robust to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Robust {
    /// The plain time-optimal profile.
    #[default]
    None,
    /// Robust to a common scale of every spring stiffness (see the module docs).
    Stiffness,
}

impl Robust {
    /// `"none"` or `"stiffness"`, as the CLI, the JSON request and the URL spell it.
    pub fn name(self) -> &'static str {
        match self {
            Robust::None => "none",
            Robust::Stiffness => "stiffness",
        }
    }

    /// Parses `none` (or an empty string) and `stiffness`; `Err` names the parameter `robust`.
    pub fn parse(s: &str) -> Result<Self, crate::ParameterError> {
        match s.trim() {
            "" | "none" => Ok(Robust::None),
            "stiffness" => Ok(Robust::Stiffness),
            other => Err(crate::ParameterError::new("robust", format!("must be `none` or `stiffness`, got `{other}`"))),
        }
    }
}

/// What a robust solve adds to its [`Solution`]: the price in `t_f` and how robust it is.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RobustReport {
    /// What the profile is robust to.
    pub parameter: Robust,
    /// `t_f` of the plain time-optimal answer for the same problem (NaN when that solve failed).
    pub plain_final_time: f64,
    /// The plain answer's control switches (empty when that solve failed): with
    /// `plain_final_time`, the plain profile that [`crate::robustness::robustness`] compares.
    pub plain_control_switches: Vec<f64>,
    /// `t_f / plain_final_time - 1`: the price of robustness as a fraction.
    pub price: f64,
    /// Largest flexible component of `dx(t_f)/dr` at the answer (the robust conditions'
    /// residual; `d x / d r` in state units per unit of `r`).
    pub flexible_sensitivity: f64,
    /// The rigid-body part `[Z_X, Z_V]` of `dx(t_f)/dr`: mass-weighted mean position and
    /// velocity sensitivity (zero, up to rounding, when the actuated mass never stops).
    pub rigid_sensitivity: [f64; 2],
    /// True when the rigid part is zero too (to `1e-8 max(d, 1)`): the whole final state is
    /// insensitive to first order.
    pub exactly_robust: bool,
    /// Where an answer with more switches than conditions is not stationary: the change of the
    /// pushed mass's motion at which the descent on `t_f` stopped, in words
    /// ([`kink_ahead`]), e.g. "a dip of the pushed mass's velocity reaches zero near t = 4.47
    /// (two velocity reversals begin there)".
    #[serde(default)]
    pub kink: Option<String>,
    /// Where a certified answer is the minimum on a contact ([`kink::on_contact`]): the
    /// contact, in words, e.g. "a dip of the pushed mass's velocity touches zero near t = 4.47".
    /// Its robustness is one-sided: a stiffness error of one sign moves the contact.
    #[serde(default)]
    pub contact: Option<String>,
}

/// The spring block `A_r = dA/dr` of `A` (every stiffness scaled by `r`, at `r = 1`).
fn spring_block(system: &System) -> DMatrix<f64> {
    let p = system.masses();
    let a = system.a();
    DMatrix::from_fn(2 * p, 2 * p, |i, j| if i >= p && j < p { a[(i, j)] } else { 0.0 })
}

/// `dx(t_f)/dr` along a simulated trajectory of `plant` (see the module docs): `z` propagated
/// exactly with `x` on every segment of positive length, with the saltation of velocity zeros.
/// `traj` must be a simulation on this plant ([`Plant::simulate`] or
/// [`Plant::simulate_sliding_after`]). A grazing velocity zero (acceleration within
/// `1 / MAX_SALTATION_RATIO` of the friction jump) passes `z` unchanged, as the Jacobian does.
pub fn stiffness_sensitivity(plant: &Plant, traj: &Trajectory) -> DVector<f64> {
    let sys = plant.system();
    let n = sys.dim();
    let q = sys.velocity_index();
    let ar = spring_block(sys);
    let mut ar_stuck = ar.clone();
    ar_stuck.row_mut(q).fill(0.0);
    let mut z = DVector::<f64>::zeros(n);
    let segs = &traj.segments;
    let mut big = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for (k, seg) in segs.iter().enumerate() {
        let tau = seg.end - seg.start;
        if tau > 0.0 {
            let (m, c) = plant.dynamics(seg.mode, seg.u);
            z = match plant.modes_of(seg.mode) {
                // Undamped: in closed form from the modes (`crate::modal`; the exponential of
                // the doubled system was most of a robust solve's time).
                Some(modes) => modes.advance_with_stiffness_derivative(&seg.x0, &z, &c, tau).1,
                None => {
                    let mr = if seg.mode == Mode::Stuck { &ar_stuck } else { &ar };
                    big.view_mut((0, 0), (n, n)).copy_from(m);
                    big.view_mut((n, n), (n, n)).copy_from(m);
                    big.view_mut((n, 0), (n, n)).copy_from(mr);
                    let mut f = DVector::<f64>::zeros(2 * n);
                    f.rows_mut(0, n).copy_from(&c);
                    let (phi, gamma) = augmented_exp(&big, &f, tau);
                    let mut w = DVector::<f64>::zeros(2 * n);
                    w.rows_mut(0, n).copy_from(&seg.x0);
                    w.rows_mut(n, n).copy_from(&z);
                    (phi * w + gamma).rows(n, n).into_owned()
                }
            };
            if seg.mode == Mode::Stuck {
                z[q] = 0.0;
            }
        }
        let Some(next) = segs.get(k + 1) else { break };
        if next.start >= traj.end || next.u != seg.u {
            continue; // an event at t_f is not taken; a control switch has a fixed time
        }
        if let (Mode::Stuck, Mode::Sliding(sigma)) = (seg.mode, next.mode) {
            // A spring breakaway with f_s > f_c: the guard F(x, r) + u = sigma f_s moves with r
            // through the spring force, g_r = m_s (A_r x)_q, and the field jumps by
            // f^+ - f^- = jump e_q (`crate::sensitivity::breakaway_saltation`).
            if let Some(b) = breakaway_saltation(plant, &next.x0, seg.u, sigma) {
                let g_r = sys.actuated_mass() * ar.row(q).dot(&next.x0.transpose());
                let dtau = -(b.gradient.dot(&z) + g_r) / b.rate_before;
                z[q] -= b.jump * dtau; // z^+ = z^- + (f^- - f^+) dtau/dr
            }
            continue;
        }
        if let (Mode::Sliding(sigma), new) = (seg.mode, next.mode) {
            let x = &next.x0;
            let (m, c) = plant.dynamics(seg.mode, seg.u);
            let a_minus = m.row(q).dot(&x.transpose()) + c[q];
            match new {
                Mode::Stuck => z[q] = 0.0,
                Mode::Sliding(s) if s != sigma => {
                    let jump = 2.0 * sys.friction() * sigma * sys.b()[q];
                    if a_minus.abs() * MAX_SALTATION_RATIO > jump.abs() {
                        let dtau = -z[q] / a_minus;
                        // f^- - f^+ = -2 f_c sigma B
                        z.axpy(-2.0 * sys.friction() * sigma * dtau, sys.b(), 1.0);
                    }
                }
                Mode::Sliding(_) => {}
            }
        }
    }
    z
}

/// The flexible part of `z`: neighbouring position differences, then neighbouring velocity
/// differences (`2(p - 1)` components).
pub fn flexible_part(system: &System, z: &DVector<f64>) -> DVector<f64> {
    let p = system.masses();
    DVector::from_fn(2 * (p - 1), |i, _| if i < p - 1 { z[i] - z[i + 1] } else { z[p + i - (p - 1)] - z[p + i - (p - 1) + 1] })
}

/// Number of components of [`flexible_part`]: `2(p - 1)`.
fn flexible_count(system: &System) -> usize {
    2 * (system.masses() - 1)
}

/// The rigid-body part `[Z_X, Z_V]` of `z`: mass-weighted mean position and velocity.
pub fn rigid_part(system: &System, z: &DVector<f64>) -> [f64; 2] {
    let p = system.masses();
    let m = &system.params().masses;
    let total = system.total_mass();
    let x = (0..p).map(|i| m[i] * z[i]).sum::<f64>() / total;
    let v = (0..p).map(|i| m[i] * z[p + i]).sum::<f64>() / total;
    [x, v]
}

/// Number of control switches of a robust profile of a `p`-mass chain: `4p - 3`.
pub fn robust_switches(masses: usize) -> usize {
    4 * masses - 3
}

/// The robust residual at `theta`: final state minus target, then the flexible part of `z`.
fn residual(plant: &Plant, d: f64, th: &[f64], window: Window) -> Option<(DVector<f64>, crate::simulation::Input, Trajectory)> {
    let (input, traj) = residual_run_windowed(plant, th, window)?;
    let sys = plant.system();
    let n = sys.dim();
    let flex = flexible_part(sys, &stiffness_sensitivity(plant, &traj));
    let mut r = DVector::zeros(n + flex.len());
    r.rows_mut(0, n).copy_from(&(&traj.final_state - sys.target(d)));
    r.rows_mut(n, flex.len()).copy_from(&flex);
    Some((r, input, traj))
}

/// The slide-through window of a residual run (a trait object: one copy of the Newton code).
type Window<'a> = &'a dyn Fn(&[f64]) -> f64;

/// Relative step of the central differences of `z` over the unknowns.
const Z_STEP: f64 = 1e-6;

/// Central differences of `f` over the unknowns, steps of [`Z_STEP`]` t_f` (one-sided where a
/// perturbed profile has no value; `None` where neither side has); `r = f(th)`.
fn central_differences(f: &dyn Fn(&[f64]) -> Option<DVector<f64>>, th: &[f64], r: &DVector<f64>) -> Option<DMatrix<f64>> {
    let mut j = DMatrix::zeros(r.len(), th.len());
    let mut pert = th.to_vec();
    let h = Z_STEP * th[th.len() - 1];
    for k in 0..th.len() {
        pert[k] = th[k] + h;
        let plus = f(&pert);
        pert[k] = th[k] - h;
        let minus = f(&pert);
        pert[k] = th[k];
        let col = match (plus, minus) {
            (Some(p), Some(m)) => (p - m) / (2.0 * h),
            (Some(p), None) => (p - r) / h,
            (None, Some(m)) => (r - m) / h,
            (None, None) => return None,
        };
        j.set_column(k, &col);
    }
    Some(j)
}

/// The robust residual at `th` and its Jacobian: the exact Jacobian of the final state
/// ([`final_state_jacobian`]) and central differences of the flexible part of `z` (one-sided
/// where a perturbed profile is not admissible); `None` when `th` cannot be simulated.
fn residual_and_jacobian(plant: &Plant, d: f64, th: &[f64], window: Window) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let n = plant.system().dim();
    let (r, input, traj) = residual(plant, d, th, window)?;
    let mut j = DMatrix::zeros(r.len(), th.len());
    j.view_mut((0, 0), (n, th.len())).copy_from(&final_state_jacobian(plant, &input, &traj));
    let fd = central_differences(&|p: &[f64]| residual(plant, d, p, window).map(|(r, _, _)| r), th, &r)?;
    j.view_mut((n, 0), (r.len() - n, th.len())).copy_from(&fd.rows(n, r.len() - n));
    Some((r, j))
}

/// Newton on the robust residual with the slide-through window `window`.
fn newton_windowed(plant: &Plant, d: f64, theta0: Vec<f64>, window: Window) -> NewtonOutcome {
    let tol = RESIDUAL_TOLERANCE * d.max(1.0);
    newton(
        |th, jac| {
            if !jac {
                return residual(plant, d, th, window).map(|(r, _, _)| (r, None));
            }
            residual_and_jacobian(plant, d, th, window).map(|(r, j)| (r, Some(j)))
        },
        theta0,
        tol,
        MAX_NEWTON_ITERATIONS,
        false,
        None,
    )
}

/// Newton on the robust residual: a wide slide-through window first, then the narrow one
/// (as [`crate::solver`]'s `newton_friction`); converged only when the plain simulation at the
/// answer is exact.
fn newton_robust(plant: &Plant, d: f64, theta0: Vec<f64>) -> NewtonOutcome {
    let wide = |th: &[f64]| (SLIDE_WINDOW * th[th.len() - 1]).max(LAST_ARC_WINDOW * (th[th.len() - 1] - th[th.len() - 2]));
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let mut out = newton_windowed(plant, d, theta0, &wide);
    if out.converged && !exact(plant, d, &out.theta) {
        let first = out.iterations;
        out = newton_windowed(plant, d, out.theta, &narrow);
        out.iterations += first;
        out.converged = out.converged && exact(plant, d, &out.theta);
    }
    out
}

/// The plain simulation of `theta` ends at the target at rest (to ten times the tolerance).
fn exact(plant: &Plant, d: f64, theta: &[f64]) -> bool {
    simulate_theta(plant, theta).is_ok_and(|tr| (&tr.final_state - plant.system().target(d)).amax() <= 10.0 * RESIDUAL_TOLERANCE * d.max(1.0))
}

/// Antisymmetric guesses (`T_{n+1-i} = t_f - T_i`, the middle switch at `t_f / 2`) for
/// `4p - 3` switches: the first `2p - 2` switches as fractions of `t_f` (on a grid in
/// `(0, 1/2)`; for `p > 2`, whose grid is thinned, also [`RANDOM_GUESSES`] seeded random sorted
/// fractions), and `t_f` such that the rigid body ends at `d` (for a bang-bang input the
/// rigid-body displacement is `U t_f^2 phi / M` with `phi` fixed by the fractions).
fn antisymmetric_guesses(system: &System, d: f64) -> Vec<Vec<f64>> {
    let p = system.masses();
    let half = 2 * p - 2;
    let mut out = Vec::new();
    let levels: Vec<f64> = (1..=11).map(|i| i as f64 / 24.0).collect(); // (0, 0.5)
    let mut idx = vec![0usize; half];
    // Increasing index tuples over `levels` (at most a few hundred for p <= 3; sparser beyond).
    fn rec(levels: &[f64], idx: &mut Vec<usize>, pos: usize, start: usize, out: &mut Vec<Vec<f64>>, stride: usize) {
        if pos == idx.len() {
            out.push(idx.iter().map(|&i| levels[i]).collect());
            return;
        }
        let mut i = start;
        while i + (idx.len() - pos) <= levels.len() {
            idx[pos] = i;
            rec(levels, idx, pos + 1, i + 1, out, stride);
            i += stride;
        }
    }
    let stride = if p <= 2 { 1 } else { 2 };
    let mut fracs = Vec::new();
    rec(&levels, &mut idx, 0, 0, &mut fracs, stride);
    if p > 2 {
        // A fixed-seed linear congruential generator: the same guesses on every solve.
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut uniform = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 0.5
        };
        for _ in 0..RANDOM_GUESSES {
            let mut f: Vec<f64> = (0..half).map(|_| uniform()).collect();
            f.sort_by(|a, b| a.total_cmp(b));
            if f.windows(2).all(|w| w[1] - w[0] > 1e-3) && f[0] > 1e-3 && f[half - 1] < 0.499 {
                fracs.push(f);
            }
        }
    }
    for f in fracs {
        let mut c: Vec<f64> = f.clone();
        c.push(0.5);
        c.extend(f.iter().rev().map(|x| 1.0 - x));
        // Rigid-body displacement at t_f = 1: U / M * sum_j a_j (1 - t_j)^2 / 2.
        let mut times = vec![0.0];
        times.extend(&c);
        times.push(1.0);
        let amps: Vec<f64> = (0..times.len()).map(|j| if j == 0 || j == times.len() - 1 { if j == 0 { 1.0 } else { -(-1f64).powi(c.len() as i32) } } else { 2.0 * (-1f64).powi(j as i32) }).collect();
        let phi: f64 = times.iter().zip(&amps).map(|(t, a)| a * (1.0 - t).powi(2) / 2.0).sum();
        if !(phi > 0.0) {
            continue;
        }
        let tf = (d * system.total_mass() / (system.u_max() * phi)).sqrt();
        let mut th: Vec<f64> = c.iter().map(|x| x * tf).collect();
        th.push(tf);
        out.push(th);
    }
    out
}

/// Newton from [`RANDOM_STARTS`] seeded random profiles of `4p - 3` switches (half of them
/// antisymmetric, as the frictionless robust profiles are; `t_f` from 1 to 1.8 times the plain
/// `plain_tf`): the fastest exact robust profile reached. The last resort of
/// [`solve_robust_core`] (thorough solves), where every structured start fails: on the
/// 200-point robust coverage sample that is one point (a light pushed mass on a stiff spring,
/// which reverses many times), where 19 of 1,000 such starts converge (`multistart`, a test).
fn random_robust_profile(plant: &Plant, d: f64, plain_tf: f64, iterations: &mut usize) -> Option<Vec<f64>> {
    let n = robust_switches(plant.system().masses());
    // SplitMix64 with a fixed seed: the same starts on every solve.
    let mut state: u64 = 0x5EED_0F_5A_17_0001;
    let mut uniform = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut best: Option<Vec<f64>> = None;
    for k in 0..RANDOM_STARTS {
        let tf = plain_tf * (1.0 + 0.8 * uniform());
        let mut f: Vec<f64> = if k % 2 == 0 {
            let mut half: Vec<f64> = (0..n / 2).map(|_| 0.5 * uniform()).collect();
            half.sort_by(|a, b| a.total_cmp(b));
            let mirrored: Vec<f64> = half.iter().rev().map(|h| 1.0 - h).collect();
            half.push(0.5);
            half.extend(mirrored);
            half
        } else {
            let mut all: Vec<f64> = (0..n).map(|_| uniform()).collect();
            all.sort_by(|a, b| a.total_cmp(b));
            all
        };
        f.iter_mut().for_each(|v| *v *= tf);
        f.push(tf);
        let out = newton_robust(plant, d, f);
        *iterations += out.iterations;
        if out.converged && crate::profile::admissible(&out.theta) && best.as_ref().is_none_or(|b| out.theta[n] < b[n]) {
            best = Some(out.theta);
        }
    }
    best
}

/// Random starts [`random_robust_profile`] runs Newton from.
const RANDOM_STARTS: usize = 200;

/// Seeded random antisymmetric guesses added for chains of more than two masses.
const RANDOM_GUESSES: usize = 400;

/// Antisymmetric guesses Newton is run from: those with the smallest robust residual (two
/// masses; twice as many beyond).
const GUESSES_TRIED: usize = 8;

/// The fastest frictionless, undamped robust profile found by Newton from the
/// [`GUESSES_TRIED`] antisymmetric guesses with the smallest residual.
fn frictionless_robust(system: &System, d: f64, iterations: &mut usize) -> Result<Vec<f64>, SolveError> {
    let base = System::new(SystemParams { friction: 0.0, static_friction: None, damping: vec![], ..system.params().clone() })?;
    let plant = Plant::new(&base);
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let mut ranked: Vec<(f64, Vec<f64>)> = antisymmetric_guesses(&base, d)
        .into_iter()
        .filter_map(|g| residual(&plant, d, &g, &narrow).map(|(r, _, _)| (r.amax(), g)))
        .filter(|(r, _)| r.is_finite())
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best: Option<Vec<f64>> = None;
    let tried = if base.masses() > 2 { 2 * GUESSES_TRIED } else { GUESSES_TRIED };
    for (_, g) in ranked.into_iter().take(tried) {
        let out = newton_robust(&plant, d, g);
        *iterations += out.iterations;
        if out.converged && best.as_ref().map_or(true, |b| out.theta[out.theta.len() - 1] < b[b.len() - 1] * (1.0 - 1e-9)) {
            best = Some(out.theta);
        }
    }
    if best.is_none() && base.masses() > 2 {
        best = from_uniform_chain(&base, d, iterations);
    }
    if best.is_none() {
        best = from_larger_displacement(&plant, d, iterations);
    }
    best.ok_or_else(|| SolveError::NotConverged { iterations: *iterations, residual: f64::INFINITY })
}

/// Displacements tried, as multiples of `d`, when the guesses fail at `d` itself (for a small
/// `d` the pulses of the robust profile are narrower than the guesses' grid resolves).
const LARGER_DISPLACEMENTS: [f64; 3] = [2.0, 4.0, 8.0];

/// The robust profile at a larger displacement ([`LARGER_DISPLACEMENTS`], from the guesses
/// alone), continued in the displacement down to `d`.
fn from_larger_displacement(plant: &Plant, d: f64, iterations: &mut usize) -> Option<Vec<f64>> {
    let base = plant.system();
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    for factor in LARGER_DISPLACEMENTS {
        let far = d * factor;
        let mut ranked: Vec<(f64, Vec<f64>)> =
            antisymmetric_guesses(base, far).into_iter().filter_map(|g| residual(plant, far, &g, &narrow).map(|(r, _, _)| (r.amax(), g))).filter(|(r, _)| r.is_finite()).collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        let tried = if base.masses() > 2 { 2 * GUESSES_TRIED } else { GUESSES_TRIED };
        for (_, g) in ranked.into_iter().take(tried) {
            let out = newton_robust(plant, far, g);
            *iterations += out.iterations;
            if out.converged {
                // d(s) from far down to d, geometrically.
                if let Ok(th) = continuation_of(out.theta, &|s| Ok((base.clone(), far * (d / far).powf(s))), iterations) {
                    return Some(th);
                }
            }
        }
    }
    None
}

/// For a chain of more than two masses whose guesses all failed: the robust profile of the
/// uniform chain (every mass the mean mass, every spring the mean stiffness), continued in the
/// masses and stiffnesses to `base` (frictionless, undamped).
fn from_uniform_chain(base: &System, d: f64, iterations: &mut usize) -> Option<Vec<f64>> {
    let params = base.params().clone();
    let p = params.masses.len();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let uniform = SystemParams { masses: vec![mean(&params.masses); p], stiffness: vec![mean(&params.stiffness); p - 1], ..params.clone() };
    if uniform == params {
        return None;
    }
    let start = frictionless_robust(&System::new(uniform.clone()).ok()?, d, iterations).ok()?;
    let blend = |a: &[f64], b: &[f64], s: f64| a.iter().zip(b).map(|(x, y)| x + s * (y - x)).collect::<Vec<f64>>();
    continuation(
        d,
        start,
        &|s| Ok(System::new(SystemParams { masses: blend(&uniform.masses, &params.masses, s), stiffness: blend(&uniform.stiffness, &params.stiffness, s), ..params.clone() })?),
        iterations,
    )
    .ok()
}

/// Where a [`continuation`] stalled: the last converged profile and its residual there.
struct Stalled {
    theta: Vec<f64>,
    residual: f64,
}

/// Continuation from `theta` along `system(s)`, `s` from 0 to 1 (secant predictor, adaptive
/// step); `Err` with the last converged profile when the step falls below `1e-4` (a fold or a
/// change of the friction structure the path cannot follow).
fn continuation(d: f64, theta: Vec<f64>, system: &dyn Fn(f64) -> Result<System, SolveError>, iterations: &mut usize) -> Result<Vec<f64>, Stalled> {
    continuation_of(theta, &|s| Ok((system(s)?, d)), iterations)
}

/// [`continuation`] along a path of plants and displacements `problem(s)`.
fn continuation_of(mut theta: Vec<f64>, problem: &dyn Fn(f64) -> Result<(System, f64), SolveError>, iterations: &mut usize) -> Result<Vec<f64>, Stalled> {
    let mut s: f64 = 0.0;
    let mut ds: f64 = 0.25;
    let mut prev: Option<(f64, Vec<f64>)> = None;
    while s < 1.0 {
        let next = (s + ds).min(1.0);
        let guess = match &prev {
            Some((sp, tp)) => {
                let r = (next - s) / (s - sp);
                let g: Vec<f64> = theta.iter().zip(tp).map(|(t, o)| t + r * (t - o)).collect();
                if crate::profile::admissible(&g) { g } else { theta.clone() }
            }
            None => theta.clone(),
        };
        let (plant, d) = match problem(next) {
            Ok((sys, d)) => (Plant::new(&sys), d),
            Err(_) => return Err(Stalled { theta, residual: f64::INFINITY }),
        };
        let out = newton_robust(&plant, d, guess);
        *iterations += out.iterations;
        if out.converged {
            prev = Some((s, std::mem::replace(&mut theta, out.theta)));
            s = next;
            ds *= 1.5;
        } else {
            ds *= 0.25;
            if ds < 1e-4 {
                return Err(Stalled { theta, residual: out.residual });
            }
        }
    }
    Ok(theta)
}

/// Samples per arc on which [`augmented_certificate`] checks the sign of the switching function.
pub const SIGN_SAMPLES: usize = 64;

/// Smallest ratio of the second-smallest to the largest singular value of the switching
/// conditions' matrix: below it the costate would not be unique up to scale.
const NULL_RATIO: f64 = 1e-8;

/// The doubled system of the robust problem without friction: `w = [x; z]`,
/// `w' = [[A, 0], [A_r, A]] w + [B; 0] u`.
fn augmented_matrix(system: &System) -> DMatrix<f64> {
    let n = system.dim();
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(system.a());
    m.view_mut((n, n), (n, n)).copy_from(system.a());
    m.view_mut((n, 0), (n, n)).copy_from(&spring_block(system));
    m
}

/// Pontryagin's conditions for the frictionless robust problem, and its costate.
///
/// The robust problem without friction is a linear time-optimal problem on `w = [x; z]`
/// ([`augmented_matrix`]) with the terminal conditions `x(t_f) = x_f` and `F z(t_f) = 0` (`F`
/// the neighbouring differences of [`flexible_part`]; the rigid part of `z` is free, and zero
/// anyway). So `lambda' = -M^T lambda` and `lambda(t_f) = E nu` with `E = diag(I, F^T)`
/// (`4p - 2` multipliers), the switching function is `h(t) = [B; 0]^T lambda(t)` and
/// `u = -U sign(h)`. The `4p - 3` conditions `h(T_i) = 0` leave a one-dimensional null space
/// for `nu` (unique when [`NULL_RATIO`] allows), scaled so that `H(0) = 1 + U h(0) = 0`; `H` is then
/// constant (an autonomous linear system). The verdict: `h` has the sign opposite to `u` on
/// every arc, checked on [`SIGN_SAMPLES`] instants of each (a sampled check, unlike the plain
/// certificate's exact root search). The certificate's `final_costate` is `lambda(t_f) = E nu`
/// of the doubled system (`4p` values: `x` then `z` costates), `initial_costate` its
/// `lambda(0)`; `stuck_jumps` is empty.
pub fn augmented_certificate(system: &System, theta: &[f64]) -> Certificate {
    let n = system.dim();
    let p = system.masses();
    let m = augmented_matrix(system);
    let mut bt = DVector::zeros(2 * n);
    bt.rows_mut(0, n).copy_from(system.b());
    let mut e = DMatrix::zeros(2 * n, 2 * n - 2);
    for i in 0..n {
        e[(i, i)] = 1.0;
    }
    for i in 0..(p - 1) {
        for (off, col) in [(0, i), (p, p - 1 + i)] {
            e[(n + off + i, n + col)] = 1.0;
            e[(n + off + i + 1, n + col)] = -1.0;
        }
    }
    let (switches, tf) = theta.split_at(theta.len() - 1);
    let tf = tf[0];
    // r(t) = (E^T e^{M (t_f - t)} [B; 0])^T, so h(t) = r(t) nu.
    let row = |t: f64| (e.transpose() * (crate::propagation::expm(&(&m * (tf - t))) * &bt)).transpose();
    let mut r = DMatrix::zeros(switches.len(), 2 * n - 2);
    for (i, &t) in switches.iter().enumerate() {
        r.set_row(i, &row(t));
    }
    let fail = |note: String| Certificate { certified: false, switching_function_ok: false, max_abs_hamiltonian: f64::NAN, note: Some(note), ..Default::default() };
    // 4p - 3 rows, 4p - 2 columns: a null vector exists; it is the singular vector of the
    // square R^T R of the smallest singular value (the SVD the Newton solver links anyway),
    // unique when the next one is not small too.
    let svd = (r.transpose() * &r).svd(true, false);
    let Some(u) = svd.u else { return fail("no costate: the SVD of the switching conditions failed".into()) };
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
    let sigma = |k: usize| svd.singular_values[order[k]].max(0.0).sqrt();
    let smax = sigma(order.len() - 1);
    if order.len() < 2 || !(sigma(1) > NULL_RATIO * smax) {
        return fail(format!("the costate is not unique: the switching conditions leave more than one direction free (second singular value / largest = {:.1e})", sigma(1.min(order.len() - 1)) / smax));
    }
    let nu = u.column(order[0]).into_owned();
    let h0 = row(0.0).dot(&nu.transpose());
    if !(h0.abs() > 1e-300) {
        return fail("no costate with H = 0: the switching function vanishes at t = 0".into());
    }
    let nu = nu * (-1.0 / (system.u_max() * h0));
    let lambda_f = &e * &nu;
    let lambda0 = crate::propagation::expm(&(m.transpose() * tf)) * &lambda_f;
    // Sign check on every arc: u = +U on even arcs, -U on odd ones; h must have the other sign.
    let mut times = vec![0.0];
    times.extend_from_slice(switches);
    times.push(tf);
    let scale = (1.0 / system.u_max()).max(1e-300);
    let mut note = None;
    'arcs: for (k, w) in times.windows(2).enumerate() {
        let u_sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        for j in 1..SIGN_SAMPLES {
            let t = w[0] + (w[1] - w[0]) * j as f64 / SIGN_SAMPLES as f64;
            let h = row(t).dot(&nu.transpose());
            if !(h * u_sign < -1e-9 * scale) {
                note = Some(format!("B^T lambda has the wrong sign at t = {} (arc {} of the robust profile, h = {h:.2e})", crate::error::human(t), k + 1));
                break 'arcs;
            }
        }
    }
    // H(t_f) = 1 + lambda(t_f)^T (M w(t_f) + [B; 0] u_last), from the exact final state.
    let mut w = DVector::zeros(2 * n);
    let mut t0 = 0.0;
    for (k, &t1) in times[1..].iter().enumerate() {
        let u = if k % 2 == 0 { system.u_max() } else { -system.u_max() };
        let (phi, gamma) = augmented_exp(&m, &(&bt * u), t1 - t0);
        w = phi * w + gamma;
        t0 = t1;
    }
    let u_last = if switches.len() % 2 == 0 { system.u_max() } else { -system.u_max() };
    let h_end = 1.0 + lambda_f.dot(&(&m * &w + &bt * u_last));
    let max_abs_hamiltonian = h_end.abs();
    if note.is_none() && !(max_abs_hamiltonian <= crate::certificate::HAMILTONIAN_TOLERANCE) {
        note = Some(format!("the Hamiltonian reaches {max_abs_hamiltonian:.2e} instead of staying 0"));
    }
    let switching_function_ok = note.is_none();
    Certificate { certified: note.is_none(), switching_function_ok, max_abs_hamiltonian, initial_costate: lambda0.iter().copied().collect(), final_costate: lambda_f.iter().copied().collect(), stuck_jumps: vec![], grazes: vec![], note }
}

/// The robust residual as the needle check reads it ([`crate::needle::Residual`]): `R` with
/// the narrow slide-through window of the answer's last Newton run, and the number of events
/// of its run.
fn needle_residual<'a>(plant: &'a Plant, d: f64) -> impl Fn(&[f64]) -> Option<(DVector<f64>, usize)> + 'a {
    move |th: &[f64]| residual(plant, d, th, &|t: &[f64]| SLIDE_WINDOW * t[t.len() - 1]).map(|(r, _, traj)| (r, traj.events.len()))
}

/// Pontryagin's sign condition for the robust problem with friction, by needle variations
/// ([`crate::needle::certify`]) of the robust residual (final state and flexible part of `z`,
/// with the slide-through window of the answer's last Newton run) and its Jacobian;
/// `trajectory` is the plain run of `theta`.
fn needle_certificate(plant: &Plant, d: f64, theta: &[f64], trajectory: &Trajectory) -> Certificate {
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let Some((_, j)) = residual_and_jacobian(plant, d, theta, &narrow) else {
        return Certificate { max_abs_hamiltonian: f64::NAN, note: Some("the needle check cannot be made: the robust residual cannot be evaluated".into()), ..Default::default() };
    };
    let r = needle_residual(plant, d);
    crate::needle::certify(&r, theta, &j, trajectory, "the robust problem")
}

/// The switching function `h(t)` and Hamiltonian `H(t)` of the frictionless robust problem at
/// `times`, from `lambda(t_f)` of [`augmented_certificate`] (`theta` the profile), walked back
/// as the certificate's own rows are (see [`crate::costate`]: forwards from `lambda(0)` a
/// damped mode's component is lost to rounding).
fn augmented_series(system: &System, theta: &[f64], lambda_f: &[f64], times: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = system.dim();
    let m = augmented_matrix(system);
    let mut bt = DVector::zeros(2 * n);
    bt.rows_mut(0, n).copy_from(system.b());
    let lf = DVector::from_column_slice(lambda_f);
    let (switches, tf) = theta.split_at(theta.len() - 1);
    let tf = tf[0];
    let input = crate::profile::input(system.u_max(), switches);
    let mut h = Vec::with_capacity(times.len());
    let mut ham = Vec::with_capacity(times.len());
    // w at the start of the current level, and that level's start.
    let (mut w0, mut t0, mut next) = (DVector::zeros(2 * n), 0.0, 0usize);
    for &t in times {
        while next < switches.len() && switches[next] <= t {
            let u = input.levels[next];
            let (phi, gamma) = augmented_exp(&m, &(&bt * u), switches[next] - t0);
            w0 = phi * w0 + gamma;
            t0 = switches[next];
            next += 1;
        }
        let u = input.levels[next];
        let (phi, gamma) = augmented_exp(&m, &(&bt * u), t - t0);
        let w = phi * &w0 + gamma;
        let lambda = crate::propagation::expm(&(m.transpose() * (tf - t))) * &lf;
        h.push(bt.dot(&lambda));
        ham.push(1.0 + lambda.dot(&(&m * &w + &bt * u)));
    }
    (h, ham)
}

/// Antisymmetric guesses tried on the plant with friction when the continuation stalls.
const GUESSES_WITH_FRICTION: usize = 6;

/// The cold robust solve: the frictionless undamped robust profile, continued in damping and
/// then in friction. Where the friction continuation stalls (a fold of the branch, or a change
/// of the friction structure it cannot follow), Newton on the real plant from the stalled
/// profile, from the frictionless one, and from the [`GUESSES_WITH_FRICTION`] antisymmetric
/// guesses with the smallest residual there (their `t_f` scaled for `U` and for `U - f_c`);
/// the fastest that converges is the answer. Where none does, Newton from the plain optimum
/// `plain` with a pulse pair inserted ([`from_plain_with_pulse_pair`]); where that fails too,
/// the starts above at smaller displacements ([`SMALLER_DISPLACEMENTS`]), continued in `d` up
/// to `d`: the costly last resort (up to a few seconds), skipped with
/// [`crate::Effort::Interactive`].
fn cold(system: &System, plant: &Plant, d: f64, plain: Option<&Solution>, iterations: &mut usize, effort: crate::Effort) -> Result<(Vec<f64>, Origin), SolveError> {
    let e = match cold_at(system, plant, d, iterations) {
        Ok(found) => return Ok(found),
        Err(e) => e,
    };
    if let Some(found) = plain.and_then(|p| from_plain_with_pulse_pair(plant, d, p, iterations, effort).into_iter().next()) {
        return Ok((found, Origin::PlainWithPulsePair));
    }
    match effort {
        crate::Effort::Interactive => Err(e),
        crate::Effort::Thorough => {
            // Continuation in the displacement from a smaller one, with the friction on.
            for factor in SMALLER_DISPLACEMENTS {
                let near = d * factor;
                if near < crate::model::MIN_DISPLACEMENT {
                    break;
                }
                if let Ok((th, _)) = cold_at(system, plant, near, iterations) {
                    if let Ok(th) = continuation_of(th, &|s| Ok((system.clone(), near * (d / near).powf(s))), iterations) {
                        return Ok((th, Origin::FrictionContinuation));
                    }
                }
            }
            Err(e)
        }
    }
}

/// Centres of the pulse pairs of [`pulse_pair_starts`]: `k / 16` of the plain `t_f`, `k = 1..=15`.
const PULSE_CENTRES: usize = 15;

/// Pulse widths (fractions of the plain `t_f`) and stretches of the whole profile (switches
/// and `t_f`: the robust profile is slower than the plain one) of [`pulse_pair_starts`].
struct PulseGrid {
    widths: [f64; 2],
    stretches: [f64; 2],
}

/// The grids [`from_plain_with_pulse_pair`] tries in turn: narrow pulses and a small price
/// first; where none of those converges ([`crate::Effort::Thorough`] only), wide pulses and a
/// price of 30-70% (measured: one more point of the five that the first grid leaves on two
/// seeded samples of 200 and 300 points).
const PULSE_GRIDS: [PulseGrid; 2] = [PulseGrid { widths: [0.03, 0.08], stretches: [1.0, 1.05] }, PulseGrid { widths: [0.08, 0.2], stretches: [1.3, 1.7] }];

/// Starts [`from_plain_with_pulse_pair`] runs Newton from with [`crate::Effort::Interactive`]
/// (the best ranked; all of them otherwise).
const PULSE_STARTS_INTERACTIVE: usize = 12;

/// Robust starts built from the plain time-optimal profile `plain` (switches, then `t_f`)
/// with `n` switches: where `n` is two short of [`robust_switches`], a pulse pair (a pulse
/// of the opposite sign inside an arc) centred at each of [`PULSE_CENTRES`] instants with
/// each of the grid's widths, skipped where it would cover a plain switch or not fit in
/// `(0, t_f)`; where `n` is the robust count already, the plain profile itself. Each
/// stretched by each of the grid's stretches. Empty for any other count.
fn pulse_pair_starts(plain: &[f64], masses: usize, grid: &PulseGrid) -> Vec<Vec<f64>> {
    let Some((&tf, switches)) = plain.split_last() else { return Vec::new() };
    let want = robust_switches(masses);
    let mut bases: Vec<Vec<f64>> = Vec::new();
    if switches.len() == want {
        bases.push(switches.to_vec());
    } else if switches.len() + 2 == want {
        for k in 1..=PULSE_CENTRES {
            let centre = k as f64 / (PULSE_CENTRES + 1) as f64 * tf;
            for w in grid.widths {
                let (a, b) = (centre - 0.5 * w * tf, centre + 0.5 * w * tf);
                if a <= 0.0 || b >= tf || switches.iter().any(|&t| t > a - 1e-3 * tf && t < b + 1e-3 * tf) {
                    continue;
                }
                let mut s: Vec<f64> = switches.iter().copied().chain([a, b]).collect();
                s.sort_by(|x, y| x.total_cmp(y));
                bases.push(s);
            }
        }
    }
    let mut out = Vec::new();
    for stretch in grid.stretches {
        for s in &bases {
            let mut th: Vec<f64> = s.iter().map(|t| t * stretch).collect();
            th.push(tf * stretch);
            out.push(th);
        }
    }
    out
}

/// Newton on the real plant from the plain optimum `plain` with a pulse pair inserted
/// ([`pulse_pair_starts`] on the first of [`PULSE_GRIDS`], then on the second where none
/// converged; ranked by their robust residual; with [`crate::Effort::Interactive`] only the
/// first [`PULSE_STARTS_INTERACTIVE`] of the first grid). Used where the friction continuation
/// stalls (folds where the branch followed from the frictionless profile ends, see the module
/// docs: a robust profile of another shape, near the plain one, often exists at the full
/// friction) and where the answer fails the needle check (another branch may be faster). Every
/// distinct profile that converges, fastest first.
fn from_plain_with_pulse_pair(plant: &Plant, d: f64, plain: &Solution, iterations: &mut usize, effort: crate::Effort) -> Vec<Vec<f64>> {
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let grids = match effort {
        crate::Effort::Interactive => &PULSE_GRIDS[..1],
        crate::Effort::Thorough => &PULSE_GRIDS[..],
    };
    for grid in grids {
        let mut ranked: Vec<(f64, Vec<f64>)> = pulse_pair_starts(&plain.profile().unknowns(), plant.system().masses(), grid)
            .into_iter()
            .filter_map(|g| residual(plant, d, &g, &narrow).map(|(r, _, _)| (r.amax(), g)))
            .filter(|(r, _)| r.is_finite())
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        let tried = match effort {
            crate::Effort::Interactive => PULSE_STARTS_INTERACTIVE,
            crate::Effort::Thorough => ranked.len(),
        };
        let mut found: Vec<Vec<f64>> = Vec::new();
        for (_, g) in ranked.into_iter().take(tried) {
            let out = newton_robust(plant, d, g);
            *iterations += out.iterations;
            if out.converged && !found.iter().any(|f| crate::solver::same(f, &out.theta)) {
                found.push(out.theta);
            }
        }
        if !found.is_empty() {
            found.sort_by(|a, b| a[a.len() - 1].total_cmp(&b[b.len() - 1]));
            return found;
        }
    }
    Vec::new()
}

/// Displacements, as fractions of `d`, from which [`cold`] continues in `d` when the starts at
/// `d` itself fail.
const SMALLER_DISPLACEMENTS: [f64; 3] = [0.5, 0.25, 0.1];

/// The starts of [`cold`] at one displacement (see there).
fn cold_at(system: &System, plant: &Plant, d: f64, iterations: &mut usize) -> Result<(Vec<f64>, Origin), SolveError> {
    let not_converged = |iterations: usize, residual: f64| SolveError::NotConverged { iterations, residual };
    let start = frictionless_robust(system, d, iterations)?;
    let params = system.params().clone();
    let fc = system.friction();
    let mut th = start;
    if !system.is_undamped() {
        let p0 = SystemParams { friction: 0.0, static_friction: None, ..params.clone() };
        th = continuation(d, th, &|s| Ok(System::new(SystemParams { damping: p0.damping.iter().map(|c| c * s).collect(), ..p0.clone() })?), iterations)
            .map_err(|e| not_converged(*iterations, e.residual))?;
    }
    if system.is_frictionless() {
        return Ok((th, Origin::FrictionlessStart));
    }
    // Sliding and static friction scaled together from zero (the frictionless start is free of
    // both: keeping `f_s` at the model's value would start the path at a plant that sticks
    // against `f_s` but slides without friction).
    let scaled = |s: f64| SystemParams { friction: fc * s, static_friction: params.static_friction.map(|f| f * s), ..params.clone() };
    let stalled = match continuation(d, th.clone(), &|s| Ok(System::new(scaled(s))?), iterations) {
        Ok(done) => return Ok((done, Origin::FrictionContinuation)),
        Err(stalled) => stalled,
    };
    let mut starts = vec![(stalled.theta, Origin::FrictionContinuation), (th, Origin::FrictionlessStart)];
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let stretch = (system.u_max() / (system.u_max() - fc)).sqrt();
    let mut ranked: Vec<(f64, Vec<f64>)> = antisymmetric_guesses(system, d)
        .into_iter()
        .flat_map(|g| [g.clone(), g.iter().map(|t| t * stretch).collect()])
        .filter_map(|g| residual(plant, d, &g, &narrow).map(|(r, _, _)| (r.amax(), g)))
        .filter(|(r, _)| r.is_finite())
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    starts.extend(ranked.into_iter().take(GUESSES_WITH_FRICTION).map(|(_, g)| (g, Origin::FrictionlessStart)));
    let mut best: Option<(Vec<f64>, Origin)> = None;
    let mut closest = stalled.residual;
    for (g, origin) in starts {
        let out = newton_robust(plant, d, g);
        *iterations += out.iterations;
        closest = closest.min(out.residual);
        if out.converged && best.as_ref().map_or(true, |(b, _)| out.theta[out.theta.len() - 1] < b[b.len() - 1] * (1.0 - 1e-9)) {
            best = Some((out.theta, origin));
        }
    }
    best.ok_or_else(|| not_converged(*iterations, closest))
}

/// Robust time-optimal solution for displacement `d` (see the module docs), warm-started from
/// `warm` when it is a robust profile of the same chain (`4p - 3` switches).
///
/// Also solves the plain problem (for [`RobustReport::price`]; its friction-ignored comparison
/// is reused). Returns `Err(Parameter)` for an invalid displacement, `Err(NoRobustProfile)` when
/// neither the warm start nor the cold starts and continuation converge.
pub fn solve_robust(system: &System, d: f64, warm: Option<&Solution>) -> Result<Solution, SolveError> {
    solve_robust_core(system, d, warm, None).map(|(s, _)| s)
}

/// [`solve_robust`] with the time series (as [`crate::solve_sampled_with`]), with `effort` for
/// the plain solve and for the robust one (`Interactive` skips the continuation from smaller
/// displacements, the robust solve's last resort).
pub fn solve_robust_sampled(system: &System, d: f64, warm: Option<&Solution>, samples: usize, effort: crate::Effort) -> Result<Sampled, SolveError> {
    check_samples(samples)?;
    let (solution, plain) = solve_robust_core(system, d, warm, Some(effort))?;
    let plant = Plant::new(system);
    let traj = simulate_theta(&plant, &solution.profile().unknowns())?;
    let mut series = sample_trajectory(&plant, &traj, samples);
    let c = &solution.certificate;
    if c.final_costate.len() == 2 * system.dim() {
        let (h, ham) = augmented_series(system, &solution.profile().unknowns(), &c.final_costate, &series.time);
        series.switching_function = h;
        series.hamiltonian = ham;
    } else {
        // With friction no costate of the robust problem is propagated (its sign condition is
        // checked by needle variations at a few instants): not plotted, rather than drawn as 0.
        series.switching_function.fill(f64::NAN);
        series.hamiltonian.fill(f64::NAN);
    }
    let ignored = match plain {
        Some(sampled) => sampled.ignored,
        None => crate::series::sample_ignored(system, &solution, samples)?,
    };
    Ok(Sampled { solution, series, ignored })
}

/// Widths of the pulse [`with_inserted_pulse`] starts from, as fractions of the sliding
/// segment it goes into, tried in turn until a descent from one ends faster.
const INSERTED_PULSES: [f64; 3] = [2e-3, 2e-4, 2e-5];

/// Sliding segments [`with_inserted_pulse`] tries a pulse in (the most wrong instant of each,
/// most wrong first), until a descent from one ends on a certified profile. Measured on the 41
/// points of the 200-point robust coverage sample that ended "not stationary" with one: three
/// certified 2 of them, and the median solve there went from 2.5 s to 3.3 s.
const INSERTION_SITES: usize = 3;

/// Where the needle check of a robust profile with friction fails, a faster robust profile
/// exists with a pulse of the opposite input where the check fails (the first-order gain of
/// the test `where_the_needle_check_fails_a_faster_robust_profile_exists`): two switches more,
/// two unknowns more than `theta` has. From a pulse at the worst sampled instant of a sliding
/// segment, [`crate::solver::descend_quasi_newton`] descends on `t_f` among the profiles that
/// meet the robust conditions, to where it cannot go further down (stationary, or a kink where
/// the friction structure changes); then [`crate::solver::restore_on`] brings the end point to
/// the solver's tolerance ([`track_inserted`]). Up to [`INSERTION_SITES`] segments are tried,
/// until an end point is certified. The fastest profile reached, if it is exact and faster than
/// `theta`, with its plain run and certificate.
fn with_inserted_pulse(plant: &Plant, d: f64, theta: &[f64], trajectory: &Trajectory, iterations: &mut usize) -> Option<(Vec<f64>, Trajectory, Certificate)> {
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let n = theta.len() - 1;
    let (_, j) = residual_and_jacobian(plant, d, theta, &narrow)?;
    let r = needle_residual(plant, d);
    let input = crate::simulation::Input::bang_bang(plant.system().u_max(), &theta[..n]);
    let taus = crate::needle::sample_instants(trajectory, theta[n]);
    let g = crate::needle::switching_function(&r, theta, &j, &|t| input.level_at(t), &taus);
    // The wrong instants (u B^T lambda > 0 there), most wrong first, and the first of each
    // sliding segment.
    let mut wrong: Vec<(f64, f64)> = taus.iter().zip(&g).filter_map(|(&t, v)| v.map(|v| (t, input.level_at(t) * v))).filter(|w| w.1 > 0.0).collect();
    wrong.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut sites: Vec<(f64, f64)> = Vec::new();
    for (tau, _) in wrong {
        let Some(seg) = trajectory.segments.iter().find(|s| s.start <= tau && tau < s.end) else { continue };
        if !sites.iter().any(|&(t, _)| seg.start <= t && t < seg.end) {
            sites.push((tau, seg.end - seg.start));
        }
    }
    let mut best: Option<(Vec<f64>, Trajectory, Certificate)> = None;
    for &(tau, length) in sites.iter().take(INSERTION_SITES) {
        // A pulse that changes the friction structure (stops the mass, or moves a stop) starts
        // the descent off the branch the needle check measured, where the restoration can
        // fail: narrower pulses then.
        let end = INSERTED_PULSES.iter().find_map(|&width| {
            let start = crate::needle::with_pulse(theta, tau, width * length).filter(|s| crate::profile::admissible(s))?;
            track_inserted(plant, d, start, iterations).filter(|end| end[end.len() - 1] < theta[n])
        });
        let Some(end) = end else { continue };
        let end = without_empty_pulse(plant, d, &end, iterations).filter(|e| e[e.len() - 1] < theta[n]).unwrap_or(end);
        let Ok(t) = simulate_theta(plant, &end) else { continue };
        let c = robust_certificate(plant, d, &end, &t);
        let certified = c.certified;
        if best.as_ref().is_none_or(|b| end[end.len() - 1] < b.0[b.0.len() - 1]) {
            best = Some((end, t, c));
        }
        if certified {
            break;
        }
    }
    best
}

/// Widths of the pulses [`across_the_answer`] inserts, as fractions of `t_f`.
const ACROSS_PULSES: [f64; 2] = [1e-2, 1e-3];

/// Instants [`across_the_answer`] inserts a pulse at: the middles of this many equal parts of
/// `[0, t_f]`.
const ACROSS_INSTANTS: usize = 8;

/// Several robust extremals coexist, and one with two switches more can be faster than the
/// answer: the needle check is Pontryagin's first-order condition (no narrow pulse helps, which
/// says nothing of a finite one), and where the answer is not stationary it has nothing to
/// say. Measured on the 200-point robust coverage sample with about 1,200 random starts per
/// point (`robust::multistart`): at 18 of the 165 certified answers a certified profile faster
/// by `5e-7` to `8e-4` of `t_f` exists, 17 of them found from a pulse pair inserted into the
/// answer, and at 22 of the 34 uncertified answers a faster exact one (by up to 3.4%). So a
/// pulse of the opposite input [`ACROSS_PULSES`] wide goes in at each of [`ACROSS_INSTANTS`]
/// instants spread over `theta`, and the descent of [`track_inserted`] runs from each. Returns
/// the fastest exact robust profile found that beats `theta`. (Run on every thorough answer
/// it made 2 of the 165 certified answers faster, by `1e-5` and `1.3e-4`, at the price of a
/// cold median of 0.61 s against 0.13 s, so [`solve_robust_core`] runs it only where the
/// answer is not certified: there it made 10 of the 34 faster, by up to 4.1%.)
fn across_the_answer(plant: &Plant, d: f64, theta: &[f64], iterations: &mut usize) -> Option<Vec<f64>> {
    let n = theta.len() - 1;
    let mut best: Option<Vec<f64>> = None;
    for i in 0..ACROSS_INSTANTS {
        let tau = theta[n] * (i as f64 + 0.5) / ACROSS_INSTANTS as f64;
        for width in ACROSS_PULSES {
            let Some(start) = crate::needle::with_pulse(theta, tau, width * theta[n]).filter(|s| crate::profile::admissible(s)) else { continue };
            let bar = best.as_ref().map_or(theta[n], |b| b[b.len() - 1]) * (1.0 - 1e-12);
            let Some(end) = track_inserted(plant, d, start, iterations).filter(|e| e[e.len() - 1] < bar) else { continue };
            best = Some(without_empty_pulse(plant, d, &end, iterations).filter(|e| e[e.len() - 1] < bar).unwrap_or(end));
        }
    }
    best
}

/// Steps of [`kink_ahead`] down the projected gradient, as fractions of `t_f`.
const KINK_PROBES: [f64; 4] = [1e-5, 1e-4, 1e-3, 1e-2];

/// Where a robust profile with more switches than conditions is not stationary, the descent
/// on `t_f` stopped at a kink: a change of the pushed mass's motion beyond which the robust
/// conditions cannot be restored (`z = dx/dr` is not smooth there; at a dip of the velocity
/// that just reaches zero it is not even bounded, since the two reversals' instants move like
/// the square root of the dip's depth). Steps down the projected gradient of `t_f` by
/// [`KINK_PROBES`] and names, in words, the first change met: two reversals begin or end, a
/// stick begins or ends, the last stop leaves `t_f`, two switches meet, or a velocity zero crosses
/// a switch. `None` where `theta` is stationary or no change is met.
fn kink_ahead(plant: &Plant, d: f64, theta: &[f64]) -> Option<String> {
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let n = theta.len() - 1;
    let (_, j) = residual_and_jacobian(plant, d, theta, &narrow)?;
    let mut e = DVector::zeros(n + 1);
    e[n] = 1.0;
    let g = crate::solver::project(&j, &e)?;
    if !(g.amax() > crate::needle::STATIONARITY) {
        return None;
    }
    let window: Window = &narrow;
    let motion = |th: &[f64]| residual_run_windowed(plant, th, window).map(|(_, t)| t.events.into_iter().filter(|e| e.kind != crate::simulation::EventKind::ControlSwitch).collect::<Vec<_>>());
    let base = motion(theta)?;
    let at = |t: f64| crate::error::human(t);
    for h in KINK_PROBES {
        let s = h * theta[n] / g.amax();
        let trial: Vec<f64> = theta.iter().zip(g.iter()).map(|(t, gi)| t - s * gi).collect();
        if !(trial[0] > 0.0) {
            return Some(format!("the first switch reaches t = 0 (from t = {})", at(theta[0])));
        }
        if let Some(i) = (0..n).find(|&i| trial[i + 1] <= trial[i]) {
            return Some(format!("two switches meet near t = {} (a pulse of the input shrinks to nothing)", at(theta[i])));
        }
        let Some(other) = motion(&trial) else { continue };
        let count = |ev: &[crate::simulation::Event], stick: bool| ev.iter().filter(|e| matches!(e.kind, crate::simulation::EventKind::VelocityZero { sticks, .. } if sticks == stick)).count();
        let first = base.iter().zip(&other).position(|(a, b)| a.kind != b.kind || (a.time - b.time).abs() > 1e-2 * theta[n]).unwrap_or(base.len().min(other.len()));
        let (reversals, sticks) = (count(&other, false) as i64 - count(&base, false) as i64, count(&other, true) as i64 - count(&base, true) as i64);
        // The first event that differs: the trial's where it has more, the profile's where fewer.
        let (more, fewer) = if reversals + sticks > 0 { (&other, &base) } else { (&base, &other) };
        let when = more.get(first).or(fewer.get(first)).map_or(theta[n], |e| e.time);
        let near_end = when > theta[n] * (1.0 - 1e-2);
        let what = match (reversals, sticks) {
            (0, 0) => None,
            _ if near_end => Some("the pushed mass's last stop leaves t_f (it stops before the end)".to_string()),
            (2, 0) => Some(format!("a dip of the pushed mass's velocity reaches zero near t = {} (two velocity reversals begin there)", at(when))),
            (-2, 0) => Some(format!("two velocity reversals of the pushed mass near t = {} meet and vanish (its velocity dip leaves zero)", at(when))),
            (_, 1..) => Some(format!("a stick of the pushed mass begins near t = {}", at(when))),
            (_, ..=-1) => Some(format!("a stick of the pushed mass ends near t = {}", at(when))),
            _ => Some(format!("the friction events of the pushed mass change near t = {}", at(when))),
        };
        if what.is_some() {
            return what;
        }
        // The same events: a velocity zero that crosses a switch.
        // (velocity zeros only: a breakaway by a switch sits at it by construction)
        let zero = |e: &crate::simulation::Event| matches!(e.kind, crate::simulation::EventKind::VelocityZero { .. });
        let crossed = base.iter().zip(&other).filter(|(a, _)| zero(a)).find_map(|(a, b)| theta[..n].iter().zip(&trial[..n]).find(|(s, t)| (a.time - **s) * (b.time - **t) < 0.0).map(|(s, _)| *s));
        if let Some(sw) = crossed {
            return Some(format!("a velocity zero of the pushed mass (a reversal or a stop) meets the switch at t = {}", at(sw)));
        }
    }
    None
}

/// Largest width, as a fraction of `t_f`, of a pulse that [`without_empty_pulse`] removes.
const EMPTY_PULSE: f64 = 1e-5;

/// A descent can end where a pulse has shrunk to nothing (two neighbouring switch times meet:
/// the bound `T_i <= T_{i+1}` is active, and the descent stops at it). The limit is the profile
/// without that pulse, two switches fewer: that one brought to the robust conditions (Newton
/// where it has `4p - 3` switches, [`track_inserted`] with more), if it is exact.
fn without_empty_pulse(plant: &Plant, d: f64, theta: &[f64], iterations: &mut usize) -> Option<Vec<f64>> {
    let n = theta.len() - 1;
    let i = (0..n.saturating_sub(1)).find(|&i| theta[i + 1] - theta[i] <= EMPTY_PULSE * theta[n])?;
    let mut fewer = theta.to_vec();
    fewer.drain(i..i + 2);
    if fewer.len() - 1 == robust_switches(plant.system().masses()) {
        let out = newton_robust(plant, d, fewer);
        *iterations += out.iterations;
        out.converged.then_some(out.theta)
    } else if fewer.len() - 1 > robust_switches(plant.system().masses()) {
        track_inserted(plant, d, fewer, iterations)
    } else {
        None
    }
}

/// The descent of [`with_inserted_pulse`] from `start` (`4p - 1` switches or more), then restored
/// to the solver's tolerance: the profile reached, if it is exact (also how a warm start
/// with that many switches is followed).
fn track_inserted(plant: &Plant, d: f64, start: Vec<f64>, iterations: &mut usize) -> Option<Vec<f64>> {
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let mut eval = |th: &[f64], jac: bool| {
        if jac {
            residual_and_jacobian(plant, d, th, &narrow).map(|(r, j)| (r, Some(j)))
        } else {
            residual(plant, d, th, &narrow).map(|(r, _, _)| (r, None))
        }
    };
    let tol = RESIDUAL_TOLERANCE * d.max(1.0);
    let trail = crate::solver::descend_quasi_newton(&mut eval, start, 1e3 * tol, iterations)?;
    // The last point that restores to the solver's tolerance and is exact (the very last can
    // sit at a kink, where the restoration fails).
    trail.into_iter().rev().find_map(|end| {
        let mut budget = 40;
        let (end, _) = crate::solver::restore_on(&mut eval, end, tol, &mut budget)?;
        (crate::profile::admissible(&end) && exact(plant, d, &end)).then_some(end)
    })
}

/// Most switches a robust profile gets pulses inserted into: `4p + 3` ([`PULSE_INSERTIONS`]
/// pairs into the `4p - 3` of [`robust_switches`]).
fn most_switches(masses: usize) -> usize {
    robust_switches(masses) + 2 * PULSE_INSERTIONS
}

/// Most pulse pairs [`choose`] inserts one after the other (`4p + 3` switches at most).
/// Measured on the 200-point robust coverage sample: three of its nine-switch answers failed
/// the needle check with two; a third pulse certified two of them (eleven switches, `t_f`
/// lower by `3e-3` and `1.4e-3`).
const PULSE_INSERTIONS: usize = 3;

/// Most candidates a robust solution keeps (fastest first) for a warm start to track.
const KEPT_CANDIDATES: usize = 4;

/// How much slower, relative to `t_f`, a certified profile on a contact may be than the
/// uncertified end point it was found from (the contact sits a margin inside its branch).
const CONTACT_SLOWER: f64 = 1e-7;

/// The robust answer among its candidates, with its certificate and plain run.
struct Chosen {
    theta: Vec<f64>,
    origin: Origin,
    certificate: Certificate,
    trajectory: Trajectory,
    candidates: Vec<Candidate>,
    contact: Option<String>,
}

/// Pontryagin's conditions for a robust profile: the doubled system's costate without
/// friction ([`augmented_certificate`]), needle variations with it ([`needle_certificate`]).
fn robust_certificate(plant: &Plant, d: f64, theta: &[f64], trajectory: &Trajectory) -> Certificate {
    let system = plant.system();
    if system.is_frictionless() {
        augmented_certificate(system, theta)
    } else {
        needle_certificate(plant, d, theta, trajectory)
    }
}

/// Several robust extremals coexist, as plain ones do: the candidates are the profile found
/// (`first`), the other candidates of the warm start tracked by Newton, and, where the fastest
/// of those fails its certificate (and a warm start lost a candidate, or there is none),
/// every robust profile that converges from the plain optimum with a pulse pair inserted
/// ([`from_plain_with_pulse_pair`]); where the fastest still fails it, warm or cold, pulses
/// inserted where the needle check fails ([`with_inserted_pulse`]). The fastest exact one is the
/// answer, with its certificate (a faster candidate is a feasible profile, so a slower one can
/// never be the optimum); the list keeps the [`KEPT_CANDIDATES`] fastest, with the verdicts
/// that were computed.
fn choose(plant: &Plant, d: f64, first: (Vec<f64>, Origin), warm: Option<&Solution>, plain: Option<&Solution>, iterations: &mut usize, effort: crate::Effort) -> Result<Chosen, SolveError> {
    let want = robust_switches(plant.system().masses());
    let mut found = vec![first];
    let push = |found: &mut Vec<(Vec<f64>, Origin)>, theta: Vec<f64>, origin: Origin| {
        if !found.iter().any(|(f, _)| crate::solver::same(f, &theta)) {
            found.push((theta, origin));
        }
    };
    // Every candidate of the warm start tracked (then the pulse-pair search is not run again
    // on a drag: it has nothing to add that the last solve did not see).
    let mut all_tracked = warm.is_some();
    for c in warm.map(|w| w.candidates.as_slice()).unwrap_or_default() {
        if c.control_switches.len() != want || found.iter().any(|(f, _)| f[..want] == c.control_switches[..]) {
            continue;
        }
        let mut start = c.control_switches.clone();
        start.push(c.final_time);
        let out = newton_robust(plant, d, start);
        *iterations += out.iterations;
        all_tracked &= out.converged;
        if out.converged {
            push(&mut found, out.theta, c.origin);
        }
    }
    let last = |t: &[f64]| t[t.len() - 1];
    let by_time = |a: &(Vec<f64>, Origin), b: &(Vec<f64>, Origin)| last(&a.0).total_cmp(&last(&b.0));
    found.sort_by(by_time);
    let mut trajectory = simulate_theta(plant, &found[0].0)?;
    let mut certificate = robust_certificate(plant, d, &found[0].0, &trajectory);
    if !certificate.certified && !all_tracked {
        if let Some(p) = plain {
            let fastest = found[0].0.clone();
            for theta in from_plain_with_pulse_pair(plant, d, p, iterations, effort) {
                push(&mut found, theta, Origin::PlainWithPulsePair);
            }
            found.sort_by(by_time);
            if !crate::solver::same(&found[0].0, &fastest) {
                trajectory = simulate_theta(plant, &found[0].0)?;
                certificate = robust_certificate(plant, d, &found[0].0, &trajectory);
            }
        }
    }
    // Still not certified: two switches more where the needle check fails, and again where the
    // stationary profile reached fails it too. (Also after a warm start whose candidates were
    // all tracked: at a new point the tracked profiles can fail where they passed before. Not
    // doing it there made 27 of 199 slider paths of the coverage sample end on an uncertified
    // five-switch profile slower than the cold solve's certified one.)
    let mut contact = None;
    for _ in 0..PULSE_INSERTIONS {
        // (at most `4p + 3` switches: a warm start that brought more, from a neighbour's
        // answer or the last step of a drag, gets no further pulses)
        if certificate.certified || effort != crate::Effort::Thorough || plant.system().is_frictionless() || found[0].0.len() + 1 > most_switches(plant.system().masses()) {
            break;
        }
        let Some((theta, t, c)) = with_inserted_pulse(plant, d, &found[0].0, &trajectory, iterations) else { break };
        found.insert(0, (theta, Origin::SwitchPairInserted));
        (trajectory, certificate) = (t, c);
    }
    // Still not certified where a descent stopped: the descent on the contact of the pushed
    // mass's velocity with zero it may have stopped at ([`kink::on_contact`]). Its end is an
    // exact robust profile; it is the answer where it is certified (within the contact's
    // margin of the end it started from) or faster.
    if !certificate.certified && effort == crate::Effort::Thorough && found[0].0.len() > want + 2 {
        if let Some(on) = kink::on_contact(plant, d, &found[0].0, iterations) {
            let tf = last(&found[0].0);
            let certified = on.certificate.certified && last(&on.theta) <= tf * (1.0 + CONTACT_SLOWER);
            if certified || last(&on.theta) < tf {
                certificate = if certified { on.certificate } else { robust_certificate(plant, d, &on.theta, &on.trajectory) };
                contact = certified.then_some(on.contact);
                trajectory = on.trajectory;
                found.insert(0, (on.theta, Origin::SwitchPairInserted));
            }
        }
    }
    let candidates = found
        .iter()
        .take(KEPT_CANDIDATES)
        .enumerate()
        .map(|(i, (th, origin))| Candidate { origin: *origin, final_time: last(th), control_switches: th[..th.len() - 1].to_vec(), certified: (i == 0).then_some(certificate.certified) })
        .collect();
    let (theta, origin) = found.swap_remove(0);
    Ok(Chosen { theta, origin, certificate, trajectory, candidates, contact })
}

/// Relative displacements of the neighbouring problems [`solve_robust_core`] solves where its
/// answer is not certified (as the plain solver's last resort, [`crate::solver`]).
const NEARBY_DISPLACEMENTS: [f64; 2] = [1.01, 0.99];

/// [`solve_robust_once`]; with `Effort::Thorough`, a warm answer with more switches than the
/// square count (pulses inserted on the slider path) or not certified is compared with the
/// cold answer at `d`, the faster exact one kept (on the 200-point robust coverage sample the
/// certified path mismatches went from 6 to 5, the uncertified ones from 1 to 0: two paths
/// that had tracked a slower certified profile end on the cold answer, and one path now
/// finds a faster one than the cold solve). Then, where its answer is not certified (warm or
/// cold, so that a slider path and a cold solve search alike): the robust problems at
/// the displacements of [`NEARBY_DISPLACEMENTS`] solved cold, each answer then warm-starting
/// the problem at `d` (origin [`Origin::FromNearbyDisplacement`]); the fastest exact robust
/// profile of all wins. Branches of robust extremals begin and end as `d` moves, and one that
/// the starts at `d` miss can be reached from a neighbour: on the 38 uncertified answers of
/// the 200-point robust coverage sample, 4 became certified (all faster) and 8 more faster.
/// Not for a damped chain: there every robust solve goes through the exponential of the
/// doubled system, and on the 100-point damped robust coverage sample the four extra solves
/// made one more answer certified (69 against 68) at the price of a cold 99th percentile of
/// 28 s and a slowest solve of 36 s, against 6.6 s and 7.2 s without them.
fn solve_robust_core(system: &System, d: f64, warm: Option<&Solution>, effort: Option<crate::Effort>) -> Result<(Solution, Option<Sampled>), SolveError> {
    let thorough = effort.unwrap_or_default() == crate::Effort::Thorough && !system.is_frictionless();
    // Where no start reaches the robust conditions: random ones (thorough solves), and then
    // no neighbouring displacements (their cold solves would fail the same way, twice).
    let (mut best, sampled, random) = match solve_robust_once(system, d, warm, effort) {
        Ok((best, sampled)) => (best, sampled, false),
        Err(e @ SolveError::NoRobustProfile { .. }) if thorough => match from_random_starts(system, d, effort) {
            Some((best, sampled)) => (best, sampled, true),
            None => return Err(e),
        },
        Err(e) => return Err(e),
    };
    let scale = d.max(1.0);
    let exact = |s: &Solution| s.residual <= 1e-9 * scale && s.robust.as_ref().is_some_and(|r| r.flexible_sensitivity <= 1e-8 * scale);
    let mut iterations = best.iterations;
    // A warm answer that a slider path reached through inserted pulses (more switches than
    // the square count), or that is not certified, is compared with the cold answer: several
    // certified robust extremals coexist, and the path's can be the slower one.
    if thorough && warm.is_some() && (best.control_switches.len() > robust_switches(system.masses()) || !best.certificate.certified) {
        if let Ok((cold, _)) = solve_robust_once(system, d, None, effort) {
            iterations += cold.iterations;
            if exact(&cold) && cold.final_time < best.final_time * (1.0 - 1e-12) {
                best = cold;
            }
        }
    }
    if !best.certificate.certified && thorough && system.is_undamped() && !random {
        for f in NEARBY_DISPLACEMENTS {
            let Ok((near, _)) = solve_robust_once(system, f * d, None, effort) else { continue };
            iterations += near.iterations;
            let Ok((mut there, _)) = solve_robust_once(system, d, Some(&near), effort) else { continue };
            iterations += there.iterations;
            if exact(&there) && there.final_time < best.final_time * (1.0 - 1e-12) {
                there.origin = Origin::FromNearbyDisplacement;
                best = there;
            }
        }
    }
    // Last, where the answer is still not certified (cold or warm, so that both routes end
    // alike): pulse pairs across it ([`across_the_answer`]).
    if !best.certificate.certified && thorough && system.is_undamped() && best.control_switches.len() + 2 <= most_switches(system.masses()) {
        if let Some(better) = across(system, d, &best, effort) {
            iterations += better.iterations;
            if exact(&better) && better.final_time < best.final_time * (1.0 - 1e-12) {
                // (the candidates of both, fastest first, for a warm start to track)
                let mut candidates = better.candidates.clone();
                let new = |c: &&Candidate| !better.candidates.iter().any(|k| k.control_switches == c.control_switches && k.final_time == c.final_time);
                candidates.extend(best.candidates.iter().filter(new).cloned());
                candidates.sort_by(|a, b| a.final_time.total_cmp(&b.final_time));
                candidates.truncate(KEPT_CANDIDATES);
                best = Solution { candidates, ..better };
            }
        }
    }
    best.iterations = iterations;
    Ok((best, sampled))
}

/// The robust solve warm-started from [`random_robust_profile`] (origin
/// [`Origin::RandomStarts`]), where one converges.
fn from_random_starts(system: &System, d: f64, effort: Option<crate::Effort>) -> Option<(Solution, Option<Sampled>)> {
    let plant = Plant::new(system);
    let plain_tf = crate::solve(system, d, None).ok()?.final_time;
    let mut iterations = 0;
    let theta = random_robust_profile(&plant, d, plain_tf, &mut iterations)?;
    solve_from(system, d, &theta, Origin::default(), Origin::RandomStarts, iterations, effort)
}

/// The robust solve warm-started from the profile `theta` (the warm start's origin
/// `seed_origin`, no other candidates), its answer and the candidates of that profile marked
/// `origin`; `iterations` spent finding `theta` are added to its count.
fn solve_from(system: &System, d: f64, theta: &[f64], seed_origin: Origin, origin: Origin, iterations: usize, effort: Option<crate::Effort>) -> Option<(Solution, Option<Sampled>)> {
    let n = theta.len() - 1;
    let seed = Solution { control_switches: theta[..n].to_vec(), final_time: theta[n], origin: seed_origin, ..Default::default() };
    let (mut s, sampled) = solve_robust_once(system, d, Some(&seed), effort).ok()?;
    s.iterations += iterations;
    s.origin = origin;
    for c in s.candidates.iter_mut().filter(|c| c.final_time == s.final_time) {
        c.origin = origin;
    }
    Some((s, sampled))
}

/// [`across_the_answer`] from the profile of `best`; where it finds a faster one, the robust
/// solve warm-started there (followed by the same descent), so that the answer is built and
/// reported as every other is. Not for a damped chain (each descent goes through the doubled
/// system's exponential there, as for [`NEARBY_DISPLACEMENTS`]).
fn across(system: &System, d: f64, best: &Solution, effort: Option<crate::Effort>) -> Option<Solution> {
    let plant = Plant::new(system);
    let theta = best.profile().unknowns();
    let mut iterations = 0;
    let end = across_the_answer(&plant, d, &theta, &mut iterations)?;
    solve_from(system, d, &end, best.origin, Origin::SwitchPairInserted, iterations, effort).map(|(s, _)| s)
}

/// The robust solve at `d` (from `warm` when given): the starts, the choice among the
/// candidates ([`choose`]) and the report.
#[inline(never)]
fn solve_robust_once(system: &System, d: f64, warm: Option<&Solution>, effort: Option<crate::Effort>) -> Result<(Solution, Option<Sampled>), SolveError> {
    validate_displacement(d)?;
    let p = system.masses();
    let plant = Plant::new(system);
    let mut iterations = 0;
    // The plain answer, for the price (warm-started from the plain answer the warm start knew
    // when it has one: its plain profile is not stored, so cold).
    let (plain, sampled) = match effort {
        Some(e) => match crate::solve_sampled_with(system, d, None, 2, e) {
            Ok(s) => (Some(s.solution.clone()), Some(s)),
            Err(_) => (None, None),
        },
        None => (crate::solve(system, d, None).ok(), None),
    };
    let mut theta: Option<(Vec<f64>, Origin)> = None;
    if let Some(w) = warm.filter(|w| w.control_switches.len() == robust_switches(p)) {
        let out = newton_robust(&plant, d, w.profile().unknowns());
        iterations += out.iterations;
        if out.converged {
            theta = Some((out.theta, w.origin));
        }
    }
    // A warm start with more switches (two or four, from [`with_inserted_pulse`]) is followed
    // by the same descent.
    if let Some(w) = warm.filter(|w| w.control_switches.len() > robust_switches(p)) {
        theta = track_inserted(&plant, d, w.profile().unknowns(), &mut iterations).map(|t| (t, w.origin));
    }
    let theta = match theta {
        Some(t) => t,
        None => cold(system, &plant, d, plain.as_ref(), &mut iterations, effort.unwrap_or_default()).map_err(|e| match e {
            SolveError::NotConverged { iterations, residual } => SolveError::NoRobustProfile { iterations, residual },
            e => e,
        })?,
    };
    let (theta, origin) = theta;
    let Chosen { theta, origin, mut certificate, trajectory, candidates, contact } = choose(&plant, d, (theta, origin), warm, plain.as_ref(), &mut iterations, effort.unwrap_or_default())?;
    let residual = (&trajectory.final_state - system.target(d)).amax();
    // z of the run that slides through a stop in the last SLIDE_WINDOW t_f, as Newton saw it:
    // the final stop sits at t_f, where z has one-sided values (see the module docs).
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let z = match residual_run_windowed(&plant, &theta, narrow) {
        Some((_, tr)) => stiffness_sensitivity(&plant, &tr),
        None => stiffness_sensitivity(&plant, &trajectory),
    };
    let flexible_sensitivity = flexible_part(system, &z).amax();
    let rigid = rigid_part(system, &z);
    let exactly_robust = rigid[0].abs().max(rigid[1].abs()) <= 1e-8 * d.max(1.0);
    let plain_final_time = plain.as_ref().map_or(f64::NAN, |s| s.final_time);
    let n = theta.len() - 1;
    let tf = theta[n];
    // Not stationary with more switches than conditions: name the kink the descent stopped at.
    let kink = if !certificate.certified && !system.is_frictionless() && n > robust_switches(p) { kink_ahead(&plant, d, &theta) } else { None };
    let report = RobustReport {
        parameter: Robust::Stiffness,
        plain_final_time,
        plain_control_switches: plain.as_ref().map(|s| s.control_switches.clone()).unwrap_or_default(),
        price: tf / plain_final_time - 1.0,
        flexible_sensitivity,
        rigid_sensitivity: rigid,
        exactly_robust,
        kink: kink.clone(),
        contact: contact.clone(),
    };
    let frictionless = system.is_frictionless();
    let verdict = match &certificate {
        c if c.certified && frictionless => "Pontryagin's conditions of the augmented problem (state [x; dx/dk]) hold".to_string(),
        c if c.certified && contact.is_some() => format!(
            "the fastest robust profile that does not cross the contact where {}: Pontryagin's sign condition by needle variations ({} instants per sliding arc) with the contact as an active constraint, and moving off it costs time (no second-order check); on the contact dx/dk has one-sided values, so the profile is robust to one sign of the stiffness error only (the other moves the contact, and the residual vibration grows at first order there)",
            contact.as_deref().unwrap_or_default(),
            crate::needle::SAMPLES_PER_SEGMENT
        ),
        c if c.certified => format!(
            "Pontryagin's sign condition of the robust problem holds by needle variations ({} instants per sliding arc: no pulse of the opposite input shortens t_f){}",
            crate::needle::SAMPLES_PER_SEGMENT,
            if n > robust_switches(p) { format!("; with {} switches more than the conditions, a stationary profile reached by descent on t_f (no second-order check)", n - robust_switches(p)) } else { String::new() }
        ),
        c => format!(
            "Pontryagin's conditions of the {} problem fail: {}{}",
            if frictionless { "augmented" } else { "robust" },
            c.note.clone().unwrap_or_default(),
            kink.as_ref().map_or(String::new(), |k| format!("; the descent on t_f stopped where {k}: there dx/dk is not smooth, and no minimum at that kink was certified (the conditions are derived on a contact of the pushed mass's velocity with zero, and held contacts did not reach one)"))
        ),
    };
    let mut note = format!(
        "robust to the stiffness: t_f = {} against {} for the plain optimum; a converged extremal of the robust problem (final state and the flexible part of dx/dk zero, largest {:.1e}); {verdict}",
        crate::error::human(tf),
        crate::error::human(plain_final_time),
        flexible_sensitivity
    );
    if !exactly_robust {
        note.push_str(&format!(
            "; not exactly robust: the actuated mass stops, and the rigid-body part of dx/dk is {} (position), {} (velocity)",
            crate::error::human(rigid[0]),
            crate::error::human(rigid[1])
        ));
    }
    certificate.note = Some(note);
    let Structure { velocity_zeros, stuck_intervals, region } = structure(&trajectory);
    let ignored_summary = plain.as_ref().map(|s| s.frictionless.clone()).unwrap_or_default();
    let solution = Solution {
        displacement: d,
        final_time: tf,
        control_switches: theta[..n].to_vec(),
        velocity_zeros,
        stuck_intervals,
        region,
        net_input: net_input(&plant, &trajectory, 1e-9 * tf),
        residual,
        certificate,
        frictionless: ignored_summary,
        iterations,
        origin,
        candidates,
        jacobian: None,
        robust: Some(report),
    };
    Ok((solution, sampled))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::simulation::Input;

    #[test]
    fn a_long_damped_robust_profile_has_its_switching_function_and_hamiltonian_plotted_from_t_f() {
        // The benchmark with a damper c = 0.5, no friction, U = 0.05, d = 16: the robust
        // profile that solve_robust returns (64.62 s, five switches). The damped mode's costate
        // component is e^{-24} smaller at t = 0 than at t_f: the series walked forwards from
        // lambda(0) drew H up to 1e-3 where the certificate (its rows from t_f) has 3e-11.
        let sys = System::new(SystemParams { damping: vec![0.5], friction: 0.0, u_max: 0.05, ..Default::default() }).unwrap();
        let theta = [30.96410662700814, 61.28028993681979, 61.84741210522573, 63.344988799628744, 64.12490694845697, 64.6222938884839];
        let c = augmented_certificate(&sys, &theta);
        assert!(c.certified, "{c:?}");
        let times: Vec<f64> = (0..400).map(|k| theta[5] * k as f64 / 399.0).collect();
        let (h, ham) = augmented_series(&sys, &theta, &c.final_costate, &times);
        assert!(ham.iter().all(|v| v.abs() < 1e-9), "H up to {:e}", ham.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
        let input = crate::profile::input(sys.u_max(), &theta[..5]);
        for (t, h) in times.iter().zip(&h) {
            if theta[..5].iter().all(|s| (t - s).abs() > 1e-2) {
                assert!(-input.level_at(*t).signum() * h > 0.0, "h = {h} at t = {t}");
            }
        }
    }

    /// `dx(t_f)/dr` by central differences of two exact simulations with every spring scaled
    /// by `1 +- h`.
    fn finite_difference(system: &System, input: &Input, tf: f64, h: f64) -> DVector<f64> {
        let run = |r: f64| {
            let params = system.params();
            let s = System::new(SystemParams { stiffness: params.stiffness.iter().map(|k| k * r).collect(), ..params.clone() }).unwrap();
            Plant::new(&s).simulate(input, tf).unwrap().final_state
        };
        (run(1.0 + h) - run(1.0 - h)) / (2.0 * h)
    }

    fn analytic(system: &System, input: &Input, tf: f64) -> (DVector<f64>, Trajectory) {
        let plant = Plant::new(system);
        let traj = plant.simulate(input, tf).unwrap();
        (stiffness_sensitivity(&plant, &traj), traj)
    }

    #[test]
    fn stiffness_sensitivity_matches_finite_differences_without_events() {
        // Frictionless benchmark chain, an arbitrary five-switch input: no saltation at all.
        let sys = System::new(SystemParams { friction: 0.0, ..Default::default() }).unwrap();
        let input = Input::bang_bang(1.0, &[0.7, 1.9, 3.1, 4.2, 5.6]);
        let (a, _) = analytic(&sys, &input, 6.5);
        let f = finite_difference(&sys, &input, 6.5, 1e-5);
        assert!((&a - &f).amax() < 1e-8 * a.amax().max(1.0), "{a} vs {f}");
        // The rigid-body part vanishes identically without friction.
        let [x, v] = rigid_part(&sys, &a);
        assert!(x.abs() < 1e-12 && v.abs() < 1e-12, "{x} {v}");
    }

    #[test]
    fn stiffness_sensitivity_matches_finite_differences_through_reversals_and_sticks() {
        // The paper's benchmark input (eq. (35)) reverses mass 1 twice; a damped three-mass
        // chain with strong friction sticks. Both against central differences of the exact
        // simulation, which finds the moved events by itself.
        let bench = System::benchmark();
        let input = Input::bang_bang(1.0, &[1.8164, 3.1498, 4.4047]);
        let (a, traj) = analytic(&bench, &input, 5.2298);
        assert!(traj.has_reversal(1e-9));
        let f = finite_difference(&bench, &input, 5.2298, 1e-5);
        assert!((&a - &f).amax() < 1e-7 * a.amax().max(1.0), "{a} vs {f}");
        assert!(rigid_part(&bench, &a)[1].abs() > 1e-3, "friction couples the rigid mode: {a}");

        // Input off after a push: mass 1 stops and sticks, and the springs later break it free.
        let sticky = System::new(SystemParams { masses: vec![1.0, 1.0, 1.0], stiffness: vec![2.0, 2.0], damping: vec![0.1, 0.0], friction: 0.3, ..Default::default() }).unwrap();
        let input = Input { times: vec![1.0], levels: vec![1.0, 0.0] };
        let (a, traj) = analytic(&sticky, &input, 6.0);
        assert!(!traj.stuck_intervals(1e-9).is_empty(), "{:?}", traj.events);
        assert!(traj.events.iter().any(|e| e.kind == crate::simulation::EventKind::Breakaway { by_switch: false }), "{:?}", traj.events.iter().map(|e| (e.time, e.kind)).collect::<Vec<_>>());
        let f = finite_difference(&sticky, &input, 6.0, 1e-6);
        assert!((&a - &f).amax() < 1e-6 * a.amax().max(1.0), "{a} vs {f}");

        // The same with static friction above sliding: at the spring breakaway the acceleration
        // jumps by (f_s - f_c) / m_1 and the breakaway instant moves with the springs.
        let held = System::new(SystemParams { static_friction: Some(0.45), ..sticky.params().clone() }).unwrap();
        let (a, traj) = analytic(&held, &input, 6.0);
        assert!(traj.events.iter().any(|e| e.kind == crate::simulation::EventKind::Breakaway { by_switch: false }), "{:?}", traj.events.iter().map(|e| (e.time, e.kind)).collect::<Vec<_>>());
        let f = finite_difference(&held, &input, 6.0, 1e-6);
        assert!((&a - &f).amax() < 1e-6 * a.amax().max(1.0), "{a} vs {f}");
    }

    #[test]
    fn matches_the_time_delay_filter_reference_without_friction() {
        // Reference: scripts/robust_tdf_reference.py (pure Python, shares no code): the
        // bang-bang TDF G(s) = 1 - 2e^{-sT1} + 2e^{-sT2} - 2e^{-sT3} + 2e^{-sT4} - 2e^{-sT5}
        // + e^{-s tf} with the rigid-body conditions (at rest, at d = 1) and double zeros at
        // s = +- i sqrt(1.5) (G = G' = 0 there), for m = (1, 2), k = 1, U = 1, solved by
        // Newton from a grid of antisymmetric guesses, the fastest admissible root.
        let reference = [0.860060756288565, 1.947303404161664, 3.448774986009969, 4.950246567858276, 6.037489215731374];
        let tf_ref = 6.897549972019939;
        let sys = System::new(SystemParams { friction: 0.0, ..Default::default() }).unwrap();
        let sol = solve_robust(&sys, 1.0, None).unwrap();
        assert_eq!(sol.control_switches.len(), 5);
        for (t, r) in sol.control_switches.iter().zip(reference) {
            assert!((t - r).abs() < 1e-8, "{:?} vs {reference:?}", sol.control_switches);
        }
        assert!((sol.final_time - tf_ref).abs() < 1e-8, "{}", sol.final_time);
        let report = sol.robust.as_ref().unwrap();
        assert!(report.exactly_robust && report.flexible_sensitivity < 1e-9, "{report:?}");
        assert!(sol.residual < 1e-10);
        assert!(report.price > 0.0, "{report:?}");
    }

    #[test]
    fn benchmark_with_friction_is_robust_at_a_price() {
        // The paper's benchmark (eq. (26), d = 1): continuation in friction from the
        // frictionless robust profile. The robustness curves of src/robustness.rs (an exact
        // simulation of the real plant, independent of z) show the gain: at 10% stiffness
        // error the vibration left is a small fraction of the plain profile's 0.15.
        let sys = System::benchmark();
        let t0 = std::time::Instant::now();
        let sol = solve_robust(&sys, 1.0, None).unwrap();
        let elapsed = t0.elapsed();
        let report = sol.robust.clone().unwrap();
        eprintln!("robust benchmark: {:?} tf {} {report:?} in {elapsed:?}", sol.control_switches, sol.final_time);
        assert_eq!(sol.control_switches.len(), 5);
        assert!(sol.residual < 1e-10, "{}", sol.residual);
        assert!(report.flexible_sensitivity < 1e-8, "{report:?}");
        assert!((report.plain_final_time - 5.2298).abs() < 5e-5, "eq. (35): {report:?}");
        assert!(report.price > 0.0);
        assert!(sol.certificate.certified && sol.certificate.note.as_ref().unwrap().contains("needle variations"), "{:?}", sol.certificate);
        let plain = crate::solve(&sys, 1.0, None).unwrap();
        let ratios = [0.9, 1.1];
        let r = crate::robustness::robustness_on(&sys, &sol, &ratios).unwrap();
        let p = crate::robustness::robustness_on(&sys, &plain, &ratios).unwrap();
        for (a, b) in r.stiffness.points.iter().zip(&p.stiffness.points) {
            eprintln!("ratio {}: robust vibration {} plain {}", a.ratio, a.residual_vibration, b.residual_vibration);
            assert!(a.residual_vibration < 0.25 * b.residual_vibration, "{a:?} vs {b:?}");
        }
        // A warm start from the answer stays on it.
        let again = solve_robust(&sys, 1.0, Some(&sol)).unwrap();
        assert!((again.final_time - sol.final_time).abs() < 1e-9);
    }

    #[test]
    fn where_the_friction_continuation_stalls_the_plain_profile_with_a_pulse_pair_converges() {
        // A point of the page's slider box (tests/coverage.rs, seed 7, point 28): heavy load,
        // f_c a third of U, d = 8.7. The branch continued from the frictionless robust profile
        // ends at f_c = 0.76 of the model's friction, where a reversal of the pushed mass meets
        // the second switch (the robust residual has a kink there and the two solutions on
        // either side vanish together); the other starts and the continuation in d fail too.
        // The plain optimum (three switches) with a braking pulse inserted into its first
        // arc converges (t_f = 9.18945); it fails the needle check, and a pulse inserted where
        // it fails, then the descent on t_f, give a faster certified profile with two switches
        // more (8.95849), the answer. The checks are independent of the solver's own
        // bookkeeping: the exact simulation of the answer ends at the target at rest, and the exact
        // robustness curve (src/robustness.rs) shows the vibration left growing quadratically
        // in the stiffness error, against linearly for the plain profile (at 10% the
        // second-order terms win on the soft side: 0.068 against 0.037 at 0.9, 0.045
        // against 0.129 at 1.1).
        let sys = two_masses(0.9659456407910172, 3.4641970679374015, 4.2978584548687415, 2.5933289857084034, 0.8676819377429895);
        let d = 8.704544185522622;
        let sol = solve_robust(&sys, d, None).unwrap();
        assert!(sol.candidates.iter().any(|c| c.origin == Origin::PlainWithPulsePair && c.control_switches.len() == 5 && c.final_time > sol.final_time + 0.1), "{:?}", sol.candidates);
        assert_eq!((sol.origin, sol.control_switches.len()), (Origin::SwitchPairInserted, 7));
        assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
        let plant = Plant::new(&sys);
        let traj = simulate_theta(&plant, &sol.profile().unknowns()).unwrap();
        assert!((&traj.final_state - sys.target(d)).amax() < 1e-9 * d, "{}", traj.final_state);
        let report = sol.robust.clone().unwrap();
        assert!(report.flexible_sensitivity < 1e-8 * d && report.price > 0.0, "{report:?}");
        let r = crate::robustness::robustness_on(&sys, &sol, &[0.98, 0.99, 1.01, 1.02]).unwrap();
        let plain = r.plain.as_ref().unwrap();
        let (v, w): (Vec<f64>, Vec<f64>) = r.stiffness.points.iter().zip(&plain.stiffness.points).map(|(a, b)| (a.residual_vibration, b.residual_vibration)).unzip();
        for k in 0..4 {
            assert!(v[k] < 0.25 * w[k], "robust {v:?}, plain {w:?}");
        }
        // Second order against first: doubling the error quadruples the robust profile's
        // vibration (up to the rigid part the stops leave) and doubles the plain one's.
        for (near, far) in [(1, 0), (2, 3)] {
            assert!(v[far] / v[near] > 3.0 && (w[far] / w[near] - 2.0).abs() < 0.3, "robust {v:?}, plain {w:?}");
        }
        // The interactive effort (a slider being dragged) tries the best-ranked starts only.
        let quick = solve_robust_sampled(&sys, d, None, 16, crate::Effort::Interactive);
        assert!(quick.as_ref().map_or(true, |q| q.solution.final_time >= sol.final_time * (1.0 - 1e-9)), "{:?}", quick.map(|q| q.solution.final_time));
    }

    #[test]
    fn pulse_pair_starts_insert_one_pulse_into_a_plain_profile() {
        // Three plain switches, five robust ones: every start keeps the plain switches (up to
        // the stretch) and adds two inside one arc, so the input still alternates.
        let plain = [2.0, 3.0, 3.5, 6.0];
        let grid = &PULSE_GRIDS[0];
        let starts = pulse_pair_starts(&plain, 2, grid);
        assert!(!starts.is_empty());
        for th in &starts {
            assert_eq!(th.len(), 6);
            assert!(crate::profile::admissible(th), "{th:?}");
            let stretch = th[5] / 6.0;
            assert!(grid.stretches.iter().any(|s| (s - stretch).abs() < 1e-12));
            let kept = plain[..3].iter().filter(|t| th[..5].iter().any(|x| (x - *t * stretch).abs() < 1e-12)).count();
            assert_eq!(kept, 3, "{th:?}");
        }
        // No pulse covers a plain switch: with 15 centres, 2 widths and 2 stretches, those
        // near 2.0, 3.0 and 3.5 are skipped.
        assert!(starts.len() < PULSE_CENTRES * grid.widths.len() * grid.stretches.len());
        // Already the robust count: the plain profile itself; any other count: none.
        assert_eq!(pulse_pair_starts(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], 2, grid).len(), grid.stretches.len());
        assert!(pulse_pair_starts(&[1.0, 2.0], 2, grid).is_empty());
        assert!(pulse_pair_starts(&[], 2, grid).is_empty());
        // The wide pulses of the second grid stay inside the manoeuvre.
        assert!(pulse_pair_starts(&plain, 2, &PULSE_GRIDS[1]).iter().all(|th| th[0] > 0.0 && crate::profile::admissible(th)));
    }

    #[test]
    fn three_mass_chain_is_robust_with_nine_switches() {
        // The page's three-equal-mass preset at d = 1 without friction: the guesses fail at
        // d = 1 itself (pulses narrower than their grid), so the profile comes from a larger
        // displacement, continued down. Exactly robust (no friction): the rigid part is zero,
        // and the exact robustness curve shows the gain over the plain profile.
        let sys = System::new(SystemParams { masses: vec![1.0; 3], stiffness: vec![1.0; 2], friction: 0.0, ..Default::default() }).unwrap();
        let sol = solve_robust(&sys, 1.0, None).unwrap();
        assert_eq!(sol.control_switches.len(), robust_switches(3));
        let report = sol.robust.clone().unwrap();
        assert!(report.exactly_robust && report.flexible_sensitivity < 1e-9 && sol.residual < 1e-10, "{report:?}");
        let r = crate::robustness::robustness_on(&sys, &sol, &[0.9, 1.1]).unwrap();
        let plain = r.plain.as_ref().unwrap();
        for (a, b) in r.stiffness.points.iter().zip(&plain.stiffness.points) {
            assert!(a.residual_vibration < 0.25 * b.residual_vibration, "{a:?} vs {b:?}");
        }
    }

    /// Two masses `m1`, `m2` on a spring `k`, input bound `u`, friction `fc` (a point of the
    /// slider box).
    fn two_masses(m1: f64, m2: f64, k: f64, u: f64, fc: f64) -> System {
        System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap()
    }

    #[test]
    fn the_frictionless_start_is_free_of_static_friction_too() {
        // The cold solve starts from the frictionless robust profile and continues in the
        // friction, sliding and static together. A start that kept the static friction (here
        // 0.9 of U, with no sliding friction) would be the profile of a plant on which the
        // pushed mass sticks where its velocity reaches zero.
        // (Tried: with the static friction kept, the starts differ at both points.)
        for (m1, m2, k, d) in [(1.0, 2.0, 1.0, 3.0), (0.3, 3.0, 2.0, 1.0)] {
            let free = two_masses(m1, m2, k, 1.0, 0.0);
            let held = System::new(SystemParams { friction: 0.3, static_friction: Some(0.9), ..free.params().clone() }).unwrap();
            let (mut i, mut j) = (0, 0);
            assert_eq!(frictionless_robust(&held, d, &mut i).unwrap(), frictionless_robust(&free, d, &mut j).unwrap(), "m = {m1}, {m2}, k = {k}, d = {d}");
        }
    }

    #[test]
    fn the_fastest_robust_candidate_wins_over_the_continuation_answer() {
        // A point of the 200-point robust coverage sample (seed 7): the friction continuation
        // from the frictionless robust profile converges (t_f = 9.88651) but fails the needle
        // check, so the pulse-pair starts run as well, and a faster robust profile from the
        // plain optimum with a pulse pair (9.83923) passes it and is the answer. The slower
        // one stays in the candidate list.
        let sys = two_masses(1.2644657937883692, 3.977414752841962, 3.0267698498431863, 1.9732712890098014, 0.24100695890822318);
        let d = 7.942298892879194;
        let sol = solve_robust(&sys, d, None).unwrap();
        assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
        assert_eq!(sol.origin, Origin::PlainWithPulsePair);
        assert!((sol.final_time - 9.8392345).abs() < 1e-6, "{}", sol.final_time);
        let slower = sol.candidates.iter().find(|c| c.origin == Origin::FrictionContinuation).expect("the continuation's profile is a candidate");
        assert!((slower.final_time - 9.8865095).abs() < 1e-6, "{slower:?}");
        let plant = Plant::new(&sys);
        let mut theta = slower.control_switches.clone();
        theta.push(slower.final_time);
        let traj = simulate_theta(&plant, &theta).unwrap();
        assert!(!needle_certificate(&plant, d, &theta, &traj).certified);
        // A warm start from the answer keeps it.
        let again = solve_robust(&sys, d, Some(&sol)).unwrap();
        assert!((again.final_time - sol.final_time).abs() < 1e-9 && again.certificate.certified);
    }

    #[test]
    fn where_every_five_switch_candidate_fails_two_switches_more_give_a_certified_profile() {
        // A point of the 200-point robust coverage sample (seed 7) where the five-switch robust
        // profiles found (the friction continuation's, t_f = 6.8974) fail the needle check: a
        // pulse where it fails and a quasi-Newton descent on t_f among the seven-switch
        // profiles that meet the robust conditions reach a stationary one, 6.8035914, which
        // passes it. Checked independently of the solver's residual: the plain simulation
        // ends at the target at rest, the flexible part of dx/dk (analytic, re-measured) is
        // zero, and a warm start from it at the same point stays on it.
        let sys = two_masses(4.8056121397327, 0.47573815720130386, 2.0945157710348306, 4.522444348057172, 0.8928267055457378);
        let d = 6.698999527190585;
        let sol = solve_robust(&sys, d, None).unwrap();
        assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
        assert_eq!(sol.origin, Origin::SwitchPairInserted);
        assert_eq!(sol.control_switches.len(), robust_switches(2) + 2);
        assert!((sol.final_time - 6.8035914).abs() < 1e-6, "{}", sol.final_time);
        assert!(sol.candidates.iter().any(|c| c.control_switches.len() == 5 && c.final_time > sol.final_time + 0.05), "{:?}", sol.candidates);
        let plant = Plant::new(&sys);
        assert!(exact(&plant, d, &sol.profile().unknowns()));
        let report = sol.robust.as_ref().unwrap();
        assert!(report.flexible_sensitivity < 1e-8, "{report:?}");
        let again = solve_robust(&sys, d, Some(&sol)).unwrap();
        assert!((again.final_time - sol.final_time).abs() < 1e-9 && again.certificate.certified, "{again:?}");
    }

    #[test]
    fn a_warm_start_whose_profiles_all_fail_at_the_new_point_gets_pulses_inserted_as_a_cold_solve() {
        // The first path mismatch of the robust coverage's slider paths (200 points, seed 7):
        // the cold answer is a certified seven-switch profile (8.16886), its five-switch
        // candidate (8.26600, from the friction continuation) fails the needle check. A warm
        // start that knows only that five-switch profile tracks it to the point, where it
        // fails; before the insertion ran after warm starts whose candidates were all tracked,
        // the warm answer stayed on it, 1.2% slower than the cold one (the slider path's, from
        // another five-switch profile, 8.36055).
        let sys = two_masses(2.4380781175616315, 3.3115258821269427, 4.707260158425711, 2.6826353252754624, 0.2185709787087291);
        let d = 5.788548462143276;
        let cold = certified_inserted(&sys, d, robust_switches(2) + 2, 8.1688607);
        let five = cold.candidates.iter().find(|c| c.control_switches.len() == robust_switches(2)).expect("a five-switch candidate").clone();
        assert!(five.final_time > cold.final_time + 0.05, "{five:?}");
        let warm = Solution { control_switches: five.control_switches.clone(), final_time: five.final_time, origin: five.origin, candidates: vec![five], ..cold.clone() };
        let again = solve_robust(&sys, d, Some(&warm)).unwrap();
        assert!(again.certificate.certified, "{:?}", again.certificate.note);
        assert!((again.final_time - cold.final_time).abs() <= 1e-9 * cold.final_time, "warm {} vs cold {}", again.final_time, cold.final_time);
    }

    /// A cold robust solve at `(sys, d)` that must give a certified profile reached by inserted
    /// pulses, with `switches` switches and `t_f` within `1e-5` of `tf`, exact (the plain
    /// simulation ends at the target at rest) and with the flexible part of dx/dk zero.
    fn certified_inserted(sys: &System, d: f64, switches: usize, tf: f64) -> Solution {
        let sol = solve_robust(sys, d, None).unwrap();
        assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
        assert_eq!((sol.origin, sol.control_switches.len()), (Origin::SwitchPairInserted, switches), "{:?}", sol.candidates);
        assert!((sol.final_time - tf).abs() < 1e-5, "{}", sol.final_time);
        assert!(exact(&Plant::new(sys), d, &sol.profile().unknowns()));
        assert!(sol.robust.as_ref().unwrap().flexible_sensitivity < 1e-8 * d, "{:?}", sol.robust);
        sol
    }

    #[test]
    fn where_the_nine_switch_profile_fails_the_needle_check_a_third_pulse_gives_a_certified_one() {
        // A point of the 200-point robust coverage sample (seed 7): heavy pushed mass, light
        // load, stiff spring, little friction. The descents after one and two pulses end on
        // stationary profiles (seven switches, 10.26910; nine, 10.26271) that fail the needle
        // check; a third pulse where the nine-switch one fails it gives a faster stationary
        // eleven-switch profile (10.25956) that passes it. Checked independently of the
        // descent: exact, flexible dx/dk zero, and the slower candidates are kept.
        let sys = two_masses(1.2575047481974175, 0.20504874929284578, 3.780170159375222, 0.5856695011784963, 0.020352020158017747);
        let sol = certified_inserted(&sys, 9.606705139559844, robust_switches(2) + 6, 10.25956);
        let nine = sol.candidates.iter().find(|c| c.control_switches.len() == robust_switches(2) + 4).expect("the nine-switch profile is a candidate");
        assert!(nine.final_time > sol.final_time + 2e-3, "{} vs {}", nine.final_time, sol.final_time);
    }

    #[test]
    fn where_the_descent_ends_at_an_empty_pulse_the_profile_without_it_is_the_answer() {
        // A point of the 200-point robust coverage sample (seed 7): light pushed mass, heavy
        // load, stiff spring, little friction. The descent from the inserted pulse ends where
        // two neighbouring switch times meet (a pulse shrinks to nothing, the bound
        // T_i <= T_{i+1} active); the profile without that pulse, five switches again, is
        // brought to the robust conditions by Newton and passes the needle check. Before, the
        // answer was that seven-switch end point with the empty pulse, "not stationary".
        // Checked independently of the descent: the plain simulation ends at the target at
        // rest, the flexible part of dx/dk (re-measured) is zero, and a warm start stays on it.
        let sys = two_masses(0.26285445350647874, 4.222340186563057, 3.6153873309986895, 2.748095140240888, 0.08723859646126507);
        let d = 5.8535031331953915;
        let sol = certified_inserted(&sys, d, robust_switches(2), 6.385299);
        assert!(sol.robust.as_ref().unwrap().kink.is_none(), "{:?}", sol.robust);
        // The five-switch start it came from failed the needle check and is slower.
        assert!(sol.candidates.iter().any(|c| c.control_switches.len() == robust_switches(2) && c.final_time > sol.final_time + 1e-4), "{:?}", sol.candidates);
        let again = solve_robust(&sys, d, Some(&sol)).unwrap();
        assert!((again.final_time - sol.final_time).abs() < 1e-9 && again.certificate.certified, "{again:?}");
    }

    #[test]
    fn where_no_structured_start_converges_random_starts_reach_a_robust_profile() {
        // A point of the robust coverage sample with static friction (tests/coverage.rs): a light
        // pushed mass on a stiff spring, where every structured start fails (the quick solve of
        // the page says so) and the thorough solve's seeded random starts reach the robust
        // conditions. Checked on the answer itself: its plain simulation ends at the target at
        // rest, the flexible part of dx/dk re-measured on the windowed run is zero, and the
        // price is positive.
        let sys = System::new(SystemParams { masses: vec![0.3134849293558002, 3.7465563134398208], stiffness: vec![3.4026983756347766], u_max: 2.173006368132483, friction: 0.5149361880195064, static_friction: Some(0.6735773), ..Default::default() }).unwrap();
        let d = 3.0584148319543862;
        let quick = solve_robust_sampled(&sys, d, None, 2, crate::Effort::Interactive);
        assert!(matches!(quick, Err(SolveError::NoRobustProfile { .. })), "{:?}", quick.map(|s| s.solution.final_time));
        let sol = solve_robust(&sys, d, None).unwrap();
        // (the random start's profile, or a faster one the pulse pairs across it reached)
        assert!(matches!(sol.origin, Origin::RandomStarts | Origin::SwitchPairInserted), "{:?}", sol.origin);
        assert!(sol.candidates.iter().any(|c| c.origin == Origin::RandomStarts), "{:?}", sol.candidates);
        let plant = Plant::new(&sys);
        let theta = sol.profile().unknowns();
        let run = simulate_theta(&plant, &theta).unwrap();
        assert!((&run.final_state - sys.target(d)).amax() <= 1e-9 * d.max(1.0));
        let (_, windowed) = residual_run_windowed(&plant, &theta, |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1]).unwrap();
        assert!(flexible_part(&sys, &stiffness_sensitivity(&plant, &windowed)).amax() <= 1e-8 * d.max(1.0));
        assert!(sol.robust.as_ref().unwrap().price > 0.0);
    }

    #[test]
    fn an_uncertified_robust_answer_names_the_kink_its_descent_stopped_at() {
        // A point of the 200-point robust coverage sample (seed 7) where the seven-switch
        // descent stops "not stationary": just beyond it, two velocity reversals of the pushed
        // mass meet and vanish (a dip of its velocity that just crosses zero), where dx/dk is
        // not smooth. The note and the report say so; checked against the answer's own motion:
        // its plain simulation has two reversals closer than 1e-3 t_f within 1e-2 t_f of the
        // named instant (the first event where the profile and the probe beyond it differ).
        // (Since session 23 the answer comes from the nearby-displacement resort: nine
        // switches, 8.8544, faster than the seven-switch 8.8638 found at d itself, and again
        // stopped where two reversals meet. Since session 25 pulse pairs across that answer
        // give eleven switches, 8.85278, which stops where an inserted pulse shrinks to
        // nothing, with the pushed mass reversing in it.)
        let sys = two_masses(4.3695256233960444, 4.333637545238634, 2.7866083413398046, 4.598295967216049, 0.8708175606515389);
        let d = 5.289144694704509;
        let sol = solve_robust(&sys, d, None).unwrap();
        assert!(!sol.certificate.certified, "{:?}", sol.certificate.note);
        assert!(sol.final_time < 8.8544, "t_f {}", sol.final_time);
        let kink = sol.robust.as_ref().and_then(|r| r.kink.clone()).expect("the kink is named");
        assert!(sol.certificate.note.as_ref().unwrap().contains(&kink), "{:?}", sol.certificate.note);
        let named: f64 = kink.split("t = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
        let tf = sol.final_time;
        if kink.contains("two switches meet") {
            let s = &sol.control_switches;
            assert!(s.windows(2).any(|w| w[1] - w[0] < 1e-3 * tf && (w[0] - named).abs() < 1e-2 * tf), "{s:?} vs {named}");
        } else {
            assert!(kink.contains("two velocity reversals") && kink.contains("meet and vanish"), "{kink}");
            let run = simulate_theta(&Plant::new(&sys), &sol.profile().unknowns()).unwrap();
            let reversals: Vec<f64> = run.events.iter().filter(|e| matches!(e.kind, crate::simulation::EventKind::VelocityZero { reversal: true, .. })).map(|e| e.time).collect();
            assert!(reversals.windows(2).any(|w| w[1] - w[0] < 1e-3 * tf && (w[0] - named).abs() < 1e-2 * tf), "{reversals:?} vs {named}");
        }
    }

    #[test]
    fn a_pulse_in_another_arc_gives_a_certified_profile_where_the_first_one_does_not() {
        // A point of the 200-point robust coverage sample (seed 7). The descent from a pulse at
        // the five-switch profile's most wrong instant ends on a profile that is not certified
        // (with one insertion site only, a second pulse after it ended at nine switches,
        // 10.4269, not stationary); a pulse in the arc with the next most wrong instant leads
        // to a faster certified seven-switch profile. Checked independently: exact, flexible
        // dx/dk zero.
        let sys = two_masses(0.8194821076283986, 4.315732250950861, 2.4012723661014976, 1.4372354140129264, 0.7163193043383845);
        let sol = certified_inserted(&sys, 5.066962075223006, robust_switches(2) + 2, 10.344267);
        assert!(sol.final_time < 10.4268, "{}", sol.final_time);
    }

    #[test]
    fn where_the_seven_switch_profile_fails_the_needle_check_a_second_pulse_gives_a_certified_one() {
        // A point of the 200-point robust coverage sample (seed 7): light pushed mass, stiff
        // spring, little friction, d = 11.37. The descent from the first inserted pulse ends
        // at a stationary seven-switch profile (t_f = 14.11396) that fails the needle check
        // again; a second pulse where it fails, and the same descent, reach a faster
        // stationary nine-switch profile (14.10381) that passes it. Checked independently of
        // the descent: the plain simulation ends at the target at rest, the flexible part of
        // dx/dk (analytic, re-measured) is zero, the pushed mass never stops (so the rigid
        // part is zero too: exactly robust), and a warm start from the answer stays on it.
        let sys = two_masses(0.5071886505384835, 2.712512560278598, 4.814829380999622, 0.8093692246106915, 0.01517638604949677);
        let d = 11.371491549846835;
        let sol = certified_inserted(&sys, d, robust_switches(2) + 4, 14.10381);
        let seven = sol.candidates.iter().find(|c| c.control_switches.len() == 7).expect("the seven-switch profile is a candidate");
        assert!(seven.final_time > sol.final_time + 5e-3, "{} vs {}", seven.final_time, sol.final_time);
        assert!(sol.robust.as_ref().unwrap().exactly_robust, "{:?}", sol.robust);
        let again = solve_robust(&sys, d, Some(&sol)).unwrap();
        assert!((again.final_time - sol.final_time).abs() < 1e-9 && again.certificate.certified, "{again:?}");
    }

    #[test]
    fn where_the_answer_is_not_certified_a_neighbouring_displacement_leads_to_a_certified_faster_one() {
        // A path mismatch of the 200-point robust coverage sample (tests/coverage.rs, seed 7):
        // before the nearby-displacement resort the cold solve ended on an uncertified
        // nine-switch 13.6101764, while the coverage's slider path (three warm steps from a
        // nearby point, before this session's changes) reached a certified 13.6052288522.
        // Solved cold at 0.99 d and warm-started at d, the resort finds that profile.
        let sys = two_masses(1.991797856700654, 2.9559890822623687, 2.8056498294848202, 1.4243401470946515, 0.3501860554995446);
        let d = 10.268284419885862;
        let sol = solve_robust(&sys, d, None).unwrap();
        assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
        assert!((sol.final_time - 13.6052288522).abs() <= 1e-9 * 13.6052288522, "t_f {}", sol.final_time);
        assert_eq!(sol.origin, Origin::FromNearbyDisplacement);
        // An interactive solve (a slider being dragged) does not run the resort.
        let quick = solve_robust_sampled(&sys, d, None, 2, crate::Effort::Interactive).unwrap().solution;
        assert_ne!(quick.origin, Origin::FromNearbyDisplacement);
    }

    #[test]
    fn where_the_needle_check_fails_a_faster_robust_profile_exists() {
        // A point of the 200-point robust coverage sample (tests/coverage.rs, seed 7) where
        // the five-switch robust profiles fail the needle check. Independent confirmation
        // that the verdict means what it says: flip the input on a short interval (width eps)
        // at the worst instant, keep that pulse fixed, and solve the robust conditions again
        // with the five switches and t_f as unknowns (Newton with a forward-difference
        // Jacobian, not the solver's code path). The seven-switch profile reached is exact and
        // robust and faster, by about the first-order amount -2 u B^T lambda eps.
        let sys = two_masses(0.18226264318796495, 4.513727334973729, 2.9563584358375827, 2.0101657671172304, 0.4479174760613537);
        let d = 4.065961204295619;
        let sol = solve_robust(&sys, d, None).unwrap();
        let plant = Plant::new(&sys);
        // (the fastest five-switch candidate: the answer itself has two switches more, from
        // the descent this test justifies)
        let five = sol.candidates.iter().filter(|c| c.control_switches.len() == 5).min_by(|a, b| a.final_time.total_cmp(&b.final_time)).unwrap();
        let mut theta = five.control_switches.clone();
        theta.push(five.final_time);
        let c = needle_certificate(&plant, d, &theta, &simulate_theta(&plant, &theta).unwrap());
        assert!(!c.certified && c.note.as_ref().unwrap().contains("needle"), "{:?}", c.note);
        let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
        let (_, j) = residual_and_jacobian(&plant, d, &theta, &narrow).unwrap();
        let r = needle_residual(&plant, d);
        let input = crate::simulation::Input::bang_bang(sys.u_max(), &theta[..5]);
        let traj = simulate_theta(&plant, &theta).unwrap();
        let taus = crate::needle::sample_instants(&traj, theta[5]);
        let g = crate::needle::switching_function(&r, &theta, &j, &|t| input.level_at(t), &taus);
        let (tau, gain_rate) = taus.iter().zip(&g).filter_map(|(&t, v)| v.map(|v| (t, input.level_at(t) * v))).max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert!(gain_rate > 0.0, "u B^T lambda > 0 somewhere (the wrong sign)");
        let eps = 1e-4 * theta[5];
        let with_pulse = |th: &[f64]| -> Vec<f64> {
            let i = th[..5].partition_point(|&s| s < tau);
            let mut out = th[..i].to_vec();
            out.extend([tau - 0.5 * eps, tau + 0.5 * eps]);
            out.extend_from_slice(&th[i..]);
            out
        };
        let eval = |th: &[f64], jac: bool| {
            let (r0, _, _) = residual(&plant, d, &with_pulse(th), &narrow)?;
            let j = if jac { crate::newton::forward_jacobian(|p| residual(&plant, d, &with_pulse(p), &narrow).map(|x| x.0), th, &r0, 1e-7) } else { None };
            Some((r0, j))
        };
        let out = newton(eval, theta.clone(), RESIDUAL_TOLERANCE * d, MAX_NEWTON_ITERATIONS, false, None);
        assert!(out.converged, "{out:?}");
        let faster = with_pulse(&out.theta);
        assert!(crate::profile::admissible(&faster));
        assert!(exact(&plant, d, &faster), "the seven-switch profile reaches the target at rest");
        let tf = out.theta[5];
        let predicted = 2.0 * gain_rate * eps;
        assert!(tf < theta[5], "{tf} vs {}", theta[5]);
        assert!(((theta[5] - tf) - predicted).abs() < 0.2 * predicted, "gain {} vs first-order {predicted}", theta[5] - tf);
    }

    #[test]
    fn frictionless_robust_profile_passes_the_augmented_certificate_and_a_non_extremal_does_not() {
        // The TDF reference profile (see the test above): the switching function of the
        // augmented problem vanishes at the five switches and has the sign opposite to u on
        // every arc; H stays 0. The check is that of a linear problem: h lies in the
        // six-dimensional span of 1, t, cos wt, sin wt, t cos wt, t sin wt, and most profiles
        // with five switches in a few periods have such an h (each is then time-optimal for
        // its own end point; the residual, not the certificate, says it reaches the target).
        // Switches a period apart (5 against 2 pi / sqrt(1.5) = 5.13) are not: the sign
        // check fails.
        let sys = System::new(SystemParams { friction: 0.0, ..Default::default() }).unwrap();
        let theta = [0.860060756288565, 1.947303404161664, 3.448774986009969, 4.950246567858276, 6.037489215731374, 6.897549972019939];
        let c = augmented_certificate(&sys, &theta);
        assert!(c.certified, "{c:?}");
        assert_eq!((c.initial_costate.len(), c.final_costate.len()), (8, 8));
        let times: Vec<f64> = theta[..5].iter().copied().chain((0..50).map(|k| 6.8975 * k as f64 / 49.0)).collect();
        let (h, ham) = augmented_series(&sys, &theta, &c.final_costate, &times);
        assert!(h[..5].iter().all(|v| v.abs() < 1e-9), "h at the switches: {:?}", &h[..5]);
        assert!(ham.iter().all(|v| v.abs() < 1e-9), "H: {ham:?}");
        let g = augmented_certificate(&sys, &[5.0, 10.0, 15.0, 20.0, 25.0, 30.0]);
        assert!(!g.certified && g.note.as_ref().unwrap().contains("wrong sign"), "{g:?}");
        // The solver's answer carries it.
        let sol = solve_robust(&sys, 1.0, None).unwrap();
        assert!(sol.certificate.certified && sol.certificate.note.as_ref().unwrap().contains("hold"), "{:?}", sol.certificate);
        // The needle variations of crate::needle (simulations with short pulses, no costate)
        // give the same switching function as this costate of the doubled system, and the
        // same verdicts.
        let plant = Plant::new(&sys);
        let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
        let (_, j) = residual_and_jacobian(&plant, 1.0, &theta, &narrow).unwrap();
        let r = needle_residual(&plant, 1.0);
        let input = crate::simulation::Input::bang_bang(sys.u_max(), &theta[..5]);
        let taus: Vec<f64> = (1..60).map(|k| 6.8975 * k as f64 / 60.0).filter(|t| theta.iter().all(|s| (s - t).abs() > 1e-3)).collect();
        let needle = crate::needle::switching_function(&r, &theta, &j, &|t| input.level_at(t), &taus);
        let (h, _) = augmented_series(&sys, &theta, &c.final_costate, &taus);
        let scale = h.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for ((t, got), want) in taus.iter().zip(&needle).zip(&h) {
            assert!((got.unwrap() - want).abs() < 1e-5 * scale, "t = {t}: needle {got:?} vs costate {want}");
        }
        let traj = simulate_theta(&plant, &theta).unwrap();
        assert!(needle_certificate(&plant, 1.0, &theta, &traj).certified);
        // (the sign check reads only the residual's first-order changes, so the profile need
        // not reach the target)
        let wrong = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0];
        let traj = simulate_theta(&plant, &wrong).unwrap();
        let c = needle_certificate(&plant, 1.0, &wrong, &traj);
        assert!(!c.certified && c.note.as_ref().unwrap().contains("wrong sign"), "{c:?}");
    }
}

