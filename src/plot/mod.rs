//! Charts of a solution, drawn with plotters on any [`DrawingBackend`].
//!
//! One file per chart, as in plotters' own examples: [`input`](draw_input),
//! [`switching`](draw_switching), [`hamiltonian`](draw_hamiltonian), [`states`](draw_states),
//! [`sweep`](draw_sweep), [`ignored`](draw_ignored) and [`sensitivity`](draw_sensitivity); what they share (palette, sizes, axes,
//! legend, headline, shading, the [`PlotFrame`] a cursor is placed with) is in `common.rs`.
//! Each `draw_*` function takes the backend by value (a canvas in the browser, an SVG string in
//! tests), the library's result types and [`PlotOptions`]. The charts know nothing about
//! sliders or the page; they return the [`PlotFrame`] of their plotting area so a caller can
//! overlay a cursor on the drawn x axis.
//!
//! The charts are also registered by name in [`CHARTS`]: [`draw`] draws one by name from a
//! [`PlotData`] and [`summary`] says in a sentence or two what it shows (the text alternative a
//! screen reader reads). A new chart is one new file with a `draw` and a `summary` function and
//! an `INFO` entry, plus its name in the `registry!` list below. A chart may also have a
//! `readout` (its [`ChartInfo::readout`]): [`readout`] gives the value of every series it shows
//! at a point of its x axis, snapped to the nearest sample, for a crosshair.
//!
//! The paper's model is unit-less (`m = 1, 2`, `k = 1`, `U = 1`), so the axes name quantities,
//! not units: `time t`, `force u`, `position x_i`. Every size (fonts, line widths, margins) is
//! multiplied by [`PlotOptions::scale`], so a canvas of `css size * devicePixelRatio` pixels
//! drawn with `scale = devicePixelRatio` looks the same, only crisper.

use plotters::prelude::DrawingBackend;
use serde::{Deserialize, Serialize};

use crate::robustness::Robustness;
use crate::solution::{Sampled, Sweep};

mod common;
mod hamiltonian;
mod ignored;
mod input;
mod readout;
mod sensitivity;
mod states;
mod sweep;
mod switching;
#[cfg(test)]
mod testdata;
#[cfg(test)]
mod tests;

pub use hamiltonian::draw_hamiltonian;
pub use ignored::draw_ignored;
pub use input::draw_input;
pub use readout::{Readout, ReadoutFn, ReadoutValue};
pub use sensitivity::draw_sensitivity;
pub use states::draw_states;
pub use sweep::draw_sweep;
pub use switching::draw_switching;

/// Why a chart could not be drawn or summarised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// The data cannot be plotted (empty, mismatched lengths, nothing finite).
    #[error("cannot draw the {chart} plot: {reason}")]
    Data { chart: &'static str, reason: String },
    /// The drawing backend failed.
    #[error("drawing the {chart} plot failed: {reason}")]
    Backend { chart: &'static str, reason: String },
    /// What the chart is drawn from is not there yet (`missing`: `a solve` or `a sweep`).
    #[error("the {chart} plot has nothing to show yet: it needs {missing}")]
    NotReady { chart: &'static str, missing: &'static str },
    /// No chart of this name is registered in [`CHARTS`].
    #[error("there is no chart called {name:?}; the charts are {}", chart_names().join(", "))]
    UnknownChart { name: String },
    /// A read-out was asked for at a position that is not one (`NaN`).
    #[error("cannot read the {chart} plot: {reason}")]
    Readout { chart: &'static str, reason: String },
    /// The chart has no read-out ([`ChartInfo::readout`] is `None`).
    #[error("the {chart} plot has no read-out")]
    NoReadout { chart: &'static str },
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

/// What the registered charts are drawn from: the last solve (a solution with its sampled
/// series) and the last sweep, either of which may be missing.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlotData<'a> {
    /// The solution with its time series and friction-ignored run (`None` before a solve).
    pub solved: Option<&'a Sampled>,
    /// A sweep over the displacement (`None` until one was computed).
    pub sweep: Option<&'a Sweep>,
    /// The robustness curves of the solution (`None` until computed).
    pub robustness: Option<&'a Robustness>,
}

impl<'a> PlotData<'a> {
    /// The solve, or [`PlotError::NotReady`] for `chart`.
    fn solved(&self, chart: &'static str) -> Result<&'a Sampled, PlotError> {
        self.solved.ok_or(PlotError::NotReady { chart, missing: "a solve" })
    }

    /// The sweep, or [`PlotError::NotReady`] for `chart`.
    fn sweep(&self, chart: &'static str) -> Result<&'a Sweep, PlotError> {
        self.sweep.ok_or(PlotError::NotReady { chart, missing: "a sweep" })
    }

    /// The robustness curves, or [`PlotError::NotReady`] for `chart`.
    fn robustness(&self, chart: &'static str) -> Result<&'a Robustness, PlotError> {
        self.robustness.ok_or(PlotError::NotReady { chart, missing: "robustness curves" })
    }
}

/// Which result a chart is drawn from, so that a page knows when to redraw it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// Redrawn after every solve.
    Solve,
    /// Redrawn when a sweep arrives (and after every solve, which moves its marker).
    Sweep,
    /// Redrawn when the robustness curves of the current solution arrive.
    Robustness,
}

/// A registered chart: its name, what it is drawn from, whether its x axis is the time (so a
/// page can place its time cursor on it), and its text summary.
#[derive(Debug, Clone, Copy)]
pub struct ChartInfo {
    /// The name a page uses for it (`data-chart="input"`).
    pub name: &'static str,
    /// What it is drawn from.
    pub source: Source,
    /// True when its x axis is the time `t` of the manoeuvre.
    pub time_axis: bool,
    /// True when it is drawn from the friction-ignored series ([`Sampled::ignored`]), which a
    /// page that samples that series only on demand must sample first.
    pub ignored: bool,
    /// What it shows, in words, for screen readers (see [`summary`]).
    pub summary: fn(&PlotData<'_>, &PlotOptions) -> Result<String, PlotError>,
    /// Its values at a point of its x axis, for a crosshair (see [`readout`]); `None` for a
    /// chart without one.
    pub readout: Option<ReadoutFn>,
}

/// Declares the registry once: [`CHARTS`] and [`draw`] list the same chart modules.
macro_rules! registry {
    ($($chart:ident),+ $(,)?) => {
        /// Every chart, in page order.
        pub const CHARTS: &[ChartInfo] = &[$($chart::INFO),+];

        /// Draws the chart called `name` from `data` on `backend`.
        ///
        /// Returns `Err` ([`PlotError::UnknownChart`]) for a name not in [`CHARTS`],
        /// [`PlotError::NotReady`] when `data` lacks what the chart is drawn from, or the
        /// chart's own error.
        pub fn draw<DB: DrawingBackend>(name: &str, backend: DB, data: &PlotData<'_>, opts: &PlotOptions) -> Result<PlotFrame, PlotError> {
            $(if name == $chart::INFO.name {
                return $chart::draw(backend, data, opts);
            })+
            Err(PlotError::UnknownChart { name: name.to_string() })
        }
    };
}

registry!(input, switching, hamiltonian, states, sweep, ignored, sensitivity);

/// The registered chart called `name`; `Err` ([`PlotError::UnknownChart`]) when there is none.
pub fn chart(name: &str) -> Result<&'static ChartInfo, PlotError> {
    CHARTS.iter().find(|c| c.name == name).ok_or_else(|| PlotError::UnknownChart { name: name.to_string() })
}

/// The names of all charts, in page order.
pub fn chart_names() -> Vec<&'static str> {
    CHARTS.iter().map(|c| c.name).collect()
}

/// A short text saying what the chart called `name` shows for `data`: the instants and values
/// a reader would take from it (switch times, `t_f` with four decimals as the page shows it,
/// the largest `|H|`, region boundaries, ...), numbers formatted for people.
///
/// Returns `Err` for an unknown name or when `data` lacks what the chart is drawn from.
pub fn summary(name: &str, data: &PlotData<'_>, opts: &PlotOptions) -> Result<String, PlotError> {
    (chart(name)?.summary)(data, opts)
}

/// What the chart called `name` shows at `x` on its x axis (the time `t`, or the displacement
/// on the sweep): every series' value at the nearest sampled point, exactly as sampled (the
/// same numbers as a CSV row), with labels as in its legend and numbers formatted for people.
/// An `x` outside the axis clamps to its first or last sample.
///
/// Returns `Err` for an unknown name, a chart without a read-out ([`PlotError::NoReadout`]),
/// when `data` lacks what the chart is drawn from, for an empty series ([`PlotError::Data`]) or
/// an `x` that is `NaN` ([`PlotError::Readout`]).
pub fn readout(name: &str, data: &PlotData<'_>, opts: &PlotOptions, x: f64) -> Result<Readout, PlotError> {
    let info = chart(name)?;
    let read = info.readout.ok_or(PlotError::NoReadout { chart: info.name })?;
    read(data, opts, x)
}
