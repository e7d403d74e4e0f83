//! What every chart shares: the palette, sizes scaled by [`PlotOptions::scale`], data helpers
//! (finite ranges, padding, polyline pieces, length checks), and the drawing helpers (legend,
//! headline, axes and grid, secondary axis, shading, vertical and horizontal lines, the plotting
//! area's [`PlotFrame`]), with the memoised text measurement a canvas needs.

use std::cell::RefCell;
use std::collections::HashMap;
use std::error::Error;
use std::ops::Range;

use plotters::chart::DualCoordChartContext;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{PlotError, PlotFrame, PlotOptions};

// Palette (Okabe-Ito, readable for colour-blind readers) and sizes.

/// What the switching-function and Hamiltonian charts say when the series has no costate
/// values (a robust profile with friction: its sign condition is checked by needle
/// variations, [`crate::needle`], and no costate is propagated).
pub(super) const NOT_PROPAGATED: &str = "not propagated (robust, with friction: needle check)";

pub(super) const BLUE: RGBColor = RGBColor(0, 114, 178);
pub(super) const ORANGE: RGBColor = RGBColor(230, 159, 0);
pub(super) const GREEN: RGBColor = RGBColor(0, 158, 115);
pub(super) const VERMILLION: RGBColor = RGBColor(213, 94, 0);
pub(super) const PURPLE: RGBColor = RGBColor(204, 121, 167);
pub(super) const SKY: RGBColor = RGBColor(86, 180, 233);
pub(super) const BROWN: RGBColor = RGBColor(140, 86, 75);
pub(super) const GREY: RGBColor = RGBColor(110, 110, 110);
pub(super) const INK: RGBColor = RGBColor(30, 30, 30);
pub(super) const MASS_COLOURS: [RGBColor; 6] = [BLUE, ORANGE, GREEN, PURPLE, SKY, BROWN];
pub(super) const STUCK_FILL: RGBColor = RGBColor(150, 150, 150);
pub(super) const STUCK_ALPHA: f64 = 0.28;

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
pub(super) type DualChart<'a, DB> =
    DualCoordChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A backend error, stringified (backends' error types differ; only the message matters).
pub(super) struct Fail(String);

impl<E: Error + Send + Sync> From<DrawingAreaErrorKind<E>> for Fail {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Fail(e.to_string())
    }
}

pub(super) type Drawn = Result<PlotFrame, Fail>;

pub(super) fn finish(chart: &'static str, drawn: Drawn) -> Result<PlotFrame, PlotError> {
    drawn.map_err(|Fail(reason)| PlotError::Backend { chart, reason })
}

pub(super) fn data_error(chart: &'static str, reason: impl Into<String>) -> PlotError {
    PlotError::Data { chart, reason: reason.into() }
}

/// Sizes in backend pixels for one scale.
#[derive(Clone, Copy)]
pub(super) struct Sizes {
    s: f64,
}

impl Sizes {
    pub(super) fn new(opts: &PlotOptions) -> Self {
        let s = if opts.scale.is_finite() { opts.scale.clamp(0.25, 8.0) } else { 1.0 };
        Self { s }
    }
    pub(super) fn px(self, v: f64) -> i32 {
        (v * self.s).round().max(1.0) as i32
    }
    pub(super) fn upx(self, v: f64) -> u32 {
        self.px(v) as u32
    }
    pub(super) fn font(self, size: f64) -> TextStyle<'static> {
        TextStyle::from((FontFamily::SansSerif, size * self.s))
    }
    pub(super) fn tick(self) -> TextStyle<'static> {
        self.font(12.0).color(&INK)
    }
    pub(super) fn desc(self) -> TextStyle<'static> {
        self.font(13.0).color(&INK)
    }
    pub(super) fn line(self, colour: RGBColor, width: f64) -> ShapeStyle {
        colour.stroke_width(self.upx(width))
    }
    /// Dash and gap lengths of a dotted line (each dot is one path on the backend, so not tiny).
    pub(super) fn dots(self) -> (i32, i32) {
        (self.px(3.0), self.px(3.5))
    }
    /// Dash and gap lengths of a dashed line.
    pub(super) fn dashes(self) -> (i32, i32) {
        (self.px(8.0), self.px(5.0))
    }
}

// ---------------------------------------------------------------------------------------------
// Data helpers.

/// Smallest and largest finite value, if any.
pub(super) fn finite_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<(f64, f64)> {
    values.into_iter().filter(|v| v.is_finite()).fold(None, |acc, &v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// `[lo, hi]` widened by `frac` of its width on both sides, never of zero width.
pub(super) fn padded(lo: f64, hi: f64, frac: f64) -> Range<f64> {
    let width = hi - lo;
    if !(width.is_finite()) || width <= f64::EPSILON * (lo.abs() + hi.abs()).max(1e-300) {
        let half = (lo.abs() * 0.1).max(0.5);
        return (lo - half)..(hi + half);
    }
    (lo - frac * width)..(hi + frac * width)
}

/// The polyline pieces of `(t[k], y[k])` between non-finite values.
pub(super) fn pieces(t: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current = Vec::new();
    for (&tk, &yk) in t.iter().zip(y) {
        if tk.is_finite() && yk.is_finite() {
            current.push((tk, yk));
        } else if !current.is_empty() {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// A time grid that is non-empty, finite, with increasing endpoints.
pub(super) fn time_range(chart: &'static str, time: &[f64]) -> Result<Range<f64>, PlotError> {
    let (t0, t1) = finite_range(time).ok_or_else(|| data_error(chart, "the time series is empty"))?;
    if t1 > t0 {
        Ok(t0..t1)
    } else {
        Ok(t0..t0 + 1.0)
    }
}

pub(super) fn check_lengths(chart: &'static str, time: &[f64], columns: &[(&str, usize)]) -> Result<(), PlotError> {
    for &(name, len) in columns {
        if len != time.len() {
            return Err(data_error(chart, format!("{name} has {len} samples but time has {}", time.len())));
        }
    }
    Ok(())
}

pub(super) fn fmt_sci(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.2e}")
    }
}

// ---------------------------------------------------------------------------------------------
// Drawing helpers.

/// What a legend entry shows next to its label.
#[derive(Clone, Copy)]
pub(super) enum Swatch {
    Line(RGBColor, f64),
    Dashed(RGBColor, f64),
    Dotted(RGBColor),
    Band(RGBColor, f64),
}

pub(super) struct Entry {
    label: String,
    swatch: Swatch,
}

pub(super) fn entry(label: impl Into<String>, swatch: Swatch) -> Entry {
    Entry { label: label.into(), swatch }
}

/// Splits off a strip at the top of `root` holding the legend (wrapped onto as many rows as
/// needed) and returns the rest.
pub(super) fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    z: Sizes,
) -> Result<DrawingArea<DB, Shift>, Fail> {
    let font = z.font(12.0).color(&INK).pos(Pos::new(HPos::Left, VPos::Center));
    let (width, _) = root.dim_in_pixel();
    let (swatch_w, gap, item_gap, row_h, left) = (z.px(22.0), z.px(5.0), z.px(16.0), z.px(19.0), z.px(10.0));
    let mut placed = Vec::with_capacity(entries.len());
    let (mut x, mut row) = (left, 0);
    for e in entries {
        let (text_w, _) = text_size(root, &e.label, &font)?;
        let w = swatch_w + gap + text_w as i32;
        if x > left && x + w > width as i32 - left {
            x = left;
            row += 1;
        }
        placed.push((x, row));
        x += w + item_gap;
    }
    let height = (row + 1) * row_h + z.px(6.0);
    let (strip, rest) = root.split_vertically(height);
    for (e, &(x, row)) in entries.iter().zip(&placed) {
        let y = z.px(4.0) + row * row_h + row_h / 2;
        let (a, b) = ((x, y), (x + swatch_w, y));
        match e.swatch {
            Swatch::Line(c, w) => strip.draw(&PathElement::new(vec![a, b], z.line(c, w)))?,
            Swatch::Dashed(c, w) => {
                strip.draw(&DashedPathElement::new(vec![a, b], z.px(6.0), z.px(3.0), z.line(c, w)))?
            }
            Swatch::Dotted(c) => strip.draw(&DashedPathElement::new(vec![a, b], z.px(3.0), z.px(2.5), z.line(c, 2.0)))?,
            Swatch::Band(c, alpha) => {
                let h = z.px(6.0);
                strip.draw(&Rectangle::new([(a.0, y - h), (b.0, y + h)], c.mix(alpha).filled()))?
            }
        }
        strip.draw_text(&e.label, &font, (x + swatch_w + gap, y))?;
    }
    Ok(rest)
}

/// A cartesian chart on `area` with labelled axes and a light grid (with `right_axis`, room
/// for a secondary axis and no mesh yet: see [`mesh`]).
pub(super) fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: Range<f64>,
    y: Range<f64>,
    x_desc: &str,
    y_desc: &str,
    right_axis: bool,
    z: Sizes,
) -> Result<Chart<'a, DB>, Fail> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(z.px(6.0))
        .margin_left(z.px(6.0))
        .margin_right(z.px(if right_axis { 6.0 } else { 16.0 }))
        .margin_bottom(z.px(4.0))
        .x_label_area_size(z.px(40.0))
        .y_label_area_size(z.px(62.0));
    if right_axis {
        builder.right_y_label_area_size(z.px(62.0));
    }
    let chart = builder.build_cartesian_2d(x, y)?;
    if !right_axis {
        let mut chart = chart;
        mesh(&mut chart, x_desc, y_desc, z)?;
        return Ok(chart);
    }
    Ok(chart)
}

/// Draws the grid, the axes and their labels. A chart with a right axis calls this after
/// `set_secondary_coord`, which takes the right label area away from the primary axes.
pub(super) fn mesh<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, x_desc: &str, y_desc: &str, z: Sizes) -> Result<(), Fail> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(z.tick())
        .axis_desc_style(z.desc())
        .x_labels(8)
        .y_labels(6)
        .set_all_tick_mark_size(z.px(4.0))
        .bold_line_style(RGBColor(200, 200, 200).mix(0.6).stroke_width(z.upx(1.0)))
        .light_line_style(TRANSPARENT)
        .axis_style(INK.stroke_width(z.upx(1.0)))
        .draw()?;
    Ok(())
}

/// About `n` round tick values in `[lo, hi]` (steps of 1, 2 or 5 times a power of ten) and the
/// number of decimals that shows them exactly.
pub(super) fn ticks(lo: f64, hi: f64, n: usize) -> (Vec<f64>, usize) {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) || n == 0 {
        return (Vec::new(), 0);
    }
    let raw = (hi - lo) / n as f64;
    let e = raw.log10().floor();
    let base = 10f64.powf(e);
    let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * base).find(|s| *s >= raw).unwrap_or(10.0 * base);
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let values = (first..=last).take(50).map(|k| k as f64 * step).map(|v| if v == 0.0 { 0.0 } else { v }).collect();
    (values, decimals.min(12))
}

/// The secondary (right) axis: its line and description from plotters, its ticks and labels
/// drawn here. plotters measures every right-axis label to align it, which on a canvas costs
/// a page layout per label; a left-anchored label needs no measuring.
pub(super) fn right_axis<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &mut DualChart<'_, DB>, desc: &str, z: Sizes) -> Result<(), Fail> {
    c.configure_secondary_axes()
        .y_desc(desc)
        .axis_desc_style(z.desc())
        .y_labels(0)
        .axis_style(INK.stroke_width(z.upx(1.0)))
        .draw()?;
    let secondary = c.borrow_secondary();
    let (y, x) = (secondary.y_range(), secondary.x_range());
    let (values, decimals) = ticks(y.start, y.end, 5);
    let (bx, by) = area.get_base_pixel();
    let font = z.tick().pos(Pos::new(HPos::Left, VPos::Center));
    for v in values {
        let (px, py) = secondary.backend_coord(&(x.end, v));
        let (px, py) = (px - bx, py - by);
        area.draw(&PathElement::new(vec![(px, py), (px + z.px(4.0), py)], INK.stroke_width(z.upx(1.0))))?;
        area.draw_text(&format!("{v:.decimals$}"), &font, (px + z.px(7.0), py))?;
    }
    Ok(())
}

pub(super) fn frame<DB: DrawingBackend>(chart: &Chart<'_, DB>) -> PlotFrame {
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let xr = chart.x_range();
    PlotFrame { left: xs.start, right: xs.end, top: ys.start, bottom: ys.end, x_min: xr.start, x_max: xr.end }
}

/// Shades `[start, end]` time intervals over the whole height of the chart.
pub(super) fn shade<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, intervals: &[[f64; 2]], colour: RGBColor, alpha: f64) -> Result<(), Fail> {
    let y = chart.y_range();
    let x = chart.x_range();
    let rects = intervals
        .iter()
        .filter(|iv| iv[0].is_finite() && iv[1].is_finite() && iv[1] >= iv[0])
        .map(|iv| Rectangle::new([(iv[0].max(x.start), y.end), (iv[1].min(x.end), y.start)], colour.mix(alpha).filled()));
    chart.draw_series(rects)?;
    Ok(())
}

/// Vertical lines at `xs` across the chart, dashed (`dots = false`) or dotted.
pub(super) fn vlines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, xs: &[f64], style: ShapeStyle, dots: bool, z: Sizes) -> Result<(), Fail> {
    let y = chart.y_range();
    let x = chart.x_range();
    let (dash, gap) = if dots { z.dots() } else { z.dashes() };
    for &t in xs.iter().filter(|t| t.is_finite() && x.contains(t)) {
        chart.draw_series(DashedLineSeries::new(vec![(t, y.start), (t, y.end)], dash, gap, style))?;
    }
    Ok(())
}

pub(super) fn hline<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, y: f64, style: ShapeStyle) -> Result<(), Fail> {
    let x = chart.x_range();
    chart.draw_series(std::iter::once(PathElement::new(vec![(x.start, y), (x.end, y)], style)))?;
    Ok(())
}

pub(super) fn lines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, t: &[f64], y: &[f64], style: ShapeStyle) -> Result<(), Fail> {
    for piece in pieces(t, y) {
        chart.draw_series(std::iter::once(PathElement::new(piece, style)))?;
    }
    Ok(())
}

/// Splits off a strip under the legend holding `items` on one line (one per line when they do
/// not fit), so the numbers a chart reports never cover its data; returns the rest.
pub(super) fn headline<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, items: &[String], z: Sizes) -> Result<DrawingArea<DB, Shift>, Fail> {
    let font = z.font(12.5).color(&INK).pos(Pos::new(HPos::Left, VPos::Top));
    let (width, _) = root.dim_in_pixel();
    let left = z.px(68.0);
    let joined = items.join("      ");
    let fits = left + text_size(root, &joined, &font)?.0 as i32 <= width as i32 - z.px(10.0);
    let lines = if fits { vec![joined] } else { items.to_vec() };
    let line_h = z.px(17.0);
    let (strip, rest) = root.split_vertically(line_h * lines.len() as i32 + z.px(4.0));
    for (i, line) in lines.iter().enumerate() {
        strip.draw_text(line, &font, (left, z.px(1.0) + i as i32 * line_h))?;
    }
    Ok(rest)
}

thread_local! {
    /// Text extents already measured, by backend type, font and text. A canvas backend measures
    /// text by laying out a DOM element, which costs a page layout per label; legends repeat on
    /// every redraw, so each is measured once.
    static TEXT_SIZES: RefCell<HashMap<TextKey, (u32, u32)>> = RefCell::new(HashMap::new());
}

/// Backend type, font size bits, font family and style, text.
type TextKey = (&'static str, u64, String, String);

/// Entries kept in [`TEXT_SIZES`] before it is cleared (keeps memory flat however long a page runs).
const TEXT_CACHE_LIMIT: usize = 512;

/// The extent of `text` in `font` on `area`'s backend, memoised. Digits are measured as `0`
/// (digits have one width in common fonts), so a headline whose numbers change with every solve
/// is still measured only once.
pub(super) fn text_size<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str, font: &TextStyle) -> Result<(u32, u32), Fail> {
    let f = &font.font;
    let face = format!("{} {}", f.get_family().as_str(), f.get_style().as_str());
    let shape: String = text.chars().map(|c| if c.is_ascii_digit() { '0' } else { c }).collect();
    let key = (std::any::type_name::<DB>(), f.get_size().to_bits(), face, shape);
    if let Some(size) = TEXT_SIZES.with(|c| c.borrow().get(&key).copied()) {
        return Ok(size);
    }
    let size = area.estimate_text_size(&key.3, font)?;
    TEXT_SIZES.with(|c| {
        let mut c = c.borrow_mut();
        if c.len() >= TEXT_CACHE_LIMIT {
            c.clear();
        }
        c.insert(key, size);
    });
    Ok(size)
}

pub(super) fn blank<DB: DrawingBackend>(backend: DB) -> Result<DrawingArea<DB, Shift>, Fail> {
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;
    Ok(root)
}

// ---------------------------------------------------------------------------------------------
// Words for the text summaries.

/// A final time as the page's readout shows it: four decimals (`5.2298`).
pub(super) fn final_time(t: f64) -> String {
    if t.is_finite() {
        format!("{t:.4}")
    } else {
        crate::error::human(t)
    }
}

/// Numbers for a sentence, formatted for people: `1.8164, 3.1498 and 4.4047`.
pub(super) fn listing(values: impl IntoIterator<Item = f64>) -> String {
    let words: Vec<String> = values.into_iter().map(crate::error::human).collect();
    match words.as_slice() {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// `at t = 1.8164 and 3.1498`, or `never` when there is no instant.
pub(super) fn at_times(times: &[f64]) -> String {
    if times.is_empty() {
        "never".into()
    } else {
        format!("at t = {}", listing(times.iter().copied()))
    }
}

/// What the pushed mass does about sticking, as a verb phrase: `is stuck from t = 2.5 to 2.9`,
/// or `never sticks`.
pub(super) fn stuck_words(intervals: &[[f64; 2]]) -> String {
    if intervals.is_empty() {
        return "never sticks".into();
    }
    let spans: Vec<String> =
        intervals.iter().map(|iv| format!("from t = {} to {}", crate::error::human(iv[0]), crate::error::human(iv[1]))).collect();
    let spans = match spans.as_slice() {
        [init @ .., last] if !init.is_empty() => format!("{} and {last}", init.join(", ")),
        _ => spans.join(""),
    };
    format!("is stuck {spans}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        assert_eq!(ticks(-1.7, 1.7, 5), (vec![-1.0, 0.0, 1.0], 0));
        assert_eq!(ticks(-0.12, 1.62, 5), (vec![0.0, 0.5, 1.0, 1.5], 1));
        assert_eq!(ticks(0.0, 0.0, 5).0, Vec::<f64>::new());
        assert_eq!(ticks(f64::NAN, 1.0, 5).0, Vec::<f64>::new());
    }
}
