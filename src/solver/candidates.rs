//! Starting points for the extremals of one problem. Several extremals coexist (Pontryagin's
//! conditions are necessary, not sufficient), and which one is fastest changes with the
//! parameters, so a cold solve tries every start here and the caller compares what converges.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::DMatrix;

use super::insertion::{exact_profile, graze_solve, newton_augmented, without_empty_pulses};
use super::{newton_friction, newton_friction_plain, same, simulate_theta, MAX_CONTINUATION_STEPS};
use crate::newton::NewtonOutcome;
use crate::error::SolveError;
use crate::frictionless::{biased_branches, biased_optimum, braking_pulse_seeds};
use crate::profile::admissible;
use crate::simulation::{Plant, Trajectory};
use crate::solution::Origin;

/// A converged extremal (final state at the target to the solver's tolerance, residual
/// simulation), not yet certified.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    pub theta: Vec<f64>,
    pub origin: Origin,
    pub jacobian: Option<DMatrix<f64>>,
    /// The plain simulation at `theta` ([`crate::simulation::Plant::simulate`]), when Newton
    /// already has it (it is not simulated again when the candidates are compared).
    pub plain: Option<Trajectory>,
}

/// What one solve has found so far: converged extremals, the closest iterate of the starts
/// that did not converge, and the Newton iterations spent.
pub(crate) struct Search<'a> {
    pub plant: &'a Plant,
    pub d: f64,
    pub iterations: usize,
    pub found: Vec<Found>,
    /// `(final-state error, iterate)` of the failed start that came closest.
    pub closest: Option<(f64, Found)>,
    /// Whether the cold starts include [`Self::braking_pulses`] (the thorough solve only: in
    /// the stick-slip corner its Newton runs cost tens of milliseconds a point, and a sweep
    /// there runs the cold starts at dozens of its points).
    pub thorough: bool,
    /// Every extremal the cold starts of this solve converged to, whether or not another
    /// route had found it first (in order of landing): what [`Self::cold`] reaches at this
    /// point alone, the same whichever warm start the solve had.
    pub landings: Vec<Vec<f64>>,
    /// The profiles a kink-crossing descent of this solve started from (none starts twice).
    pub descended: Vec<Vec<f64>>,
}

impl<'a> Search<'a> {
    pub fn new(plant: &'a Plant, d: f64, thorough: bool) -> Self {
        Self { plant, d, iterations: 0, found: Vec::new(), closest: None, thorough, landings: Vec::new(), descended: Vec::new() }
    }

    /// True when `theta` is already among the found extremals.
    pub fn knows(&self, theta: &[f64]) -> bool {
        self.found.iter().any(|f| same(&f.theta, theta))
    }

    /// True when a cold start of this solve has already landed on `theta`.
    fn landed(&self, theta: &[f64]) -> bool {
        self.landings.iter().any(|l| same(l, theta))
    }

    /// Newton from a cold start ([`Self::newton_to`]), with the extremal it converges to
    /// recorded in [`Self::landings`].
    /// Returns the extremal.
    fn land_from(&mut self, start: Vec<f64>, origin: Origin) -> Option<Vec<f64>> {
        let theta = self.newton_to(start, None, origin)?;
        self.land(theta.clone());
        Some(theta)
    }

    /// The plain run at `theta` ([`simulate_theta`]): the one Newton kept for that very
    /// extremal ([`Found::plain`]), else simulated.
    pub fn run_at(&self, theta: &[f64]) -> Option<Trajectory> {
        match self.found.iter().find(|f| f.theta == theta).and_then(|f| f.plain.clone()) {
            Some(run) => Some(run),
            None => simulate_theta(self.plant, theta).ok(),
        }
    }

    /// Records `theta` in [`Self::landings`]; true when it is new to them.
    fn land(&mut self, theta: Vec<f64>) -> bool {
        let new = !self.landed(&theta);
        if new {
            self.landings.push(theta);
        }
        new
    }

    /// Newton from `start` on the plant with friction. Returns true when it converged; a new
    /// extremal is kept, a failure may become the closest iterate.
    pub fn newton_from(&mut self, start: Vec<f64>, jacobian: Option<DMatrix<f64>>, origin: Origin) -> bool {
        self.newton_to(start, jacobian, origin).is_some()
    }

    /// [`Self::newton_from`], returning the extremal it converged to.
    fn newton_to(&mut self, start: Vec<f64>, jacobian: Option<DMatrix<f64>>, origin: Origin) -> Option<Vec<f64>> {
        if !admissible(&start) {
            return None;
        }
        // A profile where a kink-crossing descent stopped is no extremal for Newton to track:
        // a warm start brings it back to the target as it is.
        if matches!(origin, Origin::KinkDescent | Origin::DipDescent) {
            return self.keep_feasible(start, origin);
        }
        // A profile with more switches than 2p - 1 (a warm start from an inserted pair) needs
        // the extra Pontryagin conditions to make its equations square.
        let (out, plain) = newton_start(self.plant, self.d, start, jacobian);
        self.record(out, plain, origin)
    }

    /// What Newton from a start gave (`out`, and the plain run at its end when it has it),
    /// kept as [`Self::newton_to`] keeps it; the extremal when it converged.
    fn record(&mut self, out: NewtonOutcome, plain: Option<Trajectory>, origin: Origin) -> Option<Vec<f64>> {
        self.iterations += out.iterations;
        if !out.converged {
            if out.residual.is_finite() && self.closest.as_ref().map_or(true, |(r, _)| out.residual < *r) {
                self.closest = Some((out.residual, Found { theta: out.theta, origin, jacobian: None, plain: None }));
            }
            return None;
        }
        let (theta, jacobian, plain) = match without_empty_pulses(self.plant, self.d, &out.theta) {
            Some(short) => (short, None, None),
            None => (out.theta, out.jacobian, plain),
        };
        if !self.knows(&theta) {
            self.found.push(Found { theta: theta.clone(), origin, jacobian, plain });
        }
        Some(theta)
    }

    /// `theta` (where a kink-crossing descent stopped: a feasible profile, no extremal)
    /// brought back to the target as it is ([`exact_profile`]) and kept; true when it could be.
    #[cold]
    #[inline(never)]
    fn keep_feasible(&mut self, theta: Vec<f64>, origin: Origin) -> Option<Vec<f64>> {
        let exact = exact_profile(self.plant, self.d, theta)?;
        // A certified minimum at a grazing stop is a solution of the kink's equations: Newton
        // on them, from the profile brought to the target, tracks it.
        let theta = match graze_solve(self.plant, self.d, &exact, &mut self.iterations) {
            Some(found) => found.theta,
            None => exact,
        };
        if !self.knows(&theta) {
            self.found.push(Found { theta: theta.clone(), origin, jacobian: None, plain: None });
        }
        Some(theta)
    }

    /// The friction-biased profiles (no reversal, no sticking): exact for the linear plant with
    /// net input `u - f_c`, by continuation in the bias from the frictionless optimum
    /// ([`biased_optimum`]) and from pulse placements on the rigid-body profile
    /// ([`biased_branches`]), then Newton on the plant with friction, which keeps each
    /// unchanged when the actuated mass does slide forwards throughout.
    fn friction_biased(&mut self, frictionless: &[f64]) {
        let sys = self.plant.system();
        let Ok(free) = sys.with_friction(0.0) else { return };
        let mut starts = biased_branches(&free, self.d, sys.friction());
        if let Ok((theta, k)) = biased_optimum(&free, self.d, sys.friction(), frictionless) {
            self.iterations += k;
            starts.push(theta);
        }
        for theta in starts {
            if !self.landed(&theta) {
                self.land_from(theta, Origin::FrictionBiased);
            }
        }
        if self.thorough {
            self.braking_pulses();
        }
    }

    /// Newton on the plant with friction from the [`braking_pulse_seeds`] on which the pushed
    /// mass reverses or sticks before the last arc (elsewhere the seed is a start for the
    /// linear biased plant, which [`Self::friction_biased`] has polished): there the plant
    /// with friction has extremals that the linear biased plant lacks, and one of them can be
    /// faster than every other start's (measured on the 5,000-point coverage run: at 11 points a
    /// certified answer was slower than one that a slider path reached from such a branch).
    /// The seeds are tried in turn until one converges to an extremal already found (the
    /// others then mostly land there too: at the paper's benchmark, d = 1, all of them do).
    fn braking_pulses(&mut self) {
        let sys = self.plant.system();
        for theta in braking_pulse_seeds(sys, self.d, sys.friction()) {
            if self.landed(&theta) {
                continue;
            }
            let n = theta.len() - 1;
            let Ok(run) = simulate_theta(self.plant, &theta) else { continue };
            if !run.velocity_zeros(0.0).iter().any(|&t| t < theta[n - 1]) {
                continue;
            }
            if let Some(t) = self.newton_to(theta, None, Origin::BrakingPulses) {
                if !self.land(t) {
                    break;
                }
            }
        }
    }

    /// Continuation in friction from `f_c = 0`, where `frictionless` solves the problem, to
    /// the system's `f_c` ([`continuation`]), where Newton from `frictionless` itself on this
    /// plant (the cold start before this one, `from_start`) did not converge: its attempts at
    /// the system's friction are kept in turn (as [`Self::newton_to`] keeps a start) up to the
    /// first that converges. `ahead`: that continuation, when the helper thread ran it beside
    /// the other cold starts (it does not depend on them); else it is run here.
    fn friction_continuation(&mut self, frictionless: &[f64], from_start: Option<Vec<f64>>, ahead: Option<Continuation>) -> Result<(), SolveError> {
        if let Some(t) = from_start {
            self.land(t);
            return Ok(());
        }
        let Continuation { iterations, attempts, end } = ahead.unwrap_or_else(|| continuation(self.plant, self.d, frictionless, &AtomicBool::new(false)));
        self.iterations += iterations;
        for (out, plain) in attempts {
            if let Some(t) = self.record(out, plain, Origin::FrictionContinuation) {
                self.land(t);
                return Ok(());
            }
        }
        end
    }

    /// Every cold start: the friction-biased profiles, Newton straight from the frictionless
    /// optimum, and continuation in friction. A simulation that cannot run at all (too many
    /// steps) is reported as an error rather than as a failure to converge.
    pub fn cold(&mut self, frictionless: &[f64]) -> Result<(), SolveError> {
        if self.plant.system().is_frictionless() {
            if !self.knows(frictionless) {
                self.found.push(Found { theta: frictionless.to_vec(), origin: Origin::FrictionlessStart, jacobian: None, plain: None });
            }
            self.land(frictionless.to_vec());
            return Ok(());
        }
        simulate_theta(self.plant, frictionless)?;
        let (plant, d) = (self.plant, self.d);
        // (the continuation stops early once the start from `frictionless` has converged:
        // then it is not used)
        let unused = AtomicBool::new(false);
        let (from_start, ahead) = crate::parallel::speculate(
            || {
                self.friction_biased(frictionless);
                let from_start = self.land_from(frictionless.to_vec(), Origin::FrictionlessStart);
                unused.store(from_start.is_some(), Ordering::Relaxed);
                from_start
            },
            || continuation(plant, d, frictionless, &unused),
        );
        self.friction_continuation(frictionless, from_start, ahead)
    }
}

/// Newton from `start` on the plant with friction (with the extra Pontryagin conditions where
/// it has more than `2p - 1` switches), and the plain run at its end when it has it.
fn newton_start(plant: &Plant, d: f64, start: Vec<f64>, jacobian: Option<DMatrix<f64>>) -> (NewtonOutcome, Option<Trajectory>) {
    if start.len() > plant.system().dim() {
        (newton_augmented(plant, d, start, None), None)
    } else {
        newton_friction_plain(plant, d, start, jacobian)
    }
}

/// What [`continuation`] did: the Newton iterations of its steps below the system's friction,
/// its attempts at the system's friction in order (Newton's outcome and plain run; the last one
/// converged, unless it gave up), and how it ended.
struct Continuation {
    iterations: usize,
    attempts: Vec<(NewtonOutcome, Option<Trajectory>)>,
    end: Result<(), SolveError>,
}

/// Continuation in friction from `f_c = 0`, where `frictionless` solves the problem, to the
/// system's `f_c`, with a secant predictor and adaptive steps, for a start from `frictionless`
/// itself that did not converge (its first whole step is that start). Gives up (finding
/// nothing) when the step shrinks below `1e-6 f_c` or after [`MAX_CONTINUATION_STEPS`]. It only
/// runs Newton, touching no [`Search`], so it can run on the helper thread
/// ([`crate::parallel::speculate`]) while the other cold starts run; it stops early once
/// `unused` is set.
// (one copy for its two calls, on the helper and in turn: 0.3 KB of the wasm build)
#[inline(never)]
fn continuation(plant: &Plant, d: f64, frictionless: &[f64], unused: &AtomicBool) -> Continuation {
    let system = plant.system();
    let target_fc = system.friction();
    let mut done = Continuation { iterations: 0, attempts: Vec::new(), end: Ok(()) };
    let mut theta = frictionless.to_vec();
    let mut fc = 0.0;
    let mut step = target_fc;
    let mut prev: Option<(f64, Vec<f64>)> = None;
    for _ in 0..MAX_CONTINUATION_STEPS {
        if fc >= target_fc || unused.load(Ordering::Relaxed) {
            break;
        }
        let next = (fc + step).min(target_fc);
        if next == target_fc {
            // The last step is an ordinary start on this plant (the start from `frictionless`
            // itself did not converge).
            let guess = predict(&theta, &prev, fc, next);
            if guess != frictionless && admissible(&guess) {
                let (out, plain) = newton_start(plant, d, guess, None);
                let converged = out.converged;
                done.attempts.push((out, plain));
                if converged {
                    return done;
                }
            }
            step *= 0.25;
        } else {
            let lower = match system.with_friction(next) {
                Ok(lower) => Plant::new(&lower),
                Err(e) => {
                    done.end = Err(e.into());
                    return done;
                }
            };
            let out = newton_friction(&lower, d, predict(&theta, &prev, fc, next), None);
            done.iterations += out.iterations;
            if out.converged {
                prev = Some((fc, std::mem::replace(&mut theta, out.theta)));
                fc = next;
                step *= 2.0;
                continue;
            }
            step *= 0.25;
        }
        if step < 1e-6 * target_fc.max(1e-3) {
            break;
        }
    }
    done
}

/// Secant predictor from the last two continuation points (or the last point alone).
fn predict(theta: &[f64], prev: &Option<(f64, Vec<f64>)>, fc: f64, next: f64) -> Vec<f64> {
    let guess = match prev {
        Some((fp, tp)) if fc > *fp => {
            let r = (next - fc) / (fc - fp);
            theta.iter().zip(tp).map(|(t, o)| t + r * (t - o)).collect::<Vec<_>>()
        }
        _ => theta.to_vec(),
    };
    if admissible(&guess) {
        guess
    } else {
        theta.to_vec()
    }
}
