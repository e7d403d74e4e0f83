//! Grazing stops: instants where the velocity of the pushed mass touches zero on a sliding arc
//! without changing sign (`v_s = 0` and `v_s' = 0` together), and the optimality condition
//! there.
//!
//! Near such an instant `t_c` the profiles split into two branches. On branch A the mass just
//! misses stopping (`min sigma v_s > 0`) and the final state is a smooth function of the switch
//! times. On branch B it stops, sticks for an instant and breaks free when the force on it
//! reaches `f_c` again (with `f_s = f_c`, at about `t_c`), so compared with A's formula slid
//! through the dip it gains the velocity `-min sigma v_s`: branch B's final state is branch A's
//! plus that depth times the response to a velocity kick at `t_c`, a kink of first order along
//! the surface `g = min sigma v_s = 0`. The kink descent of the solver
//! ([`crate::solver`]'s `kink_descent`) stops on that surface where `t_f` is smallest.
//!
//! A minimum on the kink satisfies the first-order conditions of both branches with a
//! multiplier for `g` (B-stationarity of the complementarity problem `s >= 0`, `s + g >= 0`,
//! `s (s + g) = 0`): `grad t_f = J_A^T nu + c grad g` with `0 <= c <= -nu^T W`, `W` the kick
//! response. In costate terms (Clarke's generalised gradient is the convex hull of the
//! branches' linearisations) the costate of `v_s` has a free jump at `t_c`,
//! `lambda_q(t_c^-) = rho lambda_q(t_c^+)` with `rho` in `[0, 1]`: `rho = 1` is branch A's
//! continuous costate, `rho = 0` branch B's stick condition `lambda_q(T^-) = 0` (eq. (59)). The
//! jump keeps `H` continuous since `v_s' = 0` there. So the certificate checks Pontryagin's
//! conditions on branch A's run (the dip slid through, the segment split at `t_c`) with one
//! more free jump per graze, and `rho` in `[0, 1]` ([`crate::certificate`]).
//!
//! With `f_s > f_c` a stop at a graze sticks until the force reaches `f_s`, a finite time, so
//! the final state jumps across the surface: the profiles near `t_c` that just miss stopping
//! (branch A) end far from those that stop (branch B), and only B's side is feasible near a
//! profile of B. There the stop instant `t_c` moves as the square root of the depth, but the
//! final state stays continuously differentiable up to the surface: the stop only zeroes the
//! variation of `v_s` (the saltation `I - e_q e_q^T`, whatever the deceleration before it),
//! and the difference between sliding with `v_s ~ 0` and sticking is of higher order. The
//! kink descent stops at B's edge, the *tangential stop* (`v_s = 0` with `v_s' = 0`, so
//! `u + F = sigma f_c`, then a stick until `|u + F|` reaches `f_s`): a minimum of `t_f` over B
//! with the constraint `g = min sigma v_s <= 0` active. Its KKT condition is
//! `grad t_f = J_B^T mu - nu grad g` with `nu >= 0`, and in costate terms (`lambda` the
//! gradient of the cost with `H = 1 + lambda^T f = 0`) the term `nu grad g = nu sigma e_q` at
//! `t_c` replaces eq. (59)'s `lambda_q(t_c^-) = 0` by `lambda_q(t_c^-) = nu sigma`: a free jump
//! with no condition (`H` stays continuous since `v_s' = 0` there), and
//! `sigma lambda_q(t_c^-) >= 0`. Deepening the stop by `|g|` on the profiles that reach the
//! target lengthens `t_f` by `nu |g|` (tested against an independent Gauss-Newton). The
//! conditions are written on the run stopped at the bottom of the dip ([`stop_split`]), which
//! is the plain run where the dip touches zero and, unlike it, smooth in the switch times.

use nalgebra::DVector;

use crate::simulation::{Input, Mode, Plant, Segment, Trajectory};

/// Deepest dip of `sigma v_s`, relative to the largest `|v_s|` of the run, taken for a graze.
pub(crate) const DEPTH: f64 = 1e-2;

/// Samples of `v_s` per sliding segment in the search for dips.
const SAMPLES: usize = 64;

/// Least half-width of a window around a graze seen as an event, relative to `t_f` (room for
/// the dip to move while the solver perturbs the switch times).
/// Measured on the 20 points of the 5,000-point coverage run that 1e-3 left uncertified:
/// 2e-3 and 3e-3 certified 5 of them, 5e-3 9 (every one that any of these widths did), 1e-2 6.
const WIDTH: f64 = 5e-3;

/// Longest stuck interval, relative to `t_f`, taken for the stick of a graze on branch B.
const SHORT_STICK: f64 = 1e-2;

/// `sigma v_s` along the sliding segment `seg`, as a function of the instant: the velocity of
/// [`state`], bit for bit, and from the modes without its two matrices for an undamped chain
/// (golden section asks for ~150 values per dip).
fn speed<'a>(plant: &'a Plant, seg: &'a Segment) -> impl Fn(f64) -> f64 + 'a {
    let sys = plant.system();
    let sigma = match seg.mode {
        Mode::Sliding(sigma) => sigma,
        Mode::Stuck => 0.0,
    };
    let f = plant.dynamics(seg.mode, seg.u).1;
    let modes = plant.modes_of(seg.mode);
    move |t: f64| match (seg.mode, modes) {
        (Mode::Stuck, _) => 0.0,
        (_, Some(modes)) => sigma * modes.velocity_after(&seg.x0, &f, t - seg.start, sys.actuated()),
        (_, None) => sigma * state(plant, seg, t)[sys.velocity_index()],
    }
}

/// The exact state at `t` of the segment `seg`.
fn state(plant: &Plant, seg: &Segment, t: f64) -> DVector<f64> {
    let f = plant.dynamics(seg.mode, seg.u).1;
    let (phi, gamma) = plant.augmented(seg.mode, &f, t - seg.start);
    phi * &seg.x0 + gamma
}

/// The minimum of `sigma v_s` over `[a, b]` within the sliding segment `seg`, by golden-section
/// search: `(instant, value)`.
fn minimum(plant: &Plant, seg: &Segment, [mut a, mut b]: [f64; 2]) -> (f64, f64) {
    let speed = speed(plant, seg);
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        if b - a <= 4.0 * f64::EPSILON * b.abs() {
            break;
        }
        let (x1, x2) = (b - ratio * (b - a), a + ratio * (b - a));
        if speed(x1) <= speed(x2) {
            b = x2;
        } else {
            a = x1;
        }
    }
    // Golden section leaves the instant to the square root of rounding (the minimum is flat);
    // Newton on `v_s' = 0` (exact derivatives of the linear flow) finishes it, so that the
    // instant of the costate's jump is smooth in the switch times.
    let (m, f) = plant.dynamics(seg.mode, seg.u);
    let q = plant.system().velocity_index();
    let mut t = 0.5 * (a + b);
    let (lo, hi) = (a.min(t), b.max(t));
    for _ in 0..4 {
        let x = state(plant, seg, t);
        let rate = m * &x + &f;
        let curvature = (m * &rate)[q];
        if !(curvature.abs() > 0.0) {
            break;
        }
        let next = t - rate[q] / curvature;
        if !(lo <= next && next <= hi) {
            break;
        }
        t = next;
    }
    (t, speed(t))
}

/// Windows around the near-grazes of the run `traj`: with `f_s > f_c` those of
/// [`tangential_windows`]; with `f_s = f_c` short stuck intervals
/// entered and left sliding the same way (branch B), velocity zeros after which the mass moves
/// on the same way, and interior dips of `sigma v_s` below [`DEPTH`] of the largest `|v_s|`
/// (branch A). Each window is clear of the run's control switches.
pub(crate) fn windows(plant: &Plant, traj: &Trajectory) -> Vec<[f64; 2]> {
    let sys = plant.system();
    if sys.friction() == 0.0 {
        return Vec::new();
    }
    if sys.has_static_excess() {
        return tangential_windows(plant, traj, dips(plant, traj), STOP_WINDOWS[0]);
    }
    let tf = traj.end;
    let segs = &traj.segments;
    let mut out = dips(plant, traj);
    // Branch B: a short stick, or a stop the mass passes on the same way.
    for k in 1..segs.len().saturating_sub(1) {
        let (prev, seg, next) = (&segs[k - 1], &segs[k], &segs[k + 1]);
        let same_way = matches!((prev.mode, next.mode), (Mode::Sliding(a), Mode::Sliding(b)) if a == b);
        if seg.mode == Mode::Stuck && same_way && prev.u == seg.u && seg.u == next.u && seg.end - seg.start <= SHORT_STICK * tf {
            let w = (seg.end - seg.start).max(WIDTH * tf);
            out.push([seg.start - w, seg.end + 2.0 * w]);
        }
    }
    for w in segs.windows(2) {
        if matches!((w[0].mode, w[1].mode), (Mode::Sliding(a), Mode::Sliding(b)) if a == b) && w[0].u == w[1].u && w[1].x0[sys.velocity_index()] == 0.0 {
            let h = WIDTH * tf;
            out.push([w[1].start - h, w[1].start + h]);
        }
    }
    tidy(out, traj)
}

/// Windows around the near-tangential stops of `traj` with `f_s > f_c`: stops into a stuck
/// interval where the pushed mass's deceleration just before is below [`TANGENT`]` f_c / m_s`
/// and the run sliding through would come back up (each window `width t_f` to each side, to
/// hold the bottom of that dip), added to `dips` (the runs that just miss stopping, [`dips`]), tidied.
fn tangential_windows(plant: &Plant, traj: &Trajectory, mut out: Vec<[f64; 2]>, width: f64) -> Vec<[f64; 2]> {
    let sys = plant.system();
    let (q, fc, tf) = (sys.velocity_index(), sys.friction(), traj.end);
    let room = 1e-6 * tf;
    for (k, w) in traj.segments.windows(2).enumerate() {
        let (prev, seg) = (&w[0], &w[1]);
        let Mode::Sliding(sigma) = prev.mode else { continue };
        if seg.mode != Mode::Stuck || prev.u != seg.u {
            continue;
        }
        // A dip: v_s'' > 0 at the stop (the run slid through comes back up).
        let (m, f) = plant.dynamics(prev.mode, prev.u);
        let rate = m * &seg.x0 + &f;
        if !((sys.coupling_force(&seg.x0) + seg.u - sigma * fc).abs() <= TANGENT * fc) || !(sigma * (m * &rate)[q] > 0.0) {
            continue;
        }
        // Room for the bottom of the dip to move while Newton moves the switch times, inside
        // the sliding arc before the stop and before the next control switch.
        let next_switch = traj.segments[k + 1..].windows(2).find(|p| p[0].u != p[1].u).map_or(tf, |p| p[1].start);
        out.push([(seg.start - width * tf).max(prev.start + room), (seg.start + width * tf).min(next_switch - room)]);
    }
    tidy(out, traj)
}

/// Half-widths of the window around a near-tangential stop, relative to `t_f` (clipped to the
/// sliding arc before the stop and the next control switch): the first for the certificate,
/// all in turn for Newton ([`window_sets`]). Measured on the 30 points of the 5,000-point
/// static-friction run that 1e-3 left uncertified: 5e-3 alone certified 12 of them, 1e-2 15,
/// 2e-2 11, 5e-2 10 (a wide window can hold a second dip, a narrow one loses the bottom as
/// Newton moves the times); of the 19 that 1e-2 left, other widths certified 4.
const STOP_WINDOWS: [f64; 3] = [1e-2, 5e-3, 2e-2];

/// The windows of [`windows`], and with `f_s > f_c` the same at each width of
/// [`STOP_WINDOWS`] in turn: the sets Newton on a graze tries one after the other.
pub(crate) fn window_sets(plant: &Plant, traj: &Trajectory) -> Vec<Vec<[f64; 2]>> {
    let sys = plant.system();
    if !sys.has_static_excess() || sys.friction() == 0.0 {
        return vec![windows(plant, traj)];
    }
    // (the dips do not depend on the width: sampled once)
    let dips = dips(plant, traj);
    STOP_WINDOWS.iter().map(|&w| tangential_windows(plant, traj, dips.clone(), w)).collect()
}

/// Largest `|m_s v_s'|` just before a stop, relative to `f_c`, for a stop taken as a near-
/// tangential one (Newton on the equations of [`stop_split`] then moves it to tangency).
/// Measured on the 5,000-point static-friction coverage run: 1e-2 certified 98.96%, 0.5
/// 99.20% (the descent often ends well short of tangency); on the 42 points uncertified with
/// 1e-2, 1.0 certified one more than 0.5.
const TANGENT: f64 = 0.5;

/// Least half-width of the window around a dip, relative to `t_f` (within its segment).
/// Measured on the 5,000-point coverage run: the two samples either side alone certified
/// 99.72%, 1e-2 99.74% (on the 11 points left uncertified, 1e-2 certified 2 and 5e-3 1), with
/// one path mismatch fewer; the static-friction run unchanged.
const DIP_WIDTH: f64 = 1e-2;

/// Windows around the interior local minima of `sigma v_s` on the sliding arcs of `traj` below
/// [`DEPTH`] of the largest `|v_s|` (sampled, [`SAMPLES`] per segment).
fn dips(plant: &Plant, traj: &Trajectory) -> Vec<[f64; 2]> {
    let sys = plant.system();
    let tf = traj.end;
    let segs = &traj.segments;
    let q = sys.velocity_index();
    let mut samples: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut vmax = 0.0_f64;
    for seg in segs {
        let Mode::Sliding(sigma) = seg.mode else { continue };
        if seg.end - seg.start <= 1e-9 * tf {
            continue;
        }
        // One exact step matrix per segment, applied SAMPLES times.
        let dt = (seg.end - seg.start) / SAMPLES as f64;
        let (phi, gamma) = plant.augmented(seg.mode, &plant.dynamics(seg.mode, seg.u).1, dt);
        let mut x = seg.x0.clone();
        let mut s: Vec<(f64, f64)> = Vec::with_capacity(SAMPLES + 1);
        for j in 0..=SAMPLES {
            s.push((seg.start + dt * j as f64, sigma * x[q]));
            x = &phi * &x + &gamma;
        }
        vmax = s.iter().fold(vmax, |m, p| m.max(p.1.abs()));
        samples.push(s);
    }
    let level = DEPTH * vmax;
    let mut out: Vec<[f64; 2]> = Vec::new();
    for s in &samples {
        for j in 1..s.len() - 1 {
            if s[j].1 < level && s[j].1 <= s[j - 1].1 && s[j].1 <= s[j + 1].1 {
                // At least DIP_WIDTH t_f to each side, inside the segment.
                let (h, a, b, room) = (DIP_WIDTH * tf, s[0].0, s[s.len() - 1].0, 1e-6 * tf);
                out.push([(s[j].0 - h).max(a + room).min(s[j - 1].0), (s[j].0 + h).min(b - room).max(s[j + 1].0)]);
            }
        }
    }
    out
}

/// `out` clear of the control switches of `traj` (a window straddling one is dropped) and of
/// its ends, sorted, disjoint.
fn tidy(mut out: Vec<[f64; 2]>, traj: &Trajectory) -> Vec<[f64; 2]> {
    let (segs, tf) = (&traj.segments, traj.end);
    let switches: Vec<f64> = segs.windows(2).filter(|w| w[0].u != w[1].u).map(|w| w[1].start).collect();
    out.retain(|w| w[0] > 0.0 && w[1] < tf && !switches.iter().any(|&s| w[0] <= s && s <= w[1]));
    out.sort_by(|a, b| a[0].total_cmp(&b[0]));
    out.dedup_by(|b, a| b[0] <= a[1]);
    out
}

/// Branch A's run of `input` to `t_end` with the dips in `windows` slid through
/// (`slide_after` as in [`Plant::simulate_sliding_after`]), its sliding segments split at the
/// minimum of `sigma v_s` in each window, listed in [`Trajectory::grazes`]; with the depth
/// `min sigma v_s` of each. `None` when a window is not inside one sliding segment, or its
/// minimum lies at the window's edge (no dip there).
pub(crate) fn split(plant: &Plant, input: &Input, t_end: f64, slide_after: f64, windows: &[[f64; 2]]) -> Option<(Trajectory, Vec<f64>)> {
    let traj = plant.simulate_sliding_through(input, t_end, slide_after, windows).ok()?;
    split_run(plant, traj, windows)
}

/// The run `traj` (sliding through each of `windows`) with its sliding segments split at the
/// minimum of `sigma v_s` in each window, as [`split`] does.
pub(crate) fn split_run(plant: &Plant, mut traj: Trajectory, windows: &[[f64; 2]]) -> Option<(Trajectory, Vec<f64>)> {
    let mut depths = Vec::with_capacity(windows.len());
    for w in windows {
        let k = traj.segments.iter().position(|s| s.start <= w[0] && w[1] <= s.end && matches!(s.mode, Mode::Sliding(_)))?;
        let seg = traj.segments[k].clone();
        let (t, value) = minimum(plant, &seg, *w);
        let edge = 1e-6 * (w[1] - w[0]);
        if !(w[0] + edge < t && t < w[1] - edge) {
            return None;
        }
        let second = Segment { start: t, end: seg.end, x0: state(plant, &seg, t), u: seg.u, mode: seg.mode };
        traj.segments[k].end = t;
        traj.segments.insert(k + 1, second);
        traj.grazes.push(t);
        depths.push(value);
    }
    Some((traj, depths))
}

/// With `f_s > f_c`, the run of `input` that stops at the bottom of the dip of `v_s` in
/// `window` ([`tangential_windows`]): it slides through the window to the bottom `t_c` of the
/// dip and is stopped there ([`Plant::simulate_with`]), whatever the sign of the depth. On the
/// profiles whose dip touches zero this is the plain run, and unlike the plain run (whose
/// stop instant moves as the square root of the depth) it is smooth in the switch times, so
/// Newton can solve on it. Its stop is listed in [`Trajectory::grazes`] (where the costate
/// gets a free jump with no condition, [`crate::costate::Jump::Graze`]). With the depth
/// `min sigma v_s` ([`split`]). `None` when there is no dip in the window or the mass does not
/// stick at its bottom.
pub(crate) fn stop_split(plant: &Plant, input: &Input, t_end: f64, slide_after: f64, window: [f64; 2]) -> Option<(Trajectory, f64)> {
    let (through, depths) = split(plant, input, t_end, slide_after, &[window])?;
    let bottom = *through.grazes.first()?;
    let mut run = plant.simulate_with(input, t_end, slide_after, &[[window[0], bottom]], &[bottom]).ok()?;
    let k = (1..run.segments.len()).find(|&k| {
        let seg = &run.segments[k];
        seg.mode == Mode::Stuck && matches!(run.segments[k - 1].mode, Mode::Sliding(_)) && window[0] <= seg.start && seg.start <= window[1]
    })?;
    let stop = run.segments[k].start;
    run.grazes.push(stop);
    Some((run, depths[0]))
}

/// The run on which the conditions at the grazes in `windows` are written, with the depth of
/// each: with `f_s = f_c` the run sliding through them ([`split`]); with `f_s > f_c` the run
/// that stops at its one tangential stop ([`stop_split`]; `None` for more windows).
pub(crate) fn branch_run(plant: &Plant, input: &Input, t_end: f64, slide_after: f64, windows: &[[f64; 2]]) -> Option<(Trajectory, Vec<f64>)> {
    if !plant.system().has_static_excess() {
        return split(plant, input, t_end, slide_after, windows);
    }
    match windows {
        [] => split(plant, input, t_end, slide_after, windows),
        [w] => stop_split(plant, input, t_end, slide_after, *w).map(|(run, depth)| (run, vec![depth])),
        _ => None,
    }
}

/// The input a run was simulated with (its segments' levels).
pub(crate) fn input_of(traj: &Trajectory) -> Input {
    let mut times = Vec::new();
    let mut levels = vec![traj.segments.first().map_or(0.0, |s| s.u)];
    for w in traj.segments.windows(2) {
        if w[1].u != w[0].u {
            times.push(w[1].start);
            levels.push(w[1].u);
        }
    }
    Input { times, levels }
}

/// The run on which the costates of `certificate` live: `traj` itself, or for a certificate
/// passed at grazes, branch A's run of the same input split at them ([`split`]).
pub(crate) fn costate_run<'a>(plant: &Plant, traj: &'a Trajectory, certificate: &crate::solution::Certificate) -> std::borrow::Cow<'a, Trajectory> {
    if certificate.grazes.is_empty() {
        return std::borrow::Cow::Borrowed(traj);
    }
    match branch_run(plant, &input_of(traj), traj.end, f64::INFINITY, &certificate.grazes) {
        Some((run, _)) => std::borrow::Cow::Owned(run),
        None => std::borrow::Cow::Borrowed(traj),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{System, SystemParams};

    #[test]
    fn a_window_without_a_dip_is_refused_and_a_run_gives_back_its_input() {
        // The benchmark pushed for 1 s from rest: v_1 grows on [0.2, 0.4] (no dip there).
        let sys = System::new(SystemParams::default()).unwrap();
        let plant = Plant::new(&sys);
        let input = Input { times: vec![1.0, 2.0], levels: vec![1.0, -1.0, 1.0] };
        let traj = plant.simulate(&input, 3.0).unwrap();
        assert_eq!(input_of(&traj), input);
        assert!(split(&plant, &input, 3.0, f64::INFINITY, &[[0.2, 0.4]]).is_none());
        // No window: the plain run, bit for bit, with no graze.
        let (run, depths) = split(&plant, &input, 3.0, f64::INFINITY, &[]).unwrap();
        assert_eq!(run, traj);
        assert!(depths.is_empty() && run.grazes.is_empty());
        // A friction-free system has no grazes to look for.
        let free = System::new(SystemParams { friction: 0.0, ..Default::default() }).unwrap();
        let free_plant = Plant::new(&free);
        assert!(windows(&free_plant, &free_plant.simulate(&input, 3.0).unwrap()).is_empty());
    }

    /// The stick-slip corner point of tests/solver.rs's graze test (with a static friction when
    /// given): the system, `d`, the plant, the solution (certified at one graze) and its run.
    fn corner(static_friction: Option<f64>) -> (System, f64, Plant, crate::Solution, Trajectory) {
        let sys = System::new(SystemParams { masses: vec![0.5553971767181186, 2.5761220593887764], stiffness: vec![2.9277889772117214], u_max: 1.2853454781160514, friction: 0.7454461432411834, static_friction, ..Default::default() }).unwrap();
        let d = 8.648332894235537;
        let plant = Plant::new(&sys);
        let sol = crate::solve(&sys, d, None).unwrap();
        assert!(sol.certificate.certified && sol.certificate.grazes.len() == 1, "{:?}", sol.certificate);
        let traj = plant.simulate(&sol.profile().input(sys.u_max()), sol.final_time).unwrap();
        (sys, d, plant, sol, traj)
    }

    #[test]
    fn the_stick_slip_corner_answer_is_a_minimum_on_the_kink_of_a_graze() {
        // The point of tests/solver.rs's graze test. The certificate's factor rho is strictly
        // inside (0, 1), so t_f grows at first order on both sides of the kink; checked
        // independently: random moves of the switch times by a fifth of their smallest gap, each brought back to
        // the target by Gauss-Newton on the plain simulation with a central-difference
        // Jacobian (none of the solver's machinery), never give a shorter t_f.
        let (sys, d, plant, sol, traj) = corner(None);
        let u = sys.u_max();
        let run = costate_run(&plant, &traj, &sol.certificate);
        let rhos = crate::certificate::graze_ratios(&plant, &run, &sol.certificate);
        assert_eq!(rhos.len(), 1);
        let rho = rhos[0].1;
        println!("graze at t = {:.4}: rho = {rho:.4}", rhos[0].0);
        assert!(0.01 < rho && rho < 0.99, "rho = {rho}");

        let target = sys.target(d);
        let theta0 = sol.profile().unknowns();
        let n = theta0.len();
        let residual = |th: &[f64]| -> Option<DVector<f64>> {
            let input = Input::bang_bang(u, &th[..n - 1]);
            Some(plant.simulate_sliding_after(&input, th[n - 1], th[n - 1] * (1.0 - 1e-4)).ok()?.final_state - &target)
        };
        let mut seed = 12345u64;
        let gap = theta0.windows(2).map(|w| w[1] - w[0]).fold(theta0[0], f64::min);
        let mut random = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut restored, mut shorter, mut least) = (0, 0, f64::INFINITY);
        for _ in 0..24 {
            let mut th: Vec<f64> = theta0.iter().map(|t| t + 0.2 * gap * random()).collect();
            let mut ok = false;
            for _ in 0..60 {
                let Some(r) = residual(&th) else { break };
                if r.amax() <= 1e-9 * d {
                    ok = true;
                    break;
                }
                let h = 1e-7 * sol.final_time;
                let mut j = nalgebra::DMatrix::zeros(r.len(), n);
                for i in 0..n {
                    let (mut a, mut b) = (th.clone(), th.clone());
                    a[i] += h;
                    b[i] -= h;
                    let (Some(ra), Some(rb)) = (residual(&a), residual(&b)) else { break };
                    j.set_column(i, &((ra - rb) / (2.0 * h)));
                }
                let Ok(step) = j.svd(true, true).solve(&(-&r), 1e-12) else { break };
                // (backtracking: across the kink a full step can overshoot)
                let mut alpha = 1.0;
                for _ in 0..10 {
                    let trial: Vec<f64> = th.iter().zip(step.iter()).map(|(t, s)| t + alpha * s).collect();
                    if residual(&trial).is_some_and(|rt| rt.amax() < r.amax()) {
                        th = trial;
                        break;
                    }
                    alpha *= 0.5;
                }
            }
            if ok && th.windows(2).all(|w| w[0] < w[1]) {
                restored += 1;
                shorter += (th[n - 1] < sol.final_time * (1.0 - 1e-7)) as usize;
                least = least.min(th[n - 1] - sol.final_time);
            }
        }
        println!("{restored} of 24 moves restored, {shorter} shorter, smallest change of t_f {least:.3e}");
        assert!(restored >= 12, "{restored}");
        assert_eq!(shorter, 0);
    }

    #[test]
    fn with_static_friction_the_corner_answer_is_a_minimum_at_a_tangential_stop() {
        // The point of the test above with f_s = 1.1585 f_c: the descent ends where the pushed
        // mass comes to rest with no deceleration and sticks (a stop at the bottom of a dip of
        // v_1 that just reaches zero). The certificate passes with the costate of v_1 free
        // there, and its value just before, sigma lambda_q(t_c^-) = nu, is the multiplier of
        // the depth: deepening the stop by |g| while keeping the target lengthens t_f by
        // nu |g|. Checked independently: Gauss-Newton of the test's own (plain simulation for
        // the final state, the depth from dense samples of the run slid through the window,
        // differences of its own) to depths 1e-6 and 1e-5 below zero.
        let (sys, d, plant, sol, traj) = corner(Some(1.1584950672495973 * 0.7454461432411834));
        let u = sys.u_max();
        let run = costate_run(&plant, &traj, &sol.certificate);
        let costates = crate::certificate::graze_costates(&plant, &run, &sol.certificate);
        assert_eq!(costates.len(), 1);
        let (t_c, sigma, before, _) = costates[0];
        let nu = sigma * before;
        // The plain run sticks there, with u + F within 1e-4 of f_c.
        let stick = traj.segments.iter().find(|s| s.mode == Mode::Stuck && (s.start - t_c).abs() < 1e-3).expect("a stick at the stop");
        let force = sys.coupling_force(&stick.x0) + stick.u;
        assert!((force - sys.friction()).abs() <= 1e-4 * sys.friction(), "u + F = {force}");
        assert!(nu > 0.0, "nu = {nu}");

        let w = sol.certificate.grazes[0];
        let q = sys.velocity_index();
        let target = sys.target(d);
        let depth = |th: &[f64]| -> Option<f64> {
            let n = th.len() - 1;
            let run = plant.simulate_sliding_through(&Input::bang_bang(u, &th[..n]), th[n], f64::INFINITY, &[w]).ok()?;
            let m = 400;
            let v: Vec<f64> = (0..=m).map(|j| crate::simulation::state_at(&plant, &run, w[0] + (w[1] - w[0]) * j as f64 / m as f64)[q]).collect();
            let j = (1..m).min_by(|&a, &b| v[a].total_cmp(&v[b]))?;
            Some(v[j] - (v[j + 1] - v[j - 1]).powi(2) / (8.0 * (v[j + 1] - 2.0 * v[j] + v[j - 1])))
        };
        // Final state and depth minus the goal; None off the branch that stops.
        let eval = |th: &[f64], goal: f64| -> Option<DVector<f64>> {
            let n = th.len() - 1;
            let g = depth(th).filter(|g| *g <= 0.0)?;
            let end = plant.simulate(&Input::bang_bang(u, &th[..n]), th[n]).ok()?.final_state;
            let mut r = DVector::zeros(5);
            r.rows_mut(0, 4).copy_from(&(end - &target));
            r[4] = g - goal;
            Some(r)
        };
        let theta0 = sol.profile().unknowns();
        let n = theta0.len();
        let mut slopes = Vec::new();
        for eta in [1e-6, 1e-5] {
            let mut th = theta0.clone();
            let mut done = false;
            for _ in 0..30 {
                let Some(r) = eval(&th, -eta) else { break };
                if r.amax() <= 1e-12 {
                    done = true;
                    break;
                }
                let h = 1e-9 * th[n - 1];
                let mut j = nalgebra::DMatrix::zeros(5, n);
                for i in 0..n {
                    let (mut a, mut b) = (th.clone(), th.clone());
                    a[i] += h;
                    b[i] -= h;
                    // (one-sided where a step leaves the branch)
                    let col = match (eval(&a, -eta), eval(&b, -eta)) {
                        (Some(ra), Some(rb)) => (ra - rb) / (2.0 * h),
                        (Some(ra), None) => (ra - &r) / h,
                        (None, Some(rb)) => (&r - rb) / h,
                        (None, None) => DVector::zeros(5),
                    };
                    j.set_column(i, &col);
                }
                let step = j.svd(true, true).solve(&(-&r), 1e-14).unwrap();
                let mut alpha = 1.0;
                let mut moved = false;
                for _ in 0..30 {
                    let trial: Vec<f64> = th.iter().zip(step.iter()).map(|(t, s)| t + alpha * s).collect();
                    if eval(&trial, -eta).is_some_and(|rt| rt.amax() < r.amax()) {
                        th = trial;
                        moved = true;
                        break;
                    }
                    alpha *= 0.5;
                }
                if !moved {
                    break;
                }
            }
            assert!(done, "depth {eta}: not restored");
            slopes.push((th[n - 1] - sol.final_time) / eta);
        }
        println!("tangential stop at t = {t_c:.4}: nu = {nu:.5}, t_f grows by {:.5} and {:.5} per unit depth", slopes[0], slopes[1]);
        for s in &slopes {
            assert!((s - nu).abs() <= 0.02 * nu, "slope {s} vs nu {nu}");
        }
    }
}
