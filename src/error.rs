//! Typed errors. One enum per library area; every variant names what went wrong.

use thiserror::Error;

/// A parameter of the model or the manoeuvre was rejected at construction.
///
/// `parameter` is the user-facing name (`masses`, `stiffness`, `friction`, ...), `index` the
/// rejected element of a list parameter, and `reason` says why, in words a user can act on,
/// with numbers formatted by [`human`].
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid parameter `{parameter}`: {reason}")]
pub struct ParameterError {
    /// The parameter's name as the CLI, the JSON request and the page call it.
    pub parameter: &'static str,
    /// For a list parameter (`masses`, `stiffness`, `damping`), the 0-based index of the
    /// rejected element (`Some(1)` for mass 2); `None` when the parameter as a whole is rejected
    /// (a scalar, or a list of the wrong length).
    pub index: Option<usize>,
    /// Why it was rejected.
    pub reason: String,
}

impl ParameterError {
    /// `parameter` rejected as a whole.
    pub fn new(parameter: &'static str, reason: impl Into<String>) -> Self {
        Self { parameter, index: None, reason: reason.into() }
    }

    /// Element `index` (0-based) of the list parameter `parameter` rejected.
    pub fn at(parameter: &'static str, index: usize, reason: impl Into<String>) -> Self {
        Self { parameter, index: Some(index), reason: reason.into() }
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
    /// No start of the robust solver ([`crate::robust`]) led to a profile that meets the robust
    /// conditions; `residual` is how far the closest one it reached misses them (the final state
    /// and the flexible part of `dx/dk`). The plain time-optimal profile may well exist.
    #[error("no profile robust to the stiffness was found here: the closest profile the search reached misses the target or the robust conditions by {}", fmt_residual(*.residual))]
    NoRobustProfile { iterations: usize, residual: f64 },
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

/// A number for people: four significant digits, exponent notation outside `[1e-3, 1e5)`
/// (`1e308`, not 309 digits).
pub fn human(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        // 1.000e308 -> 1e308
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            None => s,
        }
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" { "0".into() } else { s }
    }
}

/// A number for a read-out: always four significant digits, trailing zeros kept so that the
/// printed precision is visible (`1.000`, `-0.8228`, `12.35`), exponent notation outside
/// `[1e-3, 1e5)` after rounding (`-2.220e-16`, `1.235e5`); exactly zero is `0`.
pub fn significant(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    // The exponent after rounding to four digits (9.9996 rounds to 1.000e1).
    let sci = format!("{v:.3e}");
    let exp: i32 = sci.split_once('e').and_then(|(_, e)| e.parse().ok()).unwrap_or(0);
    if (-3..5).contains(&exp) {
        format!("{v:.*}", (3 - exp).max(0) as usize)
    } else {
        sci
    }
}

#[cfg(test)]
mod tests {
    use super::{human, significant};

    #[test]
    fn numbers_for_people_are_short() {
        assert_eq!(human(1e308), "1e308");
        assert_eq!(human(-0.8227707682216371), "-0.8228");
        assert_eq!(human(2.0), "2");
        assert_eq!(human(1.5e-7), "1.5e-7");
        assert_eq!(human(12345.678), "12345.678");
        assert_eq!(human(-1e-5), "-1e-5");
    }

    #[test]
    fn readout_numbers_keep_four_significant_digits() {
        assert_eq!(significant(1.0), "1.000");
        assert_eq!(significant(-0.8227707682216371), "-0.8228");
        assert_eq!(significant(12.3456), "12.35");
        assert_eq!(significant(9.99996), "10.00");
        assert_eq!(significant(0.0012346), "0.001235");
        assert_eq!(significant(0.00099996), "0.001000");
        assert_eq!(significant(12345.6), "12346");
        assert_eq!(significant(123456.0), "1.235e5");
        assert_eq!(significant(-2.220446049250313e-16), "-2.220e-16");
        assert_eq!(significant(0.0), "0");
        assert_eq!(significant(-0.0), "0");
        assert_eq!(significant(f64::NAN), "NaN");
        for v in [5.2298, -1.4, 3.0e-7, 7.5e9] {
            let back: f64 = significant(v).parse().unwrap();
            assert!((back - v).abs() <= 5e-4 * v.abs(), "{v} -> {back}");
        }
    }
}
