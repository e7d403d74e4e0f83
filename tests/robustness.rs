//! Robustness curves (`frictopt::robustness`): the optimal input held fixed on a real plant
//! whose springs or friction differ from the model's.

#![cfg(not(target_arch = "wasm32"))]

use frictopt::robustness::{curve, ratios};
use frictopt::{robustness, solve, System, SystemParams, Uncertain};

/// Independent reference for the frictionless two-mass chain (mass 1 pushed): with
/// `z = x_2 - x_1`, `z'' + w^2 z = -u / m_1` with `w^2 = k (m_1 + m_2) / (m_1 m_2)`, and the
/// centre of mass does not depend on `k`, so it ends at `d` at rest. A bang-bang input is a sum
/// of steps `a_j` at `t_j` (`sum a_j = 0`), so after `t_f`
/// `z(t) = sum a_j cos(w (t - t_j)) / (m_1 w^2)`; mass `i` moves by `(m_other / M) z`.
/// Returns (residual vibration amplitude, position error at `t_f`).
fn closed_form(m1: f64, m2: f64, k: f64, u: f64, switches: &[f64], tf: f64) -> (f64, f64) {
    let w = (k * (m1 + m2) / (m1 * m2)).sqrt();
    let mut steps = vec![(0.0, u)];
    let mut level = u;
    for &t in switches {
        steps.push((t, -2.0 * level));
        level = -level;
    }
    steps.push((tf, -level));
    let (re, im) = steps.iter().fold((0.0, 0.0), |(re, im), &(t, a)| (re + a * (w * t).cos(), im + a * (w * t).sin()));
    let amplitude = (re * re + im * im).sqrt() / (m1 * w * w);
    let z_tf: f64 = steps.iter().map(|&(t, a)| a * (w * (tf - t)).cos()).sum::<f64>() / (m1 * w * w);
    let share = m1.max(m2) / (m1 + m2);
    (share * amplitude, share * z_tf.abs())
}

#[test]
fn the_stiffness_curve_matches_the_closed_form_without_friction() {
    let (m1, m2, k, u, d) = (1.0, 2.0, 1.0, 1.0, 1.0);
    let sys = System::new(SystemParams { friction: 0.0, ..Default::default() }).unwrap();
    let sol = solve(&sys, d, None).unwrap();
    let r = [0.5, 0.7, 0.9, 1.0, 1.2, 1.5];
    let c = curve(&sys, &sol, Uncertain::Stiffness, &r).unwrap();
    for pt in &c.points {
        let (vib, err) = closed_form(m1, m2, k * pt.ratio, u, &sol.control_switches, sol.final_time);
        assert!((pt.position_error - err).abs() < 1e-9, "r = {}: position error {} vs {err}", pt.ratio, pt.position_error);
        // Sampled peaks (600 uniform instants) sit within (w dt)^2 / 8 of the true amplitude.
        assert!((pt.residual_vibration - vib).abs() <= 2e-3 * vib + 1e-9, "r = {}: vibration {} vs {vib}", pt.ratio, pt.residual_vibration);
    }
    // The optimal input is exact on the model: nothing left at r = 1, plenty at 1.5.
    assert!(c.points[3].residual_vibration < 1e-8 && c.points[3].position_error < 1e-8);
    assert!(c.points[5].residual_vibration > 0.05, "{:?}", c.points[5]);
}

#[test]
fn both_curves_vanish_at_the_model_and_grow_away_from_it() {
    let sys = System::benchmark();
    let sol = solve(&sys, 1.0, None).unwrap(); // eq. (35)
    let rb = robustness(&sys, &sol, 21).unwrap();
    for c in [&rb.stiffness, &rb.friction] {
        assert_eq!(c.points.len(), 21);
        let mid = &c.points[10];
        assert!((mid.ratio - 1.0).abs() < 1e-12);
        assert!(mid.residual_vibration < 1e-8 && mid.position_error < 1e-8, "{:?}: {mid:?}", c.parameter);
        for end in [&c.points[0], &c.points[20]] {
            assert!(end.residual_vibration + end.position_error > 1e-3, "{:?}: {end:?}", c.parameter);
        }
    }
    let csv = rb.to_csv();
    assert_eq!(csv.lines().count(), 22);
    assert!(csv.starts_with("ratio,stiffness_residual_vibration"));
}

#[test]
fn friction_at_the_input_bound_leaves_everything_at_rest() {
    // fc = 0.4, U = 1: at 2.5 times the friction the input can never break the mass free.
    let sys = System::benchmark();
    let sol = solve(&sys, 3.0, None).unwrap();
    let c = curve(&sys, &sol, Uncertain::Friction, &[2.4, 2.5, 3.0]).unwrap();
    assert!(c.points[0].position_error < 3.0 && c.points[0].position_error > 0.0);
    for pt in &c.points[1..] {
        assert_eq!((pt.position_error, pt.residual_vibration), (3.0, 0.0));
    }
}

#[test]
fn rejects_bad_ratios_by_name() {
    assert_eq!(ratios(1.5, 0.5, 10).unwrap_err().parameter, "ratios");
    assert_eq!(ratios(0.5, 1.5, 1).unwrap_err().parameter, "ratios");
    assert_eq!(ratios(f64::NAN, 1.5, 10).unwrap_err().parameter, "ratios");
    let sys = System::benchmark();
    let sol = solve(&sys, 1.0, None).unwrap();
    assert!(curve(&sys, &sol, Uncertain::Stiffness, &[-1.0]).is_err());
    assert!(curve(&sys, &sol, Uncertain::Stiffness, &[1e300]).is_err());
}
