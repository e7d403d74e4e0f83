//! The friction structure of a trajectory: velocity zeros, stuck intervals and the paper's
//! region (section 7, Figure 10). Shared by the solver, the sweep and the page.

use crate::simulation::Trajectory;
use crate::solution::Region;

/// The friction structure of a solution's trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// Interior instants where `v_s` reaches zero while sliding.
    pub velocity_zeros: Vec<f64>,
    /// Intervals where the actuated mass is stuck.
    pub stuck_intervals: Vec<[f64; 2]>,
    pub region: Region,
}

/// Velocity zeros, stuck intervals and region of a trajectory, ignoring events within
/// `1e-9 t_f` of the ends.
pub fn structure(traj: &Trajectory) -> Structure {
    let tol = 1e-9 * traj.end;
    let velocity_zeros = traj.velocity_zeros(tol);
    let stuck_intervals = traj.stuck_intervals(tol);
    let region = region_of(traj.has_reversal(tol), !stuck_intervals.is_empty());
    Structure { velocity_zeros, stuck_intervals, region }
}

/// Region I: reversal only; II: reversal and sticking; III: sticking only; IV: neither.
pub fn region_of(reversal: bool, stuck: bool) -> Region {
    match (reversal, stuck) {
        (true, false) => Region::I,
        (true, true) => Region::II,
        (false, true) => Region::III,
        (false, false) => Region::IV,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_follow_figure_10() {
        assert_eq!(region_of(true, false), Region::I);
        assert_eq!(region_of(true, true), Region::II);
        assert_eq!(region_of(false, true), Region::III);
        assert_eq!(region_of(false, false), Region::IV);
    }
}
