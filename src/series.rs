//! Sampled time series of a solution: states, actual and net input, switching function and
//! Hamiltonian on a uniform grid, with every event instant included from both sides so that
//! jumps plot as vertical edges.

use nalgebra::{DMatrix, DVector};

use crate::costate::{segment_costates, transitions};
use crate::error::SolveError;
use crate::model::System;
use crate::propagation::{affine_slices, Flow, TaylorScratch};
use crate::simulation::{Input, Mode, Plant, Segment, Trajectory};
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
    let mut series = sample_trajectory(plant, &run, n);
    add_costates(plant, &run, certificate, n, &mut series);
    series
}

/// Writes the switching function and the Hamiltonian into `series`, sampled from `run` (the
/// costate run of a solution, [`crate::graze::costate_run`]) by [`sample_trajectory`] on `n`
/// instants, from the costates of its `certificate` (left zeros without them: a robust
/// certificate's are of the doubled system). The page calls it only when a chart, the CSV or
/// the whole result asks for them, not on a drag step.
pub(crate) fn add_costates(plant: &Plant, run: &Trajectory, certificate: &Certificate, n: usize, series: &mut TimeSeries) {
    let sys = plant.system();
    let (p, dim) = (sys.masses(), sys.dim());
    if certificate.final_costate.len() != dim {
        return;
    }
    let Some(costates) = segment_costates(plant, run, &transitions(plant, run), &certificate.final_costate, &certificate.stuck_jumps) else { return };
    let b = sys.b().as_slice();
    let dt = run.end / (n - 1) as f64;
    // The costate's step `e^{M^T dt}` is the transpose of the state's, `e^{M dt}` (sliding
    // either way, or stuck).
    let (mut sliding, mut stuck): (Option<DMatrix<f64>>, Option<DMatrix<f64>>) = (None, None);
    let (mut lambdas, mut times, mut x) = (Vec::new(), Vec::new(), vec![0.0; dim]);
    let mut r0 = 0;
    for (k, seg) in run.segments.iter().enumerate().filter(|(_, s)| is_sampled(s, run.end)) {
        instants(seg, dt, &mut times);
        let phi = if seg.mode == Mode::Stuck { &mut stuck } else { &mut sliding };
        let phi = phi.get_or_insert_with(|| plant.transition(seg.mode, dt));
        walk_costates(plant, seg.mode, phi, &costates[k], &times, &mut lambdas);
        // H = 1 + lambda^T (A_mode x + f_mode), with lambda^T A x column by column of A.
        let (a, f) = plant.dynamics(seg.mode, seg.u);
        for (j, l) in lambdas.chunks_exact(dim).enumerate() {
            let r = r0 + j;
            for i in 0..p {
                x[i] = series.positions[i][r];
                x[p + i] = series.velocities[i][r];
            }
            series.switching_function[r] = dot(b, l);
            series.hamiltonian[r] = 1.0 + dot(f.as_slice(), l) + costate_drift(a.as_slice(), l, &x);
        }
        r0 += times.len();
    }
}

/// Flows of a run's segments by mode and input level, each with its exact step `dt` cached (a
/// bang-bang run with its friction-ignored tail has at most five).
pub(crate) struct Flows {
    dt: f64,
    cache: Vec<(Mode, f64, Flow)>,
}

impl Flows {
    /// No flow yet; each is built with the step `dt` when first asked for.
    pub(crate) fn new(dt: f64) -> Self {
        Self { dt, cache: Vec::new() }
    }

    /// The flow of `mode` under input `u`.
    pub(crate) fn get(&mut self, plant: &Plant, mode: Mode, u: f64) -> &Flow {
        let i = match self.cache.iter().position(|(m, v, _)| *m == mode && *v == u) {
            Some(i) => i,
            None => {
                self.cache.push((mode, u, plant.flow(mode, u, self.dt)));
                self.cache.len() - 1
            }
        };
        &self.cache[i].2
    }
}

/// Whether segment `seg` of a run ending at `end` is sampled: zero-length segments carry only
/// jumps, and slivers at rounding level (a stop found a hair before `t_f`) are not sampled
/// either, so the last sample shows the motion's own input.
pub(crate) fn is_sampled(seg: &Segment, end: f64) -> bool {
    seg.end - seg.start > 1e-12 * end
}

/// The instants at which `seg` is sampled, into `times`: its start, the grid points `g dt`
/// strictly inside it, its end.
pub(crate) fn instants(seg: &Segment, dt: f64, times: &mut Vec<f64>) {
    times.clear();
    times.push(seg.start);
    let mut g = (seg.start / dt).floor() as usize + 1;
    while (g as f64) * dt < seg.end - 1e-12 * dt {
        times.push(g as f64 * dt);
        g += 1;
    }
    times.push(seg.end);
}

/// The state of segment `k` of `traj` at each of its `times` ([`instants`]) into `states`
/// (`dim` per instant), from its start: one exact step to the first grid point
/// ([`Plant::advance_on`]: closed form for an undamped chain), the cached step of `flow` (the
/// segment's) from there, and at the end the state the run recorded
/// ([`Trajectory::end_state`]).
pub(crate) fn walk_states(plant: &Plant, traj: &Trajectory, k: usize, flow: &Flow, times: &[f64], scratch: &mut TaylorScratch, states: &mut Vec<f64>) {
    let seg = &traj.segments[k];
    let (dim, q) = (seg.x0.len(), plant.system().velocity_index());
    let count = times.len();
    states.resize(dim * count, 0.0);
    states[..dim].copy_from_slice(seg.x0.as_slice());
    states[dim * (count - 1)..].copy_from_slice(traj.end_state(k).as_slice());
    if count < 3 {
        return;
    }
    let mut x = seg.x0.clone();
    plant.advance_on(flow, seg.mode, &mut x, times[1] - times[0], scratch);
    states[dim..2 * dim].copy_from_slice(x.as_slice());
    let (phi, gamma) = (flow.phi().as_slice(), flow.gamma().as_slice());
    for j in 2..count - 1 {
        let (before, after) = states.split_at_mut(dim * j);
        let here = &mut after[..dim];
        affine_slices(here, phi, &before[dim * (j - 1)..], 1.0, gamma);
        if seg.mode == Mode::Stuck {
            here[q] = 0.0;
        }
    }
}

/// The costate of one segment at its `times` ([`instants`]) into `out` (`dim` per instant),
/// from `[start, end]` (after its jump at the start, and at its end: [`segment_costates`]),
/// walked back from the end (see [`crate::costate`]: forwards, a long damped arc multiplies
/// rounding by `e^{zeta omega tau}`): one exact step to the last grid point
/// ([`costate_back`]), then `e^{M^T dt}`, the transpose of `phi = e^{M dt}`.
fn walk_costates(plant: &Plant, mode: Mode, phi: &DMatrix<f64>, [start, end]: &[DVector<f64>; 2], times: &[f64], out: &mut Vec<f64>) {
    let dim = end.len();
    let count = times.len();
    out.resize(dim * count, 0.0);
    out[dim * (count - 1)..].copy_from_slice(end.as_slice());
    out[..dim].copy_from_slice(start.as_slice());
    if count < 3 {
        return;
    }
    costate_back(plant, mode, end, times[count - 1] - times[count - 2], &mut out[dim * (count - 2)..dim * (count - 1)]);
    let cols = phi.as_slice();
    for j in (1..count - 2).rev() {
        let (before, after) = out.split_at_mut(dim * (j + 1));
        transposed_product(&mut before[dim * j..], cols, &after[..dim]);
    }
}

/// The costate `tau` earlier than `lambda` on an arc of `mode` (`lambda' = -M^T lambda`), into
/// `out`: `e^{M^T tau} lambda`, the transpose of the state's transition ([`Plant::transition`]:
/// from the modes for an undamped chain, else the matrix exponential).
fn costate_back(plant: &Plant, mode: Mode, lambda: &DVector<f64>, tau: f64, out: &mut [f64]) {
    transposed_product(out, plant.transition(mode, tau).as_slice(), lambda.as_slice());
}

/// `out <- A^T v` for `A` given by its columns.
fn transposed_product(out: &mut [f64], cols: &[f64], v: &[f64]) {
    for (oi, col) in out.iter_mut().zip(cols.chunks_exact(v.len())) {
        *oi = dot(col, v);
    }
}

/// Entry `i` of each state in `states` (`dim` per state).
fn entries(states: &[f64], dim: usize, i: usize) -> impl Iterator<Item = f64> + '_ {
    states.chunks_exact(dim).map(move |x| x[i])
}

/// `u^T v`.
fn dot(u: &[f64], v: &[f64]) -> f64 {
    u.iter().zip(v).map(|(a, b)| a * b).sum()
}

/// `lambda^T A x` for `A` given by its columns `a`, column by column.
fn costate_drift(a: &[f64], l: &[f64], x: &[f64]) -> f64 {
    a.chunks_exact(l.len()).zip(x).map(|(col, xj)| xj * dot(col, l)).sum()
}

/// Samples a simulated trajectory: states, actual and net input (the switching function and
/// the Hamiltonian zeros: [`add_costates`] writes them).
pub(crate) fn sample_trajectory(plant: &Plant, traj: &Trajectory, n: usize) -> TimeSeries {
    let sys = plant.system();
    let (p, dim) = (sys.masses(), sys.dim());
    let fc = sys.friction();
    // The spring and damper force on the actuated mass is `coupling^T x` (the stuck net input).
    let coupling = sys.force_gradient();
    let dt = traj.end / (n - 1) as f64;
    // Every column gets the grid plus two instants per segment (its start and end), so that
    // no push reallocates (the page samples 400 instants on every drag step).
    let len = n + 2 * traj.segments.len();
    let column = || Vec::with_capacity(len);
    let mut out = TimeSeries {
        time: column(),
        input: column(),
        net_input: column(),
        switching_function: Vec::new(),
        hamiltonian: Vec::new(),
        positions: (0..p).map(|_| column()).collect(),
        velocities: (0..p).map(|_| column()).collect(),
    };
    let mut flows = Flows::new(dt);
    let mut scratch = TaylorScratch::new(dim);
    let (mut states, mut times): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for (k, seg) in traj.segments.iter().enumerate() {
        if !is_sampled(seg, traj.end) {
            continue;
        }
        let flow = flows.get(plant, seg.mode, seg.u);
        instants(seg, dt, &mut times);
        walk_states(plant, traj, k, flow, &times, &mut scratch, &mut states);
        // Column by column (a drag step samples 400 instants).
        let count = times.len();
        out.time.extend_from_slice(&times);
        out.input.extend(std::iter::repeat_n(seg.u, count));
        match seg.mode {
            Mode::Sliding(sigma) => out.net_input.extend(std::iter::repeat_n(seg.u - fc * sigma, count)),
            Mode::Stuck => states.chunks_exact(dim).for_each(|x| out.net_input.push(-dot(coupling.as_slice(), x))),
        }
        for i in 0..p {
            out.positions[i].extend(entries(&states, dim, i));
            out.velocities[i].extend(entries(&states, dim, p + i));
        }
    }
    out.switching_function = vec![0.0; out.time.len()];
    out.hamiltonian = vec![0.0; out.time.len()];
    out
}
