//! Chart read-outs on real solves: every value equals the exported CSV row of the sample it
//! snapped to (`TimeSeries::to_csv`), and at an event instant sampled from both sides the
//! pointer's side decides which of the two rows is read.

use frictopt::plot::{self, PlotData, PlotOptions};
use frictopt::{solve_sampled, Sampled, System};

/// The benchmark (eq. (26)) solved at `d` with the page's 400 samples.
fn solved(d: f64) -> Sampled {
    solve_sampled(&System::benchmark(), d, None, 400).unwrap_or_else(|e| panic!("d = {d}: {e}"))
}

/// The CSV column each read-out label of the main-series charts is exported as.
fn column(label: &str) -> &str {
    match label {
        "B^T λ" => "switching_function",
        "H" => "hamiltonian",
        other => other, // u, u_net, x_i, v_i are the CSV's own names
    }
}

#[test]
fn readouts_equal_the_csv_row_of_their_sample() {
    // d = 1: region I (reversals); d = 3.6: region II (reversal and a stuck interval).
    for d in [1.0, 3.6] {
        let s = solved(d);
        let csv = s.series.to_csv();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
        assert_eq!(rows.len(), s.series.time.len());
        let data = PlotData { solved: Some(&s), sweep: None, ..Default::default() };
        let o = PlotOptions::default();
        let tf = s.solution.final_time;
        for name in ["input", "switching", "hamiltonian", "states"] {
            for frac in [0.0, 0.13, 0.3333, 0.5, 0.71, 0.999, 1.0] {
                let r = plot::readout(name, &data, &o, frac * tf).unwrap();
                let row = &rows[r.index];
                assert_eq!(row[0], r.x, "{name}: t of row {}", r.index);
                for v in &r.values {
                    let j = header.iter().position(|h| *h == column(&v.label)).unwrap_or_else(|| panic!("no column for {}", v.label));
                    // The CSV writes shortest round-trip digits: equality is exact.
                    assert_eq!(row[j], v.value, "d = {d}, {name}, {} at t = {}", v.label, r.x);
                }
            }
        }
    }
}

#[test]
fn the_pointers_side_of_a_switch_decides_which_value_is_read() {
    let s = solved(3.6);
    let data = PlotData { solved: Some(&s), sweep: None, ..Default::default() };
    let o = PlotOptions::default();
    assert!(!s.solution.control_switches.is_empty());
    for &ts in &s.solution.control_switches {
        let before = plot::readout("input", &data, &o, ts - 1e-7).unwrap();
        let after = plot::readout("input", &data, &o, ts + 1e-7).unwrap();
        // Both snap to the switch instant, sampled twice: the row before and the row after it.
        assert_eq!((before.x, after.x), (ts, ts), "switch at {ts}");
        assert_eq!(after.index, before.index + 1);
        let (u0, u1) = (before.values[0].value, after.values[0].value);
        assert_eq!(u0, -u1, "u flips sign at the switch {ts}: {u0} then {u1}");
        assert_eq!(u0.abs(), 1.0, "|u| = U = 1");
    }
}

#[test]
fn the_friction_ignored_readout_reads_its_own_grid() {
    let s = solved(1.0);
    let data = PlotData { solved: Some(&s), sweep: None, ..Default::default() };
    let o = PlotOptions::default();
    let ig = &s.ignored;
    // Past the friction-aware t_f: the friction-ignored run goes on (input off) and is read there.
    let t = 0.5 * (s.solution.final_time + ig.time.last().unwrap());
    let r = plot::readout("ignored", &data, &o, t).unwrap();
    assert!(r.x > s.solution.final_time);
    assert_eq!(r.x, ig.time[r.index]);
    let labels: Vec<&str> = r.values.iter().map(|v| v.label.as_str()).collect();
    assert_eq!(labels, ["x_1", "x_2", "u"]);
    assert_eq!(r.values[0].value, ig.positions[0][r.index]);
    assert_eq!(r.values[1].value, ig.positions[1][r.index]);
    assert_eq!(r.values[2].value, 0.0, "the input is off after the frictionless t_f");
}
