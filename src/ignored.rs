//! Friction ignored (Figure 5, top): the frictionless optimum's input applied to the plant with
//! friction up to its final time, then the input off for two periods of the slowest flexible
//! mode, with the final position error and the residual vibration it leaves.

use crate::error::SolveError;
use crate::series::sample_trajectory;
use crate::simulation::{Input, Plant, Trajectory};
use crate::solution::{FrictionIgnored, IgnoredSeries};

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
/// after `t_f`, measured on `samples` uniform instants plus every event instant.
pub(crate) fn compare(plant: &Plant, d: f64, traj: &Trajectory, switches: &[f64], tf: f64, samples: usize) -> FrictionIgnored {
    let tail = sample_trajectory(plant, traj, None, samples);
    // tf is a segment boundary (the input switches off there), so it is sampled exactly.
    let k0 = tail.time.partition_point(|&t| t < tf).min(tail.time.len() - 1);
    let position_error = tail.positions.iter().map(|x| (x[k0] - d).abs()).fold(0.0, f64::max);
    let mut residual_vibration: f64 = 0.0;
    for pos in &tail.positions {
        let (lo, hi) = pos[k0..].iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
        if lo.is_finite() {
            residual_vibration = residual_vibration.max(0.5 * (hi - lo));
        }
    }
    FrictionIgnored { final_time: tf, control_switches: switches.to_vec(), position_error, residual_vibration }
}

/// The friction-ignored run sampled for plots on `samples` uniform instants plus its events.
pub(crate) fn series(plant: &Plant, traj: &Trajectory, tf: f64, samples: usize) -> IgnoredSeries {
    let s = sample_trajectory(plant, traj, None, samples);
    IgnoredSeries { time: s.time, input: s.input, positions: s.positions, velocities: s.velocities, final_time: tf }
}
