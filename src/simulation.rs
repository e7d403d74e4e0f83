//! Exact event-driven simulation of the nonlinear plant with Coulomb friction and stiction
//! (eq. (1) with eq. (45)): the referee for every solution.
//!
//! Between events the plant is linear: sliding with `sigma = sign(v_s)` it follows
//! `x' = A x + B (u - f_c sigma)`; stuck it follows `x' = A^c x` (eq. (50)), with `v_s = 0` and
//! the friction force equal to the other forces on mass `s`. Events:
//! - `v_s` reaches 0 while sliding: if the force on mass `s` from the input, springs and dampers
//!   exceeds the static friction `f_s` in size the mass moves on in its direction (a reversal
//!   when that is opposite to `sigma`), otherwise it sticks;
//! - while stuck, that force reaches `f_s` in size (breakaway by the springs) or a control
//!   switch makes it exceed `f_s` (breakaway by the input); it then slides against `f_c`.
//!
//! With `f_s = f_c` (the paper's model, eq. (45)) this is the classical Coulomb stick-slip law;
//! `f_s > f_c` makes the stick condition of eq. (45) `|F| <= f_s` instead of `|F| <= f_c`, and
//! the acceleration of mass `s` jumps from 0 to `(f_s - f_c) / m_s` at a breakaway.
//!
//! Event instants are roots of the Taylor polynomial of the exact flow on steps short enough
//! for the series to be exact to rounding (see [`crate::propagation`]): the first crossing of
//! each step, none skipped (the search certifies root-free intervals by Bernstein bounds), and
//! refined to ~1e-15. On an undamped chain a stretch of many steps is one closed-form step
//! where the modes bound the pushed mass's velocity (or, stuck, the force on it) away from its
//! level over the whole stretch ([`crate::modal::Modes::velocity_positive_for`],
//! [`crate::modal::Modes::force_inside_for`]): no event can lie there, and the steps resume a
//! step short of the next switch.

use nalgebra::{DMatrix, DVector};

use crate::error::SolveError;
use crate::model::System;
use crate::modal::Modes;
use crate::propagation::{affine, augmented_exp, expm, first_descent_root, gemv, max_step, taylor_into, EventRows, Flow, TaylorScratch, TAYLOR_TERMS};

/// Piecewise-constant input: `levels[0]` on `[0, times[0])`, `levels[i]` on
/// `[times[i-1], times[i])`, the last level up to the end of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    pub times: Vec<f64>,
    pub levels: Vec<f64>,
}

impl Input {
    /// Bang-bang input starting at `+U` and changing sign at each of `switches`.
    pub fn bang_bang(u_max: f64, switches: &[f64]) -> Self {
        let levels = (0..=switches.len()).map(|i| if i % 2 == 0 { u_max } else { -u_max }).collect();
        Self { times: switches.to_vec(), levels }
    }

    /// The input level at time `t` (right-continuous).
    pub fn level_at(&self, t: f64) -> f64 {
        let i = self.times.partition_point(|&s| s <= t);
        self.levels[i]
    }
}

/// What the actuated mass is doing on a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Sliding with velocity sign `sigma` (+1 or -1); friction `-f_c sigma`.
    Sliding(f64),
    /// Stuck: `v_s = 0`, friction balances the other forces.
    Stuck,
}

/// A stretch of constant input and constant friction mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub start: f64,
    pub end: f64,
    /// State at `start`.
    pub x0: DVector<f64>,
    /// Actual input on the segment.
    pub u: f64,
    pub mode: Mode,
}

/// What happened at an event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The input changed level.
    ControlSwitch,
    /// `v_s` reached zero while sliding; `reversal` when the mass moves on the other way,
    /// `sticks` when it stays stuck.
    VelocityZero { reversal: bool, sticks: bool },
    /// A stuck mass broke free, by a control switch or by the springs.
    Breakaway { by_switch: bool },
}

/// An event with its instant ([`Trajectory::event_state`] gives the state there: the start
/// state of the segment it begins, kept once).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub time: f64,
    pub kind: EventKind,
}

/// The result of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub segments: Vec<Segment>,
    pub events: Vec<Event>,
    pub final_state: DVector<f64>,
    pub end: f64,
    /// For [`Plant::simulate_sliding_after`]: the first instant at which the plain simulation
    /// would have found `v_s` reach zero where this run slid through (`None`: this run is
    /// exactly, bit for bit, what [`Plant::simulate`] gives for the same input).
    pub slid_through: Option<f64>,
    /// Instants of grazing stops (see [`crate::graze`]): a sliding segment is split there,
    /// with no change of mode, and the costate has a free jump. Empty for every run but
    /// [`crate::graze::split`]'s.
    pub grazes: Vec<f64>,
}

impl Trajectory {
    /// The state at `event` (one of this run's), as the run recorded it: the start state of
    /// the segments that begin at its instant (a simulation keeps one copy of it, not one per
    /// event as well: a fifth of a simulation's allocations).
    pub fn event_state(&self, event: &Event) -> &DVector<f64> {
        let i = self.segments.partition_point(|s| s.start <= event.time);
        &self.segments[i.saturating_sub(1)].x0
    }

    /// The state at the end of segment `k`, as the run recorded it: the next segment's start,
    /// or the final state after the last.
    pub fn end_state(&self, k: usize) -> &DVector<f64> {
        self.segments.get(k + 1).map_or(&self.final_state, |s| &s.x0)
    }

    /// Interior instants where `v_s` reached zero while sliding, excluding those within `tol`
    /// of the end.
    pub fn velocity_zeros(&self, tol: f64) -> Vec<f64> {
        self.events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::VelocityZero { .. }) && e.time < self.end - tol && e.time > tol)
            .map(|e| e.time)
            .collect()
    }

    /// Stuck intervals `[start, end]` longer than `tol`.
    pub fn stuck_intervals(&self, tol: f64) -> Vec<[f64; 2]> {
        let mut out: Vec<[f64; 2]> = Vec::new();
        for s in self.segments.iter().filter(|s| s.mode == Mode::Stuck) {
            match out.last_mut() {
                Some(last) if (last[1] - s.start).abs() <= tol => last[1] = s.end,
                _ => out.push([s.start, s.end]),
            }
        }
        out.retain(|iv| iv[1] - iv[0] > tol && iv[0] < self.end - tol);
        out
    }

    /// True when a velocity zero more than `tol` before the end was followed by motion in the
    /// other direction.
    pub fn has_reversal(&self, tol: f64) -> bool {
        self.events
            .iter()
            .any(|e| e.time < self.end - tol && matches!(e.kind, EventKind::VelocityZero { reversal: true, .. }))
    }
}

/// Most events one simulation may have; more means chattering (a stick-slip limit cycle the
/// solver does not handle).
pub const MAX_EVENTS: usize = 500;

/// Most fixed steps one simulation may take (each step is [`crate::propagation::max_step`]
/// long, about a sixth of the fastest vibration period); beyond this the manoeuvre spans too
/// many vibration periods to be solved interactively.
pub const MAX_STEPS: f64 = 200_000.0;

/// Steps a simulation takes before it asks the modes' bounds again after they did not show a
/// stretch free of events ([`Plant::event_free`]).
const BOUND_RETRY: usize = 3;

/// The plant with its precomputed exact step propagators.
#[derive(Debug, Clone)]
pub struct Plant {
    system: System,
    step: f64,
    /// [`max_step`] of the sliding and the stuck flow matrices.
    taylor_steps: (f64, f64),
    phi: DMatrix<f64>,
    gamma_b: DVector<f64>,
    phi_stuck: DMatrix<f64>,
    /// Taylor rows for `v_s` while sliding (`e_q^T A^k`).
    rows_velocity: EventRows,
    /// Taylor rows for the spring and damper force on mass `s` while stuck (`m_s A_q (A^c)^k`).
    rows_force: EventRows,
    /// The modes of the sliding and the stuck flow (undamped chains only).
    modes: Option<(Modes, Modes)>,
    /// [`System::force_gradient`].
    force_gradient: DVector<f64>,
}

impl Plant {
    /// Precomputes `e^{Ah}`, `int_0^h e^{A tau} B dtau` and `e^{A^c h}` for the step `h`.
    pub fn new(system: &System) -> Self {
        let n = system.dim();
        let q = system.velocity_index();
        let taylor_steps = (max_step(system.a()), max_step(system.a_stuck()));
        let step = taylor_steps.0.min(taylor_steps.1);
        let zero = DVector::zeros(n);
        let modes = Modes::sliding(system).zip(Modes::stuck(system));
        let (phi, gamma_b) = exact_step(modes.as_ref().map(|m| &m.0), system.a(), system.b(), step);
        let phi_stuck = exact_step(modes.as_ref().map(|m| &m.1), system.a_stuck(), &zero, step).0;
        let mut eq = DVector::zeros(n);
        eq[q] = 1.0;
        let rows_velocity = EventRows::new(&eq, system.a());
        let rows_force = EventRows::new(&system.force_gradient(), system.a_stuck());
        let force_gradient = system.force_gradient();
        Self { system: system.clone(), step, taylor_steps, phi, gamma_b, phi_stuck, rows_velocity, rows_force, modes, force_gradient }
    }

    /// The modes of a mode's flow matrix, for an undamped chain.
    pub(crate) fn modes_of(&self, mode: Mode) -> Option<&Modes> {
        self.modes.as_ref().map(|(sliding, stuck)| if mode == Mode::Stuck { stuck } else { sliding })
    }

    /// `x <- x(tau)` in a mode under the mode's forcing `f` (see [`Plant::dynamics`]), with
    /// `scratch` as work space: from the modes for an undamped chain, else by the Taylor series
    /// (so `tau` at most [`max_step`] of the mode's matrix).
    pub fn advance(&self, mode: Mode, f: &DVector<f64>, x: &mut DVector<f64>, tau: f64, scratch: &mut TaylorScratch) {
        match self.modes_of(mode) {
            Some(modes) => modes.advance_into(x, f, tau, &mut scratch.out),
            None => taylor_into(self.dynamics_matrix(mode), f, x, tau, scratch),
        }
        std::mem::swap(x, &mut scratch.out);
    }

    /// `(e^{M tau}, int_0^tau e^{M (tau - s)} f ds)` of a mode (eq. (51)) under its forcing
    /// `f`: from the modes for an undamped chain, else by the augmented exponential.
    pub fn augmented(&self, mode: Mode, f: &DVector<f64>, tau: f64) -> (DMatrix<f64>, DVector<f64>) {
        exact_step(self.modes_of(mode), self.dynamics_matrix(mode), f, tau)
    }

    /// The flow of a mode under input `u` with its exact step `step` cached (from the modes
    /// when the chain is undamped): for sampling on a uniform grid.
    pub fn flow(&self, mode: Mode, u: f64, step: f64) -> Flow {
        let (a, f) = self.dynamics(mode, u);
        let (phi, gamma) = self.augmented(mode, &f, step);
        let taylor_step = if mode == Mode::Stuck { self.taylor_steps.1 } else { self.taylor_steps.0 };
        Flow::with_step(a.clone(), f, step, phi, gamma, taylor_step)
    }

    /// The flow matrix of a mode (`A` sliding, `A^c` stuck).
    pub(crate) fn dynamics_matrix(&self, mode: Mode) -> &DMatrix<f64> {
        match mode {
            Mode::Sliding(_) => self.system.a(),
            Mode::Stuck => self.system.a_stuck(),
        }
    }

    /// The transition matrix `e^{M tau}` of a mode's flow matrix (`A` sliding, `A^c` stuck):
    /// in closed form from the modes for an undamped chain ([`Modes`]), else by the matrix
    /// exponential.
    pub fn transition(&self, mode: Mode, tau: f64) -> DMatrix<f64> {
        match self.modes_of(mode) {
            Some(modes) => modes.transition(tau),
            None => expm(&(self.dynamics_matrix(mode) * tau)),
        }
    }

    /// The costate transition of a mode over `tau`, `e^{-M^T tau} = (e^{M (-tau)})^T`.
    pub fn costate_transition(&self, mode: Mode, tau: f64) -> DMatrix<f64> {
        self.transition(mode, -tau).transpose()
    }

    /// `x <- x(tau)` on `flow`, a flow of `mode` ([`Plant::flow`]), for any `tau`: in closed
    /// form from the modes for an undamped chain, else by the flow's own steps (its cached
    /// step, the Taylor series, the augmented exponential).
    pub(crate) fn advance_on(&self, flow: &Flow, mode: Mode, x: &mut DVector<f64>, tau: f64, scratch: &mut TaylorScratch) {
        match self.modes_of(mode) {
            Some(_) => self.advance(mode, flow.f(), x, tau, scratch),
            None => flow.advance_mut(x, tau, scratch),
        }
    }

    /// The system simulated.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// Force on mass `s` from the input, springs and dampers (everything but friction).
    fn applied_force(&self, x: &DVector<f64>, u: f64) -> f64 {
        self.system.coupling_force(x) + u
    }

    /// Margin by which the applied force must exceed `f_c` to break a stuck mass free:
    /// `1e-12 U`. Without it a force that only grazes the friction level (touching `f_c` at its
    /// extremum) would, through rounding, alternate stick and slip at one instant forever.
    fn breakaway_margin(&self) -> f64 {
        1e-12 * self.system.u_max()
    }

    /// The friction mode of a mass at rest under applied force `force` (eq. (45), with the
    /// static friction `f_s` as the level to exceed).
    fn mode_at_rest(&self, force: f64) -> Mode {
        if force.abs() > self.system.static_friction() + self.breakaway_margin() {
            Mode::Sliding(force.signum())
        } else {
            Mode::Stuck
        }
    }

    /// The mode the simulation gives a mass at rest at state `x` under input `u`: stuck while
    /// the applied force stays within the static friction (eq. (45)), else sliding its way.
    pub fn rest_mode(&self, x: &DVector<f64>, u: f64) -> Mode {
        self.mode_at_rest(self.applied_force(x, u))
    }

    /// The flow matrix and forcing of a mode under input `u`.
    pub fn dynamics(&self, mode: Mode, u: f64) -> (&DMatrix<f64>, DVector<f64>) {
        let mut f = DVector::zeros(self.system.dim());
        self.forcing_into(mode, u, &mut f);
        (self.dynamics_matrix(mode), f)
    }

    /// The forcing of [`Plant::dynamics`] written into `f` (no allocation: the simulation sets
    /// it at every segment).
    pub(crate) fn forcing_into(&self, mode: Mode, u: f64, f: &mut DVector<f64>) {
        match mode {
            Mode::Sliding(sigma) => {
                f.as_mut_slice().copy_from_slice(self.system.b().as_slice());
                *f *= u - self.system.friction() * sigma;
            }
            Mode::Stuck => f.fill(0.0),
        }
    }

    /// The next instant after `t` where the simulation's steps must end: `t_stop`, the next
    /// edge of a window of sliding through (while sliding), the next forced stop.
    fn edge_after(&self, t: f64, t_stop: f64, mode: Mode, windows: &[[f64; 2]], stops: &[f64]) -> f64 {
        let mut edge = t_stop;
        if matches!(mode, Mode::Sliding(_)) {
            if let Some(w) = windows.iter().find(|w| t < w[1]) {
                edge = edge.min(if t >= w[0] { w[1] } else { w[0] });
            }
            if let Some(&s) = stops.iter().find(|&&s| s > t) {
                edge = edge.min(s);
            }
        }
        edge
    }

    /// A stretch of more than one step, at most `reach`, over which the modes (an undamped
    /// chain) show that the pushed mass has no event from `x` in `mode` under `u` (forcing
    /// `f`): sliding, its velocity keeps its sign ([`Modes::velocity_positive_for`]); stuck,
    /// the force on it stays within the static friction ([`Modes::force_inside_for`]).
    /// `None` where the bounds do not show it, or there are none.
    fn event_free(&self, mode: Mode, u: f64, f: &DVector<f64>, x: &DVector<f64>, reach: f64) -> Option<f64> {
        if !(reach > self.step) {
            return None;
        }
        let modes = self.modes_of(mode)?;
        let free = match mode {
            Mode::Sliding(sigma) => modes.velocity_positive_for(x, f, self.system.actuated(), sigma, reach),
            Mode::Stuck => {
                let level = self.system.static_friction() + self.breakaway_margin();
                if modes.force_inside_for(x, &self.force_gradient, u, level, reach) { reach } else { 0.0 }
            }
        };
        (free > self.step).then_some(free)
    }

    /// Simulates from rest at the origin under `input` up to `t_end`.
    ///
    /// Returns `Err(Infeasible)` when `t_end` is not finite and positive, the input times are
    /// not increasing, or the motion chatters (more than [`MAX_EVENTS`] events).
    pub fn simulate(&self, input: &Input, t_end: f64) -> Result<Trajectory, SolveError> {
        self.simulate_sliding_after(input, t_end, f64::INFINITY)
    }

    /// [`Plant::simulate`], except that a sliding mass whose velocity reaches zero after
    /// `slide_after` keeps its friction direction (the event is not taken).
    ///
    /// The solver's residual uses this with `slide_after` = the last control switch: at the
    /// optimum the actuated mass comes to rest exactly at `t_f`, so whether that stop is
    /// reached just before or just after `t_f` would otherwise put a kink (a jump in the
    /// derivative) in the final state as a function of the switch times, right at the
    /// solution, and Newton's method would lose its quadratic convergence. Solutions are
    /// always re-checked with the plain simulation.
    pub fn simulate_sliding_after(&self, input: &Input, t_end: f64, slide_after: f64) -> Result<Trajectory, SolveError> {
        self.simulate_sliding_through(input, t_end, slide_after, &[])
    }

    /// [`Plant::simulate_sliding_after`], and a sliding mass also keeps its friction direction
    /// inside each of `windows` (increasing, disjoint `[start, end]`): the grazing stops of
    /// [`crate::graze`] are slid through, so the run is the smooth branch on which `v_s` just
    /// touches zero there.
    pub fn simulate_sliding_through(&self, input: &Input, t_end: f64, slide_after: f64, windows: &[[f64; 2]]) -> Result<Trajectory, SolveError> {
        self.simulate_with(input, t_end, slide_after, windows, &[])
    }

    /// [`Plant::simulate_sliding_through`], and a mass still sliding at one of the instants
    /// `stops` (increasing, clear of the input's switches) is stopped there: `v_s` is set to 0
    /// and the mass takes the mode the forces at rest give it. Used at the tangential stops of
    /// [`crate::graze`] with `f_s > f_c`: where the dip of `v_s` no longer reaches zero, the run
    /// stops at its bottom, the smooth continuation of the runs that do stop.
    pub(crate) fn simulate_with(&self, input: &Input, t_end: f64, slide_after: f64, windows: &[[f64; 2]], stops: &[f64]) -> Result<Trajectory, SolveError> {
        self.run(input, t_end, slide_after, windows, stops, None)
    }

    /// [`Plant::simulate_sliding_after`] of `input`, resumed from `base`, the run of
    /// `base_input` with `base_slide_after` (no windows, no stops): the two inputs agree up to
    /// some control switch, so the runs agree up to it too, and this one starts from `base`'s
    /// state there ([`Checkpoint::find`]; from rest where there is none). The result is bit
    /// for bit that of the plain call: the loop takes the same steps from the same state.
    /// A finite-difference column perturbs one switch, and only the run after the switch
    /// before it has to be simulated again.
    pub fn simulate_sliding_after_resuming(&self, input: &Input, t_end: f64, slide_after: f64, (base_input, base, base_slide_after): (&Input, &Trajectory, f64)) -> Result<Trajectory, SolveError> {
        let resume = Checkpoint::find(input, t_end.min(slide_after).min(base_slide_after), base_input, base);
        self.run(input, t_end, slide_after, &[], &[], resume)
    }

    /// The simulation loop of [`Plant::simulate_with`], from rest or from `resume`.
    fn run(&self, input: &Input, t_end: f64, slide_after: f64, windows: &[[f64; 2]], stops: &[f64], resume: Option<Checkpoint>) -> Result<Trajectory, SolveError> {
        if !(t_end.is_finite() && t_end > 0.0) {
            return Err(SolveError::Infeasible { reason: format!("final time must be positive, got {}", crate::error::human(t_end)) });
        }
        if t_end / self.step > MAX_STEPS {
            return Err(SolveError::Infeasible {
                reason: format!(
                    "the manoeuvre lasts {t_end:.3e}, more than {MAX_STEPS:e} exact steps of {:.3e}: the stiffness is too high for the masses and displacement",
                    self.step
                ),
            });
        }
        if input.levels.len() != input.times.len() + 1
            || input.times.windows(2).any(|w| !(w[0] <= w[1]))
            || input.times.iter().any(|t| !t.is_finite() || *t < 0.0)
        {
            return Err(SolveError::Infeasible { reason: "switch times must be finite, non-negative and ordered".into() });
        }
        let q = self.system.velocity_index();
        let fc = self.system.friction();
        // Room for a switch and an event of the pushed mass per input breakpoint, so that a
        // run's pushes seldom reallocate (Newton simulates several per solve).
        let room = 2 * input.times.len() + 4;
        let Checkpoint { mut t, mut next, mut segments, mut events, mut seg } = resume.unwrap_or_else(|| {
            let x = DVector::zeros(self.system.dim());
            let u = input.levels[0];
            let mode = self.mode_at_rest(self.applied_force(&x, u));
            Checkpoint { t: 0.0, next: 0, segments: Vec::with_capacity(room), events: Vec::with_capacity(room), seg: Segment { start: 0.0, end: 0.0, x0: x, u, mode } }
        });
        let mut x = seg.x0.clone();
        let mut u = seg.u;
        let mut mode = seg.mode;
        let mut steps = TaylorScratch::new(x.len());
        let mut f = DVector::zeros(self.system.dim());
        let mut slid_through: Option<f64> = None;

        macro_rules! event {
            ($kind:expr, $new_mode:expr) => {{
                seg.end = t;
                let new_seg = Segment { start: t, end: t, x0: x.clone(), u, mode: $new_mode };
                segments.push(std::mem::replace(&mut seg, new_seg));
                events.push(Event { time: t, kind: $kind });
                mode = $new_mode;
                if events.len() > MAX_EVENTS {
                    return Err(SolveError::Infeasible {
                        reason: format!("the actuated mass chatters (more than {MAX_EVENTS} stick-slip events)"),
                    });
                }
            }};
        }

        while t < t_end {
            let t_stop = if next < input.times.len() { input.times[next].min(t_end) } else { t_end };
            // Advance in the current mode until t_stop or an event.
            self.forcing_into(mode, u, &mut f);
            let forcing = match mode {
                Mode::Sliding(_) => self.rows_velocity.forcing(&f),
                Mode::Stuck => [0.0; TAYLOR_TERMS + 1],
            };
            let mut retry = 0;
            'advance: while t < t_stop {
                // Where the modes' bounds show a long stretch to be free of events, it is one
                // closed-form step, ending a step short of the next edge (a switch, a window's
                // edge, a forced stop), which the steps below then take as before.
                // (After a stretch they do not show, the next few steps do not ask again: the
                // velocity or force that was too close to its level stays so for a while.)
                if retry == 0 {
                    match self.event_free(mode, u, &f, &x, self.edge_after(t, t_stop, mode, windows, stops) - t - self.step) {
                        Some(free) => {
                            self.advance(mode, &f, &mut x, free, &mut steps);
                            if mode == Mode::Stuck {
                                x[q] = 0.0;
                            }
                            t += free;
                            continue 'advance;
                        }
                        None => retry = BOUND_RETRY,
                    }
                } else {
                    retry -= 1;
                }
                let mut tau_max = (t_stop - t).min(self.step);
                // A step ends at the edges of a window of sliding through.
                let window = windows.iter().find(|w| t < w[1]).filter(|_| matches!(mode, Mode::Sliding(_)));
                let inside = window.is_some_and(|w| t >= w[0]);
                if let Some(w) = window {
                    tau_max = tau_max.min(if inside { w[1] - t } else { w[0] - t });
                }
                let reached_stop = tau_max >= t_stop - t;
                // A forced stop ends the step at its instant.
                let forced = stops.iter().copied().find(|&s| s > t && s < t_stop).filter(|&s| matches!(mode, Mode::Sliding(_)) && s - t <= tau_max);
                if let Some(s) = forced {
                    tau_max = s - t;
                }
                match mode {
                    Mode::Sliding(sigma) => {
                        let mut c = self.rows_velocity.coefficients(&forcing, &x);
                        c.iter_mut().for_each(|ci| *ci *= sigma);
                        let root = if t >= slide_after || inside { None } else { first_descent_root(&c, tau_max.min(slide_after - t)) };
                        if root.is_none() && slid_through.is_none() && t + tau_max > slide_after {
                            // Would the plain simulation stop on this step? (The same search
                            // on the whole step: when it finds nothing either, the two runs
                            // stay identical.)
                            slid_through = first_descent_root(&c, tau_max).map(|r| t + r);
                        }
                        if let Some(tau) = root {
                            self.advance(mode, &f, &mut x, tau, &mut steps);
                            t = if tau >= tau_max && reached_stop { t_stop } else { t + tau };
                            x[q] = 0.0;
                            let force = self.applied_force(&x, u);
                            let new_mode = self.mode_at_rest(force);
                            let kind = EventKind::VelocityZero {
                                reversal: new_mode == Mode::Sliding(-sigma),
                                sticks: new_mode == Mode::Stuck,
                            };
                            event!(kind, new_mode);
                            break 'advance;
                        }
                        if let Some(s) = forced {
                            self.advance(mode, &f, &mut x, tau_max, &mut steps);
                            t = s;
                            x[q] = 0.0;
                            let new_mode = self.mode_at_rest(self.applied_force(&x, u));
                            event!(EventKind::VelocityZero { reversal: new_mode == Mode::Sliding(-sigma), sticks: new_mode == Mode::Stuck }, new_mode);
                            break 'advance;
                        }
                        if tau_max == self.step {
                            affine(&mut steps.out, &self.phi, &x, u - fc * sigma, &self.gamma_b);
                            std::mem::swap(&mut x, &mut steps.out);
                        } else {
                            self.advance(mode, &f, &mut x, tau_max, &mut steps);
                        }
                    }
                    Mode::Stuck => {
                        let c = self.rows_force.coefficients(&forcing, &x);
                        // fs - (F) > 0 while below the upper level; F + fs > 0 above the lower.
                        let mut upper = c;
                        upper.iter_mut().for_each(|ci| *ci = -*ci);
                        let level = self.system.static_friction() + self.breakaway_margin();
                        upper[0] += level - u;
                        let mut lower = c;
                        lower[0] += level + u;
                        let up = first_descent_root(&upper, tau_max);
                        let down = first_descent_root(&lower, tau_max);
                        let hit = match (up, down) {
                            (Some(a), Some(b)) => Some(if a <= b { (a, 1.0) } else { (b, -1.0) }),
                            (Some(a), None) => Some((a, 1.0)),
                            (None, Some(b)) => Some((b, -1.0)),
                            (None, None) => None,
                        };
                        if let Some((tau, sign)) = hit {
                            self.advance(mode, &f, &mut x, tau, &mut steps);
                            t = if tau >= tau_max && reached_stop { t_stop } else { t + tau };
                            x[q] = 0.0;
                            event!(EventKind::Breakaway { by_switch: false }, Mode::Sliding(sign));
                            break 'advance;
                        }
                        if tau_max == self.step {
                            gemv(&mut steps.out, &self.phi_stuck, &x, 0.0);
                            std::mem::swap(&mut x, &mut steps.out);
                        } else {
                            self.advance(mode, &f, &mut x, tau_max, &mut steps);
                        }
                        x[q] = 0.0;
                    }
                }
                t = if reached_stop { t_stop } else { t + tau_max };
            }
            if t >= t_end {
                break;
            }
            if next < input.times.len() && t >= input.times[next] {
                // Apply every breakpoint at this instant (coincident switches cancel out).
                while next < input.times.len() && input.times[next] <= t {
                    next += 1;
                }
                u = input.levels[next];
                if u != seg.u {
                    let was_stuck = mode == Mode::Stuck;
                    // A mass at rest (stuck, or sliding with `v_s` exactly zero: at the start,
                    // or stopped right at this switch) takes the mode the new input gives it.
                    // Keeping a sliding direction the new input opposes would only end in a
                    // velocity zero a rounding error later, with `sigma v_s < 0` before it.
                    let at_rest = was_stuck || x[q] == 0.0;
                    let new_mode = if at_rest { self.mode_at_rest(self.applied_force(&x, u)) } else { mode };
                    event!(EventKind::ControlSwitch, new_mode);
                    if was_stuck && new_mode != Mode::Stuck {
                        events.push(Event { time: t, kind: EventKind::Breakaway { by_switch: true } });
                    }
                }
            }
        }
        seg.end = t;
        segments.push(seg);
        Ok(Trajectory { segments, events, final_state: x, end: t, slid_through, grazes: Vec::new() })
    }
}

/// The state of [`Plant::simulate_with`]'s loop right after a control switch, where a run
/// can be resumed: the instant, the index of the next input breakpoint, the segments and
/// events so far and the segment the switch began (its `x0`, `u` and `mode` are the loop's).
struct Checkpoint {
    t: f64,
    next: usize,
    segments: Vec<Segment>,
    events: Vec<Event>,
    seg: Segment,
}

impl Checkpoint {
    /// The latest control switch of `base` (the run of `base_input`, no windows, no stops)
    /// before `limit` where a run of `input` would be in the same state: the inputs have the
    /// same breakpoints and levels up to and including it and none other at its instant, so
    /// the two runs took the same steps up to it. (`limit` is at most both runs' end and both
    /// `slide_after`: before these the loop does not look at them.)
    fn find(input: &Input, limit: f64, base_input: &Input, base: &Trajectory) -> Option<Self> {
        let common = input.times.iter().zip(&base_input.times).take_while(|(a, b)| a == b).count();
        let same_level = |j: usize| input.levels.get(j).is_some_and(|l| base_input.levels.get(j) == Some(l));
        // the index after each of the shared breakpoints, latest first
        let next = (1..=common).rev().find(|&next| {
            let t = input.times[next - 1];
            t < limit
                && (0..=next).all(same_level)
                && input.times.get(next).map_or(true, |&s| s > t)
                && base_input.times.get(next).map_or(true, |&s| s > t)
        })?;
        let t = input.times[next - 1];
        // The switch's event, and the segments pushed up to it (one per event but the
        // breakaways by a switch, which share the switch's segment).
        let mut pushed = 0;
        for (i, e) in base.events.iter().enumerate() {
            if e.time > t {
                break;
            }
            if !matches!(e.kind, EventKind::Breakaway { by_switch: true }) {
                pushed += 1;
            }
            if e.kind == EventKind::ControlSwitch && e.time == t {
                let seg = base.segments.get(pushed)?.clone();
                if seg.start != t || seg.u != input.levels[next] {
                    return None;
                }
                let breakaway = base.events.get(i + 1).is_some_and(|b| b.time == t && b.kind == EventKind::Breakaway { by_switch: true });
                let (mut segments, mut events) = (base.segments.clone(), base.events.clone());
                segments.truncate(pushed);
                events.truncate(i + 1 + usize::from(breakaway));
                return Some(Self { t, next, segments, events, seg });
            }
        }
        None
    }
}

/// `(e^{M tau}, int_0^tau e^{M (tau - s)} f ds)` for the flow matrix `a` with forcing `f`:
/// from `modes` (the modes of `a`) when given, else by the augmented exponential.
fn exact_step(modes: Option<&Modes>, a: &DMatrix<f64>, f: &DVector<f64>, tau: f64) -> (DMatrix<f64>, DVector<f64>) {
    match modes {
        Some(modes) => (modes.transition(tau), modes.forced(f, tau)),
        None => augmented_exp(a, f, tau),
    }
}

/// Exact state at time `t` of a simulated trajectory.
pub fn state_at(plant: &Plant, traj: &Trajectory, t: f64) -> DVector<f64> {
    let i = traj.segments.partition_point(|s| s.end < t).min(traj.segments.len() - 1);
    let seg = &traj.segments[i];
    let f = plant.dynamics(seg.mode, seg.u).1;
    let (phi, gamma) = plant.augmented(seg.mode, &f, (t - seg.start).max(0.0));
    phi * &seg.x0 + gamma
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::SystemParams;

    fn benchmark_switches() -> (Vec<f64>, f64) {
        // eq. (35): control switches and final time of the paper's solution at d = 1.
        (vec![1.8164, 3.1498, 4.4047], 5.2298)
    }

    #[test]
    fn paper_input_reproduces_paper_velocity_zeros() {
        // Driving the plant with the paper's (4-decimal) switch times gives velocity zeros
        // near eq. (35)'s 2.1177 and 3.5918, reversal, no sticking, and a final state near
        // [1, 1, 0, 0].
        let plant = Plant::new(&System::benchmark());
        let (sw, tf) = benchmark_switches();
        let traj = plant.simulate(&Input::bang_bang(1.0, &sw), tf).unwrap();
        let zeros = traj.velocity_zeros(1e-9);
        assert_eq!(zeros.len(), 2, "{zeros:?}");
        assert!((zeros[0] - 2.1177).abs() < 2e-3 && (zeros[1] - 3.5918).abs() < 2e-3, "{zeros:?}");
        assert!(traj.has_reversal(1e-9));
        assert!(traj.stuck_intervals(1e-9).is_empty());
        let xf = &traj.final_state;
        assert!((xf[0] - 1.0).abs() < 1e-2 && (xf[1] - 1.0).abs() < 1e-2 && xf[2].abs() < 1e-2, "{xf}");
    }

    #[test]
    fn single_mass_like_stops_and_sticks() {
        // Stiff, light second mass: mass 1 sliding under u = -U with friction. Velocity reaches
        // zero when the mass decelerates, then the input U = 1 > fc reverses it.
        let plant = Plant::new(&System::benchmark());
        let traj = plant.simulate(&Input::bang_bang(1.0, &[1.0]), 3.0).unwrap();
        assert!(traj.velocity_zeros(1e-9).len() >= 1);
        // v1 is exactly zero at each velocity-zero event
        for e in &traj.events {
            if let EventKind::VelocityZero { .. } = e.kind {
                assert_eq!(traj.event_state(e)[2], 0.0);
            }
        }
    }

    #[test]
    fn event_times_are_exact_against_closed_form() {
        // With k tiny the plant is one mass m1 = 1 under u - fc: from rest, u = +1 up to t1,
        // then u = -1: v(t) = 0.6 t1 - 1.4 (t - t1), zero at t1 + 0.6 t1 / 1.4; then the
        // force -1 exceeds fc so it reverses.
        let sys = System::new(SystemParams { stiffness: vec![1e-6], ..Default::default() }).unwrap();
        let plant = Plant::new(&sys);
        let t1 = 1.0;
        let traj = plant.simulate(&Input::bang_bang(1.0, &[t1]), 2.5).unwrap();
        let z = traj.velocity_zeros(1e-12)[0];
        let expect = t1 + 0.6 * t1 / 1.4;
        assert!((z - expect).abs() < 1e-6, "{z} vs {expect}"); // 1e-6: the spring is not zero
        assert!(traj.has_reversal(1e-9));
    }

    #[test]
    fn stiction_holds_when_force_is_below_friction() {
        // u = -U decelerates the mass; with U = 1 and fc = 0.9 and a soft spring, at the
        // velocity zero the applied force is about -1, above fc: reversal. With input off
        // (level 0) after the stop, the mass sticks and stays.
        let sys = System::new(SystemParams { friction: 0.5, stiffness: vec![1e-3], ..Default::default() }).unwrap();
        let plant = Plant::new(&sys);
        let input = Input { times: vec![1.0], levels: vec![1.0, 0.0] };
        let traj = plant.simulate(&input, 5.0).unwrap();
        let stuck = traj.stuck_intervals(1e-9);
        assert_eq!(stuck.len(), 1, "{:?}", traj.events);
        // sliding after t = 1 under -fc: v = 0.5 - 0.5 (t - 1) = 0 at t = 2 (to the spring's 1e-3)
        assert!((stuck[0][0] - 2.0).abs() < 1e-2, "{stuck:?}");
        assert!((traj.final_state[0] - traj.event_state(traj.events.last().unwrap())[0]).abs() < 1e-12);
    }

    #[test]
    fn static_friction_holds_a_mass_that_sliding_friction_would_let_go() {
        // One mass m1 = 1 (the spring is 1e-6): u = +1 to t = 1, then u = -0.5. Sliding
        // against f_c = 0.4, v = 0.6 - 0.9 (t - 1) reaches zero at t = 1 + 2/3. The applied
        // force there is -0.5: above f_c (with f_s = f_c it reverses) but within f_s = 0.6,
        // so it sticks and stays stuck to the end.
        let input = Input { times: vec![1.0], levels: vec![1.0, -0.5] };
        let params = SystemParams { stiffness: vec![1e-6], ..Default::default() };
        let kinetic = Plant::new(&System::new(params.clone()).unwrap()).simulate(&input, 3.0).unwrap();
        assert!(kinetic.has_reversal(1e-9));
        let held = Plant::new(&System::new(SystemParams { static_friction: Some(0.6), ..params }).unwrap()).simulate(&input, 3.0).unwrap();
        assert!(!held.has_reversal(1e-9));
        let stuck = held.stuck_intervals(1e-9);
        assert_eq!(stuck.len(), 1, "{:?}", held.events);
        assert!((stuck[0][0] - (1.0 + 2.0 / 3.0)).abs() < 1e-5 && stuck[0][1] == 3.0, "{stuck:?}"); // 1e-5: the spring
    }

    #[test]
    fn a_mass_at_rest_breaks_away_only_when_the_force_exceeds_static_friction() {
        // From rest, u = +1 with f_s = 0.95 > f_c = 0.4: 1 > f_s, so the mass breaks away at
        // once; but with u = +0.9 it stays stuck (0.9 < f_s) until the input is raised.
        let sys = System::new(SystemParams { static_friction: Some(0.95), ..Default::default() }).unwrap();
        let plant = Plant::new(&sys);
        let moving = plant.simulate(&Input { times: vec![], levels: vec![1.0] }, 1.0).unwrap();
        assert!(moving.stuck_intervals(1e-12).is_empty());
        let held = plant.simulate(&Input { times: vec![0.5], levels: vec![0.9, 1.0] }, 1.0).unwrap();
        assert_eq!(held.stuck_intervals(1e-12), vec![[0.0, 0.5]]);
        assert!(held.events.iter().any(|e| e.kind == EventKind::Breakaway { by_switch: true } && e.time == 0.5));
        // Then the net force F = 1 - f_c = 0.6 on m1 from rest with relaxed springs: in modal
        // form v1(tau) = F tau / (m1 + m2) + F (1/m1 - 1/(m1 + m2)) sin(w tau) / w,
        // w = sqrt(k (1/m1 + 1/m2)) = sqrt(1.5), at tau = 0.5.
        let w = 1.5f64.sqrt();
        let v1 = 0.6 * 0.5 / 3.0 + 0.6 * (1.0 - 1.0 / 3.0) * (w * 0.5).sin() / w;
        assert!((held.final_state[2] - v1).abs() < 1e-12, "{} vs {v1}", held.final_state[2]);
    }

    #[test]
    fn a_switch_at_rest_sets_the_direction_from_the_new_input() {
        // Switching to -U at t = 0, while the mass is still at rest: it slides backwards from
        // the start, with no velocity zero (the +U level never acted).
        let plant = Plant::new(&System::benchmark());
        let traj = plant.simulate(&Input::bang_bang(1.0, &[0.0]), 1.0).unwrap();
        assert!(traj.events.iter().all(|e| e.kind == EventKind::ControlSwitch), "{:?}", traj.events);
        assert!(traj.segments.iter().filter(|s| s.end > s.start).all(|s| s.mode == Mode::Sliding(-1.0)));
        assert!(traj.final_state[2] < 0.0);
    }

    #[test]
    fn state_at_matches_final_state() {
        let plant = Plant::new(&System::benchmark());
        let (sw, tf) = benchmark_switches();
        let traj = plant.simulate(&Input::bang_bang(1.0, &sw), tf).unwrap();
        assert!((state_at(&plant, &traj, tf) - &traj.final_state).amax() < 1e-12);
    }

    #[test]
    fn a_run_that_slides_through_no_stop_is_the_plain_run() {
        // Sliding after 2.5 under u = -U from the first switch at 1.0: the stop of the
        // closed-form check above (t1 + 0.6 t1 / 1.4 = 1.43) comes before the window and is
        // taken; the reversal that follows runs to the end without another zero.
        let sys = System::new(SystemParams { friction: 0.4, stiffness: vec![1e-6], ..Default::default() }).unwrap();
        let plant = Plant::new(&sys);
        let input = Input::bang_bang(1.0, &[1.0]);
        let plain = plant.simulate(&input, 3.0).unwrap();
        let windowed = plant.simulate_sliding_after(&input, 3.0, 2.5).unwrap();
        assert_eq!(windowed.slid_through, None);
        assert_eq!(windowed, plain);
        // A window that covers the stop slides through it, and says where it was.
        let through = plant.simulate_sliding_after(&input, 3.0, 1.2).unwrap();
        let stop = plain.velocity_zeros(1e-12)[0];
        assert!((through.slid_through.unwrap() - stop).abs() < 1e-12, "{:?} vs {stop}", through.slid_through);
        assert!(through.velocity_zeros(1e-12).is_empty());
    }

    #[test]
    fn a_run_resumed_at_a_shared_switch_is_the_plain_run_bit_for_bit() {
        // Seeded random bang-bang profiles on four plants (the benchmark; stick-slip at high
        // friction; static above sliding friction; damped, stepped by the Taylor series), each
        // switch and t_f perturbed in turn as a finite-difference column does: the run resumed
        // from the profile's own run equals the plain one, and resumes from the switch before
        // the perturbed one wherever that switch came before the end.
        let plants = [
            SystemParams::default(),
            SystemParams { friction: 0.8, stiffness: vec![3.0], ..Default::default() },
            SystemParams { friction: 0.5, static_friction: Some(0.9), ..Default::default() },
            SystemParams { damping: vec![0.3], ..Default::default() },
        ]
        .map(|p| Plant::new(&System::new(p).unwrap()));
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut resumed, mut at_breakaway) = (0, 0);
        for plant in &plants {
            for _ in 0..40 {
                let n = if uniform() < 0.5 { 3 } else { 5 };
                let mut theta: Vec<f64> = (0..=n).map(|_| 0.2 + 8.0 * uniform()).collect();
                theta.sort_by(f64::total_cmp);
                let run = |th: &[f64]| plant.simulate_sliding_after(&Input::bang_bang(1.0, &th[..n]), th[n], th[n] * (1.0 - 1e-4));
                let base_input = Input::bang_bang(1.0, &theta[..n]);
                let Ok(base) = run(&theta) else { continue };
                for k in 0..=n {
                    let mut p = theta.clone();
                    p[k] += 1e-7 * p[k];
                    let input = Input::bang_bang(1.0, &p[..n]);
                    let slide_after = p[n] * (1.0 - 1e-4);
                    let plain = run(&p);
                    let base_slide_after = theta[n] * (1.0 - 1e-4);
                    let again = plant.simulate_sliding_after_resuming(&input, p[n], slide_after, (&base_input, &base, base_slide_after));
                    assert_eq!(again, plain, "switch {k} of {theta:?}");
                    // (the checkpoint that call resumed from)
                    if let Some(c) = Checkpoint::find(&input, p[n].min(slide_after).min(base_slide_after), &base_input, &base) {
                        assert_eq!(c.t, theta[k - 1], "resumed from the switch before the perturbed one");
                        resumed += 1;
                        at_breakaway += usize::from(c.events.last().is_some_and(|e| e.kind == EventKind::Breakaway { by_switch: true }));
                    }
                }
            }
        }
        assert!(resumed > 400 && at_breakaway > 5, "{resumed} resumed runs, {at_breakaway} at a breakaway by a switch");
    }

    #[test]
    fn rejects_unordered_switches() {
        let plant = Plant::new(&System::benchmark());
        assert!(plant.simulate(&Input::bang_bang(1.0, &[2.0, 1.0]), 3.0).is_err());
        assert!(plant.simulate(&Input::bang_bang(1.0, &[1.0]), f64::NAN).is_err());
    }
}
