//! Chart 6: what happens when friction is ignored (Figure 5, top).

use plotters::prelude::*;

use super::common::{Entry, GREY, INK, MASS_COLOURS, Sizes, Swatch, VERMILLION, at_times, blank, chart, check_lengths, data_error, entry, final_time, finish, finite_range, fmt_sci, frame, headline, legend, lines, mesh, padded, pieces, right_axis, time_range, vlines};
use super::readout::{nearest, sample, value, Readout};
use super::{ChartInfo, PlotData, PlotError, PlotFrame, PlotOptions, Source};
use crate::solution::{IgnoredSeries, Solution};

pub(super) const INFO: ChartInfo = ChartInfo { name: "ignored", source: Source::Solve, time_axis: true, ignored: true, summary, readout: Some(readout) };

pub(super) fn draw<DB: DrawingBackend>(backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    let s = data.solved("friction-ignored")?;
    draw_ignored(backend, &s.solution, &s.ignored, opts)
}

/// `x_1 .. x_p` and the frictionless optimum's input `u` at the sample of the friction-ignored
/// run's own time grid nearest to `t` (it runs past `t_f`, and its events are its own).
fn readout(data: &PlotData<'_>, _opts: &PlotOptions, t: f64) -> Result<Readout, PlotError> {
    const CHART: &str = "friction-ignored";
    let s = &data.solved(CHART)?.ignored;
    if s.positions.is_empty() {
        return Err(data_error(CHART, "no positions"));
    }
    let k = nearest(CHART, &s.time, t)?;
    let mut values = Vec::with_capacity(s.positions.len() + 1);
    for (i, x) in s.positions.iter().enumerate() {
        let name = format!("x_{}", i + 1);
        values.push(value(name.clone(), sample(CHART, &name, x, k)?));
    }
    values.push(value("u", sample(CHART, "input", &s.input, k)?));
    Ok(Readout::at_time(&s.time, k, values))
}

/// The frictionless optimum's final time, the position error and residual vibration it leaves
/// on the plant with friction, and the friction-aware `t_f` to compare with.
fn summary(data: &PlotData<'_>, _opts: &PlotOptions) -> Result<String, PlotError> {
    let sol = &data.solved("friction-ignored")?.solution;
    let fi = &sol.frictionless;
    Ok(format!(
        "The input that is time-optimal without friction (t_f = {ftf}, switches {switches}) applied to the plant with friction: \
         the masses miss the target d = {d} by up to {err} and keep vibrating with amplitude {vib} after the input stops. \
         The optimum that takes friction into account ends at rest at t_f = {tf}.",
        ftf = final_time(fi.final_time),
        switches = at_times(&fi.control_switches),
        d = crate::error::human(sol.displacement),
        err = crate::error::human(fi.position_error),
        vib = crate::error::human(fi.residual_vibration),
        tf = final_time(sol.final_time),
    ))
}

/// time-optimal input (right axis, grey) drives the plant with friction; the positions
/// (left axis) are shown past the frictionless final time (dashed vertical line, input off
/// after it) against the target `d`, with the final position error and the residual vibration
/// amplitude from `solution.frictionless` written on the chart.
///
/// Returns `Err` when the series is empty, has no positions, its columns differ in length, or
/// the backend fails.
pub fn draw_ignored<DB: DrawingBackend>(
    backend: DB,
    solution: &Solution,
    ignored: &IgnoredSeries,
    opts: &PlotOptions,
) -> Result<PlotFrame, PlotError> {
    const CHART: &str = "friction-ignored";
    let p = ignored.positions.len();
    if p == 0 {
        return Err(data_error(CHART, "no positions"));
    }
    let mut columns: Vec<(String, usize)> = ignored.positions.iter().enumerate().map(|(i, x)| (format!("x_{}", i + 1), x.len())).collect();
    columns.push(("input".into(), ignored.input.len()));
    let columns: Vec<(&str, usize)> = columns.iter().map(|(n, l)| (n.as_str(), *l)).collect();
    check_lengths(CHART, &ignored.time, &columns)?;
    let x = time_range(CHART, &ignored.time)?;
    let d = solution.displacement;
    let (lo, hi) = finite_range(ignored.positions.iter().flatten()).unwrap_or((0.0, 1.0));
    let y = padded(lo.min(0.0), hi.max(if d.is_finite() { d } else { hi }), 0.06);
    let u = ignored.input.iter().filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max(v.abs()));
    let u = if u > 0.0 { u } else { 1.0 };
    let uy = (-1.7 * u)..(1.7 * u);
    let z = Sizes::new(opts);
    let fi = &solution.frictionless;
    let text = vec![
        format!("final error max|x_i(t_f) - d| = {}", fmt_sci(fi.position_error)),
        format!("residual vibration amplitude = {}", fmt_sci(fi.residual_vibration)),
    ];
    finish(CHART, (|| {
        let root = blank(backend)?;
        let mut entries: Vec<Entry> =
            (0..p).map(|i| entry(format!("x_{}", i + 1), Swatch::Line(MASS_COLOURS[i % MASS_COLOURS.len()], 2.5))).collect();
        entries.push(entry("target d", Swatch::Dashed(INK, 1.5)));
        entries.push(entry("u, frictionless optimum (right axis)", Swatch::Line(GREY, 1.5)));
        entries.push(entry("its t_f (input off after)", Swatch::Dashed(VERMILLION, 1.5)));
        let rest = legend(&root, &entries, z)?;
        let rest = headline(&rest, &text, z)?;
        let base = chart(&rest, x.clone(), y, "time t", "position x_i", true, z)?;
        let mut c = base.set_secondary_coord(x, uy);
        mesh(&mut c, "time t", "position x_i", z)?;
        right_axis(&rest, &mut c, "force u", z)?;
        for piece in pieces(&ignored.time, &ignored.input) {
            c.draw_secondary_series(std::iter::once(PathElement::new(piece, GREY.mix(0.8).stroke_width(z.upx(1.5)))))?;
        }
        vlines(&mut c, &[ignored.final_time], VERMILLION.stroke_width(z.upx(1.5)), false, z)?;
        if d.is_finite() {
            let xr = c.x_range();
            let (dash, gap) = z.dashes();
            c.draw_series(DashedLineSeries::new(vec![(xr.start, d), (xr.end, d)], dash, gap, z.line(INK, 1.5)))?;
        }
        for (i, xi) in ignored.positions.iter().enumerate() {
            lines(&mut c, &ignored.time, xi, z.line(MASS_COLOURS[i % MASS_COLOURS.len()], 2.5))?;
        }
        Ok(frame(&c))
    })())
}
