//! Property test: no input reachable from the public API panics. Every call returns `Ok` or a
//! typed `Err`, and every `Ok` solution is exact.

#![cfg(not(target_arch = "wasm32"))]

use frictopt::{sample, sample_ignored, solve, System, SystemParams, SolveError};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        20 => 0.05f64..20.0,
        1 => -5.0f64..5.0,
        1 => prop::sample::select(vec![0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e-9, 1e9, f64::MIN_POSITIVE]),
    ]
}

/// The static friction of a generated model.
#[derive(Debug, Clone)]
enum Static {
    /// Equal to the sliding friction (`None`).
    Sliding,
    /// `f_c + r (U - f_c)`: valid for a valid `f_c < U`.
    Between(f64),
    /// Any number, valid or not.
    Any(f64),
}

fn params() -> impl Strategy<Value = (SystemParams, f64)> {
    (
        prop_oneof![1 => prop::collection::vec(number(), 0..2), 6 => prop::collection::vec(number(), 2..5)],
        prop::collection::vec(number(), 0..5),
        prop::collection::vec(0.0f64..0.3, 0..4),
        0usize..5,
        prop_oneof![4 => 0.0f64..0.95, 1 => number()],
        prop_oneof![4 => 0.5f64..2.0, 1 => number()],
        prop_oneof![4 => 0.2f64..15.0, 1 => number()],
        prop::bool::weighted(0.8),
        prop_oneof![4 => Just(Static::Sliding), 2 => (0.0f64..1.0).prop_map(Static::Between), 1 => number().prop_map(Static::Any)],
    )
        .prop_map(|(masses, mut stiffness, mut damping, actuated, friction, u_max, d, consistent, static_ratio)| {
            // Mostly consistent lengths so that most cases reach the solver.
            if consistent {
                stiffness.resize(masses.len().saturating_sub(1), 1.0);
                damping.resize(if damping.is_empty() { 0 } else { masses.len().saturating_sub(1) }, 0.0);
            }
            let actuated = if consistent { 1 + actuated % masses.len().max(1) } else { actuated };
            let friction = friction * u_max.abs().max(0.0);
            let static_friction = match static_ratio {
                Static::Sliding => None,
                Static::Between(r) => Some(friction + r * (u_max - friction)),
                Static::Any(v) => Some(v),
            };
            (SystemParams { masses, stiffness, damping, actuated, friction, static_friction, u_max }, d)
        })
}

proptest! {
    // A fixed seed: the same 96 cases on every run, so that CI's time and verdict do not depend
    // on the draw (a random draw of five-mass chains in the stick-slip corner once took 183 s).
    #![proptest_config(ProptestConfig { cases: 96, rng_seed: RngSeed::Fixed(2026), ..ProptestConfig::default() })]

    #[test]
    fn every_input_gives_ok_or_a_typed_error((p, d) in params()) {
        match System::new(p) {
            Err(e) => prop_assert!(!e.parameter.is_empty() && !e.reason.is_empty()),
            Ok(sys) => match solve(&sys, d, None) {
                Ok(sol) => {
                    prop_assert!(sol.residual <= 1e-9);
                    prop_assert!(sample(&sys, &sol, 200).is_ok());
                    prop_assert!(sample_ignored(&sys, &sol, 200).is_ok());
                }
                Err(SolveError::Parameter(e)) => prop_assert_eq!(e.parameter, "displacement"),
                Err(SolveError::NotConverged { iterations, .. }) => prop_assert!(iterations > 0),
                Err(SolveError::NoSolution { iterations, best, .. }) => {
                    prop_assert!(iterations > 0);
                    if let Some(b) = best {
                        prop_assert!(!b.certificate.certified);
                        prop_assert!(sample(&sys, &b, 50).is_ok());
                    }
                }
                Err(SolveError::Infeasible { reason }) => prop_assert!(!reason.is_empty()),
                Err(e @ SolveError::NoRobustProfile { .. }) => prop_assert!(false, "a plain solve answered {}", e),
            },
        }
    }

    #[test]
    fn garbage_warm_starts_are_harmless(sw in prop::collection::vec(number(), 0..5), tf in number()) {
        let sys = System::benchmark();
        let mut warm = solve(&sys, 1.0, None).unwrap();
        warm.control_switches = sw;
        warm.final_time = tf;
        let sol = solve(&sys, 1.0, Some(&warm)).unwrap();
        prop_assert!((sol.final_time - 5.2298).abs() < 5e-5);
    }
}

#[test]
fn the_property_test_reaches_the_solver() {
    // Run the generator alone and check that a good share of cases are valid models.
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let valid = (0..200).filter(|_| System::new(params().new_tree(&mut runner).unwrap().current().0).is_ok()).count();
    assert!(valid > 60, "only {valid} of 200 generated models are valid");
}
