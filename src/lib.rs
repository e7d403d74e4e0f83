//! # frictopt
//!
//! Time-optimal rest-to-rest manoeuvres of mass-spring chains whose actuated mass suffers
//! Coulomb friction and stiction, after Kim, Kased and Singh, "Time-optimal control of flexible
//! systems subject to friction", *Optimal Control Applications and Methods* 29 (2008) 257-277.
//! Equation numbers in the docs are the paper's.
//!
//! The friction force `-f_c sign(v_s)` is folded into a net input `u - f_c sign(v_s)` (eq. (7)),
//! which makes the plant linear once the zero-velocity instants are known. This crate finds the
//! actual bang-bang switch times and the final time by Newton's method on the exact,
//! event-driven simulation of the nonlinear plant (which discovers velocity reversals and
//! stuck intervals by itself), reports the net input as a time-delay filter (eq. (9)), and
//! certifies optimality with Pontryagin's principle (sections 5 and 7).
//!
//! ```
//! use frictopt::{solve, System, Region};
//! let sol = solve(&System::benchmark(), 1.0, None).unwrap();
//! assert!((sol.final_time - 5.2298).abs() < 1e-4); // eq. (35)
//! assert_eq!(sol.region, Region::I);
//! ```

#[cfg(test)]
extern crate self as frictopt; // for tests/common, shared with the crate's own tests
#[cfg(not(target_arch = "wasm32"))]
pub mod batch;
pub mod certificate;
pub mod costate;
pub mod csv;
pub mod error;
pub mod filter;
pub mod frictionless;
pub mod graze;
pub mod ignored;
pub mod modal;
pub mod model;
pub mod needle;
pub mod newton;
mod parallel;
pub mod plot;
pub mod problem;
pub mod profile;
pub mod propagation;
pub mod reachable;
pub mod robust;
pub mod robustness;
pub mod sensitivity;
pub mod series;
pub mod simulation;
pub mod solution;
pub mod solver;
pub mod structure;
pub mod sweep;
#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{ParameterError, SolveError};
pub use filter::transfer_function;
pub use ignored::friction_ignored;
pub use model::{validate_displacement, Bound, Limits, System, SystemParams, MAX_DISPLACEMENT, MAX_MASSES, MIN_DISPLACEMENT};
pub use series::{sample, sample_ignored};
pub use problem::Problem;
pub use profile::Profile;
pub use robust::{solve_robust, Robust, RobustReport};
pub use robustness::{robustness, Robustness, RobustnessCurve, RobustnessPoint, Uncertain};
pub use solution::{
    Candidate, Certificate, Origin, FrictionIgnored, IgnoredSeries, NetInput, NetSegment, NetSegmentKind, Region, RegionBoundary,
    Sampled, Solution, Sweep, SweepPoint, TimeSeries,
};
pub use solver::{solve, solve_sampled, solve_sampled_with, solve_with, Effort};
pub use sweep::sweep;
