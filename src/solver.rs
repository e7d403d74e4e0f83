//! The time-optimal solver: Newton's method on the exact simulation, with continuation.
//!
//! Unknowns are the actual bang-bang switch times `T_1 < .. < T_{2p-1}` and the final time
//! (`2p` unknowns); equations are "final state of the exact simulation (which finds velocity
//! reversals and stuck intervals by itself) = every mass at `d`, at rest" (`2p` equations). The
//! friction structure is therefore an outcome, not an assumption. A cold solve starts from the
//! frictionless optimum ([`crate::frictionless`]) and continues in `f_c` from 0 with adaptive
//! steps; a warm solve starts from a previous solution. At the solution the simulation's
//! velocity-zero instants satisfy eq. (14) (`v_s = 0` there) and the net input's time-delay
//! filter satisfies eq. (10)-(13) (those are the same final-state conditions in the filter's
//! form); both are checked in the tests.

use nalgebra::DMatrix;

use crate::certificate::certify;
use crate::error::SolveError;
use crate::filter::net_input;
use crate::frictionless::{frictionless_optimum, polish};
use crate::model::{validate_displacement, System};
use crate::newton::{newton, NewtonOutcome};
use crate::sensitivity::final_state_jacobian;
use crate::series::ignored_run;
use crate::simulation::{Input, Plant, Trajectory};
use crate::solution::{FrictionIgnored, IgnoredSeries, Region, Sampled, Solution};

/// Newton iterations allowed per continuation step.
pub const MAX_NEWTON_ITERATIONS: usize = 40;

/// Most continuation steps in friction before a cold solve gives up.
pub const MAX_CONTINUATION_STEPS: usize = 200;

/// Largest final-state error accepted for a solution (per unit displacement above 1).
pub const RESIDUAL_TOLERANCE: f64 = 1e-11;

/// Number of samples on which the certificate checks the switching function and `H`.
pub const CERTIFICATE_SAMPLES: usize = 256;

fn ordered(theta: &[f64]) -> bool {
    theta.iter().all(|t| t.is_finite()) && theta[0] > 0.0 && theta.windows(2).all(|w| w[0] < w[1])
}

/// Runs the exact simulation for `theta = [switches, t_f]`.
pub(crate) fn simulate_theta(plant: &Plant, theta: &[f64]) -> Result<Trajectory, SolveError> {
    let n = theta.len() - 1;
    plant.simulate(&Input::bang_bang(plant.system().u_max(), &theta[..n]), theta[n])
}

/// Newton on the final-state residual of the plant with friction.
///
/// The residual is the final state of `simulate_sliding_after(input, t_f, T_n)` minus the
/// target; its Jacobian is the exact one of that same simulation
/// ([`crate::sensitivity::final_state_jacobian`]: transition matrices and saltation matrices,
/// no extra simulation), evaluated afresh at every iteration (no Broyden updates). The
/// trajectory of the last residual evaluation is kept, so the Jacobian at the point the line
/// search accepted costs no second simulation.
pub(crate) fn newton_friction(plant: &Plant, d: f64, theta0: Vec<f64>, jacobian0: Option<DMatrix<f64>>) -> NewtonOutcome {
    let target = plant.system().target(d);
    let tol = RESIDUAL_TOLERANCE * d.max(1.0);
    let u_max = plant.system().u_max();
    let simulate = |th: &[f64]| -> Option<(Input, Trajectory)> {
        if th.len() < 2 || !ordered(th) {
            return None;
        }
        let n = th.len() - 1;
        let input = Input::bang_bang(u_max, &th[..n]);
        let traj = plant.simulate_sliding_after(&input, th[n], th[n - 1]).ok()?;
        Some((input, traj))
    };
    let mut last: Option<(Vec<f64>, Input, Trajectory)> = None;
    newton(
        |th, jac| {
            let (input, traj) = match last.take() {
                Some((t, input, traj)) if t == th => (input, traj),
                _ => simulate(th)?,
            };
            let r = &traj.final_state - &target;
            let j = if jac { Some(final_state_jacobian(plant, &input, &traj)) } else { None };
            last = Some((th.to_vec(), input, traj));
            Some((r, j))
        },
        theta0,
        tol,
        MAX_NEWTON_ITERATIONS,
        false,
        jacobian0,
    )
}

/// Continuation in friction from `fc0` (where `theta` solves the problem) to the system's `f_c`.
fn continue_in_friction(system: &System, d: f64, mut theta: Vec<f64>, fc0: f64, iterations: &mut usize) -> Result<(Vec<f64>, Option<DMatrix<f64>>), SolveError> {
    let target_fc = system.friction();
    let mut fc = fc0;
    let mut step = target_fc - fc0;
    let mut prev: Option<(f64, Vec<f64>)> = None;
    let mut jacobian = None;
    let mut steps = 0;
    while fc < target_fc {
        steps += 1;
        if steps > MAX_CONTINUATION_STEPS {
            return Err(SolveError::NotConverged { iterations: *iterations, residual: f64::NAN });
        }
        let next = (fc + step).min(target_fc);
        let plant = Plant::new(&system.with_friction(next)?);
        // Secant predictor from the last two continuation points.
        let guess = match &prev {
            Some((fp, tp)) if fc > *fp => {
                let r = (next - fc) / (fc - fp);
                theta.iter().zip(tp).map(|(t, o)| t + r * (t - o)).collect::<Vec<_>>()
            }
            _ => theta.clone(),
        };
        let guess = if ordered(&guess) { guess } else { theta.clone() };
        let out = newton_friction(&plant, d, guess, None);
        *iterations += out.iterations;
        if out.converged {
            prev = Some((fc, theta));
            theta = out.theta;
            jacobian = out.jacobian;
            fc = next;
            step *= 2.0;
        } else {
            step *= 0.25;
            if step < 1e-6 * target_fc.max(1e-3) {
                return Err(SolveError::NotConverged { iterations: *iterations, residual: out.residual });
            }
        }
    }
    Ok((theta, jacobian))
}

/// Time-optimal rest-to-rest solution for displacement `d`, optionally warm-started.
///
/// Returns `Err(Parameter)` for an invalid displacement, `Err(NotConverged)` when Newton's
/// method with continuation does not bring the final-state error below
/// [`RESIDUAL_TOLERANCE`], and `Err(Infeasible)` when no frictionless starting point exists.
/// Every `Ok` solution has been re-simulated exactly (its `residual` is that final-state
/// error) and carries its optimality [`crate::Certificate`].
pub fn solve(system: &System, d: f64, warm: Option<&Solution>) -> Result<Solution, SolveError> {
    solve_sampled(system, d, warm, CERTIFICATE_SAMPLES).map(|s| s.solution)
}

/// [`solve`], also returning the time series of the solution and of the friction-ignored run
/// on `samples` uniform instants (plus events), from the same simulations the certificate and
/// the comparison use: what [`crate::sample`] and [`crate::sample_ignored`] would give, without
/// simulating again. The certificate is then checked on that grid.
///
/// Returns `Err` as [`solve`] does, and for `samples` outside [`crate::series::SAMPLE_RANGE`].
pub fn solve_sampled(system: &System, d: f64, warm: Option<&Solution>, samples: usize) -> Result<Sampled, SolveError> {
    validate_displacement(d)?;
    crate::series::check_samples(samples)?;
    let n = 2 * system.masses() - 1;
    let plant = Plant::new(system);
    let mut iterations = 0;

    // The frictionless optimum: in closed form for two undamped masses, else from the warm
    // start's when it has the right shape.
    let closed_form = system.masses() == 2 && system.is_undamped();
    let frictionless = match warm.filter(|w| !closed_form && w.frictionless.control_switches.len() == n && w.frictionless.final_time > 0.0) {
        Some(w) => {
            let mut g = w.frictionless.control_switches.clone();
            g.push(w.frictionless.final_time);
            let free = system.with_friction(0.0)?;
            match polish(&free, d, g, 20) {
                Ok((t, k)) => {
                    iterations += k;
                    t
                }
                Err(_) => frictionless_optimum(system, d)?.0,
            }
        }
        None => frictionless_optimum(system, d)?.0,
    };

    let mut found = None;
    if let Some(w) = warm.filter(|w| w.control_switches.len() == n && w.final_time > 0.0) {
        let mut g = w.control_switches.clone();
        g.push(w.final_time);
        if ordered(&g) {
            let dim = system.dim();
            let j0 = w.jacobian.as_ref().filter(|j| j.len() == dim * dim).map(|j| DMatrix::from_column_slice(dim, dim, j));
            let out = newton_friction(&plant, d, g, j0);
            iterations += out.iterations;
            if out.converged {
                found = Some((out.theta, out.jacobian));
            }
        }
    }
    let (theta, jacobian) = match found {
        Some(t) => t,
        None if system.friction() == 0.0 => (frictionless.clone(), None),
        None => {
            // A simulation that cannot run at all (too many steps) is reported as such rather
            // than as a Newton failure.
            simulate_theta(&plant, &frictionless)?;
            continue_in_friction(system, d, frictionless.clone(), 0.0, &mut iterations)?
        }
    };
    let mut sampled = build_solution(&plant, d, &theta, &frictionless, iterations, samples)?;
    sampled.solution.jacobian = jacobian.map(|j| j.as_slice().to_vec());
    Ok(sampled)
}

/// The friction structure of a solution's trajectory.
pub(crate) struct Structure {
    pub velocity_zeros: Vec<f64>,
    pub stuck_intervals: Vec<[f64; 2]>,
    pub region: Region,
}

/// Velocity zeros, stuck intervals and region (section 7, Figure 10) of a trajectory, ignoring
/// events within `1e-9 t_f` of the ends.
pub(crate) fn structure(traj: &Trajectory) -> Structure {
    let tf = traj.end;
    let tol = 1e-9 * tf;
    let velocity_zeros = traj.velocity_zeros(tol);
    let stuck_intervals = traj.stuck_intervals(tol);
    let region = region_of(traj.has_reversal(tol), !stuck_intervals.is_empty());
    Structure { velocity_zeros, stuck_intervals, region }
}

fn region_of(reversal: bool, stuck: bool) -> Region {
    match (reversal, stuck) {
        (true, false) => Region::I,
        (true, true) => Region::II,
        (false, true) => Region::III,
        (false, false) => Region::IV,
    }
}

fn build_solution(plant: &Plant, d: f64, theta: &[f64], frictionless: &[f64], iterations: usize, samples: usize) -> Result<Sampled, SolveError> {
    let sys = plant.system();
    let n = theta.len() - 1;
    let tf = theta[n];
    let traj = simulate_theta(plant, theta)?;
    let residual = (&traj.final_state - sys.target(d)).amax();
    if !(residual <= RESIDUAL_TOLERANCE * d.max(1.0) * 10.0) {
        return Err(SolveError::NotConverged { iterations, residual });
    }
    let tol = 1e-9 * tf;
    let Structure { velocity_zeros, stuck_intervals, region } = structure(&traj);
    let net = net_input(plant, &traj, tol);
    let (certificate, series) = certify(plant, &traj, samples);

    // Friction ignored: the frictionless optimum on the plant with friction.
    let nf = frictionless.len() - 1;
    let (ign, tf0) = ignored_run(plant, &frictionless[..nf], frictionless[nf])?;
    let tail = crate::series::sample_trajectory(plant, &ign, None, samples);
    // tf0 is a segment boundary (the input switches off there), so it is sampled exactly.
    let k0 = tail.time.partition_point(|&t| t < tf0).min(tail.time.len() - 1);
    let position_error = tail.positions.iter().map(|x| (x[k0] - d).abs()).fold(0.0, f64::max);
    let mut residual_vibration: f64 = 0.0;
    for pos in &tail.positions {
        let after: Vec<f64> = tail.time.iter().zip(pos).filter(|(t, _)| **t >= tf0).map(|(_, x)| *x).collect();
        let (lo, hi) = after.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
        if lo.is_finite() {
            residual_vibration = residual_vibration.max(0.5 * (hi - lo));
        }
    }

    let solution = Solution {
        displacement: d,
        final_time: tf,
        control_switches: theta[..n].to_vec(),
        velocity_zeros,
        stuck_intervals,
        region,
        net_input: net,
        residual,
        certificate,
        frictionless: FrictionIgnored {
            final_time: frictionless[nf],
            control_switches: frictionless[..nf].to_vec(),
            position_error,
            residual_vibration,
        },
        iterations,
        jacobian: None,
    };
    let ignored = IgnoredSeries { time: tail.time, input: tail.input, positions: tail.positions, velocities: tail.velocities, final_time: tf0 };
    Ok(Sampled { solution, series, ignored })
}
