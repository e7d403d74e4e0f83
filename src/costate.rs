//! Costates of the time-optimal problem (sections 5 and 7): their dynamics on sliding and stuck
//! arcs, their jumps at the zero-velocity instants, and the initial costate from a null space.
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
//!
//! Both the certificate ([`crate::certificate`]) and the sampled series ([`crate::series`])
//! read the costates from here.

use nalgebra::{DMatrix, DVector};

use crate::sensitivity::breakaway_saltation;
use crate::simulation::{Mode, Plant, Segment, Trajectory};

/// How the costate changes between two consecutive segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Jump {
    /// Continuous.
    None,
    /// `lambda_{p+s} *= factor` (velocity reversal).
    Reversal { factor: f64 },
    /// Start of a stuck interval: `lambda_{p+s}(T^-) = 0` and a free jump.
    Stick,
    /// Spring breakaway with `f_s > f_c`: `lambda -= gain lambda_{p+s} grad(g)` with
    /// `grad(g) = m_s A^T e_q` the normal of the breakaway surface and
    /// `gain = (f_s - f_c) sigma / (m_s grad(g)^T f^+)`, the adjoint of the saltation matrix of
    /// [`crate::sensitivity`] (it keeps `H` continuous: `lambda^+ f^+ = lambda^- f^-`).
    Breakaway { gain: f64 },
    /// A grazing stop ([`crate::graze`]): a free jump, with no condition at the instant.
    Graze,
}

impl Jump {
    /// Applies the jump to the costate `lambda` (`nu`: the free jump of a stick, the next of
    /// the stuck jumps; the counter `stick` moves on at a stick).
    pub(crate) fn apply(&self, plant: &Plant, lambda: &mut DVector<f64>, nu: &[f64], stick: &mut usize) {
        let q = plant.system().velocity_index();
        match *self {
            Jump::Reversal { factor } => lambda[q] *= factor,
            Jump::Breakaway { gain } => {
                let lq = lambda[q];
                lambda.axpy(-gain * lq, &plant.system().force_gradient(), 1.0);
            }
            Jump::Stick | Jump::Graze => {
                lambda[q] += nu.get(*stick).copied().unwrap_or(0.0);
                *stick += 1;
            }
            Jump::None => {}
        }
    }
}

/// The costate jump into segment `k` of `traj`: [`Jump::Graze`] at its grazes, else [`jump`].
pub(crate) fn jump_in(plant: &Plant, traj: &Trajectory, k: usize) -> Jump {
    let seg = &traj.segments[k];
    if traj.grazes.contains(&seg.start) {
        Jump::Graze
    } else {
        jump(plant, &traj.segments[k - 1], seg)
    }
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
        (Mode::Stuck, Mode::Sliding(sigma)) if prev.u == next.u => match breakaway_saltation(plant, &next.x0, next.u, sigma) {
            Some(b) => Jump::Breakaway { gain: b.jump / b.rate_after },
            None => Jump::None,
        },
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

/// Number of free costate jumps (stuck starts and grazes) in a trajectory.
pub(crate) fn stick_count(plant: &Plant, traj: &Trajectory) -> usize {
    (1..traj.segments.len()).filter(|&k| matches!(jump_in(plant, traj, k), Jump::Stick | Jump::Graze)).count()
}

/// What one row of the costate conditions says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Condition {
    /// `B^T lambda(T_i) = 0` at control switch `i` (its index among the input's switch times).
    Switch(usize),
    /// `lambda_{p+s}(T^-) = 0` at the start of stuck interval `j`.
    Stick(usize),
}

/// The costate transition matrix over each segment of `traj` (`e^{-A^T tau}` sliding,
/// `e^{-(A^c)^T tau}` stuck; `None` for a segment of zero length), computed once for the
/// conditions and the certificate's walk along the arcs.
pub(crate) fn transitions(plant: &Plant, traj: &Trajectory) -> Vec<Option<DMatrix<f64>>> {
    traj.segments.iter().map(|seg| (seg.end > seg.start).then(|| plant.costate_transition(seg.mode, seg.end - seg.start))).collect()
}

/// [`conditions`] with what each row says, in the order of time. Switches are numbered by
/// counting the input's level changes along the trajectory (a switch while the mass stays
/// stuck counts but fixes nothing, so it has no row).
pub(crate) fn tagged_conditions(plant: &Plant, traj: &Trajectory) -> (DMatrix<f64>, Vec<Condition>) {
    tagged_conditions_with(plant, traj, &transitions(plant, traj))
}

/// [`tagged_conditions`] with the segments' costate [`transitions`].
pub(crate) fn tagged_conditions_with(plant: &Plant, traj: &Trajectory, phis: &[Option<DMatrix<f64>>]) -> (DMatrix<f64>, Vec<Condition>) {
    let sys = plant.system();
    let n = sys.dim();
    let q = sys.velocity_index();
    let m = stick_count(plant, traj);
    let mut l = DMatrix::zeros(n, n + m);
    l.view_mut((0, 0), (n, n)).fill_with_identity();
    let mut rows: Vec<DVector<f64>> = Vec::new();
    let mut tags: Vec<Condition> = Vec::new();
    let mut stick = 0;
    let mut switch = 0;
    for (k, seg) in traj.segments.iter().enumerate() {
        if k > 0 {
            let prev = &traj.segments[k - 1];
            match jump_in(plant, traj, k) {
                Jump::Reversal { factor } => {
                    let row = l.row(q) * factor;
                    l.set_row(q, &row);
                }
                Jump::Breakaway { gain } => {
                    let lq = l.row(q).clone_owned();
                    l.ger(-gain, &plant.system().force_gradient(), &lq.transpose(), 1.0);
                }
                Jump::Stick => {
                    rows.push(l.row(q).transpose());
                    tags.push(Condition::Stick(stick));
                    l[(q, n + stick)] += 1.0;
                    stick += 1;
                }
                Jump::Graze => {
                    l[(q, n + stick)] += 1.0;
                    stick += 1;
                }
                Jump::None => {}
            }
            if is_switch_condition(prev, seg) {
                rows.push((sys.b().transpose() * &l).transpose());
                tags.push(Condition::Switch(switch));
            }
            if prev.u != seg.u {
                switch += 1;
            }
        }
        if let Some(phi) = phis.get(k).and_then(|p| p.as_ref()) {
            l = phi * l;
        }
    }
    let mut c = DMatrix::zeros(rows.len(), n + m);
    for (i, r) in rows.iter().enumerate() {
        c.set_row(i, &r.transpose());
    }
    (c, tags)
}

/// Result of the null-space step, from the segments' costate [`transitions`]: `z` scaled so
/// that `H(0) = 0` and the dimension of the null space it was taken from, or why it failed.
///
/// The null space has more than one direction where a mode of the chain cannot be moved by
/// the input (a chain symmetric about the pushed mass: its antisymmetric modes are not
/// controllable). Their costate components never reach `B^T lambda` or `H`, so any null vector
/// serves; the one taken is the projection of `H(0)`'s normal `[f_0; 0]` onto the null space,
/// the combination best suited to `H(0) = 0`. Any null vector that passes the certificate's
/// checks is a valid Pontryagin costate, so a pass is sound; a failure then only says that this
/// one does not pass.
pub(crate) fn initial_costate_with(plant: &Plant, traj: &Trajectory, phis: &[Option<DMatrix<f64>>]) -> Result<(DVector<f64>, usize), String> {
    let basis = null_space(&tagged_conditions_with(plant, traj, phis).0)?;
    let v = match basis.as_slice() {
        [v] => v.clone(),
        _ => {
            let n = plant.system().dim();
            let first = traj.segments.first().ok_or("empty trajectory")?;
            let f0 = plant.dynamics(first.mode, first.u).1;
            let normal = DVector::from_fn(basis[0].len(), |i, _| if i < n { f0[i] } else { 0.0 });
            basis.iter().fold(DVector::zeros(normal.len()), |acc, b| acc + b * b.dot(&normal))
        }
    };
    Ok((normalise(plant, traj, v)?, basis.len()))
}

/// The right singular vector of `c` of the smallest singular value (unit length, sign
/// arbitrary), or an error when a second singular value is also below `1e-9` of the largest
/// (the null space has more than one direction).
pub(crate) fn null_vector(c: &DMatrix<f64>) -> Result<DVector<f64>, String> {
    match null_space(c)? {
        basis if basis.len() == 1 => Ok(basis.into_iter().next().expect("one vector")),
        _ => Err("the costate conditions leave more than one direction free".into()),
    }
}

/// The right singular vectors of `c` whose singular values are below `1e-9` of the largest,
/// and always the smallest one (unit length, signs arbitrary).
pub(crate) fn null_space(c: &DMatrix<f64>) -> Result<Vec<DVector<f64>>, String> {
    let cols = c.ncols();
    // Pad to square so the SVD returns the full right singular basis.
    let mut sq = DMatrix::zeros(cols.max(c.nrows()), cols);
    sq.view_mut((0, 0), (c.nrows(), cols)).copy_from(c);
    let svd = sq.svd(false, true);
    let v_t = svd.v_t.as_ref().ok_or("SVD failed")?;
    let sv = &svd.singular_values;
    let mut order: Vec<usize> = (0..sv.len()).collect();
    order.sort_by(|&a, &b| sv[a].total_cmp(&sv[b]));
    let smax = sv.max().max(1e-300);
    let first = *order.first().ok_or("no unknowns")?;
    let mut basis = vec![v_t.row(first).transpose()];
    basis.extend(order[1..].iter().take_while(|&&k| sv[k] < 1e-9 * smax).map(|&k| v_t.row(k).transpose()));
    Ok(basis)
}

/// Scales a null vector `v = [lambda(0); nu]` so that `H(0) = 1 + lambda(0)^T f_0 = 0`, which
/// also fixes its sign (`f_0`: from rest, the first segment's forcing, `B (u - f_c sigma)`
/// sliding, none stuck).
pub(crate) fn normalise(plant: &Plant, traj: &Trajectory, v: DVector<f64>) -> Result<DVector<f64>, String> {
    let n = plant.system().dim();
    let first = traj.segments.first().ok_or("empty trajectory")?;
    let denom = v.rows(0, n).dot(&plant.dynamics(first.mode, first.u).1);
    if denom.abs() < 1e-300 || !denom.is_finite() {
        return Err("H(0) = 0 cannot be met (the null vector has B^T lambda(0) = 0)".into());
    }
    Ok(-v / denom)
}


#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{System, SystemParams};
    use crate::simulation::{EventKind, Input};

    #[test]
    fn spring_breakaway_jump_keeps_h_continuous_and_is_the_adjoint_of_the_saltation() {
        // The benchmark with f_s = 1.5 f_c: pushed for 1 s, then the input is off; mass 1
        // slides to a stop, sticks (|F| < f_s), and the spring pulls it free when its force
        // reaches f_s = 0.6.
        let sys = System::new(SystemParams { static_friction: Some(0.6), ..Default::default() }).unwrap();
        let plant = Plant::new(&sys);
        let traj = plant.simulate(&Input { times: vec![1.5], levels: vec![1.0, 0.0] }, 8.0).unwrap();
        assert!(traj.events.iter().any(|e| e.kind == EventKind::Breakaway { by_switch: false }), "{:?}", traj.events);
        let k = traj.segments.windows(2).position(|w| w[0].mode == Mode::Stuck && w[1].mode != Mode::Stuck).unwrap() + 1;
        let (prev, next) = (&traj.segments[k - 1], &traj.segments[k]);
        let x = &next.x0;
        let field = |seg: &Segment| {
            let (a, f) = plant.dynamics(seg.mode, seg.u);
            a * x + f
        };
        let (f_minus, f_plus) = (field(prev), field(next));
        assert!((f_plus[2] - 0.2).abs() < 1e-9, "the acceleration jumps by (f_s - f_c) / m_1: {}", f_plus[2]);
        let Jump::Breakaway { gain } = jump(&plant, prev, next) else { panic!("{:?}", jump(&plant, prev, next)) };
        let grad = sys.force_gradient();
        // The saltation matrix of the breakaway surface F(x) = f_s (crate::sensitivity).
        let s = DMatrix::identity(4, 4) + (&f_plus - &f_minus) * grad.transpose() / grad.dot(&f_minus);
        for lambda_minus in [DVector::from_vec(vec![0.3, -1.2, 0.7, 2.0]), DVector::from_vec(vec![-1.0, 0.5, -0.25, 0.1])] {
            let mut lambda_plus = lambda_minus.clone();
            Jump::Breakaway { gain }.apply(&plant, &mut lambda_plus, &[], &mut 0);
            // H = 1 + lambda f continuous across the jump.
            assert!((lambda_plus.dot(&f_plus) - lambda_minus.dot(&f_minus)).abs() < 1e-12);
            // lambda^- = S^T lambda^+: the costate is the adjoint of the perturbation flow (to
            // the simulation's breakaway margin of 1e-12 U, which is in f^+ but not in the jump).
            assert!((s.transpose() * &lambda_plus - &lambda_minus).amax() < 1e-10);
        }
    }
}
