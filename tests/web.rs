//! Browser tests of the wasm boundary `frictopt::wasm`, run in headless Chromium by
//! `wasm-pack test --headless --chrome -- --test web` (see scripts/wasm-env.sh).
//!
//! They check that the solver compiled to wasm reproduces the paper's benchmark (Kim, Kased and
//! Singh 2008, eq. (35)), that bad parameters come back as JS errors naming the parameter, that
//! a warm start gives the cold answer, and that the `Explorer` really draws into a canvas.
#![cfg(target_arch = "wasm32")]

use frictopt::plot;
use frictopt::wasm::{self, Explorer};
use js_sys::{Array, Reflect, JSON};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;
use web_sys::HtmlCanvasElement;

wasm_bindgen_test_configure!(run_in_browser);

// ------------------------------------------------------------------ helpers

/// The paper's benchmark, written out (every field given).
const BENCHMARK: &str = r#"{"masses":[1,2],"stiffness":[1],"damping":[],"actuated":1,
  "friction":0.4,"u_max":1,"displacement":1,"samples":400}"#;

fn params(json: &str) -> JsValue {
    JSON::parse(json).unwrap_or_else(|e| panic!("bad test JSON {json}: {e:?}"))
}

/// The benchmark with some fields replaced, e.g. `with(r#""friction":1.5"#)`.
fn with(overrides: &str) -> JsValue {
    let p = params(BENCHMARK);
    let o = params(&format!("{{{overrides}}}"));
    let (target, source): (&js_sys::Object, &js_sys::Object) = (p.unchecked_ref(), o.unchecked_ref());
    js_sys::Object::assign(target, source);
    p
}

fn get(obj: &JsValue, key: &str) -> JsValue {
    let v = Reflect::get(obj, &JsValue::from_str(key))
        .unwrap_or_else(|e| panic!("cannot read `{key}`: {e:?}"));
    assert!(!v.is_undefined(), "field `{key}` missing in {}", show(obj));
    v
}

fn num(obj: &JsValue, key: &str) -> f64 {
    let v = get(obj, key);
    v.as_f64().unwrap_or_else(|| panic!("field `{key}` is not a number: {v:?}"))
}

fn string(obj: &JsValue, key: &str) -> String {
    let v = get(obj, key);
    v.as_string().unwrap_or_else(|| panic!("field `{key}` is not a string: {v:?}"))
}

/// A JS array (or typed array) of numbers as a Vec.
fn to_vec(v: &JsValue) -> Vec<f64> {
    if let Some(t) = v.dyn_ref::<js_sys::Float64Array>() {
        return t.to_vec();
    }
    let a = v.dyn_ref::<Array>().unwrap_or_else(|| panic!("not an array: {v:?}"));
    a.iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("array element is not a number: {x:?}")))
        .collect()
}

fn nums(obj: &JsValue, key: &str) -> Vec<f64> {
    to_vec(&get(obj, key))
}

/// An array of arrays (e.g. `positions`, `stuck_intervals`).
fn rows(obj: &JsValue, key: &str) -> Vec<Vec<f64>> {
    let v = get(obj, key);
    let a = v.dyn_ref::<Array>().unwrap_or_else(|| panic!("field `{key}` is not an array: {v:?}"));
    a.iter().map(|r| to_vec(&r)).collect()
}

fn len(obj: &JsValue, key: &str) -> u32 {
    let v = get(obj, key);
    v.dyn_ref::<Array>().unwrap_or_else(|| panic!("field `{key}` is not an array: {v:?}")).length()
}

fn show(v: &JsValue) -> String {
    JSON::stringify(v).ok().and_then(|s| s.as_string()).unwrap_or_else(|| format!("{v:?}"))
}

fn error_message(e: wasm::PageError) -> String {
    let v: JsValue = e.into();
    match v.dyn_ref::<js_sys::Error>() {
        Some(err) => String::from(err.message()),
        None => v.as_string().unwrap_or_else(|| panic!("error is neither an Error nor a string: {v:?}")),
    }
}

fn solve(p: &JsValue) -> JsValue {
    wasm::solve(p.clone(), JsValue::UNDEFINED)
        .unwrap_or_else(|e| panic!("solve failed: {}", error_message(e)))
}

fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() < tol, "{what}: got {got}, want {want} (tolerance {tol})");
}

fn assert_all_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: got {got:?}, want {want:?}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() < tol, "{what}[{i}]: got {g}, want {w} (tolerance {tol}); all: {got:?}");
    }
}

fn document() -> web_sys::Document {
    web_sys::window().expect("no window").document().expect("no document")
}

/// A real canvas in the page, `width` x `height`, appended to `<body>`.
fn canvas(width: u32, height: u32) -> HtmlCanvasElement {
    let doc = document();
    let c: HtmlCanvasElement = doc
        .create_element("canvas")
        .expect("create_element(canvas)")
        .dyn_into()
        .expect("not a canvas");
    c.set_width(width);
    c.set_height(height);
    doc.body().expect("no body").append_child(&c).expect("append canvas");
    c
}

fn data_url(c: &HtmlCanvasElement) -> String {
    c.to_data_url().expect("to_data_url")
}

// ------------------------------------------------------------------ solve: the paper's numbers

/// Eq. (35) of the paper: the benchmark (m = [1, 2], k = 1, friction 0.4 on mass 1, U = 1, d = 1).
fn check_benchmark(result: &JsValue) {
    let sol = get(result, "solution");
    assert_close("final_time", num(&sol, "final_time"), 5.2298, 5e-5);
    assert_all_close("control_switches", &nums(&sol, "control_switches"), &[1.8164, 3.1498, 4.4047], 5e-5);
    assert_all_close("velocity_zeros", &nums(&sol, "velocity_zeros"), &[2.1177, 3.5918], 5e-5);
    assert_eq!(len(&sol, "stuck_intervals"), 0, "benchmark has no stuck interval");
    assert_eq!(string(&sol, "region"), "I");

    let net = get(&sol, "net_input");
    assert_all_close("net_input.amplitudes", &nums(&net, "amplitudes"), &[0.6, -2.0, 0.8, 2.0, -0.8, -2.0, 1.4], 1e-6);
    assert_all_close(
        "net_input.delays",
        &nums(&net, "delays"),
        &[0.0, 1.8164, 2.1177, 3.1498, 3.5918, 4.4047, 5.2298],
        5e-5,
    );
    assert!(len(&net, "segments") >= 1, "net_input.segments is empty");

    let residual = num(&sol, "residual");
    assert!(residual.is_finite() && residual < 1e-6, "residual {residual}");

    let cert = get(&sol, "certificate");
    assert_eq!(get(&cert, "switching_function_ok").as_bool(), Some(true), "certificate: {}", show(&cert));
    let h = num(&cert, "max_abs_hamiltonian");
    assert!(h.is_finite() && h < 1e-6, "max |H| = {h}");

    let fl = get(&sol, "frictionless");
    let tf0 = num(&fl, "final_time");
    assert!(tf0 > 0.0 && tf0.is_finite(), "frictionless final_time {tf0}");
    let sw0 = nums(&fl, "control_switches");
    assert!(!sw0.is_empty() && sw0.iter().all(|&t| t > 0.0 && t < tf0), "frictionless switches {sw0:?}");
    let pe = num(&fl, "position_error");
    assert!(pe.is_finite() && pe > 1e-6, "ignoring friction should leave a position error, got {pe}");
    assert!(num(&fl, "residual_vibration").is_finite());
}

#[wasm_bindgen_test]
fn version_is_reported() {
    let v = wasm::version();
    assert!(!v.is_empty() && v.chars().any(|c| c.is_ascii_digit()), "version {v:?}");
}

#[wasm_bindgen_test]
fn benchmark_matches_the_paper() {
    check_benchmark(&solve(&params(BENCHMARK)));
}

#[wasm_bindgen_test]
fn missing_fields_default_to_the_benchmark() {
    check_benchmark(&solve(&params("{}")));
    // `null`/`undefined` previous are both a cold start.
    let r = wasm::solve(params(r#"{"displacement":1}"#), JsValue::NULL)
        .unwrap_or_else(|e| panic!("solve failed: {}", error_message(e)));
    check_benchmark(&r);
}

#[wasm_bindgen_test]
fn series_are_consistent() {
    let r = solve(&params(BENCHMARK));
    let tf = num(&get(&r, "solution"), "final_time");
    let s = get(&r, "series");
    let time = nums(&s, "time");
    assert!(time.len() >= 400, "{} samples for samples = 400", time.len());
    assert!(time.windows(2).all(|w| w[1] >= w[0]), "time is not sorted");
    assert!(time[0].abs() < 1e-12, "time starts at {}", time[0]);
    assert_close("last sample", *time.last().unwrap(), tf, 1e-9);
    for key in ["input", "net_input", "switching_function", "hamiltonian"] {
        let v = nums(&s, key);
        assert_eq!(v.len(), time.len(), "series.{key} length");
        assert!(v.iter().all(|x| x.is_finite()), "series.{key} has a non-finite value");
    }
    let u = nums(&s, "input");
    assert!(u.iter().all(|x| x.abs() <= 1.0 + 1e-12), "|u| > u_max");
    for key in ["positions", "velocities"] {
        let m = rows(&s, key);
        assert_eq!(m.len(), 2, "series.{key}: one row per mass");
        for row in &m {
            assert_eq!(row.len(), time.len(), "series.{key} row length");
        }
    }
    // Rest to rest: both masses end at the displacement, at rest.
    let pos = rows(&s, "positions");
    let vel = rows(&s, "velocities");
    for i in 0..2 {
        assert_close(&format!("x{}(tf)", i + 1), *pos[i].last().unwrap(), 1.0, 1e-6);
        assert_close(&format!("v{}(tf)", i + 1), *vel[i].last().unwrap(), 0.0, 1e-6);
        assert_close(&format!("x{}(0)", i + 1), pos[i][0], 0.0, 1e-12);
    }
    // The friction-ignored run and the transfer function are there.
    let ignored = get(&r, "ignored");
    assert!(!nums(&ignored, "time").is_empty(), "ignored.time is empty");
    assert!(!get(&r, "transfer_function").is_null());
}

#[wasm_bindgen_test]
fn an_explorer_step_leaves_the_costates_and_the_friction_ignored_run_for_later_and_gives_the_full_answer_when_asked() {
    // A drag step (Explorer::solve) returns only what the page animates; the kept series'
    // switching function and Hamiltonian and the friction-ignored run are computed when a
    // chart, the CSV or the whole solution asks. They must then be what the free solve, which
    // returns everything at once, gives.
    let p = with(r#""friction":0.6,"displacement":8"#);
    let full = solve(&p);
    let mut ex = Explorer::new();
    ex.solve(p.clone()).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let csv = ex.series_csv().unwrap_or_else(|e| panic!("{}", error_message(e)));
    let column = |name: &str| -> Vec<f64> {
        let mut lines = csv.lines();
        let k = lines.next().unwrap().split(',').position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
        lines.map(|l| l.split(',').nth(k).unwrap().parse().unwrap()).collect()
    };
    let series = get(&full, "series");
    for key in ["switching_function", "hamiltonian"] {
        let (kept, want) = (column(key), nums(&series, key));
        assert_eq!(kept.len(), want.len(), "{key}: samples");
        assert_all_close(key, &kept, &want, 1e-12);
    }
    let sf = column("switching_function");
    assert!(sf.iter().any(|v| v.abs() > 0.1), "the switching function was left at zero");
    let h = column("hamiltonian");
    assert!(h.iter().all(|v| v.abs() < 1e-9), "H is not zero along the answer");
    // The whole solution carries the friction-ignored comparison of the free solve.
    let (kept, want) = (get(&ex.solution().unwrap_or_else(|e| panic!("{}", error_message(e))), "frictionless"), get(&get(&full, "solution"), "frictionless"));
    for key in ["position_error", "residual_vibration"] {
        assert!(num(&want, key).is_finite() && num(&want, key) > 0.0, "{key}: {}", num(&want, key));
        assert_close(key, num(&kept, key), num(&want, key), 1e-12);
    }
}

// ------------------------------------------------------------------ errors name the parameter

/// The JS error object `solve(p)` throws.
fn solve_error(p: &JsValue) -> JsValue {
    match wasm::solve(p.clone(), JsValue::UNDEFINED) {
        Ok(v) => panic!("{} was accepted: {}", show(p), show(&get(&v, "solution"))),
        Err(e) => e.into(),
    }
}

/// `err[key]`, which may be `undefined`.
fn property(err: &JsValue, key: &str) -> JsValue {
    Reflect::get(err, &JsValue::from_str(key)).unwrap_or_else(|e| panic!("cannot read `{key}`: {e:?}"))
}

fn expect_error(p: JsValue, parameter: &str) {
    let err = solve_error(&p);
    let msg = String::from(err.dyn_ref::<js_sys::Error>().expect("an Error").message());
    assert!(msg.contains(parameter), "error for {} does not name `{parameter}`: {msg:?}", show(&p));
    assert_eq!(property(&err, "parameter").as_string().as_deref(), Some(parameter), "{msg}");
}

#[wasm_bindgen_test]
fn bad_friction_is_rejected() {
    expect_error(with(r#""friction":1.5"#), "friction");
}

#[wasm_bindgen_test]
fn bad_masses_are_rejected() {
    expect_error(with(r#""masses":[1,-2]"#), "masses");
}

#[wasm_bindgen_test]
fn bad_displacement_is_rejected() {
    expect_error(with(r#""displacement":-1"#), "displacement");
}

#[wasm_bindgen_test]
fn bad_parameters_are_rejected_by_the_explorer_too() {
    let mut ex = Explorer::new();
    match ex.solve(with(r#""friction":1.5"#)) {
        Ok(_) => panic!("friction 1.5 accepted by Explorer"),
        Err(e) => {
            let msg = error_message(e);
            assert!(msg.contains("friction"), "{msg:?}");
        }
    }
}

#[wasm_bindgen_test]
fn errors_carry_the_parameter_and_index() {
    // (request, parameter, index): index is the 0-based element of a list parameter.
    let cases: [(&str, &str, Option<f64>); 10] = [
        (r#""masses":[1,-2]"#, "masses", Some(1.0)),
        (r#""masses":[0,2]"#, "masses", Some(0.0)),
        (r#""masses":[1,"heavy"]"#, "masses", Some(1.0)),
        (r#""masses":[1]"#, "masses", None),
        (r#""stiffness":[1e308]"#, "stiffness", Some(0.0)),
        (r#""damping":[-1]"#, "damping", Some(0.0)),
        (r#""friction":1.5"#, "friction", None),
        (r#""u_max":0"#, "u_max", None),
        (r#""displacement":-1"#, "displacement", None),
        (r#""actuated":2.5"#, "actuated", None),
    ];
    for (fields, parameter, index) in cases {
        let err = solve_error(&with(fields));
        assert!(err.is_instance_of::<js_sys::Error>(), "{fields}: not an Error: {err:?}");
        assert_eq!(property(&err, "name").as_string().as_deref(), Some("ParameterError"), "{fields}");
        assert_eq!(property(&err, "parameter").as_string().as_deref(), Some(parameter), "{fields}");
        assert_eq!(property(&err, "index").as_f64(), index, "{fields}");
        assert!(property(&err, "chart").is_undefined(), "{fields}");
    }
    // The same error from the explorer, and from the sweep.
    let mut ex = Explorer::new();
    let err: JsValue = ex.solve(with(r#""masses":[1,-2]"#)).expect_err("accepted").into();
    assert_eq!((property(&err, "parameter").as_string().as_deref(), property(&err, "index").as_f64()), (Some("masses"), Some(1.0)));
    let err: JsValue = wasm::sweep(with(r#""friction":2"#), 0.5, 3.0, 4).expect_err("accepted").into();
    assert_eq!(property(&err, "parameter").as_string().as_deref(), Some("friction"));
}

#[wasm_bindgen_test]
fn huge_numbers_are_written_for_people() {
    // `?k=1e308` on the page: the message says 1e308, not 309 digits.
    for (fields, shown) in [(r#""stiffness":[1e308]"#, "1e308"), (r#""displacement":1e300"#, "1e300"), (r#""actuated":1e300"#, "1e300")] {
        let err = solve_error(&with(fields));
        let msg = String::from(err.unchecked_ref::<js_sys::Error>().message());
        assert!(msg.contains(shown) && !msg.contains("0000000000"), "{fields}: {msg}");
    }
}

#[wasm_bindgen_test]
fn limits_are_the_libraries_rules() {
    let l = wasm::limits(with(r#""u_max":0.5"#)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let friction = get(&l, "friction");
    assert_eq!((num(&friction, "min"), num(&friction, "max")), (0.0, 0.5), "0 <= f_c < U");
    assert_eq!(get(&friction, "max_inclusive").as_bool(), Some(false));
    let native = frictopt::Limits::for_params(&frictopt::SystemParams { u_max: 0.5, ..Default::default() });
    for (key, bound) in [("masses", native.masses), ("stiffness", native.stiffness), ("u_max", native.u_max), ("displacement", native.displacement)] {
        let b = get(&l, key);
        assert_eq!((num(&b, "min"), num(&b, "max")), (bound.min, bound.max), "{key}");
    }
    // The friction a slider may reach is what solve accepts.
    assert!(wasm::solve(with(r#""u_max":0.5,"friction":0.45"#), JsValue::UNDEFINED).is_ok());
    assert_eq!(property(&solve_error(&with(r#""u_max":0.5,"friction":0.5"#)), "parameter").as_string().as_deref(), Some("friction"));
}

// ------------------------------------------------------------------ warm start

fn assert_same_solution(what: &str, a: &JsValue, b: &JsValue) {
    let (a, b) = (get(a, "solution"), get(b, "solution"));
    assert_close(&format!("{what}: final_time"), num(&a, "final_time"), num(&b, "final_time"), 1e-9);
    assert_all_close(&format!("{what}: control_switches"), &nums(&a, "control_switches"), &nums(&b, "control_switches"), 1e-9);
    assert_all_close(&format!("{what}: velocity_zeros"), &nums(&a, "velocity_zeros"), &nums(&b, "velocity_zeros"), 1e-9);
    let (sa, sb) = (rows(&a, "stuck_intervals"), rows(&b, "stuck_intervals"));
    assert_eq!(sa.len(), sb.len(), "{what}: stuck_intervals {sa:?} vs {sb:?}");
    for (x, y) in sa.iter().zip(&sb) {
        assert_all_close(&format!("{what}: stuck interval"), x, y, 1e-9);
    }
    assert_eq!(string(&a, "region"), string(&b, "region"), "{what}: region");
}

#[wasm_bindgen_test]
fn warm_start_equals_cold_start() {
    let cold = solve(&params(BENCHMARK));
    let warm = wasm::solve(params(BENCHMARK), cold.clone())
        .unwrap_or_else(|e| panic!("warm solve failed: {}", error_message(e)));
    assert_same_solution("warm re-solve", &warm, &cold);

    // Warm start from a neighbouring displacement lands on that displacement's cold answer.
    let cold2 = solve(&with(r#""displacement":1.2"#));
    let warm2 = wasm::solve(with(r#""displacement":1.2"#), cold.clone())
        .unwrap_or_else(|e| panic!("warm solve (d = 1.2) failed: {}", error_message(e)));
    assert_same_solution("warm from d = 1", &warm2, &cold2);
}

#[wasm_bindgen_test]
fn explorer_solve_equals_cold_solve() {
    let mut ex = Explorer::new();
    let first = ex.solve(params(BENCHMARK)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    // A slider step gets the fields the page reads; the whole solution is one call away.
    let step = get(&first, "solution");
    for lean in ["candidates", "jacobian", "net_input", "frictionless"] {
        assert!(property(&step, lean).is_undefined(), "the explorer's step result carries {lean}");
    }
    let whole = js_sys::Object::new();
    js_sys::Reflect::set(&whole, &"solution".into(), &ex.solution().unwrap_or_else(|e| panic!("{}", error_message(e)))).unwrap();
    check_benchmark(&whole);
    assert_same_solution("Explorer step vs whole solution", &first, &whole);
    // Second call is warm-started from the first.
    let again = ex.solve(params(BENCHMARK)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_same_solution("Explorer re-solve", &again, &first);
    let moved = ex.solve(with(r#""displacement":1.2"#)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_same_solution("Explorer d = 1.2", &moved, &solve(&with(r#""displacement":1.2"#)));
}

#[wasm_bindgen_test]
fn explorer_solve_from_another_answer_gives_that_answer() {
    // The page's thorough search runs in a worker (the free `solve`); its answer warm-starts
    // the explorer, which must end on the same solution and keep it for drawing.
    let far = solve(&with(r#""displacement":2.5"#));
    let mut ex = Explorer::new();
    ex.solve(params(BENCHMARK)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let adopted = ex.solve_from(with(r#""displacement":2.5"#), far.clone()).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_same_solution("solve_from", &adopted, &far);
    let c = canvas(400, 300);
    ex.draw("input", c.clone()).unwrap_or_else(|e| panic!("{}", error_message(e)));
    // A malformed previous answer is named.
    let bad = js_sys::Object::new();
    js_sys::Reflect::set(&bad, &"solution".into(), &JsValue::from_f64(3.0)).unwrap();
    let err = ex.solve_from(params(BENCHMARK), bad.into()).expect_err("accepted a number as a solution");
    assert_eq!(err.parameter(), Some("previous"));
}

// ------------------------------------------------------------------ sweep

#[wasm_bindgen_test]
fn sweep_reports_points_and_regions() {
    let steps = 6;
    let r = wasm::sweep(params(BENCHMARK), 0.5, 3.0, steps)
        .unwrap_or_else(|e| panic!("sweep failed: {}", error_message(e)));
    let points = get(&r, "points");
    let points: Vec<JsValue> = points.dyn_ref::<Array>().expect("points is not an array").iter().collect();
    let failures = nums(&r, "failures");
    assert!(points.len() >= 2, "only {} points", points.len());
    assert!(points.len() + failures.len() >= steps, "{} points + {} failures < {steps} steps", points.len(), failures.len());
    let mut last = (f64::NEG_INFINITY, 0.0);
    for p in &points {
        let d = num(p, "displacement");
        let tf = num(p, "final_time");
        assert!((0.5 - 1e-9..=3.0 + 1e-9).contains(&d), "displacement {d} outside [0.5, 3]");
        assert!(d > last.0, "points not in increasing displacement");
        assert!(tf > last.1, "minimum time should grow with the displacement ({} at {d})", tf);
        assert!(["I", "II", "III", "IV"].contains(&string(p, "region").as_str()));
        let _ = nums(p, "control_switches");
        let _ = nums(p, "velocity_zeros");
        let _ = rows(p, "stuck_intervals");
        last = (d, tf);
    }
    let boundaries = get(&r, "boundaries");
    for b in boundaries.dyn_ref::<Array>().expect("boundaries is not an array").iter() {
        let d = num(&b, "displacement");
        assert!((0.5..=3.0).contains(&d), "boundary at {d}");
        assert_ne!(string(&b, "from"), string(&b, "to"));
    }
    // A sweep through d = 1 agrees with the single solve there.
    let one = wasm::sweep(params(BENCHMARK), 1.0, 2.0, 2).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let p0 = get(&one, "points");
    let p0 = p0
        .dyn_ref::<Array>()
        .unwrap()
        .iter()
        .find(|p| (num(p, "displacement") - 1.0).abs() < 1e-12)
        .unwrap_or_else(|| panic!("no point at d = 1 in a sweep from 1 to 2: {}", show(&one)));
    assert_close("sweep final_time at d = 1", num(&p0, "final_time"), 5.2298, 5e-5);
    assert_eq!(string(&p0, "region"), "I");
}

// ------------------------------------------------------------------ drawing

/// The charts drawn from a solve (every chart but the sweep), from the library's registry.
fn solve_charts() -> Vec<&'static str> {
    plot::CHARTS.iter().filter(|c| c.source == plot::Source::Solve).map(|c| c.name).collect()
}

#[wasm_bindgen_test]
fn explorer_draws_into_a_real_canvas() {
    let blank = data_url(&canvas(480, 300));
    let mut ex = Explorer::new();
    ex.solve(params(BENCHMARK)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    for name in solve_charts() {
        let c = canvas(480, 300);
        ex.draw(name, c.clone()).unwrap_or_else(|e| panic!("{name} failed: {}", error_message(e)));
        let url = data_url(&c);
        assert!(url.starts_with("data:image/png"), "{name}: {}", &url[..url.len().min(40)]);
        assert_ne!(url, blank, "{name} left the canvas blank");
        // Its plotting area is kept for the time cursor: inside the canvas, x axis [0, t_f].
        let f = ex.frame(name).unwrap_or_else(|e| panic!("{}", error_message(e)));
        assert!(num(&f, "left") > 0.0 && num(&f, "right") <= 480.0 && num(&f, "bottom") <= 300.0, "{name}: {}", show(&f));
        if name != "ignored" {
            assert_close(&format!("{name} x_max"), num(&f, "x_max"), 5.2298, 5e-5);
        }
    }
}

#[wasm_bindgen_test]
fn drawing_follows_the_input() {
    let mut ex = Explorer::new();
    let c = canvas(480, 300);
    ex.solve(with(r#""displacement":1"#)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let mut before = Vec::new();
    for name in solve_charts() {
        ex.draw(name, c.clone()).unwrap_or_else(|e| panic!("{name} failed: {}", error_message(e)));
        before.push(data_url(&c));
    }
    ex.solve(with(r#""displacement":6"#)).unwrap_or_else(|e| panic!("d = 6: {}", error_message(e)));
    for (name, old) in solve_charts().into_iter().zip(&before) {
        ex.draw(name, c.clone()).unwrap_or_else(|e| panic!("{name} (d = 6) failed: {}", error_message(e)));
        assert_ne!(&data_url(&c), old, "{name}: same picture for d = 1 and d = 6");
    }
}

#[wasm_bindgen_test]
fn explorer_draws_a_sweep() {
    let blank = data_url(&canvas(480, 300));
    let mut ex = Explorer::new();
    let c = canvas(480, 300);
    // Before a sweep is kept, the sweep chart has nothing to draw: a typed error, no panic.
    let err: JsValue = ex.draw("sweep", c.clone()).expect_err("drawn without a sweep").into();
    assert_eq!(property(&err, "name").as_string().as_deref(), Some("PlotError"));
    assert_eq!(property(&err, "chart").as_string().as_deref(), Some("sweep"));
    assert!(String::from(err.unchecked_ref::<js_sys::Error>().message()).contains("needs a sweep"));
    let sweep = wasm::sweep(params(BENCHMARK), 0.5, 3.0, 6).unwrap_or_else(|e| panic!("{}", error_message(e)));
    ex.set_sweep(sweep).unwrap_or_else(|e| panic!("set_sweep failed: {}", error_message(e)));
    ex.draw("sweep", c.clone()).unwrap_or_else(|e| panic!("sweep failed: {}", error_message(e)));
    assert_ne!(data_url(&c), blank, "the sweep chart left the canvas blank");
    assert!(ex.frame("sweep").unwrap_or_else(|e| panic!("{}", error_message(e))).is_object());
    assert!(ex.summary("sweep").unwrap_or_else(|e| panic!("{}", error_message(e))).contains("from 0.5 to 3"));
}

#[wasm_bindgen_test]
fn the_chart_registry_is_the_libraries() {
    let list = wasm::charts().unwrap_or_else(|e| panic!("{}", error_message(e)));
    let list: Vec<JsValue> = list.dyn_ref::<Array>().expect("an array").iter().collect();
    let names: Vec<String> = list.iter().map(|c| string(c, "name")).collect();
    assert_eq!(names, plot::chart_names(), "charts() lists the library's registry");
    for (c, info) in list.iter().zip(plot::CHARTS) {
        assert_eq!(get(c, "time_axis").as_bool(), Some(info.time_axis), "{}", info.name);
        assert_eq!(get(c, "readout").as_bool(), Some(info.readout.is_some()), "{}", info.name);
        let source = match info.source {
            plot::Source::Solve => "solve",
            plot::Source::Sweep => "sweep",
            plot::Source::Robustness => "robustness",
        };
        assert_eq!(string(c, "source"), source, "{}", info.name);
    }
}

#[wasm_bindgen_test]
fn an_unknown_chart_is_a_typed_error_not_a_panic() {
    let mut ex = Explorer::new();
    ex.solve(params(BENCHMARK)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let c = canvas(100, 100);
    let blank = data_url(&c);
    for err in [
        JsValue::from(ex.draw("nyquist", c.clone()).expect_err("an unknown chart was drawn")),
        JsValue::from(ex.frame("nyquist").expect_err("an unknown chart has a frame")),
        JsValue::from(ex.summary("nyquist").expect_err("an unknown chart has a summary")),
    ] {
        assert!(err.is_instance_of::<js_sys::Error>(), "{err:?}");
        assert_eq!(property(&err, "name").as_string().as_deref(), Some("PlotError"));
        assert_eq!(property(&err, "chart").as_string().as_deref(), Some("nyquist"));
        assert!(property(&err, "parameter").is_undefined());
        let msg = String::from(err.unchecked_ref::<js_sys::Error>().message());
        assert!(msg.contains("\"nyquist\"") && msg.contains("input, switching"), "{msg}");
    }
    assert_eq!(data_url(&c), blank, "nothing drawn for an unknown chart");
    // The explorer still works afterwards.
    ex.draw("input", c).unwrap_or_else(|e| panic!("{}", error_message(e)));
}

#[wasm_bindgen_test]
fn summaries_name_the_final_time_and_follow_the_solve() {
    let mut ex = Explorer::new();
    let r = ex.solve(params(BENCHMARK)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let sweep = wasm::sweep(params(BENCHMARK), 0.5, 3.0, 4).unwrap_or_else(|e| panic!("{}", error_message(e)));
    ex.set_sweep(sweep).unwrap_or_else(|e| panic!("{}", error_message(e)));
    ex.robustness(5).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let tf = num(&get(&r, "solution"), "final_time");
    for name in plot::chart_names() {
        let text = ex.summary(name).unwrap_or_else(|e| panic!("{name}: {}", error_message(e)));
        assert!(text.contains(&format!("t_f = {tf:.4}")), "{name}: {text}");
    }
    // Eq. (35)'s switch times in the input chart's summary.
    let input = ex.summary("input").unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert!(input.contains("switches at t = 1.8164, 3.1498 and 4.4047"), "{input}");
    let r = ex.solve(with(r#""displacement":6"#)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let tf6 = num(&get(&r, "solution"), "final_time");
    let states = ex.summary("states").unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert!(states.contains(&format!("t_f = {tf6:.4}")) && states.contains("d = 6,"), "{states}");
}

#[wasm_bindgen_test]
fn a_result_says_whether_it_is_a_certified_answer() {
    // The benchmark is a certified answer with no failure; a point of the slider box without a
    // certified answer (one of the three of the long coverage run; natively 11.0218, its
    // switching function of the wrong sign at t = 9.5330) still returns its best candidate,
    // with the certificate's reason, instead of an error.
    let r = solve(&params(BENCHMARK));
    assert!(get(&r, "failure").is_null(), "{}", show(&get(&r, "failure")));
    let cert = get(&get(&r, "solution"), "certificate");
    assert_eq!(get(&cert, "certified").as_bool(), Some(true));
    let r = solve(&with(
        r#""masses":[0.9505309885550819,4.3818075935328205],"stiffness":[2.1321760567588495],"u_max":2.9547786675058796,"friction":0.21023318722449597,"displacement":15.752909947268206"#,
    ));
    let cert = get(&get(&r, "solution"), "certificate");
    assert_eq!(get(&cert, "certified").as_bool(), Some(false));
    assert!(string(&cert, "note").contains("wrong sign"), "{}", show(&cert));
    assert!(nums(&get(&r, "series"), "time").len() >= 400);
}

// ------------------------------------------------------------------ read-outs

/// `readout.values` as `(label, value, text)`.
fn readout_values(r: &JsValue) -> Vec<(String, f64, String)> {
    let v = get(r, "values");
    let a = v.dyn_ref::<Array>().unwrap_or_else(|| panic!("values is not an array: {}", show(r)));
    a.iter().map(|x| (string(&x, "label"), num(&x, "value"), string(&x, "text"))).collect()
}

#[wasm_bindgen_test]
fn readouts_are_the_native_samples_of_the_same_solve() {
    let mut ex = Explorer::new();
    // Before a solve: a typed error naming the chart, not a panic.
    let err = JsValue::from(ex.readout("input", 1.0).expect_err("a read-out before a solve"));
    assert_eq!(property(&err, "name").as_string().as_deref(), Some("PlotError"));
    assert_eq!(property(&err, "chart").as_string().as_deref(), Some("input"));
    // d = 3.6: region II (Figures 8, 9), with a stuck interval.
    let r = ex.solve(with(r#""displacement":3.6"#)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    // The explorer hands the page only the columns it animates with; the free `solve` of the
    // same request (cold, as this first solve of the explorer) has them all, the same numbers.
    let lean = get(&r, "series");
    assert!(property(&r, "ignored").is_undefined() && property(&lean, "net_input").is_undefined(), "the explorer's result is not lean");
    let full = solve(&with(r#""displacement":3.6"#));
    let series = get(&full, "series");
    for column in ["time", "input"] {
        assert_eq!(nums(&lean, column), nums(&series, column), "{column}: explorer vs free solve");
    }
    for column in ["positions", "velocities"] {
        assert_eq!(rows(&lean, column), rows(&series, column), "{column}: explorer vs free solve");
    }
    let time = nums(&series, "time");
    // The same solve natively, and the library's own `sample` of its solution.
    let system = frictopt::System::benchmark();
    let native = frictopt::solve(&system, 3.6, None).unwrap_or_else(|e| panic!("native solve: {e}"));
    let tf = num(&get(&r, "solution"), "final_time");
    assert_close("t_f, wasm vs native", tf, native.final_time, 1e-12);
    let sampled = frictopt::sample(&system, &native, 400).unwrap_or_else(|e| panic!("sample: {e}"));
    assert_eq!(sampled.time.len(), time.len(), "the same sample grid");
    let cols = |label: &str| -> (Vec<f64>, Vec<f64>) {
        // (the explorer's column, the native sample's column)
        match label {
            "u" => (nums(&series, "input"), sampled.input.clone()),
            "u_net" => (nums(&series, "net_input"), sampled.net_input.clone()),
            "B^T λ" => (nums(&series, "switching_function"), sampled.switching_function.clone()),
            "H" => (nums(&series, "hamiltonian"), sampled.hamiltonian.clone()),
            "x_1" | "x_2" => {
                let i = if label == "x_1" { 0 } else { 1 };
                (rows(&series, "positions")[i].clone(), sampled.positions[i].clone())
            }
            "v_1" => (rows(&series, "velocities")[0].clone(), sampled.velocities[0].clone()),
            other => panic!("unexpected label {other}"),
        }
    };
    for name in ["input", "switching", "hamiltonian", "states"] {
        for frac in [0.0, 0.21, 0.5, 0.77, 1.0, 2.0] {
            let ro = ex.readout(name, frac * tf).unwrap_or_else(|e| panic!("{name}: {}", error_message(e)));
            assert_eq!(string(&ro, "axis"), "t");
            let k = num(&ro, "index") as usize;
            let x = num(&ro, "x");
            assert_eq!(x, time[k], "{name}: x is the sampled instant");
            assert_close(&format!("{name}: native t[{k}]"), sampled.time[k], x, 1e-9);
            if frac >= 1.0 {
                assert_eq!(k, time.len() - 1, "{name}: t = {} clamps to the last sample", frac * tf);
            }
            for (label, value, text) in readout_values(&ro) {
                let (page, lib) = cols(&label);
                assert_eq!(value, page[k], "{name} {label}: the series of the same solve");
                assert_close(&format!("{name} {label} vs native sample"), value, lib[k], 1e-9);
                assert_eq!(text, frictopt::error::significant(value));
            }
        }
    }
    // The friction-ignored chart reads its own grid, past t_f.
    let ignored = frictopt::sample_ignored(&system, &native, 400).unwrap_or_else(|e| panic!("{e}"));
    let t_end = *ignored.time.last().unwrap();
    let ro = ex.readout("ignored", t_end).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_close("ignored: last instant", num(&ro, "x"), t_end, 1e-9);
    let vals = readout_values(&ro);
    let labels: Vec<&str> = vals.iter().map(|v| v.0.as_str()).collect();
    assert_eq!(labels, ["x_1", "x_2", "u"]);
    assert_close("ignored x_2 at the end", vals[1].1, *ignored.positions[1].last().unwrap(), 1e-9);
    // NaN is a typed error; the sweep reads a displacement once one is kept.
    let err = JsValue::from(ex.readout("states", f64::NAN).expect_err("NaN read"));
    assert_eq!(property(&err, "name").as_string().as_deref(), Some("PlotError"));
    let sweep = wasm::sweep(params(BENCHMARK), 0.5, 3.0, 6).unwrap_or_else(|e| panic!("{}", error_message(e)));
    ex.set_sweep(sweep.clone()).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let ro = ex.readout("sweep", 1.1).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_eq!(string(&ro, "axis"), "d");
    assert_close("sweep point d", num(&ro, "x"), 1.0, 1e-12); // 0.5, 1.0, ..., 3.0
    let points: Vec<JsValue> = get(&sweep, "points").dyn_ref::<Array>().expect("points").iter().collect();
    let p = &points[num(&ro, "index") as usize];
    assert_eq!(readout_values(&ro)[0], ("t_f".to_string(), num(p, "final_time"), frictopt::error::significant(num(p, "final_time"))));
    assert!(string(&ro, "note").starts_with("region "), "{}", show(&ro));
}

// ------------------------------------------------------------------ chains and robustness

#[wasm_bindgen_test]
fn chains_match_the_native_library() {
    // Native references (`frictopt solve ... --json`, the same library compiled natively):
    // three equal masses, d = 2 -> t_f = 7.531275723074731, region I, five switches;
    // masses 1, 2, 1, springs 1, 2, dampers 0.1, 0.05, the middle mass pushed, d = 3 -> 8.950954536054608.
    let r = solve(&with(r#""masses":[1,1,1],"stiffness":[1,1],"displacement":2"#));
    let s = get(&r, "solution");
    assert_close("three masses t_f", num(&s, "final_time"), 7.531275723074731, 1e-9);
    assert_eq!(string(&s, "region"), "I");
    assert_all_close(
        "three masses switches",
        &nums(&s, "control_switches"),
        &[2.067532110213615, 2.9767338541938786, 4.3073113208888705, 5.578823984776118, 6.653999782341956],
        1e-9,
    );
    assert_eq!(len(&get(&r, "series"), "positions"), 3);
    let r = solve(&with(r#""masses":[1,2,1],"stiffness":[1,2],"damping":[0.1,0.05],"actuated":2,"displacement":3"#));
    let s = get(&r, "solution");
    assert_close("damped chain t_f", num(&s, "final_time"), 8.950954536054608, 1e-9);
    assert_eq!(get(&get(&s, "certificate"), "certified").as_bool(), Some(true));
    // A list of the wrong length names the list.
    expect_error(with(r#""masses":[1,1,1],"stiffness":[1]"#), "stiffness");
}

#[wasm_bindgen_test]
fn a_damped_chain_whose_optimum_has_five_switches_matches_the_native_library() {
    // tests/solver.rs (`a_damped_chain_whose_optimum_has_five_switches_...`, reference
    // scripts/damped_min_time_reference.py): t_f = 15.267159601315850, five switches. Before
    // the support-function optimum (src/reachable.rs) the page had no answer here.
    let r = solve(&with(
        r#""masses":[0.720218414904853,1.5391316836269335],"stiffness":[2.4185831969151836],"damping":[0.3465301517298062],"actuated":2,"friction":0.2298631475359733,"u_max":0.47471138780681654,"displacement":8.796777392188359"#,
    ));
    let s = get(&r, "solution");
    assert_close("damped t_f", num(&s, "final_time"), 15.267159601315850, 1e-9);
    assert_eq!(nums(&s, "control_switches").len(), 5);
    assert_eq!(get(&get(&s, "certificate"), "certified").as_bool(), Some(true));
}

#[wasm_bindgen_test]
fn static_friction_matches_the_native_library() {
    // Native reference (`frictopt solve --static-friction 0.6 --displacement 4.5 --json`): the
    // benchmark with f_s = 1.5 f_c is region III at d = 4.5 (region II with f_s = f_c).
    let r = solve(&with(r#""static_friction":0.6,"displacement":4.5"#));
    let s = get(&r, "solution");
    assert_close("f_s = 0.6 t_f", num(&s, "final_time"), 8.774712913658425, 1e-9);
    assert_eq!(string(&s, "region"), "III");
    assert_all_close("f_s = 0.6 switches", &nums(&s, "control_switches"), &[5.112089909591377, 6.743158879526136, 7.524875952689596], 1e-9);
    assert_eq!(get(&get(&s, "certificate"), "certified").as_bool(), Some(true));
    // Equal to the sliding friction: the paper's model.
    let plain = get(&solve(&with(r#""static_friction":0.4,"displacement":4.5"#)), "solution");
    assert_eq!(string(&plain, "region"), "II");
    // Below the sliding friction, or a text: named.
    expect_error(with(r#""static_friction":0.3"#), "static_friction");
    expect_error(with(r#""static_friction":"high""#), "static_friction");
}

#[wasm_bindgen_test]
fn where_no_robust_profile_is_found_the_plain_one_is_drawn_and_the_next_robust_solve_starts_from_the_last_robust_one() {
    // A point of the robust coverage sample with static friction where no robust profile
    // converges (`frictopt solve --robust stiffness` there fails; tests/cli.rs).
    let failing = r#""masses":[0.3134849293558002,3.7465563134398208],"stiffness":[3.4026983756347766],"u_max":2.173006368132483,"friction":0.5149361880195064,"static_friction":0.6735773,"displacement":3.0584148319543862,"effort":"interactive""#;
    let mut ex = Explorer::new();
    let absent = |v: JsValue| v.is_undefined() || v.is_null();
    ex.solve(with(r#""robust":"stiffness","effort":"interactive""#)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let first = ex.solution().unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert!(!absent(get(&first, "robust")), "the benchmark has a robust profile");
    let r = ex.solve(with(&format!(r#"{failing},"robust":"stiffness""#))).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let failure = get(&r, "failure").as_string().unwrap_or_default();
    assert!(failure.contains("no profile robust to the stiffness was found here") && failure.contains("plain time-optimal profile"), "{failure:?}");
    let s = get(&r, "solution");
    assert!(absent(get(&s, "robust")), "the profile drawn is the plain one");
    let plain = get(&solve(&with(&format!(r#"{failing},"robust":"none""#))), "solution");
    assert_close("the plain profile drawn", num(&s, "final_time"), num(&plain, "final_time"), 1e-12);
    // Back at the benchmark, the robust solve starts from the last robust profile (one Newton
    // run: few iterations) and gives the cold answer.
    ex.solve(with(r#""robust":"stiffness","effort":"interactive""#)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let back = ex.solution().unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_close("robust t_f back at the benchmark", num(&back, "final_time"), num(&first, "final_time"), 1e-9);
    assert!(num(&back, "iterations") < num(&first, "iterations"), "not warm-started: {} iterations against {} cold", num(&back, "iterations"), num(&first, "iterations"));
}

#[wasm_bindgen_test]
fn robustness_matches_the_native_library() {
    // Native reference: `frictopt sensitivity --points 5 --csv` at the benchmark, d = 1 (rows
    // ratio, stiffness vibration, stiffness error, friction vibration, friction error).
    let native = [
        [0.5, 0.7052756520459307, 0.34713134627382036, 0.32097754987268445, 0.4460867163568776],
        [0.75, 0.39348401936436017, 0.2514345910846133, 0.09493141924996451, 0.21546131063685614],
        [1.25, 0.3216274813200608, 0.22840338780763325, 0.02141907353361311, 0.21307158068800336],
        [1.5, 0.3103506096618147, 0.37010287496854466, 0.03831208731532609, 0.4096213899526533],
    ];
    let r = solve(&params(BENCHMARK));
    let rb = wasm::robustness(params(BENCHMARK), get(&r, "solution"), 5).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_close("robustness final_time", num(&rb, "final_time"), 5.2298, 5e-5);
    let curve = |name: &str| -> Vec<JsValue> { get(&get(&rb, name), "points").dyn_into::<Array>().expect("points").iter().collect() };
    let (stiff, fric) = (curve("stiffness"), curve("friction"));
    assert_eq!((stiff.len(), fric.len()), (5, 5));
    assert!(num(&stiff[2], "residual_vibration") < 1e-9 && num(&fric[2], "position_error") < 1e-9, "not exact at the model");
    for (row, k) in native.iter().zip([0, 1, 3, 4]) {
        assert_close("ratio", num(&stiff[k], "ratio"), row[0], 1e-15);
        assert_close("stiffness vibration", num(&stiff[k], "residual_vibration"), row[1], 1e-9);
        assert_close("stiffness error", num(&stiff[k], "position_error"), row[2], 1e-9);
        assert_close("friction vibration", num(&fric[k], "residual_vibration"), row[3], 1e-9);
        assert_close("friction error", num(&fric[k], "position_error"), row[4], 1e-9);
    }
    // The explorer keeps them (from a worker's answer) and draws the sensitivity chart.
    let mut ex = Explorer::new();
    ex.solve(params(BENCHMARK)).unwrap_or_else(|e| panic!("{}", error_message(e)));
    let c = canvas(480, 300);
    let err: JsValue = ex.draw("sensitivity", c.clone()).expect_err("drawn without curves").into();
    assert_eq!(property(&err, "name").as_string().as_deref(), Some("PlotError"));
    let blank = data_url(&c);
    ex.set_robustness(rb).unwrap_or_else(|e| panic!("{}", error_message(e)));
    ex.draw("sensitivity", c.clone()).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_ne!(data_url(&c), blank, "the sensitivity chart left the canvas blank");
    assert!(ex.summary("sensitivity").unwrap_or_else(|e| panic!("{}", error_message(e))).contains("t_f = 5.2298"));
    let csv = ex.robustness_csv().unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert!(csv.starts_with("ratio,stiffness_residual_vibration") && csv.lines().count() == 6, "{csv}");
    // Computed by the explorer itself (no worker): the same curves.
    let own = ex.robustness(5).unwrap_or_else(|e| panic!("{}", error_message(e)));
    assert_close("own curve", num(&curve_point(&own, "stiffness", 0), "residual_vibration"), native[0][1], 1e-9);
    // Not a solution, or a bad count: typed errors naming the parameter.
    let err: JsValue = wasm::robustness(params(BENCHMARK), JsValue::from_str("no"), 5).expect_err("accepted").into();
    assert_eq!(property(&err, "parameter").as_string().as_deref(), Some("solution"));
    let err: JsValue = wasm::robustness(params(BENCHMARK), get(&r, "solution"), 1).expect_err("accepted").into();
    assert_eq!(property(&err, "parameter").as_string().as_deref(), Some("ratios"));
}

fn curve_point(rb: &JsValue, name: &str, k: u32) -> JsValue {
    get(&get(rb, name), "points").dyn_into::<Array>().expect("points").get(k)
}
