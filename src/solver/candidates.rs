//! Starting points for the extremals of one problem. Several extremals coexist (Pontryagin's
//! conditions are necessary, not sufficient), and which one is fastest changes with the
//! parameters, so a cold solve tries every start here and the caller compares what converges.

use nalgebra::DMatrix;

use super::{newton_friction, simulate_theta, MAX_CONTINUATION_STEPS};
use crate::error::SolveError;
use crate::frictionless::{biased_branches, biased_optimum};
use crate::model::System;
use crate::profile::admissible;
use crate::simulation::Plant;
use crate::solution::Origin;

/// A converged extremal (final state at the target to the solver's tolerance, residual
/// simulation), not yet certified.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    pub theta: Vec<f64>,
    pub origin: Origin,
    pub jacobian: Option<DMatrix<f64>>,
}

/// Newton from `start`, kept when it converges.
pub(crate) fn newton_from(plant: &Plant, d: f64, start: Vec<f64>, jacobian: Option<DMatrix<f64>>, origin: Origin, iterations: &mut usize) -> Option<Found> {
    if !admissible(&start) {
        return None;
    }
    let out = newton_friction(plant, d, start, jacobian);
    *iterations += out.iterations;
    out.converged.then_some(Found { theta: out.theta, origin, jacobian: out.jacobian })
}

/// The friction-biased profiles (no reversal, no sticking): exact for the linear plant with
/// net input `u - f_c`, by continuation in the bias from the frictionless optimum
/// ([`biased_optimum`]) and from pulse placements on the rigid-body profile
/// ([`biased_branches`]), then Newton on the plant with friction, which keeps each unchanged
/// when the actuated mass does slide forwards throughout.
pub(crate) fn friction_biased(plant: &Plant, d: f64, frictionless: &[f64], iterations: &mut usize, found: &mut Vec<Found>) {
    let sys = plant.system();
    let Ok(free) = sys.with_friction(0.0) else { return };
    let mut starts = biased_branches(&free, d, sys.friction());
    if let Ok((theta, k)) = biased_optimum(&free, d, sys.friction(), frictionless) {
        *iterations += k;
        starts.push(theta);
    }
    for theta in starts {
        if found.iter().any(|f| super::same(&f.theta, &theta)) {
            continue;
        }
        found.extend(newton_from(plant, d, theta, None, Origin::FrictionBiased, iterations));
    }
}

/// Continuation in friction from `f_c = 0`, where `frictionless` solves the problem, to the
/// system's `f_c`, with a secant predictor and adaptive steps.
pub(crate) fn friction_continuation(system: &System, d: f64, frictionless: &[f64], iterations: &mut usize) -> Result<Found, SolveError> {
    let target_fc = system.friction();
    let mut theta = frictionless.to_vec();
    let mut fc = 0.0;
    let mut step = target_fc;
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
        let guess = if admissible(&guess) { guess } else { theta.clone() };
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
    Ok(Found { theta, origin: crate::solution::Origin::FrictionContinuation, jacobian })
}

/// Every cold start: the friction-biased profile, Newton straight from the frictionless
/// optimum, and continuation in friction. A simulation that cannot run at all (too many steps)
/// is reported as an error rather than as a failure to converge.
pub(crate) fn cold(system: &System, plant: &Plant, d: f64, frictionless: &[f64], iterations: &mut usize, found: &mut Vec<Found>) -> Result<(), SolveError> {
    if system.friction() == 0.0 {
        found.push(Found { theta: frictionless.to_vec(), origin: Origin::FrictionlessStart, jacobian: None });
        return Ok(());
    }
    simulate_theta(plant, frictionless)?;
    friction_biased(plant, d, frictionless, iterations, found);
    found.extend(newton_from(plant, d, frictionless.to_vec(), None, Origin::FrictionlessStart, iterations));
    match friction_continuation(system, d, frictionless, iterations) {
        Ok(f) => found.push(f),
        Err(SolveError::NotConverged { .. }) => {}
        Err(e) => return Err(e),
    }
    Ok(())
}
