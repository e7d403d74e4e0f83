//! The optimality certificate of sections 5 and 7: Pontryagin's conditions checked on a
//! simulated trajectory, with the costates of [`crate::costate`].
//!
//! The verdict is decided where it is decided, not on a plot's sample grid: the switching
//! function `B^T lambda` is an exact polynomial on every short step of every sliding arc, so its
//! sign is checked on each step by the same descent-root search that finds the simulation's
//! events (which sees interior minima, not only sampled values); the Hamiltonian is constant on
//! each arc of an autonomous system, so it is evaluated at both ends of every arc, after each
//! costate jump.

use nalgebra::DVector;

use crate::costate::{costate_matrix, initial_costate, jump, Jump};
use crate::propagation::{coefficients, expm, first_descent_root, max_step, power_rows, taylor};
use crate::simulation::{Mode, Plant, Trajectory};
use crate::solution::Certificate;

/// Largest `|H|` a certified solution may have (`H` is `1 + lambda^T f`, scaled by `H(0) = 0`).
pub const HAMILTONIAN_TOLERANCE: f64 = 1e-7;

/// Relative margin of the sign check: `B^T lambda` may be as far as `1e-9` times its scale on
/// the wrong side of zero (rounding at the switches, where it vanishes).
const SIGN_MARGIN: f64 = 1e-9;

/// Checks Pontryagin's conditions on `traj`: `lambda(0)` and the stuck jumps from the null
/// space ([`initial_costate`]), then on every sliding arc `u = -U sign(B^T lambda)` (away from
/// the zeros at the control switches) and `|H| <= HAMILTONIAN_TOLERANCE` at both ends of every
/// arc. Stuck arcs constrain neither (the friction absorbs the input there).
pub fn certify(plant: &Plant, traj: &Trajectory) -> Certificate {
    let sys = plant.system();
    let n = sys.dim();
    let z = match initial_costate(plant, traj) {
        Ok(z) => z,
        Err(note) => return Certificate { max_abs_hamiltonian: f64::NAN, note: Some(note), ..Default::default() },
    };
    let initial_costate: Vec<f64> = z.rows(0, n).iter().copied().collect();
    let stuck_jumps: Vec<f64> = z.rows(n, z.len() - n).iter().copied().collect();
    let arcs = arcs(plant, traj, &initial_costate, &stuck_jumps);
    let max_abs_hamiltonian = arcs.iter().fold(0.0_f64, |m, a| m.max(a.hamiltonian.abs()));
    let scale = arcs.iter().fold(0.0_f64, |m, a| m.max(a.costate.amax())) * sys.b().amax();
    let mut note = switching_check(plant, traj, &arcs, scale);
    if note.is_none() && !(max_abs_hamiltonian <= HAMILTONIAN_TOLERANCE) {
        note = Some(format!("the Hamiltonian reaches {max_abs_hamiltonian:.2e} instead of staying 0"));
    }
    let switching_function_ok = note.as_ref().map_or(true, |n| !n.starts_with("B^T"));
    Certificate { certified: note.is_none(), switching_function_ok, max_abs_hamiltonian, initial_costate, stuck_jumps, note }
}

/// The costate at the start of one arc (after its jump) and the largest `|H|` at its two ends.
struct Arc {
    costate: DVector<f64>,
    hamiltonian: f64,
}

/// Walks the segments with the costate: jumps, exact propagation, `H` at both ends.
fn arcs(plant: &Plant, traj: &Trajectory, lambda0: &[f64], nu: &[f64]) -> Vec<Arc> {
    let q = plant.system().velocity_index();
    let mut lambda = DVector::from_column_slice(lambda0);
    let mut stick = 0;
    let mut out = Vec::with_capacity(traj.segments.len());
    for (k, seg) in traj.segments.iter().enumerate() {
        if k > 0 {
            match jump(plant, &traj.segments[k - 1], seg) {
                Jump::Reversal { factor } => lambda[q] *= factor,
                Jump::Stick => {
                    lambda[q] += nu.get(stick).copied().unwrap_or(0.0);
                    stick += 1;
                }
                Jump::None => {}
            }
        }
        let (a, f) = plant.dynamics(seg.mode, seg.u);
        let h = |l: &DVector<f64>, x: &DVector<f64>| 1.0 + l.dot(&(a * x + &f));
        let start = lambda.clone();
        let mut hamiltonian = h(&lambda, &seg.x0);
        if seg.end > seg.start {
            let phi = expm(&(costate_matrix(plant, seg.mode) * (seg.end - seg.start)));
            lambda = phi * lambda;
            let x1 = traj.segments.get(k + 1).map_or(&traj.final_state, |next| &next.x0);
            let h1 = h(&lambda, x1);
            if h1.abs() > hamiltonian.abs() || h1.is_nan() {
                hamiltonian = h1;
            }
        }
        out.push(Arc { costate: start, hamiltonian });
    }
    out
}

/// `None` when `-sign(u) B^T lambda > -SIGN_MARGIN scale` on every sliding arc, checked on
/// exact Taylor steps of the costate flow; otherwise where it fails.
fn switching_check(plant: &Plant, traj: &Trajectory, arcs: &[Arc], scale: f64) -> Option<String> {
    let sys = plant.system();
    let sliding = costate_matrix(plant, Mode::Sliding(1.0));
    let rows = power_rows(sys.b(), &sliding);
    let zero = DVector::zeros(sys.dim());
    let h = max_step(&sliding);
    // The exact costate step of length h, once (full steps are most of an arc).
    let phi_h = expm(&(&sliding * h));
    let mut next = zero.clone();
    let margin = SIGN_MARGIN * scale.max(1e-300);
    for (seg, arc) in traj.segments.iter().zip(arcs) {
        if seg.mode == Mode::Stuck || seg.end <= seg.start || seg.u == 0.0 {
            continue;
        }
        let sign = -seg.u.signum();
        let mut lambda = arc.costate.clone();
        let mut tau = 0.0;
        let length = seg.end - seg.start;
        while tau < length {
            let step = h.min(length - tau);
            let mut c = coefficients(&sliding, &zero, &rows, &lambda);
            c.iter_mut().for_each(|ci| *ci *= sign);
            c[0] += margin;
            let root = if c[0] <= 0.0 { Some(0.0) } else { first_descent_root(&c, step) };
            if let Some(r) = root {
                let t = seg.start + tau + r;
                return Some(format!(
                    "B^T lambda has the wrong sign at t = {t:.4}, away from any control switch: Pontryagin's principle calls for u = {} there, the input is {}, so a faster manoeuvre exists",
                    crate::error::human(-seg.u),
                    crate::error::human(seg.u)
                ));
            }
            if step == h {
                next.gemv(1.0, &phi_h, &lambda, 0.0);
                std::mem::swap(&mut lambda, &mut next);
            } else {
                lambda = taylor(&sliding, &zero, &lambda, step);
            }
            tau += step;
        }
    }
    None
}
