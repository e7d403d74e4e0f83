//! Sweep over displacement (Figure 10): switch times, velocity zeros, final time and region,
//! by continuation with warm starts, with region boundaries located by bisection.

use crate::error::{human, ParameterError, SolveError};
use crate::model::{validate_displacement, System};
use crate::solution::{RegionBoundary, Solution, Sweep, SweepPoint};
use crate::solver::solve_without_comparison as solve;

/// Most points a sweep accepts.
pub const MAX_SWEEP_STEPS: usize = 5000;

/// Bisection steps per region boundary (the boundary is located to `(to - from) / steps / 2^k`).
const BISECTIONS: usize = 14;

/// A sweep point from a solution.
fn point(sol: &Solution) -> SweepPoint {
    SweepPoint {
        displacement: sol.displacement,
        final_time: sol.final_time,
        region: sol.region,
        control_switches: sol.control_switches.clone(),
        velocity_zeros: sol.velocity_zeros.clone(),
        stuck_intervals: sol.stuck_intervals.clone(),
    }
}

/// Solves at `steps` displacements evenly spaced on `[from, to]`, each warm-started from the
/// previous one (a warm start tracks every extremal and gives the cold answer, so each point is
/// what [`crate::solve`] gives for its displacement; the friction-ignored comparison, which a
/// point does not carry, is not computed), and locates every region change between
/// neighbours by bisection. Points carry the switch times and the friction structure.
///
/// Returns `Err` for invalid end points or a step count outside `2 ..= MAX_SWEEP_STEPS`.
/// Displacements where no solution is found are listed in `failures`; the sweep goes on.
pub fn sweep(system: &System, from: f64, to: f64, steps: usize) -> Result<Sweep, SolveError> {
    validate_displacement(from).map_err(|e| ParameterError::new("from", e.reason))?;
    validate_displacement(to).map_err(|e| ParameterError::new("to", e.reason))?;
    if to <= from {
        return Err(ParameterError::new("to", format!("must be greater than from = {}, got {}", human(from), human(to))).into());
    }
    if !(2..=MAX_SWEEP_STEPS).contains(&steps) {
        return Err(ParameterError::new("steps", format!("must be between 2 and {MAX_SWEEP_STEPS}, got {steps}")).into());
    }
    let mut out = Sweep::default();
    let mut prev: Option<Solution> = None;
    for k in 0..steps {
        let d = from + (to - from) * k as f64 / (steps - 1) as f64;
        match solve(system, d, prev.as_ref()).or_else(|_| solve(system, d, None)) {
            Ok(cur) => {
                if let Some(p) = &prev {
                    if p.region != cur.region {
                        out.boundaries.push(locate(system, p, &cur));
                    }
                }
                out.points.push(point(&cur));
                prev = Some(cur);
            }
            Err(_) => out.failures.push(d),
        }
    }
    Ok(out)
}

/// Bisects on `d` between two solutions of different regions.
fn locate(system: &System, lo: &Solution, hi: &Solution) -> RegionBoundary {
    let (mut a, mut b) = (lo.clone(), hi.clone());
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (a.displacement + b.displacement);
        match solve(system, mid, Some(&a)) {
            Ok(s) if s.region == a.region => a = s,
            Ok(s) => b = s,
            Err(_) => break,
        }
    }
    RegionBoundary { displacement: 0.5 * (a.displacement + b.displacement), from: a.region, to: b.region }
}
