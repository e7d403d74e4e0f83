//! Chart 5: the structure of the optimum against the displacement (Figure 10).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{BLUE, GREEN, GREY, INK, STUCK_FILL, Sizes, Swatch, VERMILLION, blank, chart, data_error, entry, final_time, finish, finite_range, frame, legend, listing, padded, text_size};
use super::readout::{value, Readout};
use super::{ChartInfo, PlotData, PlotError, PlotFrame, PlotOptions, Source};
use crate::solution::{Region, Sweep};

pub(super) const INFO: ChartInfo = ChartInfo { name: "sweep", source: Source::Sweep, time_axis: false, ignored: false, summary, readout: Some(readout) };

pub(super) fn draw<DB: DrawingBackend>(backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
    let sweep = data.sweep("sweep")?;
    draw_sweep(backend, sweep, data.solved.map(|s| s.solution.displacement), opts)
}

/// The drawn sweep point (finite displacement and final time) nearest to the displacement `d`:
/// its `t_f`, control switches, `v_s = 0` instants and stuck intervals (labelled to read as
/// `switch 1 at t = 1.816`), with its region as the note. The x axis is the displacement, so this read-out does not say anything about time.
fn readout(data: &PlotData<'_>, opts: &PlotOptions, d: f64) -> Result<Readout, PlotError> {
    const CHART: &str = "sweep";
    let sweep = data.sweep(CHART)?;
    if d.is_nan() {
        return Err(PlotError::Readout { chart: CHART, reason: "the displacement is not a number".into() });
    }
    let drawn = || sweep.points.iter().enumerate().filter(|(_, p)| p.displacement.is_finite() && p.final_time.is_finite());
    let (lo, hi) = finite_range(drawn().map(|(_, p)| &p.displacement))
        .ok_or_else(|| data_error(CHART, "the sweep has no solved displacement"))?;
    let d = d.clamp(lo, hi);
    let (index, p) = drawn()
        .min_by(|(_, a), (_, b)| {
            let (da, db) = ((a.displacement - d).abs(), (b.displacement - d).abs());
            da.total_cmp(&db).then(a.displacement.total_cmp(&b.displacement))
        })
        .ok_or_else(|| data_error(CHART, "the sweep has no solved displacement"))?;
    let mut values = vec![value("t_f", p.final_time)];
    values.extend(p.control_switches.iter().enumerate().map(|(i, &t)| value(format!("switch {} at t", i + 1), t)));
    let v = format!("v_{} = 0 at t", opts.actuated);
    values.extend(p.velocity_zeros.iter().map(|&t| value(v.clone(), t)));
    for [a, b] in &p.stuck_intervals {
        values.push(value("stuck from t", *a));
        values.push(value("stuck to t", *b));
    }
    Ok(Readout {
        axis: "d".into(),
        x: p.displacement,
        x_text: crate::error::significant(p.displacement),
        index,
        values,
        note: Some(format!("region {}", p.region)),
    })
}

/// The displacement range, the region boundaries, failures, and the current point's region and
/// `t_f`. `Err` when the sweep has no solved displacement (as [`draw_sweep`]).
fn summary(data: &PlotData<'_>, _opts: &PlotOptions) -> Result<String, PlotError> {
    let sweep = data.sweep("sweep")?;
    let (d0, d1) = finite_range(sweep.points.iter().filter(|p| p.final_time.is_finite()).map(|p| &p.displacement))
        .ok_or_else(|| data_error("sweep", "the sweep has no solved displacement"))?;
    let mut text = format!(
        "Final time, control switches, velocity zeros and stuck intervals against the displacement d from {} to {} ({} solved displacements).",
        crate::error::human(d0),
        crate::error::human(d1),
        sweep.points.len()
    );
    if sweep.boundaries.is_empty() {
        let region = sweep.points.first().map_or("none".to_string(), |p| p.region.to_string());
        text.push_str(&format!(" The region is {region} throughout."));
    } else {
        let b: Vec<String> = sweep
            .boundaries
            .iter()
            .map(|b| format!("{} to {} at d = {}", b.from, b.to, crate::error::human(b.displacement)))
            .collect();
        text.push_str(&format!(" Region boundaries: {}.", b.join(", ")));
    }
    if !sweep.failures.is_empty() {
        text.push_str(&format!(" No manoeuvre was found at d = {}.", listing(sweep.failures.iter().copied())));
    }
    if let Some(s) = data.solved {
        let sol = &s.solution;
        text.push_str(&format!(
            " The current displacement d = {} is in region {}, with t_f = {}.",
            crate::error::human(sol.displacement),
            sol.region,
            final_time(sol.final_time)
        ));
    }
    Ok(text)
}
const REGION_FILLS: [(Region, RGBColor); 4] = [
    (Region::I, RGBColor(86, 180, 233)),
    (Region::II, RGBColor(230, 159, 0)),
    (Region::III, RGBColor(0, 158, 115)),
    (Region::IV, RGBColor(204, 121, 167)),
];

/// The displacement ranges of each region along a sweep: consecutive points of different
/// regions split at the located boundary between them, or half-way when none was located.
fn region_spans(sweep: &Sweep, order: &[usize]) -> Vec<(Region, f64, f64)> {
    let mut spans: Vec<(Region, f64, f64)> = Vec::new();
    for pair in order.windows(2) {
        let (a, b) = (&sweep.points[pair[0]], &sweep.points[pair[1]]);
        if spans.is_empty() {
            spans.push((a.region, a.displacement, a.displacement));
        }
        if a.region == b.region {
            if let Some(last) = spans.last_mut() {
                last.2 = b.displacement;
            }
            continue;
        }
        let split = sweep
            .boundaries
            .iter()
            .map(|bd| bd.displacement)
            .find(|&x| x.is_finite() && x >= a.displacement && x <= b.displacement)
            .unwrap_or(0.5 * (a.displacement + b.displacement));
        if let Some(last) = spans.last_mut() {
            last.2 = split;
        }
        spans.push((b.region, split, b.displacement));
    }
    if spans.is_empty() {
        if let Some(&i) = order.first() {
            let pt = &sweep.points[i];
            spans.push((pt.region, pt.displacement, pt.displacement));
        }
    }
    spans
}

/// Runs of consecutive points (indices into `order`) along which `count(point)` stays the same,
/// so a curve is drawn only where the structure does not change.
fn runs(order: &[usize], count: impl Fn(usize) -> usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut last = None;
    for &i in order {
        let n = count(i);
        if last == Some(n) {
            if let Some(run) = out.last_mut() {
                run.push(i);
            }
        } else {
            out.push(vec![i]);
        }
        last = Some(n);
    }
    out
}

/// Chart 5: switch times, velocity-zero times and the final time against the displacement
/// (the paper's Figure 10), the regions shaded and named, stuck intervals as grey bands and the
/// current displacement `current_d` as a vertical line. Control switches are solid, velocity
/// zeros dotted, as in the paper; a curve is broken where the number of events changes.
///
/// Returns `Err` when the sweep has no points or none with a finite displacement and final
/// time, or the backend fails.
pub fn draw_sweep<DB: DrawingBackend>(
    backend: DB,
    sweep: &Sweep,
    current_d: Option<f64>,
    opts: &PlotOptions,
) -> Result<PlotFrame, PlotError> {
    const CHART: &str = "sweep";
    let mut order: Vec<usize> = (0..sweep.points.len())
        .filter(|&i| sweep.points[i].displacement.is_finite() && sweep.points[i].final_time.is_finite())
        .collect();
    if order.is_empty() {
        return Err(data_error(CHART, "the sweep has no solved displacement"));
    }
    order.sort_by(|&a, &b| sweep.points[a].displacement.total_cmp(&sweep.points[b].displacement));
    let pts = &sweep.points;
    let (d0, d1) = finite_range(order.iter().map(|&i| &pts[i].displacement)).unwrap_or((0.0, 1.0));
    let x = if d1 > d0 { d0..d1 } else { padded(d0, d1, 0.0) };
    let t_max = finite_range(order.iter().map(|&i| &pts[i].final_time)).map(|r| r.1).unwrap_or(1.0);
    let y = 0.0..(t_max * 1.12).max(1e-9);
    let spans = region_spans(sweep, &order);
    let z = Sizes::new(opts);
    let n_switch = order.iter().map(|&i| pts[i].control_switches.len()).max().unwrap_or(0);
    let n_zero = order.iter().map(|&i| pts[i].velocity_zeros.len()).max().unwrap_or(0);
    let n_stuck = order.iter().map(|&i| pts[i].stuck_intervals.len()).max().unwrap_or(0);
    finish(CHART, (|| {
        let root = blank(backend)?;
        let rest = legend(
            &root,
            &[
                entry("final time t_f", Swatch::Line(INK, 3.0)),
                entry("control switches", Swatch::Line(BLUE, 2.0)),
                entry(format!("v_{} = 0 instants", opts.actuated), Swatch::Dotted(GREEN)),
                entry("stuck interval", Swatch::Band(STUCK_FILL, 0.45)),
                entry("current d", Swatch::Line(VERMILLION, 2.0)),
            ],
            z,
        )?;
        let mut c = chart(&rest, x, y.clone(), "displacement d", "time t", false, z)?;
        for &(region, a, b) in &spans {
            let fill = REGION_FILLS.iter().find(|(r, _)| *r == region).map(|(_, c)| *c).unwrap_or(GREY);
            c.draw_series(std::iter::once(Rectangle::new([(a, y.end), (b, y.start)], fill.mix(0.13).filled())))?;
        }
        for j in 0..n_stuck {
            for run in runs(&order, |i| pts[i].stuck_intervals.len()) {
                if pts[run[0]].stuck_intervals.len() <= j {
                    continue;
                }
                let upper = run.iter().map(|&i| (pts[i].displacement, pts[i].stuck_intervals[j][1]));
                let lower = run.iter().rev().map(|&i| (pts[i].displacement, pts[i].stuck_intervals[j][0]));
                let poly: Vec<(f64, f64)> = upper.chain(lower).filter(|p| p.1.is_finite()).collect();
                if poly.len() >= 3 {
                    c.draw_series(std::iter::once(Polygon::new(poly, STUCK_FILL.mix(0.45).filled())))?;
                } else if let [i] = run[..] {
                    let iv = pts[i].stuck_intervals[j];
                    let dd = pts[i].displacement;
                    c.draw_series(std::iter::once(PathElement::new(vec![(dd, iv[0]), (dd, iv[1])], z.line(STUCK_FILL, 3.0))))?;
                }
            }
        }
        for j in 0..n_switch {
            for run in runs(&order, |i| pts[i].control_switches.len()) {
                let line: Vec<(f64, f64)> = run
                    .iter()
                    .filter_map(|&i| pts[i].control_switches.get(j).map(|&t| (pts[i].displacement, t)))
                    .filter(|p| p.1.is_finite())
                    .collect();
                if !line.is_empty() {
                    c.draw_series(std::iter::once(PathElement::new(line, z.line(BLUE, 2.0))))?;
                }
            }
        }
        for j in 0..n_zero {
            for run in runs(&order, |i| pts[i].velocity_zeros.len()) {
                let line: Vec<(f64, f64)> = run
                    .iter()
                    .filter_map(|&i| pts[i].velocity_zeros.get(j).map(|&t| (pts[i].displacement, t)))
                    .filter(|p| p.1.is_finite())
                    .collect();
                if !line.is_empty() {
                    let (dash, gap) = z.dots();
                    c.draw_series(DashedLineSeries::new(line, dash, gap, z.line(GREEN, 2.5)))?;
                }
            }
        }
        let tf: Vec<(f64, f64)> = order.iter().map(|&i| (pts[i].displacement, pts[i].final_time)).collect();
        c.draw_series(std::iter::once(PathElement::new(tf, z.line(INK, 3.0))))?;
        let xr = c.x_range();
        let fails = sweep.failures.iter().filter(|d| d.is_finite() && xr.contains(d));
        c.draw_series(fails.map(|&dd| Cross::new((dd, y.start), z.px(4.0), VERMILLION.stroke_width(z.upx(2.0)))))?;
        if let Some(dd) = current_d.filter(|v| v.is_finite() && xr.contains(v)) {
            c.draw_series(std::iter::once(PathElement::new(vec![(dd, y.start), (dd, y.end)], z.line(VERMILLION, 2.0))))?;
            let label = format!("d = {dd:.3}");
            let right_half = dd > 0.5 * (xr.start + xr.end);
            let font = z.font(12.5).color(&VERMILLION).pos(Pos::new(HPos::Left, VPos::Top));
            let area = c.plotting_area().strip_coord_spec();
            let (w, _) = text_size(&area, &label, &font)?;
            let (pad, h) = (z.px(3.0), z.px(16.0));
            let (x0, _) = c.plotting_area().get_pixel_range();
            let line_x = c.backend_coord(&(dd, y.start)).0 - x0.start;
            let bx = if right_half { line_x - z.px(6.0) - w as i32 - 2 * pad } else { line_x + z.px(6.0) };
            let by = z.px(26.0);
            area.draw(&Rectangle::new([(bx, by), (bx + w as i32 + 2 * pad, by + h)], WHITE.mix(0.9).filled()))?;
            area.draw_text(&label, &font, (bx + pad, by + pad / 2))?;
        }
        let name_font = z.font(15.0).color(&INK).pos(Pos::new(HPos::Center, VPos::Top));
        let area = c.plotting_area().strip_coord_spec();
        let (x0, _) = c.plotting_area().get_pixel_range();
        for &(region, a, b) in &spans {
            let (pa, pb) = (c.backend_coord(&(a, y.end)).0 - x0.start, c.backend_coord(&(b, y.end)).0 - x0.start);
            if pb - pa < z.px(18.0) {
                continue;
            }
            let (w, _) = text_size(&area, region.name(), &name_font)?;
            let (mid, top, pad) = ((pa + pb) / 2, z.px(3.0), z.px(3.0));
            let half = w as i32 / 2 + pad;
            area.draw(&Rectangle::new([(mid - half, top), (mid + half, top + z.px(18.0))], WHITE.mix(0.75).filled()))?;
            area.draw_text(region.name(), &name_font, (mid, top + z.px(2.0)))?;
        }
        Ok(frame(&c))
    })())
}

/// Chart 6: the friction-ignored comparison (the paper's Figure 5, top). The frictionless

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::testdata::synthetic_sweep;

    #[test]
    fn region_spans_split_at_located_boundaries() {
        let sw = synthetic_sweep();
        let order: Vec<usize> = (0..sw.points.len()).collect();
        let spans = region_spans(&sw, &order);
        let names: Vec<Region> = spans.iter().map(|s| s.0).collect();
        assert_eq!(names, vec![Region::I, Region::II, Region::III, Region::IV]);
        assert_eq!(spans[0].2, 3.4);
        assert_eq!(spans[1].1, 3.4);
        // No located boundary between 8.5 (III) and 9.0 (IV): split half-way.
        assert_eq!(spans[2].2, 8.75);
        assert_eq!((spans[0].1, spans[3].2), (0.5, 15.0));
    }
}
