//! The WebAssembly boundary: the only module that touches wasm-bindgen, web-sys,
//! plotters-canvas and serde-wasm-bindgen.
//!
//! Parameters arrive as a plain JS object `{masses, stiffness, damping, actuated, friction,
//! static_friction, u_max, displacement, robust, samples, effort}` (missing fields take the paper's benchmark,
//! `displacement` 1, `robust` `"none"`, `samples` 400 and `effort` `"thorough"`; `"interactive"` skips the
//! solver's slow last resort, see [`crate::Effort`]; `robust: "stiffness"` solves the profile
//! robust to the springs, [`crate::robust`], whose `solution.robust` carries the price and whose
//! `robustness()` curves carry the plain profile's in `plain`). Results leave as plain JS objects (serde structs via
//! `Serializer::json_compatible()`, so maps become objects; sampled series as `Float64Array`
//! columns, which cost one copy instead of one JS value per number). Every error becomes a JS
//! `Error` built from the library's typed error ([`PageError`]): its `parameter` and `index`
//! say which request field (and element) to blame, so the page never parses messages. The
//! charts are drawn by name from the library's registry ([`crate::plot::CHARTS`]), with a
//! text summary each for screen readers. Nothing here panics on user input.

use plotters_canvas::CanvasBackend;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::HtmlCanvasElement;

use crate::plot::{self, PlotData, PlotError, PlotFrame, PlotOptions};
use crate::{transfer_function, Limits, ParameterError, Problem, Sampled, Solution, SolveError, Sweep, System};

/// Default number of samples of the time series.
const DEFAULT_SAMPLES: usize = 400;
/// Accepted range of `samples`.
const SAMPLES_RANGE: (usize, usize) = crate::series::SAMPLE_RANGE;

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
// Errors.

/// What kind of error the page receives; the JS `Error`'s `name`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ErrorKind {
    /// A request field was rejected ([`ParameterError`]).
    Parameter,
    /// The solve found no answer ([`SolveError`] other than a parameter).
    Solve,
    /// A chart could not be drawn or summarised ([`PlotError`]).
    Plot,
    /// Anything else (a result that cannot be built).
    Other,
}

impl ErrorKind {
    fn name(self) -> &'static str {
        match self {
            ErrorKind::Parameter => "ParameterError",
            ErrorKind::Solve => "SolveError",
            ErrorKind::Plot => "PlotError",
            ErrorKind::Other => "Error",
        }
    }
}

/// An error on its way to the page, built from the library's typed errors. It becomes a JS
/// `Error` with
/// - `name`: `"ParameterError"`, `"SolveError"`, `"PlotError"` or `"Error"`;
/// - `message`: the library's message (numbers formatted by [`crate::error::human`]);
/// - `parameter`: the rejected request field (`friction`, `stiffness`, `masses`, `u_max`,
///   `displacement`, `damping`, `actuated`, `samples`, ...), else `undefined`;
/// - `index`: for a list parameter, the 0-based index of the rejected element (`1` for mass 2),
///   else `undefined`;
/// - `chart`: for a `PlotError`, the name of the chart, else `undefined`.
#[derive(Debug, Clone, PartialEq)]
pub struct PageError {
    kind: ErrorKind,
    message: String,
    parameter: Option<&'static str>,
    index: Option<usize>,
    chart: Option<String>,
}

impl PageError {
    fn other(message: impl Into<String>) -> Self {
        Self { kind: ErrorKind::Other, message: message.into(), parameter: None, index: None, chart: None }
    }

    /// A chart error for the chart called `chart`.
    fn plot(chart: &str, err: PlotError) -> Self {
        Self { kind: ErrorKind::Plot, message: err.to_string(), parameter: None, index: None, chart: Some(chart.to_string()) }
    }

    /// The request field it blames, if any.
    pub fn parameter(&self) -> Option<&'static str> {
        self.parameter
    }

    /// The 0-based element of a list parameter it blames, if any.
    pub fn index(&self) -> Option<usize> {
        self.index
    }

    /// Its message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl From<ParameterError> for PageError {
    fn from(e: ParameterError) -> Self {
        Self { kind: ErrorKind::Parameter, message: e.to_string(), parameter: Some(e.parameter), index: e.index, chart: None }
    }
}

impl From<SolveError> for PageError {
    fn from(e: SolveError) -> Self {
        match e {
            SolveError::Parameter(p) => p.into(),
            other => Self { kind: ErrorKind::Solve, message: other.to_string(), parameter: None, index: None, chart: None },
        }
    }
}

impl From<PageError> for JsValue {
    fn from(e: PageError) -> JsValue {
        let err = js_sys::Error::new(&e.message);
        err.set_name(e.kind.name());
        let put = |key: &str, value: JsValue| {
            // Setting a property of a fresh Error object cannot fail.
            let _ = js_sys::Reflect::set(&err, &JsValue::from_str(key), &value);
        };
        put("parameter", e.parameter.map_or(JsValue::UNDEFINED, JsValue::from_str));
        put("index", e.index.map_or(JsValue::UNDEFINED, |i| JsValue::from_f64(i as f64)));
        put("chart", e.chart.as_deref().map_or(JsValue::UNDEFINED, JsValue::from_str));
        err.into()
    }
}

// ---------------------------------------------------------------------------------------------
// Parameters in, results out.

/// What the page asks for: the problem, how finely to sample it, and how hard to try.
struct Request {
    problem: Problem,
    samples: usize,
    effort: crate::Effort,
}

fn invalid(name: &'static str, why: impl Into<String>) -> PageError {
    ParameterError::new(name, why).into()
}

thread_local! {
    /// The JS strings of the keys read ([`get`]) and written ([`set`]) here, each made once per
    /// page and lent by reference: a key costs no crossing of the wasm boundary of its own on a
    /// slider step (decoding each key anew measured a tenth of a page solve, and looking it up
    /// in wasm-bindgen's intern cache, a hash and a crossing per key, 6%).
    static KEYS: std::cell::RefCell<Vec<(&'static str, JsValue)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// `f` with the JS string of `name` ([`KEYS`]).
fn with_key<R>(name: &'static str, f: impl FnOnce(&JsValue) -> R) -> R {
    KEYS.with(|keys| {
        let mut keys = keys.borrow_mut();
        let i = match keys.iter().position(|(n, _)| *n == name) {
            Some(i) => i,
            None => {
                keys.push((name, JsValue::from_str(name)));
                keys.len() - 1
            }
        };
        f(&keys[i].1)
    })
}

/// `params[name]`, or `None` when it is missing, `null` or `undefined`.
fn get(params: &JsValue, name: &'static str) -> Result<Option<JsValue>, PageError> {
    let value = with_key(name, |key| js_sys::Reflect::get(params, key)).map_err(|_| invalid(name, "cannot be read"))?;
    Ok(if value.is_null() || value.is_undefined() { None } else { Some(value) })
}

/// `params[name]` as a number (`NaN` passes, for the model to reject with its reason).
fn number(params: &JsValue, name: &'static str) -> Result<Option<f64>, PageError> {
    get(params, name)?
        .map(|v| v.as_f64().ok_or_else(|| invalid(name, format!("must be a number, got {}", describe(&v)))))
        .transpose()
}

/// `params[name]` as a list of numbers (an array or a `Float64Array`); a bad element is
/// reported with its index.
fn numbers(params: &JsValue, name: &'static str) -> Result<Option<Vec<f64>>, PageError> {
    let Some(v) = get(params, name)? else { return Ok(None) };
    if let Some(t) = v.dyn_ref::<js_sys::Float64Array>() {
        return Ok(Some(t.to_vec()));
    }
    let array = v
        .dyn_ref::<js_sys::Array>()
        .ok_or_else(|| invalid(name, format!("must be a list of numbers, got {}", describe(&v))))?;
    array
        .iter()
        .enumerate()
        .map(|(i, x)| {
            x.as_f64().ok_or_else(|| {
                ParameterError::at(name, i, format!("must be a list of numbers, got element {} {}", i + 1, describe(&x))).into()
            })
        })
        .collect::<Result<Vec<f64>, PageError>>()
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
fn previous_solution(previous: &JsValue) -> Result<Option<Solution>, PageError> {
    get(previous, "solution")?.map(|v| serde_wasm_bindgen::from_value(v).map_err(|e| invalid("previous", e.to_string()))).transpose()
}

/// A whole number in `range`, or `Err` naming `name`.
fn whole(name: &'static str, v: f64, (lo, hi): (f64, f64), what: &str) -> Result<usize, PageError> {
    if v.fract() != 0.0 || !(lo..=hi).contains(&v) {
        return Err(invalid(name, format!("{what}, got {}", crate::error::human(v))));
    }
    Ok(v as usize)
}

impl Request {
    /// Reads `params` field by field (no serde pass: this runs on every slider step); a
    /// malformed field is reported by its name.
    fn from_js(params: &JsValue) -> Result<Self, PageError> {
        let mut request = Request { problem: Problem::default(), samples: DEFAULT_SAMPLES, effort: crate::Effort::Thorough };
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
            s.actuated = whole("actuated", v, (1.0, 1.0e6), "must be a mass number 1, 2, ...")?;
        }
        if let Some(v) = number(params, "friction")? {
            s.friction = v;
        }
        if let Some(v) = number(params, "static_friction")? {
            s.static_friction = Some(v);
        }
        if let Some(v) = number(params, "u_max")? {
            s.u_max = v;
        }
        if let Some(v) = number(params, "displacement")? {
            request.problem.displacement = v;
        }
        if let Some(v) = number(params, "samples")? {
            let (lo, hi) = SAMPLES_RANGE;
            request.samples = whole("samples", v, (lo as f64, hi as f64), &format!("must be a whole number in [{lo}, {hi}]"))?;
        }
        if let Some(v) = get(params, "robust")? {
            request.problem.robust = match v.as_string() {
                Some(text) => crate::Robust::parse(&text)?,
                None if v.as_bool() == Some(false) => crate::Robust::None,
                None => return Err(invalid("robust", format!("must be \"none\" or \"stiffness\", got {}", describe(&v)))),
            };
        }
        if let Some(v) = get(params, "effort")? {
            request.effort = match v.as_string().as_deref() {
                Some("thorough") => crate::Effort::Thorough,
                Some("interactive") => crate::Effort::Interactive,
                _ => return Err(invalid("effort", format!("must be \"thorough\" or \"interactive\", got {}", describe(&v)))),
            };
        }
        Ok(request)
    }

    fn system(&self) -> Result<System, PageError> {
        Ok(System::new(self.problem.system.clone())?)
    }
}

fn to_value<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, PageError> {
    value.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(|e| PageError::other(e.to_string()))
}

fn set(obj: &js_sys::Object, key: &'static str, value: &JsValue) -> Result<(), PageError> {
    with_key(key, |k| js_sys::Reflect::set(obj, k, value)).map(|_| ()).map_err(|_| PageError::other("cannot build the result object"))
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

/// A [`crate::TimeSeries`] as `{time, input, net_input, switching_function, hamiltonian,
/// positions, velocities}` with `Float64Array` columns.
fn series_to_js(s: &crate::TimeSeries) -> Result<JsValue, PageError> {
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

/// A [`crate::IgnoredSeries`] as `{time, input, positions, velocities, final_time}` with
/// `Float64Array` columns.
fn ignored_to_js(s: &crate::IgnoredSeries) -> Result<JsValue, PageError> {
    let o = js_sys::Object::new();
    set(&o, "time", &column(&s.time))?;
    set(&o, "input", &column(&s.input))?;
    set(&o, "positions", &per_mass(&s.positions))?;
    set(&o, "velocities", &per_mass(&s.velocities))?;
    set(&o, "final_time", &JsValue::from_f64(s.final_time))?;
    Ok(o.into())
}

/// A [`plot::Readout`] as `{axis, x, x_text, index, values: [{label, value, text}], note}`
/// (built by hand: it runs on every pointer move, and serde's code for it would grow the module).
fn readout_to_js(r: &plot::Readout) -> Result<JsValue, PageError> {
    let o = js_sys::Object::new();
    set(&o, "axis", &JsValue::from_str(&r.axis))?;
    set(&o, "x", &JsValue::from_f64(r.x))?;
    set(&o, "x_text", &JsValue::from_str(&r.x_text))?;
    set(&o, "index", &JsValue::from_f64(r.index as f64))?;
    let values = js_sys::Array::new();
    for v in &r.values {
        let e = js_sys::Object::new();
        set(&e, "label", &JsValue::from_str(&v.label))?;
        set(&e, "value", &JsValue::from_f64(v.value))?;
        set(&e, "text", &JsValue::from_str(&v.text))?;
        values.push(&e);
    }
    set(&o, "values", &values)?;
    set(&o, "note", &r.note.as_deref().map_or(JsValue::NULL, JsValue::from_str))?;
    Ok(o.into())
}

/// A solve with everything the page shows.
struct Solved {
    system: System,
    /// The solution and its series; while `ignored_pending`, its friction-ignored series is
    /// empty and its friction-ignored summary NaN ([`Solved::complete_ignored`]).
    sampled: Sampled,
    /// Whether the friction-ignored run is still to be simulated, compared and sampled.
    ignored_pending: bool,
    /// The run the series' switching function and Hamiltonian are still to be sampled on
    /// (zeros until then: [`Solved::complete_costates`]).
    costate_run: Option<crate::simulation::Trajectory>,
    /// The number of samples the request asked for.
    samples: usize,
    /// Why this is only the closest candidate, not a solution (`None` for a solution).
    failure: Option<String>,
}

/// What [`Explorer::solve`] returns as `solution` on every slider step: the fields the page
/// reads (readouts, verdict, animation), not the candidates, Jacobian, net input and
/// friction-ignored summary of the whole [`Solution`] ([`Explorer::solution`] has those),
/// whose conversion to JS cost about as much as the solve's own sampling.
#[derive(Serialize)]
struct StepSolution<'a> {
    displacement: f64,
    final_time: f64,
    control_switches: &'a [f64],
    velocity_zeros: &'a [f64],
    stuck_intervals: &'a [[f64; 2]],
    region: crate::Region,
    residual: f64,
    certificate: &'a crate::Certificate,
    robust: &'a Option<crate::robust::RobustReport>,
}

impl<'a> From<&'a Solution> for StepSolution<'a> {
    fn from(s: &'a Solution) -> Self {
        StepSolution {
            displacement: s.displacement,
            final_time: s.final_time,
            control_switches: &s.control_switches,
            velocity_zeros: &s.velocity_zeros,
            stuck_intervals: &s.stuck_intervals,
            region: s.region,
            residual: s.residual,
            certificate: &s.certificate,
            robust: &s.robust,
        }
    }
}

impl Solved {
    /// Samples the switching function and the Hamiltonian if they are still pending.
    fn complete_costates(&mut self) {
        if let Some(run) = self.costate_run.take() {
            let plant = crate::simulation::Plant::new(&self.system);
            crate::series::add_costates(&plant, &run, &self.sampled.solution.certificate, self.samples, &mut self.sampled.series);
        }
    }

    /// Runs, compares and samples the friction-ignored run if it is still pending
    /// ([`crate::ignored::complete`]).
    fn complete_ignored(&mut self) -> Result<(), PageError> {
        if std::mem::take(&mut self.ignored_pending) {
            crate::ignored::complete(&crate::simulation::Plant::new(&self.system), &mut self.sampled, self.samples)?;
        }
        Ok(())
    }

    /// `{solution, series, ignored, transfer_function, failure}`; the series' columns are
    /// `Float64Array`s.
    fn to_js(mut self) -> Result<JsValue, PageError> {
        self.complete_ignored()?;
        self.complete_costates();
        let o = self.head(to_value(&self.sampled.solution)?)?;
        set(&o, "series", &series_to_js(&self.sampled.series)?)?;
        set(&o, "ignored", &ignored_to_js(&self.sampled.ignored)?)?;
        Ok(o.into())
    }

    /// What [`Explorer::solve`] returns: `{solution, series, transfer_function, failure}` with
    /// the [`StepSolution`] fields of the solution and only the series' columns the page
    /// animates the chain with, `{time, input, positions, velocities}` (the charts, read-outs
    /// and CSV come from the kept series, in wasm).
    fn to_js_for_page(&self) -> Result<JsValue, PageError> {
        let o = self.head(to_value(&StepSolution::from(&self.sampled.solution))?)?;
        let s = &self.sampled.series;
        let series = js_sys::Object::new();
        set(&series, "time", &column(&s.time))?;
        set(&series, "input", &column(&s.input))?;
        set(&series, "positions", &per_mass(&s.positions))?;
        set(&series, "velocities", &per_mass(&s.velocities))?;
        set(&o, "series", &series.into())?;
        Ok(o.into())
    }

    /// `{solution, transfer_function, failure}` with `solution` already converted.
    fn head(&self, solution: JsValue) -> Result<js_sys::Object, PageError> {
        let o = js_sys::Object::new();
        set(&o, "solution", &solution)?;
        set(&o, "transfer_function", &JsValue::from_str(&transfer_function(&self.sampled.solution.net_input)))?;
        set(&o, "failure", &self.failure.as_deref().map_or(JsValue::NULL, JsValue::from_str))?;
        Ok(o)
    }
}

/// Solves `request`, from `warm` when given; a warm start that fails is retried cold. When no
/// start converges but a closest candidate exists, that candidate is returned with `failure`
/// saying so (the page draws it, marked), instead of an error and an empty page; where no
/// robust profile is found, the plain time-optimal one, with `failure` saying so.
fn solve_request(request: &Request, warm: Option<&Solution>) -> Result<Solved, PageError> {
    let system = request.problem.system()?;
    let (d, n) = (request.problem.displacement, request.samples);
    // One pass: the series come from the simulations the solve already ran.
    let effort = request.effort;
    let robust = request.problem.robust;
    // A plain answer does not warm-start a robust solve, nor the other way round (the
    // checkbox was toggled).
    let warm = warm.filter(|w| w.robust.is_some() == (robust == crate::Robust::Stiffness));
    let run = |warm: Option<&Solution>| match robust {
        crate::Robust::None => crate::solver::solve_sampled_later(&crate::simulation::Plant::new(&system), d, warm, n, effort).map(|(s, run)| (s, Some(run))),
        crate::Robust::Stiffness => crate::robust::solve_robust_sampled(&system, d, warm, n, effort).map(|s| (s, None)),
    };
    let result = match run(warm) {
        Err(_) if warm.is_some() => run(None),
        other => other,
    };
    match result {
        Ok((sampled, costate_run)) => Ok(Solved { system, sampled, ignored_pending: costate_run.is_some(), costate_run, samples: n, failure: None }),
        Err(SolveError::NoSolution { iterations, residual, best: Some(best) }) => {
            let failure = SolveError::NoSolution { iterations, residual, best: Some(best.clone()) }.to_string();
            let series = crate::sample(&system, &best, n)?;
            let ignored = crate::sample_ignored(&system, &best, n)?;
            Ok(Solved { system, sampled: Sampled { solution: *best, series, ignored }, ignored_pending: false, costate_run: None, samples: n, failure: Some(failure) })
        }
        // A robust solve that finds nothing: the plain time-optimal profile is drawn instead
        // (never an empty page), and `failure` says why (the page shows it at the checkbox).
        Err(e @ SolveError::NoRobustProfile { .. }) => {
            let failure = format!("{e}; the plots show the plain time-optimal profile instead, which is not robust: untick \"robust\" or move a slider");
            match crate::solver::solve_sampled_later(&crate::simulation::Plant::new(&system), d, None, n, effort) {
                Ok((sampled, run)) => Ok(Solved { system, sampled, ignored_pending: true, costate_run: Some(run), samples: n, failure: Some(failure) }),
                Err(_) => Err(PageError { kind: ErrorKind::Solve, message: failure, parameter: Some("robust"), index: None, chart: None }),
            }
        }
        Err(e) => Err(e.into()),
    }
}

/// Solves the time-optimal rest-to-rest problem for `params` (see the module doc).
///
/// `previous` is `undefined`/`null` or an earlier return value, whose `solution` warm-starts
/// the solve. Returns `{solution, series, ignored, transfer_function, failure}`: `solution` is
/// the serialised `Solution`; `series` and `ignored` have the fields of `TimeSeries` and
/// `IgnoredSeries`, with `Float64Array` columns (`positions` and `velocities`: an array of
/// them, one per mass); `failure` is `null`, or, when no manoeuvre reaching the target was
/// found, says so, and the rest describes the closest candidate (or, when `robust` asked for a
/// profile robust to the stiffness and none was found, says so, and the rest describes the
/// plain time-optimal profile: its `solution.robust` is absent). `Err` is a [`PageError`]: its
/// `parameter` and `index` name the rejected field, or its message says why the solve failed.
#[wasm_bindgen]
pub fn solve(params: JsValue, previous: JsValue) -> Result<JsValue, PageError> {
    let request = Request::from_js(&params)?;
    let warm = if previous.is_null() || previous.is_undefined() { None } else { previous_solution(&previous)? };
    solve_request(&request, warm.as_ref())?.to_js()
}

/// Switch times, velocity zeros, final time and region for `steps` displacements from `from`
/// to `to` (the paper's Figure 10), for the model in `params` (its `displacement` is ignored).
/// Returns the serialised `Sweep`; `Err` is a [`PageError`] naming the rejected parameter.
#[wasm_bindgen]
pub fn sweep(params: JsValue, from: f64, to: f64, steps: usize) -> Result<JsValue, PageError> {
    let request = Request::from_js(&params)?;
    to_value(&crate::sweep(&request.system()?, from, to, steps)?)
}

/// The robustness curves ([`crate::robustness`]) of `solution` (a `solution` field of a
/// `solve` result) for the model in `params`: the residual vibration and position error the
/// input leaves when the real springs, or the real friction, are 0.5 to 1.5 times the model's,
/// on `points` ratios. Returns the serialised `Robustness` (`{stiffness, friction}`, each
/// `{parameter, points: [{ratio, residual_vibration, position_error}]}`); `Err` names a
/// rejected parameter (`solution` when it is not a solution, `ratios` for a bad count).
#[wasm_bindgen]
pub fn robustness(params: JsValue, solution: JsValue, points: usize) -> Result<JsValue, PageError> {
    let request = Request::from_js(&params)?;
    let solution: Solution = serde_wasm_bindgen::from_value(solution).map_err(|e| invalid("solution", e.to_string()))?;
    to_value(&crate::robustness(&request.system()?, &solution, points)?)
}

/// What the library accepts for the model in `params` ([`Limits::for_params`]):
/// `{mass_count, masses, stiffness, damping, u_max, friction, static_friction, displacement}`, each
/// `{min, max, min_inclusive, max_inclusive}` (the friction's `max` is `u_max`, exclusive), so
/// that the page can bound its controls without copying the rules. `Err` for a malformed field.
#[wasm_bindgen]
pub fn limits(params: JsValue) -> Result<JsValue, PageError> {
    let request = Request::from_js(&params)?;
    to_value(&Limits::for_params(&request.problem.system))
}

/// The charts [`Explorer::draw`] knows, in page order: `[{name, source, time_axis, readout}]`,
/// where `source` is `"solve"` (redraw after every solve) or `"sweep"` (redraw when a sweep
/// arrives, and after a solve when one is kept), `time_axis` says whether the time cursor
/// belongs on it, and `readout` whether [`Explorer::readout`] can read values off it.
#[wasm_bindgen]
pub fn charts() -> Result<JsValue, PageError> {
    #[derive(Serialize)]
    struct Entry {
        name: &'static str,
        source: plot::Source,
        time_axis: bool,
        readout: bool,
    }
    let list: Vec<Entry> = plot::CHARTS
        .iter()
        .map(|c| Entry { name: c.name, source: c.source, time_axis: c.time_axis, readout: c.readout.is_some() })
        .collect();
    to_value(&list)
}

// ---------------------------------------------------------------------------------------------
// Drawing on a canvas.

/// A plotters backend on `canvas`.
fn backend(canvas: HtmlCanvasElement) -> Result<CanvasBackend, PageError> {
    CanvasBackend::with_canvas_object(canvas).ok_or_else(|| PageError::other("the canvas has no 2d context"))
}

/// Backend pixels per CSS pixel: the window's device pixel ratio (the page sizes each canvas
/// to `css size * devicePixelRatio`). Read from the window, not from the canvas's CSS size,
/// which would force a page layout on every draw.
fn pixel_ratio() -> f64 {
    web_sys::window().map(|w| w.device_pixel_ratio()).filter(|r| r.is_finite() && *r > 0.0).unwrap_or(1.0)
}

/// Keeps the last good solve and sweep, warm-starts the next solve from them, and draws the
/// library's charts from them by name.
///
/// A failed solve leaves the kept state as it was, so the last good plots can still be drawn
/// (the page marks them stale).
#[wasm_bindgen]
pub struct Explorer {
    solved: Option<Solved>,
    sweep: Option<Sweep>,
    /// Robustness curves of the kept solution, once computed (in a worker or here).
    robustness: Option<crate::Robustness>,
    /// Where each chart last drew its plotting area, by chart name.
    frames: Vec<(&'static str, PlotFrame)>,
    /// The last robust solution, while the kept one is the plain profile drawn where no robust
    /// one was found: the next robust solve of a drag starts from it.
    robust_warm: Option<(usize, Solution)>,
}

impl Explorer {
    /// Keeps `solved` for drawing and warm starts, and returns it for the page
    /// ([`Solved::to_js_for_page`]).
    fn keep(&mut self, solved: Solved) -> Result<JsValue, PageError> {
        let out = solved.to_js_for_page();
        // (A plain answer with a failure: the closest candidate, or the plain profile drawn where
        // no robust one was found.)
        let fallback = solved.failure.is_some() && solved.sampled.solution.robust.is_none();
        match self.solved.take() {
            Some(old) if fallback && old.sampled.solution.robust.is_some() => self.robust_warm = Some((old.system.masses(), old.sampled.solution)),
            _ if !fallback => self.robust_warm = None,
            _ => {}
        }
        self.solved = Some(solved);
        out
    }

    /// The warm start of a solve of `request` from the kept state: the kept solution when it is
    /// of the kind asked for (plain or robust), else the last robust one; of the same number of
    /// masses.
    fn warm_for(&self, request: &Request) -> Option<&Solution> {
        let masses = request.problem.system.masses.len();
        let kept = self.solved.as_ref().filter(|s| s.system.masses() == masses).map(|s| &s.sampled.solution);
        let robust = self.robust_warm.as_ref().filter(|(m, _)| *m == masses).map(|(_, s)| s);
        match request.problem.robust {
            crate::Robust::Stiffness => kept.filter(|s| s.robust.is_some()).or(robust),
            crate::Robust::None => kept,
        }
    }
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
        Explorer { solved: None, sweep: None, robustness: None, frames: Vec::new(), robust_warm: None }
    }

    /// Like the free [`solve`], warm-started from this explorer's last solution when the model
    /// has the same number of masses. Keeps the result for drawing. Returns `{solution, series,
    /// transfer_function, failure}` as the free [`solve`] does, but without `ignored`, with the
    /// solution's fields the page reads ([`StepSolution`]; [`Explorer::solution`] has it all)
    /// and only the series' columns `time`, `input`, `positions` and `velocities` (what the page
    /// animates the chain with): this runs on every slider step, and the charts, their
    /// read-outs and [`Explorer::series_csv`] use the kept series in full. The friction-ignored
    /// series is sampled only when a chart drawn from it is drawn, summarised or read.
    pub fn solve(&mut self, params: JsValue) -> Result<JsValue, PageError> {
        let request = Request::from_js(&params)?;
        let solved = solve_request(&request, self.warm_for(&request))?;
        self.keep(solved)
    }

    /// [`Explorer::solve`] warm-started from `previous` (a result of the free [`solve`], for
    /// example one a worker found with a thorough search while the page stayed responsive)
    /// instead of the kept solution. Keeps the result for drawing and returns what
    /// [`Explorer::solve`] returns.
    pub fn solve_from(&mut self, params: JsValue, previous: JsValue) -> Result<JsValue, PageError> {
        let request = Request::from_js(&params)?;
        let warm = previous_solution(&previous)?;
        let solved = solve_request(&request, warm.as_ref())?;
        self.keep(solved)
    }

    /// Like the free [`sweep`]; keeps the result for the `sweep` chart.
    pub fn sweep(&mut self, params: JsValue, from: f64, to: f64, steps: usize) -> Result<JsValue, PageError> {
        let request = Request::from_js(&params)?;
        let result = crate::sweep(&request.system()?, from, to, steps)?;
        let out = to_value(&result);
        self.sweep = Some(result);
        out
    }

    /// Keeps `sweep` (a value returned by `sweep`, e.g. computed in a worker) for the `sweep`
    /// chart. `Err` (`parameter` `"sweep"`) when it is not a sweep.
    pub fn set_sweep(&mut self, sweep: JsValue) -> Result<(), PageError> {
        self.sweep = Some(serde_wasm_bindgen::from_value(sweep).map_err(|e| invalid("sweep", e.to_string()))?);
        Ok(())
    }

    /// Computes the robustness curves of the last good solve on `points` ratios (like the free
    /// [`robustness`]), keeps them for the `sensitivity` chart and returns them.
    pub fn robustness(&mut self, points: usize) -> Result<JsValue, PageError> {
        let solved = self.last()?;
        let result = crate::robustness(&solved.system, &solved.sampled.solution, points)?;
        let out = to_value(&result);
        self.robustness = Some(result);
        out
    }

    /// Keeps `robustness` (a value returned by `robustness`, e.g. computed in a worker) for the
    /// `sensitivity` chart. `Err` (`parameter` `"robustness"`) when it is not one.
    pub fn set_robustness(&mut self, robustness: JsValue) -> Result<(), PageError> {
        self.robustness = Some(serde_wasm_bindgen::from_value(robustness).map_err(|e| invalid("robustness", e.to_string()))?);
        Ok(())
    }

    /// The kept robustness curves as CSV ([`crate::Robustness::to_csv`]); `Err` before any.
    pub fn robustness_csv(&self) -> Result<String, PageError> {
        self.robustness.as_ref().map(|r| r.to_csv()).ok_or_else(|| PageError::other("no robustness curves yet"))
    }

    /// The whole serialised [`Solution`] of the last good solve (as the free [`solve`] returns
    /// it, with its candidates, Jacobian, net input and friction-ignored summary): what a
    /// result of [`Explorer::solve`] carries only in part (its friction-ignored run is
    /// simulated now if no chart has asked for it yet). `Err` before any solve, or where that
    /// run cannot be simulated.
    pub fn solution(&mut self) -> Result<JsValue, PageError> {
        let solved = self.solved.as_mut().ok_or_else(|| PageError::other("nothing solved yet"))?;
        solved.complete_ignored()?;
        to_value(&solved.sampled.solution)
    }

    /// The time series of the last good solve as CSV ([`crate::TimeSeries::to_csv`]): `t, u,
    /// u_net, switching_function, hamiltonian, x_1 .. x_p, v_1 .. v_p`, one row per sample.
    pub fn series_csv(&mut self) -> Result<String, PageError> {
        let solved = self.solved.as_mut().ok_or_else(|| PageError::other("nothing solved yet"))?;
        solved.complete_costates();
        Ok(solved.sampled.series.to_csv())
    }

    /// Draws the chart called `name` (one of [`charts`]) on `canvas` from the last good solve
    /// and the kept sweep, and keeps where its plotting area landed for [`Explorer::frame`].
    /// `Err` is a `PlotError` for an unknown name, for a chart whose data is not there yet
    /// (the sweep before one was kept, any chart before a solve) or that cannot be drawn.
    pub fn draw(&mut self, name: &str, canvas: HtmlCanvasElement) -> Result<(), PageError> {
        let info = self.prepare(name)?;
        let drawn = plot::draw(info.name, backend(canvas)?, &self.data(), &self.options()).map_err(|e| PageError::plot(name, e))?;
        match self.frames.iter_mut().find(|(n, _)| *n == info.name) {
            Some(kept) => kept.1 = drawn,
            None => self.frames.push((info.name, drawn)),
        }
        Ok(())
    }

    /// Where the chart called `name` last drew its plotting area: `{left, right, top, bottom,
    /// x_min, x_max}` in canvas pixels, or `undefined` before it was drawn. The page places its
    /// time cursor with it. `Err` (a `PlotError`) for an unknown name.
    pub fn frame(&self, name: &str) -> Result<JsValue, PageError> {
        let info = plot::chart(name).map_err(|e| PageError::plot(name, e))?;
        match self.frames.iter().find(|(n, _)| *n == info.name) {
            Some((_, f)) => to_value(f),
            None => Ok(JsValue::UNDEFINED),
        }
    }

    /// What the chart called `name` shows, in a sentence or two for screen readers (switch
    /// times, `t_f`, the largest `|H|`, region boundaries, ...; [`plot::summary`]). `Err` (a
    /// `PlotError`) for an unknown name or a chart whose data is not there yet.
    pub fn summary(&mut self, name: &str) -> Result<String, PageError> {
        self.prepare(name)?;
        plot::summary(name, &self.data(), &self.options()).map_err(|e| PageError::plot(name, e))
    }

    /// What the chart called `name` shows at `x` on its x axis (the time `t` on the time
    /// charts, the displacement on the sweep), for a crosshair ([`plot::readout`]): `{axis, x,
    /// x_text, index, values: [{label, value, text}], note}`, snapped to the nearest sample of
    /// the last good solve (so `values` equal the CSV row `index` of [`Explorer::series_csv`]
    /// on the main series' charts), `x` clamped into the axis, labels as in the chart's legend
    /// and `text`s formatted with four significant digits. `Err` (a `PlotError`) for an unknown
    /// name, a chart without a read-out, before its data is there, or an `x` that is `NaN`.
    pub fn readout(&mut self, name: &str, x: f64) -> Result<JsValue, PageError> {
        self.prepare(name)?;
        let r = plot::readout(name, &self.data(), &self.options(), x).map_err(|e| PageError::plot(name, e))?;
        readout_to_js(&r)
    }
}

impl Explorer {
    /// The registered chart called `name`, with the kept solve's switching function and
    /// Hamiltonian sampled first, and its friction-ignored series when the chart is drawn
    /// from it.
    fn prepare(&mut self, name: &str) -> Result<&'static plot::ChartInfo, PageError> {
        let info = plot::chart(name).map_err(|e| PageError::plot(name, e))?;
        if let Some(solved) = self.solved.as_mut() {
            solved.complete_costates();
            if info.ignored {
                solved.complete_ignored()?;
            }
        }
        Ok(info)
    }

    fn last(&self) -> Result<&Solved, PageError> {
        self.solved.as_ref().ok_or_else(|| PageError::other("nothing solved yet"))
    }

    fn data(&self) -> PlotData<'_> {
        PlotData { solved: self.solved.as_ref().map(|s| &s.sampled), sweep: self.sweep.as_ref(), robustness: self.robustness.as_ref() }
    }

    fn options(&self) -> PlotOptions {
        PlotOptions { scale: pixel_ratio(), actuated: self.solved.as_ref().map_or(1, |s| s.system.actuated() + 1) }
    }
}
