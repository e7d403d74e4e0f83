//! Charts of a solution, drawn with plotters on any [`DrawingBackend`].
//!
//! One `draw_*` function per chart, each taking the backend by value (a canvas in the browser,
//! an SVG string in tests), the library's result types and [`PlotOptions`]. The charts know
//! nothing about sliders or the page; they return the [`PlotFrame`] of their plotting area so
//! a caller can overlay a cursor on the drawn x axis.
//!
//! The paper's model is unit-less (`m = 1, 2`, `k = 1`, `U = 1`), so the axes name quantities,
//! not units: `time t`, `force u`, `position x_i`. Every size (fonts, line widths, margins) is
//! multiplied by [`PlotOptions::scale`], so a canvas of `css size * devicePixelRatio` pixels
//! drawn with `scale = devicePixelRatio` looks the same, only crisper.

use std::cell::RefCell;
use std::collections::HashMap;
use std::error::Error;
use std::ops::Range;

use plotters::coord::types::RangedCoordf64;
use plotters::chart::DualCoordChartContext;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

use crate::solution::{IgnoredSeries, Region, Solution, Sweep, TimeSeries};

/// Why a chart could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// The data cannot be plotted (empty, mismatched lengths, nothing finite).
    #[error("cannot draw the {chart} plot: {reason}")]
    Data { chart: &'static str, reason: String },
    /// The drawing backend failed.
    #[error("drawing the {chart} plot failed: {reason}")]
    Backend { chart: &'static str, reason: String },
}

/// How to draw: the size factor and what to call the actuated mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlotOptions {
    /// Multiplies font sizes, line widths and margins (the device pixel ratio in a browser).
    /// Values outside `[0.25, 8]` (or not finite) are clamped into that range.
    pub scale: f64,
    /// 1-based index `s` of the actuated mass, used in labels (`v_1`).
    pub actuated: usize,
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self { scale: 1.0, actuated: 1 }
    }
}

/// Where a chart's plotting area landed, in backend pixels, and the data range of its x axis.
/// `x` maps to pixel `left + (x - x_min) / (x_max - x_min) * (right - left)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlotFrame {
    pub left: i32,
    pub right: i32,
    pub top: i32,
    pub bottom: i32,
    pub x_min: f64,
    pub x_max: f64,
}

// ---------------------------------------------------------------------------------------------
// Palette (Okabe-Ito, readable for colour-blind readers) and sizes.

const BLUE: RGBColor = RGBColor(0, 114, 178);
const ORANGE: RGBColor = RGBColor(230, 159, 0);
const GREEN: RGBColor = RGBColor(0, 158, 115);
const VERMILLION: RGBColor = RGBColor(213, 94, 0);
const PURPLE: RGBColor = RGBColor(204, 121, 167);
const SKY: RGBColor = RGBColor(86, 180, 233);
const BROWN: RGBColor = RGBColor(140, 86, 75);
const GREY: RGBColor = RGBColor(110, 110, 110);
const INK: RGBColor = RGBColor(30, 30, 30);
const MASS_COLOURS: [RGBColor; 6] = [BLUE, ORANGE, GREEN, PURPLE, SKY, BROWN];
const STUCK_FILL: RGBColor = RGBColor(150, 150, 150);
const STUCK_ALPHA: f64 = 0.28;
const REGION_FILLS: [(Region, RGBColor); 4] = [
    (Region::I, RGBColor(86, 180, 233)),
    (Region::II, RGBColor(230, 159, 0)),
    (Region::III, RGBColor(0, 158, 115)),
    (Region::IV, RGBColor(204, 121, 167)),
];

/// Half-range below which the Hamiltonian plot does not zoom in: `H` is zero up to rounding,
/// and a smaller range would make rounding noise look like a signal.
const HAMILTONIAN_FLOOR: f64 = 1.0e-9;

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
type DualChart<'a, DB> =
    DualCoordChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A backend error, stringified (backends' error types differ; only the message matters).
struct Fail(String);

impl<E: Error + Send + Sync> From<DrawingAreaErrorKind<E>> for Fail {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        Fail(e.to_string())
    }
}

type Drawn = Result<PlotFrame, Fail>;

fn finish(chart: &'static str, drawn: Drawn) -> Result<PlotFrame, PlotError> {
    drawn.map_err(|Fail(reason)| PlotError::Backend { chart, reason })
}

fn data_error(chart: &'static str, reason: impl Into<String>) -> PlotError {
    PlotError::Data { chart, reason: reason.into() }
}

/// Sizes in backend pixels for one scale.
#[derive(Clone, Copy)]
struct Sizes {
    s: f64,
}

impl Sizes {
    fn new(opts: &PlotOptions) -> Self {
        let s = if opts.scale.is_finite() { opts.scale.clamp(0.25, 8.0) } else { 1.0 };
        Self { s }
    }
    fn px(self, v: f64) -> i32 {
        (v * self.s).round().max(1.0) as i32
    }
    fn upx(self, v: f64) -> u32 {
        self.px(v) as u32
    }
    fn font(self, size: f64) -> TextStyle<'static> {
        TextStyle::from((FontFamily::SansSerif, size * self.s))
    }
    fn tick(self) -> TextStyle<'static> {
        self.font(12.0).color(&INK)
    }
    fn desc(self) -> TextStyle<'static> {
        self.font(13.0).color(&INK)
    }
    fn line(self, colour: RGBColor, width: f64) -> ShapeStyle {
        colour.stroke_width(self.upx(width))
    }
    /// Dash and gap lengths of a dotted line (each dot is one path on the backend, so not tiny).
    fn dots(self) -> (i32, i32) {
        (self.px(3.0), self.px(3.5))
    }
    /// Dash and gap lengths of a dashed line.
    fn dashes(self) -> (i32, i32) {
        (self.px(8.0), self.px(5.0))
    }
}

// ---------------------------------------------------------------------------------------------
// Data helpers.

/// Smallest and largest finite value, if any.
fn finite_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<(f64, f64)> {
    values.into_iter().filter(|v| v.is_finite()).fold(None, |acc, &v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// `[lo, hi]` widened by `frac` of its width on both sides, never of zero width.
fn padded(lo: f64, hi: f64, frac: f64) -> Range<f64> {
    let width = hi - lo;
    if !(width.is_finite()) || width <= f64::EPSILON * (lo.abs() + hi.abs()).max(1e-300) {
        let half = (lo.abs() * 0.1).max(0.5);
        return (lo - half)..(hi + half);
    }
    (lo - frac * width)..(hi + frac * width)
}

/// The polyline pieces of `(t[k], y[k])` between non-finite values.
fn pieces(t: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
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
fn time_range(chart: &'static str, time: &[f64]) -> Result<Range<f64>, PlotError> {
    let (t0, t1) = finite_range(time).ok_or_else(|| data_error(chart, "the time series is empty"))?;
    if t1 > t0 {
        Ok(t0..t1)
    } else {
        Ok(t0..t0 + 1.0)
    }
}

fn check_lengths(chart: &'static str, time: &[f64], columns: &[(&str, usize)]) -> Result<(), PlotError> {
    for &(name, len) in columns {
        if len != time.len() {
            return Err(data_error(chart, format!("{name} has {len} samples but time has {}", time.len())));
        }
    }
    Ok(())
}

fn fmt_sci(v: f64) -> String {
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
enum Swatch {
    Line(RGBColor, f64),
    Dashed(RGBColor, f64),
    Dotted(RGBColor),
    Band(RGBColor, f64),
}

struct Entry {
    label: String,
    swatch: Swatch,
}

fn entry(label: impl Into<String>, swatch: Swatch) -> Entry {
    Entry { label: label.into(), swatch }
}

/// Splits off a strip at the top of `root` holding the legend (wrapped onto as many rows as
/// needed) and returns the rest.
fn legend<DB: DrawingBackend>(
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
fn chart<'a, DB: DrawingBackend>(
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
fn mesh<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, x_desc: &str, y_desc: &str, z: Sizes) -> Result<(), Fail> {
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
fn ticks(lo: f64, hi: f64, n: usize) -> (Vec<f64>, usize) {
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
fn right_axis<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &mut DualChart<'_, DB>, desc: &str, z: Sizes) -> Result<(), Fail> {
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

fn frame<DB: DrawingBackend>(chart: &Chart<'_, DB>) -> PlotFrame {
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let xr = chart.x_range();
    PlotFrame { left: xs.start, right: xs.end, top: ys.start, bottom: ys.end, x_min: xr.start, x_max: xr.end }
}

/// Shades `[start, end]` time intervals over the whole height of the chart.
fn shade<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, intervals: &[[f64; 2]], colour: RGBColor, alpha: f64) -> Result<(), Fail> {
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
fn vlines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, xs: &[f64], style: ShapeStyle, dots: bool, z: Sizes) -> Result<(), Fail> {
    let y = chart.y_range();
    let x = chart.x_range();
    let (dash, gap) = if dots { z.dots() } else { z.dashes() };
    for &t in xs.iter().filter(|t| t.is_finite() && x.contains(t)) {
        chart.draw_series(DashedLineSeries::new(vec![(t, y.start), (t, y.end)], dash, gap, style))?;
    }
    Ok(())
}

fn hline<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, y: f64, style: ShapeStyle) -> Result<(), Fail> {
    let x = chart.x_range();
    chart.draw_series(std::iter::once(PathElement::new(vec![(x.start, y), (x.end, y)], style)))?;
    Ok(())
}

fn lines<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, t: &[f64], y: &[f64], style: ShapeStyle) -> Result<(), Fail> {
    for piece in pieces(t, y) {
        chart.draw_series(std::iter::once(PathElement::new(piece, style)))?;
    }
    Ok(())
}

/// Splits off a strip under the legend holding `items` on one line (one per line when they do
/// not fit), so the numbers a chart reports never cover its data; returns the rest.
fn headline<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, items: &[String], z: Sizes) -> Result<DrawingArea<DB, Shift>, Fail> {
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
fn text_size<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str, font: &TextStyle) -> Result<(u32, u32), Fail> {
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

fn blank<DB: DrawingBackend>(backend: DB) -> Result<DrawingArea<DB, Shift>, Fail> {
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;
    Ok(root)
}

// ---------------------------------------------------------------------------------------------
// The charts.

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
        let rest = headline(&rest, &[format!("changes sign only at the control switches: {ok}")], z)?;
        let mut c = chart(&rest, x, y, "time t", "switching function B^T λ", false, z)?;
        shade(&mut c, &solution.stuck_intervals, STUCK_FILL, STUCK_ALPHA)?;
        vlines(&mut c, &solution.control_switches, GREY.stroke_width(z.upx(1.5)), false, z)?;
        hline(&mut c, 0.0, INK.stroke_width(z.upx(1.0)))?;
        lines(&mut c, &series.time, &series.switching_function, z.line(BLUE, 2.5))?;
        Ok(frame(&c))
    })())
}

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
        let mut text = vec![format!("max |H| = {max_abs:.1e}{noise}")];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solution::{Certificate, FrictionIgnored, RegionBoundary, SweepPoint};

    fn synthetic_solution(shift: f64) -> (Solution, TimeSeries, IgnoredSeries) {
        let tf = 5.2298 + shift;
        let solution = Solution {
            displacement: 1.0,
            final_time: tf,
            control_switches: vec![1.8164, 3.1498, 4.4047],
            velocity_zeros: vec![2.1177, 3.5918],
            stuck_intervals: vec![[2.5, 2.9]],
            region: Region::I,
            residual: 1e-12,
            certificate: Certificate { switching_function_ok: true, max_abs_hamiltonian: 3e-13, ..Default::default() },
            frictionless: FrictionIgnored { final_time: 4.0, position_error: 0.21, residual_vibration: 0.08, ..Default::default() },
            ..Default::default()
        };
        let n = 200;
        let time: Vec<f64> = (0..n).map(|k| tf * k as f64 / (n - 1) as f64).collect();
        let input: Vec<f64> = time.iter().map(|t| if (t * 1.3 + shift).sin() > 0.0 { 1.0 } else { -1.0 }).collect();
        let net: Vec<f64> = input.iter().map(|u| u - 0.4).collect();
        let series = TimeSeries {
            switching_function: time.iter().map(|t| (t * 1.2).cos()).collect(),
            hamiltonian: time.iter().map(|t| 1e-13 * (t * 7.0).sin()).collect(),
            positions: vec![time.iter().map(|t| t / tf).collect(), time.iter().map(|t| (t / tf).powi(2)).collect()],
            velocities: vec![time.iter().map(|t| (t * 2.0).sin() + shift).collect(), time.iter().map(|t| t.cos()).collect()],
            time: time.clone(),
            input,
            net_input: net,
        };
        let it: Vec<f64> = (0..n).map(|k| 8.0 * k as f64 / (n - 1) as f64).collect();
        let ignored = IgnoredSeries {
            input: it.iter().map(|t| if *t < 4.0 { (t * 2.0).sin().signum() } else { 0.0 }).collect(),
            positions: vec![it.iter().map(|t| (t / 4.0).min(1.0) * 0.8).collect(), it.iter().map(|t| (t / 4.0).min(1.0) + 0.1 * t.sin()).collect()],
            velocities: vec![vec![0.0; n], vec![0.0; n]],
            time: it,
            final_time: 4.0,
        };
        (solution, series, ignored)
    }

    fn synthetic_sweep() -> Sweep {
        let points = (1..=30)
            .map(|k| {
                let d = 0.5 * k as f64;
                let region = match d {
                    d if d < 3.4 => Region::I,
                    d if d < 6.0 => Region::II,
                    d if d < 9.0 => Region::III,
                    _ => Region::IV,
                };
                let tf = 2.0 * d.sqrt() + 3.0;
                let (velocity_zeros, stuck_intervals) = match region {
                    Region::I => (vec![0.4 * tf, 0.7 * tf], vec![]),
                    Region::II => (vec![0.45 * tf], vec![[0.6 * tf, 0.66 * tf]]),
                    Region::III => (vec![], vec![[0.6 * tf, 0.64 * tf]]),
                    Region::IV => (vec![], vec![]),
                };
                SweepPoint {
                    displacement: d,
                    final_time: tf,
                    region,
                    control_switches: vec![0.35 * tf, 0.6 * tf, 0.85 * tf],
                    velocity_zeros,
                    stuck_intervals,
                }
            })
            .collect();
        Sweep {
            points,
            boundaries: vec![
                RegionBoundary { displacement: 3.4, from: Region::I, to: Region::II },
                RegionBoundary { displacement: 6.1, from: Region::II, to: Region::III },
            ],
            failures: vec![14.2],
        }
    }

    /// Draws into an SVG string of 640 x 320 pixels.
    fn svg(draw: impl FnOnce(SVGBackend) -> Result<PlotFrame, PlotError>) -> (String, PlotFrame) {
        let mut out = String::new();
        let frame = draw(SVGBackend::with_string(&mut out, (640, 320))).expect("draws");
        (out, frame)
    }

    /// The contents of the SVG's `<text>` elements, trimmed.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text").skip(1).filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string())).collect()
    }

    /// Asserts that every label is the whole text of some `<text>` element, or part of one.
    fn has_labels(svg: &str, labels: &[&str]) {
        assert!(svg.starts_with("<svg"), "not an SVG");
        let texts = texts(svg);
        for l in labels {
            let escaped = l.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
            assert!(texts.iter().any(|t| t.contains(&escaped)), "missing label {l:?} in {texts:?}");
        }
    }

    #[test]
    fn input_chart_has_axis_labels_legend_and_frame() {
        let (sol, ser, _) = synthetic_solution(0.0);
        let (out, frame) = svg(|b| draw_input(b, &sol, &ser, &PlotOptions::default()));
        has_labels(&out, &["time t", "force: u, u_net", "u (actual input)", "control switch", "v_1 = 0"]);
        assert!(frame.left > 0 && frame.right > frame.left && frame.right <= 640);
        assert!(frame.top > 0 && frame.bottom > frame.top && frame.bottom <= 320);
        assert_eq!((frame.x_min, frame.x_max), (0.0, sol.final_time));
    }

    #[test]
    fn every_chart_draws_with_axis_labels() {
        let (sol, ser, ign) = synthetic_solution(0.0);
        let o = PlotOptions::default();
        has_labels(&svg(|b| draw_switching(b, &sol, &ser, &o)).0, &["time t", "switching function B^T λ", "zero line"]);
        has_labels(&svg(|b| draw_hamiltonian(b, &sol, &ser, &o)).0, &["time t", "H  [units of 1e-9]", "max |H| = 1.0e-13 (zero to rounding)"]);
        has_labels(&svg(|b| draw_states(b, &sol, &ser, &o)).0, &["time t", "position x_i", "velocity v_1", "x_2", "target d"]);
        has_labels(
            &svg(|b| draw_sweep(b, &synthetic_sweep(), Some(1.0), &o)).0,
            &["displacement d", "time t", "final time t_f", "d = 1.000"],
        );
        let sweep_texts = texts(&svg(|b| draw_sweep(b, &synthetic_sweep(), Some(1.0), &o)).0);
        for name in ["I", "II", "III", "IV"] {
            assert!(sweep_texts.iter().any(|t| t == name), "region {name} is named");
        }
        has_labels(
            &svg(|b| draw_ignored(b, &sol, &ign, &o)).0,
            &["time t", "position x_i", "force u", "final error max|x_i(t_f) - d| = 0.2100", "residual vibration amplitude = 0.0800"],
        );
    }

    #[test]
    fn different_data_gives_different_output() {
        let o = PlotOptions::default();
        let (a, sa, ia) = synthetic_solution(0.0);
        let (b, sb, ib) = synthetic_solution(0.7);
        assert_ne!(svg(|bk| draw_input(bk, &a, &sa, &o)).0, svg(|bk| draw_input(bk, &b, &sb, &o)).0);
        assert_ne!(svg(|bk| draw_switching(bk, &a, &sa, &o)).0, svg(|bk| draw_switching(bk, &b, &sb, &o)).0);
        assert_ne!(svg(|bk| draw_states(bk, &a, &sa, &o)).0, svg(|bk| draw_states(bk, &b, &sb, &o)).0);
        let mut ib2 = ib.clone();
        ib2.positions[1][150] += 0.3;
        assert_ne!(svg(|bk| draw_ignored(bk, &a, &ia, &o)).0, svg(|bk| draw_ignored(bk, &b, &ib2, &o)).0);
        let sw = synthetic_sweep();
        assert_ne!(svg(|bk| draw_sweep(bk, &sw, Some(1.0), &o)).0, svg(|bk| draw_sweep(bk, &sw, Some(7.0), &o)).0);
        let mut sb2 = sb.clone();
        sb2.hamiltonian = sb.time.iter().map(|t| 0.2 * t.sin()).collect();
        let (h1, h2) = (svg(|bk| draw_hamiltonian(bk, &b, &sb, &o)).0, svg(|bk| draw_hamiltonian(bk, &b, &sb2, &o)).0);
        assert_ne!(h1, h2);
        assert!(h2.contains("Hamiltonian H"), "a large H is plotted unscaled");
    }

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

    #[test]
    fn scale_enlarges_fonts() {
        let (sol, ser, _) = synthetic_solution(0.0);
        let mut big = String::new();
        let frame = draw_input(SVGBackend::with_string(&mut big, (1280, 640)), &sol, &ser, &PlotOptions { scale: 2.0, actuated: 1 }).unwrap();
        let (small_svg, small) = svg(|b| draw_input(b, &sol, &ser, &PlotOptions::default()));
        let first_font = |svg: &str| -> f64 {
            let at = svg.find("font-size=\"").expect("has text") + "font-size=\"".len();
            svg[at..].split('"').next().unwrap().parse().unwrap()
        };
        assert!((first_font(&big) / first_font(&small_svg) - 2.0).abs() < 1e-9, "fonts scale by 2");
        assert!((frame.left - 2 * small.left).abs() <= 2, "margins scale too: {} vs {}", frame.left, small.left);
    }

    #[test]
    fn rejects_empty_and_mismatched_series() {
        let (sol, mut ser, _) = synthetic_solution(0.0);
        let o = PlotOptions::default();
        ser.net_input.pop();
        let mut out = String::new();
        let err = draw_input(SVGBackend::with_string(&mut out, (100, 100)), &sol, &ser, &o).unwrap_err();
        assert!(matches!(err, PlotError::Data { chart: "input", .. }), "{err}");
        let empty = TimeSeries::default();
        let err = draw_switching(SVGBackend::with_string(&mut out, (100, 100)), &sol, &empty, &o).unwrap_err();
        assert!(err.to_string().contains("empty"), "{err}");
        let err = draw_sweep(SVGBackend::with_string(&mut out, (100, 100)), &Sweep::default(), None, &o).unwrap_err();
        assert!(matches!(err, PlotError::Data { chart: "sweep", .. }));
    }

    #[test]
    fn survives_non_finite_values_and_tiny_canvases() {
        let (sol, mut ser, ign) = synthetic_solution(0.0);
        ser.input[10] = f64::NAN;
        ser.hamiltonian[3] = f64::INFINITY;
        ser.positions[0][5] = f64::NAN;
        let o = PlotOptions { scale: f64::NAN, actuated: 9 };
        for size in [(640, 320), (30, 20), (1, 1)] {
            let mut out = String::new();
            let _ = draw_input(SVGBackend::with_string(&mut out, size), &sol, &ser, &o);
            let _ = draw_hamiltonian(SVGBackend::with_string(&mut out, size), &sol, &ser, &o);
            let _ = draw_states(SVGBackend::with_string(&mut out, size), &sol, &ser, &o);
            let _ = draw_ignored(SVGBackend::with_string(&mut out, size), &sol, &ign, &o);
            let _ = draw_sweep(SVGBackend::with_string(&mut out, size), &synthetic_sweep(), Some(f64::NAN), &o);
        }
    }

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        assert_eq!(ticks(-1.7, 1.7, 5), (vec![-1.0, 0.0, 1.0], 0));
        assert_eq!(ticks(-0.12, 1.62, 5), (vec![0.0, 0.5, 1.0, 1.5], 1));
        assert_eq!(ticks(0.0, 0.0, 5).0, Vec::<f64>::new());
        assert_eq!(ticks(f64::NAN, 1.0, 5).0, Vec::<f64>::new());
    }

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
