//! The WebAssembly boundary: the only module that touches wasm-bindgen, web-sys,
//! plotters-canvas and serde-wasm-bindgen.
//!
//! Parameters arrive as a plain JS object `{masses, stiffness, damping, actuated, friction,
//! u_max, displacement, samples}` (missing fields take the paper's benchmark, `displacement`
//! 1 and `samples` 400). Results leave as plain JS objects (serde structs via
//! `Serializer::json_compatible()`, so maps become objects; sampled series as `Float64Array`
//! columns, which cost one copy instead of one JS value per number). Every error becomes a
//! `JsError` whose message names the parameter or says why the solve failed. Nothing here
//! panics on user input.

use plotters_canvas::CanvasBackend;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::HtmlCanvasElement;

use crate::plot::{self, PlotFrame, PlotOptions};
use crate::{transfer_function, IgnoredSeries, Problem, Solution, Sweep, System, TimeSeries};

/// Default number of samples of the time series.
const DEFAULT_SAMPLES: usize = 400;
/// Accepted range of `samples`.
const SAMPLES_RANGE: (usize, usize) = (2, 20_000);

/// Installs the panic hook, so a bug shows as a readable console message instead of
/// `unreachable executed`.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate version, e.g. `"0.1.0"`.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

// ---------------------------------------------------------------------------------------------
// Parameters in, results out.

/// What the page asks for: the problem and how finely to sample it.
struct Request {
    problem: Problem,
    samples: usize,
}

fn invalid(name: &str, why: impl std::fmt::Display) -> JsError {
    JsError::new(&format!("invalid parameter `{name}`: {why}"))
}

/// `params[name]`, or `None` when it is missing, `null` or `undefined`.
fn get(params: &JsValue, name: &str) -> Result<Option<JsValue>, JsError> {
    let value = js_sys::Reflect::get(params, &JsValue::from_str(name)).map_err(|_| invalid(name, "cannot be read"))?;
    Ok(if value.is_null() || value.is_undefined() { None } else { Some(value) })
}

/// `params[name]` as a number (`NaN` passes, for the model to reject with its reason).
fn number(params: &JsValue, name: &str) -> Result<Option<f64>, JsError> {
    get(params, name)?
        .map(|v| v.as_f64().ok_or_else(|| invalid(name, format!("must be a number, got {}", describe(&v)))))
        .transpose()
}

/// `params[name]` as a list of numbers (an array or a `Float64Array`).
fn numbers(params: &JsValue, name: &str) -> Result<Option<Vec<f64>>, JsError> {
    let Some(v) = get(params, name)? else { return Ok(None) };
    if let Some(t) = v.dyn_ref::<js_sys::Float64Array>() {
        return Ok(Some(t.to_vec()));
    }
    let array = v
        .dyn_ref::<js_sys::Array>()
        .ok_or_else(|| invalid(name, format!("must be a list of numbers, got {}", describe(&v))))?;
    array
        .iter()
        .map(|x| x.as_f64().ok_or_else(|| invalid(name, format!("must be a list of numbers, got an element {}", describe(&x)))))
        .collect::<Result<Vec<f64>, JsError>>()
        .map(Some)
}

/// A short description of a rejected value: the text itself, or its JS type.
fn describe(v: &JsValue) -> String {
    match v.as_string() {
        Some(s) => format!("the text {s:?}"),
        None => format!("a value of type {}", v.js_typeof().as_string().unwrap_or_default()),
    }
}

/// `previous.solution` deserialised, for a warm start.
fn previous_solution(previous: &JsValue) -> Result<Option<Solution>, JsError> {
    get(previous, "solution")?.map(|v| serde_wasm_bindgen::from_value(v).map_err(|e| invalid("previous", e))).transpose()
}

impl Request {
    /// Reads `params` field by field (no serde pass: this runs on every slider step); a
    /// malformed field is reported by its name.
    fn from_js(params: &JsValue) -> Result<Self, JsError> {
        let mut request = Request { problem: Problem::default(), samples: DEFAULT_SAMPLES };
        if params.is_null() || params.is_undefined() {
            return Ok(request);
        }
        if !params.is_object() {
            return Err(invalid("params", "must be an object"));
        }
        let s = &mut request.problem.system;
        if let Some(v) = numbers(params, "masses")? {
            s.masses = v;
        }
        if let Some(v) = numbers(params, "stiffness")? {
            s.stiffness = v;
        }
        if let Some(v) = numbers(params, "damping")? {
            s.damping = v;
        }
        if let Some(v) = number(params, "actuated")? {
            if v.fract() != 0.0 || !(1.0..=1.0e6).contains(&v) {
                return Err(invalid("actuated", format!("must be a mass number 1, 2, ..., got {v}")));
            }
            s.actuated = v as usize;
        }
        if let Some(v) = number(params, "friction")? {
            s.friction = v;
        }
        if let Some(v) = number(params, "u_max")? {
            s.u_max = v;
        }
        if let Some(v) = number(params, "displacement")? {
            request.problem.displacement = v;
        }
        if let Some(v) = number(params, "samples")? {
            let (lo, hi) = SAMPLES_RANGE;
            if v.fract() != 0.0 || !(lo as f64..=hi as f64).contains(&v) {
                return Err(invalid("samples", format!("must be a whole number in [{lo}, {hi}], got {v}")));
            }
            request.samples = v as usize;
        }
        Ok(request)
    }

    fn system(&self) -> Result<System, JsError> {
        System::new(self.problem.system.clone()).map_err(to_js)
    }
}

fn to_js(err: impl std::fmt::Display) -> JsError {
    JsError::new(&err.to_string())
}

fn to_value<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsError> {
    value.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(to_js)
}

fn set(obj: &js_sys::Object, key: &str, value: &JsValue) -> Result<(), JsError> {
    js_sys::Reflect::set(obj, &JsValue::from_str(key), value).map(|_| ()).map_err(|_| JsError::new("cannot build the result object"))
}

/// A column of samples as a `Float64Array` (one copy out of wasm memory; serialising each
/// number into a JS array costs several milliseconds per solve).
fn column(values: &[f64]) -> JsValue {
    js_sys::Float64Array::from(values).into()
}

/// One column per mass, as an array of `Float64Array`s.
fn per_mass(rows: &[Vec<f64>]) -> JsValue {
    rows.iter().map(|r| column(r)).collect::<js_sys::Array>().into()
}

/// A [`TimeSeries`] as `{time, input, net_input, switching_function, hamiltonian, positions,
/// velocities}` with `Float64Array` columns.
fn series_to_js(s: &TimeSeries) -> Result<JsValue, JsError> {
    let o = js_sys::Object::new();
    set(&o, "time", &column(&s.time))?;
    set(&o, "input", &column(&s.input))?;
    set(&o, "net_input", &column(&s.net_input))?;
    set(&o, "switching_function", &column(&s.switching_function))?;
    set(&o, "hamiltonian", &column(&s.hamiltonian))?;
    set(&o, "positions", &per_mass(&s.positions))?;
    set(&o, "velocities", &per_mass(&s.velocities))?;
    Ok(o.into())
}

/// An [`IgnoredSeries`] as `{time, input, positions, velocities, final_time}` with
/// `Float64Array` columns.
fn ignored_to_js(s: &IgnoredSeries) -> Result<JsValue, JsError> {
    let o = js_sys::Object::new();
    set(&o, "time", &column(&s.time))?;
    set(&o, "input", &column(&s.input))?;
    set(&o, "positions", &per_mass(&s.positions))?;
    set(&o, "velocities", &per_mass(&s.velocities))?;
    set(&o, "final_time", &JsValue::from_f64(s.final_time))?;
    Ok(o.into())
}

/// A solve with everything the page shows.
struct Solved {
    system: System,
    solution: Solution,
    series: TimeSeries,
    ignored: IgnoredSeries,
    /// Why this is only the closest candidate, not a solution (`None` for a solution).
    failure: Option<String>,
}

impl Solved {
    /// `{solution, series, ignored, transfer_function}`; the series' columns are `Float64Array`s.
    fn to_js(&self) -> Result<JsValue, JsError> {
        let o = js_sys::Object::new();
        set(&o, "solution", &to_value(&self.solution)?)?;
        set(&o, "series", &series_to_js(&self.series)?)?;
        set(&o, "ignored", &ignored_to_js(&self.ignored)?)?;
        set(&o, "transfer_function", &JsValue::from_str(&transfer_function(&self.solution.net_input)))?;
        let failure = self.failure.as_deref().map_or(JsValue::NULL, JsValue::from_str);
        set(&o, "failure", &failure)?;
        Ok(o.into())
    }
}

/// Solves `request`, from `warm` when given; a warm start that fails is retried cold. When no
/// start converges but a closest candidate exists, that candidate is returned with `failure`
/// saying so (the page draws it, marked), instead of an error and an empty page.
fn solve_request(request: &Request, warm: Option<&Solution>) -> Result<Solved, JsError> {
    let system = request.problem.system().map_err(to_js)?;
    let (d, n) = (request.problem.displacement, request.samples);
    // One pass: the series come from the simulations the solve already ran.
    let result = match crate::solve_sampled(&system, d, warm, n) {
        Err(_) if warm.is_some() => crate::solve_sampled(&system, d, None, n),
        other => other,
    };
    match result {
        Ok(crate::Sampled { solution, series, ignored }) => Ok(Solved { system, solution, series, ignored, failure: None }),
        Err(crate::SolveError::NoSolution { iterations, residual, best: Some(best) }) => {
            let failure = crate::SolveError::NoSolution { iterations, residual, best: Some(best.clone()) }.to_string();
            let series = crate::sample(&system, &best, n).map_err(to_js)?;
            let ignored = crate::sample_ignored(&system, &best, n).map_err(to_js)?;
            Ok(Solved { system, solution: *best, series, ignored, failure: Some(failure) })
        }
        Err(e) => Err(to_js(e)),
    }
}

/// Solves the time-optimal rest-to-rest problem for `params` (see the module doc).
///
/// `previous` is `undefined`/`null` or an earlier return value, whose `solution` warm-starts
/// the solve. Returns `{solution, series, ignored, transfer_function}`: `solution` is the
/// serialised `Solution`; `series` and `ignored` have the fields of `TimeSeries` and
/// `IgnoredSeries`, with `Float64Array` columns (`positions` and `velocities`: an array of them,
/// one per mass); `failure` is `null`, or, when no manoeuvre reaching the target was found,
/// says so, and the rest describes the closest candidate. `Err` names the rejected parameter,
/// or says why the solve failed.
#[wasm_bindgen]
pub fn solve(params: JsValue, previous: JsValue) -> Result<JsValue, JsError> {
    let request = Request::from_js(&params)?;
    let warm = if previous.is_null() || previous.is_undefined() { None } else { previous_solution(&previous)? };
    solve_request(&request, warm.as_ref())?.to_js()
}

/// Switch times, velocity zeros, final time and region for `steps` displacements from `from`
/// to `to` (the paper's Figure 10), for the model in `params` (its `displacement` is ignored).
/// Returns the serialised `Sweep`; `Err` names the rejected parameter.
#[wasm_bindgen]
pub fn sweep(params: JsValue, from: f64, to: f64, steps: usize) -> Result<JsValue, JsError> {
    let request = Request::from_js(&params)?;
    let result = crate::sweep(&request.system()?, from, to, steps).map_err(to_js)?;
    to_value(&result)
}

// ---------------------------------------------------------------------------------------------
// Drawing on a canvas.

/// A plotters backend on `canvas`.
fn backend(canvas: HtmlCanvasElement) -> Result<CanvasBackend, JsError> {
    CanvasBackend::with_canvas_object(canvas).ok_or_else(|| JsError::new("the canvas has no 2d context"))
}

/// Backend pixels per CSS pixel: the window's device pixel ratio (the page sizes each canvas
/// to `css size * devicePixelRatio`). Read from the window, not from the canvas's CSS size,
/// which would force a page layout on every draw.
fn pixel_ratio() -> f64 {
    web_sys::window().map(|w| w.device_pixel_ratio()).filter(|r| r.is_finite() && *r > 0.0).unwrap_or(1.0)
}

/// The chart names the page uses for [`Explorer::frame`].
const PLOTS: [&str; 6] = ["input", "switching", "hamiltonian", "states", "sweep", "ignored"];

/// Keeps the last good solve and sweep, warm-starts the next solve from them, and draws them.
///
/// A failed solve leaves the kept state as it was, so the last good plots can still be drawn
/// (the page marks them stale).
#[wasm_bindgen]
pub struct Explorer {
    solved: Option<Solved>,
    sweep: Option<Sweep>,
    frames: [Option<PlotFrame>; 6],
}

impl Default for Explorer {
    fn default() -> Self {
        Self::new()
    }
}

#[wasm_bindgen]
impl Explorer {
    /// An explorer with nothing solved yet.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Explorer {
        Explorer { solved: None, sweep: None, frames: [None; 6] }
    }

    /// Like the free [`solve`], warm-started from this explorer's last solution when the model
    /// has the same number of masses. Keeps the result for drawing.
    pub fn solve(&mut self, params: JsValue) -> Result<JsValue, JsError> {
        let request = Request::from_js(&params)?;
        let warm = self
            .solved
            .as_ref()
            .filter(|s| s.system.masses() == request.problem.system.masses.len())
            .map(|s| &s.solution);
        let solved = solve_request(&request, warm)?;
        let out = solved.to_js();
        self.solved = Some(solved);
        out
    }

    /// Like the free [`sweep`]; keeps the result for [`Explorer::draw_sweep`].
    pub fn sweep(&mut self, params: JsValue, from: f64, to: f64, steps: usize) -> Result<JsValue, JsError> {
        let request = Request::from_js(&params)?;
        let result = crate::sweep(&request.system()?, from, to, steps).map_err(to_js)?;
        let out = to_value(&result);
        self.sweep = Some(result);
        out
    }

    /// Keeps `sweep` (a value returned by `sweep`, e.g. computed in a worker) for
    /// [`Explorer::draw_sweep`]. `Err` when it is not a sweep.
    pub fn set_sweep(&mut self, sweep: JsValue) -> Result<(), JsError> {
        self.sweep = Some(serde_wasm_bindgen::from_value(sweep).map_err(|e| invalid("sweep", e))?);
        Ok(())
    }

    /// The time series of the last good solve as CSV: `t, u, u_net, switching_function,
    /// hamiltonian, x_1 .. x_p, v_1 .. v_p`, one row per sample.
    pub fn series_csv(&self) -> Result<String, JsError> {
        let solved = self.last()?;
        let s = &solved.series;
        let p = s.positions.len();
        let mut out = String::from("t,u,u_net,switching_function,hamiltonian");
        for i in 1..=p {
            out.push_str(&format!(",x_{i}"));
        }
        for i in 1..=s.velocities.len() {
            out.push_str(&format!(",v_{i}"));
        }
        out.push('\n');
        let cell = |col: &[f64], k: usize| col.get(k).map(|v| format!("{v:e}")).unwrap_or_default();
        for k in 0..s.time.len() {
            let mut row = vec![cell(&s.time, k), cell(&s.input, k), cell(&s.net_input, k), cell(&s.switching_function, k), cell(&s.hamiltonian, k)];
            row.extend(s.positions.iter().map(|x| cell(x, k)));
            row.extend(s.velocities.iter().map(|v| cell(v, k)));
            out.push_str(&row.join(","));
            out.push('\n');
        }
        Ok(out)
    }

    /// Chart 1 (net and actual input) of the last good solve.
    pub fn draw_input(&mut self, canvas: HtmlCanvasElement) -> Result<(), JsError> {
        let s = self.last()?;
        let drawn = with_canvas(canvas, s, |b, o| plot::draw_input(b, &s.solution, &s.series, o))?;
        self.keep(0, drawn)
    }

    /// Chart 2 (switching function) of the last good solve.
    pub fn draw_switching(&mut self, canvas: HtmlCanvasElement) -> Result<(), JsError> {
        let s = self.last()?;
        let drawn = with_canvas(canvas, s, |b, o| plot::draw_switching(b, &s.solution, &s.series, o))?;
        self.keep(1, drawn)
    }

    /// Chart 3 (Hamiltonian, honest scale) of the last good solve.
    pub fn draw_hamiltonian(&mut self, canvas: HtmlCanvasElement) -> Result<(), JsError> {
        let s = self.last()?;
        let drawn = with_canvas(canvas, s, |b, o| plot::draw_hamiltonian(b, &s.solution, &s.series, o))?;
        self.keep(2, drawn)
    }

    /// Chart 4 (positions and the actuated mass's velocity) of the last good solve.
    pub fn draw_states(&mut self, canvas: HtmlCanvasElement) -> Result<(), JsError> {
        let s = self.last()?;
        let drawn = with_canvas(canvas, s, |b, o| plot::draw_states(b, &s.solution, &s.series, o))?;
        self.keep(3, drawn)
    }

    /// Chart 5 (Figure 10): `sweep` if given (a value returned by `sweep`), else the kept
    /// sweep, with the last good solve's displacement marked.
    pub fn draw_sweep(&mut self, canvas: HtmlCanvasElement, sweep: JsValue) -> Result<(), JsError> {
        let given: Option<Sweep> = if sweep.is_null() || sweep.is_undefined() {
            None
        } else {
            Some(serde_wasm_bindgen::from_value(sweep).map_err(|e| invalid("sweep", e))?)
        };
        let data = given.as_ref().or(self.sweep.as_ref()).ok_or_else(|| JsError::new("no sweep computed yet"))?;
        let d = self.solved.as_ref().map(|s| s.solution.displacement);
        let opts = PlotOptions { scale: pixel_ratio(), actuated: self.solved.as_ref().map_or(1, |s| s.system.actuated() + 1) };
        let drawn = plot::draw_sweep(backend(canvas)?, data, d, &opts).map_err(to_js)?;
        self.keep(4, drawn)
    }

    /// Chart 6 (friction ignored, Figure 5 top) of the last good solve.
    pub fn draw_ignored(&mut self, canvas: HtmlCanvasElement) -> Result<(), JsError> {
        let s = self.last()?;
        let drawn = with_canvas(canvas, s, |b, o| plot::draw_ignored(b, &s.solution, &s.ignored, o))?;
        self.keep(5, drawn)
    }

    /// Where the named chart (`input`, `switching`, `hamiltonian`, `states`, `sweep`,
    /// `ignored`) last drew its plotting area: `{left, right, top, bottom, x_min, x_max}` in
    /// canvas pixels, or `undefined` before it was drawn. The page places its time cursor with it.
    pub fn frame(&self, plot: &str) -> Result<JsValue, JsError> {
        let i = PLOTS.iter().position(|p| *p == plot).ok_or_else(|| invalid("plot", format!("unknown plot {plot:?}")))?;
        match &self.frames[i] {
            Some(f) => to_value(f),
            None => Ok(JsValue::UNDEFINED),
        }
    }
}

impl Explorer {
    fn last(&self) -> Result<&Solved, JsError> {
        self.solved.as_ref().ok_or_else(|| JsError::new("nothing solved yet"))
    }

    fn keep(&mut self, i: usize, frame: PlotFrame) -> Result<(), JsError> {
        self.frames[i] = Some(frame);
        Ok(())
    }
}

fn with_canvas(
    canvas: HtmlCanvasElement,
    solved: &Solved,
    draw: impl FnOnce(CanvasBackend, &PlotOptions) -> Result<PlotFrame, plot::PlotError>,
) -> Result<PlotFrame, JsError> {
    let opts = PlotOptions { scale: pixel_ratio(), actuated: solved.system.actuated() + 1 };
    draw(backend(canvas)?, &opts).map_err(to_js)
}
