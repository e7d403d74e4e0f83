//! `cargo bench`: cold solve of the paper's benchmark, warm re-solves after a 1% change of
//! f_c, k or d (a slider step), and a 200-point sweep over d in [0.5, 14] (Figure 10); also one
//! residual simulation and one exact Jacobian at the paper's solution (the cost of a Newton
//! iteration's parts).
//! Targets (native, this machine): warm <= 100 us, cold <= 2 ms, sweep <= 50 ms.

use criterion::{criterion_group, criterion_main, Criterion};
use frictopt::sensitivity::final_state_jacobian;
use frictopt::simulation::{Input, Plant};
use frictopt::{solve, sweep, System, SystemParams};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let bench = System::benchmark();
    let base = solve(&bench, 1.0, None).unwrap();
    c.bench_function("cold solve, benchmark d = 1", |b| b.iter(|| solve(black_box(&bench), 1.0, None).unwrap()));
    let fc = System::new(SystemParams { friction: 0.404, ..Default::default() }).unwrap();
    c.bench_function("warm re-solve, fc +1%", |b| b.iter(|| solve(black_box(&fc), 1.0, Some(&base)).unwrap()));
    let k = System::new(SystemParams { stiffness: vec![1.01], ..Default::default() }).unwrap();
    c.bench_function("warm re-solve, k +1%", |b| b.iter(|| solve(black_box(&k), 1.0, Some(&base)).unwrap()));
    c.bench_function("warm re-solve, d +1%", |b| b.iter(|| solve(black_box(&bench), 1.01, Some(&base)).unwrap()));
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
}

criterion_group!(solver, benches);
criterion_main!(solver);
