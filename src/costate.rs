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
//! each such jump `nu_j` is an extra unknown. The unknowns `z = [lambda(t_f); nu]` satisfy one
//! homogeneous condition per control switch (`B^T lambda = 0`, eq. (19), (25), (43), (63)) and
//! per stuck start; `z` spans the null space of that matrix and is scaled so that `H(0) = 0`
//! (eq. (44), (64)).
//!
//! The costate is anchored at the final time and walked backwards, never forwards from
//! `lambda(0)`: with a damper, a damped mode's costate component grows as `e^{zeta omega t}`
//! forwards, so in `lambda(0)` it is `e^{-zeta omega t_f}` smaller than the rest (`e^{-20}` on
//! a long damped manoeuvre), below rounding, and a forward walk multiplies that rounding back
//! up by the same factor. Backwards the flow shrinks what it does not keep, so the conditions'
//! entries stay of the size of the costate itself, each arc's costate comes from the walk
//! back to it ([`segment_costates`]), and within an arc the certificate's sign check and the
//! sampled series step backwards from its end as well (a region IV arc can last hundreds of
//! seconds). For an undamped chain both directions are the same; the paper's own costates
//! (eq. (25), (43), (63)) are written from `lambda(0)`, which is reported alongside.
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
    /// Undoes the jump: from the costate just after it (`lambda`) to just before; `nu` the free
    /// jump of a stick or graze (this one's). `false` when the costate before cannot be
    /// recovered (a reversal with no deceleration before it, factor 0, or a breakaway that
    /// cancels the costate of `v_s`).
    pub(crate) fn unapply(&self, plant: &Plant, lambda: &mut DVector<f64>, nu: f64) -> bool {
        let q = plant.system().velocity_index();
        match *self {
            Jump::Reversal { factor } => {
                lambda[q] /= factor;
                lambda[q].is_finite()
            }
            Jump::Breakaway { gain } => {
                let g = plant.system().force_gradient();
                let lq = lambda[q] / (1.0 - gain * g[q]);
                lambda.axpy(gain * lq, &g, 1.0);
                lq.is_finite()
            }
            Jump::Stick | Jump::Graze => {
                lambda[q] -= nu;
                true
            }
            Jump::None => true,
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

/// The costate's backward transition over each segment of `traj`, from its end to its start
/// (`e^{A^T tau}` sliding, `e^{(A^c)^T tau}` stuck; `None` for a segment of zero length),
/// computed once for the conditions and the certificate's walk along the arcs.
pub(crate) fn transitions(plant: &Plant, traj: &Trajectory) -> Vec<Option<DMatrix<f64>>> {
    traj.segments.iter().map(|seg| (seg.end > seg.start).then(|| plant.costate_transition(seg.mode, seg.start - seg.end))).collect()
}

/// The costate conditions of a trajectory in the unknowns `z = [lambda(t_f); nu]`.
pub(crate) struct Conditions {
    /// One row per condition, in the order of time.
    pub matrix: DMatrix<f64>,
    /// What each row says.
    pub tags: Vec<Condition>,
    /// The map `z -> lambda(0)`.
    pub initial: DMatrix<f64>,
}

/// [`tagged_conditions_with`] with the segments' own [`transitions`].
pub(crate) fn tagged_conditions(plant: &Plant, traj: &Trajectory) -> Result<Conditions, String> {
    tagged_conditions_with(plant, traj, &transitions(plant, traj))
}

/// The costate conditions of `traj` ([`Conditions`]), walked backwards from `t_f` with the
/// segments' backward costate [`transitions`]. Switches are numbered by counting the input's
/// level changes along the trajectory (a switch while the mass stays stuck counts but fixes
/// nothing, so it has no row). Fails where a jump cannot be undone ([`Jump::unapply`]).
pub(crate) fn tagged_conditions_with(plant: &Plant, traj: &Trajectory, phis: &[Option<DMatrix<f64>>]) -> Result<Conditions, String> {
    let sys = plant.system();
    let n = sys.dim();
    let q = sys.velocity_index();
    let m = stick_count(plant, traj);
    // `l`: the map z -> lambda at the current instant, walking backwards from lambda(t_f).
    let mut l = DMatrix::zeros(n, n + m);
    l.view_mut((0, 0), (n, n)).fill_with_identity();
    // The rows latest first (reversed at the end: at one boundary a stick's row, which is
    // before the jump, comes before the switch's, after it).
    let mut rows: Vec<(DVector<f64>, Condition)> = Vec::new();
    let mut stick = m;
    let mut switch = traj.segments.windows(2).filter(|w| w[0].u != w[1].u).count();
    // Work space: the product `phi l` and one column (the walk allocates nothing per segment).
    let mut product = l.clone();
    let mut column = DVector::zeros(n);
    for (k, seg) in traj.segments.iter().enumerate().rev() {
        if let Some(phi) = phis.get(k).and_then(|p| p.as_ref()) {
            phi.mul_to(&l, &mut product);
            std::mem::swap(&mut l, &mut product);
        }
        if k == 0 {
            break;
        }
        let prev = &traj.segments[k - 1];
        if prev.u != seg.u {
            switch -= 1;
        }
        if is_switch_condition(prev, seg) {
            rows.push(((sys.b().transpose() * &l).transpose(), Condition::Switch(switch)));
        }
        // The jump undone on the map, column by column (it is linear in lambda and in its own
        // free jump, whose column is the stick's).
        let jump = jump_in(plant, traj, k);
        let free = matches!(jump, Jump::Stick | Jump::Graze);
        if free {
            stick -= 1;
        }
        let mut undone = true;
        for j in 0..n + m {
            column.copy_from(&l.column(j));
            undone &= jump.unapply(plant, &mut column, if free && j == n + stick { 1.0 } else { 0.0 });
            l.set_column(j, &column);
        }
        if !undone || !l.row(q).iter().all(|v| v.is_finite()) {
            return Err(format!("the costate cannot be walked back through t = {:.4} (a velocity reversal with no deceleration before it)", seg.start));
        }
        if jump == Jump::Stick {
            rows.push((l.row(q).transpose(), Condition::Stick(stick)));
        }
    }
    rows.reverse();
    let mut matrix = DMatrix::zeros(rows.len(), n + m);
    for (i, (r, _)) in rows.iter().enumerate() {
        matrix.set_row(i, &r.transpose());
    }
    Ok(Conditions { matrix, tags: rows.into_iter().map(|(_, t)| t).collect(), initial: l })
}

/// Result of the null-space step, from the segments' backward costate [`transitions`]: `z =
/// [lambda(t_f); nu]` scaled so that `H(0) = 0`, the map `z -> lambda(0)`, and the dimension
/// of the null space it was taken from, or why it failed.
///
/// The null space has more than one direction where a mode of the chain cannot be moved by
/// the input (a chain symmetric about the pushed mass: its antisymmetric modes are not
/// controllable). Their costate components never reach `B^T lambda` or `H`, so any null vector
/// serves; the one taken is the projection of `H(0)`'s normal onto the null space, the
/// combination best suited to `H(0) = 0`. Any null vector that passes the certificate's
/// checks is a valid Pontryagin costate, so a pass is sound; a failure then only says that this
/// one does not pass.
pub(crate) fn final_costate_with(plant: &Plant, traj: &Trajectory, phis: &[Option<DMatrix<f64>>]) -> Result<(DVector<f64>, DMatrix<f64>, usize), String> {
    let conditions = tagged_conditions_with(plant, traj, phis)?;
    let basis = null_space(&conditions.matrix)?;
    let v = match basis.as_slice() {
        [v] => v.clone(),
        _ => {
            let normal = conditions.initial.transpose() * initial_forcing(plant, traj)?;
            basis.iter().fold(DVector::zeros(normal.len()), |acc, b| acc + b * b.dot(&normal))
        }
    };
    let z = normalise(plant, traj, &conditions.initial, v)?;
    Ok((z, conditions.initial, basis.len()))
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

/// The forcing of the first segment, `B (u - f_c sigma)` sliding, none stuck (`H(0) = 1 +
/// lambda(0)^T f_0` from rest).
fn initial_forcing(plant: &Plant, traj: &Trajectory) -> Result<DVector<f64>, String> {
    let first = traj.segments.first().ok_or("empty trajectory")?;
    Ok(plant.dynamics(first.mode, first.u).1)
}

/// Scales a null vector `v = [lambda(t_f); nu]` so that `H(0) = 1 + lambda(0)^T f_0 = 0`, which
/// also fixes its sign (`initial`: the map `z -> lambda(0)` of [`Conditions`]).
pub(crate) fn normalise(plant: &Plant, traj: &Trajectory, initial: &DMatrix<f64>, v: DVector<f64>) -> Result<DVector<f64>, String> {
    let denom = (initial * &v).dot(&initial_forcing(plant, traj)?);
    if denom.abs() < 1e-300 || !denom.is_finite() {
        return Err("H(0) = 0 cannot be met (the null vector has B^T lambda(0) = 0)".into());
    }
    Ok(-v / denom)
}

/// The costate at the start (after its jump) and at the end of every segment of `traj`, walked
/// backwards from `lambda(t_f)` (`last`) with the free jumps `nu` and the backward
/// [`transitions`]; `None` where a jump cannot be undone.
pub(crate) fn segment_costates(plant: &Plant, traj: &Trajectory, phis: &[Option<DMatrix<f64>>], last: &[f64], nu: &[f64]) -> Option<Vec<[DVector<f64>; 2]>> {
    let mut lambda = DVector::from_column_slice(last);
    let mut free = nu.len();
    let mut out = vec![[DVector::zeros(0), DVector::zeros(0)]; traj.segments.len()];
    for k in (0..traj.segments.len()).rev() {
        let end = lambda.clone();
        if let Some(phi) = phis.get(k).and_then(|p| p.as_ref()) {
            lambda = phi * lambda;
        }
        out[k] = [lambda.clone(), end];
        if k > 0 {
            let jump = jump_in(plant, traj, k);
            let mut size = 0.0;
            if matches!(jump, Jump::Stick | Jump::Graze) {
                free = free.checked_sub(1)?;
                size = nu[free];
            }
            if !jump.unapply(plant, &mut lambda, size) {
                return None;
            }
        }
    }
    Some(out)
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
        for lambda_plus in [DVector::from_vec(vec![0.3, -1.2, 0.7, 2.0]), DVector::from_vec(vec![-1.0, 0.5, -0.25, 0.1])] {
            let mut lambda_minus = lambda_plus.clone();
            assert!(Jump::Breakaway { gain }.unapply(&plant, &mut lambda_minus, 0.0));
            // H = 1 + lambda f continuous across the jump.
            assert!((lambda_plus.dot(&f_plus) - lambda_minus.dot(&f_minus)).abs() < 1e-12);
            // lambda^- = S^T lambda^+: the costate is the adjoint of the perturbation flow (to
            // the simulation's breakaway margin of 1e-12 U, which is in f^+ but not in the jump).
            assert!((s.transpose() * &lambda_plus - &lambda_minus).amax() < 1e-10);
        }
    }
}
