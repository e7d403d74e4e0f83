//! Native integration tests of the solver against the paper (Kim, Kased & Singh 2008).

#![cfg(not(target_arch = "wasm32"))]

use frictopt::frictionless::{frictionless_optimum, linear_final_state};
use frictopt::simulation::{Input, Plant};
use frictopt::{sample, solve, solve_with, sweep, Candidate, Effort, Region, Solution, System, SystemParams};

fn benchmark(d: f64) -> Solution {
    solve(&System::benchmark(), d, None).unwrap_or_else(|e| panic!("d = {d}: {e}"))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn reproduces_paper_switch_times_eq_35() {
    // eq. (35): G(s) = 0.6 - 2e^{-1.8164s} + 0.8e^{-2.1177s} + 2e^{-3.1498s} - 0.8e^{-3.5918s}
    //                  - 2e^{-4.4047s} + 1.4e^{-5.2298s}
    let sol = benchmark(1.0);
    let delays = [0.0, 1.8164, 2.1177, 3.1498, 3.5918, 4.4047, 5.2298];
    let amplitudes = [0.6, -2.0, 0.8, 2.0, -0.8, -2.0, 1.4];
    assert_eq!(sol.net_input.delays.len(), 7, "{:?}", sol.net_input);
    for (got, want) in sol.net_input.delays.iter().zip(delays) {
        assert!(close(*got, want, 5e-5), "delay {got} vs {want}");
    }
    for (got, want) in sol.net_input.amplitudes.iter().zip(amplitudes) {
        assert!(close(*got, want, 1e-12), "amplitude {got} vs {want}");
    }
    assert!(close(sol.final_time, 5.2298, 5e-5), "{}", sol.final_time);
    assert_eq!(sol.region, Region::I);
    for (got, want) in sol.control_switches.iter().zip([1.8164, 3.1498, 4.4047]) {
        assert!(close(*got, want, 5e-5), "switch {got} vs {want}");
    }
    for (got, want) in sol.velocity_zeros.iter().zip([2.1177, 3.5918]) {
        assert!(close(*got, want, 5e-5), "velocity zero {got} vs {want}");
    }
    assert!(sol.stuck_intervals.is_empty());
    assert_eq!(
        frictopt::transfer_function(&sol.net_input),
        "G(s) = 0.6 - 2e^{-1.8164s} + 0.8e^{-2.1177s} + 2e^{-3.1498s} - 0.8e^{-3.5918s} - 2e^{-4.4047s} + 1.4e^{-5.2298s}"
    );
}

#[test]
fn net_input_satisfies_the_papers_constraints_eq_29_to_34() {
    // The time-delay-filter form of the optimality problem, evaluated on our solution: rigid
    // pole cancellation (29), flexible pole cancellation (30)-(31), displacement (32) with the
    // factor 1/(2 (m1 + m2)) = 1/6 (the printed 1/4 is a typo) and v1 = 0 at T2, T4 (33)-(34).
    let sol = benchmark(1.0);
    let (a, t) = (&sol.net_input.amplitudes, &sol.net_input.delays);
    let w = 1.5f64.sqrt();
    let s0: f64 = a.iter().sum();
    let s1: f64 = a.iter().zip(t).map(|(a, t)| a * t).sum();
    let c: f64 = a.iter().zip(t).map(|(a, t)| a * (w * t).cos()).sum();
    let s: f64 = a.iter().zip(t).map(|(a, t)| a * (w * t).sin()).sum();
    let disp: f64 = a.iter().zip(t).map(|(a, t)| a * t * t).sum::<f64>() / 6.0;
    assert!(s0.abs() < 1e-12 && s1.abs() < 1e-10 && c.abs() < 1e-10 && s.abs() < 1e-10, "{s0} {s1} {c} {s}");
    assert!(close(disp, 1.0, 1e-10), "{disp}");
    // (33): v1(T2) from the net input's closed form (m1 = 1, m2 = 2, fc = 0.4).
    let (m1, m2, fc) = (1.0, 2.0, 0.4);
    let g = |x: f64| m2 / (m1 * w) * (w * x).sin() + x;
    let (t1, t2, t3, t4) = (t[1], t[2], t[3], t[4]);
    let v_t2 = ((1.0 - fc) * g(t2) - 2.0 * g(t2 - t1)) / (m1 + m2);
    let v_t4 = ((1.0 - fc) * g(t4) - 2.0 * g(t4 - t1) + 2.0 * fc * g(t4 - t2) + 2.0 * g(t4 - t3)) / (m1 + m2);
    assert!(v_t2.abs() < 1e-10 && v_t4.abs() < 1e-10, "{v_t2} {v_t4}");
}

#[test]
fn finds_the_region_i_to_ii_transition_near_3_4() {
    // Section 7: "The transition displacement for this example is d ~ 3.4".
    let sw = sweep(&System::benchmark(), 3.0, 3.8, 9).unwrap();
    assert!(sw.failures.is_empty(), "{:?}", sw.failures);
    let b = sw.boundaries.first().expect("a boundary");
    assert_eq!((b.from, b.to), (Region::I, Region::II));
    assert!(close(b.displacement, 3.4, 0.05), "{}", b.displacement);
}

#[test]
fn sweep_visits_all_four_regions_in_order() {
    // Figure 10: I, II, III, IV as the displacement grows to 14.
    let sw = sweep(&System::benchmark(), 0.5, 14.0, 28).unwrap();
    assert!(sw.failures.is_empty(), "{:?}", sw.failures);
    let regions: Vec<Region> = sw.boundaries.iter().map(|b| b.to).collect();
    assert_eq!(regions, vec![Region::II, Region::III, Region::IV], "{:?}", sw.boundaries);
    // The final time grows with the displacement.
    assert!(sw.points.windows(2).all(|w| w[1].final_time > w[0].final_time));
}

/// One displacement per region (and the spring-breakaway case of region II, after eq. (45)).
const REGION_CASES: [(f64, Region); 5] = [(1.0, Region::I), (5.0, Region::II), (8.0, Region::II), (11.6, Region::III), (13.0, Region::IV)];

#[test]
fn every_region_is_simulated_exactly_and_certified() {
    let sys = System::benchmark();
    let plant = Plant::new(&sys);
    for (d, region) in REGION_CASES {
        let sol = benchmark(d);
        assert_eq!(sol.region, region, "d = {d}");
        // Independent re-simulation of the returned switch times.
        let traj = plant.simulate(&Input::bang_bang(1.0, &sol.control_switches), sol.final_time).unwrap();
        let err = (&traj.final_state - sys.target(d)).amax();
        assert!(err <= 1e-9 && sol.residual <= 1e-9, "d = {d}: {err} {}", sol.residual);
        let c = &sol.certificate;
        assert!(c.switching_function_ok, "d = {d}: {:?}", c.note);
        assert!(c.max_abs_hamiltonian < 1e-9, "d = {d}: {}", c.max_abs_hamiltonian);
        assert_eq!(sol.control_switches.len(), 3, "three actual switches in every region (section 7)");
    }
}

#[test]
fn spring_breaks_the_mass_free_before_the_switch_at_d_8() {
    // After eq. (45): "the spring force itself can overcome the friction force before the new
    // control switch happens". At d = 8 the stuck interval ends before the second switch.
    let sol = benchmark(8.0);
    let st = sol.stuck_intervals[0];
    assert!(st[1] < sol.control_switches[1] - 1e-3, "{st:?} {:?}", sol.control_switches);
}

#[test]
fn region_ii_matches_the_stiction_formulation_eq_52() {
    // eq. (52): v1 = 0 at the velocity zero T2 and at the stick start T3, final state at rest,
    // and during the stuck interval the applied force stays within the friction (eq. (45)).
    let sol = benchmark(5.0);
    assert_eq!(sol.region, Region::II);
    assert_eq!(sol.velocity_zeros.len(), 2);
    let st = sol.stuck_intervals[0];
    assert!(close(st[0], sol.velocity_zeros[1], 1e-12));
    assert!(close(st[1], sol.control_switches[1], 1e-12), "stuck until the control switch (Figure 8)");
    let ts = sample(&System::benchmark(), &sol, 2000).unwrap();
    for (k, &t) in ts.time.iter().enumerate() {
        if t > st[0] + 1e-9 && t < st[1] - 1e-9 {
            assert_eq!(ts.velocities[0][k], 0.0);
            let force = ts.input[k] + (ts.positions[1][k] - ts.positions[0][k]);
            assert!(force.abs() <= 0.4 + 1e-9, "{t}: {force}");
        }
    }
}

#[test]
fn frictionless_limit_matches_the_frictionless_solution() {
    let free = System::new(SystemParams { friction: 0.0, ..Default::default() }).unwrap();
    let (theta, _) = frictionless_optimum(&free, 1.0).unwrap();
    let sol = solve(&free, 1.0, None).unwrap();
    assert!(close(sol.final_time, theta[3], 1e-12));
    // and it tends to it as fc -> 0
    let mut last = f64::INFINITY;
    for fc in [0.1, 0.01, 0.001] {
        let s = solve(&System::new(SystemParams { friction: fc, ..Default::default() }).unwrap(), 1.0, None).unwrap();
        let gap = (s.final_time - theta[3]).abs().max(
            s.control_switches.iter().zip(&theta[..3]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max),
        );
        assert!(gap < last, "fc = {fc}: {gap} !< {last}");
        last = gap;
    }
    assert!(last < 2e-3, "{last}");
}

#[test]
fn frictionless_optimum_is_exact_on_the_linear_plant() {
    let sys = System::benchmark();
    let sol = benchmark(1.0);
    let mut theta = sol.frictionless.control_switches.clone();
    theta.push(sol.frictionless.final_time);
    let (x, _) = linear_final_state(&sys, &theta, false);
    assert!((x - sys.target(1.0)).amax() < 1e-11);
    // Figure 5: ignoring friction leaves a position error and residual vibration.
    assert!(sol.frictionless.position_error > 0.05, "{}", sol.frictionless.position_error);
    assert!(sol.frictionless.residual_vibration > 0.01, "{}", sol.frictionless.residual_vibration);
    // friction makes the manoeuvre slower
    assert!(sol.final_time > sol.frictionless.final_time);
}

#[test]
fn warm_restart_matches_cold_solve() {
    let base = benchmark(1.0);
    for params in [
        SystemParams { friction: 0.404, ..Default::default() },
        SystemParams { stiffness: vec![1.01], ..Default::default() },
    ] {
        let sys = System::new(params).unwrap();
        let warm = solve(&sys, 1.0, Some(&base)).unwrap();
        let cold = solve(&sys, 1.0, None).unwrap();
        assert!(close(warm.final_time, cold.final_time, 1e-9));
        // The pushed mass reverses (region I), so the thorough warm solve runs the cold starts
        // too (certified extremals may coexist there): at least the cold solve's iterations.
        assert!(warm.iterations >= cold.iterations, "{} vs {}", warm.iterations, cold.iterations);
        // The quick solve of a dragged slider tracked every branch and skips them.
        let quick = solve_with(&sys, 1.0, Some(&base), Effort::Interactive).unwrap();
        assert!(close(quick.final_time, cold.final_time, 1e-9));
        assert!(quick.iterations < cold.iterations && quick.iterations <= 15, "{} vs {}", quick.iterations, cold.iterations);
        // Like the page's drag step it leaves the friction-ignored comparison for later, and
        // measured then it is the cold solve's (the same frictionless optimum, the same run).
        assert!(quick.frictionless.position_error.is_nan() && quick.frictionless.residual_vibration.is_nan());
        assert_eq!(frictopt::friction_ignored(&sys, &quick).unwrap(), cold.frictionless);
        assert!(cold.frictionless.position_error > 0.05 && cold.frictionless.residual_vibration > 0.01, "{:?}", cold.frictionless);
    }
    let warm = solve(&System::benchmark(), 1.01, Some(&base)).unwrap();
    assert!(close(warm.final_time, benchmark(1.01).final_time, 1e-9));
}

#[test]
fn three_masses_with_friction_and_damping() {
    let sys = System::new(SystemParams {
        masses: vec![1.0, 1.0, 1.0],
        stiffness: vec![1.0, 1.0],
        damping: vec![0.02, 0.02],
        friction: 0.2,
        ..Default::default()
    })
    .unwrap();
    let sol = solve(&sys, 1.0, None).unwrap();
    assert_eq!(sol.control_switches.len(), 5);
    assert!(sol.residual <= 1e-9);
    assert!(sol.certificate.max_abs_hamiltonian < 1e-8, "{:?}", sol.certificate);
}

#[test]
fn time_series_show_the_switches_and_a_flat_hamiltonian() {
    let sol = benchmark(1.0);
    let ts = sample(&System::benchmark(), &sol, 400).unwrap();
    assert!(ts.time.len() >= 400);
    assert!(ts.time.windows(2).all(|w| w[1] >= w[0]));
    assert!(ts.hamiltonian.iter().all(|h| h.abs() < 1e-9));
    // u = -U sign(B^T lambda) away from the switches (Figure 6)
    let agree = ts.switching_function.iter().zip(&ts.input).filter(|(s, u)| **s * **u < 0.0).count();
    assert!(agree as f64 > 0.98 * ts.time.len() as f64);
    // last sample is the target at rest
    let k = ts.time.len() - 1;
    assert!((ts.positions[0][k] - 1.0).abs() < 1e-9 && (ts.positions[1][k] - 1.0).abs() < 1e-9);
}

#[test]
fn solve_sampled_series_equal_a_fresh_sampling() {
    let sys = System::benchmark();
    let s = frictopt::solve_sampled(&sys, 5.0, None, 300).unwrap();
    let again = sample(&sys, &s.solution, 300).unwrap();
    assert_eq!(s.series.time.len(), again.time.len());
    let diff = s.series.positions[1].iter().zip(&again.positions[1]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(diff < 1e-12, "{diff}");
    let ign = frictopt::sample_ignored(&sys, &s.solution, 300).unwrap();
    assert_eq!(ign.time.len(), s.ignored.time.len());
    assert!((ign.positions[0].last().unwrap() - s.ignored.positions[0].last().unwrap()).abs() < 1e-12);
}

#[test]
fn velocity_zero_instants_match_an_independent_bisection() {
    // Independent referee: v1(t) on the segment after the first switch, evaluated with the
    // augmented matrix exponential alone (eq. (51)) and bisected to 1e-15; the simulation's
    // Taylor-polynomial root must agree to 1e-12.
    use frictopt::propagation::augmented_exp;
    let sys = System::benchmark();
    let sol = benchmark(1.0);
    let t1 = sol.control_switches[0];
    let (phi, g) = augmented_exp(sys.a(), &(sys.b() * 0.6), t1);
    let x1 = phi * nalgebra::DVector::zeros(4) + g;
    let v = |t: f64| {
        let (phi, g) = augmented_exp(sys.a(), &(sys.b() * -1.4), t - t1);
        (&phi * &x1 + g)[2]
    };
    let (mut lo, mut hi) = (t1, t1 + 1.0);
    assert!(v(lo) > 0.0 && v(hi) < 0.0);
    while hi - lo > 1e-15 {
        let m = 0.5 * (lo + hi);
        if v(m) > 0.0 { lo = m } else { hi = m }
    }
    assert!((sol.velocity_zeros[0] - lo).abs() < 1e-12, "{} vs {lo}", sol.velocity_zeros[0]);
}

#[test]
fn a_manoeuvre_too_long_for_the_stiffness_is_infeasible() {
    // k = 1e4 with m = (1, 2): the exact step is ~3e-5, so a run of 1e3 time units needs
    // ~3e7 steps, beyond the simulation's budget: a typed error, not a hang.
    let sys = System::new(SystemParams { stiffness: vec![1e4], ..Default::default() }).unwrap();
    match Plant::new(&sys).simulate(&Input::bang_bang(1.0, &[500.0]), 1e3) {
        Err(frictopt::SolveError::Infeasible { reason }) => assert!(reason.contains("steps"), "{reason}"),
        other => panic!("{other:?}"),
    }
    // and the solver says so in a typed error too
    assert!(solve(&sys, 1e4, None).is_err());
}

#[test]
fn newton_that_runs_out_of_iterations_says_so() {
    // One iteration from a poor guess cannot reach 1e-13.
    let err = frictopt::frictionless::polish(&System::benchmark(), 1.0, vec![1.0, 2.0, 3.0, 4.0], 1).unwrap_err();
    match err {
        frictopt::SolveError::NotConverged { iterations, residual } => {
            assert_eq!(iterations, 1);
            assert!(residual > 1e-13);
            assert!(err.to_string().contains("did not converge after 1 iterations"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn finds_the_faster_certified_branch_cold_and_from_a_slower_warm_start() {
    // Two points of the page's sliders (m = 1, 2, U = 1) where friction continuation from the
    // frictionless optimum ends on a slower branch (9.5266710518, 14.0302782203, both failing
    // their certificates). Reference final times from an independent computation (direct
    // transcription with CasADi/IPOPT from several starts, then an exact shooting solve of the
    // structure found, checked by two independent stick-slip simulations and Pontryagin's
    // conditions): 9.2017131895 and 13.862384714, both without velocity reversal.
    for (k, fc, d, reference, slower) in [(4.989, 0.145, 6.7266, 9.2017131895, 9.5266710518), (1.9893, 0.0427, 15.841, 13.862384714, 14.0302782203)] {
        let sys = System::new(SystemParams { stiffness: vec![k], friction: fc, ..Default::default() }).unwrap();
        let cold = solve(&sys, d, None).unwrap();
        assert!(close(cold.final_time, reference, 2e-9), "k = {k}: cold t_f = {:.10}", cold.final_time);
        assert!(cold.certificate.certified, "k = {k}: {:?}", cold.certificate.note);
        assert!(cold.velocity_zeros.is_empty() && cold.region == Region::IV, "k = {k}: {:?}", cold.region);
        let slow = cold.candidates.iter().find(|c| close(c.final_time, slower, 1e-6)).unwrap_or_else(|| panic!("k = {k}: slower branch not among {:?}", cold.candidates));
        assert_ne!(slow.certified, Some(true));
        // A warm start that knows only the slower branch, as a page dragged along it would.
        let warm_start = Solution { control_switches: slow.control_switches.clone(), final_time: slow.final_time, displacement: d, ..Default::default() };
        let warm = solve(&sys, d, Some(&warm_start)).unwrap();
        assert!(close(warm.final_time, reference, 2e-9), "k = {k}: warm t_f = {:.10}", warm.final_time);
        assert!(warm.certificate.certified);
    }
}

#[test]
fn the_sweep_and_the_point_solve_give_the_same_answer() {
    // Figure 10's sweep is a chain of warm solves; each of its points must be what a cold solve
    // at that displacement returns (same final time to 1e-9, same region), so the region
    // colours drawn beside a point solve agree with it. The benchmark and an off-benchmark
    // plant of the page's slider box (m = 0.7, 3.1, k = 3.6, U = 1.4, f_c = 0.45).
    for sys in [
        System::benchmark(),
        System::new(SystemParams { masses: vec![0.7, 3.1], stiffness: vec![3.6], u_max: 1.4, friction: 0.45, ..Default::default() }).unwrap(),
    ] {
        let sw = sweep(&sys, 0.5, 14.0, 12).unwrap();
        assert!(sw.failures.is_empty(), "{:?}", sw.failures);
        for p in &sw.points {
            let cold = solve(&sys, p.displacement, None).unwrap();
            assert!(close(p.final_time, cold.final_time, 1e-9 * cold.final_time), "d = {}: sweep {} vs cold {}", p.displacement, p.final_time, cold.final_time);
            assert_eq!(p.region, cold.region, "d = {}", p.displacement);
        }
    }
}

/// Brings a perturbed profile `th` back to the target at rest by Gauss-Newton on the residual
/// run (at most 20 steps), moving along the profiles that reach the target.
fn restore(plant: &Plant, sys: &System, u: f64, d: f64, th: &mut [f64]) {
    for _ in 0..20 {
        let (x, jt) = residual_and_jacobian(plant, u, th);
        let r = x - sys.target(d);
        if r.amax() <= 1e-12 * d {
            break;
        }
        let dt = jt.svd(true, true).solve(&(-r), 1e-14).unwrap();
        th.iter_mut().zip(dt.iter()).for_each(|(t, s)| *t += s);
    }
}

/// The final state of the solver's residual run (the actuated mass may slide through its last
/// stop in the final 1e-4 t_f) and its exact Jacobian, for `theta = [switches, t_f]`.
fn residual_and_jacobian(plant: &Plant, u: f64, theta: &[f64]) -> (nalgebra::DVector<f64>, nalgebra::DMatrix<f64>) {
    let n = theta.len() - 1;
    let input = Input::bang_bang(u, &theta[..n]);
    let traj = plant.simulate_sliding_after(&input, theta[n], theta[n] * (1.0 - 1e-4)).unwrap();
    let j = frictopt::sensitivity::final_state_jacobian(plant, &input, &traj);
    (traj.final_state, j)
}

#[test]
fn a_switch_pair_inserted_where_the_switching_function_has_the_wrong_sign_gives_a_faster_certified_answer() {
    // A slider-box point (light pushed mass, heavy second mass) where no extremal with three
    // switches is certified: the fastest, 4.8229490509, has B^T lambda of the wrong sign by
    // 0.40 on [1.723, 2.480]. A pulse of -U inserted there, and Newton on the final state plus
    // the two extra Pontryagin conditions, give five switches, 4.7661293194, certified and
    // faster (checked below independently of the solver). Its pushed mass sticks, and no cold
    // start landed on a certified extremal, so the descents from the landings run below it as
    // well and end at a faster certified five-switch answer, 4.7072924111.
    let (m1, m2, k, u, fc, d) = (0.1283377226800529, 4.232169155270042, 4.2768026817868305, 3.155856296843995, 0.7796074380011032, 3.823335551595268);
    let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let answer = solve(&sys, d, None).unwrap();
    assert!(answer.certificate.certified, "{:?}", answer.certificate.note);
    assert_eq!(answer.origin, frictopt::Origin::KinkDescent);
    assert_eq!(answer.control_switches.len(), 5);
    assert!(close(answer.final_time, 4.7072924111, 1e-9), "{:.10}", answer.final_time);
    reaches_the_target_by_euler([m1, m2], k, u, fc, d, &answer);
    let three = answer.candidates.iter().filter(|c| c.control_switches.len() == 3).map(|c| c.final_time).fold(f64::INFINITY, f64::min);
    assert!(close(three, 4.8229490509, 1e-9), "{:?}", answer.candidates);
    let inserted = answer.candidates.iter().find(|c| c.origin == frictopt::Origin::SwitchPairInserted).expect("the inserted profile is a candidate");
    let sol = Solution { control_switches: inserted.control_switches.clone(), final_time: inserted.final_time, ..answer.clone() };
    assert_eq!(sol.control_switches.len(), 5, "{:?}", sol.control_switches);
    assert!(close(sol.final_time, 4.7661293194, 1e-9), "{:.10}", sol.final_time);

    // Independently of the solver: the plain simulation ends at the target at rest, and the
    // certificate of that trajectory passes.
    let plant = Plant::new(&sys);
    let input = Input::bang_bang(u, &sol.control_switches);
    let traj = plant.simulate(&input, sol.final_time).unwrap();
    assert!((&traj.final_state - sys.target(d)).amax() <= 1e-10 * d, "{}", traj.final_state);
    assert!(frictopt::certificate::certify(&plant, &traj).certified);

    // And without the costate: the final-time direction lies in the row space of the exact
    // final-state Jacobian (the KKT condition of "minimise t_f over the six times subject to
    // the final state"), i.e. its projection on the Jacobian's null space vanishes.
    let theta: Vec<f64> = sol.control_switches.iter().copied().chain([sol.final_time]).collect();
    let (_, j) = residual_and_jacobian(&plant, u, &theta);
    let mut e = nalgebra::DVector::zeros(6);
    e[5] = 1.0;
    let svd = j.clone().svd(true, true);
    let along = svd.solve(&(&j * &e), 1e-13 * svd.singular_values.max()).unwrap();
    let projected = &e - along;
    assert!(projected.amax() <= 1e-10, "projected gradient {projected}");

    // Second order: moving along the Jacobian's null space (two directions of six times) and
    // back to the target by minimum-norm Gauss-Newton steps only lengthens t_f, by
    // (1/2) eps^2 v^T H v, in every direction tried: a local minimum, not just a stationary
    // point (Pontryagin's conditions cannot tell; see the saddle test below).
    let v_t = svd.v_t.as_ref().unwrap();
    let rows = v_t.rows(0, 4).transpose();
    let mut null: Vec<nalgebra::DVector<f64>> = Vec::new();
    for k in 0..6 {
        let mut v = nalgebra::DVector::zeros(6);
        v[k] = 1.0;
        v -= &rows * (rows.transpose() * &v);
        for b in &null {
            v -= b * b.dot(&v);
        }
        if v.norm() > 1e-6 {
            null.push(v.normalize());
        }
    }
    assert_eq!(null.len(), 2);
    for a in 0..8 {
        let angle = std::f64::consts::PI * a as f64 / 4.0;
        let step = (&null[0] * angle.cos() + &null[1] * angle.sin()) * 1e-3;
        let mut th: Vec<f64> = theta.iter().zip(step.iter()).map(|(t, s)| t + s).collect();
        restore(&plant, &sys, u, d, &mut th);
        let tr = plant.simulate(&Input::bang_bang(u, &th[..5]), th[5]).unwrap();
        assert!((&tr.final_state - sys.target(d)).amax() <= 1e-10 * d, "direction {a}: not restored");
        assert!(th[5] > sol.final_time + 1e-8, "direction {a}: t_f {:.12} vs {:.12}", th[5], sol.final_time);
    }

    // A warm start from the answer finds it again.
    let warm = solve(&sys, d, Some(&answer)).unwrap();
    assert!(close(warm.final_time, answer.final_time, 1e-10) && warm.certificate.certified, "{:.10}", warm.final_time);
}

#[test]
fn a_saddle_among_five_switch_profiles_is_not_certified_and_is_left_for_a_faster_answer() {
    // Here the pulse inserted into the uncertified 11.9145000912 extremal converges to a
    // five-switch profile, 11.8199004590, that passes Pontryagin's conditions but is a saddle
    // of t_f among the profiles that reach the target (checked here as above, independently
    // of the solver: t_f shrinks to second order along one direction). The solver reports
    // that, leaves the saddle downhill and finds a three-switch extremal that no cold start
    // reached, 11.7858503, which is certified.
    let (m1, m2, k, u, fc, d) = (0.5268307709194487, 4.477807070711133, 4.063033969981269, 2.281031239079532, 0.9829820758244056, 12.15713257488775);
    let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let plant = Plant::new(&sys);
    let saddle = [7.525884054011194, 8.75202787497411, 9.002711556971748, 11.292877597274165, 11.386713699460989, 11.819900459012313];
    let traj = plant.simulate(&Input::bang_bang(u, &saddle[..5]), saddle[5]).unwrap();
    assert!((&traj.final_state - sys.target(d)).amax() <= 1e-10 * d);
    assert!(frictopt::certificate::certify(&plant, &traj).certified);
    let (_, j) = residual_and_jacobian(&plant, u, &saddle);
    let svd = j.svd(true, true);
    let rows = svd.v_t.as_ref().unwrap().rows(0, 4).transpose();
    let mut lowest = f64::INFINITY;
    for k in 0..6 {
        let mut v = nalgebra::DVector::zeros(6);
        v[k] = 1.0;
        v -= &rows * (rows.transpose() * &v);
        if v.norm() < 1e-6 {
            continue;
        }
        let v = v.normalize();
        for sign in [1.0, -1.0] {
            let mut th: Vec<f64> = saddle.iter().zip(v.iter()).map(|(t, s)| t + sign * 1e-3 * s).collect();
            restore(&plant, &sys, u, d, &mut th);
            lowest = lowest.min(th[5]);
        }
    }
    assert!(lowest < saddle[5] - 1e-7, "no direction shortens t_f: {lowest:.12}");

    let sol = solve(&sys, d, None).unwrap();
    let three = sol.candidates.iter().find(|c| c.origin == frictopt::Origin::SwitchPairInserted && c.control_switches.len() == 3).expect("the three-switch extremal below the saddle");
    assert!(close(three.final_time, 11.7858503, 1e-6), "{:.10}", three.final_time);
    let traj = plant.simulate(&Input::bang_bang(u, &three.control_switches), three.final_time).unwrap();
    assert!((&traj.final_state - sys.target(d)).amax() <= 1e-10 * d);
    assert!(frictopt::certificate::certify(&plant, &traj).certified);
    // It sticks, and no cold start landed on a certified extremal: the descents from the
    // landings below it end at a faster certified five-switch answer (feasible by the
    // independent Euler simulation).
    assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
    assert_eq!(sol.origin, frictopt::Origin::KinkDescent);
    assert_eq!(sol.control_switches.len(), 5);
    assert!(close(sol.final_time, 11.5257260308, 1e-9), "{:.10}", sol.final_time);
    reaches_the_target_by_euler([m1, m2], k, u, fc, d, &sol);
}

#[test]
fn where_every_start_ends_uncertified_the_kink_descent_certifies_a_faster_answer_before_any_continuation_in_friction() {
    // A point of the stick-slip corner (light pushed mass, heavy load, strong friction) from the
    // 5,000-point coverage run: every cold start and switch-pair insertion ends on uncertified
    // extremals, the fastest the friction-biased 5.5977400352 (its switching function has the
    // wrong sign at t = 3.6447). Until session 28 the continuation from a third of the friction
    // ran first here (eight solves), finding a certified five-switch 5.5779672122, and the
    // descents after it a faster certified 5.4529420551 (a slider path of the coverage run had
    // reached a 5.4566 before they did). Since session 29 the kink descent runs first and
    // reaches the same 5.4529420551 (value from this solver, checked here by its certificate
    // and the independent Euler simulation), so the continuation does not run.
    let sys = System::new(SystemParams {
        masses: vec![0.13859417448991462, 2.699858714202147],
        stiffness: vec![4.053336592340584],
        u_max: 2.7298071686901886,
        friction: 0.8845758916589078,
        ..Default::default()
    })
    .unwrap();
    let d = 6.516523003549372;
    let cold = solve(&sys, d, None).unwrap();
    assert!(cold.certificate.certified, "{:?}", cold.certificate.note);
    assert_eq!(cold.origin, frictopt::Origin::KinkDescent);
    assert_eq!(cold.control_switches.len(), 5);
    assert!(close(cold.final_time, 5.4529420551, 1e-9), "{:.10}", cold.final_time);
    assert!(!cold.candidates.iter().any(|c| c.origin == frictopt::Origin::FromLowerFriction), "the continuation in friction ran");
    let biased = cold.candidates.iter().find(|c| c.origin == frictopt::Origin::FrictionBiased).expect("the friction-biased landing");
    assert!(close(biased.final_time, 5.5977400352, 1e-8), "{:.10}", biased.final_time);
    reaches_the_target_by_euler([0.13859417448991462, 2.699858714202147], 4.053336592340584, 2.7298071686901886, 0.8845758916589078, d, &cold);
    // A warm start from a nearby displacement gives the same answer.
    let near = solve(&sys, 0.99 * d, None).unwrap();
    let warm = solve(&sys, d, Some(&near)).unwrap();
    assert!(close(warm.final_time, cold.final_time, 1e-9 * cold.final_time), "{:.10} vs {:.10}", warm.final_time, cold.final_time);
}

#[test]
fn where_the_kink_descent_leaves_nothing_certified_the_continuation_in_friction_still_runs() {
    // Point 138 of the bench's slider-box sample (seed 11): the cold starts, insertions and
    // the first kink descent leave nothing certified, so the continuation from a third of the
    // friction runs after the descent (its two three-switch extremals are slower and
    // uncertified), and the nearby displacements and the descent again from what they give
    // reach a certified five-switch 11.4491775079 (the same answer as before session 29, when
    // the continuation ran first; value from this solver, checked by its certificate and the
    // independent Euler simulation).
    let (m, k, u, fc, d) = ([0.278802386791231, 4.556753697041083], 1.9933782269941624, 1.4653892795490133, 0.36618180758069685, 9.357427836310443);
    let sys = System::new(SystemParams { masses: m.to_vec(), stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let cold = solve(&sys, d, None).unwrap();
    assert!(cold.candidates.iter().any(|c| c.origin == frictopt::Origin::FromLowerFriction), "the continuation in friction did not run");
    assert!(cold.certificate.certified, "{:?}", cold.certificate.note);
    assert_eq!(cold.origin, frictopt::Origin::KinkDescent);
    assert!(close(cold.final_time, 11.4491775079, 1e-9), "{:.10}", cold.final_time);
    reaches_the_target_by_euler(m, k, u, fc, d, &cold);
}

#[test]
fn a_wide_pulse_at_a_dip_of_the_switching_function_leads_from_a_certified_extremal_to_a_faster_one() {
    // Session 21's one path mismatch of the 5,000-point slider-box run: the cold starts land
    // only on three-switch profiles, the fastest a certified 7.3294153357 whose pushed mass
    // sticks twice, and a slider path reached a faster certified five-switch 7.2709043127
    // (through the nearby-displacement resort and a descent at a point on the way, where
    // nothing landed certified). Pontryagin's conditions hold on both. The switching function
    // of the first dips to a fifth of its largest value at t = 6.87 without changing sign; a
    // wide pulse of the opposite input there, then the descent, ends at the second (the cold
    // solve may reach it first by a kink descent from a slower uncertified landing, as it has
    // since session 26's longer event steps; the dip descent itself is tested in
    // solver::insertion). Values from this solver, checked here by the independent Euler
    // simulation, each profile's certificate and the slider path's answer.
    let (m1, m2, k, u, fc, d) = (0.42373254452311115, 2.5994550216000563, 4.308665325050668, 3.165440055940594, 0.6079533953807464, 12.914518526706575);
    let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let cold = solve(&sys, d, None).unwrap();
    assert!(cold.certificate.certified, "{:?}", cold.certificate.note);
    assert!(matches!(cold.origin, frictopt::Origin::DipDescent | frictopt::Origin::KinkDescent), "{:?}", cold.origin);
    assert_eq!(cold.control_switches.len(), 5);
    assert!(close(cold.final_time, 7.2709043127, 1e-9), "{:.10}", cold.final_time);
    reaches_the_target_by_euler([m1, m2], k, u, fc, d, &cold);
    let three = cold.candidates.iter().find(|c| c.control_switches.len() == 3 && close(c.final_time, 7.3294153357, 1e-9)).expect("the certified three-switch landing");
    let plant = Plant::new(&sys);
    let traj = plant.simulate(&Input::bang_bang(sys.u_max(), &three.control_switches), three.final_time).unwrap();
    assert!((&traj.final_state - sys.target(d)).amax() <= 1e-9 * d);
    assert!(frictopt::certificate::certify(&plant, &traj).certified, "the slower landing is an extremal too");
    assert!(traj.stuck_intervals(1e-9 * three.final_time).len() == 2);
    // The quick solve of a dragged slider (no descents) stays on the slower branch, and a
    // thorough warm start from it gives the cold answer.
    let quick = solve_with(&sys, d, None, Effort::Interactive).unwrap();
    assert!(close(quick.final_time, three.final_time, 1e-9) && quick.certificate.certified, "{:.10}", quick.final_time);
    let warm = solve(&sys, d, Some(&quick)).unwrap();
    assert!(close(warm.final_time, cold.final_time, 1e-9 * cold.final_time), "{:.10} vs {:.10}", warm.final_time, cold.final_time);
}

#[test]
fn a_chain_symmetric_about_the_pushed_mass_is_checked_with_non_unique_costates() {
    // Three equal masses and springs, the middle one pushed: the antisymmetric mode (masses 1
    // and 3 moving against each other) cannot be moved by the input, so the costate conditions
    // leave more than one direction free. The certificate still checks a costate from that
    // null space (the projection of H(0)'s normal) instead of giving up, and when it does not
    // pass, the reason says that the costates are not unique.
    let sys = System::new(SystemParams { masses: vec![1.0; 3], stiffness: vec![1.0; 2], actuated: 2, ..Default::default() }).unwrap();
    let sol = solve(&sys, 1.0, None).unwrap();
    assert!(sol.residual < 1e-9);
    let c = &sol.certificate;
    assert!(c.max_abs_hamiltonian.is_finite(), "the costate was not even computed: {:?}", c.note);
    assert_eq!(c.initial_costate.len(), 6);
    if !c.certified {
        let note = c.note.as_deref().unwrap_or_default();
        assert!(note.contains("costates are not unique"), "{note}");
    }
}

/// The two-mass plant with Coulomb friction on the pushed mass 1, under the bang-bang input
/// starting at `sign U` with `switches`, simulated to `tf` by semi-implicit Euler steps of
/// `dt` with its own stick-slip logic (stuck while `|u - k (x1 - x2)| <= f_c` at `v1 = 0`; a
/// step that reverses `v1` while sliding ends it at 0): an independent check of the exact
/// simulation, first order in `dt`. Returns `[x1, x2, v1, v2]`.
fn euler_stick_slip(m: [f64; 2], k: f64, u: f64, fc: f64, sign: f64, switches: &[f64], tf: f64, dt: f64) -> [f64; 4] {
    let (mut x1, mut x2, mut v1, mut v2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let steps = (tf / dt).ceil() as usize;
    let h = tf / steps as f64;
    for i in 0..steps {
        let t = (i as f64 + 0.5) * h;
        let level = sign * u * if switches.iter().filter(|&&s| s <= t).count() % 2 == 0 { 1.0 } else { -1.0 };
        let spring = k * (x1 - x2);
        let force = level - spring;
        if v1 == 0.0 && force.abs() <= fc {
            // stuck
        } else {
            let dir = if v1 != 0.0 { v1.signum() } else { force.signum() };
            let next = v1 + h * (force - fc * dir) / m[0];
            v1 = if v1 != 0.0 && next.signum() != v1.signum() { 0.0 } else { next };
        }
        v2 += h * spring / m[1];
        x1 += h * v1;
        x2 += h * v2;
    }
    [x1, x2, v1, v2]
}

#[test]
fn where_no_smooth_extremal_is_certified_the_descent_across_kinks_ends_on_a_certified_graze() {
    // Issue #7's stick-slip corner (light pushed mass, heavy load, strong friction): every
    // smooth extremal the starts, insertions and lower-friction continuation find fails its
    // certificate; the fastest, 11.8068180781 (continuation in f_c), has B^T lambda of the
    // wrong sign. A compass search on the profiles that reach the target, from a pulse there,
    // crosses the kinks of t_f (stops of the pushed mass appearing and vanishing) and stops 4%
    // faster where the velocity of the pushed mass just touches zero between two switches (a
    // grazing stop, crate::graze). Newton on the kink (final state, depth 0, one costate
    // condition) lands on a profile that passes Pontryagin's conditions with the costate jump
    // of a graze, rho in [0, 1], and is a minimum along the kink.
    let (m1, m2, k, u, fc, d) = (0.5553971767181186, 2.5761220593887764, 2.9277889772117214, 1.2853454781160514, 0.7454461432411834, 8.648332894235537);
    let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let sol = solve(&sys, d, None).unwrap();
    assert_eq!(sol.origin, frictopt::Origin::KinkDescent, "{:?}", sol.candidates);
    assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
    assert_eq!(sol.certificate.grazes.len(), 1, "{:?}", sol.certificate);
    // (The extremals of the neighbouring displacements tracked here, the nearby-displacement
    // resort, are not among the starts named above.)
    let extremal = sol.candidates.iter().filter(|c| !matches!(c.origin, frictopt::Origin::KinkDescent | frictopt::Origin::FromNearbyDisplacement)).map(|c| c.final_time).fold(f64::INFINITY, f64::min);
    assert!(close(extremal, 11.8068180781, 1e-9), "{:?}", sol.candidates);
    assert!(sol.final_time < 0.97 * extremal, "{} vs {extremal}", sol.final_time);
    // Independently: an Euler run of the sliding dynamics (no events) from the exact state at
    // the window's start shows the velocity of the pushed mass dipping to zero inside it, and
    // not below (to the Euler error): it touches zero.
    let plant = Plant::new(&sys);
    let [a, b] = sol.certificate.grazes[0];
    let traj = plant.simulate(&sol.profile().input(u), sol.final_time).unwrap();
    let x = frictopt::simulation::state_at(&plant, &traj, a);
    let level = sol.profile().input(u).level_at(0.5 * (a + b));
    let (mut p1, mut p2, mut v1, mut v2) = (x[0], x[1], x[2], x[3]);
    let steps = 200_000;
    let h = (b - a) / steps as f64;
    let mut low = f64::INFINITY;
    for _ in 0..steps {
        let spring = k * (p1 - p2);
        let (a1, a2) = ((level - fc - spring) / m1, spring / m2);
        p1 += h * v1 + 0.5 * h * h * a1;
        p2 += h * v2 + 0.5 * h * h * a2;
        v1 += h * a1;
        v2 += h * a2;
        low = low.min(v1);
    }
    let vmax = traj.segments.iter().fold(0.0f64, |m, s| m.max(s.x0[2].abs()));
    println!("graze window [{a:.6}, {b:.6}]: lowest v1 {low:.3e} (largest |v1| {vmax:.3})");
    assert!(low.abs() <= 1e-6 * vmax, "the pushed mass does not touch zero: {low}");

    // The quick solve of a dragged slider (no last resorts) returns the extremal.
    let quick = frictopt::solve_sampled_with(&sys, d, None, 2, frictopt::Effort::Interactive).unwrap().solution;
    assert!(close(quick.final_time, 11.8068180781, 1e-9), "{}", quick.final_time);

    // Independently of the solver: the exact simulation of that input ends at the target at
    // rest, and so does a crude Euler simulation with its own stick-slip logic (to its first-
    // order error; the 4% gain in t_f is 0.5 s).
    let plant = Plant::new(&sys);
    let traj = plant.simulate(&sol.profile().input(u), sol.final_time).unwrap();
    assert!((&traj.final_state - sys.target(d)).amax() <= 1e-9 * d, "{}", traj.final_state);
    let end = euler_stick_slip([m1, m2], k, u, fc, sol.profile().initial_sign, &sol.control_switches, sol.final_time, 2e-6);
    let miss = |end: [f64; 4]| [end[0] - d, end[1] - d, end[2], end[3]].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(miss(end) <= 1e-4 * d, "Euler ends at {end:?}");
    // The check can tell: the same input stopped 1% early misses by far more.
    let early = euler_stick_slip([m1, m2], k, u, fc, sol.profile().initial_sign, &sol.control_switches, 0.99 * sol.final_time, 2e-6);
    println!("Euler miss {:.2e}, stopped 1% early {:.2e}", miss(end), miss(early));
    assert!(miss(early) > 10.0 * miss(end), "{early:?}");
}

#[test]
fn a_certified_graze_is_the_same_answer_cold_and_along_a_slider_path() {
    // A path mismatch of the 5,000-point coverage run (issue #7): the slider path ends on a
    // descent end point 1.3e-4 slower than the cold answer, a certified minimum at a grazing
    // stop. Newton on the kink's equations from that end point, once brought to the target,
    // lands on the cold answer; before, it was tried only from the end as the descent left it.
    let two = |m1: f64, m2: f64, k: f64, u: f64, fc: f64| System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let p = [0.3954697059070079, 4.859068312082068, 2.313283257409059, 0.628126030096838, 0.3647881022855675, 11.637779387521686];
    let start = [0.7712927603698859, 5.0, 1.8540254932989986, 0.25445031837979065, 0.25190581519599275, 11.615891752133706];
    let cold = solve(&two(p[0], p[1], p[2], p[3], p[4]), p[5], None).unwrap();
    assert!(cold.certificate.certified, "{:?}", cold.certificate.note);
    assert_eq!(cold.certificate.grazes.len(), 1, "{:?}", cold.certificate);
    let mut warm = solve(&two(start[0], start[1], start[2], start[3], start[4]), start[5], None).ok();
    for k in 1..=3 {
        let q: Vec<f64> = (0..6).map(|i| if k == 3 { p[i] } else { start[i] + (p[i] - start[i]) * k as f64 / 3.0 }).collect();
        warm = solve(&two(q[0], q[1], q[2], q[3], q[4]), q[5], warm.as_ref()).ok().or(warm);
    }
    let warm = warm.unwrap();
    assert!(warm.certificate.certified, "{:?}", warm.certificate.note);
    assert!(close(warm.final_time, cold.final_time, 1e-9 * cold.final_time), "warm {} cold {}", warm.final_time, cold.final_time);
}

#[test]
fn a_damped_chain_whose_optimum_has_five_switches_is_solved_cold_and_along_a_damping_path() {
    // Before the support-function optimum (src/reachable.rs) this point ended in "did not
    // converge": the continuation of the undamped three-switch frictionless profile in damping
    // ended at a fold, and the whole solve with it. The reference is
    // scripts/damped_min_time_reference.py: the pushed mass slides forwards throughout, so the
    // plant is linear with net input u - f_c; a linear programme over 1,200 input intervals
    // gives five switches, Newton on their Pontryagin conditions the digits.
    let want = [10.188506840736622, 11.073116825583103, 12.068691347068311, 14.544488227193058, 14.690292937220686];
    let (tf, d, c) = (15.267159601315850, 8.796777392188359, 0.3465301517298062);
    let sys = |c: f64| {
        let damping = if c > 0.0 { vec![c] } else { vec![] };
        let params = SystemParams { masses: vec![0.720218414904853, 1.5391316836269335], stiffness: vec![2.4185831969151836], damping, actuated: 2, friction: 0.2298631475359733, u_max: 0.47471138780681654, ..Default::default() };
        System::new(params).unwrap()
    };
    let cold = solve(&sys(c), d, None).unwrap();
    assert!(close(cold.final_time, tf, 1e-9) && cold.certificate.certified, "{cold:?}");
    assert_eq!(cold.control_switches.len(), want.len(), "{cold:?}");
    for (got, want) in cold.control_switches.iter().zip(want) {
        assert!(close(*got, want, 1e-8), "{:?}", cold.control_switches);
    }
    assert!(cold.velocity_zeros.is_empty() && cold.stuck_intervals.is_empty(), "{cold:?}");
    // A damper turned up from nothing, as on the page: three switches while the damping is
    // light, five at the end, the cold answer.
    let mut warm: Option<Solution> = None;
    for j in 0..=8 {
        let s = solve(&sys(c * j as f64 / 8.0), d, warm.as_ref()).unwrap_or_else(|e| panic!("c = {}: {e}", c * j as f64 / 8.0));
        warm = Some(s);
    }
    let warm = warm.unwrap();
    assert!(close(warm.final_time, cold.final_time, 1e-9) && warm.certificate.certified, "{warm:?}");
}

#[test]
fn a_long_damped_manoeuvre_is_certified_to_its_end() {
    // U barely above f_c: the pushed mass creeps forwards for 261 s before the first switch
    // and never stops (the paper's region IV, linear with the net input u - f_c). The costate
    // of the damped mode grows by e^21 over that arc when walked forwards; walked forwards
    // from lambda(0), as the certificate did before, its rounding made B^T lambda change sign
    // at the first switch and the answer "not certified". Reference:
    // scripts/damped_min_time_reference.py (an LP over 2,400 intervals, then Newton on the
    // Pontryagin conditions of the biased linear problem): T = 264.51953505755824, switches
    // 260.9896723852065, 262.18138494497236, 263.5731945782192.
    let params = SystemParams {
        masses: vec![4.13229430116621, 2.359026580615645],
        stiffness: vec![2.455634675055992],
        damping: vec![0.24221206687718377],
        friction: 0.1676918152431042,
        u_max: 0.17044718929131694,
        ..Default::default()
    };
    let sys = System::new(params).unwrap();
    let d = 14.643088466870998;
    let sol = solve(&sys, d, None).unwrap();
    assert!(close(sol.final_time, 264.51953505755824, 1e-9), "{sol:?}");
    for (got, want) in sol.control_switches.iter().zip([260.9896723852065, 262.18138494497236, 263.5731945782192]) {
        assert!(close(*got, want, 1e-8), "{:?}", sol.control_switches);
    }
    assert!(sol.velocity_zeros.is_empty() && sol.stuck_intervals.is_empty(), "{sol:?}");
    assert!(sol.certificate.certified, "{:?}", sol.certificate);
    // The plotted switching function has the sign the input calls for on every sample away
    // from the switches, and H stays 0 along the whole run.
    let series = sample(&sys, &sol, 2000).unwrap();
    let scale = series.switching_function.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for ((t, g), (u, h)) in series.time.iter().zip(&series.switching_function).zip(series.input.iter().zip(&series.hamiltonian)) {
        assert!(h.abs() < 1e-6, "H = {h} at t = {t}");
        if sol.control_switches.iter().all(|s| (t - s).abs() > 1e-3) {
            assert!(-u.signum() * g > 1e-9 * scale, "B^T lambda = {g} under u = {u} at t = {t}");
        }
    }
}

#[test]
fn a_pulse_newton_shrinks_to_nothing_does_not_hide_the_descent() {
    // A damped stick-slip point of the 1,000-point damped coverage run: Newton from the
    // support function's five-switch biased profile converged with two switches 1e-15 apart,
    // the three-switch input written with an empty pulse. That profile (11.50305, with a
    // stick) was chosen, carried two switch conditions at one instant, failed its certificate,
    // and the kink descent could not start from it. Without the empty pulse the descent runs
    // and ends at a certified answer on a grazing stop, faster.
    let params = SystemParams {
        masses: vec![0.5553971767181186, 2.5761220593887764],
        stiffness: vec![2.9277889772117214],
        damping: vec![0.2951932676139462],
        friction: 0.7454461432411834,
        u_max: 1.2853454781160514,
        ..Default::default()
    };
    let sys = System::new(params).unwrap();
    let d = 8.648332894235537;
    let sol = solve(&sys, d, None).unwrap();
    assert!(sol.certificate.certified, "{sol:?}");
    assert!(sol.final_time < 11.5030 - 1e-3, "{sol:?}");
    for c in &sol.candidates {
        assert!(c.control_switches.windows(2).all(|w| w[1] - w[0] > 1e-6 * c.final_time), "an empty pulse in {c:?}");
    }
    let plant = Plant::new(&sys);
    let run = plant.simulate(&Input::bang_bang(sys.u_max(), &sol.control_switches), sol.final_time).unwrap();
    assert!((&run.final_state - sys.target(d)).amax() <= 1e-9 * d, "{:?}", run.final_state);
}

/// The crude Euler simulation with its own stick-slip logic ([`euler_stick_slip`], step
/// `2e-6`) ends at the target at rest under `sol`'s input (to its first-order error), and the
/// same input stopped 1% early misses by far more: `sol` is a feasible manoeuvre, found
/// independently of the solver's exact simulation.
fn reaches_the_target_by_euler(m: [f64; 2], k: f64, u: f64, fc: f64, d: f64, sol: &Solution) {
    let miss = |end: [f64; 4]| [end[0] - d, end[1] - d, end[2], end[3]].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let sign = sol.profile().initial_sign;
    let end = euler_stick_slip(m, k, u, fc, sign, &sol.control_switches, sol.final_time, 2e-6);
    let early = euler_stick_slip(m, k, u, fc, sign, &sol.control_switches, 0.99 * sol.final_time, 2e-6);
    println!("t_f {:.10} ({} switches): Euler miss {:.2e}, stopped 1% early {:.2e}", sol.final_time, sol.control_switches.len(), miss(end), miss(early));
    assert!(miss(end) <= 1e-4 * d && miss(early) > 10.0 * miss(end), "t_f {}: {end:?} {early:?}", sol.final_time);
}

#[test]
fn a_certified_extremal_is_not_the_answer_where_a_faster_profile_exists() {
    // A path mismatch of the 5,000-point coverage run (issue #7), in the corner of a light
    // pushed mass on a stiff spring under strong friction: the cold solve's only extremal was
    // the friction continuation's three-switch 6.0802135838, certified (Pontryagin's
    // conditions are necessary only), while a slider path reached a faster three-switch
    // extremal (6.0214169800, not certified: the pushed mass reverses while braking, so the
    // linear biased plant has no such branch) and from it a certified five-switch answer.
    // Newton on the plant with friction from the rigid-body bang-bang with its pulse pair in
    // the braking arc (origin BrakingPulses) now finds that branch cold.
    let (m1, m2, k, u, fc, d) = (0.11627557862580754, 3.8693690903687066, 3.8293168711801604, 2.247146003774515, 0.6639537929037312, 4.7326268277070085);
    let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let cold = solve(&sys, d, None).unwrap();
    assert!(cold.certificate.certified, "{:?}", cold.certificate.note);
    let slower = cold.candidates.iter().find(|c| close(c.final_time, 6.0802135838, 1e-9)).unwrap_or_else(|| panic!("the certified three-switch extremal is not among {:?}", cold.candidates));
    assert_eq!(slower.control_switches.len(), 3);
    assert!(cold.candidates.iter().any(|c| c.origin == frictopt::Origin::BrakingPulses && close(c.final_time, 6.02141698, 1e-8)), "{:?}", cold.candidates);
    assert!(cold.final_time < 0.98 * slower.final_time, "{} vs {}", cold.final_time, slower.final_time);
    // Independently of the solver: a crude Euler simulation with its own stick-slip logic
    // ends at the target at rest under the faster input; so the certified 6.0802 is no optimum.
    reaches_the_target_by_euler([m1, m2], k, u, fc, d, &cold);
    // A slider step of 1% in d from here, warm-started from this answer as the page does,
    // gives what a cold solve gives there. (A warm start that knows only the slower certified
    // extremal keeps it: the cold starts are skipped where every tracked branch is still there
    // and certified; the slider paths of the coverage run measure what that leaves.)
    let warm = solve(&sys, 1.01 * d, Some(&cold)).unwrap();
    let again = solve(&sys, 1.01 * d, None).unwrap();
    assert!(close(warm.final_time, again.final_time, 1e-9 * again.final_time), "warm {} vs cold {}", warm.final_time, again.final_time);
    assert!(warm.certificate.certified, "{:?}", warm.certificate.note);
}

#[test]
fn where_a_slower_extremal_fails_its_certificate_the_cold_solve_descends_from_it_below_the_certified_one() {
    // A path mismatch of the 5,000-point coverage run (issue #7, session 18): the cold solve
    // answered the certified three-switch friction-biased extremal 8.8179826624, while a
    // slider path reached a certified five-switch profile 8.7166102898 (that route's value,
    // before this change). The cold starts land on a slower three-switch extremal too
    // (8.8924), which fails its certificate; the kink-crossing descent from it ends at the
    // faster certified profile.
    let (m1, m2, k, u, fc, d) = (0.448755028947719, 2.927961045161198, 4.694370168995773, 2.375103905312941, 0.6676802861743899, 12.144830895603844);
    let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let cold = solve(&sys, d, None).unwrap();
    assert!(cold.certificate.certified, "{:?}", cold.certificate.note);
    assert_eq!(cold.control_switches.len(), 5, "{:?}", cold.control_switches);
    assert!(close(cold.final_time, 8.7166102898, 1e-9 * d), "t_f {} ({:?})", cold.final_time, cold.candidates);
    let slower = cold.candidates.iter().find(|c| close(c.final_time, 8.8179826624, 1e-8 * d)).unwrap_or_else(|| panic!("the three-switch extremal is not among {:?}", cold.candidates));
    assert_eq!(slower.control_switches.len(), 3);
    // Independently of the solver, as above: the Euler stick-slip simulation ends at the
    // target under the faster input.
    reaches_the_target_by_euler([m1, m2], k, u, fc, d, &cold);
    // A warm start that knows only the slower branch, as a slider path brought it before this
    // change (the certified 8.8180 first, the failing 8.8924 after it): the warm solve runs
    // the cold starts and their descents as well (the answer reverses or sticks and a slower
    // candidate is not known to be certified), here and after a 1% step in d.
    let mut from_slower = cold.clone();
    let third = cold.candidates.iter().find(|c| c.control_switches.len() == 3 && c.final_time > slower.final_time).expect("a slower three-switch extremal").clone();
    from_slower.control_switches = slower.control_switches.clone();
    from_slower.final_time = slower.final_time;
    from_slower.origin = slower.origin;
    from_slower.jacobian = None;
    from_slower.candidates = vec![Candidate { certified: Some(true), ..slower.clone() }, third];
    for step in [1.0, 1.01] {
        let warm = solve(&sys, step * d, Some(&from_slower)).unwrap();
        let again = solve(&sys, step * d, None).unwrap();
        assert!(close(warm.final_time, again.final_time, 1e-9 * again.final_time), "d x {step}: warm {} vs cold {}", warm.final_time, again.final_time);
        assert!(warm.certificate.certified && warm.final_time < slower.final_time, "d x {step}: {} {:?}", warm.final_time, warm.certificate.note);
    }
}

#[test]
fn where_no_start_reaches_the_target_the_answers_at_nearby_displacements_give_one() {
    // The one point of the 5,000-point slider-box coverage run without an answer (issue #7;
    // light pushed mass, heavy load): every start, the switch-pair insertion and the
    // lower-friction continuation ended off the target (the closest by 9.7e-4), while the
    // problems at 0.99 d and 1.01 d have answers. Tracked from them to d, then the kink
    // descent, the cold solve has a certified five-switch answer (value from this solver;
    // feasible by the independent Euler stick-slip simulation).
    let (m1, m2, k, u, fc, d) = (0.10406956531645821, 3.730847695543465, 3.0463745230626698, 0.5943723014466412, 0.3574891977414586, 9.281550430873983);
    let sys = System::new(SystemParams { masses: vec![m1, m2], stiffness: vec![k], u_max: u, friction: fc, ..Default::default() }).unwrap();
    let sol = solve(&sys, d, None).unwrap();
    assert!(sol.certificate.certified, "{:?}", sol.certificate.note);
    assert_eq!(sol.control_switches.len(), 5);
    assert!(close(sol.final_time, 19.1029437580, 1e-8), "{:.10}", sol.final_time);
    assert!(sol.candidates.iter().any(|c| c.origin == frictopt::Origin::FromNearbyDisplacement), "{:?}", sol.candidates);
    let plant = Plant::new(&sys);
    let traj = plant.simulate(&Input::bang_bang(u, &sol.control_switches), sol.final_time).unwrap();
    assert!((&traj.final_state - sys.target(d)).amax() <= 1e-9 * d);
    reaches_the_target_by_euler([m1, m2], k, u, fc, d, &sol);
}
