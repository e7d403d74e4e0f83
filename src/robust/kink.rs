//! Robust profiles on a contact: where the descent of [`super::with_inserted_pulse`] stops
//! because the pushed mass's velocity comes to touch zero, the descent on `t_f` continued with
//! that contact held as an active constraint, and the first-order conditions of a minimum there.
//!
//! A contact is a place where `sigma v_s` touches zero without changing sign: the bottom of an
//! interior dip (the grazes of [`crate::graze`]), or a *corner*, a control switch at which
//! `sigma v_s` falls to zero and rises after it (the input's jump turns the deceleration into
//! an acceleration, so the minimum is the velocity at the switch). Measured on the 38
//! uncertified answers of the 200-point robust coverage sample: the descents that stop short of
//! stationary stop at corners far more often than at interior dips.
//!
//! Across a contact the profiles split into two branches, as for the plain problem. What
//! differs is the robust residual: it contains `z = dx/dr`, and `z` does not join across the
//! contact. With `f_s = f_c` the runs that stop (branch B: a short stick) zero the `v_s`
//! component of `z` at the stop (the stick's saltation, [`super::stiffness_sensitivity`]),
//! where the runs that just miss it (branch A) carry it through: `z(t_f)` jumps across the
//! contact, so the robust conditions that hold on A at the contact fail on B next to it. So
//! near a profile of A at the contact only A's side is feasible, and the fastest robust profile
//! there is the minimum of `t_f` over the closure of A's profiles, with the depth
//! `g = min sigma v_s >= 0` as a constraint. The same holds at a corner with either friction
//! model (the stick before the switch is as long as the depth, so the final state joins across
//! it; `z` does not). At an interior dip with `f_s > f_c` it is the other way round, as for the
//! plain problem: only the runs that stop (B, on [`crate::graze::stop_split`]) are feasible
//! near a tangential stop, and the constraint is `g <= 0`.
//!
//! On its branch the residual `R` (final state, flexible part of `z`) is smooth, and so is `g`
//! ([`contact_run`] writes the run on which both are: the contacts' windows slid through, each
//! dip split at its bottom; with `f_s > f_c` stopped at the dip's bottom). The minimum of `t_f`
//! subject to `R = 0` and `g_k = 0` for the held contacts is found by the descent of
//! [`crate::solver::descend_quasi_newton`] on `[R; g]`; where it stops short of stationary at a
//! second contact it met, that one is held too. Its necessary conditions are the
//! Karush-Kuhn-Tucker conditions
//!
//! `e + J_R^T nu + sum_k c_k grad g_k = 0`, with `c_k side_k <= 0`
//!
//! (`e` picks `t_f`; `side_k` is `+1` where the feasible side is `g_k >= 0`, `-1` where it is
//! `g_k <= 0`: moving off a contact into its feasible side along `R = 0` changes `t_f` by
//! `-c_k dg_k`, which must not be negative), and Pontryagin's sign condition by needle
//! variations on the augmented residual `[R; g]` ([`crate::needle`]): a pulse at `tau` changes
//! `R` by `eps w_R` and `g` by `eps w_g`, and restoring both with the profile's own switches
//! changes `t_f` by `eps (nu^T w_R + c^T w_g)` at best (keeping each `g_k` on its feasible side
//! costs at least that since `c_k side_k <= 0`), so that must be non-negative at every instant:
//! the needle check of the square case with the multiplier of the least-squares solution of the
//! augmented system ([`crate::needle::certify`], which also checks the first line). Where it
//! fails, a pulse is inserted at the most wrong instant and the descent run again.
//!
//! The contacts are held a hair inside their feasible side ([`CONTACT_MARGIN`] of the largest
//! `|v_s|` above zero; the plain graze's margin below zero for a tangential stop), so that the
//! plain simulation of the answer runs on the branch the conditions were written on: the answer
//! is a robust profile in the plain sense (its final state and the flexible part of `dx/dk`
//! re-measured on the plain run). Its robustness is one-sided: a stiffness error of one sign
//! moves the contact into the other branch, where the residual vibration grows at first order.
//!
//! What it gives (the 38 uncertified answers of the 200-point sample, seed 7): 12 end on a
//! faster exact robust profile (by up to 0.37% of `t_f`; holding a second contact made 4 of
//! them faster still), none certified. Of the 46 descents on contacts run there, 23 end short
//! of stationary at a kink of another kind (at the one examined, a velocity reversal meeting a
//! switch, which is not a contact and is not held here), 20 with the needle check failing
//! after the pulses allowed, 3 with a contact's multiplier of the wrong sign.

use nalgebra::{DMatrix, DVector};

use super::{central_differences, flexible_part, stiffness_sensitivity};
use crate::graze;
use crate::profile::admissible;
use crate::simulation::{Input, Mode, Plant, Trajectory};
use crate::solution::Certificate;
use crate::solver::{descend_quasi_newton, restore_on, simulate_theta, RESIDUAL_TOLERANCE, SLIDE_WINDOW};

/// Depth of the dip, relative to the largest `|v_s|` of the run, at which a robust profile on
/// the contact is put with `f_s = f_c` (on branch A: the plain simulation slides through it).
const CONTACT_MARGIN: f64 = 1e-8;

/// With `f_s > f_c`, how far below zero (relative to the largest `|v_s|`) the dip of the
/// stopped run is put: the plain simulation must see the stop (as the plain graze's).
const STOP_MARGIN: f64 = 1e-12;

/// A robust profile on a contact, with its plain run, its certificate and the contact in words.
pub(super) struct OnContact {
    pub theta: Vec<f64>,
    pub trajectory: Trajectory,
    pub certificate: Certificate,
    pub contact: String,
}

/// Where the pushed mass's velocity touches zero without changing sign.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Contact {
    /// An interior dip of `sigma v_s`, its bottom inside the window (clear of the switches).
    Dip([f64; 2]),
    /// A corner: `sigma v_s` falls to the control switch `i` (by index) and rises after it, so
    /// its minimum is the velocity at the switch.
    Corner(usize),
}

/// Length, relative to `t_f`, of the stretch before a corner's switch that the branch run
/// slides through (so that a start just across the contact, stopped before the switch, is
/// written on the branch that does not stop).
const CORNER_WINDOW: f64 = 1e-2;

/// Length, relative to `t_f`, of the stretch after a corner's switch that the branch run
/// slides through.
const CORNER_AFTER: f64 = 1e-3;

/// A contact held active, with the depth it is held at and its feasible side (`+1`: the
/// depth must not fall below it; `-1`: not rise above it).
#[derive(Clone, Copy, PartialEq)]
struct Held {
    contact: Contact,
    offset: f64,
    side: f64,
}

/// The window a contact's run slides through: a dip's own; for a corner the stretch of
/// [`CORNER_WINDOW`]` t_f` before the switch and [`CORNER_AFTER`]` t_f` after it (across the
/// contact the slid-through velocity comes back up through zero just after the switch, which
/// must not be taken for a stop), within its neighbouring switches.
fn window_of(th: &[f64], contact: Contact) -> Option<[f64; 2]> {
    let n = th.len() - 1;
    match contact {
        Contact::Dip(w) => Some(w),
        Contact::Corner(i) => {
            let at = *th.get(i).filter(|_| i < n)?;
            let from = (at - CORNER_WINDOW * th[n]).max(if i > 0 { th[i - 1] } else { 0.0 });
            Some([from, (at + CORNER_AFTER * th[n]).min(th[i + 1])])
        }
    }
}

/// The run on which the conditions at the contacts `held` are written, and the depth at each:
/// the run sliding through every contact's window ([`window_of`]), split at the bottom of each
/// dip ([`crate::graze::split_run`]); the depth of a dip is `min sigma v_s` in its window, of a
/// corner `sigma v_s` at its switch. With `f_s > f_c` a dip is written on the run stopped at
/// its bottom ([`crate::graze::branch_run`]), alone.
fn contact_run(plant: &Plant, th: &[f64], held: &[Held]) -> Option<(Trajectory, Vec<f64>)> {
    let n = th.len() - 1;
    let sys = plant.system();
    let input = Input::bang_bang(sys.u_max(), &th[..n]);
    let slide_after = th[n] * (1.0 - SLIDE_WINDOW);
    if sys.has_static_excess() {
        if let [Held { contact: Contact::Dip(w), .. }] = held {
            return graze::branch_run(plant, &input, th[n], slide_after, &[*w]);
        }
        if held.iter().any(|h| matches!(h.contact, Contact::Dip(_))) {
            return None;
        }
    }
    let mut windows: Vec<[f64; 2]> = held.iter().map(|h| window_of(th, h.contact)).collect::<Option<_>>()?;
    windows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    if windows.windows(2).any(|w| w[1][0] <= w[0][1]) {
        return None;
    }
    let run = plant.simulate_sliding_through(&input, th[n], slide_after, &windows).ok()?;
    let dips: Vec<[f64; 2]> = held.iter().filter_map(|h| if let Contact::Dip(w) = h.contact { Some(w) } else { None }).collect();
    let (run, dip_depths) = graze::split_run(plant, run, &dips)?;
    let q = sys.velocity_index();
    let mut dip_depths = dip_depths.into_iter();
    let depths = held
        .iter()
        .map(|h| match h.contact {
            Contact::Dip(_) => dip_depths.next(),
            Contact::Corner(i) => {
                let k = run.segments.iter().position(|s| s.start == th[i])?;
                let Mode::Sliding(sigma) = run.segments[k.checked_sub(1)?].mode else { return None };
                Some(sigma * run.segments[k].x0[q])
            }
        })
        .collect::<Option<Vec<f64>>>()?;
    Some((run, depths))
}

/// `[R; g_1 - offset_1; ...]` on the run of the contacts `held` (see the module docs), and the
/// number of events of that run (for the needle check).
fn value(plant: &Plant, d: f64, th: &[f64], held: &[Held]) -> Option<(DVector<f64>, usize)> {
    if th.len() < 2 || !admissible(th) {
        return None;
    }
    let sys = plant.system();
    let (run, depths) = contact_run(plant, th, held)?;
    let dim = sys.dim();
    let flex = flexible_part(sys, &stiffness_sensitivity(plant, &run));
    let mut r = DVector::zeros(dim + flex.len() + held.len());
    r.rows_mut(0, dim).copy_from(&(&run.final_state - sys.target(d)));
    r.rows_mut(dim, flex.len()).copy_from(&flex);
    for (k, (h, g)) in held.iter().zip(&depths).enumerate() {
        r[dim + flex.len() + k] = g - h.offset;
    }
    r.iter().all(|v| v.is_finite()).then_some((r, run.events.len()))
}

/// The contacts near which the run `traj` of `theta` may sit: the grazes of
/// [`crate::graze::window_sets`], and the switches at which `sigma v_s` is below
/// [`crate::graze::DEPTH`] of the largest `|v_s|` (or the mass stuck just before).
fn contacts(plant: &Plant, theta: &[f64], traj: &Trajectory, scale: f64) -> Vec<Contact> {
    let q = plant.system().velocity_index();
    let n = theta.len() - 1;
    let mut out: Vec<Contact> = Vec::new();
    for w in graze::window_sets(plant, traj).into_iter().flatten() {
        if !out.contains(&Contact::Dip(w)) {
            out.push(Contact::Dip(w));
        }
    }
    for (i, &at) in theta[..n].iter().enumerate() {
        let Some(k) = traj.segments.iter().position(|s| s.start == at) else { continue };
        let Some(before) = k.checked_sub(1).map(|b| &traj.segments[b]) else { continue };
        let slow = match before.mode {
            Mode::Sliding(sigma) => sigma * traj.segments[k].x0[q] < graze::DEPTH * scale,
            Mode::Stuck => before.end - before.start <= CORNER_WINDOW * theta[n],
        };
        if slow {
            out.push(Contact::Corner(i));
        }
    }
    out
}

/// The instant of the contact `held[k]` on the run of `th`.
fn contact_time(plant: &Plant, th: &[f64], held: &[Held], k: usize) -> Option<f64> {
    match held[k].contact {
        Contact::Dip(w) => contact_run(plant, th, held)?.0.grazes.iter().copied().find(|t| w[0] <= *t && *t <= w[1]),
        Contact::Corner(i) => th.get(i).copied(),
    }
}

/// The largest `|v_s|` at the segment starts of `traj` (the scale of the contact's margin).
fn speed_scale(plant: &Plant, traj: &Trajectory) -> f64 {
    let q = plant.system().velocity_index();
    traj.segments.iter().fold(0.0_f64, |m, s| m.max(s.x0[q].abs()))
}

/// Most pulse pairs [`on_contact`] inserts into a profile on a contact where its needle check
/// fails (with [`super::PULSE_INSERTIONS`] before it, still at most `4p + 3` switches).
const CONTACT_INSERTIONS: usize = 2;

/// Most contacts held at once: where the descent on the held ones stops short of stationary,
/// at a second contact it met, that one is held too.
const MOST_HELD: usize = 3;

/// Largest depth, relative to the largest `|v_s|`, of a contact taken as met by a descent.
const MET: f64 = 1e-3;

/// A profile solved on contacts: the end point, its Jacobian, plain run and certificate.
struct Solved {
    theta: Vec<f64>,
    jacobian: DMatrix<f64>,
    run: Trajectory,
    certificate: Certificate,
}

/// The descent on `t_f` among the profiles that meet the robust conditions with the contacts
/// `held` at their depths, from `start`, restored to the solver's tolerance, exact and robust
/// on the plain run, with its certificate (the needle check on `[R; g]` and the signs of the
/// contacts' multipliers).
fn solve_on(plant: &Plant, d: f64, start: Vec<f64>, held: &[Held], iterations: &mut usize) -> Option<Solved> {
    let sys = plant.system();
    let n = start.len().checked_sub(1)?;
    if n + 1 < sys.dim() + super::flexible_count(sys) + held.len() {
        return None;
    }
    let tol = RESIDUAL_TOLERANCE * d.max(1.0);
    let f = |th: &[f64]| value(plant, d, th, held).map(|(r, _)| r);
    let mut eval = |th: &[f64], jac: bool| {
        let r = f(th)?;
        let j = if jac { Some(central_differences(&f, th, &r)?) } else { None };
        Some((r, j))
    };
    let trail = descend_quasi_newton(&mut eval, start, 1e3 * tol, iterations)?;
    let (theta, j) = trail.into_iter().rev().find_map(|end| {
        let mut budget = 40;
        let (end, j) = restore_on(&mut eval, end, tol, &mut budget)?;
        (admissible(&end) && super::exact(plant, d, &end)).then_some((end, j))
    })?;
    let run = simulate_theta(plant, &theta).ok()?;
    // Robust on the plain run too (the contacts a margin inside their branches).
    if !(flexible_part(sys, &stiffness_sensitivity(plant, &run)).amax() <= 1e-8 * d.max(1.0)) {
        return None;
    }
    let residual = |th: &[f64]| value(plant, d, th, &pulsed(held, &theta, th));
    let mut certificate = crate::needle::certify(&residual, &theta, &j, &run, "the robust problem on the contact");
    if certificate.certified {
        let rows = j.nrows() - held.len();
        match crate::needle::multiplier(&j) {
            Ok(nu) if held.iter().enumerate().all(|(k, h)| nu[rows + k] * h.side <= crate::needle::STATIONARITY) => {}
            Ok(_) => {
                certificate.certified = false;
                certificate.switching_function_ok = false;
                certificate.note = Some("moving off a contact into its feasible side shortens t_f (the multiplier of the contact has the wrong sign)".into());
            }
            Err(why) => {
                certificate.certified = false;
                certificate.note = Some(why);
            }
        }
    }
    Some(Solved { theta, jacobian: j, run, certificate })
}

/// The instant where the needle values of `solved` have the most wrong sign, with the length
/// of its sliding segment.
fn most_wrong(plant: &Plant, d: f64, solved: &Solved, held: &[Held]) -> Option<(f64, f64)> {
    let theta = &solved.theta;
    let n = theta.len() - 1;
    let input = Input::bang_bang(plant.system().u_max(), &theta[..n]);
    let taus = crate::needle::sample_instants(&solved.run, theta[n]);
    let residual = |th: &[f64]| value(plant, d, th, &pulsed(held, theta, th));
    let g = crate::needle::switching_function(&residual, theta, &solved.jacobian, &|t| input.level_at(t), &taus);
    let (tau, _) = taus.iter().zip(&g).filter_map(|(&t, v)| v.map(|v| (t, input.level_at(t) * v))).filter(|w| w.1 > 0.0).max_by(|a, b| a.1.total_cmp(&b.1))?;
    let seg = solved.run.segments.iter().find(|s| s.start <= tau && tau < s.end)?;
    Some((tau, seg.end - seg.start))
}

/// The contacts `held` of the profile `base` in `th`, which is `base` or `base` with a needle
/// pulse (two switches) inserted.
fn pulsed(held: &[Held], base: &[f64], th: &[f64]) -> Vec<Held> {
    if th.len() != base.len() + 2 {
        return held.to_vec();
    }
    let at = base.iter().zip(th).position(|(a, b)| a != b).unwrap_or(base.len());
    shifted(held, at)
}

/// The contacts `held` after a pulse was inserted before switch index `at`.
fn shifted(held: &[Held], at: usize) -> Vec<Held> {
    held.iter()
        .map(|h| match h.contact {
            Contact::Corner(i) if at <= i => Held { contact: Contact::Corner(i + 2), ..*h },
            _ => *h,
        })
        .collect()
}

/// `contact` held on the side that does not stop: a corner with either friction model (the
/// stick before the switch is as long as the depth, so the final state joins across it; `z`
/// does not), a dip as its branch is feasible (module docs).
fn hold(plant: &Plant, contact: Contact, scale: f64) -> Held {
    match contact {
        Contact::Dip(_) if plant.system().has_static_excess() => Held { contact, offset: -STOP_MARGIN * scale, side: -1.0 },
        _ => Held { contact, offset: CONTACT_MARGIN * scale, side: 1.0 },
    }
}

/// The contact of `solved`'s run, other than those `held`, closest to being met (depth within
/// [`MET`] of the largest `|v_s|`), held too.
fn met(plant: &Plant, solved: &Solved, held: &[Held], scale: f64) -> Option<Vec<Held>> {
    let theta = &solved.theta;
    let mut best: Option<(f64, Vec<Held>)> = None;
    for c in contacts(plant, theta, &solved.run, scale) {
        if held.iter().any(|h| h.contact == c) {
            continue;
        }
        let mut more = held.to_vec();
        more.push(hold(plant, c, scale));
        let Some((_, depths)) = contact_run(plant, theta, &more) else { continue };
        let depth = depths[depths.len() - 1].abs() / scale;
        if depth <= MET && best.as_ref().is_none_or(|b| depth < b.0) {
            best = Some((depth, more));
        }
    }
    best.map(|b| b.1)
}

/// From `theta` (a robust profile with more switches than conditions, where the descent on
/// `t_f` stopped), the fastest robust profile on a contact of the pushed mass's velocity with
/// zero near its run ([`contacts`]) that is exact on the plain simulation (final state at the
/// target, flexible part of `dx/dk` zero), certified by the conditions of the module docs
/// where one is. Where the descent on a contact stops short of stationary at a second contact
/// it met, both are held (up to [`MOST_HELD`]); where the needle check fails, a pulse is
/// inserted at its most wrong instant and the descent run again (up to
/// [`CONTACT_INSERTIONS`] times). `None` where no contact gives an exact profile.
pub(super) fn on_contact(plant: &Plant, d: f64, theta: &[f64], iterations: &mut usize) -> Option<OnContact> {
    let sys = plant.system();
    let n = theta.len().checked_sub(1)?;
    let most = super::most_switches(sys.masses());
    if n + 1 <= super::robust_switches(sys.masses()) + 2 || sys.is_frictionless() || !admissible(theta) {
        return None;
    }
    let traj = simulate_theta(plant, theta).ok()?;
    let scale = speed_scale(plant, &traj);
    let mut best: Option<OnContact> = None;
    for contact in contacts(plant, theta, &traj, scale) {
        let mut held = vec![hold(plant, contact, scale)];
        let Some(mut solved) = solve_on(plant, d, theta.to_vec(), &held, iterations) else { continue };
        let mut insertions = 0;
        while !solved.certificate.certified {
            let tf = solved.theta[solved.theta.len() - 1];
            let stationary = crate::needle::multiplier(&solved.jacobian).is_ok();
            let next = if !stationary {
                // Stopped at a second contact: hold it too.
                let Some(more) = met(plant, &solved, &held, scale).filter(|m| m.len() <= MOST_HELD) else { break };
                solve_on(plant, d, solved.theta.clone(), &more, iterations).filter(|s| s.theta[s.theta.len() - 1] <= tf).map(|s| (s, more))
            } else {
                if insertions == CONTACT_INSERTIONS || solved.theta.len() - 1 + 2 > most {
                    break;
                }
                insertions += 1;
                let Some((tau, length)) = most_wrong(plant, d, &solved, &held) else { break };
                let at = solved.theta[..solved.theta.len() - 1].partition_point(|&t| t < tau);
                let moved = shifted(&held, at);
                super::INSERTED_PULSES.iter().find_map(|&width| {
                    let start = crate::needle::with_pulse(&solved.theta, tau, width * length).filter(|s| admissible(s))?;
                    solve_on(plant, d, start, &moved, iterations).filter(|s| s.theta[s.theta.len() - 1] < tf).map(|s| (s, moved.clone()))
                })
            };
            let Some(next) = next else { break };
            (solved, held) = next;
        }
        let end = &solved.theta;
        let words: Vec<String> = (0..held.len())
            .map(|k| {
                let at = contact_time(plant, end, &held, k).map_or(String::new(), |t| format!(" near t = {}", crate::error::human(t)));
                match held[k].contact {
                    Contact::Corner(_) => format!("the pushed mass's velocity touches zero at a switch{at}"),
                    Contact::Dip(_) if held[k].side > 0.0 => format!("a dip of the pushed mass's velocity touches zero{at}"),
                    Contact::Dip(_) => format!("the pushed mass stops tangentially{at}"),
                }
            })
            .collect();
        let tf = end[end.len() - 1];
        let better = best.as_ref().is_none_or(|b| (solved.certificate.certified && !b.certificate.certified) || (solved.certificate.certified == b.certificate.certified && tf < b.theta[b.theta.len() - 1]));
        if better {
            best = Some(OnContact { theta: solved.theta, trajectory: solved.run, certificate: solved.certificate, contact: words.join(" and ") });
        }
    }
    best
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use crate::model::{System, SystemParams};
    use crate::simulation::Plant;
    use crate::solver::{residual_run_windowed, simulate_theta, SLIDE_WINDOW};

    #[test]
    fn the_descent_on_a_contact_reaches_a_faster_robust_profile() {
        // A point of the 200-point robust coverage sample (tests/coverage.rs, seed 7). Before
        // the descent on the contact, the answer was the seven-switch profile at t_f = 12.5418
        // below, where the pulse insertion's descent stopped: the pushed mass's velocity
        // touches zero at a switch near t = 4.07, beyond which the robust conditions jump.
        // Descending on that contact and inserting a pulse where its needle check fails reaches
        // a nine-switch profile at 12.4951. Checked here on its own: the plain simulation of
        // the profile ends at the target at rest, and the flexible part of dx/dk along it is
        // zero. (Until session 29 the solve itself reached it, by way of the nearby
        // displacements; since session 30's longer simulation steps, whose rounding sends the
        // robust descents elsewhere, it ends on an eleven-switch 12.5177 there. The descent is
        // therefore started here from the seven-switch profile the solve stopped at until then.)
        let sys = System::new(SystemParams { masses: vec![3.4106511887055064, 3.5880633752652957], stiffness: vec![1.1277314169907042], u_max: 1.4975477311884409, friction: 0.3567989737198306, ..Default::default() }).unwrap();
        let d = 4.210671212797453;
        let stopped = [2.6532182151606074, 3.5986014657547485, 4.229650251692633, 4.336050655586333, 6.918145996058853, 9.462374402341336, 10.975347149459756, 12.541782688503226];
        let plant = Plant::new(&sys);
        let on = super::on_contact(&plant, d, &stopped, &mut 0).expect("a contact gives an exact profile");
        let theta = &on.theta;
        assert!(theta[theta.len() - 1] < 12.50, "t_f {} (the profile the descent stopped at: 12.5418)", theta[theta.len() - 1]);
        assert_eq!(theta.len() - 1, 9);
        let run = simulate_theta(&plant, theta).unwrap();
        assert!((&run.final_state - sys.target(d)).amax() <= 1e-9 * d, "{:?}", run.final_state);
        let (_, slid) = residual_run_windowed(&plant, theta, |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1]).unwrap();
        let flexible = super::super::flexible_part(&sys, &super::super::stiffness_sensitivity(&plant, &slid));
        assert!(flexible.amax() <= 1e-8 * d, "{flexible:?}");
        // Not certified: the descent on the contact stops at a second kink.
        assert!(!on.certificate.certified, "{:?}", on.certificate.note);
    }
}
