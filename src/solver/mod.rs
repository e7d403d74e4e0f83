//! The time-optimal solver: Newton's method on the exact simulation, from several starts, the
//! fastest certified extremal wins.
//!
//! Unknowns are the actual bang-bang switch times and the final time, `theta = [T_1 .. T_n,
//! t_f]` (a [`crate::profile::Profile`] starting at `+U`); equations are "final state of the
//! exact simulation (which finds velocity reversals and stuck intervals by itself) = every
//! mass at `d`, at rest". The friction structure is therefore an outcome, not an assumption.
//!
//! Several extremals coexist, and which one is fastest changes with the parameters, so a solve
//! collects candidates ([`candidates`]): the friction-biased profile (no reversal), Newton from
//! the frictionless optimum, continuation in `f_c` from it, and, for a warm start, every
//! extremal the previous solution knew, tracked by Newton. Each converged candidate is
//! re-simulated exactly; they are certified in order of final time (Pontryagin's conditions,
//! [`crate::certificate`]) and the first certified one is the answer.
//!
//! The number of switches is an unknown too: when no candidate with `2p - 1` switches is
//! certified, [`insertion`] inserts a pair of switches where the fastest candidates'
//! switching functions have the wrong sign and solves for the final state and the extra
//! Pontryagin conditions (Newton, after a descent on `t_f` for the thinnest pulse); what
//! converges joins the candidates (origin [`Origin::SwitchPairInserted`]) and the choice is
//! made again. A profile with more than `2p - 1` switches is certified only if it is also a
//! local minimum among the profiles with as many switches (a second-order check: Pontryagin's
//! conditions alone let saddles through). When none is certified the fastest exact one is
//! returned with its failed certificate, which says why.

mod candidates;
mod insertion;

use nalgebra::DMatrix;

use crate::certificate::{certify, wrong_signs};
use crate::error::SolveError;
use crate::filter::net_input;
use crate::frictionless::{frictionless_optimum, has_closed_form, polish};
use crate::model::{validate_displacement, System};
use crate::newton::{newton, NewtonOutcome};
use crate::sensitivity::final_state_jacobian;
use crate::profile::admissible;
use crate::series::{check_samples, sample_trajectory};
use crate::simulation::{Input, Plant, Trajectory};
use crate::solution::{Candidate, Certificate, FrictionIgnored, IgnoredSeries, Origin, Sampled, Solution};
use crate::structure::{structure, Structure};
use candidates::{Found, Search};
pub(crate) use insertion::{descend_quasi_newton, project, restore_on};

/// Newton iterations allowed per start or continuation step.
pub const MAX_NEWTON_ITERATIONS: usize = 40;

/// Most continuation steps in friction before that start gives up.
pub const MAX_CONTINUATION_STEPS: usize = 200;

/// Largest final-state error accepted for a solution (per unit displacement above 1).
pub const RESIDUAL_TOLERANCE: f64 = 1e-11;

/// Fraction of `t_f` before the end in which the residual lets the actuated mass slide through
/// its final stop (see [`Plant::simulate_sliding_after`] and [`newton_friction`]).
pub(crate) const SLIDE_WINDOW: f64 = 1e-4;

/// ... or the last 10% of the last arc, if that is longer (a short braking arc reaches its
/// stop within a few Newton steps' error of `t_f`).
pub(crate) const LAST_ARC_WINDOW: f64 = 0.1;


/// How close (relative to `f_s`) the applied force at a stop may come to the static friction
/// before a warm start also runs the cold starts (see [`near_static_threshold`]).
const STATIC_THRESHOLD_MARGIN: f64 = 0.05;

/// True when static friction exceeds sliding friction and, at some stop of `traj` (the
/// actuated mass reaching `v_s = 0` while sliding, before the end), the applied force is within
/// [`STATIC_THRESHOLD_MARGIN`]` f_s` of `f_s` in size.
///
/// With `f_s > f_c` whether the mass sticks or moves on at a stop decides between branches that
/// do not join: moving on starts with an acceleration of at least `(f_s - f_c) / m_s`,
/// sticking with none. A branch therefore ends where that force crosses `f_s`, and another
/// may begin near it, with nothing to track from (for the benchmark with `f_s = 1.5 f_c`, a
/// region II branch is born at d = 4.93697 while the region III one it beats runs on to
/// 4.94006). Near such a point a warm start cannot know that it has seen every branch.
fn near_static_threshold(plant: &Plant, traj: &crate::simulation::Trajectory) -> bool {
    stop_near_static_threshold(plant, traj).is_some()
}

/// The first stop of [`near_static_threshold`]: its instant and the applied force there.
fn stop_near_static_threshold(plant: &Plant, traj: &crate::simulation::Trajectory) -> Option<(f64, f64)> {
    let sys = plant.system();
    if !sys.has_static_excess() {
        return None;
    }
    let (q, fs) = (sys.velocity_index(), sys.static_friction());
    let end = traj.end * (1.0 - 1e-9);
    traj.segments.windows(2).find_map(|w| {
        let (prev, seg) = (&w[0], &w[1]);
        let stop = matches!(prev.mode, crate::simulation::Mode::Sliding(_)) && seg.x0[q] == 0.0 && seg.start < end && prev.u == seg.u;
        let force = sys.coupling_force(&seg.x0) + seg.u;
        (stop && (force.abs() - fs).abs() <= STATIC_THRESHOLD_MARGIN * fs).then_some((seg.start, force))
    })
}

/// Runs the exact simulation for `theta = [switches, t_f]` (input starting at `+U`).
pub(crate) fn simulate_theta(plant: &Plant, theta: &[f64]) -> Result<Trajectory, SolveError> {
    let n = theta.len() - 1;
    plant.simulate(&Input::bang_bang(plant.system().u_max(), &theta[..n]), theta[n])
}

/// The simulation behind the solver's residual: `theta = [switches, t_f]` (input starting at
/// `+U`) run by `simulate_sliding_after(input, t_f, t_f (1 - SLIDE_WINDOW))` (see
/// [`newton_friction`]); `None` when `theta` is not admissible or cannot be simulated.
pub(crate) fn residual_run(plant: &Plant, th: &[f64]) -> Option<(Input, Trajectory)> {
    residual_run_windowed(plant, th, |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1])
}

/// [`residual_run`]'s trajectory at `th`, resumed from the run at `base` (`(theta, input,
/// trajectory)` of a [`residual_run`]) where the two profiles share their first switches
/// ([`Plant::simulate_sliding_after_resuming`]): the same run, bit for bit, for less. For
/// finite differences around `base`.
pub(crate) fn residual_run_near(plant: &Plant, th: &[f64], (base_theta, base_input, base): (&[f64], &Input, &Trajectory)) -> Option<Trajectory> {
    if th.len() < 2 || !admissible(th) || base_theta.len() < 2 {
        return None;
    }
    let slide_after = |th: &[f64]| th[th.len() - 1] - SLIDE_WINDOW * th[th.len() - 1];
    let n = th.len() - 1;
    let input = Input::bang_bang(plant.system().u_max(), &th[..n]);
    plant.simulate_sliding_after_resuming(&input, th[n], slide_after(th), (base_input, base, slide_after(base_theta))).ok()
}

/// [`residual_run`] sliding through a stop in the last `window(theta)` of the manoeuvre.
pub(crate) fn residual_run_windowed(plant: &Plant, th: &[f64], window: impl Fn(&[f64]) -> f64) -> Option<(Input, Trajectory)> {
    if th.len() < 2 || !admissible(th) {
        return None;
    }
    let n = th.len() - 1;
    let input = Input::bang_bang(plant.system().u_max(), &th[..n]);
    let traj = plant.simulate_sliding_after(&input, th[n], th[n] - window(th)).ok()?;
    Some((input, traj))
}

/// Newton on the final-state residual of the plant with friction.
///
/// The residual is the final state of `simulate_sliding_after(input, t_f, t_f - window)` minus
/// the target: a stop of the actuated mass in the last `window` is slid through, because at the
/// optimum it stops exactly at `t_f` and whether an iterate's stop falls just before or just
/// after `t_f` would otherwise put a kink in the residual right at the solution. An earlier stop
/// is a real event: sliding through it would let Newton converge to a "solution" whose
/// friction pushes the mass while it moves backwards. The first pass uses a generous window
/// (the larger of [`SLIDE_WINDOW`] `t_f` and [`LAST_ARC_WINDOW`] of the last arc, so that a
/// short braking arc converges); when the point it converges to is not exact for the plain
/// simulation (its stop lies inside the window but before `t_f`), a second pass from there
/// with the narrow window alone finishes.
///
/// The Jacobian is the exact one of the same simulation
/// ([`crate::sensitivity::final_state_jacobian`]: transition matrices and saltation matrices,
/// no extra simulation), evaluated afresh at every iteration (no Broyden updates). The
/// trajectory of the last residual evaluation is kept, so the Jacobian at the point the line
/// search accepted costs no second simulation.
pub(crate) fn newton_friction(plant: &Plant, d: f64, theta0: Vec<f64>, jacobian0: Option<DMatrix<f64>>) -> NewtonOutcome {
    newton_friction_plain(plant, d, theta0, jacobian0).0
}

/// [`newton_friction`], also returning the plain simulation at the converged point when it
/// converged (the last residual run itself when that slid through no stop, so that the check
/// costs no extra simulation, else a fresh [`simulate_theta`]).
pub(crate) fn newton_friction_plain(plant: &Plant, d: f64, theta0: Vec<f64>, jacobian0: Option<DMatrix<f64>>) -> (NewtonOutcome, Option<Trajectory>) {
    let wide = |th: &[f64]| (SLIDE_WINDOW * th[th.len() - 1]).max(LAST_ARC_WINDOW * (th[th.len() - 1] - th[th.len() - 2]));
    let (out, last) = newton_windowed(plant, d, theta0, jacobian0, wide);
    if !out.converged {
        return (out, None);
    }
    let target = plant.system().target(d);
    let plain = |out: &NewtonOutcome, last: Option<Trajectory>| match last {
        Some(tr) if tr.slid_through.is_none() => Some(tr),
        _ => simulate_theta(plant, &out.theta).ok(),
    };
    let exact = |tr: &Trajectory| (&tr.final_state - &target).amax() <= 10.0 * RESIDUAL_TOLERANCE * d.max(1.0);
    let first_plain = plain(&out, last);
    if first_plain.as_ref().is_some_and(exact) {
        return (out, first_plain);
    }
    let first = out.iterations;
    let narrow = |th: &[f64]| SLIDE_WINDOW * th[th.len() - 1];
    let (mut second, last) = newton_windowed(plant, d, out.theta, out.jacobian, narrow);
    second.iterations += first;
    let second_plain = if second.converged { plain(&second, last) } else { None };
    (second, second_plain)
}

/// [`newton_friction`] with the slide-through window `window(theta)`; also returns the
/// residual run at the final `theta`.
fn newton_windowed(plant: &Plant, d: f64, theta0: Vec<f64>, jacobian0: Option<DMatrix<f64>>, window: impl Fn(&[f64]) -> f64 + Copy) -> (NewtonOutcome, Option<Trajectory>) {
    let target = plant.system().target(d);
    let tol = RESIDUAL_TOLERANCE * d.max(1.0);
    let mut last: Option<(Vec<f64>, Input, Trajectory)> = None;
    let out = newton(
        |th, jac| {
            let (input, traj) = match last.take() {
                Some((t, input, traj)) if t == th => (input, traj),
                _ => residual_run_windowed(plant, th, window)?,
            };
            let r = &traj.final_state - &target;
            let j = if jac { Some(final_state_jacobian(plant, &input, &traj)) } else { None };
            last = Some((th.to_vec(), input, traj));
            Some((r, j))
        },
        theta0,
        tol,
        MAX_NEWTON_ITERATIONS,
        false,
        jacobian0,
    );
    let traj = last.and_then(|(t, _, traj)| (t == out.theta).then_some(traj));
    (out, traj)
}

/// Time-optimal rest-to-rest solution for displacement `d`, optionally warm-started.
///
/// Returns `Err(Parameter)` for an invalid displacement, `Err(NotConverged)` when no start
/// brings the final-state error below [`RESIDUAL_TOLERANCE`], and `Err(Infeasible)` when the
/// manoeuvre cannot be simulated (too many exact steps) or no frictionless starting point
/// exists. Every `Ok` solution has been re-simulated exactly (its `residual` is that
/// final-state error) and carries its optimality [`crate::Certificate`]: the fastest certified
/// extremal found, or, when none is certified, the fastest exact one with the reason.
///
/// A warm start gives the cold answer. It saves the cold starts where its tracked answer is
/// certified and the pushed mass neither reverses nor sticks; where it does (the benchmark at
/// `d = 1` reverses), certified extremals coexist and a route can carry one alone, so the cold
/// starts run as well. [`solve_with`] and [`Effort::Interactive`] (the page's solve while a
/// slider moves) keep the tracked certified answer there and stay fast.
pub fn solve(system: &System, d: f64, warm: Option<&Solution>) -> Result<Solution, SolveError> {
    solve_with(system, d, warm, Effort::Thorough)
}

/// [`solve`] with the given [`Effort`]: `Effort::Interactive` is the page's solve while a
/// slider moves (the same answer wherever a start other than the last resorts and the
/// descents gives a certified one). Like the page's drag step it leaves the friction-ignored
/// comparison for later: `frictionless` has the frictionless optimum's times and NaN for the
/// position error and residual vibration until [`crate::friction_ignored`] measures them
/// (the same numbers [`solve`] gives; on a warm slider step they were a fifth of its cost).
pub fn solve_with(system: &System, d: f64, warm: Option<&Solution>, effort: Effort) -> Result<Solution, SolveError> {
    let plant = Plant::new(system);
    let thorough = effort == Effort::Thorough;
    solve_core(&plant, d, warm, thorough, thorough, thorough).map(|c| c.solution)
}

/// [`solve`] without the friction-ignored comparison (its `frictionless` field has the
/// frictionless optimum's times, and NaN for the position error and residual vibration): for
/// the sweep, whose points do not read it. The same answer as [`solve`] otherwise (except
/// where only the friction-ignored run cannot be simulated, which fails [`solve`]), but without
/// the kink-crossing descent ([`Origin::KinkDescent`]): where nothing is certified, a sweep
/// point is the fastest extremal found, not the descent's faster feasible profile (the descent
/// costs up to a second a point in the stick-slip corner, where a sweep has dozens of them).
pub(crate) fn solve_without_comparison(system: &System, d: f64, warm: Option<&Solution>) -> Result<Solution, SolveError> {
    let plant = Plant::new(system);
    solve_core(&plant, d, warm, false, true, false).map(|c| c.solution)
}

/// How hard a solve tries where none of its starts gives a certified answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Effort {
    /// Every start, switch-pair insertion, and as the last resort continuation in friction from
    /// a third of it (origin [`Origin::FromLowerFriction`]), which costs about 0.7 s natively
    /// where it runs (about 1% of the page's slider box, the stick-slip corner).
    #[default]
    Thorough,
    /// Every start and insertion, but not the last resort: for a slider being dragged, where a
    /// step of a second would freeze the page. An uncertified answer may then have a certified
    /// one that a [`Effort::Thorough`] solve finds (the page runs one once the slider rests).
    /// [`solve_with`] then leaves the friction-ignored comparison for
    /// [`crate::friction_ignored`], as the page's drag step does.
    Interactive,
}

/// [`solve`], also returning the time series of the solution and of the friction-ignored run
/// on `samples` uniform instants (plus events), from the simulations the solve already ran:
/// what [`crate::sample`] and [`crate::sample_ignored`] would give, without simulating again.
///
/// Returns `Err` as [`solve`] does, and for `samples` outside [`crate::series::SAMPLE_RANGE`].
pub fn solve_sampled(system: &System, d: f64, warm: Option<&Solution>, samples: usize) -> Result<Sampled, SolveError> {
    solve_sampled_with(system, d, warm, samples, Effort::Thorough)
}

/// [`solve_sampled`] with the given [`Effort`] (the same answer wherever a start other than the
/// last resort gives a certified one).
pub fn solve_sampled_with(system: &System, d: f64, warm: Option<&Solution>, samples: usize, effort: Effort) -> Result<Sampled, SolveError> {
    let plant = Plant::new(system);
    let (mut sampled, run) = solve_sampled_later(&plant, d, warm, samples, effort)?;
    crate::series::add_costates(&plant, &run, &sampled.solution.certificate, samples, &mut sampled.series);
    crate::ignored::complete(&plant, &mut sampled, samples)?;
    Ok(sampled)
}

/// [`solve_sampled_with`] with what a drag step of the page does not show left for later: the
/// series' switching function and Hamiltonian are zeros until [`crate::series::add_costates`]
/// writes them from the run returned beside (the solution's costate run,
/// [`crate::graze::costate_run`]); `solution.frictionless` has the frictionless optimum's
/// times and NaN for its position error and residual vibration, and `ignored` is empty,
/// until [`crate::ignored::complete`] fills them in. Both give the numbers
/// [`solve_sampled_with`] gives. The page runs them only when a chart, the CSV or the whole
/// solution asks (on a drag step they were two fifths of its solve call).
pub(crate) fn solve_sampled_later(plant: &Plant, d: f64, warm: Option<&Solution>, samples: usize, effort: Effort) -> Result<(Sampled, Trajectory), SolveError> {
    check_samples(samples)?;
    let thorough = effort == Effort::Thorough;
    let Core { solution, trajectory } = solve_core(plant, d, warm, false, thorough, thorough)?;
    let split = match crate::graze::costate_run(plant, &trajectory, &solution.certificate) {
        std::borrow::Cow::Owned(run) => Some(run),
        std::borrow::Cow::Borrowed(_) => None,
    };
    let run = split.unwrap_or(trajectory);
    let series = sample_trajectory(plant, &run, samples);
    Ok((Sampled { solution, series, ignored: IgnoredSeries::default() }, run))
}

/// A solution with the trajectories it was built from.
struct Core {
    solution: Solution,
    trajectory: Trajectory,
}

/// Friction at which [`from_lower_friction`] starts, as a fraction of the system's.
const LOWER_FRICTION: f64 = 1.0 / 3.0;

/// Warm-started solves of [`from_lower_friction`] on its way from [`LOWER_FRICTION`]` f_c` up
/// to (not including) `f_c`.
const LOWER_FRICTION_STEPS: usize = 8;

/// The last resort of a solve where nothing is certified (the stick-slip corner of the slider
/// box: light pushed mass, heavy load, strong friction, where the mass sticks and slips many
/// times and the starts of [`candidates`] all end on uncertified branches): a solve at
/// [`LOWER_FRICTION`]` f_c`, where they do better, then warm-started solves at frictions rising
/// in [`LOWER_FRICTION_STEPS`] steps towards `f_c` (each tracks every extremal of the last, and
/// runs the cold starts and insertions again where one is lost), and at `f_c` every extremal of
/// the last one tracked by Newton into `search` (origin [`Origin::FromLowerFriction`]). Measured
/// on the 66 failing points of the 5,000-point coverage run before it existed, this certified
/// a third of them, at about 0.7 s each (native; the price of that corner). Since session 29
/// a thorough solve runs the kink descent first wherever a candidate reached the target: in the
/// bench's 1,000-point slider-box sample this then runs at 1 point instead of 12 (where it
/// took up to 17,000 of a cold solve's 22,000 simulations), with the same answers. Returns
/// true when something new was found.
fn from_lower_friction(search: &mut Search) -> bool {
    let plant = search.plant;
    let sys = plant.system();
    let fc = sys.friction();
    if !(fc > 0.0) {
        return false;
    }
    let mut warm: Option<Solution> = None;
    for j in 0..LOWER_FRICTION_STEPS {
        let f = fc * (LOWER_FRICTION + (1.0 - LOWER_FRICTION) * j as f64 / LOWER_FRICTION_STEPS as f64);
        let Ok(lower) = sys.with_friction(f) else { return false };
        match solve_core(&Plant::new(&lower), search.d, warm.as_ref(), false, false, false) {
            Ok(core) => {
                search.iterations += core.solution.iterations;
                warm = Some(core.solution);
            }
            Err(_) if warm.is_none() => return false,
            Err(_) => {}
        }
    }
    let Some(warm) = warm else { return false };
    let before = search.found.len();
    track(search, &warm);
    for f in &mut search.found[before..] {
        f.origin = Origin::FromLowerFriction;
    }
    search.found.len() > before
}

/// [`from_nearby_displacement`] where `chosen` is not certified, then (with `descend`) the
/// kink descent from the fastest of what it tracked, where that is not certified either; the
/// choice among everything found (or `chosen` where nothing was).
fn from_nearby_displacements(search: &mut Search, chosen: Option<Chosen>, descend: bool) -> Option<Chosen> {
    if chosen.as_ref().is_some_and(|c| c.certificate.certified) || !from_nearby_displacement(search) {
        return chosen;
    }
    if descend {
        let near: Vec<Found> = search.found.iter().filter(|f| f.origin == Origin::FromNearbyDisplacement).cloned().collect();
        if let Some(start) = choose(search.plant, search.d, near).filter(|s| !s.certificate.certified) {
            kink_descent(search, &start);
        }
    }
    choose(search.plant, search.d, search.found.clone()).or(chosen)
}

/// Relative displacements of the neighbouring problems [`from_nearby_displacement`] solves.
const NEARBY_DISPLACEMENTS: [f64; 2] = [1.01, 0.99];

/// The last resort where nothing is certified after the cold starts and the lower-friction
/// continuation (before the kink descent where no start reached the target, after it
/// elsewhere): the problems at the displacements of [`NEARBY_DISPLACEMENTS`], solved cold
/// (without this resort or the lower-friction one), and every extremal of their answers
/// tracked to `d` ([`track`]; origin [`Origin::FromNearbyDisplacement`]). Branches begin and
/// end as `d` moves, and a start that lands on one at `d (1 + 1%)` can miss at `d`: at the one
/// point of the 5,000-point slider-box run without an answer (`m = 0.104, 3.731`) both
/// neighbours have one, and at `m = 0.162` (session 20's one path mismatch) the cold starts
/// land only on an uncertified 16.5963 while the neighbours' branch gives a certified
/// 16.5365 at `d`. Returns true when something was found.
#[cold]
#[inline(never)]
fn from_nearby_displacement(search: &mut Search) -> bool {
    let before = search.found.len();
    for f in NEARBY_DISPLACEMENTS {
        if let Ok(core) = solve_core(search.plant, f * search.d, None, false, false, search.thorough) {
            search.iterations += core.solution.iterations;
            track(search, &core.solution);
        }
    }
    for f in &mut search.found[before..] {
        f.origin = Origin::FromNearbyDisplacement;
    }
    search.found.len() > before
}

/// The solve: every start, then (with `fallback`) the lower-friction and nearby-displacement
/// last resorts and (with `descent`) the kink-crossing descent where nothing is certified (the
/// descent before the lower-friction continuation wherever a candidate reached the target);
/// with `comparison`, the friction-ignored run as well.
fn solve_core(plant: &Plant, d: f64, warm: Option<&Solution>, comparison: bool, fallback: bool, descent: bool) -> Result<Core, SolveError> {
    validate_displacement(d)?;
    let system = plant.system();
    let mut search = Search::new(plant, d, descent);
    let frictionless = frictionless_start(system, d, warm, &mut search.iterations)?;
    // A warm start tracks every extremal the previous solution knew; when all of them are
    // still there and the fastest is still certified, no branch can have been lost on the way,
    // and the cold starts are skipped. Otherwise (a branch ended, the answer lost its
    // certificate, a stop is near the static friction threshold, where branches begin and end
    // without joining, or, in a thorough solve, the pushed mass reverses or sticks, where
    // certified extremals coexist) the cold starts run as well.
    let all_tracked = warm.is_some_and(|w| track(&mut search, w));
    // Whether the cold starts ran, and whether one of their landings was certified (true
    // where they did not run).
    let mut cold_ran = false;
    let mut certified_landing = true;
    let chosen = match all_tracked.then(|| choose(plant, d, search.found.clone())) {
        Some(Some(c)) if c.certificate.certified && !near_static_threshold(plant, &c.trajectory) && !(descent && may_descend_below(&c)) => Some(c),
        _ => {
            search.cold(&frictionless)?;
            cold_ran = true;
            certified_landing = !descent || descend_from_slower_landings(&mut search);
            choose(plant, d, search.found.clone())
        }
    };
    // A stop near the static friction threshold: a branch the starts missed may begin there.
    let chosen = match chosen {
        Some(c) if stop_near_static_threshold(plant, &c.trajectory).is_some() && across_static_threshold(&mut search, &c.theta) => {
            choose(plant, d, search.found.clone())
        }
        other => other,
    };
    // No candidate with 2p - 1 switches is certified: insert switch pairs where the switching
    // functions have the wrong sign, and choose again among everything found.
    let chosen = match chosen {
        Some(c) if !c.certificate.certified && insert_switch_pairs(&mut search, &c) => Some(choose(plant, d, search.found.clone()).unwrap_or(c)),
        other => other,
    };
    // Still nothing certified: continuation in friction from the answer at a lower friction
    // (warm solves too, so that they give the cold answer). With the descent, that comes after
    // it wherever a candidate reached the target: the descent certifies most of these points
    // at a fraction of the cost (eight solves of the cold starts and insertions).
    let certified = chosen.as_ref().is_some_and(|c| c.certificate.certified);
    let lower_after_descent = descent && chosen.is_some();
    let chosen = if fallback && !lower_after_descent && !certified && from_lower_friction(&mut search) { choose(plant, d, search.found.clone()).or(chosen) } else { chosen };
    // No start reached the target: the answers at the displacements either side, tracked here
    // (in a warm solve too, which so reaches what the cold solve reaches, whatever its route
    // brought).
    let nearby_first = search.landings.is_empty();
    let resort = fallback && cold_ran;
    let chosen = if resort && nearby_first { from_nearby_displacements(&mut search, chosen, false) } else { chosen };
    // Still nothing certified (thorough effort): a descent that crosses the kinks of t_f, from
    // the fastest candidate.
    let chosen = match chosen {
        Some(c) if descent && !c.certificate.certified && kink_descent(&mut search, &c) => Some(choose(plant, d, search.found.clone()).unwrap_or(c)),
        other => other,
    };
    // (With the descent: the lower-friction continuation where it left nothing certified, and
    // the descent again from what that gives.)
    let chosen = match chosen {
        Some(c) if lower_after_descent && fallback && !c.certificate.certified && from_lower_friction(&mut search) => {
            let c = choose(plant, d, search.found.clone()).unwrap_or(c);
            if !c.certificate.certified && kink_descent(&mut search, &c) {
                Some(choose(plant, d, search.found.clone()).unwrap_or(c))
            } else {
                Some(c)
            }
        }
        other => other,
    };
    // Still nothing certified where the starts reached the target: the displacements either
    // side (after the descent, which certifies most of the stick-slip corner at a fraction of
    // their cost), and the descent again from the fastest of what they give.
    let chosen = if resort && !nearby_first { from_nearby_displacements(&mut search, chosen, descent) } else { chosen };
    // The fastest certified candidate found by a later stage only: the descents from the
    // landings, below it.
    let chosen = match chosen {
        Some(c) if descent && !certified_landing && descend_below_later_answer(&mut search, &c) => Some(choose(plant, d, search.found.clone()).unwrap_or(c)),
        other => other,
    };
    let Some(chosen) = chosen else { return Err(no_solution(plant, d, &search)) };
    let iterations = search.iterations;
    let Chosen { theta, origin, jacobian, trajectory, certificate, residual, candidates } = chosen;
    let n = theta.len() - 1;
    let Structure { velocity_zeros, stuck_intervals, region } = structure(&trajectory);
    let nf = frictionless.len() - 1;
    let frictionless_summary = FrictionIgnored { final_time: frictionless[nf], control_switches: frictionless[..nf].to_vec(), position_error: f64::NAN, residual_vibration: f64::NAN };
    let mut solution = Solution {
        displacement: d,
        final_time: theta[n],
        control_switches: theta[..n].to_vec(),
        velocity_zeros,
        stuck_intervals,
        region,
        net_input: net_input(plant, &trajectory, 1e-9 * theta[n]),
        residual,
        certificate,
        frictionless: frictionless_summary,
        iterations,
        origin,
        candidates,
        jacobian: jacobian.map(|j| j.as_slice().to_vec()),
        robust: None,
    };
    if comparison {
        solution.frictionless = crate::ignored::measure(plant, &solution)?.1;
    }
    Ok(Core { solution, trajectory })
}

/// The frictionless optimum: in closed form for two undamped masses, else polished from the
/// warm start's when it has the right shape.
fn frictionless_start(system: &System, d: f64, warm: Option<&Solution>, iterations: &mut usize) -> Result<Vec<f64>, SolveError> {
    let n = 2 * system.masses() - 1;
    if let Some(w) = warm.filter(|w| !has_closed_form(system) && !w.frictionless.control_switches.is_empty() && w.frictionless.final_time > 0.0) {
        let mut g = w.frictionless.control_switches.clone();
        g.push(w.frictionless.final_time);
        let free = system.with_friction(0.0)?;
        // The warm profile polished, where it is still the minimum-time one (cheap to check:
        // crate::reachable::is_minimum_time); else the optimum may have gained or lost a pulse
        // pair on the way, and the warm profile only starts the support-function search.
        if let Ok((t, k)) = polish(&free, d, g.clone(), 20) {
            if crate::reachable::is_minimum_time(&free, d, 0.0, &t) {
                *iterations += k;
                return Ok(t);
            }
        }
        let guess = crate::reachable::minimum_time_profile(&free, d, 0.0, Some(&g)).ok().or_else(|| (g.len() == n + 1).then_some(g));
        if let Some(Ok((t, k))) = guess.map(|g| polish(&free, d, g, 20)) {
            *iterations += k;
            return Ok(t);
        }
    }
    Ok(frictionless_optimum(system, d)?.0)
}

/// Uncertified candidates (fastest first) into which [`insert_switch_pairs`] inserts pairs.
const INSERTION_CANDIDATES: usize = 2;

/// Pairs inserted one after the other into one candidate (each round starts from the fastest
/// uncertified profile of the round before).
const INSERTION_ROUNDS: usize = 2;

/// Wrong-sign intervals of one profile into which a pair is inserted in turn (most negative
/// switching function first). Measured on the 5,000-point coverage run: three sites instead of
/// one certified no more points (the same 4,943) and doubled the 99th percentile of the cold
/// solve time (89 -> 165 ms), so one.
const INSERTION_SITES: usize = 1;

/// Inserts switch pairs ([`insertion::insert_pair`]) into the fastest uncertified exact
/// candidates of `chosen` (at most [`INSERTION_CANDIDATES`] of them, at most
/// [`INSERTION_ROUNDS`] pairs each, each pair tried in up to [`INSERTION_SITES`] of the
/// intervals where the switching function has the wrong sign) and adds what converges to the
/// search. Stops at the first certified profile at least as fast as every candidate (any exact
/// candidate is a feasible profile, so the optimum is no slower than the fastest one). Returns
/// true when something was added.
fn insert_switch_pairs(search: &mut Search, chosen: &Chosen) -> bool {
    let plant = search.plant;
    let d = search.d;
    let Some(fastest) = chosen.candidates.first().map(|c| c.final_time) else { return false };
    let tf = |t: &Vec<f64>| t.last().copied().unwrap_or(f64::INFINITY);
    let mut added = false;
    for c in chosen.candidates.iter().filter(|c| c.certified == Some(false)).take(INSERTION_CANDIDATES) {
        let mut theta = c.control_switches.clone();
        theta.push(c.final_time);
        let mut done = false;
        for _ in 0..INSERTION_ROUNDS {
            let Ok(traj) = simulate_theta(plant, &theta) else { break };
            let certificate = certify(plant, &traj);
            if certificate.certified {
                break;
            }
            let mut results = Vec::new();
            for wrong in wrong_signs(plant, &traj, &certificate, INSERTION_SITES) {
                let found = insertion::insert_pair(plant, d, &theta, &wrong, &mut search.iterations);
                let certified = found.iter().any(|r| r.certified);
                results.extend(found);
                if certified {
                    break;
                }
            }
            for r in &results {
                if !search.knows(&r.theta) {
                    search.found.push(Found { theta: r.theta.clone(), origin: Origin::SwitchPairInserted, jacobian: None, plain: None });
                    added = true;
                }
            }
            if results.iter().any(|r| r.certified) {
                done = results.iter().any(|r| r.certified && tf(&r.theta) <= fastest * (1.0 + 1e-12));
                break;
            }
            match results.iter().min_by(|a, b| tf(&a.theta).total_cmp(&tf(&b.theta))) {
                Some(r) => theta = r.theta.clone(),
                None => break,
            }
        }
        if done {
            break;
        }
    }
    added
}

/// Relative moves of one switch time in [`across_static_threshold`].
const THRESHOLD_NUDGES: [f64; 4] = [-3e-3, -1e-3, 1e-3, 3e-3];

/// Newton from `theta` with each switch time in turn moved by each of [`THRESHOLD_NUDGES`]
/// (origin [`Origin::AcrossStaticThreshold`]). Where a stop sits near the static friction
/// threshold, a small move can put the applied force at that stop on the other side of `f_s`,
/// and Newton from there lands on the branch that begins there (the benchmark with
/// `f_s = 1.5 f_c` at d = 4.937: the region II answer, faster than the region III one the
/// starts found). Returns true when something new was found.
fn across_static_threshold(search: &mut Search, theta: &[f64]) -> bool {
    let before = search.found.len();
    for k in 0..theta.len() - 1 {
        for eps in THRESHOLD_NUDGES {
            let mut start = theta.to_vec();
            start[k] *= 1.0 + eps;
            search.newton_from(start, None, Origin::AcrossStaticThreshold);
        }
    }
    search.found.len() > before
}

/// Tracks every extremal of the warm start (its answer first, with its Jacobian) by Newton.
/// Returns true when every one of them converged to a distinct extremal.
fn track(search: &mut Search, warm: &Solution) -> bool {
    let dim = search.plant.system().dim();
    let mut theta = warm.control_switches.clone();
    theta.push(warm.final_time);
    let j0 = warm.jacobian.as_ref().filter(|j| j.len() == dim * theta.len()).map(|j| DMatrix::from_column_slice(dim, theta.len(), j));
    let mut all = search.newton_from(theta, j0, warm.origin);
    for c in warm.candidates.iter().filter(|c| c.control_switches != warm.control_switches || c.final_time != warm.final_time) {
        let mut t = c.control_switches.clone();
        t.push(c.final_time);
        let before = search.found.len();
        all &= search.newton_from(t, None, c.origin) && search.found.len() > before;
    }
    all
}

/// [`insertion::kink_descent`] from the chosen candidate, and from the fastest exact landing of
/// the cold starts that fails its certificate when that is another profile; what they find
/// joins the search (origin [`Origin::KinkDescent`]). A warm solve's chosen candidate can be
/// one its route brought; the landing is the one the cold solve at this point descends from,
/// so both reach what it reaches. Returns true when something new was found.
fn kink_descent(search: &mut Search, chosen: &Chosen) -> bool {
    let before = search.found.len();
    descend_from(search, &chosen.theta, &chosen.trajectory, &chosen.certificate, f64::INFINITY);
    let exact = exact_landings(search);
    descend_from_landings_above(search, &exact, f64::INFINITY, 1);
    // Where the descents stopped at a kink short of a certified profile, descend again from
    // the fastest place one stopped (a slider path does so at each of its steps, from the
    // answer it carries).
    for _ in 0..DESCENT_ROUNDS {
        let Some(next) = choose(search.plant, search.d, search.found.clone()) else { break };
        if next.certificate.certified || next.origin != Origin::KinkDescent || !descend_from(search, &next.theta, &next.trajectory, &next.certificate, f64::INFINITY) {
            break;
        }
    }
    search.found.len() > before
}

/// Descents [`kink_descent`] starts again from where the last one stopped, at most.
const DESCENT_ROUNDS: usize = 2;

/// [`insertion::kink_descent`] from `theta` (its run and certificate), unless one of this
/// solve already started there; what ends below `below` joins the search (origin
/// [`Origin::KinkDescent`]). Returns true when something new was found.
#[cold]
#[inline(never)]
fn descend_from(search: &mut Search, theta: &[f64], run: &Trajectory, certificate: &Certificate, below: f64) -> bool {
    if search.descended.iter().any(|t| same(t, theta)) {
        return false;
    }
    search.descended.push(theta.to_vec());
    let found = insertion::kink_descent(search.plant, search.d, theta, run, certificate, &mut search.iterations);
    join(search, found, Origin::KinkDescent, below)
}

/// What a descent found, faster than `below` and not known yet, joins the search with
/// `origin`. Returns true when something was added.
fn join(search: &mut Search, found: Vec<insertion::Inserted>, origin: Origin, below: f64) -> bool {
    let mut added = false;
    for r in found {
        if r.theta[r.theta.len() - 1] < below && !search.knows(&r.theta) {
            search.found.push(Found { theta: r.theta, origin, jacobian: None, plain: None });
            added = true;
        }
    }
    added
}

/// Slower landings of the cold starts [`descend_from_slower_landings`] descends from, at most
/// (fastest first).
const SLOWER_STARTS: usize = 2;

/// How much slower than the fastest certified landing, relative to its `t_f`, a landing
/// [`descend_from_slower_landings`] descends from may be.
const SLOWER_REACH: f64 = 0.1;

/// True where [`descend_from_slower_landings`] could find something faster than `chosen` (a
/// certified answer whose pushed mass reverses or sticks): a thorough warm solve then runs the
/// cold starts (and the descents) too, so that it reaches what the cold solve at the same
/// point reaches. Certified extremals coexist there, and a route can carry one of them alone:
/// at `m = 0.378, 3.104`, `f_s = 1.54 f_c` (the static-friction long run) a path tracked a
/// lone certified 5.1024 that sticks, while the cold starts also land on a slower 5.5375 whose
/// descent ends at a certified 5.0270. (Session 19 ran the cold starts only where a slower
/// uncertified candidate was known, which such a route never has.) The quick solve of a
/// dragged slider ([`Effort::Interactive`]) keeps the tracked answer.
fn may_descend_below(chosen: &Chosen) -> bool {
    reverses_or_sticks(&chosen.trajectory, chosen.theta[chosen.theta.len() - 1])
}

/// True when the pushed mass reverses or sticks on `run` (final time `tf`).
fn reverses_or_sticks(run: &Trajectory, tf: f64) -> bool {
    let tol = 1e-9 * tf;
    !run.velocity_zeros(tol).is_empty() || !run.stuck_intervals(tol).is_empty()
}

/// Pontryagin's conditions are necessary only: a certified extremal can be slower than the
/// optimum. Where the fastest certified extremal the cold starts landed on has a pushed mass
/// that reverses or sticks (the stick-slip corner), and a slower landing fails its
/// certificate, the failure says where a profile faster than that landing exists, and
/// [`insertion::kink_descent`] from it can end below the certified one (at most
/// [`SLOWER_STARTS`] landings, within [`SLOWER_REACH`]). What it finds joins the search
/// (origin [`Origin::KinkDescent`]) when it is faster than the certified landing.
///
/// Everything here is read from the cold starts' own landings ([`Search::landings`]), not from
/// the candidates a warm start brought: a warm solve that runs the cold starts descends from
/// the same profiles as the cold solve at the same point, so both reach the same answers
/// (a descent from the candidates of whichever route came first made the answer depend on the
/// route: session 18 measured 18 path mismatches with it, 7 without). Returns true when a
/// landing is certified.
#[cold]
#[inline(never)]
fn descend_from_slower_landings(search: &mut Search) -> bool {
    let exact = exact_landings(search);
    let tf = |t: &[f64]| t[t.len() - 1];
    let Some((best, certificate)) = exact.iter().enumerate().find_map(|(i, (theta, run))| Some(insertion::certify_profile(search.plant, search.d, theta, run).0).filter(|c| c.certified).map(|c| (i, c))) else { return false };
    let best_tf = tf(&exact[best].0);
    if reverses_or_sticks(&exact[best].1, best_tf) {
        descend_from_landings_above(search, &exact[best + 1..], best_tf, SLOWER_STARTS);
        let (theta, run) = &exact[best];
        descend_from_dip(search, theta, run, &certificate);
    }
    true
}

/// The exact landings of the cold starts ([`Search::landings`]) with their runs, fastest first
/// (an ordered insert: a few landings).
#[inline(never)]
fn exact_landings(search: &Search) -> Vec<(Vec<f64>, Trajectory)> {
    let tf = |t: &[f64]| t[t.len() - 1];
    let target = search.plant.system().target(search.d);
    let tol = 10.0 * RESIDUAL_TOLERANCE * search.d.max(1.0);
    let mut exact: Vec<(Vec<f64>, Trajectory)> = Vec::with_capacity(search.landings.len());
    for theta in &search.landings {
        let Some(run) = search.run_at(theta) else { continue };
        if (&run.final_state - &target).amax() <= tol {
            let at = exact.partition_point(|(e, _)| tf(e) <= tf(theta));
            exact.insert(at, (theta.clone(), run));
        }
    }
    exact
}

/// [`descend_from`] the first `starts` of the `slower` landings (fastest first) within
/// [`SLOWER_REACH`] of `best_tf` that fail their certificate, keeping what ends below `best_tf`.
#[inline(never)]
fn descend_from_landings_above(search: &mut Search, slower: &[(Vec<f64>, Trajectory)], best_tf: f64, starts: usize) {
    let tf = |t: &[f64]| t[t.len() - 1];
    let mut tried = 0;
    for (theta, run) in slower.iter().filter(|(theta, _)| tf(theta) <= (1.0 + SLOWER_REACH) * best_tf) {
        if tried == starts {
            break;
        }
        let certificate = insertion::certify_profile(search.plant, search.d, theta, run).0;
        if certificate.certified {
            continue;
        }
        tried += 1;
        descend_from(search, theta, run, &certificate, best_tf);
    }
}

/// Where no landing of the cold starts was certified and a later stage (the lower-friction
/// continuation, an inserted switch pair, a move across the static threshold, a warm start)
/// found the fastest certified candidate of `chosen`, whose pushed mass reverses or sticks:
/// the descents of [`descend_from_slower_landings`] from the landings within [`SLOWER_REACH`]
/// of it, keeping what ends below it. Returns true when something new was found.
#[cold]
#[inline(never)]
fn descend_below_later_answer(search: &mut Search, chosen: &Chosen) -> bool {
    let Some(best) = chosen.candidates.iter().find(|c| c.certified == Some(true)) else { return false };
    let tf = best.final_time;
    let mut theta = best.control_switches.clone();
    theta.push(tf);
    if search.landings.is_empty() {
        return false;
    }
    let Some(run) = search.run_at(&theta).filter(|run| reverses_or_sticks(run, tf)) else { return false };
    let before = search.found.len();
    let exact = exact_landings(search);
    descend_from_landings_above(search, &exact, tf, SLOWER_STARTS);
    let certificate = insertion::certify_profile(search.plant, search.d, &theta, &run).0;
    descend_from_dip(search, &theta, &run, &certificate);
    search.found.len() > before
}

/// [`insertion::dip_descent`] from the certified extremal `theta` (run `run`): what it finds
/// joins the search (origin [`Origin::DipDescent`]).
fn descend_from_dip(search: &mut Search, theta: &[f64], run: &Trajectory, certificate: &Certificate) {
    let found = insertion::dip_descent(search.plant, search.d, theta, run, certificate, &mut search.iterations);
    join(search, found, Origin::DipDescent, f64::INFINITY);
}

/// The error when no start converged, with the closest iterate as a (not certified) solution.
fn no_solution(plant: &Plant, d: f64, search: &Search) -> SolveError {
    let (residual, best) = match &search.closest {
        Some((r, f)) => (*r, build_candidate(plant, d, f, search.iterations)),
        None => (f64::NAN, None),
    };
    SolveError::NoSolution { iterations: search.iterations, residual, best: best.map(Box::new) }
}

/// A solution built from a candidate that did not converge: what it does, with a certificate
/// that says it is not an answer.
fn build_candidate(plant: &Plant, d: f64, f: &Found, iterations: usize) -> Option<Solution> {
    let trajectory = simulate_theta(plant, &f.theta).ok()?;
    let residual = (&trajectory.final_state - plant.system().target(d)).amax();
    let n = f.theta.len() - 1;
    let Structure { velocity_zeros, stuck_intervals, region } = structure(&trajectory);
    let frictionless = frictionless_optimum(plant.system(), d).ok()?.0;
    let nf = frictionless.len() - 1;
    let ignored = crate::ignored::run(plant, &frictionless[..nf], frictionless[nf]).ok()?;
    let summary = crate::ignored::compare(plant, d, &ignored, &frictionless[..nf], frictionless[nf], crate::ignored::IGNORED_SAMPLES);
    let mut certificate = certify(plant, &trajectory);
    certificate.certified = false;
    let mut note = format!("not a solution: it ends {residual:.1e} away from the target at rest");
    if let Some((t, force)) = stop_near_static_threshold(plant, &trajectory) {
        // Why there may be no answer of this kind here (the gaps of Figure 10 with f_s > f_c).
        note.push_str(&format!(
            "; at its stop at t = {t:.4} the force on the pushed mass ({}) is within {:.0}% of the static friction, where the mass either sticks or moves on with a jump in acceleration, so nearby manoeuvres of this kind do not join up: move f_s or d a little",
            crate::error::human(force.abs()),
            100.0 * STATIC_THRESHOLD_MARGIN
        ));
    }
    certificate.note = Some(note);
    Some(Solution {
        displacement: d,
        final_time: f.theta[n],
        control_switches: f.theta[..n].to_vec(),
        velocity_zeros,
        stuck_intervals,
        region,
        net_input: net_input(plant, &trajectory, 1e-9 * f.theta[n]),
        residual,
        certificate,
        frictionless: summary,
        iterations,
        origin: f.origin,
        candidates: Vec::new(),
        jacobian: None,
        robust: None,
    })
}

/// The chosen extremal with its exact trajectory and certificate.
struct Chosen {
    theta: Vec<f64>,
    origin: Origin,
    jacobian: Option<DMatrix<f64>>,
    trajectory: Trajectory,
    certificate: Certificate,
    residual: f64,
    candidates: Vec<Candidate>,
}

/// Two candidates are the same extremal when their times agree to `1e-7 t_f`.
pub(crate) fn same(a: &[f64], b: &[f64]) -> bool {
    let tf = a.last().copied().unwrap_or(0.0).abs().max(1e-300);
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-7 * tf)
}

/// Re-simulates every distinct candidate, certifies them in order of final time
/// ([`insertion::certify_profile`]: with the second-order check beyond `2p - 1` switches) and
/// keeps the first certified one (else the fastest exact one); `None` when none is exact.
fn choose(plant: &Plant, d: f64, mut found: Vec<Found>) -> Option<Chosen> {
    found.sort_by(|a, b| a.theta.last().copied().unwrap_or(f64::INFINITY).total_cmp(&b.theta.last().copied().unwrap_or(f64::INFINITY)));
    let mut distinct: Vec<Found> = Vec::with_capacity(found.len());
    for f in found {
        if !distinct.iter().any(|g| same(&g.theta, &f.theta)) {
            distinct.push(f);
        }
    }
    let target = plant.system().target(d);
    let tol = 10.0 * RESIDUAL_TOLERANCE * d.max(1.0);
    let mut exact: Vec<(Found, Trajectory, f64)> = Vec::with_capacity(distinct.len());
    for mut f in distinct {
        let traj = match f.plain.take() {
            Some(traj) => traj,
            None => match simulate_theta(plant, &f.theta) {
                Ok(traj) => traj,
                Err(_) => continue,
            },
        };
        let residual = (&traj.final_state - &target).amax();
        if residual <= tol {
            exact.push((f, traj, residual));
        }
    }
    if exact.is_empty() {
        return None;
    }
    // The fastest exact candidate is the answer. The others are certified in order of final
    // time up to the first certified one, which the candidate list reports: where that one is
    // slower, it is an extremal but not the optimum (a faster manoeuvre exists), and the
    // answer's note says so.
    let mut verdicts: Vec<Option<bool>> = vec![None; exact.len()];
    let mut pick: Option<Certificate> = None;
    for (i, (f, traj, _)) in exact.iter().enumerate() {
        let c = insertion::certify_profile(plant, d, &f.theta, traj).0;
        verdicts[i] = Some(c.certified);
        let certified = c.certified;
        match pick.as_mut() {
            None => pick = Some(c),
            Some(first) if certified => {
                let n = f.theta.len() - 1;
                if let Some(note) = first.note.as_mut() {
                    note.push_str(&format!(
                        "; a slower manoeuvre that meets Pontryagin's conditions exists (t_f = {:.4}), an extremal but not the optimum",
                        f.theta[n]
                    ));
                }
            }
            Some(_) => {}
        }
        if certified {
            break;
        }
    }
    let (i, certificate) = (0, pick.expect("at least one exact candidate"));
    let candidates = exact
        .iter()
        .zip(&verdicts)
        .map(|((f, _, _), v)| {
            let n = f.theta.len() - 1;
            Candidate { origin: f.origin, final_time: f.theta[n], control_switches: f.theta[..n].to_vec(), certified: *v }
        })
        .collect();
    let (f, trajectory, residual) = exact.swap_remove(i);
    Some(Chosen { theta: f.theta, origin: f.origin, jacobian: f.jacobian, trajectory, certificate, residual, candidates })
}

