//! Static friction above sliding friction (issue #9, part 1): `f_s = f_c` is the paper's model
//! bit for bit, and the benchmark's structure against displacement (Figure 10) with
//! `f_s = 1.5 f_c`.

#![cfg(not(target_arch = "wasm32"))]

use frictopt::simulation::{Input, Plant};
use frictopt::{solve, sweep, Region, Solution, System, SystemParams};

mod common;
use common::slider_box::{Point, Rng};

fn benchmark_with_static(fs: Option<f64>) -> System {
    System::new(SystemParams { static_friction: fs, ..Default::default() }).unwrap()
}

fn same_bits(a: &Solution, b: &Solution) -> bool {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    a.final_time.to_bits() == b.final_time.to_bits()
        && bits(&a.control_switches) == bits(&b.control_switches)
        && bits(&a.velocity_zeros) == bits(&b.velocity_zeros)
        && a.certificate == b.certificate
        && a.region == b.region
}

#[test]
fn static_friction_equal_to_sliding_is_the_papers_model_bit_for_bit() {
    // The benchmark in every region of Figure 10, then 40 random points of the slider box.
    for d in [1.0, 3.4, 5.0, 8.0, 11.6, 13.0] {
        let plain = solve(&System::benchmark(), d, None).unwrap();
        let equal = solve(&benchmark_with_static(Some(0.4)), d, None).unwrap();
        assert!(same_bits(&plain, &equal), "d = {d}: {} vs {}", plain.final_time, equal.final_time);
    }
    let mut rng = Rng(31);
    for _ in 0..40 {
        let p = Point::random(&mut rng);
        let plain = p.system();
        let equal = System::new(SystemParams { static_friction: Some(p.fc), ..plain.params().clone() }).unwrap();
        match (solve(&plain, p.d, None), solve(&equal, p.d, None)) {
            (Ok(a), Ok(b)) => assert!(same_bits(&a, &b), "{p:?}: {} vs {}", a.final_time, b.final_time),
            (a, b) => assert_eq!(a.map(|s| s.final_time).map_err(|e| e.to_string()), b.map(|s| s.final_time).map_err(|e| e.to_string()), "{p:?}"),
        }
    }
}

#[test]
fn rejects_static_friction_below_sliding_or_at_the_input_bound() {
    for fs in [0.3, 1.0, 1.5, f64::NAN, f64::INFINITY] {
        let err = System::new(SystemParams { static_friction: Some(fs), ..Default::default() }).unwrap_err();
        assert_eq!(err.parameter, "static_friction", "{fs}: {err}");
    }
    let limits = frictopt::Limits::for_params(&SystemParams::default());
    assert!(limits.static_friction.contains(0.4) && limits.static_friction.contains(0.99) && !limits.static_friction.contains(1.0));
}

#[test]
fn the_papers_solution_at_d_1_survives_a_higher_static_friction() {
    // At eq. (35)'s velocity zeros (2.1177, 3.5918) the applied force exceeds 0.6 in size, so
    // with f_s = 1.5 f_c the mass still reverses there: the same manoeuvre, still optimal.
    let sys = benchmark_with_static(Some(0.6));
    let sol = solve(&sys, 1.0, None).unwrap();
    let plain = solve(&System::benchmark(), 1.0, None).unwrap();
    assert!((sol.final_time - plain.final_time).abs() < 1e-12 && (sol.final_time - 5.2298).abs() < 5e-5);
    assert_eq!(sol.region, Region::I);
    assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
    let traj = Plant::new(&sys).simulate(&Input::bang_bang(1.0, &sol.control_switches), sol.final_time).unwrap();
    for e in traj.events.iter().filter(|e| matches!(e.kind, frictopt::simulation::EventKind::VelocityZero { .. }) && e.time < sol.final_time - 1e-9) {
        let u = if sol.control_switches.iter().filter(|&&s| s <= e.time).count() % 2 == 0 { 1.0 } else { -1.0 };
        let x = traj.event_state(e);
        let force = u + (x[1] - x[0]);
        assert!(force.abs() > 0.6, "t = {}: |F| = {}", e.time, force.abs());
    }
}

/// The independent reference of `scripts/reference/static_friction_regions.py` (its output is
/// `static_friction_regions.out` beside it): a Python program that shares no code with this
/// crate. It simulates the benchmark in closed form per segment (centre of mass plus the
/// spring's cos/sin, stops bracketed between the analytic extrema of `v_1` and refined with
/// brentq, breakaways by arccos), shoots the four rest-to-rest equations with scipy's `root`
/// from eq. (35) at d = 1, continues in d to 14, follows each region's branch to where it
/// stops existing, and re-simulates every table point with `solve_ivp` (DOP853, rtol 1e-12).
/// For `f_s = 0.6` it finds: I -> II at 3.40065 (continuous, as with `f_s = f_c`); then no
/// three-switch rest-to-rest solution at all on (4.18935, 4.19247) and (11.03283, 11.03383)
/// (the mass either reverses at its first stop with an acceleration of at least
/// `(f_s - f_c) / m_1` or sticks there: the two branches do not join); region III on about
/// 4.19 to 4.94; both a III and a II solution on [4.93697, 4.94006], the II one faster; II
/// again up to 11.03; III; III -> IV at 11.91958 (continuous).
mod reference {
    pub const I_TO_II: f64 = 3.40065;
    pub const GAP_1: (f64, f64) = (4.18935, 4.19247);
    pub const II_BORN: f64 = 4.93697;
    pub const GAP_2: (f64, f64) = (11.03283, 11.03383);
    pub const III_TO_IV: f64 = 11.91958;
    /// (d, region, t_f) from its table.
    pub const TABLE: [(f64, &str, f64); 7] =
        [(3.0, "I", 7.294017), (4.0, "II", 8.279101), (4.5, "III", 8.774713), (5.0, "II", 9.247617), (8.0, "II", 11.330273), (11.5, "III", 13.084283), (12.0, "IV", 13.326155)];
}

#[test]
fn figure_10_with_static_friction_1_5_fc_moves_the_regions_as_an_independent_computation_finds() {
    let sys = benchmark_with_static(Some(0.6));
    let sw = sweep(&sys, 0.5, 14.0, 200).unwrap();
    let b: Vec<(Region, Region, f64)> = sw.boundaries.iter().map(|b| (b.from, b.to, b.displacement)).collect();
    let regions: Vec<(Region, Region)> = b.iter().map(|x| (x.0, x.1)).collect();
    use Region::*;
    // Figure 10 with f_s = f_c is I | II (3.40 to 11.35) | III | IV; with f_s = 1.5 f_c a region
    // III opens inside II, and II gives way to III earlier.
    assert_eq!(regions, vec![(I, II), (II, III), (III, II), (II, III), (III, IV)], "{b:?}");
    // Continuous boundaries: located to the sweep's bisection (13.5 / 199 / 2^14 = 4e-6).
    assert!((b[0].2 - reference::I_TO_II).abs() < 1e-5, "{b:?}");
    assert!((b[4].2 - reference::III_TO_IV).abs() < 1e-5, "{b:?}");
    // Where no rest-to-rest solution exists the change is placed inside the gap.
    assert!(b[1].2 > reference::GAP_1.0 && b[1].2 < reference::GAP_1.1, "{b:?}");
    assert!(b[3].2 > reference::GAP_2.0 && b[3].2 < reference::GAP_2.1, "{b:?}");
    // III -> II where the faster II branch is born (found by moving a switch of the III
    // answer across the static friction threshold, `Origin::AcrossStaticThreshold`).
    assert!((b[2].2 - reference::II_BORN).abs() < 2e-5, "{b:?}");
    // The sweep's points are the point solves, and their final times the reference's.
    for (d, region, tf) in reference::TABLE {
        let sol = solve(&sys, d, None).unwrap();
        assert_eq!(sol.region.to_string(), region, "d = {d}");
        assert!((sol.final_time - tf).abs() < 2e-6, "d = {d}: {} vs {tf}", sol.final_time);
        assert!(sol.certificate.certified, "d = {d}: {:?}", sol.certificate.note);
    }
    // Inside the gaps there is no three-switch answer, and the solver says so, and why, with
    // its closest candidate.
    for d in [0.5 * (reference::GAP_1.0 + reference::GAP_1.1), 0.5 * (reference::GAP_2.0 + reference::GAP_2.1)] {
        match solve(&sys, d, None) {
            Err(frictopt::SolveError::NoSolution { best: Some(best), .. }) => {
                let note = best.certificate.note.unwrap_or_default();
                assert!(note.contains("static friction") && note.contains("move f_s or d"), "d = {d}: {note}");
            }
            other => panic!("d = {d}: {:?}", other.map(|s| s.final_time)),
        }
    }
    // In the overlap both branches are extremals; the faster (II) is the answer, as in the
    // reference (d = 4.938513: t_f(II) = 9.1912832, t_f(III) = 9.1925130).
    let sol = solve(&sys, 4.938513, None).unwrap();
    assert_eq!(sol.region, II);
    assert!((sol.final_time - 9.1912832).abs() < 1e-6, "{}", sol.final_time);
}
