#![cfg(not(target_arch = "wasm32"))]
//! Event instants of the exact simulation against an independent bracketing search.
//!
//! The simulation finds its events (the actuated velocity reaching zero while sliding, the
//! spring force on a stuck mass reaching the friction level) as roots of Taylor polynomials on
//! short steps. Here every segment of a trajectory is re-propagated from its start state with
//! the augmented matrix exponential (eq. (51)) on a fine grid, the first sign change of the
//! event function is bisected with the exponential, and the two must agree: every event at the
//! instant the exponential gives, and no sign change inside a segment that the simulation did
//! not stop at.

use frictopt::propagation::augmented_exp;
use frictopt::simulation::{EventKind, Input, Mode, Plant, Segment, Trajectory};
use frictopt::{System, SystemParams};
use nalgebra::DVector;
use proptest::prelude::*;

/// Largest disagreement accepted between an event instant of the simulation and of the
/// independent search (both resolve roots to ~1e-15; the margin covers slow crossings).
const TIME_TOL: f64 = 1e-10;

/// The event function of a segment's mode at state `x`, positive inside the segment:
/// `sigma v_s` while sliding, `f_s + margin - |F + u|` while stuck, where `F` is the spring and
/// damper force on the actuated mass and the margin `1e-12 U` is the simulation's breakaway
/// threshold (`Plant::breakaway_margin`).
fn event_function(sys: &System, seg: &Segment, x: &DVector<f64>) -> f64 {
    match seg.mode {
        Mode::Sliding(sigma) => sigma * x[sys.velocity_index()],
        Mode::Stuck => sys.static_friction() + 1e-12 * sys.u_max() - (sys.coupling_force(x) + seg.u).abs(),
    }
}

/// The state `tau` after the start of `seg`, from its start state by one augmented
/// exponential.
fn exact_state(plant: &Plant, seg: &Segment, tau: f64) -> DVector<f64> {
    let (a, f) = plant.dynamics(seg.mode, seg.u);
    let (phi, gamma) = augmented_exp(a, &f, tau);
    phi * &seg.x0 + gamma
}

/// What the independent search saw on a segment.
struct Scan {
    /// First `tau` in `(0, horizon]` where the event function is `<= 0`, bisected to ~1e-15.
    first_root: Option<f64>,
    /// Smallest event function value on the grid strictly inside `interior`.
    interior_min: f64,
    /// Largest size of the event function on the grid (its scale).
    scale: f64,
}

/// Scans `seg` on `[0, horizon]` with `cells` equal grid cells (the grid state advanced from the
/// start state by the exact exponential of one cell) and bisects the first cell where the event
/// function turns `<= 0`, evaluating it there with the exponential from the segment's start.
///
/// The chain is first translated so that mass 1 starts at 0: the flow of either mode commutes
/// with a rigid translation (springs and dampers see only differences, and a stuck mass stays
/// where it is), and without the translation a chain that has drifted far would carry the
/// rounding of its large positions into the velocity being tested.
fn scan(plant: &Plant, seg: &Segment, horizon: f64, cells: usize, interior: (f64, f64)) -> Scan {
    let sys = plant.system();
    let mut seg = seg.clone();
    let offset = seg.x0[0];
    seg.x0.rows_mut(0, sys.masses()).add_scalar_mut(-offset);
    let seg = &seg;
    let (a, f) = plant.dynamics(seg.mode, seg.u);
    let h = horizon / cells as f64;
    let (phi, gamma) = augmented_exp(a, &f, h);
    let mut x = seg.x0.clone();
    let mut out = Scan { first_root: None, interior_min: f64::INFINITY, scale: 0.0 };
    for i in 1..=cells {
        let tau = h * i as f64;
        // Re-anchored on a direct exponential every 64 cells, so that the rounding of repeated
        // steps (about `cells eps |x|`) stays below the sign test's `1e-12` of `|v_s|`.
        x = if i % 64 == 0 { exact_state(plant, seg, tau) } else { &phi * &x + &gamma };
        let g = event_function(sys, seg, &x);
        out.scale = out.scale.max(g.abs());
        if tau > interior.0 && tau < interior.1 {
            out.interior_min = out.interior_min.min(g);
        }
        if g <= 0.0 && out.first_root.is_none() {
            let (mut lo, mut hi) = (tau - h, tau);
            while hi - lo > 1e-15 * hi.max(1e-300) {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if event_function(sys, seg, &exact_state(plant, seg, mid)) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.first_root = Some(hi);
        }
    }
    out
}

/// Grid cells for `length` of a segment: 2000, or enough for a cell to be below 1/50 of the
/// fastest vibration period (bounded below by `2 pi / ||A||_1`, since every eigenvalue of `A`
/// is at most its norm).
fn cells_for(sys: &System, length: f64) -> usize {
    let norm = sys.a().column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let cell = 2.0 * std::f64::consts::PI / norm / 50.0;
    ((length / cell).ceil() as usize).max(2000)
}

/// Checks every segment of `traj` against the independent search: the event ending a segment
/// (a velocity zero while sliding, a breakaway by the springs while stuck) at the first sign
/// change of the event function to [`TIME_TOL`], no sign change before the end of a segment
/// ended by a control switch or the end of the run, `sigma v_s` not below `-1e-12` of its size
/// inside a sliding segment (more than [`TIME_TOL`] from its ends), and each segment's start
/// state the exact continuation of the last.
fn check_events(plant: &Plant, traj: &Trajectory) -> Result<(), TestCaseError> {
    let sys = plant.system();
    let q = sys.velocity_index();
    // Every event but a breakaway by a switch closes one segment (the last segment closes at
    // the end of the run).
    let closing: Vec<_> = traj.events.iter().filter(|e| !matches!(e.kind, EventKind::Breakaway { by_switch: true })).collect();
    prop_assert_eq!(closing.len() + 1, traj.segments.len());
    for (i, seg) in traj.segments.iter().enumerate() {
        let length = seg.end - seg.start;
        let event = closing.get(i).map(|e| e.kind);
        if let Some(e) = closing.get(i) {
            prop_assert_eq!(e.time, seg.end);
            if let EventKind::VelocityZero { sticks, .. } = e.kind {
                // The mass stays stuck exactly when the applied force is within the static
                // friction (plus the simulation's breakaway margin).
                let force = sys.coupling_force(traj.event_state(e)) + seg.u;
                let within = force.abs() <= sys.static_friction() + 1e-12 * sys.u_max();
                prop_assert_eq!(sticks, within, "segment {}: |F + u| = {} against f_s = {}", i, force.abs(), sys.static_friction());
            }
        }
        let ends_in_event = match (seg.mode, event) {
            (Mode::Sliding(_), Some(EventKind::VelocityZero { .. })) => true,
            (Mode::Stuck, Some(EventKind::Breakaway { by_switch: false })) => true,
            (_, Some(EventKind::ControlSwitch)) | (_, None) => false,
            (mode, kind) => return Err(TestCaseError::fail(format!("segment {i}: {mode:?} ended by {kind:?}"))),
        };
        if length > 0.0 {
            // Scan a little past the end so that an event at the end is bracketed.
            let cells = cells_for(sys, length);
            let horizon = length * (1.0 + 2.0 / cells as f64);
            // The interior stops TIME_TOL short of either end: an event instant within TIME_TOL
            // (checked above) leaves the wrong sign only there.
            let s = scan(plant, seg, horizon, cells + 2, (TIME_TOL, length - TIME_TOL));
            if ends_in_event {
                let root = s.first_root.ok_or_else(|| TestCaseError::fail(format!("segment {i}: event at {} without a sign change", seg.end)))?;
                prop_assert!(
                    (root - length).abs() <= TIME_TOL,
                    "segment {} ({:?} from {}): event at {}, independent search {} (difference {:e})",
                    i, seg.mode, seg.start, seg.end, seg.start + root, seg.start + root - seg.end
                );
            } else if let Some(root) = s.first_root {
                prop_assert!(
                    root >= length - TIME_TOL,
                    "segment {} ({:?} from {} to {}): missed event at {}",
                    i, seg.mode, seg.start, seg.end, seg.start + root
                );
            }
            if let Mode::Sliding(sigma) = seg.mode {
                prop_assert!(
                    s.interior_min >= -1e-12 * s.scale,
                    "segment {} (sliding {} from {} to {}): sigma v_s dips to {:e} of scale {:e}",
                    i, sigma, seg.start, seg.end, s.interior_min, s.scale
                );
            }
        }
        if let Some(next) = traj.segments.get(i + 1) {
            let mut x = exact_state(plant, seg, length);
            if ends_in_event {
                // v_s is set to exactly zero at a velocity zero
                prop_assert!(x[q].abs() <= 1e-9 * (1.0 + x.amax()), "segment {}: v_s = {:e} at its velocity zero", i, x[q]);
                x[q] = 0.0;
            }
            let err = (&x - &next.x0).amax();
            prop_assert!(err <= 1e-9 * (1.0 + x.amax()), "segment {}: start of the next segment off by {:e}", i + 1, err);
        }
    }
    Ok(())
}

/// The system of the bug report: a light actuated mass on a heavy one, low friction.
fn reported_system() -> System {
    System::new(SystemParams {
        masses: vec![0.19825286288892754, 1.5959925057651068],
        stiffness: vec![3.11533373429854],
        u_max: 0.12075955712472589,
        friction: 0.010109963803129084,
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn first_velocity_zero_under_constant_input_is_at_the_exponentials_root() {
    // Constant +U from rest: mass 1 slides forward until the spring stops it. The reference
    // instant is the first sign change of v1 on the first sliding segment, from the augmented
    // exponential on a grid of 20000 cells over [0, 2] and bisection; the bug report's value
    // from the same construction is 0.8579542686 (the simulation used to report 0.8632444,
    // the end of the quarter step the root lies in, where v1 is already -0.002).
    let sys = reported_system();
    let plant = Plant::new(&sys);
    let u = sys.u_max();
    let traj = plant.simulate(&Input { times: vec![], levels: vec![u] }, 2.0).unwrap();
    let first = traj.events.iter().find(|e| matches!(e.kind, EventKind::VelocityZero { .. })).expect("a velocity zero");
    let sliding = Segment { start: 0.0, end: 2.0, x0: DVector::zeros(4), u, mode: Mode::Sliding(1.0) };
    let reference = scan(&plant, &sliding, 2.0, 20_000, (0.0, 2.0)).first_root.expect("v1 changes sign before t = 2");
    assert!((reference - 0.8579542686).abs() < 1e-9, "reference {reference}");
    assert!((first.time - reference).abs() < 1e-10, "simulation {}, exponential {reference}", first.time);
    assert_eq!(traj.event_state(first)[sys.velocity_index()], 0.0);
    check_events(&plant, &traj).unwrap();
}

/// Log-uniform in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// A random chain (2-4 masses and springs each over 0.05..20, sometimes damped, any mass
/// actuated, friction up to 0.9 U) and a bang-bang input with up to 4 switches at random
/// instants of a run of 0.5..6 time units.
fn case() -> impl Strategy<Value = (SystemParams, Input, f64)> {
    (2usize..=4)
        .prop_flat_map(|p| {
            (
                prop::collection::vec(log_uniform(0.05, 20.0), p),
                prop::collection::vec(log_uniform(0.05, 20.0), p - 1),
                prop_oneof![Just(vec![]), prop::collection::vec(0.0..0.5f64, p - 1)],
                1..=p,
                log_uniform(0.1, 10.0),
                0.0..0.9f64,
                prop_oneof![Just(1.0), 1.0..1.6f64],
                prop::collection::vec(0.0..1.0f64, 0..=4),
                0.5..6.0f64,
                any::<bool>(),
            )
        })
        .prop_map(|(masses, stiffness, damping, actuated, u_max, ratio, static_ratio, fractions, t_end, negative)| {
            let friction = ratio * u_max;
            // Static friction f_s = f_c (the paper's model) or up to 1.6 f_c, below U.
            let static_friction = (static_ratio > 1.0).then(|| (static_ratio * friction).min(0.95 * u_max));
            let params = SystemParams { masses, stiffness, damping, actuated, friction, static_friction, u_max };
            let mut times: Vec<f64> = fractions.iter().map(|f| f * t_end).collect();
            times.sort_by(f64::total_cmp);
            let sign = if negative { -1.0 } else { 1.0 };
            let levels = (0..=times.len()).map(|i| if i % 2 == 0 { sign * u_max } else { -sign * u_max }).collect();
            (params, Input { times, levels }, t_end)
        })
}

proptest! {
    // 1000 cases: about 6 s in the dev profile (a 40000-case release run passed too).
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn every_event_instant_matches_an_independent_exponential_search((params, input, t_end) in case()) {
        let sys = System::new(params).unwrap();
        let plant = Plant::new(&sys);
        // A chattering stick-slip cycle is refused by design; nothing to compare then.
        let Ok(traj) = plant.simulate(&input, t_end) else { return Ok(()) };
        check_events(&plant, &traj)?;
    }
}

#[test]
#[ignore = "timing: run with --release -- --ignored --nocapture"]
fn simulation_of_the_benchmark_timing() {
    let plant = Plant::new(&System::benchmark());
    let input = Input::bang_bang(1.0, &[1.8164, 3.1498, 4.4047]);
    let mut best = f64::INFINITY;
    for _ in 0..20 {
        let start = std::time::Instant::now();
        let n = 2000;
        for _ in 0..n {
            std::hint::black_box(plant.simulate(std::hint::black_box(&input), 5.2298).unwrap());
        }
        best = best.min(start.elapsed().as_secs_f64() / n as f64);
    }
    println!("one simulation of the benchmark: {:.2} us (best of 20 x 2000)", best * 1e6);
}
