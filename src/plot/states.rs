//! Chart 4: the positions and the velocity of the actuated mass.

use plotters::prelude::*;

use super::common::{Entry, GREEN, INK, MASS_COLOURS, STUCK_ALPHA, STUCK_FILL, Sizes, Swatch, VERMILLION, at_times, blank, chart, check_lengths, data_error, entry, final_time, finish, finite_range, frame, legend, lines, mesh, padded, pieces, right_axis, shade, stuck_words, time_range};
use super::readout::{nearest, sample, value, Readout};
use super::{ChartInfo, PlotData, PlotError, PlotFrame, PlotOptions, Source};
use crate::solution::{Solution, TimeSeries};

pub(super) const INFO: ChartInfo = ChartInfo { name: "states", source: Source::Solve, time_axis: true, ignored: false, summary, readout: Some(readout) };

pub(super) fn draw<DB: DrawingBackend>(backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    let s = data.solved("states")?;
    draw_states(backend, &s.solution, &s.series, opts)
}

/// `x_1 .. x_p` and `v_s` at the sample nearest to `t`.
fn readout(data: &PlotData<'_>, opts: &PlotOptions, t: f64) -> Result<Readout, PlotError> {
    const CHART: &str = "states";
    let s = &data.solved(CHART)?.series;
    let p = s.positions.len();
    if p == 0 {
        return Err(data_error(CHART, "no positions"));
    }
    let mass = opts.actuated.clamp(1, p);
    let velocity = s.velocities.get(mass - 1).ok_or_else(|| data_error(CHART, format!("no velocity for mass {mass}")))?;
    let k = nearest(CHART, &s.time, t)?;
    let mut values = Vec::with_capacity(p + 1);
    for (i, x) in s.positions.iter().enumerate() {
        let name = format!("x_{}", i + 1);
        values.push(value(name.clone(), sample(CHART, &name, x, k)?));
    }
    let name = format!("v_{mass}");
    values.push(value(name.clone(), sample(CHART, &name, velocity, k)?));
    Ok(Readout::at_time(&s.time, k, values))
}

/// Where the masses go, `t_f`, the range of `v_s` (below zero: it moves backwards), its zeros
/// and the stuck intervals.
fn summary(data: &PlotData<'_>, opts: &PlotOptions) -> Result<String, PlotError> {
    let s = data.solved("states")?;
    let sol = &s.solution;
    let p = s.series.positions.len();
    let names: Vec<String> = (1..=p).map(|i| format!("x_{i}")).collect();
    let masses = match names.as_slice() {
        [init @ .., last] if !init.is_empty() => format!("{} and {last}", init.join(", ")),
        _ => names.join(""),
    };
    let mass = opts.actuated.clamp(1, p.max(1));
    let (lo, hi) = finite_range(s.series.velocities.get(mass - 1).into_iter().flatten()).unwrap_or((0.0, 0.0));
    let backwards = if lo < 0.0 { " (below zero it moves backwards)" } else { "" };
    Ok(format!(
        "The positions {masses} go from 0 to d = {d}, where they end at rest at t_f = {tf}. \
         The velocity v_{mass} of the pushed mass ranges from {lo} to {hi}{backwards}; {zeros}, and the mass {stuck}.",
        d = crate::error::human(sol.displacement),
        tf = final_time(sol.final_time),
        lo = crate::error::human(lo),
        hi = crate::error::human(hi),
        zeros = if sol.velocity_zeros.is_empty() { "it never reaches zero".to_string() } else { format!("it reaches zero {}", at_times(&sol.velocity_zeros)) },
        stuck = stuck_words(&sol.stuck_intervals),
    ))
}

/// Chart 4: the positions `x_1 .. x_p` (left axis) and the velocity `v_s` of the actuated mass
/// (right axis, dashed) against time, with the target `d`, the stuck intervals and the
/// instants where `v_s` reaches zero. Reversal shows as `v_s < 0`, stiction as `v_s = 0`.
///
/// Returns `Err` when the series is empty, has no positions, its columns differ in length, or
/// the backend fails.
pub fn draw_states<DB: DrawingBackend>(
    backend: DB,
    solution: &Solution,
    series: &TimeSeries,
    opts: &PlotOptions,
) -> Result<PlotFrame, PlotError> {
    const CHART: &str = "states";
    let p = series.positions.len();
    if p == 0 {
        return Err(data_error(CHART, "no positions"));
    }
    let s = opts.actuated.clamp(1, p);
    let velocity = series
        .velocities
        .get(s - 1)
        .ok_or_else(|| data_error(CHART, format!("no velocity for mass {s}")))?;
    let mut columns: Vec<(String, usize)> = series.positions.iter().enumerate().map(|(i, x)| (format!("x_{}", i + 1), x.len())).collect();
    columns.push((format!("v_{s}"), velocity.len()));
    let columns: Vec<(&str, usize)> = columns.iter().map(|(n, l)| (n.as_str(), *l)).collect();
    check_lengths(CHART, &series.time, &columns)?;
    let x = time_range(CHART, &series.time)?;
    let d = solution.displacement;
    let (lo, hi) = finite_range(series.positions.iter().flatten()).unwrap_or((0.0, 1.0));
    let y = padded(lo.min(0.0), hi.max(if d.is_finite() { d } else { hi }), 0.06);
    let (vlo, vhi) = finite_range(velocity).unwrap_or((-1.0, 1.0));
    let vy = padded(vlo.min(0.0), vhi.max(0.0), 0.08);
    let z = Sizes::new(opts);
    finish(CHART, (|| {
        let root = blank(backend)?;
        let mut entries: Vec<Entry> =
            (0..p).map(|i| entry(format!("x_{}", i + 1), Swatch::Line(MASS_COLOURS[i % MASS_COLOURS.len()], 2.5))).collect();
        entries.push(entry(format!("v_{s} (right axis)"), Swatch::Dashed(VERMILLION, 2.0)));
        entries.push(entry("target d", Swatch::Dashed(INK, 1.5)));
        entries.push(entry("stuck", Swatch::Band(STUCK_FILL, STUCK_ALPHA)));
        let rest = legend(&root, &entries, z)?;
        let base = chart(&rest, x.clone(), y, "time t", "position x_i", true, z)?;
        let mut c = base.set_secondary_coord(x, vy.clone());
        mesh(&mut c, "time t", "position x_i", z)?;
        right_axis(&rest, &mut c, &format!("velocity v_{s}"), z)?;
        shade(&mut c, &solution.stuck_intervals, STUCK_FILL, STUCK_ALPHA)?;
        if d.is_finite() {
            let xr = c.x_range();
            let (dash, gap) = z.dashes();
            c.draw_series(DashedLineSeries::new(vec![(xr.start, d), (xr.end, d)], dash, gap, z.line(INK, 1.5)))?;
        }
        for (i, xi) in series.positions.iter().enumerate() {
            lines(&mut c, &series.time, xi, z.line(MASS_COLOURS[i % MASS_COLOURS.len()], 2.5))?;
        }
        let xr = c.x_range();
        c.draw_secondary_series(std::iter::once(PathElement::new(
            vec![(xr.start, 0.0), (xr.end, 0.0)],
            VERMILLION.mix(0.5).stroke_width(z.upx(1.0)),
        )))?;
        for piece in pieces(&series.time, velocity) {
            let (dash, gap) = z.dashes();
            c.draw_secondary_series(DashedLineSeries::new(piece, dash, gap, z.line(VERMILLION, 2.0)))?;
        }
        let zeros = solution.velocity_zeros.iter().filter(|t| t.is_finite() && xr.contains(t));
        c.draw_secondary_series(zeros.map(|&t| Circle::new((t, 0.0), z.px(4.0), GREEN.filled())))?;
        Ok(frame(&c))
    })())
}
