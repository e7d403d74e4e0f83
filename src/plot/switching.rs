//! Chart 2: the switching function `B^T lambda(t)`.

use plotters::prelude::*;

use super::common::{BLUE, GREY, INK, NOT_PROPAGATED, STUCK_ALPHA, STUCK_FILL, Sizes, Swatch, at_times, blank, chart, check_lengths, entry, final_time, finish, finite_range, frame, headline, hline, legend, lines, padded, shade, time_range, vlines};
use super::readout::{nearest, value, Readout};
use super::{ChartInfo, PlotData, PlotError, PlotFrame, PlotOptions, Source};
use crate::solution::{Solution, TimeSeries};

pub(super) const INFO: ChartInfo = ChartInfo { name: "switching", source: Source::Solve, time_axis: true, ignored: false, summary, readout: Some(readout) };

pub(super) fn draw<DB: DrawingBackend>(backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    let s = data.solved("switching function")?;
    draw_switching(backend, &s.solution, &s.series, opts)
}

/// `B^T λ` at the sample nearest to `t`.
fn readout(data: &PlotData<'_>, _opts: &PlotOptions, t: f64) -> Result<Readout, PlotError> {
    const CHART: &str = "switching function";
    let s = &data.solved(CHART)?.series;
    check_lengths(CHART, &s.time, &[("switching_function", s.switching_function.len())])?;
    let k = nearest(CHART, &s.time, t)?;
    Ok(Readout::at_time(&s.time, k, vec![value("B^T λ", s.switching_function[k])]))
}

/// The control switches, `t_f` and the certificate's sign check.
fn summary(data: &PlotData<'_>, _opts: &PlotOptions) -> Result<String, PlotError> {
    let s = data.solved("switching function")?;
    let sol = &s.solution;
    let ok = if sol.certificate.switching_function_ok { "yes" } else { "no" };
    if !s.series.switching_function.iter().any(|v| v.is_finite()) {
        return Ok(format!("No switching function is drawn: {NOT_PROPAGATED}. The sign condition of Pontryagin's principle holds: {ok}."));
    }
    Ok(format!(
        "The switching function B^T λ from t = 0 to t_f = {tf}, with the control switches {switches}. \
         It changes sign only at the control switches, as Pontryagin's principle requires: {ok}.",
        tf = final_time(sol.final_time),
        switches = at_times(&sol.control_switches),
    ))
}

/// Chart 2: the switching function `B^T lambda(t)` with its zero line. Where the certificate
/// holds it changes sign exactly at the control switches (dashed), since `u = -U sign(B^T lambda)`.
///
/// Returns `Err` when the series is empty or its columns differ in length, or the backend fails.
pub fn draw_switching<DB: DrawingBackend>(
    backend: DB,
    solution: &Solution,
    series: &TimeSeries,
    opts: &PlotOptions,
) -> Result<PlotFrame, PlotError> {
    const CHART: &str = "switching function";
    check_lengths(CHART, &series.time, &[("switching_function", series.switching_function.len())])?;
    let x = time_range(CHART, &series.time)?;
    let (lo, hi) = finite_range(&series.switching_function).unwrap_or((-1.0, 1.0));
    let y = padded(lo.min(0.0), hi.max(0.0), 0.08);
    let z = Sizes::new(opts);
    let ok = if solution.certificate.switching_function_ok { "yes" } else { "no" };
    finish(CHART, (|| {
        let root = blank(backend)?;
        let rest = legend(
            &root,
            &[
                entry("B^T λ(t)", Swatch::Line(BLUE, 2.5)),
                entry("zero line", Swatch::Line(INK, 1.0)),
                entry("control switch", Swatch::Dashed(GREY, 1.5)),
                entry("stuck", Swatch::Band(STUCK_FILL, STUCK_ALPHA)),
            ],
            z,
        )?;
        let text = if series.switching_function.iter().any(|v| v.is_finite()) {
            vec![format!("changes sign only at the control switches: {ok}")]
        } else {
            vec![NOT_PROPAGATED.to_string(), format!("sign condition holds: {ok}")]
        };
        let rest = headline(&rest, &text, z)?;
        let mut c = chart(&rest, x, y, "time t", "switching function B^T λ", false, z)?;
        shade(&mut c, &solution.stuck_intervals, STUCK_FILL, STUCK_ALPHA)?;
        vlines(&mut c, &solution.control_switches, GREY.stroke_width(z.upx(1.5)), false, z)?;
        hline(&mut c, 0.0, INK.stroke_width(z.upx(1.0)))?;
        lines(&mut c, &series.time, &series.switching_function, z.line(BLUE, 2.5))?;
        Ok(frame(&c))
    })())
}
