//! A bang-bang control profile: the input starts at `initial_sign * U`, changes sign at each
//! switch, and ends at the final time. The solver's unknowns are its switch times and final
//! time, packed as `theta = [T_1 .. T_n, t_f]`; their number is a property of the profile, not
//! a constant of the solver.

use serde::{Deserialize, Serialize};

use crate::simulation::Input;

/// A bang-bang profile `u(t) = ±U`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// `+1` when the input starts at `+U`, `-1` when at `-U`.
    pub initial_sign: f64,
    /// Times where the input changes sign, increasing.
    pub switches: Vec<f64>,
    /// Final time `t_f` (after the last switch).
    pub final_time: f64,
}

impl Profile {
    /// The profile starting at `+U` with the switch times and final time of `theta`
    /// (`theta = [T_1 .. T_n, t_f]`, at least the final time).
    pub fn from_unknowns(initial_sign: f64, theta: &[f64]) -> Self {
        let (last, switches) = theta.split_last().expect("theta holds at least the final time");
        Self { initial_sign, switches: switches.to_vec(), final_time: *last }
    }

    /// The unknowns `[T_1 .. T_n, t_f]`.
    pub fn unknowns(&self) -> Vec<f64> {
        let mut theta = self.switches.clone();
        theta.push(self.final_time);
        theta
    }

    /// The input for the simulation, levels `±u_max`.
    pub fn input(&self, u_max: f64) -> Input {
        input(self.initial_sign * u_max, &self.switches)
    }

    /// True when the times are finite, positive and strictly increasing, ending at `t_f`.
    pub fn is_admissible(&self) -> bool {
        admissible(&self.unknowns())
    }
}

/// True when `theta = [T_1 .. T_n, t_f]` is finite, positive and strictly increasing.
pub(crate) fn admissible(theta: &[f64]) -> bool {
    !theta.is_empty() && theta.iter().all(|t| t.is_finite()) && theta[0] > 0.0 && theta.windows(2).all(|w| w[0] < w[1])
}

/// Bang-bang input starting at `first` and changing sign at each of `switches`.
pub(crate) fn input(first: f64, switches: &[f64]) -> Input {
    let levels = (0..=switches.len()).map(|i| if i % 2 == 0 { first } else { -first }).collect();
    Input { times: switches.to_vec(), levels }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packs_and_unpacks_the_unknowns() {
        let p = Profile::from_unknowns(1.0, &[1.0, 2.0, 3.0, 4.5]);
        assert_eq!(p.switches, vec![1.0, 2.0, 3.0]);
        assert_eq!(p.final_time, 4.5);
        assert_eq!(p.unknowns(), vec![1.0, 2.0, 3.0, 4.5]);
        assert!(p.is_admissible());
        let i = p.input(2.0);
        assert_eq!(i.levels, vec![2.0, -2.0, 2.0, -2.0]);
        let back = Profile { initial_sign: -1.0, ..p }.input(1.0);
        assert_eq!(back.levels[0], -1.0);
    }

    #[test]
    fn rejects_unordered_or_non_finite_times() {
        assert!(!admissible(&[2.0, 1.0]));
        assert!(!admissible(&[0.0, 1.0]));
        assert!(!admissible(&[1.0, f64::NAN]));
        assert!(!admissible(&[]));
    }
}
