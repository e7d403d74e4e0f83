//! Read-outs: what a chart shows at one point of its x axis, for a crosshair.
//!
//! A read-out never interpolates: it snaps to the nearest sampled instant of the chart's own
//! series (the friction-ignored chart has its own time grid), so its values are exactly a row
//! of the exported CSV ([`crate::TimeSeries::to_csv`]). Where an event instant is sampled twice
//! (once from each side, so that jumps plot as vertical edges), a pointer left of it reads the
//! value just before the event and a pointer right of it the value just after, as the drawn
//! edge suggests. Numbers come formatted by [`crate::error::significant`] (four significant
//! digits); labels are the chart's legend symbols.

use serde::Serialize;

use super::common::data_error;
use super::{PlotData, PlotError, PlotOptions};

/// The values a chart shows at one point of its x axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Readout {
    /// The x axis' quantity: `"t"` on the time charts, `"d"` on the sweep.
    pub axis: String,
    /// The snapped position on the x axis: a sampled instant (or a swept displacement).
    pub x: f64,
    /// `x` formatted for people.
    pub x_text: String,
    /// The index of the sample read (the CSV row, counted from 0 after the header), or of the
    /// sweep point.
    pub index: usize,
    /// Every series of the chart at `x`, in legend order.
    pub values: Vec<ReadoutValue>,
    /// Anything that is not a number (the sweep point's region), or `None`.
    pub note: Option<String>,
}

/// One series' value in a [`Readout`]; the model is unit-less, so it has no unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadoutValue {
    /// The series' symbol as in the chart's legend (`u_net`, `x_2`, `B^T λ`).
    pub label: String,
    /// Its value, exactly as sampled.
    pub value: f64,
    /// `value` formatted for people.
    pub text: String,
}

/// How a chart reads out: the data, the options (for the pushed mass's label) and the pointer's
/// position on the x axis.
pub type ReadoutFn = fn(&PlotData<'_>, &PlotOptions, f64) -> Result<Readout, PlotError>;

/// `label = value`.
pub(super) fn value(label: impl Into<String>, v: f64) -> ReadoutValue {
    ReadoutValue { label: label.into(), value: v, text: crate::error::significant(v) }
}

impl Readout {
    /// A read-out of the time charts at sample `index` of `time`.
    pub(super) fn at_time(time: &[f64], index: usize, values: Vec<ReadoutValue>) -> Self {
        let t = time[index];
        Readout { axis: "t".into(), x: t, x_text: crate::error::significant(t), index, values, note: None }
    }
}

/// The sample of `grid` (sorted, non-decreasing) nearest to `x`. An `x` outside the grid
/// (including `±inf`) clamps to its first or last sample; of two samples at the same instant,
/// the one on the pointer's side (see the module doc).
///
/// Returns `Err` ([`PlotError::Readout`]) when `x` is `NaN` and [`PlotError::Data`] when the grid
/// is empty.
pub(super) fn nearest(chart: &'static str, grid: &[f64], x: f64) -> Result<usize, PlotError> {
    if x.is_nan() {
        return Err(PlotError::Readout { chart, reason: "the position on the x axis is not a number".into() });
    }
    if grid.is_empty() {
        return Err(data_error(chart, "the time series is empty"));
    }
    // First sample after x: samples [..k] are <= x (the last of them the latest at its instant).
    let k = grid.partition_point(|&g| g <= x);
    Ok(match k {
        0 => 0,
        k if k == grid.len() => k - 1,
        // Both neighbours: the nearer, and on a tie the later one.
        k => {
            if x - grid[k - 1] < grid[k] - x {
                k - 1
            } else {
                k
            }
        }
    })
}

/// The value of `column` at `index`, or a [`PlotError::Data`] naming the short column.
pub(super) fn sample(chart: &'static str, name: &str, column: &[f64], index: usize) -> Result<f64, PlotError> {
    column.get(index).copied().ok_or_else(|| data_error(chart, format!("{name} has {} samples, fewer than the time", column.len())))
}

#[cfg(test)]
mod tests {
    use super::super::testdata::{has_labels, svg, synthetic_sampled, synthetic_sweep};
    use super::super::{draw, readout, CHARTS};
    use super::*;
    use crate::solution::{Sampled, TimeSeries};

    #[test]
    fn snaps_to_the_nearest_sample_and_clamps() {
        let grid = [0.0, 1.0, 2.0, 2.0, 3.0];
        assert_eq!(nearest("t", &grid, 0.4).unwrap(), 0);
        assert_eq!(nearest("t", &grid, 0.6).unwrap(), 1);
        // Just left of the doubled instant 2: the first of its samples (before the event) ...
        assert_eq!(nearest("t", &grid, 1.9).unwrap(), 2);
        // ... at it and just right of it: the second (after the event).
        assert_eq!(nearest("t", &grid, 2.0).unwrap(), 3);
        assert_eq!(nearest("t", &grid, 2.1).unwrap(), 3);
        assert_eq!(nearest("t", &grid, 2.6).unwrap(), 4);
        for (x, k) in [(-5.0, 0), (f64::NEG_INFINITY, 0), (7.0, 4), (f64::INFINITY, 4)] {
            assert_eq!(nearest("t", &grid, x).unwrap(), k, "x = {x}");
        }
        assert_eq!(nearest("t", &[4.0], 1e300).unwrap(), 0);
    }

    #[test]
    fn nan_and_empty_grids_are_typed_errors() {
        assert!(matches!(nearest("input", &[0.0, 1.0], f64::NAN), Err(PlotError::Readout { chart: "input", .. })));
        assert!(matches!(nearest("input", &[], 0.5), Err(PlotError::Data { chart: "input", .. })));
        assert!(matches!(sample("input", "u", &[1.0], 3), Err(PlotError::Data { chart: "input", .. })));
    }

    /// The columns a time chart's read-out shows, by label, from the data it is drawn from.
    fn columns(name: &str, s: &Sampled) -> (Vec<f64>, Vec<(&'static str, Vec<f64>)>) {
        let (ser, ign) = (&s.series, &s.ignored);
        match name {
            "input" => (ser.time.clone(), vec![("u", ser.input.clone()), ("u_net", ser.net_input.clone())]),
            "switching" => (ser.time.clone(), vec![("B^T λ", ser.switching_function.clone())]),
            "hamiltonian" => (ser.time.clone(), vec![("H", ser.hamiltonian.clone())]),
            "states" => (
                ser.time.clone(),
                vec![("x_1", ser.positions[0].clone()), ("x_2", ser.positions[1].clone()), ("v_1", ser.velocities[0].clone())],
            ),
            "ignored" => (
                ign.time.clone(),
                vec![("x_1", ign.positions[0].clone()), ("x_2", ign.positions[1].clone()), ("u", ign.input.clone())],
            ),
            other => panic!("no columns for {other}"),
        }
    }

    #[test]
    fn every_time_chart_reads_its_series_at_the_nearest_sample() {
        let sampled = synthetic_sampled(0.3);
        let data = PlotData { solved: Some(&sampled), sweep: None, ..Default::default() };
        let o = PlotOptions::default();
        for chart in CHARTS.iter().filter(|c| c.time_axis) {
            let (time, cols) = columns(chart.name, &sampled);
            for t in [0.0, 0.77, 1.8164, 2.5, 3.333, 5.0, 7.9] {
                let r = readout(chart.name, &data, &o, t).unwrap();
                assert_eq!(r.axis, "t");
                let k = r.index;
                assert_eq!(r.x, time[k], "{}: x is the sample's instant", chart.name);
                // No sample is nearer to t than the one read (brute force over the grid).
                let best = time.iter().map(|s| (s - t).abs()).fold(f64::INFINITY, f64::min);
                assert_eq!((time[k] - t).abs(), best, "{} at t = {t}", chart.name);
                let labels: Vec<&str> = r.values.iter().map(|v| v.label.as_str()).collect();
                let want: Vec<&str> = cols.iter().map(|(l, _)| *l).collect();
                assert_eq!(labels, want, "{}", chart.name);
                for (v, (_, col)) in r.values.iter().zip(&cols) {
                    assert_eq!(v.value, col[k], "{} {} at t = {t}", chart.name, v.label);
                    assert_eq!(v.text, crate::error::significant(col[k]));
                }
            }
        }
    }

    #[test]
    fn readout_labels_are_the_legend_symbols() {
        let sampled = synthetic_sampled(0.0);
        let sweep = synthetic_sweep();
        let data = PlotData { solved: Some(&sampled), sweep: Some(&sweep), ..Default::default() };
        let o = PlotOptions::default();
        for chart in CHARTS.iter().filter(|c| c.readout.is_some()) {
            let (drawn, _) = svg(|b| draw(chart.name, b, &data, &o));
            let r = readout(chart.name, &data, &o, 4.0).unwrap(); // the sweep: region II, stuck
            let labels: Vec<&str> = r.values.iter().map(|v| v.label.as_str()).collect();
            // The sweep's are its legend's words (`switch 2` of `control switches`, `stuck from`).
            let labels: Vec<&str> = if chart.time_axis { labels } else { labels.iter().map(|l| l.split(' ').next().unwrap()).collect() };
            has_labels(&drawn, &labels);
        }
    }

    #[test]
    fn out_of_range_instants_clamp_to_the_ends() {
        let sampled = synthetic_sampled(0.0);
        let data = PlotData { solved: Some(&sampled), sweep: None, ..Default::default() };
        let o = PlotOptions::default();
        for chart in CHARTS.iter().filter(|c| c.time_axis) {
            let (time, _) = columns(chart.name, &sampled);
            for t in [-3.0, f64::NEG_INFINITY] {
                assert_eq!(readout(chart.name, &data, &o, t).unwrap().index, 0, "{} at {t}", chart.name);
            }
            for t in [1e6, f64::INFINITY] {
                let r = readout(chart.name, &data, &o, t).unwrap();
                assert_eq!((r.index, r.x), (time.len() - 1, *time.last().unwrap()), "{} at {t}", chart.name);
            }
        }
    }

    #[test]
    fn empty_or_missing_data_and_nan_are_typed_errors() {
        let o = PlotOptions::default();
        let mut empty = synthetic_sampled(0.0);
        empty.series = TimeSeries { positions: vec![vec![], vec![]], velocities: vec![vec![], vec![]], ..Default::default() };
        empty.ignored.time.clear();
        for ps in &mut empty.ignored.positions {
            ps.clear();
        }
        empty.ignored.input.clear();
        let data = PlotData { solved: Some(&empty), sweep: None, ..Default::default() };
        for chart in CHARTS.iter().filter(|c| c.time_axis) {
            let err = readout(chart.name, &data, &o, 1.0).unwrap_err();
            assert!(matches!(err, PlotError::Data { .. }), "{}: {err}", chart.name);
            assert!(err.to_string().contains("empty"), "{err}");
            let err = readout(chart.name, &PlotData::default(), &o, 1.0).unwrap_err();
            assert!(matches!(err, PlotError::NotReady { missing: "a solve", .. }), "{}: {err}", chart.name);
        }
        // A column shorter than the time is reported, not indexed past its end.
        let mut short = synthetic_sampled(0.0);
        short.series.positions[1].truncate(10);
        short.series.net_input.truncate(10);
        short.ignored.input.truncate(10);
        let data = PlotData { solved: Some(&short), sweep: None, ..Default::default() };
        for name in ["input", "states", "ignored"] {
            assert!(matches!(readout(name, &data, &o, 4.0), Err(PlotError::Data { .. })), "{name}");
        }
        let sampled = synthetic_sampled(0.0);
        let sweep = synthetic_sweep();
        let data = PlotData { solved: Some(&sampled), sweep: Some(&sweep), ..Default::default() };
        for chart in CHARTS {
            let got = readout(chart.name, &data, &o, f64::NAN);
            match chart.readout {
                Some(_) => assert!(matches!(got, Err(PlotError::Readout { .. })), "{}: {got:?}", chart.name),
                None => assert_eq!(got, Err(PlotError::NoReadout { chart: chart.name })),
            }
        }
        let no_points = crate::solution::Sweep::default();
        let data = PlotData { solved: None, sweep: Some(&no_points), ..Default::default() };
        assert!(matches!(readout("sweep", &data, &o, 1.0), Err(PlotError::Data { chart: "sweep", .. })));
        assert!(matches!(readout("nope", &data, &o, 1.0), Err(PlotError::UnknownChart { .. })));
    }

    #[test]
    fn the_sweep_reads_the_nearest_displacement_without_a_time() {
        let sweep = synthetic_sweep(); // d = 0.5, 1.0, ..., 15
        let data = PlotData { solved: None, sweep: Some(&sweep), ..Default::default() };
        let o = PlotOptions::default();
        let r = readout("sweep", &data, &o, 5.1).unwrap();
        assert_eq!((r.axis.as_str(), r.x, r.index), ("d", 5.0, 9));
        let p = &sweep.points[9];
        assert_eq!(r.note.as_deref(), Some("region II"));
        assert_eq!(r.values[0].label, "t_f");
        assert_eq!(r.values[0].value, p.final_time);
        let switches: Vec<f64> = r.values.iter().filter(|v| v.label.starts_with("switch")).map(|v| v.value).collect();
        assert_eq!(switches, p.control_switches);
        let stuck: Vec<f64> = r.values.iter().filter(|v| v.label.starts_with("stuck")).map(|v| v.value).collect();
        assert_eq!(stuck, p.stuck_intervals.iter().flatten().copied().collect::<Vec<f64>>());
        assert_eq!(readout("sweep", &data, &o, -1.0).unwrap().x, 0.5);
        assert_eq!(readout("sweep", &data, &o, f64::INFINITY).unwrap().x, 15.0);
    }
}
