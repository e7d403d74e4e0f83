//! Sampled time series of a solution: states, actual and net input, switching function and
//! Hamiltonian on a uniform grid, with every event instant included from both sides so that
//! jumps plot as vertical edges.

use nalgebra::{DVector, DVectorView};

use crate::costate::{costate_matrix, segment_costates, transitions};
use crate::error::SolveError;
use crate::model::System;
use crate::propagation::{Flow, TaylorScratch};
use crate::simulation::{Input, Mode, Plant, Trajectory};
use crate::solution::{Certificate, IgnoredSeries, Solution, TimeSeries};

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
    Ok(sample_with_costates(&plant, &traj, &solution.certificate, n))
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

/// Samples `traj` with the costates of its `certificate` (on the run they live on,
/// [`crate::graze::costate_run`]); without them (a robust certificate's are of the doubled
/// system) the switching function and the Hamiltonian are zeros.
pub(crate) fn sample_with_costates(plant: &Plant, traj: &Trajectory, certificate: &Certificate, n: usize) -> TimeSeries {
    let run = crate::graze::costate_run(plant, traj, certificate);
    let costates = (certificate.final_costate.len() == plant.system().dim())
        .then(|| segment_costates(plant, &run, &transitions(plant, &run), &certificate.final_costate, &certificate.stuck_jumps))
        .flatten();
    sample_trajectory(plant, &run, costates.as_deref(), n)
}

/// Samples a simulated trajectory. With `costates` (each segment's costate at its start, after
/// its jump, and at its end: [`segment_costates`]) the switching function and the Hamiltonian
/// are sampled too (zeros otherwise).
pub(crate) fn sample_trajectory(plant: &Plant, traj: &Trajectory, costates: Option<&[[DVector<f64>; 2]]>, n: usize) -> TimeSeries {
    let sys = plant.system();
    let p = sys.masses();
    let q = sys.velocity_index();
    let fc = sys.friction();
    let dt = traj.end / (n - 1) as f64;
    // Every column gets the grid plus two instants per segment (its start and end), so that
    // no push reallocates (the page samples 400 instants on every drag step).
    let len = n + 2 * traj.segments.len();
    let column = || Vec::with_capacity(len);
    let mut out = TimeSeries {
        time: column(),
        input: column(),
        net_input: column(),
        switching_function: column(),
        hamiltonian: column(),
        positions: (0..p).map(|_| column()).collect(),
        velocities: (0..p).map(|_| column()).collect(),
    };
    // Flows cached by mode and input level (a bang-bang run has at most five).
    let mut state_flows: Vec<(Mode, f64, Flow)> = Vec::new();
    let mut costate_flows: Vec<(bool, Flow)> = Vec::new();
    let zero = DVector::zeros(sys.dim());
    let mut scratch = TaylorScratch::new(sys.dim());
    let mut drift = zero.clone();
    let mut costate_buffer: Vec<f64> = Vec::new();
    let mut times: Vec<f64> = Vec::new();
    for (k, seg) in traj.segments.iter().enumerate() {
        let lambda = costates.and_then(|c| c.get(k)).map(|[_, end]| end);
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
        let cflow = match lambda {
            None => None,
            Some(_) => Some(match costate_flows.iter().position(|(s, _)| *s == stuck) {
                Some(i) => i,
                None => {
                    costate_flows.push((stuck, Flow::new(-costate_matrix(plant, seg.mode), zero.clone(), dt)));
                    costate_flows.len() - 1
                }
            }),
        }
        .map(|i| &costate_flows[i].1);
        let flow = &state_flows[fi].2;
        // Sample instants: the segment's start, the grid points strictly inside, its end.
        let first = (seg.start / dt).floor() as usize + 1;
        times.clear();
        times.push(seg.start);
        let mut g = first;
        while (g as f64) * dt < seg.end - 1e-12 * dt {
            times.push(g as f64 * dt);
            g += 1;
        }
        times.push(seg.end);
        // The costate at the sample instants, walked back from the segment's end (see
        // crate::costate: forwards, a long damped arc multiplies rounding by e^{zeta omega tau}).
        // (into one buffer kept across segments: the page samples 400 instants per drag step)
        let dim = sys.dim();
        let here = match lambda.zip(cflow) {
            Some((end, cf)) => {
                let mut l = end.clone();
                costate_buffer.resize(dim * times.len(), 0.0);
                for j in (0..times.len()).rev() {
                    if j + 1 < times.len() {
                        cf.advance_mut(&mut l, times[j + 1] - times[j], &mut scratch);
                    }
                    costate_buffer[dim * j..dim * (j + 1)].copy_from_slice(l.as_slice());
                }
                true
            }
            None => false,
        };
        let mut x = seg.x0.clone();
        let mut t_prev = seg.start;
        for (j, &t) in times.iter().enumerate() {
            let tau = t - t_prev;
            if tau > 0.0 {
                flow.advance_mut(&mut x, tau, &mut scratch);
                if stuck {
                    x[q] = 0.0;
                }
            }
            t_prev = t;
            let l = here.then(|| DVectorView::from_slice(&costate_buffer[dim * j..dim * (j + 1)], dim));
            let u_net = match seg.mode {
                Mode::Sliding(sigma) => seg.u - fc * sigma,
                Mode::Stuck => -sys.coupling_force(&x),
            };
            out.time.push(t);
            out.input.push(seg.u);
            out.net_input.push(u_net);
            match l {
                Some(lv) => {
                    // H = 1 + lambda^T (A_mode x + f_mode)
                    crate::propagation::affine(&mut drift, flow.a(), &x, 1.0, flow.f());
                    out.switching_function.push(sys.b().dot(&lv));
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
    }
    out
}
