//! Robustness curves: how fragile a time-optimal profile is when the real plant differs from
//! the model. The input of a solution is held fixed (its switch times and final time) and
//! applied to a "real" plant whose springs are all `r` times stiffer, or whose friction is `r`
//! times the model's; each point is an exact simulation of that plant up to `t_f` and then with
//! the input off for two periods of its slowest flexible mode (as the friction-ignored run of
//! Figure 5). Input-shaping tools call this the sensitivity curve of a shaper.
//!
//! At `r = 1` both measures are the solution's own final-state error (about `1e-11`); how
//! fast they grow away from 1 says how much modelling error the profile tolerates.

use serde::{Deserialize, Serialize};

use crate::error::{ParameterError, SolveError};
use crate::ignored;
use crate::model::{System, SystemParams};
use crate::simulation::Plant;
use crate::solution::Solution;

/// Which parameter of the real plant differs from the model's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Uncertain {
    /// Every spring stiffness scaled by the ratio.
    Stiffness,
    /// The Coulomb friction force scaled by the ratio.
    Friction,
}

/// What the fixed input does to one real plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustnessPoint {
    /// Real value over model value of the uncertain parameter.
    pub ratio: f64,
    /// Amplitude of the vibration left after `t_f`: the largest half peak-to-peak motion of any
    /// mass over two slowest periods of the real plant, input off.
    pub residual_vibration: f64,
    /// Largest `|x_i(t_f) - d|` of the real plant.
    pub position_error: f64,
}

/// A robustness curve over a range of ratios of one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessCurve {
    pub parameter: Uncertain,
    pub points: Vec<RobustnessPoint>,
}

/// Both robustness curves of a solution, on the same ratios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Robustness {
    /// Displacement `d` of the solution whose input is held fixed.
    pub displacement: f64,
    /// Its final time `t_f` (the input ends there).
    pub final_time: f64,
    pub stiffness: RobustnessCurve,
    pub friction: RobustnessCurve,
    /// For a robust profile ([`crate::robust`]): the same curves of the plain time-optimal
    /// profile, for comparison on one chart; `None` otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plain: Option<PlainCurves>,
}

/// The robustness curves of the plain time-optimal profile beside a robust one's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlainCurves {
    /// The plain profile's final time.
    pub final_time: f64,
    pub stiffness: RobustnessCurve,
    pub friction: RobustnessCurve,
}

/// Default range of ratios (real / model), as the page draws it.
pub const DEFAULT_RATIOS: (f64, f64) = (0.5, 1.5);

/// Most points one curve may have.
pub const MAX_POINTS: usize = 2_001;

/// Uniform samples per simulated run when measuring (the event instants come on top).
const SAMPLES: usize = 600;

/// `n` ratios evenly spaced on `[from, to]`. `Err` names `ratios` when the range is not finite
/// and positive with `from < to`, or `n` is outside `2..=MAX_POINTS`.
pub fn ratios(from: f64, to: f64, n: usize) -> Result<Vec<f64>, ParameterError> {
    if !(from.is_finite() && to.is_finite() && from > 0.0 && from < to) {
        return Err(ParameterError::new(
            "ratios",
            format!("need 0 < from < to, got from {} to {}", crate::error::human(from), crate::error::human(to)),
        ));
    }
    if !(2..=MAX_POINTS).contains(&n) {
        return Err(ParameterError::new("ratios", format!("need between 2 and {MAX_POINTS} points, got {n}")));
    }
    Ok((0..n).map(|i| from + (to - from) * i as f64 / (n - 1) as f64).collect())
}

/// The robustness curve of `solution` (a rest-to-rest manoeuvre of `system` over
/// `solution.displacement`) for the real `parameter` at each of `ratios`.
///
/// The friction ratio scales the sliding and the static friction together. Where the real
/// static friction reaches the input bound (`r f_s >= U`) the pushed mass starts at rest with
/// relaxed springs and `|u| <= U <= r f_s`: it never breaks away, nothing moves, the
/// position error is `d` and there is no vibration (exact; no simulation is needed).
///
/// Returns `Err` when a ratio is not finite and positive (`ratios`), when the real plant is out
/// of the model's range (a scaled stiffness beyond its limits), or when a simulation fails.
pub fn curve(system: &System, solution: &Solution, parameter: Uncertain, ratios: &[f64]) -> Result<RobustnessCurve, SolveError> {
    let d = solution.displacement;
    let mut points = Vec::with_capacity(ratios.len());
    for &r in ratios {
        if !(r.is_finite() && r > 0.0) {
            return Err(ParameterError::new("ratios", format!("every ratio must be a positive number, got {}", crate::error::human(r))).into());
        }
        let base = system.params();
        let real = match parameter {
            Uncertain::Stiffness => SystemParams { stiffness: base.stiffness.iter().map(|k| k * r).collect(), ..base.clone() },
            Uncertain::Friction if r * system.static_friction() >= base.u_max => {
                points.push(RobustnessPoint { ratio: r, residual_vibration: 0.0, position_error: d });
                continue;
            }
            Uncertain::Friction => {
                SystemParams { friction: base.friction * r, static_friction: base.static_friction.map(|fs| fs * r), ..base.clone() }
            }
        };
        let plant = Plant::new(&System::new(real)?);
        let traj = ignored::run(&plant, &solution.control_switches, solution.final_time)?;
        let m = ignored::compare(&plant, d, &traj, &solution.control_switches, solution.final_time, SAMPLES);
        points.push(RobustnessPoint { ratio: r, residual_vibration: m.residual_vibration, position_error: m.position_error });
    }
    Ok(RobustnessCurve { parameter, points })
}

/// Both curves of `solution` on `n` ratios evenly spaced over [`DEFAULT_RATIOS`].
pub fn robustness(system: &System, solution: &Solution, n: usize) -> Result<Robustness, SolveError> {
    robustness_on(system, solution, &ratios(DEFAULT_RATIOS.0, DEFAULT_RATIOS.1, n)?)
}

/// Both curves of `solution` on the given `ratios` (see [`curve`] for the errors); for a
/// robust profile (with a [`crate::RobustReport`] naming its plain profile) the plain
/// profile's curves too, in `plain`.
pub fn robustness_on(system: &System, solution: &Solution, ratios: &[f64]) -> Result<Robustness, SolveError> {
    let plain = match solution.robust.as_ref().filter(|r| r.plain_final_time.is_finite() && !r.plain_control_switches.is_empty()) {
        Some(r) => {
            let p = Solution { displacement: solution.displacement, final_time: r.plain_final_time, control_switches: r.plain_control_switches.clone(), ..Default::default() };
            Some(PlainCurves {
                final_time: r.plain_final_time,
                stiffness: curve(system, &p, Uncertain::Stiffness, ratios)?,
                friction: curve(system, &p, Uncertain::Friction, ratios)?,
            })
        }
        None => None,
    };
    Ok(Robustness {
        displacement: solution.displacement,
        final_time: solution.final_time,
        stiffness: curve(system, solution, Uncertain::Stiffness, ratios)?,
        friction: curve(system, solution, Uncertain::Friction, ratios)?,
        plain,
    })
}
