//! Sampled time series of a solution: states, actual and net input, switching function and
//! Hamiltonian on a uniform grid, with every event instant included from both sides so that
//! jumps plot as vertical edges.

use nalgebra::DVector;

use crate::costate::{costate_matrix, jump_in};
use crate::error::SolveError;
use crate::model::System;
use crate::propagation::Flow;
use crate::simulation::{Input, Mode, Plant, Trajectory};
use crate::solution::{IgnoredSeries, Solution, TimeSeries};

/// Smallest and largest number of uniform samples accepted.
pub const SAMPLE_RANGE: (usize, usize) = (2, 20_000);

pub(crate) fn check_samples(n: usize) -> Result<(), SolveError> {
    if !(SAMPLE_RANGE.0..=SAMPLE_RANGE.1).contains(&n) {
        return Err(crate::error::ParameterError::new(
            "samples",
            format!("must be between {} and {}, got {n}", SAMPLE_RANGE.0, SAMPLE_RANGE.1),
        )
        .into());
    }
    Ok(())
}

/// Samples a solution of `system` at `n` uniform instants on `[0, t_f]` plus its events.
///
/// Re-simulates the solution's bang-bang input exactly; the costates come from the solution's
/// certificate. Returns `Err` when `n` is out of [`SAMPLE_RANGE`] or the solution's times are
/// not admissible for the simulation.
pub fn sample(system: &System, solution: &Solution, n: usize) -> Result<TimeSeries, SolveError> {
    check_samples(n)?;
    let plant = Plant::new(system);
    let traj = plant.simulate(&Input::bang_bang(system.u_max(), &solution.control_switches), solution.final_time)?;
    let c = &solution.certificate;
    let costate = (c.initial_costate.len() == system.dim()).then_some((&c.initial_costate[..], &c.stuck_jumps[..]));
    Ok(sample_trajectory(&plant, &crate::graze::costate_run(&plant, &traj, c), costate, n))
}

/// The friction-ignored run (Figure 5, top): the frictionless optimum's input applied to the
/// plant with friction up to its final time, then the input off for two periods of the
/// slowest flexible mode so the residual vibration shows.
pub fn sample_ignored(system: &System, solution: &Solution, n: usize) -> Result<IgnoredSeries, SolveError> {
    check_samples(n)?;
    let plant = Plant::new(system);
    let tf = solution.frictionless.final_time;
    let traj = crate::ignored::run(&plant, &solution.frictionless.control_switches, tf)?;
    Ok(crate::ignored::series(&plant, &traj, tf, n))
}

/// Samples a simulated trajectory. With `costate = Some((lambda0, nu))` the switching function
/// and the Hamiltonian are sampled too (zeros otherwise).
pub(crate) fn sample_trajectory(plant: &Plant, traj: &Trajectory, costate: Option<(&[f64], &[f64])>, n: usize) -> TimeSeries {
    let sys = plant.system();
    let p = sys.masses();
    let q = sys.velocity_index();
    let fc = sys.friction();
    let dt = traj.end / (n - 1) as f64;
    let mut out = TimeSeries {
        positions: vec![Vec::with_capacity(n + 16); p],
        velocities: vec![Vec::with_capacity(n + 16); p],
        ..Default::default()
    };
    let mut lambda = costate.map(|(l0, _)| DVector::from_column_slice(l0));
    let jumps = costate.map(|(_, nu)| nu).unwrap_or(&[]);
    let mut stick = 0;
    // Flows cached by mode and input level (a bang-bang run has at most five).
    let mut state_flows: Vec<(Mode, f64, Flow)> = Vec::new();
    let mut costate_flows: Vec<(bool, Flow)> = Vec::new();
    let zero = DVector::zeros(sys.dim());
    let mut tmp = zero.clone();
    let mut drift = zero.clone();
    for (k, seg) in traj.segments.iter().enumerate() {
        if let (Some(l), true) = (lambda.as_mut(), k > 0) {
            jump_in(plant, traj, k).apply(plant, l, jumps, &mut stick);
        }
        // Zero-length segments carry only jumps; slivers at rounding level (a stop found a hair
        // before t_f) are not sampled either, so the last sample shows the motion's own input.
        if seg.end - seg.start <= 1e-12 * traj.end {
            continue;
        }
        let stuck = seg.mode == Mode::Stuck;
        let fi = match state_flows.iter().position(|(m, u, _)| *m == seg.mode && *u == seg.u) {
            Some(i) => i,
            None => {
                state_flows.push((seg.mode, seg.u, plant.flow(seg.mode, seg.u, dt)));
                state_flows.len() - 1
            }
        };
        // The costate's flow only when there is a costate to propagate.
        let cflow = match &lambda {
            None => None,
            Some(_) => Some(match costate_flows.iter().position(|(s, _)| *s == stuck) {
                Some(i) => i,
                None => {
                    costate_flows.push((stuck, Flow::new(costate_matrix(plant, seg.mode), zero.clone(), dt)));
                    costate_flows.len() - 1
                }
            }),
        }
        .map(|i| &costate_flows[i].1);
        let flow = &state_flows[fi].2;
        // Sample instants: the segment's start, the grid points strictly inside, its end.
        let first = (seg.start / dt).floor() as usize + 1;
        let mut times = vec![seg.start];
        let mut g = first;
        while (g as f64) * dt < seg.end - 1e-12 * dt {
            times.push(g as f64 * dt);
            g += 1;
        }
        times.push(seg.end);
        let mut x = seg.x0.clone();
        let mut l = lambda.clone();
        let mut t_prev = seg.start;
        for &t in &times {
            let tau = t - t_prev;
            if tau > 0.0 {
                flow.advance_mut(&mut x, tau, &mut tmp);
                if stuck {
                    x[q] = 0.0;
                }
                if let (Some(lv), Some(cf)) = (l.as_mut(), cflow) {
                    cf.advance_mut(lv, tau, &mut tmp);
                }
            }
            t_prev = t;
            let u_net = match seg.mode {
                Mode::Sliding(sigma) => seg.u - fc * sigma,
                Mode::Stuck => -sys.coupling_force(&x),
            };
            out.time.push(t);
            out.input.push(seg.u);
            out.net_input.push(u_net);
            match &l {
                Some(lv) => {
                    // H = 1 + lambda^T (A_mode x + f_mode)
                    drift.copy_from(flow.f());
                    drift.gemv(1.0, flow.a(), &x, 1.0);
                    out.switching_function.push(sys.b().dot(lv));
                    out.hamiltonian.push(1.0 + lv.dot(&drift));
                }
                None => {
                    out.switching_function.push(0.0);
                    out.hamiltonian.push(0.0);
                }
            }
            for i in 0..p {
                out.positions[i].push(x[i]);
                out.velocities[i].push(x[p + i]);
            }
        }
        if let Some(lv) = lambda.as_mut() {
            *lv = l.expect("propagated alongside");
        }
    }
    out
}
