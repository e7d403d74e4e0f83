//! `cargo bench`: cold solve of the paper's benchmark, warm re-solves after a 1% change of
//! f_c, k or d (a slider step: the page's quick solve, and one thorough warm re-solve), and a
//! 200-point sweep over d in [0.5, 14] (Figure 10); also one residual simulation and one exact
//! Jacobian at the paper's solution (the cost of a Newton iteration's parts).
//! Then cold solves anywhere in the page's slider box: the median and 99th percentile of
//! single solves at 3,000 seeded points are printed (each point's fastest of three solves; and
//! the 99th percentile of each thousand), and criterion times the first 200.
//! Then the robust option: a cold solve and a warm re-solve at the benchmark, and one
//! stiffness sensitivity `z` along its run.
//! Targets (native, this machine, idle): warm re-solve <= 50 us, cold at the benchmark <= 1 ms,
//! cold anywhere median <= 3 ms and p99 <= 30 ms, 200-point sweep <= 20 ms.

use criterion::{criterion_group, criterion_main, Criterion};
use frictopt::sensitivity::final_state_jacobian;
use frictopt::simulation::{Input, Plant};
use frictopt::{solve, solve_with, sweep, Effort, System, SystemParams};
use std::hint::black_box;
use std::time::Instant;

#[path = "../tests/common/slider_box.rs"]
mod slider_box;

/// Points of the slider box whose cold solves give the printed median and 99th percentile.
const SLIDER_BOX_POINTS: usize = 3000;

/// Solves of each of those points; the fastest counts.
const SLIDER_BOX_REPEATS: usize = 3;

fn benches(c: &mut Criterion) {
    let bench = System::benchmark();
    let base = solve(&bench, 1.0, None).unwrap();
    c.bench_function("cold solve, benchmark d = 1", |b| b.iter(|| solve(black_box(&bench), 1.0, None).unwrap()));
    // A slider step on the page: the quick solve (Effort::Interactive), warm. The thorough warm
    // solve runs the cold starts as well wherever the pushed mass reverses or sticks (the
    // benchmark reverses), so it costs about a cold solve there.
    // Like the page's drag step, the quick solve leaves the friction-ignored comparison (which
    // no chart on a drag shows) for later; the bench after the three measures it with it.
    let quick = |s: &System, d: f64| solve_with(s, d, Some(&base), Effort::Interactive).unwrap();
    let fc = System::new(SystemParams { friction: 0.404, ..Default::default() }).unwrap();
    c.bench_function("warm re-solve, fc +1%", |b| b.iter(|| quick(black_box(&fc), 1.0)));
    let k = System::new(SystemParams { stiffness: vec![1.01], ..Default::default() }).unwrap();
    c.bench_function("warm re-solve, k +1%", |b| b.iter(|| quick(black_box(&k), 1.0)));
    c.bench_function("warm re-solve, d +1%", |b| b.iter(|| quick(black_box(&bench), 1.01)));
    c.bench_function("warm re-solve, fc +1%, and its friction-ignored comparison", |b| {
        b.iter(|| {
            let s = quick(black_box(&fc), 1.0);
            frictopt::friction_ignored(&fc, &s).unwrap()
        })
    });
    c.bench_function("thorough warm re-solve, fc +1%", |b| b.iter(|| solve(black_box(&fc), 1.0, Some(&base)).unwrap()));
    let plant = Plant::new(&bench);
    let input = Input::bang_bang(1.0, &base.control_switches);
    let (tf, slide_after) = (base.final_time, base.control_switches[2]);
    c.bench_function("residual simulation, benchmark d = 1", |b| b.iter(|| plant.simulate_sliding_after(black_box(&input), tf, slide_after).unwrap()));
    let traj = plant.simulate_sliding_after(&input, tf, slide_after).unwrap();
    c.bench_function("exact Jacobian, benchmark d = 1", |b| b.iter(|| final_state_jacobian(&plant, black_box(&input), black_box(&traj))));
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.bench_function("200-point sweep d = 0.5..14", |b| b.iter(|| sweep(black_box(&bench), 0.5, 14.0, 200).unwrap()));
    group.finish();

    // The percentiles from 3,000 points, each solved three times (about 20 s): 200 are too few
    // for a 99th percentile where about 4% of the box (the stick-slip corner) takes over 30 ms
    // (the first 200 of this seed hold one such point, and gave 5-7 ms), and 1,000 still vary:
    // session 34 measured 21-26 ms on this seed's first 1,000 (the figure printed up to then)
    // and 32-40 ms on its first 3,000. The 99th percentile of each thousand is printed too, as
    // the spread. A point's time is the fastest of its three solves (the same work each time:
    // the rest is the machine's noise, which moved single-solve 99th percentiles of the same
    // build by 15% from run to run in session 35); the first solves' 99th percentile is
    // printed as well.
    let mut rng = slider_box::Rng(11);
    let points: Vec<(System, f64)> = (0..SLIDER_BOX_POINTS).map(|_| slider_box::Point::random(&mut rng)).map(|p| (p.system(), p.d)).collect();
    let solve_ms = |(sys, d): &(System, f64)| {
        let t = Instant::now();
        let _ = black_box(solve(sys, *d, None));
        t.elapsed().as_secs_f64() * 1e3
    };
    let first: Vec<f64> = points.iter().map(solve_ms).collect();
    let times: Vec<f64> = points.iter().zip(&first).map(|(p, &ms)| (0..SLIDER_BOX_REPEATS - 1).map(|_| solve_ms(p)).fold(ms, f64::min)).collect();
    let sorted = |ms: &[f64]| {
        let mut ms = ms.to_vec();
        ms.sort_by(|a, b| a.total_cmp(b));
        ms
    };
    let q = |ms: &[f64], f: f64| ms[((ms.len() - 1) as f64 * f).round() as usize];
    let ms = sorted(&times);
    let slow = ms.iter().filter(|&&m| m > 30.0).count();
    let thousands: Vec<String> = times.chunks(1000).map(|c| format!("{:.1}", q(&sorted(c), 0.99))).collect();
    println!(
        "cold solve anywhere in the slider box ({SLIDER_BOX_POINTS} points, fastest of {SLIDER_BOX_REPEATS} solves each): median {:.3} ms, p99 {:.3} ms (each thousand: {} ms), max {:.3} ms, {slow} over 30 ms; first solves alone: p99 {:.3} ms",
        q(&ms, 0.5),
        q(&ms, 0.99),
        thousands.join(", "),
        q(&ms, 1.0),
        q(&sorted(&first), 0.99)
    );
    let points = &points[..200];
    let mut group = c.benchmark_group("slider box");
    group.sample_size(10);
    group.bench_function("200 cold solves anywhere in the slider box", |b| b.iter(|| points.iter().map(|(s, d)| solve(s, *d, None).is_ok() as usize).sum::<usize>()));
    group.finish();

    // The robust option (robust: stiffness): a cold solve and a warm re-solve after a 1%
    // change of k at the benchmark, and the stiffness sensitivity z = dx/dr along the robust
    // profile's run (closed form from the modes; the exponential of the doubled system before).
    let robust = frictopt::solve_robust(&bench, 1.0, None).unwrap();
    let mut group = c.benchmark_group("robust");
    group.sample_size(10);
    group.bench_function("robust cold solve, benchmark d = 1", |b| b.iter(|| frictopt::solve_robust(black_box(&bench), 1.0, None).unwrap()));
    group.bench_function("robust warm re-solve, k +1%", |b| b.iter(|| frictopt::solve_robust(black_box(&k), 1.0, Some(&robust)).unwrap()));
    let run = plant.simulate(&Input::bang_bang(1.0, &robust.control_switches), robust.final_time).unwrap();
    group.bench_function("stiffness sensitivity z, robust profile", |b| b.iter(|| frictopt::robust::stiffness_sensitivity(&plant, black_box(&run))));
    group.finish();
}

criterion_group!(solver, benches);
criterion_main!(solver);
