//! Chart 1: the actual and the net input against time.

use plotters::prelude::*;

use super::common::{BLUE, GREEN, GREY, INK, STUCK_ALPHA, STUCK_FILL, Sizes, Swatch, VERMILLION, at_times, blank, chart, check_lengths, entry, final_time, finish, finite_range, frame, hline, legend, lines, padded, shade, stuck_words, time_range, vlines};
use super::readout::{nearest, value, Readout};
use super::{ChartInfo, PlotData, PlotError, PlotFrame, PlotOptions, Source};
use crate::solution::{Solution, TimeSeries};

pub(super) const INFO: ChartInfo = ChartInfo { name: "input", source: Source::Solve, time_axis: true, ignored: false, summary, readout: Some(readout) };

pub(super) fn draw<DB: DrawingBackend>(backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    let s = data.solved("input")?;
    draw_input(backend, &s.solution, &s.series, opts)
}

/// `u` and `u_net` at the sample nearest to `t`.
fn readout(data: &PlotData<'_>, _opts: &PlotOptions, t: f64) -> Result<Readout, PlotError> {
    const CHART: &str = "input";
    let s = &data.solved(CHART)?.series;
    check_lengths(CHART, &s.time, &[("input", s.input.len()), ("net_input", s.net_input.len())])?;
    let k = nearest(CHART, &s.time, t)?;
    Ok(Readout::at_time(&s.time, k, vec![value("u", s.input[k]), value("u_net", s.net_input[k])]))
}

/// The switch times, `t_f`, the bound the input takes, the instants `v_s = 0` and the stuck
/// intervals.
fn summary(data: &PlotData<'_>, opts: &PlotOptions) -> Result<String, PlotError> {
    let s = data.solved("input")?;
    let sol = &s.solution;
    let u = s.series.input.iter().filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max(v.abs()));
    let v = format!("v_{}", opts.actuated);
    Ok(format!(
        "The actual input u is bang-bang between -{u} and +{u} and switches {switches}; the manoeuvre ends at t_f = {tf}. \
         The net input u - f_c sign({v}) {zeros}. The pushed mass {stuck}.",
        u = crate::error::human(u),
        switches = at_times(&sol.control_switches),
        tf = final_time(sol.final_time),
        zeros = if sol.velocity_zeros.is_empty() {
            format!("jumps only with u: {v} never reaches zero")
        } else {
            format!("also jumps where {v} = 0, {}", at_times(&sol.velocity_zeros))
        },
        stuck = stuck_words(&sol.stuck_intervals),
    ))
}

/// Chart 1: the actual input `u(t)` and the net (linearising) input `u_net = u - f_c sign(v_s)`
/// (eq. (7)) against time, with the control switches (dashed), the instants where `v_s`
/// reaches zero (dotted) and the stuck intervals (shaded).
///
/// Returns `Err` when the series is empty or its columns differ in length, or the backend fails.
pub fn draw_input<DB: DrawingBackend>(
    backend: DB,
    solution: &Solution,
    series: &TimeSeries,
    opts: &PlotOptions,
) -> Result<PlotFrame, PlotError> {
    const CHART: &str = "input";
    check_lengths(CHART, &series.time, &[("input", series.input.len()), ("net_input", series.net_input.len())])?;
    let x = time_range(CHART, &series.time)?;
    let (lo, hi) = finite_range(series.input.iter().chain(&series.net_input)).unwrap_or((-1.0, 1.0));
    let y = padded(lo.min(0.0), hi.max(0.0), 0.08);
    let z = Sizes::new(opts);
    let s = opts.actuated;
    finish(CHART, (|| {
        let root = blank(backend)?;
        let rest = legend(
            &root,
            &[
                entry("u (actual input)", Swatch::Line(BLUE, 2.5)),
                entry(format!("u_net = u - f_c sign(v_{s})"), Swatch::Line(VERMILLION, 2.0)),
                entry("control switch", Swatch::Dashed(GREY, 1.5)),
                entry(format!("v_{s} = 0"), Swatch::Dotted(GREEN)),
                entry(format!("stuck (v_{s} = 0)"), Swatch::Band(STUCK_FILL, STUCK_ALPHA)),
            ],
            z,
        )?;
        let mut c = chart(&rest, x, y, "time t", "force: u, u_net", false, z)?;
        shade(&mut c, &solution.stuck_intervals, STUCK_FILL, STUCK_ALPHA)?;
        hline(&mut c, 0.0, INK.mix(0.5).stroke_width(z.upx(1.0)))?;
        vlines(&mut c, &solution.control_switches, GREY.stroke_width(z.upx(1.5)), false, z)?;
        vlines(&mut c, &solution.velocity_zeros, GREEN.stroke_width(z.upx(2.0)), true, z)?;
        lines(&mut c, &series.time, &series.input, z.line(BLUE, 2.5))?;
        lines(&mut c, &series.time, &series.net_input, z.line(VERMILLION, 2.0))?;
        Ok(frame(&c))
    })())
}
