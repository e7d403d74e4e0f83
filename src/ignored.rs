//! Friction ignored (Figure 5, top): the frictionless optimum's input applied to the plant with
//! friction up to its final time, then the input off for two periods of the slowest flexible
//! mode, with the final position error and the residual vibration it leaves.

use nalgebra::DVector;

use crate::error::SolveError;
use crate::model::System;
use crate::propagation::TaylorScratch;
use crate::series::{instants, is_sampled, sample_trajectory, walk_states, Flows};
use crate::simulation::{Input, Plant, Trajectory};
use crate::solution::{FrictionIgnored, IgnoredSeries, Sampled, Solution};

/// Samples of the friction-ignored run from which its position error and residual vibration
/// are measured (fixed, so that the numbers do not depend on a caller's plot resolution).
pub(crate) const IGNORED_SAMPLES: usize = 256;

/// Fills in what [`crate::solver::solve_sampled_later`] left for later: the friction-ignored
/// run of `sampled`'s frictionless optimum, its comparison in `solution.frictionless` and its
/// series on `samples` instants. `Err` where the run cannot be simulated.
pub(crate) fn complete(plant: &Plant, sampled: &mut Sampled, samples: usize) -> Result<(), SolveError> {
    let (traj, measured) = measure(plant, &sampled.solution)?;
    sampled.ignored = series(plant, &traj, measured.final_time, samples);
    sampled.solution.frictionless = measured;
    Ok(())
}

/// The friction-ignored comparison of `solution` (Figure 5, top): its frictionless optimum's
/// input on `system` with friction, the final position error and the residual vibration it
/// leaves; what [`crate::solve`] puts in `solution.frictionless`, for a solution whose
/// comparison was left for later ([`crate::Effort::Interactive`]). `Err` where the run cannot
/// be simulated.
pub fn friction_ignored(system: &System, solution: &Solution) -> Result<FrictionIgnored, SolveError> {
    measure(&Plant::new(system), solution).map(|(_, measured)| measured)
}

/// The friction-ignored run of `solution`'s frictionless optimum (its `frictionless` times)
/// and its comparison.
pub(crate) fn measure(plant: &Plant, solution: &Solution) -> Result<(Trajectory, FrictionIgnored), SolveError> {
    let (switches, tf) = (&solution.frictionless.control_switches, solution.frictionless.final_time);
    let traj = run(plant, switches, tf)?;
    let measured = compare(plant, solution.displacement, &traj, switches, tf, IGNORED_SAMPLES);
    Ok((traj, measured))
}

/// Simulates the frictionless optimum (`switches`, `tf`) on the plant with friction, then with
/// the input off for two slowest periods.
pub(crate) fn run(plant: &Plant, switches: &[f64], tf: f64) -> Result<Trajectory, SolveError> {
    let sys = plant.system();
    let mut input = Input::bang_bang(sys.u_max(), switches);
    input.times.push(tf);
    input.levels.push(0.0);
    let slowest = sys.flexible_frequencies().first().copied().unwrap_or(1.0);
    let tail = 2.0 * 2.0 * std::f64::consts::PI / slowest;
    plant.simulate(&input, tf + tail)
}

/// The friction-ignored comparison for displacement `d` from its run `traj` (the input ends at
/// `tf`): the largest `|x_i(t_f) - d|` and the largest half peak-to-peak motion of any mass
/// after `t_f`, measured on the instants at or after `t_f` of `samples` uniform instants over
/// the run, plus every event instant there (the instants [`series`] samples, without sampling
/// the manoeuvre before `t_f`, which neither number reads).
pub(crate) fn compare(plant: &Plant, d: f64, traj: &Trajectory, switches: &[f64], tf: f64, samples: usize) -> FrictionIgnored {
    let sys = plant.system();
    let p = sys.masses();
    let dt = traj.end / (samples.max(2) - 1) as f64;
    let (mut lo, mut hi) = (vec![f64::INFINITY; p], vec![f64::NEG_INFINITY; p]);
    let mut at_tf: Option<DVector<f64>> = None;
    let mut visit = |x: &[f64]| {
        for i in 0..p {
            lo[i] = lo[i].min(x[i]);
            hi[i] = hi[i].max(x[i]);
        }
    };
    // Flows cached by mode and input level (after t_f the input is off: at most three).
    let mut flows = Flows::new(dt);
    let mut scratch = TaylorScratch::new(sys.dim());
    let (mut states, mut times) = (Vec::new(), Vec::new());
    // tf is a segment boundary (the input switches off there), so the tail starts exactly at a
    // segment's start; slivers at rounding level are skipped, as the series does.
    for (k, seg) in traj.segments.iter().enumerate().filter(|(_, s)| s.start >= tf && is_sampled(s, traj.end)) {
        at_tf.get_or_insert_with(|| seg.x0.clone());
        instants(seg, dt, &mut times);
        walk_states(plant, traj, k, flows.get(plant, seg.mode, seg.u), &times, &mut scratch, &mut states);
        states.chunks_exact(sys.dim()).for_each(&mut visit);
    }
    let x_tf = at_tf.unwrap_or_else(|| traj.final_state.clone());
    let position_error = (0..p).map(|i| (x_tf[i] - d).abs()).fold(0.0, f64::max);
    let residual_vibration = (0..p).filter(|&i| lo[i].is_finite()).map(|i| 0.5 * (hi[i] - lo[i])).fold(0.0, f64::max);
    FrictionIgnored { final_time: tf, control_switches: switches.to_vec(), position_error, residual_vibration }
}

/// The friction-ignored run sampled for plots on `samples` uniform instants plus its events.
pub(crate) fn series(plant: &Plant, traj: &Trajectory, tf: f64, samples: usize) -> IgnoredSeries {
    let s = sample_trajectory(plant, traj, samples);
    IgnoredSeries { time: s.time, input: s.input, positions: s.positions, velocities: s.velocities, final_time: tf }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frictionless::frictionless_optimum;
    use crate::model::{System, SystemParams};

    /// The comparison read off the full sampled series (what it measured before it sampled
    /// only the tail): the sample at `t_f` and the extremes from there on.
    fn from_series(plant: &Plant, d: f64, traj: &Trajectory, tf: f64, samples: usize) -> (f64, f64) {
        let tail = sample_trajectory(plant, traj, samples);
        let k0 = tail.time.partition_point(|&t| t < tf);
        let err = tail.positions.iter().map(|x| (x[k0] - d).abs()).fold(0.0, f64::max);
        let vib = tail.positions.iter().map(|x| {
            let (l, h) = x[k0..].iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
            0.5 * (h - l)
        });
        (err, vib.fold(0.0, f64::max))
    }

    #[test]
    fn the_tail_alone_gives_the_numbers_of_the_whole_sampled_run() {
        for (fc, k, d) in [(0.4, 1.0, 1.0), (0.7, 0.3, 6.0), (0.1, 4.0, 12.0), (0.95, 2.0, 0.5)] {
            let sys = System::new(SystemParams { friction: fc, stiffness: vec![k], ..Default::default() }).unwrap();
            let plant = Plant::new(&sys);
            let (theta, _) = frictionless_optimum(&sys, d).unwrap();
            let n = theta.len() - 1;
            let traj = run(&plant, &theta[..n], theta[n]).unwrap();
            let c = compare(&plant, d, &traj, &theta[..n], theta[n], 256);
            let (err, vib) = from_series(&plant, d, &traj, theta[n], 256);
            assert!((c.position_error - err).abs() <= 1e-12 * d.max(1.0), "fc {fc} k {k} d {d}: {} vs {err}", c.position_error);
            assert!((c.residual_vibration - vib).abs() <= 1e-12 * d.max(1.0), "fc {fc} k {k} d {d}: {} vs {vib}", c.residual_vibration);
        }
    }
}
