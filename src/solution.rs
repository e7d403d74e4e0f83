//! What a solve returns: named, serialisable results (no tuples), in the paper's words.
//!
//! Every type here is plain data (`Serialize + Deserialize`), so a [`Solution`] can cross the
//! wasm boundary, be written as JSON by the CLI, and come back as a warm start.

use serde::{Deserialize, Serialize};

/// The paper's classification of the friction structure (section 7, Figure 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub enum Region {
    /// The actuated mass reverses its velocity; no stuck interval.
    #[default]
    I,
    /// Velocity reversal and a stuck interval.
    II,
    /// A stuck interval without reversal.
    III,
    /// The actuated mass's velocity stays positive throughout (friction-biased bang-bang).
    IV,
}

impl Region {
    /// `"I"`, `"II"`, `"III"` or `"IV"`.
    pub fn name(self) -> &'static str {
        match self {
            Region::I => "I",
            Region::II => "II",
            Region::III => "III",
            Region::IV => "IV",
        }
    }
}

impl std::fmt::Display for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What the net input does on one segment between its discontinuities.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum NetSegmentKind {
    /// Constant `u - f_c sign(v_s)`.
    Constant { value: f64 },
    /// The actuated mass is stuck: the net input is the spring-cancelling input of eq. (48),
    /// `-m_s (A x)_{p+s}`, which varies with the other masses' motion.
    SpringCancelling,
}

/// One segment of the net input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NetSegment {
    pub start: f64,
    pub end: f64,
    #[serde(flatten)]
    pub kind: NetSegmentKind,
}

/// The net (linearising) input of eq. (7) as a time-delay filter (eq. (9)): a unit step
/// through `G(s) = sum_j amplitudes[j] exp(-s delays[j])` gives the net input. Where a stuck
/// interval makes one segment spring-cancelling, the amplitudes are the jumps at the
/// segment's ends and `segments` says which segment is state-dependent.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NetInput {
    pub amplitudes: Vec<f64>,
    pub delays: Vec<f64>,
    pub segments: Vec<NetSegment>,
}

/// The optimality certificate of sections 5 and 7 (Pontryagin's principle with interior-point
/// constraints at the zero-velocity instants).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// The verdict: the switching function is consistent with the input and `|H|` stays
    /// below [`crate::certificate::HAMILTONIAN_TOLERANCE`] (`1e-6` on the run split at a
    /// grazing stop, whose equations are solved less tightly); with more than `2p - 1` switches
    /// the solver also requires a local minimum of `t_f` among the profiles with as many
    /// switches that reach the target (a saddle passes Pontryagin's conditions; the note then
    /// says so). Pontryagin's conditions are necessary, not sufficient: the solver compares
    /// every certified extremal it finds and returns the fastest.
    pub certified: bool,
    /// True when the switching function `B^T lambda` changes sign at, and only at, the control
    /// switches, with `u = -U sign(B^T lambda)` elsewhere (stuck intervals excepted), checked
    /// on exact polynomial steps of every arc (independent of any plot's sampling).
    pub switching_function_ok: bool,
    /// Largest `|H|` at the ends of the arcs (`H` is constant on each arc; it should be 0 up to
    /// rounding).
    pub max_abs_hamiltonian: f64,
    /// `lambda(0)` from the null space of eq. (25)/(43)/(63), scaled so that `H(0) = 0` (walked
    /// back from `final_costate`, which is what the checks and the series start from).
    pub initial_costate: Vec<f64>,
    /// `lambda(t_f)`, the null vector's costate part ([`crate::costate`] anchors the costate at
    /// the final time: walked forwards from `lambda(0)` a damped mode's component is lost to
    /// rounding). A robust certificate's is that of the doubled system (`4p` values,
    /// [`crate::robust::augmented_certificate`]), or empty with friction.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub final_costate: Vec<f64>,
    /// Free jumps `nu` of the costate of `v_s` at the start of each stuck interval (eq. (59):
    /// `lambda_{p+s}(T^-) = 0` and a finite jump of undetermined size).
    pub stuck_jumps: Vec<f64>,
    /// Windows around the grazing stops ([`crate::graze`]) of a certificate passed on the
    /// branch that slides through them (the velocity of the pushed mass touches zero at the
    /// minimum inside each), or with static friction above sliding around the tangential stop
    /// (the mass comes to rest there with no deceleration and sticks); their free jumps are in
    /// `stuck_jumps`, in the order of time with the stuck starts. Empty for an ordinary
    /// certificate.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grazes: Vec<[f64; 2]>,
    /// Why the check failed, if it did.
    pub note: Option<String>,
}

/// The frictionless time-optimal solution applied to the plant with friction (Figure 5, top).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FrictionIgnored {
    /// Final time of the frictionless optimum.
    pub final_time: f64,
    /// Its control switches.
    pub control_switches: Vec<f64>,
    /// Largest `|x_i(t_f) - d|` when it drives the plant with friction.
    pub position_error: f64,
    /// Amplitude of the vibration left after `t_f` (largest deviation of any mass from its
    /// mean position over one slowest period after `t_f`, input off).
    pub residual_vibration: f64,
}

/// Which start led the solver to a candidate extremal (several coexist; the fastest certified
/// one wins). A warm start keeps the origin of each extremal it tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// The friction-biased profile without reversal: with `v_s > 0` throughout the plant is
    /// linear with the constant bias `-f_c`, solved like the frictionless problem.
    FrictionBiased,
    /// Newton on the plant with friction straight from the frictionless optimum.
    FrictionlessStart,
    /// Continuation in `f_c` from the frictionless optimum (`f_c = 0`).
    #[default]
    FrictionContinuation,
    /// A pair of switches inserted into an extremal whose certificate failed, where its
    /// switching function had the wrong sign, then Newton on the final state and the extra
    /// Pontryagin conditions (more than `2p - 1` switches).
    SwitchPairInserted,
    /// Continuation in `f_c` from the answer at a third of the friction (warm-started solves
    /// at rising friction), when nothing else was certified.
    FromLowerFriction,
    /// Tracked by Newton from the answers at displacements 1% either side (solved cold), where
    /// nothing was certified at this one after the other starts.
    FromNearbyDisplacement,
    /// Newton from an extremal with one switch moved by 0.1-0.3%, where a stop of the pushed
    /// mass is near the static friction threshold (`f_s > f_c`) and another branch may begin.
    AcrossStaticThreshold,
    /// A robust solve ([`crate::robust`]): Newton from the plain time-optimal profile with a
    /// pulse pair inserted, where the continuation in friction stalls.
    PlainWithPulsePair,
    /// A descent on `t_f` that crosses its kinks (a compass search on the profiles that reach
    /// the target), from the fastest candidate when nothing else was certified (thorough
    /// solves): a faster profile, polished into an extremal by Newton where one is there, else
    /// the feasible profile where the descent stopped (not certified).
    KinkDescent,
    /// Newton on the plant with friction straight from the rigid-body bang-bang with the
    /// vibration-cancelling pulse pairs in its braking arc, where the pushed mass reverses or
    /// sticks on that start ([`crate::frictionless::braking_pulse_seeds`]).
    BrakingPulses,
    /// The descent of [`Origin::KinkDescent`] from a certified extremal whose pushed mass
    /// reverses or sticks, through a wide pulse of the opposite input at the deepest interior
    /// dip of its switching function (thorough solves): another extremal, faster, where one is.
    DipDescent,
    /// A robust solve ([`crate::robust`]): Newton from seeded random profiles, the last resort
    /// where no other start reaches the robust conditions (thorough solves).
    RandomStarts,
}

/// Another extremal the solver found for the same problem (kept so that a warm start can track
/// every branch, and so that a user can see what the answer was compared with).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub origin: Origin,
    pub final_time: f64,
    pub control_switches: Vec<f64>,
    /// `Some(verdict)` when its certificate was checked (candidates slower than the first
    /// certified one are not).
    pub certified: Option<bool>,
}

/// A time-optimal rest-to-rest solution, checked by the exact simulation.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// The displacement `d` this solves for.
    pub displacement: f64,
    /// Minimum time `t_f`.
    pub final_time: f64,
    /// Times where the actual input `u` changes sign (it starts at `+U`).
    pub control_switches: Vec<f64>,
    /// Interior instants where `v_s` reaches zero while sliding (excluding 0 and `t_f`).
    pub velocity_zeros: Vec<f64>,
    /// Intervals `[start, end]` where the actuated mass is stuck.
    pub stuck_intervals: Vec<[f64; 2]>,
    /// The paper's region of the friction structure.
    pub region: Region,
    /// The net input as a time-delay filter.
    pub net_input: NetInput,
    /// Largest final-state error `|x(t_f) - x_f|` of the exact simulation.
    pub residual: f64,
    /// Pontryagin check.
    pub certificate: Certificate,
    /// The frictionless optimum and what it does to the plant with friction.
    pub frictionless: FrictionIgnored,
    /// Newton iterations this solve took (all candidates and continuation steps together).
    pub iterations: usize,
    /// Which start found this extremal.
    #[serde(default)]
    pub origin: Origin,
    /// Every distinct extremal found (this one included), fastest first.
    #[serde(default)]
    pub candidates: Vec<Candidate>,
    /// The solver's last Jacobian of the final state with respect to `[switches, t_f]`
    /// (column-major), kept in memory so that a warm start can skip its first evaluation.
    /// Not serialised.
    #[serde(skip)]
    pub jacobian: Option<Vec<f64>>,
    /// For a robust profile ([`crate::robust`]): the price in `t_f` and how robust it is;
    /// `None` for the plain time-optimal answer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::robust::RobustReport>,
}

impl Solution {
    /// The bang-bang profile of this solution (it starts at `+U`).
    pub fn profile(&self) -> crate::Profile {
        crate::Profile { initial_sign: 1.0, switches: self.control_switches.clone(), final_time: self.final_time }
    }
}

/// Sampled time series of a solution on a uniform grid (plus the event instants).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeSeries {
    pub time: Vec<f64>,
    /// Actual input `u(t)`.
    pub input: Vec<f64>,
    /// Net input `u - f_c sign(v_s)` (spring-cancelling when stuck).
    pub net_input: Vec<f64>,
    /// Switching function `B^T lambda(t)`.
    pub switching_function: Vec<f64>,
    /// Hamiltonian `H(t)`.
    pub hamiltonian: Vec<f64>,
    /// `positions[i][k]`: position of mass `i + 1` at `time[k]`.
    pub positions: Vec<Vec<f64>>,
    /// `velocities[i][k]`: velocity of mass `i + 1` at `time[k]`.
    pub velocities: Vec<Vec<f64>>,
}

/// The friction-ignored run sampled in time (Figure 5 top), continued past `t_f` with the
/// input off so the residual vibration shows.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct IgnoredSeries {
    pub time: Vec<f64>,
    pub input: Vec<f64>,
    pub positions: Vec<Vec<f64>>,
    pub velocities: Vec<Vec<f64>>,
    /// The frictionless optimum's final time (the input is off after it).
    pub final_time: f64,
}

/// A solution with its sampled time series (see [`crate::solver::solve_sampled`]).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Sampled {
    pub solution: Solution,
    pub series: TimeSeries,
    pub ignored: IgnoredSeries,
}

/// One displacement of a sweep (a column of Figure 10).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    pub displacement: f64,
    pub final_time: f64,
    pub region: Region,
    pub control_switches: Vec<f64>,
    pub velocity_zeros: Vec<f64>,
    pub stuck_intervals: Vec<[f64; 2]>,
}

/// Where the region changes along a sweep, located by bisection on `d`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RegionBoundary {
    pub displacement: f64,
    pub from: Region,
    pub to: Region,
}

/// Switch times, velocity zeros, final time and region against displacement (Figure 10).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    pub points: Vec<SweepPoint>,
    pub boundaries: Vec<RegionBoundary>,
    /// Displacements where no solution was found (the sweep goes on past them).
    pub failures: Vec<f64>,
}
