//! The optimality certificate of sections 5 and 7: Pontryagin's conditions checked on a
//! simulated trajectory, with the costates of [`crate::costate`].
//!
//! The verdict is decided where it is decided, not on a plot's sample grid: the switching
//! function `B^T lambda` is an exact polynomial on every short step of every sliding arc, so its
//! sign is checked on each step by the same descent-root search that finds the simulation's
//! events (which sees interior minima, not only sampled values); the Hamiltonian is constant on
//! each arc of an autonomous system, so it is evaluated at both ends of every arc, after each
//! costate jump.

use std::ops::ControlFlow;

use nalgebra::DVector;

use nalgebra::DMatrix;

use crate::costate::{costate_matrix, final_costate_with, jump_in, segment_costates, transitions};
use crate::propagation::{augmented_exp, first_descent_root, max_step, poly_eval, taylor_into, EventRows, TaylorScratch, TAYLOR_TERMS};
use crate::simulation::{Mode, Plant, Trajectory};
use crate::solution::Certificate;

/// Largest `|H|` a certified solution may have (`H` is `1 + lambda^T f`, scaled by `H(0) = 0`).
pub const HAMILTONIAN_TOLERANCE: f64 = 1e-7;

/// Relative margin of the sign check: `B^T lambda` may be as far as `1e-9` times its scale on
/// the wrong side of zero (rounding at the switches, where it vanishes).
const SIGN_MARGIN: f64 = 1e-9;

/// Checks Pontryagin's conditions on `traj`: `lambda(t_f)` and the stuck jumps from the null
/// space ([`final_costate_with`], walked backwards), then on every sliding arc `u = -U sign(B^T lambda)` (away from
/// the zeros at the control switches) and `|H| <= HAMILTONIAN_TOLERANCE` at both ends of every
/// arc. Stuck arcs constrain neither (the friction absorbs the input there).
///
/// Where that fails and the run grazes ([`crate::graze::windows`]: `v_s` touches zero on a
/// sliding arc), the conditions are checked again on the branch that slides through the grazes,
/// with a free jump of the costate of `v_s` at each and `lambda_q(t_c^-) = rho lambda_q(t_c^+)`,
/// `rho` in `[0, 1]` (the condition at a kink of `t_f`, derived in [`crate::graze`]); with
/// `f_s > f_c`, on the run stopped at the bottom of a tangential stop, with a free jump there
/// and `sigma lambda_q(t_c^-) >= 0` (the multiplier of the stop's depth). A pass there lists
/// the grazes in [`Certificate::grazes`].
pub fn certify(plant: &Plant, traj: &Trajectory) -> Certificate {
    let plain = certify_run(plant, traj, HAMILTONIAN_TOLERANCE);
    if plain.certified || !traj.grazes.is_empty() {
        return plain;
    }
    match certify_grazing(plant, traj) {
        Some(c) if c.certified => c,
        _ => plain,
    }
}

/// Largest depth `|min sigma v_s|` at a graze, relative to the largest `|v_s|` at the run's
/// segment starts, for the certificate at a kink: the solver solves for the graze to rounding.
const GRAZE_TOLERANCE: f64 = 1e-9;

/// Largest `|H|` at a graze. The kink's equations are solved to `1e3` times the solver's
/// tolerance (their costate rows are noisy at about `1e-9` of their scale), and on the run
/// split at the graze `H` then comes out at 2e-8 to 1.2e-7 for one and the same minimum
/// reached from profiles `1e-9` apart (a path mismatch of the 5,000-point coverage run): at
/// [`HAMILTONIAN_TOLERANCE`] the verdict there was decided by rounding.
const GRAZE_HAMILTONIAN_TOLERANCE: f64 = 1e-6;

/// Margin of the check `rho` in `[0, 1]` at a graze.
const RATIO_MARGIN: f64 = 1e-7;

/// [`certify`] on the branch of `traj` that slides through its grazes; `None` when it has none
/// or they are not touched to [`GRAZE_TOLERANCE`].
fn certify_grazing(plant: &Plant, traj: &Trajectory) -> Option<Certificate> {
    let input = crate::graze::input_of(traj);
    let q = plant.system().velocity_index();
    let vmax = traj.segments.iter().fold(0.0_f64, |m, s| m.max(s.x0[q].abs()));
    // The windows where the dip touches zero (the others are ordinary stops), each with its
    // run split there.
    let mut touched: Vec<([f64; 2], Trajectory)> = crate::graze::windows(plant, traj)
        .into_iter()
        .filter_map(|w| crate::graze::branch_run(plant, &input, traj.end, f64::INFINITY, &[w]).filter(|(_, d)| d[0].abs() <= GRAZE_TOLERANCE * vmax).map(|(run, _)| (w, run)))
        .collect();
    let windows: Vec<[f64; 2]> = touched.iter().map(|(w, _)| *w).collect();
    let run = match touched.len() {
        0 => return None,
        1 => touched.pop().map(|(_, run)| run)?,
        _ => crate::graze::branch_run(plant, &input, traj.end, f64::INFINITY, &windows)?.0,
    };
    let mut c = certify_run(plant, &run, GRAZE_HAMILTONIAN_TOLERANCE);
    if c.certified && plant.system().has_static_excess() {
        // The multiplier of the stop's depth: sigma lambda_q(t_c^-) = nu >= 0 (crate::graze).
        for (t, sigma, before, after) in graze_costates(plant, &run, &c) {
            if !(sigma * before >= -RATIO_MARGIN * after.abs()) {
                c.certified = false;
                c.note = Some(format!(
                    "at the tangential stop at t = {t:.4} the costate of the pushed mass's velocity just before has the wrong sign ({}): a deeper stop would give a shorter manoeuvre",
                    crate::error::human(before)
                ));
                break;
            }
        }
    } else if c.certified {
        for (t, rho) in graze_ratios(plant, &run, &c) {
            if !(rho >= -RATIO_MARGIN && rho <= 1.0 + RATIO_MARGIN) {
                c.certified = false;
                c.note = Some(format!(
                    "at the grazing stop at t = {t:.4} the costate of the pushed mass's velocity just before is {} times its value just after: the condition at a graze needs a factor between 0 and 1",
                    crate::error::human(rho)
                ));
                break;
            }
        }
    }
    c.grazes = windows;
    Some(c)
}

/// At each graze of `run` (a run split at its grazes, [`crate::graze::split`]) with the
/// costates of `certificate`: its instant and `rho = lambda_q(t_c^-) / lambda_q(t_c^+)`.
pub(crate) fn graze_ratios(plant: &Plant, run: &Trajectory, certificate: &Certificate) -> Vec<(f64, f64)> {
    graze_costates(plant, run, certificate).into_iter().map(|(t, _, before, after)| (t, before / after)).collect()
}

/// At each graze of `run` with the costates of `certificate`: its instant, the sliding
/// direction `sigma` before it, `lambda_q(t_c^-)` and `lambda_q(t_c^+)`.
pub(crate) fn graze_costates(plant: &Plant, run: &Trajectory, certificate: &Certificate) -> Vec<(f64, f64, f64, f64)> {
    let q = plant.system().velocity_index();
    let Some(arcs) = arcs(plant, run, &transitions(plant, run), &certificate.final_costate, &certificate.stuck_jumps) else { return Vec::new() };
    let mut free = 0;
    let mut out = Vec::new();
    for k in 1..run.segments.len() {
        let j = jump_in(plant, run, k);
        if j == crate::costate::Jump::Graze {
            let after = arcs[k].costate[q];
            let before = after - certificate.stuck_jumps.get(free).copied().unwrap_or(f64::NAN);
            let sigma = match run.segments[k - 1].mode {
                crate::simulation::Mode::Sliding(s) => s,
                crate::simulation::Mode::Stuck => 0.0,
            };
            out.push((run.segments[k].start, sigma, before, after));
        }
        if matches!(j, crate::costate::Jump::Stick | crate::costate::Jump::Graze) {
            free += 1;
        }
    }
    out
}

/// [`certify`] on the run as it is (no graze looked for), with `|H|` up to `hamiltonian_tolerance`.
fn certify_run(plant: &Plant, traj: &Trajectory, hamiltonian_tolerance: f64) -> Certificate {
    let sys = plant.system();
    let n = sys.dim();
    let phis = transitions(plant, traj);
    let fail = |note: String| Certificate { max_abs_hamiltonian: f64::NAN, note: Some(note), ..Default::default() };
    let (z, initial, free) = match final_costate_with(plant, traj, &phis) {
        Ok(z) => z,
        Err(note) => return fail(note),
    };
    let final_costate: Vec<f64> = z.rows(0, n).iter().copied().collect();
    let stuck_jumps: Vec<f64> = z.rows(n, z.len() - n).iter().copied().collect();
    let initial_costate: Vec<f64> = (initial * &z).iter().copied().collect();
    let Some(arcs) = arcs(plant, traj, &phis, &final_costate, &stuck_jumps) else {
        return fail("the costate cannot be walked back through a velocity reversal with no deceleration before it".into());
    };
    let max_abs_hamiltonian = arcs.iter().fold(0.0_f64, |m, a| m.max(a.hamiltonian.abs()));
    let scale = arcs.iter().fold(0.0_f64, |m, a| m.max(a.costate.amax())) * sys.b().amax();
    let mut note = switching_check(plant, traj, &arcs, scale);
    if note.is_none() && !(max_abs_hamiltonian <= hamiltonian_tolerance) {
        note = Some(format!("the Hamiltonian reaches {max_abs_hamiltonian:.2e} instead of staying 0"));
    }
    let switching_function_ok = note.as_ref().map_or(true, |n| !n.starts_with("B^T"));
    if free > 1 {
        if let Some(n) = note.as_mut() {
            n.push_str(&format!(
                " (the costates are not unique here, {free} directions meet the conditions, e.g. a chain symmetric about the pushed mass \
                 whose antisymmetric modes the input cannot move; the one tried does not pass)"
            ));
        }
    }
    Certificate { certified: note.is_none(), switching_function_ok, max_abs_hamiltonian, initial_costate, final_costate, stuck_jumps, grazes: Vec::new(), note }
}

/// The costate at the start of one arc (after its jump) and at its end, and the largest `|H|`
/// at its two ends.
struct Arc {
    costate: DVector<f64>,
    end: DVector<f64>,
    hamiltonian: f64,
}

/// The costate on every segment ([`segment_costates`], walked backwards from `lambda(t_f)`) and
/// `H` at both ends; `None` where a jump cannot be undone.
fn arcs(plant: &Plant, traj: &Trajectory, phis: &[Option<DMatrix<f64>>], last: &[f64], nu: &[f64]) -> Option<Vec<Arc>> {
    let starts = segment_costates(plant, traj, phis, last, nu)?;
    let mut out = Vec::with_capacity(traj.segments.len());
    // Work space: the forcing and the field `a x + f` (nothing allocated per segment).
    let n = plant.system().dim();
    let (mut f, mut field) = (DVector::zeros(n), DVector::zeros(n));
    for (k, (seg, [start, end])) in traj.segments.iter().zip(starts).enumerate() {
        plant.forcing_into(seg.mode, seg.u, &mut f);
        let a = plant.dynamics_matrix(seg.mode);
        let mut h = |l: &DVector<f64>, x: &DVector<f64>| {
            a.mul_to(x, &mut field);
            field += &f;
            1.0 + l.dot(&field)
        };
        let mut hamiltonian = h(&start, &seg.x0);
        if seg.end > seg.start {
            let x1 = traj.segments.get(k + 1).map_or(&traj.final_state, |next| &next.x0);
            let h1 = h(&end, x1);
            if h1.abs() > hamiltonian.abs() || h1.is_nan() {
                hamiltonian = h1;
            }
        }
        out.push(Arc { costate: start, end, hamiltonian });
    }
    Some(out)
}

/// `None` when `-sign(u) B^T lambda > -SIGN_MARGIN scale` on every sliding arc, checked on
/// exact Taylor steps of the costate flow; otherwise where it fails.
fn switching_check(plant: &Plant, traj: &Trajectory, arcs: &[Arc], scale: f64) -> Option<String> {
    let margin = SIGN_MARGIN * scale.max(1e-300);
    let mut wrong: Option<(usize, f64)> = None;
    sign_steps(plant, traj, arcs, &mut |k, start, step, g| {
        let mut c = *g;
        c[0] += margin;
        let root = if c[0] <= 0.0 { Some(0.0) } else { first_descent_root(&c, step) };
        match root {
            Some(r) => {
                wrong = Some((k, start + r));
                ControlFlow::Break(())
            }
            None => ControlFlow::Continue(()),
        }
    });
    wrong.map(|(k, t)| {
        let u = traj.segments[k].u;
        format!(
            "B^T lambda has the wrong sign at t = {t:.4}, away from any control switch: Pontryagin's principle calls for u = {} there, the input is {}, so a faster manoeuvre exists",
            crate::error::human(-u),
            crate::error::human(u)
        )
    })
}

/// Coefficients of the Taylor polynomial of a step.
type StepPolynomial = [f64; crate::propagation::TAYLOR_TERMS + 1];

/// Walks the exact polynomial steps of `g = -sign(u) B^T lambda` over the sliding arcs of
/// `traj` (steps of at most `max_step` of the costate flow, from each arc's start):
/// `visit(arc index, step start time, step length, coefficients of g)` for each, in the order
/// of time, until it breaks (then true). The costate at each step's start comes from the arc's end,
/// stepped backwards (one exact step matrix per full step, the Taylor series for the partial
/// one), for the reason of [`crate::costate`]: over a long damped arc a forward walk would
/// multiply rounding by `e^{zeta omega tau}`.
fn sign_steps(plant: &Plant, traj: &Trajectory, arcs: &[Arc], visit: &mut dyn FnMut(usize, f64, f64, &StepPolynomial) -> ControlFlow<()>) -> bool {
    let sys = plant.system();
    let n = sys.dim();
    let sliding = costate_matrix(plant, Mode::Sliding(1.0));
    let backward = -&sliding;
    let rows = EventRows::new(sys.b(), &sliding);
    let zero = DVector::zeros(n);
    let h = max_step(&sliding);
    // The exact backward costate step of length h, once (full steps are most of an arc).
    let phi_h = plant.costate_transition(Mode::Sliding(1.0), -h);
    let mut lambda = zero.clone();
    let mut next = zero.clone();
    let mut steps = TaylorScratch::new(n);
    let mut grid: Vec<(f64, f64)> = Vec::new();
    let mut starts: Vec<f64> = Vec::new();
    for (k, (seg, arc)) in traj.segments.iter().zip(arcs).enumerate() {
        if seg.mode == Mode::Stuck || seg.end <= seg.start || seg.u == 0.0 {
            continue;
        }
        let sign = -seg.u.signum();
        let length = seg.end - seg.start;
        grid.clear();
        let mut tau = 0.0;
        while tau < length {
            let step = h.min(length - tau);
            grid.push((tau, step));
            tau += step;
        }
        // The costates at the steps' starts, last step first.
        starts.clear();
        starts.resize(n * grid.len(), 0.0);
        lambda.copy_from(&arc.end);
        for (j, &(_, step)) in grid.iter().enumerate().rev() {
            if step == h {
                crate::propagation::gemv(&mut next, &phi_h, &lambda, 0.0);
                std::mem::swap(&mut lambda, &mut next);
            } else {
                taylor_into(&backward, &zero, &lambda, step, &mut steps);
                std::mem::swap(&mut lambda, &mut steps.out);
            }
            starts[n * j..n * (j + 1)].copy_from_slice(lambda.as_slice());
        }
        for (j, &(tau, step)) in grid.iter().enumerate() {
            lambda.copy_from_slice(&starts[n * j..n * (j + 1)]);
            let mut c = rows.coefficients(&[0.0; TAYLOR_TERMS + 1], &lambda);
            c.iter_mut().for_each(|ci| *ci *= sign);
            if visit(k, seg.start + tau, step, &c).is_break() {
                return true;
            }
        }
    }
    false
}

/// Where the sign condition `u = -U sign(B^T lambda)` fails most on a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WrongSign {
    /// The instant of the most negative `g = -sign(u) B^T lambda` on a sliding arc.
    pub time: f64,
    /// `g` there (negative; costates scaled by `H(0) = 0`).
    pub value: f64,
    /// The interval around `time` on which `g < 0`, within its arc (ends located to rounding
    /// on the exact steps, or the arc's ends).
    pub interval: [f64; 2],
}

/// Samples per exact step at which [`worst_wrong_sign`] evaluates the switching function
/// before refining the minimum (the polynomial is smooth on a step of a sixth of the fastest
/// period, so it has at most a few extrema there; 16 since session 26 doubled the step, so
/// that the samples are as dense as before).
const WRONG_SIGN_SAMPLES: usize = 16;

/// The instant where `g = -sign(u) B^T lambda` is most negative over the sliding arcs of `traj`,
/// with the costates of `certificate` (`None` when they are missing or `g` nowhere falls below
/// the certificate's margin). The minimum is found on the exact polynomial steps: sampled, then
/// refined by golden-section search on the step's polynomial, so an interior dip is located,
/// not only the first root.
#[cfg(test)]
pub(crate) fn worst_wrong_sign(plant: &Plant, traj: &Trajectory, certificate: &Certificate) -> Option<WrongSign> {
    wrong_signs(plant, traj, certificate, 1).into_iter().next()
}

/// Up to `most` disjoint intervals on which `g = -sign(u) B^T lambda` has the wrong sign, most
/// negative first, each with its minimum as in [`worst_wrong_sign`] (the first one is that).
pub(crate) fn wrong_signs(plant: &Plant, traj: &Trajectory, certificate: &Certificate, most: usize) -> Vec<WrongSign> {
    let sys = plant.system();
    let n = sys.dim();
    if certificate.final_costate.len() != n || certificate.final_costate.iter().any(|v| !v.is_finite()) {
        return Vec::new();
    }
    let Some(arcs) = arcs(plant, traj, &transitions(plant, traj), &certificate.final_costate, &certificate.stuck_jumps) else { return Vec::new() };
    let scale = arcs.iter().fold(0.0_f64, |m, a| m.max(a.costate.amax())) * sys.b().amax();
    let margin = SIGN_MARGIN * scale.max(1e-300);
    // The most negative sample of each exact step that has one below the margin:
    // (value, time, arc index, step polynomial, step start, step length)
    let mut samples: Vec<(f64, f64, usize, StepPolynomial, f64, f64)> = Vec::new();
    sign_steps(plant, traj, &arcs, &mut |k, start, step, c| {
        let mut low: Option<(f64, f64)> = None;
        for j in 0..=WRONG_SIGN_SAMPLES {
            let r = step * j as f64 / WRONG_SIGN_SAMPLES as f64;
            let g = poly_eval(c, r).0;
            if g < -margin && low.map_or(true, |(v, _)| g < v) {
                low = Some((g, start + r));
            }
        }
        if let Some((g, t)) = low {
            samples.push((g, t, k, *c, start, step));
        }
        ControlFlow::Continue(())
    });
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<WrongSign> = Vec::new();
    for (_, t_sample, k, c, step_start, step) in samples {
        if out.len() >= most {
            break;
        }
        if out.iter().any(|w| w.interval[0] <= t_sample && t_sample <= w.interval[1]) {
            continue;
        }
        let seg = &traj.segments[k];
        let (value, time) = refine_minimum(&c, seg, t_sample, step_start, step);
        let interval = [negative_end(plant, seg, &arcs[k].end, time, -1.0), negative_end(plant, seg, &arcs[k].end, time, 1.0)];
        out.push(WrongSign { time, value, interval });
    }
    out
}

/// The minimum of the step polynomial `c` (step from `step_start`, length `step`) around its
/// sample at `t_sample`, by golden-section search on the polynomial, which stays exact a sample
/// spacing beyond its step (at most 17/16 of the Taylor step) but not beyond its segment `seg`:
/// a best sample at a step's end finds a minimum just inside the next step, and the sample
/// shared by two steps may fall to either. Returns `(g, t)` there.
fn refine_minimum(c: &StepPolynomial, seg: &crate::simulation::Segment, t_sample: f64, step_start: f64, step: f64) -> (f64, f64) {
    let spacing = step / WRONG_SIGN_SAMPLES as f64;
    let (mut a, mut b) = (((t_sample - step_start) - spacing).max(seg.start - step_start), ((t_sample - step_start) + spacing).min(seg.end - step_start));
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        if b - a <= 4.0 * f64::EPSILON * (step_start + b).abs() {
            break;
        }
        let x1 = b - ratio * (b - a);
        let x2 = a + ratio * (b - a);
        if poly_eval(c, x1).0 <= poly_eval(c, x2).0 {
            b = x2;
        } else {
            a = x1;
        }
    }
    let r = 0.5 * (a + b);
    (poly_eval(c, r).0, step_start + r)
}

/// The deepest interior dip of `g = -sign(u) B^T lambda` on the sliding arcs of a certified
/// trajectory: a local minimum of `g` inside an arc (not at its ends, where `g` meets a switch
/// or an event) that comes within `fraction` of the largest `g` on the trajectory. Returns its
/// instant, the arc's ends and `g` there, relative to that largest `g`; `None` where there is
/// none (or the costates are missing). Pontryagin's conditions hold at such a dip, but a finite
/// pulse of the opposite input there can lead to another extremal, faster than this one.
pub(crate) fn deepest_dip(plant: &Plant, traj: &Trajectory, certificate: &Certificate, fraction: f64) -> Option<Dip> {
    let n = plant.system().dim();
    if certificate.final_costate.len() != n || certificate.final_costate.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let arcs = arcs(plant, traj, &transitions(plant, traj), &certificate.final_costate, &certificate.stuck_jumps)?;
    // Every exact step (arc index, step polynomial, step start, length), and its samples
    // (g, t, arc index, step index).
    let mut steps: Vec<(StepPolynomial, f64, f64)> = Vec::new();
    let mut samples: Vec<(f64, f64, usize, usize)> = Vec::new();
    sign_steps(plant, traj, &arcs, &mut |k, start, step, c| {
        let first = if samples.last().is_some_and(|s| s.2 == k) { 1 } else { 0 };
        for j in first..=WRONG_SIGN_SAMPLES {
            let r = step * j as f64 / WRONG_SIGN_SAMPLES as f64;
            samples.push((poly_eval(c, r).0, start + r, k, steps.len()));
        }
        steps.push((*c, start, step));
        ControlFlow::Continue(())
    });
    let largest = samples.iter().fold(0.0_f64, |m, s| m.max(s.0));
    if !(largest > 0.0) {
        return None;
    }
    let mut best: Option<Dip> = None;
    for w in samples.windows(3) {
        let (before, at, after) = (&w[0], &w[1], &w[2]);
        if before.2 != at.2 || after.2 != at.2 || !(at.0 < before.0 && at.0 <= after.0) || at.0 > fraction * largest {
            continue;
        }
        let seg = &traj.segments[at.2];
        let (c, step_start, step) = &steps[at.3];
        let (value, time) = refine_minimum(c, seg, at.1, *step_start, *step);
        if best.as_ref().map_or(true, |b| value < b.value * largest) {
            best = Some(Dip { time, arc: [seg.start, seg.end], value: value / largest });
        }
    }
    best
}

/// An interior dip of the switching function on a certified trajectory ([`deepest_dip`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dip {
    pub time: f64,
    /// The sliding arc it lies on.
    pub arc: [f64; 2],
    /// `g` there over the largest `g` on the trajectory.
    pub value: f64,
}

/// From an instant `t` of a sliding segment where `g = -sign(u) B^T lambda < 0`, the first instant
/// in `direction` (+1 later, -1 earlier) where `g` is back to 0, or the segment's end: scanned
/// on exact steps of the costate flow (a sixteenth of the Taylor step), then bisected.
/// `lambda1` is the costate at the segment's end (walked back to `t`, as in [`sign_steps`]).
fn negative_end(plant: &Plant, seg: &crate::simulation::Segment, lambda1: &DVector<f64>, t: f64, direction: f64) -> f64 {
    let sys = plant.system();
    let sliding = costate_matrix(plant, Mode::Sliding(1.0));
    let zero = DVector::zeros(sys.dim());
    let sign = -seg.u.signum();
    let g = |l: &DVector<f64>| sign * sys.b().dot(l);
    let limit = if direction > 0.0 { seg.end } else { seg.start };
    let h = max_step(&sliding) / WRONG_SIGN_SAMPLES as f64;
    let (phi_h, _) = augmented_exp(&sliding, &zero, direction * h);
    let mut inside = t;
    let mut lambda = augmented_exp(&(-&sliding), &zero, seg.end - t).0 * lambda1;
    // Bounded by the simulation's step budget (an arc is at most MAX_STEPS Taylor steps).
    let steps = ((limit - t).abs() / h).ceil().min(crate::simulation::MAX_STEPS * WRONG_SIGN_SAMPLES as f64) as usize;
    for _ in 0..steps {
        let full = (limit - inside).abs() > h;
        let (next, l_next) = if full {
            (inside + direction * h, &phi_h * &lambda)
        } else {
            (limit, augmented_exp(&sliding, &zero, limit - inside).0 * &lambda)
        };
        if g(&l_next) >= 0.0 {
            // Bisect between `inside` (g < 0, costate `lambda`) and `next`.
            let (mut lo, mut hi) = (0.0, (next - inside).abs());
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if g(&(augmented_exp(&sliding, &zero, direction * mid).0 * &lambda)) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return inside + direction * 0.5 * (lo + hi);
        }
        inside = next;
        lambda = l_next;
        if !full {
            break;
        }
    }
    limit
}
