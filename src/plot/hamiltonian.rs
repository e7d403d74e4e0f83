//! Chart 3: the Hamiltonian `H(t)` on an honest scale.

use plotters::prelude::*;

use super::common::{BLUE, GREY, INK, NOT_PROPAGATED, STUCK_ALPHA, STUCK_FILL, Sizes, Swatch, blank, chart, check_lengths, entry, final_time, finish, frame, headline, hline, legend, lines, shade, time_range, vlines};
use super::readout::{nearest, value, Readout};
use super::{ChartInfo, PlotData, PlotError, PlotFrame, PlotOptions, Source};
use crate::solution::{Solution, TimeSeries};

pub(super) const INFO: ChartInfo = ChartInfo { name: "hamiltonian", source: Source::Solve, time_axis: true, ignored: false, summary, readout: Some(readout) };

pub(super) fn draw<DB: DrawingBackend>(backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    let s = data.solved("Hamiltonian")?;
    draw_hamiltonian(backend, &s.solution, &s.series, opts)
}

/// `H` at the sample nearest to `t`, unscaled (the axis may be in units of a power of ten).
fn readout(data: &PlotData<'_>, _opts: &PlotOptions, t: f64) -> Result<Readout, PlotError> {
    const CHART: &str = "Hamiltonian";
    let s = &data.solved(CHART)?.series;
    check_lengths(CHART, &s.time, &[("hamiltonian", s.hamiltonian.len())])?;
    let k = nearest(CHART, &s.time, t)?;
    Ok(Readout::at_time(&s.time, k, vec![value("H", s.hamiltonian[k])]))
}

/// The largest `|H|` on the plotted samples and whether it is rounding noise, and `t_f`.
fn summary(data: &PlotData<'_>, _opts: &PlotOptions) -> Result<String, PlotError> {
    let s = data.solved("Hamiltonian")?;
    if !s.series.hamiltonian.iter().any(|h| h.is_finite()) {
        return Ok(format!("No Hamiltonian is drawn: {NOT_PROPAGATED}."));
    }
    let max_abs = s.series.hamiltonian.iter().filter(|h| h.is_finite()).fold(0.0f64, |m, h| m.max(h.abs()));
    let noise = if max_abs <= HAMILTONIAN_FLOOR { ", zero to rounding" } else { "" };
    Ok(format!(
        "The Hamiltonian H from t = 0 to t_f = {tf}, which stays 0 along a time-optimal manoeuvre: the largest |H| is {h}{noise}.",
        tf = final_time(s.solution.final_time),
        h = crate::error::human(max_abs),
    ))
}
/// Half-range below which the Hamiltonian plot does not zoom in: `H` is zero up to rounding,
/// and a smaller range would make rounding noise look like a signal.
const HAMILTONIAN_FLOOR: f64 = 1.0e-9;

/// A "nice" half-range `>= r` of the form `{1, 2, 5} * 10^e`, and `e`.
fn nice_half_range(r: f64) -> (f64, i32) {
    let e = r.log10().floor() as i32;
    let base = 10f64.powi(e);
    let m = [1.0, 2.0, 5.0, 10.0].into_iter().find(|m| m * base >= r * (1.0 - 1e-12)).unwrap_or(10.0);
    (m * base, e)
}

/// The y half-range and the power of ten the axis is labelled in, for a largest `|H|`:
/// at least [`HAMILTONIAN_FLOOR`], so rounding noise stays flat on an honest scale.
fn hamiltonian_scale(max_abs: f64) -> (f64, i32) {
    let r = if max_abs.is_finite() { (1.1 * max_abs).max(HAMILTONIAN_FLOOR) } else { HAMILTONIAN_FLOOR };
    let (half, e) = nice_half_range(r);
    let unit_exp = if (-2..3).contains(&e) { 0 } else { e };
    (half, unit_exp)
}

/// Chart 3: the Hamiltonian `H(t)` (eq. (36)), which is 0 along an optimal trajectory.
///
/// The scale is honest: the y axis is symmetric about 0 with a half-range of at least `1e-9`
/// (so `1e-13` rounding noise is a flat line, not a wiggle), the axis label states the power
/// of ten the ticks are in, and a line above the chart gives `max |H|`.
///
/// Returns `Err` when the series is empty or its columns differ in length, or the backend fails.
pub fn draw_hamiltonian<DB: DrawingBackend>(
    backend: DB,
    solution: &Solution,
    series: &TimeSeries,
    opts: &PlotOptions,
) -> Result<PlotFrame, PlotError> {
    const CHART: &str = "Hamiltonian";
    check_lengths(CHART, &series.time, &[("hamiltonian", series.hamiltonian.len())])?;
    let x = time_range(CHART, &series.time)?;
    let max_abs = series.hamiltonian.iter().filter(|h| h.is_finite()).fold(0.0f64, |m, h| m.max(h.abs()));
    let (half, unit_exp) = hamiltonian_scale(max_abs);
    let unit = 10f64.powi(unit_exp);
    let y_desc = if unit_exp == 0 { "Hamiltonian H".to_string() } else { format!("H  [units of 1e{unit_exp}]") };
    let scaled: Vec<f64> = series.hamiltonian.iter().map(|h| h / unit).collect();
    let y = (-half / unit)..(half / unit);
    let z = Sizes::new(opts);
    let noise = if max_abs <= HAMILTONIAN_FLOOR { " (zero to rounding)" } else { "" };
    let certificate = solution.certificate.max_abs_hamiltonian;
    finish(CHART, (|| {
        let root = blank(backend)?;
        let rest = legend(
            &root,
            &[
                entry("H(t)", Swatch::Line(BLUE, 2.5)),
                entry("H = 0", Swatch::Line(INK, 1.0)),
                entry("control switch", Swatch::Dashed(GREY, 1.5)),
                entry("stuck", Swatch::Band(STUCK_FILL, STUCK_ALPHA)),
            ],
            z,
        )?;
        let mut text = if series.hamiltonian.iter().any(|h| h.is_finite()) { vec![format!("max |H| = {max_abs:.1e}{noise}")] } else { vec![NOT_PROPAGATED.to_string()] };
        if certificate.is_finite() && certificate != max_abs {
            text.push(format!("certificate: max |H| = {certificate:.1e}"));
        }
        let rest = headline(&rest, &text, z)?;
        let mut c = chart(&rest, x, y, "time t", &y_desc, false, z)?;
        shade(&mut c, &solution.stuck_intervals, STUCK_FILL, STUCK_ALPHA)?;
        vlines(&mut c, &solution.control_switches, GREY.stroke_width(z.upx(1.5)), false, z)?;
        hline(&mut c, 0.0, INK.stroke_width(z.upx(1.0)))?;
        lines(&mut c, &series.time, &scaled, z.line(BLUE, 2.5))?;
        Ok(frame(&c))
    })())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hamiltonian_scale_never_zooms_below_the_floor() {
        // Rounding noise of 1e-13 is shown on a +-1e-9 axis, labelled in units of 1e-9.
        assert_eq!(hamiltonian_scale(1e-13), (1e-9, -9));
        assert_eq!(hamiltonian_scale(0.0), (1e-9, -9));
        assert_eq!(hamiltonian_scale(f64::NAN), (1e-9, -9));
        // A real violation keeps its magnitude: 3e-6 -> +-5e-6 in units of 1e-6.
        let (half, e) = hamiltonian_scale(3e-6);
        assert!((half - 5e-6).abs() < 1e-18 && e == -6);
        // Ordinary magnitudes are not rescaled.
        let (half, e) = hamiltonian_scale(0.3);
        assert!((half - 0.5).abs() < 1e-15 && e == 0);
    }
}
