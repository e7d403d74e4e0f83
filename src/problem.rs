//! What is asked: a plant and a displacement. The one request type of the library, the command
//! line, the page's wasm boundary and the tests (argmin's "problem, solver, result" split: the
//! [`Problem`] says what is asked, [`crate::solve`] how, a [`crate::Solution`] what came out).

use serde::{Deserialize, Serialize};

use crate::error::{ParameterError, SolveError};
use crate::model::{validate_displacement, System, SystemParams};
use crate::robust::Robust;
use crate::solution::Solution;

/// A rest-to-rest manoeuvre of displacement `displacement` for the plant `system` (the fields
/// of [`SystemParams`] sit beside `displacement`, as in the page's and the CLI's JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Problem {
    #[serde(flatten)]
    pub system: SystemParams,
    /// Displacement `d` of every mass.
    pub displacement: f64,
    /// The plain time-optimal profile (`"none"`, the default) or one robust to the spring
    /// stiffness (`"stiffness"`, [`crate::robust`]).
    pub robust: Robust,
}

impl Default for Problem {
    /// The paper's benchmark (eq. (26)) with `d = 1` (eq. (35)).
    fn default() -> Self {
        Self { system: SystemParams::default(), displacement: 1.0, robust: Robust::None }
    }
}

impl Problem {
    /// The validated plant; `Err` names the rejected parameter (see [`System::new`]), including
    /// the displacement.
    pub fn system(&self) -> Result<System, ParameterError> {
        validate_displacement(self.displacement)?;
        System::new(self.system.clone())
    }

    /// Solves it ([`crate::solve`], or [`crate::solve_robust`] when `robust` asks for it), from
    /// `warm` when given.
    pub fn solve(&self, warm: Option<&Solution>) -> Result<Solution, SolveError> {
        match self.robust {
            Robust::None => crate::solve(&self.system()?, self.displacement, warm),
            Robust::Stiffness => crate::solve_robust(&self.system()?, self.displacement, warm),
        }
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    #[test]
    fn reads_the_json_request_with_the_benchmark_as_default() {
        let p: Problem = serde_json::from_str(r#"{"friction": 0.3, "displacement": 2.5}"#).unwrap();
        assert_eq!(p.system.friction, 0.3);
        assert_eq!(p.system.masses, vec![1.0, 2.0]);
        assert_eq!(p.displacement, 2.5);
        let back: Problem = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
        assert_eq!(p.robust, Robust::None);
        let r: Problem = serde_json::from_str(r#"{"robust": "stiffness"}"#).unwrap();
        assert_eq!(r.robust, Robust::Stiffness);
        assert!(serde_json::from_str::<Problem>(r#"{"robust": "mass"}"#).is_err());
    }

    #[test]
    fn names_a_bad_displacement() {
        let err = Problem { displacement: -1.0, ..Default::default() }.system().unwrap_err();
        assert_eq!(err.parameter, "displacement");
        assert!((Problem::default().solve(None).unwrap().final_time - 5.2298).abs() < 5e-5); // eq. (35)
    }
}
