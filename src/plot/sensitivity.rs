//! Chart 7: robustness curves, how fragile the optimal input is when the real plant differs
//! from the model ([`crate::robustness`]).

use plotters::prelude::*;

use super::common::{blank, chart, data_error, entry, final_time, finish, finite_range, fmt_sci, frame, headline, legend, padded, vlines, Sizes, Swatch, BLUE, GREY, VERMILLION};
use super::{ChartInfo, PlotData, PlotError, PlotFrame, PlotOptions, Source};
use crate::error::human;
use crate::robustness::{Robustness, RobustnessCurve};

pub(super) const INFO: ChartInfo = ChartInfo { name: "sensitivity", source: Source::Robustness, time_axis: false, ignored: false, summary, readout: None };

/// Half-width of the band of ratios the headline and the summary report (`1 ± 0.1`).
const BAND: f64 = 0.1;

pub(super) fn draw<DB: DrawingBackend>(backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    draw_sensitivity(backend, data.robustness("sensitivity")?, opts)
}

/// The largest residual vibration and position error over ratios within `1 ± BAND`.
fn worst_near_model(c: &RobustnessCurve) -> (f64, f64) {
    c.points
        .iter()
        .filter(|p| (p.ratio - 1.0).abs() <= BAND + 1e-12)
        .fold((0.0f64, 0.0f64), |(v, e), p| (v.max(p.residual_vibration), e.max(p.position_error)))
}

/// What a 10% modelling error of each parameter costs, and at the ends of the range.
fn summary(data: &PlotData<'_>, _opts: &PlotOptions) -> Result<String, PlotError> {
    let r = data.robustness("sensitivity")?;
    let (sv, se) = worst_near_model(&r.stiffness);
    let (fv, fe) = worst_near_model(&r.friction);
    let range = |c: &RobustnessCurve| match (c.points.first(), c.points.last()) {
        (Some(a), Some(b)) => format!("{} to {}", human(a.ratio), human(b.ratio)),
        _ => "no".into(),
    };
    let plain = match &r.plain {
        Some(p) => {
            let (pv, pe) = worst_near_model(&p.stiffness);
            format!(
                " {}. The plain time-optimal input leaves, with the stiffness within 10%, a vibration of up to {} and a position error of up to {}.",
                price(r.final_time, p.final_time),
                human(pv),
                human(pe)
            )
        }
        None => String::new(),
    };
    Ok(format!(
        "Robustness of the {kind}input (t_f = {tf}), held fixed, on real plants whose springs or friction are {range} times the model's. \
         With the stiffness within 10% of the model it leaves a residual vibration of up to {sv} and a position error of up to {se}; \
         with the friction within 10%, a vibration of up to {fv} and a position error of up to {fe}.",
        tf = final_time(r.final_time),
        range = range(&r.stiffness),
        sv = human(sv),
        se = human(se),
        fv = human(fv),
        fe = human(fe),
        kind = if r.plain.is_some() { "robust " } else { "optimal " },
    ) + &plain)
}

/// `robust: t_f = X, plain Y (+Z%)`.
fn price(robust: f64, plain: f64) -> String {
    format!("robust: t_f = {}, plain {} (+{:.1}%)", human(robust), human(plain), 100.0 * (robust / plain - 1.0))
}

/// Chart 7: residual vibration amplitude (solid) and final position error (dotted) against
/// the ratio real / model of the stiffness (blue) and of the friction (vermillion), with the
/// model (ratio 1) marked (dashed), and the worst values within 10% of the model written above.
/// For a robust profile (`robustness.plain`) the plain profile's curves are drawn thin in the
/// same colours and the price in `t_f` heads the chart (`robust: t_f = X, plain Y (+Z%)`).
///
/// Returns `Err` when a curve is empty, the curves have no finite value, or the backend fails.
pub fn draw_sensitivity<DB: DrawingBackend>(backend: DB, robustness: &Robustness, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    const CHART: &str = "sensitivity";
    let mut curves = vec![&robustness.stiffness, &robustness.friction];
    if let Some(p) = &robustness.plain {
        curves.extend([&p.stiffness, &p.friction]);
    }
    if curves.iter().any(|c| c.points.is_empty()) {
        return Err(data_error(CHART, "a robustness curve has no points"));
    }
    let (x0, x1) = finite_range(curves.iter().flat_map(|c| c.points.iter().map(|p| &p.ratio)))
        .ok_or_else(|| data_error(CHART, "no finite ratio"))?;
    let x = if x1 > x0 { x0..x1 } else { (x0 - 0.5)..(x0 + 0.5) };
    let values: Vec<f64> = curves.iter().flat_map(|c| c.points.iter().flat_map(|p| [p.residual_vibration, p.position_error])).collect();
    let (_, hi) = finite_range(&values).ok_or_else(|| data_error(CHART, "no finite value"))?;
    let y = padded(0.0, if hi > 0.0 { hi } else { 1.0 }, 0.06);
    let z = Sizes::new(opts);
    let (sv, se) = worst_near_model(&robustness.stiffness);
    let (fv, fe) = worst_near_model(&robustness.friction);
    let mut text = vec![
        format!("stiffness ±10%: vibration ≤ {}, error ≤ {}", fmt_sci(sv), fmt_sci(se)),
        format!("friction ±10%: vibration ≤ {}, error ≤ {}", fmt_sci(fv), fmt_sci(fe)),
    ];
    let mut entries = vec![
        entry("stiffness: residual vibration", Swatch::Line(BLUE, 2.5)),
        entry("stiffness: position error", Swatch::Dotted(BLUE)),
        entry("friction: residual vibration", Swatch::Line(VERMILLION, 2.5)),
        entry("friction: position error", Swatch::Dotted(VERMILLION)),
    ];
    if let Some(p) = &robustness.plain {
        let (pv, _) = worst_near_model(&p.stiffness);
        text.insert(0, price(robustness.final_time, p.final_time));
        text[1] = format!("{} (plain: vibration ≤ {})", text[1], fmt_sci(pv));
        entries.push(entry("plain profile (thin): stiffness", Swatch::Line(BLUE, 1.0)));
        entries.push(entry("plain profile (thin): friction", Swatch::Line(VERMILLION, 1.0)));
    }
    entries.push(entry("the model (ratio 1)", Swatch::Dashed(GREY, 1.5)));
    finish(CHART, (|| {
        let root = blank(backend)?;
        let rest = legend(&root, &entries, z)?;
        let rest = headline(&rest, &text, z)?;
        let mut c = chart(&rest, x, y, "real / model (stiffness or friction)", "vibration amplitude, position error", false, z)?;
        vlines(&mut c, &[1.0], GREY.stroke_width(z.upx(1.5)), false, z)?;
        let (dot, gap) = z.dots();
        if let Some(p) = &robustness.plain {
            for (curve, colour) in [(&p.stiffness, BLUE), (&p.friction, VERMILLION)] {
                let vib: Vec<(f64, f64)> = curve.points.iter().filter(|p| p.residual_vibration.is_finite()).map(|p| (p.ratio, p.residual_vibration)).collect();
                let err: Vec<(f64, f64)> = curve.points.iter().filter(|p| p.position_error.is_finite()).map(|p| (p.ratio, p.position_error)).collect();
                c.draw_series(std::iter::once(PathElement::new(vib, z.line(colour, 1.0))))?;
                c.draw_series(DashedLineSeries::new(err, dot, gap, z.line(colour, 1.0)))?;
            }
        }
        for (curve, colour) in [(&robustness.stiffness, BLUE), (&robustness.friction, VERMILLION)] {
            let vib: Vec<(f64, f64)> = curve.points.iter().filter(|p| p.residual_vibration.is_finite()).map(|p| (p.ratio, p.residual_vibration)).collect();
            let err: Vec<(f64, f64)> = curve.points.iter().filter(|p| p.position_error.is_finite()).map(|p| (p.ratio, p.position_error)).collect();
            c.draw_series(std::iter::once(PathElement::new(vib, z.line(colour, 2.5))))?;
            c.draw_series(DashedLineSeries::new(err, dot, gap, z.line(colour, 2.5)))?;
        }
        Ok(frame(&c))
    })())
}
