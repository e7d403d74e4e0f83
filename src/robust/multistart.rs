//! An independent look at the robust coverage: at the points of the 200-point robust sample
//! (`tests/coverage.rs`, seed 7), many random starts of every switch count the solver uses,
//! none of them from the solver's own starts: five switches (Newton from random profiles, half
//! of them antisymmetric as the frictionless robust profiles are), seven and nine (the
//! restoration and descent of [`super::track_inserted`] from random profiles), and pulse pairs
//! of random width at random instants of the solver's answer (the same descent). Every end
//! point that is exact on the plain simulation and meets the robust conditions as the solver
//! reports them is certified by [`super::robust_certificate`]. Asks whether a certified robust
//! profile exists where the solver certifies none, and how much faster than the solver's answer
//! anything found is. Fails where a certified profile faster than the answer by more than
//! [`FASTER`] of `t_f` turns up. Ignored (about 14 minutes on two cores with 1,000 five-switch
//! starts and 60 of each other kind per point):
//! `MULTISTART_FIVE=1000 MULTISTART_MORE=60 cargo test --release --lib multistart -- --ignored --nocapture`
//! (`MULTISTART_POINTS`: the first so many points; `MULTISTART_LIST`: only these indices).

use super::*;

#[path = "../../tests/common/slider_box.rs"]
mod slider_box;

use slider_box::{Point, Rng};

/// How much faster than the solver's answer, relative to `t_f`, a certified profile the random
/// starts find may be before the study fails.
const FASTER: f64 = 1e-3;

/// A random profile of `n` switches (`n` odd) and final time `tf`: half of them
/// antisymmetric (as the frictionless robust profiles are), half arbitrary sorted fractions.
fn random_start(rng: &mut Rng, n: usize, tf: f64, antisymmetric: bool) -> Vec<f64> {
    let mut f: Vec<f64> = if antisymmetric {
        let mut half: Vec<f64> = (0..n / 2).map(|_| rng.range(0.0, 0.5)).collect();
        half.sort_by(|a, b| a.total_cmp(b));
        let mut all = half.clone();
        all.push(0.5);
        all.extend(half.iter().rev().map(|h| 1.0 - h));
        all
    } else {
        let mut all: Vec<f64> = (0..n).map(|_| rng.next()).collect();
        all.sort_by(|a, b| a.total_cmp(b));
        all
    };
    f.iter_mut().for_each(|v| *v *= tf);
    f.push(tf);
    f
}

/// What the random starts found at one point.
#[derive(Default, Debug)]
struct Found {
    /// Fastest certified profile (`t_f`, switches), and how many starts ended certified.
    certified: Option<(f64, usize)>,
    certified_runs: usize,
    /// Fastest certified `t_f` by kind of start: five, seven, nine switches, a pulse pair in
    /// the answer.
    by_kind: [Option<f64>; 4],
    /// Fastest exact robust profile, certified or not.
    exact: Option<(f64, usize)>,
    exact_runs: usize,
}

impl Found {
    fn add(&mut self, theta: &[f64], certified: bool, kind: usize) {
        let tf = theta[theta.len() - 1];
        let n = theta.len() - 1;
        let better = |b: &Option<(f64, usize)>| b.is_none_or(|(t, _)| tf < t);
        self.exact_runs += 1;
        if better(&self.exact) {
            self.exact = Some((tf, n));
        }
        if certified {
            self.certified_runs += 1;
            if self.by_kind[kind].is_none_or(|t| tf < t) {
                self.by_kind[kind] = Some(tf);
            }
            if better(&self.certified) {
                self.certified = Some((tf, n));
            }
        }
    }
}

/// Random starts at `p`: `five` Newton starts with five switches, `more` descents each with
/// seven and nine switches, and `more` with a pulse pair of random width inserted at a random
/// instant of the solver's own answer (`answer`).
fn search(p: &Point, plain_tf: f64, answer: &[f64], five: usize, more: usize, seed: u64) -> Found {
    let system = p.system();
    let plant = Plant::new(&system);
    let d = p.d;
    let mut rng = Rng(seed);
    let mut found = Found::default();
    let mut iterations = 0;
    let judge = |theta: Vec<f64>, found: &mut Found, kind: usize| {
        if !crate::profile::admissible(&theta) {
            return;
        }
        let Ok(t) = simulate_theta(&plant, &theta) else { return };
        if (&t.final_state - system.target(d)).amax() > 10.0 * RESIDUAL_TOLERANCE * d.max(1.0) {
            return;
        }
        // z as the solver reports it: the run that slides through a stop in the last
        // SLIDE_WINDOW t_f (the final stop sits at t_f).
        let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
        let Some((_, windowed)) = residual_run_windowed(&plant, &theta, narrow) else { return };
        let flex = flexible_part(&system, &stiffness_sensitivity(&plant, &windowed)).amax();
        if flex > 1e-8 * d.max(1.0) {
            return;
        }
        let c = robust_certificate(&plant, d, &theta, &t);
        found.add(&theta, c.certified, kind);
    };
    for k in 0..five {
        let tf = plain_tf * rng.range(1.0, 1.8);
        let start = random_start(&mut rng, 5, tf, k % 2 == 0);
        let out = newton_robust(&plant, d, start);
        if out.converged {
            judge(out.theta, &mut found, 0);
        }
    }
    for (kind, n) in [(1, 7), (2, 9)] {
        for k in 0..more {
            let tf = plain_tf * rng.range(1.0, 1.8);
            let start = random_start(&mut rng, n, tf, k % 2 == 0);
            if let Some(end) = track_inserted(&plant, d, start, &mut iterations) {
                judge(end, &mut found, kind);
            }
        }
    }
    let na = answer.len() - 1;
    for _ in 0..more {
        let tau = rng.range(0.0, answer[na]);
        let width = answer[na] * 10f64.powf(rng.range(-4.0, -1.0));
        let Some(start) = crate::needle::with_pulse(answer, tau, width).filter(|s| crate::profile::admissible(s)) else { continue };
        if let Some(end) = track_inserted(&plant, d, start, &mut iterations) {
            judge(end, &mut found, 3);
        }
    }
    found
}

#[test]
#[ignore = "minutes: cargo test --release --lib multistart -- --ignored --nocapture"]
fn random_starts_at_the_robust_sample() {
    let env = |k: &str, default: usize| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    let (points, five, more) = (env("MULTISTART_POINTS", 200), env("MULTISTART_FIVE", 200), env("MULTISTART_MORE", 20));
    let only_uncertified = std::env::var_os("MULTISTART_UNCERTIFIED").is_some();
    let list: Option<Vec<usize>> = std::env::var("MULTISTART_LIST").ok().map(|v| v.split(',').filter_map(|s| s.parse().ok()).collect());
    let mut rng = Rng(7);
    let sample: Vec<(usize, Point)> = (0..points)
        .map(|i| {
            let p = Point::random(&mut rng);
            let _ = p.nearby(&mut rng);
            (i, p)
        })
        .collect();
    let rows = std::sync::Mutex::new(Vec::new());
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(i, p)) = sample.get(k) else { break };
                if list.as_ref().is_some_and(|l| !l.contains(&i)) {
                    continue;
                }
                let system = p.system();
                let Ok(plain) = crate::solve(&system, p.d, None) else { continue };
                let cold = solve_robust(&system, p.d, None);
                let (answer, cold_tf, cold_cert) = match &cold {
                    Ok(s) => {
                        let mut th = s.control_switches.clone();
                        th.push(s.final_time);
                        (th, s.final_time, s.certificate.certified)
                    }
                    Err(_) => (vec![plain.final_time], f64::INFINITY, false),
                };
                if only_uncertified && cold_cert {
                    continue;
                }
                let clock = std::time::Instant::now();
                let answer = if answer.len() > 1 { answer } else { plain.control_switches.iter().copied().chain([plain.final_time]).collect() };
                let f = search(&p, plain.final_time, &answer, five, more, 1000 + i as u64);
                let line = format!(
                    "point {i:3}: solver {cold_tf:.10} ({} switches, certified {cold_cert}); random starts: certified {:?} ({} runs), exact {:?} ({} runs), by kind {:?}, {:.1} s",
                    answer.len() - 1,
                    f.certified,
                    f.certified_runs,
                    f.exact,
                    f.exact_runs,
                    f.by_kind,
                    clock.elapsed().as_secs_f64()
                );
                println!("{line}");
                rows.lock().unwrap().push((i, cold_tf, cold_cert, f));
            });
        }
    });
    let rows = rows.into_inner().unwrap();
    let faster_certified: Vec<_> = rows.iter().filter(|(_, tf, _, f)| f.certified.is_some_and(|(t, _)| t < tf * (1.0 - 1e-9))).map(|r| r.0).collect();
    let certified_where_solver_not: Vec<_> = rows.iter().filter(|(_, _, c, f)| !c && f.certified.is_some()).map(|r| r.0).collect();
    let faster_exact: Vec<_> = rows.iter().filter(|(_, tf, c, f)| !c && f.exact.is_some_and(|(t, _)| t < tf * (1.0 - 1e-9))).map(|r| r.0).collect();
    println!(
        "{} points; solver certified at {}; random starts certified something at {}; faster certified than the solver at {:?}; certified where the solver is not at {:?}; faster exact where the solver is not certified at {:?}",
        rows.len(),
        rows.iter().filter(|r| r.2).count(),
        rows.iter().filter(|r| r.3.certified.is_some()).count(),
        faster_certified,
        certified_where_solver_not,
        faster_exact
    );
    let far: Vec<_> = rows.iter().filter(|(_, tf, _, f)| f.certified.is_some_and(|(t, _)| t < tf * (1.0 - FASTER))).map(|r| (r.0, r.1, r.3.certified)).collect();
    assert!(far.is_empty(), "certified profiles faster than the answer by more than {FASTER} of t_f: {far:?}");
}
