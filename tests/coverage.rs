//! Coverage over the page's slider box: a seeded random sample of all six sliders (masses
//! `m1`, `m2`, stiffness `k`, input bound `U`, friction `f_c`, displacement `d`), solved cold
//! and warm along a slider path, as a user dragging the page would see it.
//!
//! `coverage_of_the_slider_box` runs in the suite (200 points); the long run is
//! `cargo test --release --test coverage -- --ignored --nocapture` (5,000 points) and prints
//! the certified fraction, how often each candidate won and the solve times.

#![cfg(not(target_arch = "wasm32"))]

use std::collections::BTreeMap;
use std::time::Instant;

use frictopt::simulation::Plant;
use frictopt::{solve, Origin, Solution, System};

mod common;
use common::slider_box::{Point, Rng};

#[derive(Default)]
struct Tally {
    points: usize,
    certified: usize,
    uncertified: Vec<String>,
    failed: Vec<String>,
    inexact: Vec<String>,
    path_mismatch: Vec<String>,
    /// Paths ending on a different uncertified candidate than the cold solve.
    uncertified_paths: usize,
    /// Path mismatches where one route returned a faster exact but uncertified profile and
    /// the other a certified one that the first also has among its candidates: the same
    /// certified extremal on both routes, beaten by a feasible profile only one route found.
    faster_on_one_route: usize,
    winners: BTreeMap<String, usize>,
    /// Cold solves where an inserted switch pair converged to an exact candidate.
    inserted: usize,
    cold_ms: Vec<f64>,
    /// The slowest cold solve: its time in ms and the point.
    slowest: (f64, String),
}

fn exact(sys: &System, d: f64, sol: &Solution) -> f64 {
    let plant = Plant::new(sys);
    let traj = plant.simulate(&sol.profile().input(sys.u_max()), sol.final_time).expect("re-simulates");
    (&traj.final_state - sys.target(d)).amax()
}

/// Largest damper of the damped sample ([`check_damped`]).
const MAX_DAMPING: f64 = 0.5;

/// `points` seeded random points, each solved cold and warm along a path of `path_steps` from a
/// nearby point; with `static_seed`, each point gets a static friction `f_s` uniform in
/// `[f_c, 2 f_c]` (below `0.99 U`) from a second generator, so that the points themselves are
/// those of the run without it; with `damping_seed`, a damper uniform in `[0, MAX_DAMPING]`
/// beside the spring, from a third.
fn run(points: usize, seed: u64, path_steps: usize, static_seed: Option<u64>, damping_seed: Option<u64>) -> Tally {
    let mut rng = Rng(seed);
    let mut fs_rng = static_seed.map(Rng);
    let mut c_rng = damping_seed.map(Rng);
    let mut t = Tally::default();
    for _ in 0..points {
        let p = Point::random(&mut rng);
        let p = match fs_rng.as_mut() {
            Some(r) => p.with_static_ratio(r.range(1.0, 2.0)),
            None => p,
        };
        let p = match c_rng.as_mut() {
            Some(r) => p.with_damping(r.range(0.0, MAX_DAMPING)),
            None => p,
        };
        let start = p.nearby(&mut rng);
        t.points += 1;
        let sys = p.system();
        let clock = Instant::now();
        let cold = solve(&sys, p.d, None);
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        t.cold_ms.push(ms);
        if ms > t.slowest.0 {
            t.slowest = (ms, format!("{p:?}"));
        }
        let cold = match cold {
            Ok(s) => s,
            Err(e) => {
                t.failed.push(format!("{p:?}: {e}"));
                continue;
            }
        };
        let err = exact(&sys, p.d, &cold);
        if !(err <= 1e-9 * p.d.max(1.0)) {
            t.inexact.push(format!("{p:?}: re-simulated final-state error {err:.2e}"));
        }
        if cold.certificate.certified {
            t.certified += 1;
        } else {
            t.uncertified.push(format!("{p:?}: t_f = {:.10}, {:?}; candidates {}", cold.final_time, cold.certificate.note, candidates(&cold)));
        }
        *t.winners.entry(format!("{:?}", cold.origin)).or_default() += 1;
        if cold.candidates.iter().any(|c| c.origin == Origin::SwitchPairInserted) {
            t.inserted += 1;
        }
        let warm = along_path(&start, &p, path_steps, solve);
        // The criterion: the same answer wherever a certified one was found (two
        // uncertified candidates that differ are not a path dependence of an answer).
        match warm {
            Some(w) if (w.final_time - cold.final_time).abs() <= 1e-9 * cold.final_time && w.displacement == p.d => {}
            Some(w) if !cold.certificate.certified && !w.certificate.certified => t.uncertified_paths += 1,
            Some(w) => {
                let (fast, slow) = if w.final_time < cold.final_time { (&w, &cold) } else { (&cold, &w) };
                let shared = fast.candidates.iter().any(|c| c.certified == Some(true) && (c.final_time - slow.final_time).abs() <= 1e-9 * slow.final_time);
                if !fast.certificate.certified && slow.certificate.certified && shared {
                    t.faster_on_one_route += 1;
                }
                t.path_mismatch.push(format!(
                "{p:?}: cold t_f {:.10} ({:?}, certified {}), warm {:.10} ({:?}, certified {}, d = {}); cold candidates {}; warm candidates {}",
                cold.final_time,
                cold.origin,
                cold.certificate.certified,
                w.final_time,
                w.origin,
                w.certificate.certified,
                w.displacement,
                candidates(&cold),
                candidates(&w)
            ))
            }
            None => t.path_mismatch.push(format!("{p:?}: no warm answer along the path")),
        }
    }
    t
}

/// The answer at `to` reached along a slider path of `steps` steps from `start`, warm-started
/// at every step (cold at `start`); the last answer found where a step fails.
fn along_path<E>(start: &Point, to: &Point, steps: usize, solve: impl Fn(&System, f64, Option<&Solution>) -> Result<Solution, E>) -> Option<Solution> {
    let mut warm = solve(&start.system(), start.d, None).ok();
    for k in 1..=steps {
        let q = if k == steps { *to } else { start.lerp(to, k as f64 / steps as f64) };
        warm = solve(&q.system(), q.d, warm.as_ref()).ok().or(warm);
    }
    warm
}

/// The candidates of a solution, for the failure lists: origin, `t_f`, switch count, verdict.
fn candidates(s: &Solution) -> String {
    let list: Vec<String> = s.candidates.iter().map(|c| format!("{:?} {:.8} n={} {:?}", c.origin, c.final_time, c.control_switches.len(), c.certified)).collect();
    format!("[{}]", list.join(", "))
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn report(t: &mut Tally) -> String {
    let frac = t.certified as f64 / t.points as f64;
    let mut s = format!(
        "{} points: {} certified ({:.2}%), {} not certified, {} failed, {} inexact, {} path mismatches ({} of them a faster exact, uncertified profile found on one route only, the other route's certified answer being among its candidates; {} more between uncertified candidates)\nwinners: {:?}\nswitch pairs inserted and converged in {} cold solves\ncold solve ms: median {:.3}, p99 {:.3}, max {:.3} (at {}); {} over 30 ms (the issue's p99 target)\n",
        t.points,
        t.certified,
        100.0 * frac,
        t.uncertified.len(),
        t.failed.len(),
        t.inexact.len(),
        t.path_mismatch.len(),
        t.faster_on_one_route,
        t.uncertified_paths,
        t.winners,
        t.inserted,
        percentile(&mut t.cold_ms, 0.5),
        percentile(&mut t.cold_ms, 0.99),
        percentile(&mut t.cold_ms, 1.0),
        t.slowest.1,
        t.cold_ms.iter().filter(|&&ms| ms > 30.0).count(),
    );
    for (what, lines) in [("not certified", &t.uncertified), ("failed", &t.failed), ("inexact", &t.inexact), ("path mismatch", &t.path_mismatch)] {
        // COVERAGE_ALL=1 prints every failing point (for classifying them), not only the first 12.
        let limit = if std::env::var_os("COVERAGE_ALL").is_some() { usize::MAX } else { 12 };
        for line in lines.iter().take(limit) {
            s.push_str(&format!("  {what}: {line}\n"));
        }
    }
    s
}

/// Runs [`run`] and asserts the bar: no failure, every answer exact, at least 99.5%
/// certified, no path mismatch.
fn check(points: usize, seed: u64, static_seed: Option<u64>) {
    let mut t = run(points, seed, 3, static_seed, None);
    let r = report(&mut t);
    println!("{r}");
    assert!(t.failed.is_empty() && t.inexact.is_empty(), "{r}");
    assert!(t.certified as f64 >= 0.995 * t.points as f64, "{r}");
    assert!(t.path_mismatch.is_empty(), "{r}");
}

#[test]
fn coverage_of_the_slider_box() {
    check(200, 7, None);
}

#[test]
#[ignore = "long run (5,000 points): cargo test --release --test coverage -- --ignored --nocapture"]
fn coverage_of_the_slider_box_long_run() {
    check(5000, 2026, None);
}

#[test]
fn coverage_with_static_friction_above_sliding() {
    // Issue #9: the same sample as `coverage_of_the_slider_box`, with f_s in [f_c, 2 f_c].
    check(200, 7, Some(9));
}

#[test]
#[ignore = "long run (5,000 points): cargo test --release --test coverage -- --ignored --nocapture"]
fn coverage_with_static_friction_long_run() {
    check(5000, 2026, Some(2027));
}

/// The slider box with a damper beside the spring (the page's dampers, `c` in
/// `[0, MAX_DAMPING]`): every point answered and exact, as in [`check`], and at least
/// `floor` of them certified. With damping the optimum may need more switches than the
/// undamped chain's (`frictopt::reachable`); the certified fraction is measured below the
/// undamped bar (see the README), so `floor` holds what is reached, not the 99.5%.
fn check_damped(points: usize, seed: u64, damping_seed: u64, floor: f64) {
    let mut t = run(points, seed, 3, None, Some(damping_seed));
    let r = report(&mut t);
    println!("{r}");
    assert!(t.failed.is_empty() && t.inexact.is_empty(), "{r}");
    assert!(t.certified as f64 >= floor * t.points as f64, "{r}");
}

#[test]
fn coverage_with_damping() {
    // 40 of 40 certified since the costate is walked backwards from t_f (39 before).
    check_damped(40, 7, 13, 0.975);
}

#[test]
#[ignore = "long run (1,000 damped points): cargo test --release --test coverage damping -- --ignored --nocapture"]
fn coverage_with_damping_long_run() {
    // 99.3% certified (session 17; 98.2% before the backward costate walk).
    check_damped(1000, 2026, 2028, 0.99);
}

/// What the robust option (`robust: stiffness`, `frictopt::robust`) reaches on the slider box.
#[derive(Default)]
struct RobustTally {
    points: usize,
    /// Converged: re-simulated final state at the target to `1e-9 max(d, 1)` and the flexible
    /// part of `dx/dk` below `1e-8 max(d, 1)`.
    converged: usize,
    /// ... and the rigid-body part zero too (the pushed mass never stops).
    exactly_robust: usize,
    /// Converged and certified (Pontryagin's sign condition: the costate of the doubled system
    /// without friction, needle variations with it).
    certified: usize,
    /// Why converged answers were not certified.
    uncertified: Vec<String>,
    /// Certified answers by the start they came from.
    certified_by_origin: BTreeMap<String, usize>,
    /// ... and by their number of switches (five for two masses, more where pulses were
    /// inserted).
    certified_by_switches: BTreeMap<usize, usize>,
    /// ... and at 10% stiffness error the vibration left is below the plain profile's.
    gain: usize,
    failed: Vec<String>,
    price: Vec<f64>,
    cold_ms: Vec<f64>,
    /// Slider paths compared (the robust answer reached warm along a path from a nearby point).
    paths: usize,
    /// ... where the cold and the warm answer differ in `t_f` by more than `1e-9` and one of
    /// them is certified (the plain coverage's path mismatch).
    path_mismatch: Vec<String>,
    /// ... where they differ and neither is certified.
    uncertified_paths: usize,
}

/// `points` seeded random points of the slider box solved cold with the robust option; with
/// `path_steps > 0` also warm along a slider path of that many steps from the nearby point the
/// plain coverage uses (`run`), compared with the cold answer.
fn run_robust(points: usize, seed: u64, static_seed: Option<u64>, damping_seed: Option<u64>, path_steps: usize) -> RobustTally {
    use frictopt::robustness::robustness_on;
    let mut rng = Rng(seed);
    let mut fs_rng = static_seed.map(Rng);
    let mut c_rng = damping_seed.map(Rng);
    let mut t = RobustTally::default();
    for _ in 0..points {
        let p = Point::random(&mut rng);
        let p = match fs_rng.as_mut() {
            Some(r) => p.with_static_ratio(r.range(1.0, 2.0)),
            None => p,
        };
        let p = match c_rng.as_mut() {
            Some(r) => p.with_damping(r.range(0.0, MAX_DAMPING)),
            None => p,
        };
        let start = p.nearby(&mut rng); // the same sample as `run`
        t.points += 1;
        let sys = p.system();
        let clock = Instant::now();
        let sol = frictopt::solve_robust(&sys, p.d, None);
        t.cold_ms.push(clock.elapsed().as_secs_f64() * 1e3);
        let sol = match sol {
            Ok(s) => s,
            Err(e) => {
                t.failed.push(format!("{p:?}: {e}"));
                continue;
            }
        };
        let report = sol.robust.clone().expect("a robust solve reports");
        let scale = p.d.max(1.0);
        if !(exact(&sys, p.d, &sol) <= 1e-9 * scale && report.flexible_sensitivity <= 1e-8 * scale) {
            t.failed.push(format!("{p:?}: not converged, {report:?}"));
            continue;
        }
        t.converged += 1;
        t.exactly_robust += report.exactly_robust as usize;
        if sol.certificate.certified {
            t.certified += 1;
            *t.certified_by_origin.entry(format!("{:?}", sol.origin)).or_default() += 1;
            *t.certified_by_switches.entry(sol.control_switches.len()).or_default() += 1;
            if std::env::var_os("COVERAGE_ALL").is_some() {
                println!("certified {:?} ({} switches) {p:?} t_f {}", sol.origin, sol.control_switches.len(), sol.final_time);
            }
        } else {
            t.uncertified.push(format!("{p:?}: {}", sol.certificate.note.as_deref().unwrap_or("")));
        }
        if path_steps > 0 {
            t.paths += 1;
            match along_path(&start, &p, path_steps, frictopt::solve_robust) {
                Some(w) if (w.final_time - sol.final_time).abs() <= 1e-9 * sol.final_time && w.displacement == p.d => {}
                Some(w) if !sol.certificate.certified && !w.certificate.certified => t.uncertified_paths += 1,
                Some(w) => t.path_mismatch.push(format!(
                    "{p:?}: cold t_f {:.10} ({:?}, {} switches, certified {}), warm {:.10} ({:?}, {} switches, certified {}, d = {})",
                    sol.final_time,
                    sol.origin,
                    sol.control_switches.len(),
                    sol.certificate.certified,
                    w.final_time,
                    w.origin,
                    w.control_switches.len(),
                    w.certificate.certified,
                    w.displacement
                )),
                None => t.path_mismatch.push(format!("{p:?}: no warm answer along the path")),
            }
        }
        t.price.push(report.price);
        if let Ok(r) = robustness_on(&sys, &sol, &[1.1]) {
            let plain = r.plain.as_ref().map_or(f64::NAN, |pl| pl.stiffness.points[0].residual_vibration);
            t.gain += (r.stiffness.points[0].residual_vibration < plain) as usize;
        }
    }
    t
}

fn report_robust(t: &mut RobustTally) -> String {
    let pc = |n: usize| 100.0 * n as f64 / t.points as f64;
    let mut s = format!(
        "robust: {} points: {} converged ({:.1}%), {} certified ({:.1}%), {} exactly robust ({:.1}%), {} with less vibration than the plain profile at 10% stiffness error ({:.1}%), {} failed\ncertified by start: {:?}\ncertified by number of switches: {:?}\nprice in t_f: median {:.1}%, max {:.1}%\ncold robust solve ms: median {:.1}, p99 {:.1}, max {:.1}\n",
        t.points,
        t.converged,
        pc(t.converged),
        t.certified,
        pc(t.certified),
        t.exactly_robust,
        pc(t.exactly_robust),
        t.gain,
        pc(t.gain),
        t.failed.len(),
        t.certified_by_origin,
        t.certified_by_switches,
        if t.price.is_empty() { f64::NAN } else { 100.0 * percentile(&mut t.price, 0.5) },
        if t.price.is_empty() { f64::NAN } else { 100.0 * percentile(&mut t.price, 1.0) },
        percentile(&mut t.cold_ms, 0.5),
        percentile(&mut t.cold_ms, 0.99),
        percentile(&mut t.cold_ms, 1.0),
    );
    if t.paths > 0 {
        let certified_mismatch = t.path_mismatch.len();
        s.push_str(&format!(
            "slider paths: {} compared, {} path mismatches with a certified answer on one route ({:.1}%), {} where two uncertified answers differ\n",
            t.paths,
            certified_mismatch,
            100.0 * certified_mismatch as f64 / t.paths as f64,
            t.uncertified_paths
        ));
    }
    let limit = if std::env::var_os("COVERAGE_ALL").is_some() { usize::MAX } else { 12 };
    for line in t.failed.iter().take(limit) {
        s.push_str(&format!("  failed: {line}\n"));
    }
    for line in t.path_mismatch.iter().take(limit) {
        s.push_str(&format!("  path mismatch: {line}\n"));
    }
    for line in t.uncertified.iter().take(limit) {
        s.push_str(&format!("  not certified: {line}\n"));
    }
    s
}

#[test]
#[ignore = "robust option (200 points): cargo test --release --test coverage robust -- --ignored --nocapture"]
fn robust_coverage_of_the_slider_box() {
    let mut t = run_robust(200, 7, None, None, 3);
    let r = report_robust(&mut t);
    println!("{r}");
}

#[test]
#[ignore = "robust option with static friction (200 points): cargo test --release --test coverage robust -- --ignored --nocapture"]
fn robust_coverage_with_static_friction_above_sliding() {
    // The points of `robust_coverage_of_the_slider_box`, each with f_s uniform in [f_c, 2 f_c]
    // (below 0.99 U), as `coverage_with_static_friction_above_sliding` draws them.
    let mut t = run_robust(200, 7, Some(9), None, 3);
    let r = report_robust(&mut t);
    println!("{r}");
}

#[test]
#[ignore = "robust option with a damper (100 points): cargo test --release --test coverage robust -- --ignored --nocapture"]
fn robust_coverage_with_damping() {
    // The first 100 points of `robust_coverage_of_the_slider_box`, each with a damper uniform
    // in [0, MAX_DAMPING] beside the spring, as `coverage_with_damping` draws them.
    let mut t = run_robust(100, 7, None, Some(2028), 3);
    let r = report_robust(&mut t);
    println!("{r}");
}

#[test]
fn a_robust_slider_path_ends_on_the_cold_answer_where_its_own_profile_is_slower() {
    // A point of the 200-point robust sample (seed 7) and the start of its slider path there.
    // Before session 24 the path's thorough warm solves tracked a seven-switch certified
    // profile (9.8838890697, pulses inserted on the way) while the cold solve finds a faster
    // certified five-switch one: several certified robust extremals coexist. A warm answer
    // with pulses inserted (or uncertified) is now compared with the cold answer. Checked: the
    // path ends on the cold answer, faster than the path's former one, and exact on the plain
    // simulation of its profile.
    let mut rng = Rng(7);
    let (p, start) = (0..200)
        .map(|_| {
            let p = Point::random(&mut rng);
            (p, p.nearby(&mut rng))
        })
        .find(|(p, _)| p.m1 == 1.2644657937883692)
        .expect("the point is in the sample");
    let sys = p.system();
    let cold = frictopt::solve_robust(&sys, p.d, None).unwrap();
    assert!(cold.certificate.certified && cold.final_time < 9.8838, "{:?} {}", cold.certificate.note, cold.final_time);
    let warm = along_path(&start, &p, 3, frictopt::solve_robust).expect("the path ends on an answer");
    assert!((warm.final_time - cold.final_time).abs() <= 1e-9 * cold.final_time, "warm {} ({} switches) against cold {} ({} switches)", warm.final_time, warm.control_switches.len(), cold.final_time, cold.control_switches.len());
    assert!(warm.certificate.certified);
    assert!(exact(&sys, p.d, &warm) <= 1e-9 * p.d.max(1.0));
}

#[test]
fn robust_coverage_of_the_first_points() {
    // The first 30 points of the 200-point sample above (seed 7): all 30 converge (point 28
    // only from the plain profile with a pulse pair inserted; 28 of 30 before those starts),
    // 27 leave less vibration than the plain profile at 10% stiffness error; 23 are certified
    // (11 with five switches, 10 with seven, 2 with nine; 16 before the descent's steps could
    // grow and a second pulse could be inserted). On all 200: see the README.
    let mut t = run_robust(30, 7, None, None, 0);
    let r = report_robust(&mut t);
    println!("{r}");
    assert!(t.converged as f64 >= 0.95 * t.points as f64, "{r}");
    assert!(t.certified >= 22, "{r}");
    assert!(t.gain as f64 >= 0.9 * t.converged as f64, "{r}");
}

/// Longer chains, as the page's chain controls make them (`p` masses in `[0.1, 5]`, every
/// spring `k` in `[0.1, 5]`, with `damped` a damper in `[0, MAX_DAMPING]` beside each, any
/// mass pushed, `U`, `f_c`, `d` as on the sliders), solved cold: every answer exact, and the
/// certified and failed counts printed.
fn chains(p: usize, points: usize, seed: u64, damped: bool) -> (usize, usize, Vec<String>) {
    let mut rng = Rng(seed);
    let (mut certified, mut failed, mut lines) = (0, 0, Vec::new());
    for _ in 0..points {
        let u = rng.range(0.1, 5.0);
        let masses: Vec<f64> = (0..p).map(|_| rng.range(0.1, 5.0)).collect();
        let k = rng.range(0.1, 5.0);
        let damping = if damped { (0..p - 1).map(|_| rng.range(0.0, MAX_DAMPING)).collect() } else { vec![] };
        let friction = rng.range(0.0, 0.99f64.min(0.99 * u));
        let d = rng.range(0.1, 16.0);
        let actuated = 1 + ((rng.next() * p as f64) as usize).min(p - 1);
        let params = frictopt::SystemParams { masses, stiffness: vec![k; p - 1], damping, actuated, friction, static_friction: None, u_max: u };
        let sys = System::new(params.clone()).expect("valid");
        match solve(&sys, d, None) {
            Ok(s) => {
                let err = exact(&sys, d, &s);
                assert!(err <= 1e-9 * d.max(1.0), "{params:?}, d = {d}: re-simulated final-state error {err:.2e}");
                if s.certificate.certified {
                    certified += 1;
                } else {
                    lines.push(format!("not certified: {params:?}, d = {d}: {:?}", s.certificate.note));
                }
            }
            Err(e) => {
                failed += 1;
                lines.push(format!("failed: {params:?}, d = {d}: {e}"));
            }
        }
    }
    (certified, failed, lines)
}

#[test]
#[ignore = "longer chains (three and four masses, 220 points): cargo test --release --test coverage chains -- --ignored --nocapture"]
fn coverage_of_longer_chains() {
    // The floors hold what is reached (session 16: 99 of 100, 53 of 60, 59 of 60; the damped
    // three-mass chains' uncertified answers are those of `check_damped`'s kind, see the README).
    for (p, points, damped, floor) in [(3, 100, false, 0.95), (3, 60, true, 0.85), (4, 60, false, 0.95)] {
        let (certified, failed, lines) = chains(p, points, 11 + p as u64, damped);
        println!("{p} masses{}: {points} points, {certified} certified, {failed} failed", if damped { ", damped" } else { "" });
        for line in &lines {
            println!("  {line}");
        }
        assert!(certified as f64 >= floor * points as f64, "{p} masses: {certified} of {points} certified");
    }
}
