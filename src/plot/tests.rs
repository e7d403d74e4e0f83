//! Tests across the charts: labels, frames, scaling, bad data, and the registry.

use plotters::prelude::SVGBackend;

use super::testdata::*;
use super::*;
use crate::solution::{Sweep, TimeSeries};

#[test]
fn input_chart_has_axis_labels_legend_and_frame() {
    let (sol, ser, _) = synthetic_solution(0.0);
    let (out, frame) = svg(|b| draw_input(b, &sol, &ser, &PlotOptions::default()));
    has_labels(&out, &["time t", "force: u, u_net", "u (actual input)", "control switch", "v_1 = 0"]);
    assert!(frame.left > 0 && frame.right > frame.left && frame.right <= 640);
    assert!(frame.top > 0 && frame.bottom > frame.top && frame.bottom <= 320);
    assert_eq!((frame.x_min, frame.x_max), (0.0, sol.final_time));
}

#[test]
fn every_chart_draws_with_axis_labels() {
    let (sol, ser, ign) = synthetic_solution(0.0);
    let o = PlotOptions::default();
    has_labels(&svg(|b| draw_switching(b, &sol, &ser, &o)).0, &["time t", "switching function B^T λ", "zero line"]);
    has_labels(&svg(|b| draw_hamiltonian(b, &sol, &ser, &o)).0, &["time t", "H  [units of 1e-9]", "max |H| = 1.0e-13 (zero to rounding)"]);
    has_labels(&svg(|b| draw_states(b, &sol, &ser, &o)).0, &["time t", "position x_i", "velocity v_1", "x_2", "target d"]);
    has_labels(
        &svg(|b| draw_sensitivity(b, &synthetic_robustness(), &o)).0,
        &["real / model (stiffness or friction)", "vibration amplitude, position error", "stiffness: residual vibration", "friction: position error", "the model (ratio 1)"],
    );
    has_labels(
        &svg(|b| draw_sweep(b, &synthetic_sweep(), Some(1.0), &o)).0,
        &["displacement d", "time t", "final time t_f", "d = 1.000"],
    );
    let sweep_texts = texts(&svg(|b| draw_sweep(b, &synthetic_sweep(), Some(1.0), &o)).0);
    for name in ["I", "II", "III", "IV"] {
        assert!(sweep_texts.iter().any(|t| t == name), "region {name} is named");
    }
    has_labels(
        &svg(|b| draw_ignored(b, &sol, &ign, &o)).0,
        &["time t", "position x_i", "force u", "final error max|x_i(t_f) - d| = 0.2100", "residual vibration amplitude = 0.0800"],
    );
}

#[test]
fn different_data_gives_different_output() {
    let o = PlotOptions::default();
    let (a, sa, ia) = synthetic_solution(0.0);
    let (b, sb, ib) = synthetic_solution(0.7);
    assert_ne!(svg(|bk| draw_input(bk, &a, &sa, &o)).0, svg(|bk| draw_input(bk, &b, &sb, &o)).0);
    assert_ne!(svg(|bk| draw_switching(bk, &a, &sa, &o)).0, svg(|bk| draw_switching(bk, &b, &sb, &o)).0);
    assert_ne!(svg(|bk| draw_states(bk, &a, &sa, &o)).0, svg(|bk| draw_states(bk, &b, &sb, &o)).0);
    let mut ib2 = ib.clone();
    ib2.positions[1][150] += 0.3;
    assert_ne!(svg(|bk| draw_ignored(bk, &a, &ia, &o)).0, svg(|bk| draw_ignored(bk, &b, &ib2, &o)).0);
    let sw = synthetic_sweep();
    assert_ne!(svg(|bk| draw_sweep(bk, &sw, Some(1.0), &o)).0, svg(|bk| draw_sweep(bk, &sw, Some(7.0), &o)).0);
    let mut sb2 = sb.clone();
    sb2.hamiltonian = sb.time.iter().map(|t| 0.2 * t.sin()).collect();
    let (h1, h2) = (svg(|bk| draw_hamiltonian(bk, &b, &sb, &o)).0, svg(|bk| draw_hamiltonian(bk, &b, &sb2, &o)).0);
    assert_ne!(h1, h2);
    assert!(h2.contains("Hamiltonian H"), "a large H is plotted unscaled");
}

#[test]
fn scale_enlarges_fonts() {
    let (sol, ser, _) = synthetic_solution(0.0);
    let mut big = String::new();
    let frame = draw_input(SVGBackend::with_string(&mut big, (1280, 640)), &sol, &ser, &PlotOptions { scale: 2.0, actuated: 1 }).unwrap();
    let (small_svg, small) = svg(|b| draw_input(b, &sol, &ser, &PlotOptions::default()));
    let first_font = |svg: &str| -> f64 {
        let at = svg.find("font-size=\"").expect("has text") + "font-size=\"".len();
        svg[at..].split('"').next().unwrap().parse().unwrap()
    };
    assert!((first_font(&big) / first_font(&small_svg) - 2.0).abs() < 1e-9, "fonts scale by 2");
    assert!((frame.left - 2 * small.left).abs() <= 2, "margins scale too: {} vs {}", frame.left, small.left);
}

#[test]
fn rejects_empty_and_mismatched_series() {
    let (sol, mut ser, _) = synthetic_solution(0.0);
    let o = PlotOptions::default();
    ser.net_input.pop();
    let mut out = String::new();
    let err = draw_input(SVGBackend::with_string(&mut out, (100, 100)), &sol, &ser, &o).unwrap_err();
    assert!(matches!(err, PlotError::Data { chart: "input", .. }), "{err}");
    let empty = TimeSeries::default();
    let err = draw_switching(SVGBackend::with_string(&mut out, (100, 100)), &sol, &empty, &o).unwrap_err();
    assert!(err.to_string().contains("empty"), "{err}");
    let err = draw_sweep(SVGBackend::with_string(&mut out, (100, 100)), &Sweep::default(), None, &o).unwrap_err();
    assert!(matches!(err, PlotError::Data { chart: "sweep", .. }));
}

#[test]
fn survives_non_finite_values_and_tiny_canvases() {
    let (sol, mut ser, ign) = synthetic_solution(0.0);
    ser.input[10] = f64::NAN;
    ser.hamiltonian[3] = f64::INFINITY;
    ser.positions[0][5] = f64::NAN;
    let o = PlotOptions { scale: f64::NAN, actuated: 9 };
    for size in [(640, 320), (30, 20), (1, 1)] {
        let mut out = String::new();
        let _ = draw_input(SVGBackend::with_string(&mut out, size), &sol, &ser, &o);
        let _ = draw_hamiltonian(SVGBackend::with_string(&mut out, size), &sol, &ser, &o);
        let _ = draw_states(SVGBackend::with_string(&mut out, size), &sol, &ser, &o);
        let _ = draw_ignored(SVGBackend::with_string(&mut out, size), &sol, &ign, &o);
        let _ = draw_sweep(SVGBackend::with_string(&mut out, size), &synthetic_sweep(), Some(f64::NAN), &o);
    }
}

#[test]
fn registry_lists_every_chart_once_in_page_order() {
    assert_eq!(chart_names(), ["input", "switching", "hamiltonian", "states", "sweep", "ignored", "sensitivity"]);
    let time_axis: Vec<&str> = CHARTS.iter().filter(|c| c.time_axis).map(|c| c.name).collect();
    assert_eq!(time_axis, ["input", "switching", "hamiltonian", "states", "ignored"]);
    assert_eq!(chart("sweep").unwrap().source, Source::Sweep);
    assert_eq!(chart("sensitivity").unwrap().source, Source::Robustness);
    assert!(CHARTS.iter().filter(|c| !["sweep", "sensitivity"].contains(&c.name)).all(|c| c.source == Source::Solve));
}

#[test]
fn drawing_by_name_draws_the_same_chart() {
    let sampled = synthetic_sampled(0.0);
    let sweep = synthetic_sweep();
    let rb = synthetic_robustness();
    let data = PlotData { solved: Some(&sampled), sweep: Some(&sweep), robustness: Some(&rb) };
    let o = PlotOptions::default();
    let (sol, ser, ign) = (&sampled.solution, &sampled.series, &sampled.ignored);
    let direct = [
        ("input", svg(|b| draw_input(b, sol, ser, &o))),
        ("switching", svg(|b| draw_switching(b, sol, ser, &o))),
        ("hamiltonian", svg(|b| draw_hamiltonian(b, sol, ser, &o))),
        ("states", svg(|b| draw_states(b, sol, ser, &o))),
        ("sweep", svg(|b| draw_sweep(b, &sweep, Some(sol.displacement), &o))),
        ("ignored", svg(|b| draw_ignored(b, sol, ign, &o))),
        ("sensitivity", svg(|b| draw_sensitivity(b, &rb, &o))),
    ];
    assert_eq!(direct.len(), CHARTS.len());
    for (name, want) in direct {
        let got = svg(|b| draw(name, b, &data, &o));
        assert_eq!(got, want, "{name} drawn by name differs from its draw_* function");
    }
}

#[test]
fn unknown_chart_and_missing_data_are_typed_errors() {
    let mut out = String::new();
    let err = draw("nyquist", SVGBackend::with_string(&mut out, (100, 100)), &PlotData::default(), &PlotOptions::default()).unwrap_err();
    assert_eq!(err, PlotError::UnknownChart { name: "nyquist".into() });
    assert!(err.to_string().contains("input, switching, hamiltonian, states, sweep, ignored, sensitivity"), "{err}");
    let err = draw("sensitivity", SVGBackend::with_string(&mut out, (100, 100)), &PlotData::default(), &PlotOptions::default()).unwrap_err();
    assert_eq!(err, PlotError::NotReady { chart: "sensitivity", missing: "robustness curves" });
    assert!(matches!(summary("nope", &PlotData::default(), &PlotOptions::default()), Err(PlotError::UnknownChart { .. })));
    let empty = Sweep::default();
    let err = summary("sweep", &PlotData { solved: None, sweep: Some(&empty), ..Default::default() }, &PlotOptions::default()).unwrap_err();
    assert!(matches!(err, PlotError::Data { chart: "sweep", .. }), "{err}");
    let sampled = synthetic_sampled(0.0);
    let only_solve = PlotData { solved: Some(&sampled), sweep: None, ..Default::default() };
    let err = draw("sweep", SVGBackend::with_string(&mut out, (100, 100)), &only_solve, &PlotOptions::default()).unwrap_err();
    assert_eq!(err, PlotError::NotReady { chart: "sweep", missing: "a sweep" });
    for c in CHARTS.iter().filter(|c| c.source == Source::Solve) {
        let err = (c.summary)(&PlotData::default(), &PlotOptions::default()).unwrap_err();
        assert!(matches!(err, PlotError::NotReady { missing: "a solve", .. }), "{}: {err}", c.name);
    }
}

#[test]
fn summaries_say_what_each_chart_shows() {
    let sampled = synthetic_sampled(0.0);
    let sweep = synthetic_sweep();
    let rb = synthetic_robustness();
    let data = PlotData { solved: Some(&sampled), sweep: Some(&sweep), robustness: Some(&rb) };
    let o = PlotOptions::default();
    let text = |name: &str| summary(name, &data, &o).unwrap();
    // Every chart names the final time as the page's readout shows it (4 decimals).
    for name in chart_names() {
        assert!(text(name).contains("t_f = 5.2298"), "{name}: {}", text(name));
    }
    // The synthetic solution's switches, velocity zeros and stuck interval.
    assert!(text("input").contains("switches at t = 1.8164, 3.1498 and 4.4047"), "{}", text("input"));
    assert!(text("input").contains("v_1 = 0, at t = 2.1177 and 3.5918"), "{}", text("input"));
    assert!(text("input").contains("stuck from t = 2.5 to 2.9"), "{}", text("input"));
    assert!(text("switching").ends_with("as Pontryagin's principle requires: yes."), "{}", text("switching"));
    // |H| of the synthetic series is below 1e-13: rounding.
    assert!(text("hamiltonian").contains("zero to rounding"), "{}", text("hamiltonian"));
    assert!(text("states").contains("positions x_1 and x_2 go from 0 to d = 1,"), "{}", text("states"));
    assert!(text("states").contains("moves backwards"), "{}", text("states"));
    // The synthetic sweep's located boundaries and its failure.
    let sw = text("sweep");
    assert!(sw.contains("from 0.5 to 15 (30 solved displacements)"), "{sw}");
    assert!(sw.contains("Region boundaries: I to II at d = 3.4, II to III at d = 6.1."), "{sw}");
    assert!(sw.contains("No manoeuvre was found at d = 14.2."), "{sw}");
    assert!(sw.contains("d = 1 is in region I"), "{sw}");
    // Within 10% of the model: 0.8 * 0.1, 0.5 * 0.1 for the stiffness; 0.1 * 0.1, 0.9 * 0.1 for friction.
    let se = text("sensitivity");
    assert!(se.contains("0.5 to 1.5 times the model's"), "{se}");
    assert!(se.contains("vibration of up to 0.08 and a position error of up to 0.05;"), "{se}");
    assert!(se.contains("a vibration of up to 0.01 and a position error of up to 0.09."), "{se}");
    let ig = text("ignored");
    assert!(ig.contains("t_f = 4.0000") && ig.contains("by up to 0.21") && ig.contains("amplitude 0.08"), "{ig}");
}

#[test]
fn summaries_format_numbers_for_people() {
    let mut sampled = synthetic_sampled(0.0);
    sampled.solution.displacement = 1e308;
    sampled.solution.frictionless.position_error = 1.5e-7;
    let data = PlotData { solved: Some(&sampled), sweep: None, ..Default::default() };
    let states = summary("states", &data, &PlotOptions::default()).unwrap();
    assert!(states.contains("d = 1e308,"), "{states}");
    let ignored = summary("ignored", &data, &PlotOptions::default()).unwrap();
    assert!(ignored.contains("by up to 1.5e-7"), "{ignored}");
    for text in [states, ignored] {
        assert!(!text.contains("0000000000"), "a number written out in full: {text}");
    }
}

#[test]
fn summaries_read_well_without_reversal_or_sticking() {
    // Region IV: the pushed mass always moves forward.
    let mut sampled = synthetic_sampled(0.0);
    sampled.solution.velocity_zeros.clear();
    sampled.solution.stuck_intervals.clear();
    let data = PlotData { solved: Some(&sampled), sweep: None, ..Default::default() };
    let o = PlotOptions::default();
    let input = summary("input", &data, &o).unwrap();
    assert!(input.contains("jumps only with u: v_1 never reaches zero. The pushed mass never sticks."), "{input}");
    let states = summary("states", &data, &o).unwrap();
    assert!(states.contains("it never reaches zero, and the mass never sticks."), "{states}");
    // Two stuck intervals.
    sampled.solution.stuck_intervals = vec![[1.0, 1.25], [3.5, 4.0]];
    let data = PlotData { solved: Some(&sampled), sweep: None, ..Default::default() };
    let input = summary("input", &data, &o).unwrap();
    assert!(input.contains("is stuck from t = 1 to 1.25 and from t = 3.5 to 4."), "{input}");
}

#[test]
fn sensitivity_chart_shows_the_plain_profile_beside_a_robust_one() {
    // synthetic_robust_robustness: robust t_f = 7.1, plain 5.2298 (+35.8%); the plain
    // stiffness vibration within 10% is 0.8 * 0.1 (testdata's linear curves).
    let rb = synthetic_robust_robustness();
    let o = PlotOptions::default();
    let (out, _) = svg(|b| draw_sensitivity(b, &rb, &o));
    has_labels(&out, &["robust: t_f = 7.1, plain 5.2298 (+35.8%)", "plain profile (thin): stiffness", "plain profile (thin): friction"]);
    let plain_only = svg(|b| draw_sensitivity(b, &synthetic_robustness(), &o)).0;
    assert!(!plain_only.contains("plain profile"), "a plain profile's chart has no comparison");
    let data = PlotData { robustness: Some(&rb), ..Default::default() };
    let se = summary("sensitivity", &data, &o).unwrap();
    assert!(se.starts_with("Robustness of the robust input (t_f = "), "{se}");
    assert!(se.contains("robust: t_f = 7.1, plain 5.2298 (+35.8%). The plain time-optimal input leaves, with the stiffness within 10%, a vibration of up to 0.08"), "{se}");
    let csv = rb.to_csv();
    assert!(csv.lines().next().unwrap().ends_with(",plain_friction_position_error"), "{csv}");
    assert_eq!(csv.lines().nth(1).unwrap().split(',').count(), 9);
}

#[test]
fn charts_without_costate_values_say_so_instead_of_drawing_zeros() {
    // A robust profile with friction: its sign condition is checked by needle variations and
    // no costate is propagated, so the series carry NaN (crate::robust::solve_robust_sampled).
    let mut sampled = synthetic_sampled(0.0);
    sampled.series.switching_function.fill(f64::NAN);
    sampled.series.hamiltonian.fill(f64::NAN);
    sampled.solution.certificate.max_abs_hamiltonian = f64::NAN;
    let o = PlotOptions::default();
    let (out, _) = svg(|b| draw_switching(b, &sampled.solution, &sampled.series, &o));
    has_labels(&out, &["not propagated (robust, with friction: needle check)", "sign condition holds: yes"]);
    let (out, _) = svg(|b| draw_hamiltonian(b, &sampled.solution, &sampled.series, &o));
    has_labels(&out, &["not propagated (robust, with friction: needle check)"]);
    assert!(!out.contains("max |H|"), "no max |H| of NaN values");
    let data = PlotData { solved: Some(&sampled), ..Default::default() };
    assert!(summary("switching", &data, &o).unwrap().starts_with("No switching function is drawn: not propagated"));
    assert!(summary("hamiltonian", &data, &o).unwrap().starts_with("No Hamiltonian is drawn: not propagated"));
}
