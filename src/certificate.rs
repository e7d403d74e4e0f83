//! The optimality certificate of sections 5 and 7: costates with jumps at the zero-velocity
//! instants, the initial costate from a null space, the switching function and the
//! Hamiltonian.
//!
//! The costate obeys `lambda' = -A^T lambda` while sliding (eq. (20)) and
//! `lambda' = -(A^c)^T lambda` while stuck (eq. (57): `-A^T + (dC/dx)^T B^T` with
//! `C = m_s (A x)_{p+s} + u` is exactly `-(A^c)^T`). At a velocity reversal only the costate of
//! `v_s` jumps, by the factor `1 + gamma` that keeps `H` continuous (eq. (21)-(24), (40)):
//! `gamma = (w^- - w^+) / (m_s a^+)`, with `w` the net input before and after and `a^+` the
//! acceleration of mass `s` just after. At the start of a stuck interval `H` continuity needs
//! `lambda_{p+s}(T^-) = 0` and leaves the jump free (eq. (59), the paper's "infinite" `J_2`):
//! each such jump `nu_j` is an extra unknown. The unknowns `z = [lambda(0); nu]` satisfy one
//! homogeneous condition per control switch (`B^T lambda = 0`, eq. (19), (25), (43), (63)) and
//! per stuck start; `z` spans the null space of that matrix and is scaled so that `H(0) = 0`
//! (eq. (44), (64)).

use nalgebra::{DMatrix, DVector};

use crate::propagation::augmented_exp;
use crate::simulation::{Mode, Plant, Segment, Trajectory};
use crate::solution::{Certificate, TimeSeries};

/// How the costate changes between two consecutive segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Jump {
    /// Continuous.
    None,
    /// `lambda_{p+s} *= factor` (velocity reversal).
    Reversal { factor: f64 },
    /// Start of a stuck interval: `lambda_{p+s}(T^-) = 0` and a free jump.
    Stick,
}

/// The costate jump from `prev` into `next` (at `next.start`, state `next.x0`).
pub(crate) fn jump(plant: &Plant, prev: &Segment, next: &Segment) -> Jump {
    let sys = plant.system();
    let fc = sys.friction();
    match (prev.mode, next.mode) {
        (Mode::Sliding(s0), Mode::Sliding(s1)) if s0 != s1 => {
            let (w0, w1) = (prev.u - fc * s0, next.u - fc * s1);
            let accel = sys.coupling_force(&next.x0) + w1; // m_s a^+
            if accel == 0.0 {
                Jump::None
            } else {
                Jump::Reversal { factor: 1.0 + (w0 - w1) / accel }
            }
        }
        (Mode::Sliding(_), Mode::Stuck) => Jump::Stick,
        _ => Jump::None,
    }
}

/// True when the boundary between `prev` and `next` is a control switch whose time the
/// optimality conditions fix (`B^T lambda = 0` there): the input changes and the mass is not
/// stuck on both sides.
pub(crate) fn is_switch_condition(prev: &Segment, next: &Segment) -> bool {
    prev.u != next.u && !(prev.mode == Mode::Stuck && next.mode == Mode::Stuck)
}

/// The costate matrix of a mode: `-A^T` sliding, `-(A^c)^T` stuck.
pub(crate) fn costate_matrix(plant: &Plant, mode: Mode) -> DMatrix<f64> {
    let sys = plant.system();
    match mode {
        Mode::Sliding(_) => -sys.a().transpose(),
        Mode::Stuck => -sys.a_stuck().transpose(),
    }
}

/// Number of stuck starts (free costate jumps) in a trajectory.
pub(crate) fn stick_count(plant: &Plant, traj: &Trajectory) -> usize {
    traj.segments.windows(2).filter(|w| jump(plant, &w[0], &w[1]) == Jump::Stick).count()
}

/// The homogeneous conditions on `z = [lambda(0); nu]`, one row each.
fn conditions(plant: &Plant, traj: &Trajectory) -> DMatrix<f64> {
    let sys = plant.system();
    let n = sys.dim();
    let q = sys.velocity_index();
    let m = stick_count(plant, traj);
    let zero = DVector::zeros(n);
    let mut l = DMatrix::zeros(n, n + m);
    l.view_mut((0, 0), (n, n)).fill_with_identity();
    let mut rows: Vec<DVector<f64>> = Vec::new();
    let mut stick = 0;
    for (k, seg) in traj.segments.iter().enumerate() {
        if k > 0 {
            let prev = &traj.segments[k - 1];
            match jump(plant, prev, seg) {
                Jump::Reversal { factor } => {
                    let row = l.row(q) * factor;
                    l.set_row(q, &row);
                }
                Jump::Stick => {
                    rows.push(l.row(q).transpose());
                    l[(q, n + stick)] += 1.0;
                    stick += 1;
                }
                Jump::None => {}
            }
            if is_switch_condition(prev, seg) {
                rows.push((sys.b().transpose() * &l).transpose());
            }
        }
        if seg.end > seg.start {
            let (phi, _) = augmented_exp(&costate_matrix(plant, seg.mode), &zero, seg.end - seg.start);
            l = phi * l;
        }
    }
    let mut c = DMatrix::zeros(rows.len(), n + m);
    for (i, r) in rows.iter().enumerate() {
        c.set_row(i, &r.transpose());
    }
    c
}

/// Result of the null-space step: `z` scaled so that `H(0) = 0`, or why it failed.
pub(crate) fn initial_costate(plant: &Plant, traj: &Trajectory) -> Result<DVector<f64>, String> {
    let sys = plant.system();
    let n = sys.dim();
    let c = conditions(plant, traj);
    let cols = c.ncols();
    // Pad to square so the SVD returns the full right singular basis.
    let mut sq = DMatrix::zeros(cols.max(c.nrows()), cols);
    sq.view_mut((0, 0), (c.nrows(), cols)).copy_from(&c);
    let svd = sq.svd(false, true);
    let v_t = svd.v_t.as_ref().ok_or("SVD failed")?;
    let sv = &svd.singular_values;
    let mut order: Vec<usize> = (0..sv.len()).collect();
    order.sort_by(|&a, &b| sv[a].total_cmp(&sv[b]));
    let smax = sv.max().max(1e-300);
    if sv.len() > 1 && sv[order[1]] < 1e-9 * smax {
        return Err("the costate conditions leave more than one direction free".into());
    }
    let v = v_t.row(order[0]).transpose();
    // H(0) = 1 + lambda(0)^T B (U - f_c) from rest with u = U sliding forwards.
    let denom = v.rows(0, n).dot(sys.b()) * (sys.u_max() - sys.friction());
    if denom.abs() < 1e-300 || !denom.is_finite() {
        return Err("H(0) = 0 cannot be met (the null vector has B^T lambda(0) = 0)".into());
    }
    Ok(-v / denom)
}

/// Builds the certificate from a trajectory: `z` from the null space, then the switching
/// function and Hamiltonian sampled on `samples` points plus the event instants. Returns the
/// sampled series too (with zero switching function and Hamiltonian when the null-space step
/// fails).
pub fn certify(plant: &Plant, traj: &Trajectory, samples: usize) -> (Certificate, TimeSeries) {
    let n = plant.system().dim();
    let z = match initial_costate(plant, traj) {
        Ok(z) => z,
        Err(note) => {
            let series = crate::series::sample_trajectory(plant, traj, None, samples);
            let c = Certificate { switching_function_ok: false, max_abs_hamiltonian: f64::NAN, note: Some(note), ..Default::default() };
            return (c, series);
        }
    };
    let initial_costate: Vec<f64> = z.rows(0, n).iter().copied().collect();
    let stuck_jumps: Vec<f64> = z.rows(n, z.len() - n).iter().copied().collect();
    let series = crate::series::sample_trajectory(plant, traj, Some((&initial_costate, &stuck_jumps)), samples);
    let max_abs_hamiltonian = series.hamiltonian.iter().fold(0.0_f64, |m, h| m.max(h.abs()));
    let note = switching_check(traj, &series.time, &series.switching_function, &series.input);
    let c = Certificate { switching_function_ok: note.is_none(), max_abs_hamiltonian, initial_costate, stuck_jumps, note };
    (c, series)
}

/// `None` when `u = -U sign(B^T lambda)` at every sample away from the control switches and
/// outside stuck intervals; otherwise where it fails.
fn switching_check(traj: &Trajectory, time: &[f64], s: &[f64], u: &[f64]) -> Option<String> {
    let tf = traj.end;
    let window = 1e-6 * tf;
    let switches: Vec<f64> = traj
        .segments
        .windows(2)
        .filter(|w| w[0].u != w[1].u)
        .map(|w| w[1].start)
        .collect();
    let stuck = traj.stuck_intervals(0.0);
    let scale = s.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    for ((&t, &sk), &uk) in time.iter().zip(s).zip(u) {
        if t < window || t > tf - window || switches.iter().any(|&ts| (t - ts).abs() <= window) {
            continue;
        }
        if stuck.iter().any(|iv| t >= iv[0] - window && t <= iv[1] + window) {
            continue;
        }
        if !(sk * uk < 0.0) && sk.abs() > 1e-9 * scale {
            return Some(format!("B^T lambda = {sk:.3e} has the wrong sign for u = {uk} at t = {t:.6}"));
        }
        if sk.abs() <= 1e-9 * scale {
            return Some(format!("B^T lambda vanishes at t = {t:.6}, away from any control switch"));
        }
    }
    None
}
