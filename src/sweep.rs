//! Sweep over displacement (Figure 10): switch times, velocity zeros, final time and region,
//! by continuation with warm starts, with region boundaries located by bisection.

use nalgebra::DMatrix;

use crate::error::{ParameterError, SolveError};
use crate::model::{validate_displacement, System};
use crate::simulation::Plant;
use crate::solution::{RegionBoundary, Sweep, SweepPoint};
use crate::solver::{newton_friction, simulate_theta, solve};
use crate::structure::structure;

/// Most points a sweep accepts.
pub const MAX_SWEEP_STEPS: usize = 5000;

/// Bisection steps per region boundary (the boundary is located to `(to - from) / steps / 2^k`).
const BISECTIONS: usize = 14;

/// A sweep point from `theta = [switches, t_f]` (re-simulated for its structure).
fn point(plant: &Plant, d: f64, theta: &[f64]) -> Option<SweepPoint> {
    let traj = simulate_theta(plant, theta).ok()?;
    let st = structure(&traj);
    let n = theta.len() - 1;
    Some(SweepPoint {
        displacement: d,
        final_time: theta[n],
        region: st.region,
        control_switches: theta[..n].to_vec(),
        velocity_zeros: st.velocity_zeros,
        stuck_intervals: st.stuck_intervals,
    })
}

/// A solved point: times, the point, and the last Jacobian (for the neighbour's warm start).
type Solved = (Vec<f64>, SweepPoint, Option<DMatrix<f64>>);

/// Solves at `d` by Newton from `warm` (the neighbour's times and Jacobian), falling back to a
/// cold solve.
fn solve_point(system: &System, plant: &Plant, d: f64, warm: Option<&Solved>) -> Option<Solved> {
    if let Some((w, _, j)) = warm {
        let out = newton_friction(plant, d, w.clone(), j.clone());
        if out.converged {
            let p = point(plant, d, &out.theta)?;
            return Some((out.theta, p, out.jacobian));
        }
    }
    let sol = solve(system, d, None).ok()?;
    let mut theta = sol.control_switches.clone();
    theta.push(sol.final_time);
    let p = point(plant, d, &theta)?;
    let dim = theta.len();
    let j = sol.jacobian.map(|j| DMatrix::from_column_slice(dim, dim, &j));
    Some((theta, p, j))
}

/// Solves at `steps` displacements evenly spaced on `[from, to]`, each warm-started from the
/// previous one, and locates every region change between neighbours by bisection. Points
/// carry the switch times and the friction structure only (no certificate: use
/// [`crate::solve`] for one displacement).
///
/// Returns `Err` for invalid end points or a step count outside `2 ..= MAX_SWEEP_STEPS`.
/// Displacements where no solution is found are listed in `failures`; the sweep goes on.
pub fn sweep(system: &System, from: f64, to: f64, steps: usize) -> Result<Sweep, SolveError> {
    validate_displacement(from).map_err(|e| ParameterError::new("from", e.reason))?;
    validate_displacement(to).map_err(|e| ParameterError::new("to", e.reason))?;
    if to <= from {
        return Err(ParameterError::new("to", format!("must be greater than from = {from}, got {to}")).into());
    }
    if !(2..=MAX_SWEEP_STEPS).contains(&steps) {
        return Err(ParameterError::new("steps", format!("must be between 2 and {MAX_SWEEP_STEPS}, got {steps}")).into());
    }
    let plant = Plant::new(system);
    let mut out = Sweep::default();
    let mut prev: Option<Solved> = None;
    for k in 0..steps {
        let d = from + (to - from) * k as f64 / (steps - 1) as f64;
        match solve_point(system, &plant, d, prev.as_ref()) {
            Some(cur) => {
                if let Some(p) = &prev {
                    if p.1.region != cur.1.region {
                        out.boundaries.push(locate(system, &plant, p, &cur));
                    }
                }
                out.points.push(cur.1.clone());
                prev = Some(cur);
            }
            None => out.failures.push(d),
        }
    }
    Ok(out)
}

/// Bisects on `d` between two solutions of different regions.
fn locate(system: &System, plant: &Plant, lo: &Solved, hi: &Solved) -> RegionBoundary {
    let (mut a, mut b) = (lo.clone(), hi.clone());
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (a.1.displacement + b.1.displacement);
        match solve_point(system, plant, mid, Some(&a)) {
            Some(s) if s.1.region == a.1.region => a = s,
            Some(s) => b = s,
            None => break,
        }
    }
    RegionBoundary { displacement: 0.5 * (a.1.displacement + b.1.displacement), from: a.1.region, to: b.1.region }
}
