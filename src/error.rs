//! Typed errors. One enum per library area; every variant names what went wrong.

use thiserror::Error;

/// A parameter of the model or the manoeuvre was rejected at construction.
///
/// `parameter` is the user-facing name (`masses`, `stiffness`, `friction`, ...) and `reason`
/// says why, in words a user can act on.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid parameter `{parameter}`: {reason}")]
pub struct ParameterError {
    /// The parameter's name as the CLI and the page call it.
    pub parameter: &'static str,
    /// Why it was rejected.
    pub reason: String,
}

impl ParameterError {
    pub(crate) fn new(parameter: &'static str, reason: impl Into<String>) -> Self {
        Self { parameter, reason: reason.into() }
    }
}

/// Why a solve did not return a solution.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolveError {
    /// The model or the manoeuvre is invalid.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// Newton's method (with continuation) did not reach the required accuracy.
    #[error("did not converge after {iterations} iterations (final-state error {residual:.3e})")]
    NotConverged { iterations: usize, residual: f64 },
    /// No start of the solver led to a manoeuvre that ends at rest at the target. `best` is the
    /// candidate that came closest (its `residual` says by how much it misses), when there is
    /// one, so that it can still be shown, marked as not converged.
    #[error("no manoeuvre was found that ends at rest at the target: the closest candidate misses it by {}{}", fmt_residual(*.residual), hint(.best))]
    NoSolution { iterations: usize, residual: f64, best: Option<Box<crate::solution::Solution>> },
    /// No admissible bang-bang profile of the expected structure was found.
    #[error("infeasible: {reason}")]
    Infeasible { reason: String },
}

fn fmt_residual(r: f64) -> String {
    if r.is_finite() {
        format!("{r:.1e}")
    } else {
        "an unknown distance".into()
    }
}

fn hint(best: &Option<Box<crate::solution::Solution>>) -> &'static str {
    match best {
        Some(_) => " (it is kept as the best candidate, not certified)",
        None => "",
    }
}
