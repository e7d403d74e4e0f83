//! The plant: a chain of `p` masses joined by springs and dampers, one bounded input and
//! Coulomb friction on the same mass (eq. (1), (2)).
//!
//! State ordering is the paper's: `x = [x_1 .. x_p, v_1 .. v_p]`.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{human, ParameterError};

/// Largest number of masses the solver accepts. The solver's cost grows with `p`, and the
/// time-optimal structure it assumes (`2p - 1` control switches) is only checked up to here.
pub const MAX_MASSES: usize = 6;

/// Largest displacement accepted, in the length unit of the model.
pub const MAX_DISPLACEMENT: f64 = 1.0e4;

/// Smallest displacement accepted.
pub const MIN_DISPLACEMENT: f64 = 1.0e-6;

/// Smallest and largest accepted mass, stiffness and input bound (the model is otherwise
/// scale-free; outside this range the conditioning of the matrix exponentials degrades).
const MAGNITUDE_RANGE: (f64, f64) = (1.0e-6, 1.0e6);

/// The parameters a user gives, as the CLI and the page name them. All lengths, masses and
/// forces in consistent units (the paper uses none: `m = 1, 2`, `k = 1`, `U = 1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SystemParams {
    /// Masses `m_1 .. m_p` (`p >= 2`).
    pub masses: Vec<f64>,
    /// Spring stiffnesses, one per spring: spring `i` joins mass `i` and mass `i + 1`.
    pub stiffness: Vec<f64>,
    /// Damper coefficients, one per spring (empty means undamped).
    pub damping: Vec<f64>,
    /// The mass (1-based, as in the paper's `s`) that carries the input and the friction.
    pub actuated: usize,
    /// Coulomb (sliding) friction force `f_c` on the actuated mass (`0 <= f_c < U`).
    pub friction: f64,
    /// Static friction `f_s`: a mass at rest stays stuck while the other forces on it stay
    /// within `f_s`, and breaks away (then slides against `f_c`) when they exceed it
    /// (`f_c <= f_s < U`). `None` is `f_s = f_c`, the paper's model (eq. (45)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_friction: Option<f64>,
    /// Input bound `U`: `|u| <= U`.
    pub u_max: f64,
}

impl Default for SystemParams {
    /// The paper's benchmark, eq. (26): `m = (1, 2)`, `k = 1`, `U = 1`, `f_c = 0.4`, mass 1.
    fn default() -> Self {
        Self {
            masses: vec![1.0, 2.0],
            stiffness: vec![1.0],
            damping: vec![],
            actuated: 1,
            friction: 0.4,
            static_friction: None,
            u_max: 1.0,
        }
    }
}

/// A validated plant with its matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    params: SystemParams,
    damping: Vec<f64>,
    a: DMatrix<f64>,
    b: DVector<f64>,
    a_stuck: DMatrix<f64>,
    /// [`System::flexible_frequencies`], computed once (a solve asks for them several times).
    frequencies: Vec<f64>,
}

/// An interval of accepted values of one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bound {
    pub min: f64,
    pub max: f64,
    /// Whether `min` itself is accepted.
    pub min_inclusive: bool,
    /// Whether `max` itself is accepted (`false` for friction, which must stay below `U`).
    pub max_inclusive: bool,
}

impl Bound {
    const fn closed(min: f64, max: f64) -> Self {
        Self { min, max, min_inclusive: true, max_inclusive: true }
    }

    /// True when `v` lies in the interval (never for `NaN`).
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_inclusive { v >= self.min } else { v > self.min };
        let below = if self.max_inclusive { v <= self.max } else { v < self.max };
        above && below
    }
}

/// What [`System::new`] and [`validate_displacement`] accept, parameter by parameter, for a
/// model: the library states its own rules here, so that a user interface can bound its
/// controls without copying them (the friction's bound depends on the input bound `U`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Limits {
    /// Number of masses `p`.
    pub mass_count: Bound,
    /// Each mass `m_i`.
    pub masses: Bound,
    /// Each spring stiffness `k_i`.
    pub stiffness: Bound,
    /// Each damper coefficient `c_i`.
    pub damping: Bound,
    /// The input bound `U`.
    pub u_max: Bound,
    /// Coulomb friction `f_c`: `0 <= f_c < U` (at `f_c >= U` the mass could never break away).
    pub friction: Bound,
    /// Static friction `f_s`: `f_c <= f_s < U` (for these parameters' `f_c`, or 0 when `f_c`
    /// is not a valid number).
    pub static_friction: Bound,
    /// The displacement `d`.
    pub displacement: Bound,
}

impl Limits {
    /// The limits for `params` (only `u_max` and `friction` matter: `U` bounds both frictions,
    /// `f_c` bounds the static friction from below).
    pub fn for_params(params: &SystemParams) -> Self {
        let (lo, hi) = MAGNITUDE_RANGE;
        let fc = if params.friction.is_finite() && params.friction >= 0.0 { params.friction } else { 0.0 };
        Self {
            mass_count: Bound::closed(2.0, MAX_MASSES as f64),
            masses: Bound::closed(lo, hi),
            stiffness: Bound::closed(lo, hi),
            damping: Bound::closed(0.0, hi),
            u_max: Bound::closed(lo, hi),
            friction: Bound { min: 0.0, max: params.u_max, min_inclusive: true, max_inclusive: false },
            static_friction: Bound { min: fc, max: params.u_max, min_inclusive: true, max_inclusive: false },
            displacement: Bound::closed(MIN_DISPLACEMENT, MAX_DISPLACEMENT),
        }
    }
}

/// Checks a mass, stiffness or the input bound (element `index` of a list parameter, or the
/// parameter itself for `None`), named `what` in the message.
fn check_magnitude(parameter: &'static str, index: Option<usize>, what: &str, v: f64) -> Result<(), ParameterError> {
    let fail = |reason: String| Err(ParameterError { parameter, index, reason });
    if !v.is_finite() {
        return fail(format!("{what} must be a finite number, got {}", human(v)));
    }
    if v <= 0.0 {
        return fail(format!("{what} must be positive, got {}", human(v)));
    }
    let (lo, hi) = MAGNITUDE_RANGE;
    if !Bound::closed(lo, hi).contains(v) {
        return fail(format!("{what} must lie in [{}, {}], got {}", human(lo), human(hi), human(v)));
    }
    Ok(())
}

impl System {
    /// Validates `params` and builds `A`, `B` of eq. (2) and the stuck-mode matrix of eq. (50).
    ///
    /// Returns `Err` naming the parameter (and, for a list, the element) when a mass, stiffness
    /// or the input bound is not a finite positive number in range, a damper is negative, `f_c`
    /// is negative or not below `U` (the mass could never break away), a vector has the wrong
    /// length, `p` is below 2 or above [`MAX_MASSES`], or the actuated mass does not exist. The
    /// accepted ranges are [`Limits::for_params`].
    pub fn new(params: SystemParams) -> Result<Self, ParameterError> {
        let limits = Limits::for_params(&params);
        let p = params.masses.len();
        if p < 2 {
            return Err(ParameterError::new("masses", format!("need at least 2 masses, got {p}")));
        }
        if p > MAX_MASSES {
            return Err(ParameterError::new("masses", format!("at most {MAX_MASSES} masses are supported, got {p}")));
        }
        for (i, &m) in params.masses.iter().enumerate() {
            check_magnitude("masses", Some(i), &format!("mass {}", i + 1), m)?;
        }
        if params.stiffness.len() != p - 1 {
            return Err(ParameterError::new(
                "stiffness",
                format!("need one stiffness per spring ({} for {p} masses), got {}", p - 1, params.stiffness.len()),
            ));
        }
        for (i, &k) in params.stiffness.iter().enumerate() {
            check_magnitude("stiffness", Some(i), &format!("stiffness {}", i + 1), k)?;
        }
        let damping = if params.damping.is_empty() { vec![0.0; p - 1] } else { params.damping.clone() };
        if damping.len() != p - 1 {
            return Err(ParameterError::new(
                "damping",
                format!("need one damper per spring ({} for {p} masses) or none, got {}", p - 1, damping.len()),
            ));
        }
        for (i, &c) in damping.iter().enumerate() {
            if !c.is_finite() || c < 0.0 {
                return Err(ParameterError::at("damping", i, format!("damper {} must be a finite non-negative number, got {}", i + 1, human(c))));
            }
            if !limits.damping.contains(c) {
                return Err(ParameterError::at(
                    "damping",
                    i,
                    format!("damper {} must be at most {}, got {}", i + 1, human(limits.damping.max), human(c)),
                ));
            }
        }
        if params.actuated < 1 || params.actuated > p {
            return Err(ParameterError::new(
                "actuated",
                format!("the actuated mass must be between 1 and {p}, got {}", params.actuated),
            ));
        }
        check_magnitude("u_max", None, "the input bound", params.u_max)?;
        let fc = params.friction;
        if !fc.is_finite() || fc < limits.friction.min {
            return Err(ParameterError::new("friction", format!("must be a finite non-negative force, got {}", human(fc))));
        }
        if !limits.friction.contains(fc) {
            return Err(ParameterError::new(
                "friction",
                format!("must be below the input bound U = {} (at f_c >= U the mass can never break away), got {}", human(params.u_max), human(fc)),
            ));
        }
        if let Some(fs) = params.static_friction {
            if !fs.is_finite() {
                return Err(ParameterError::new("static_friction", format!("must be a finite force, got {}", human(fs))));
            }
            if fs < fc {
                return Err(ParameterError::new(
                    "static_friction",
                    format!("must be at least the sliding friction f_c = {} (a contact needs more force to start than to keep sliding), got {}", human(fc), human(fs)),
                ));
            }
            if !limits.static_friction.contains(fs) {
                return Err(ParameterError::new(
                    "static_friction",
                    format!("must be below the input bound U = {} (at f_s >= U the mass can never break away), got {}", human(params.u_max), human(fs)),
                ));
            }
        }

        let n = 2 * p;
        let mut a = DMatrix::zeros(n, n);
        for i in 0..p {
            a[(i, p + i)] = 1.0;
        }
        for (i, (&k, &c)) in params.stiffness.iter().zip(&damping).enumerate() {
            let (l, r) = (i, i + 1);
            for (row, other) in [(l, r), (r, l)] {
                let m = params.masses[row];
                a[(p + row, row)] -= k / m;
                a[(p + row, other)] += k / m;
                a[(p + row, p + row)] -= c / m;
                a[(p + row, p + other)] += c / m;
            }
        }
        let s = params.actuated - 1;
        let mut b = DVector::zeros(n);
        b[p + s] = 1.0 / params.masses[s];
        let mut a_stuck = a.clone();
        a_stuck.row_mut(p + s).fill(0.0);
        let mut system = Self { params, damping, a, b, a_stuck, frequencies: Vec::new() };
        system.frequencies = system.frequencies_of_modes();
        Ok(system)
    }

    /// The paper's benchmark (eq. (26)).
    pub fn benchmark() -> Self {
        Self::new(SystemParams::default()).expect("the benchmark is valid")
    }

    /// The parameters this system was built from.
    pub fn params(&self) -> &SystemParams {
        &self.params
    }
    /// Number of masses `p`.
    pub fn masses(&self) -> usize {
        self.params.masses.len()
    }
    /// State dimension `2p`.
    pub fn dim(&self) -> usize {
        2 * self.masses()
    }
    /// 0-based index of the actuated mass `s`.
    pub fn actuated(&self) -> usize {
        self.params.actuated - 1
    }
    /// Index of `v_s` in the state vector (`p + s`).
    pub fn velocity_index(&self) -> usize {
        self.masses() + self.actuated()
    }
    /// Coulomb (sliding) friction `f_c`.
    pub fn friction(&self) -> f64 {
        self.params.friction
    }
    /// Static friction `f_s` (`f_c` unless set higher): the force a mass at rest must feel to
    /// break away.
    pub fn static_friction(&self) -> f64 {
        self.params.static_friction.unwrap_or(self.params.friction)
    }
    /// True when there is no friction at all (`f_c = f_s = 0`): the plant is linear.
    pub fn is_frictionless(&self) -> bool {
        self.friction() == 0.0 && self.static_friction() == 0.0
    }
    /// True when static friction exceeds sliding friction (`f_s > f_c`).
    pub fn has_static_excess(&self) -> bool {
        self.static_friction() != self.friction()
    }
    /// Input bound `U`.
    pub fn u_max(&self) -> f64 {
        self.params.u_max
    }
    /// Damper coefficients (zeros when undamped).
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }
    /// True when every damper is zero.
    pub fn is_undamped(&self) -> bool {
        self.damping.iter().all(|&c| c == 0.0)
    }
    /// Total mass `sum m_i`.
    pub fn total_mass(&self) -> f64 {
        self.params.masses.iter().sum()
    }
    /// Mass of the actuated body `m_s`.
    pub fn actuated_mass(&self) -> f64 {
        self.params.masses[self.actuated()]
    }
    /// `A` of eq. (2).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// `B` of eq. (2): `M^{-1} D` below a zero block.
    pub fn b(&self) -> &DVector<f64> {
        &self.b
    }
    /// The stuck-mode matrix (eq. (50) generalised): `A` with the row of `v_s` zeroed, which is
    /// `A + B K` for the spring-cancelling input of eq. (48).
    pub fn a_stuck(&self) -> &DMatrix<f64> {
        &self.a_stuck
    }

    /// Force on the actuated mass from springs and dampers, `m_s (A x)_{p+s}`.
    pub fn coupling_force(&self, x: &DVector<f64>) -> f64 {
        let q = self.velocity_index();
        // (an explicit sum: `dot` of a row view with `x.transpose()` allocates the transpose)
        self.actuated_mass() * (0..self.dim()).map(|j| self.a[(q, j)] * x[j]).sum::<f64>()
    }

    /// The gradient of [`System::coupling_force`] with respect to the state,
    /// `m_s A^T e_{p+s}` (the normal of the breakaway surface).
    pub fn force_gradient(&self) -> DVector<f64> {
        self.a.row(self.velocity_index()).transpose() * self.actuated_mass()
    }

    /// The same system with a different sliding friction `fc` (not validated against `U`
    /// beyond `0 <= f_c < U`). A static friction above the sliding one keeps its ratio to it
    /// (the continuations in friction move both together); `fc = 0` is frictionless
    /// altogether; from `f_c = 0` a static friction stays as it is unless `fc` exceeds it.
    pub fn with_friction(&self, fc: f64) -> Result<Self, ParameterError> {
        let static_friction = match self.params.static_friction {
            _ if fc == 0.0 => None,
            Some(fs) if fs == self.params.friction => None,
            Some(fs) if self.params.friction > 0.0 => Some((fs * (fc / self.params.friction)).max(fc)),
            Some(fs) => Some(fs.max(fc)),
            None => None,
        };
        Self::new(SystemParams { friction: fc, static_friction, ..self.params.clone() })
    }

    /// The same system with every damper scaled by `factor`.
    pub(crate) fn with_damping_scaled(&self, factor: f64) -> Self {
        let damping = self.damping.iter().map(|c| c * factor).collect();
        Self::new(SystemParams { damping, ..self.params.clone() }).expect("scaling keeps the model valid")
    }

    /// The symmetric form `M^{-1/2} K M^{-1/2}` of the stiffness (its eigenvalues are the
    /// squared natural frequencies, its eigenvectors the mass-normalised mode shapes).
    pub fn symmetric_stiffness(&self) -> DMatrix<f64> {
        let p = self.masses();
        let m = &self.params.masses;
        let mut ks = DMatrix::<f64>::zeros(p, p);
        for (i, &k) in self.params.stiffness.iter().enumerate() {
            let (l, r) = (i, i + 1);
            ks[(l, l)] += k / m[l];
            ks[(r, r)] += k / m[r];
            let off = k / (m[l] * m[r]).sqrt();
            ks[(l, r)] -= off;
            ks[(r, l)] -= off;
        }
        ks
    }

    /// Undamped natural frequencies `omega_mu > 0` of the flexible modes (eigenvalues of
    /// `M^{-1} K`, excluding the rigid mode), ascending.
    pub fn flexible_frequencies(&self) -> Vec<f64> {
        self.frequencies.clone()
    }

    /// [`System::flexible_frequencies`] from the eigenvalues of [`System::symmetric_stiffness`].
    fn frequencies_of_modes(&self) -> Vec<f64> {
        let mut w: Vec<f64> = self.symmetric_stiffness().symmetric_eigenvalues().iter().map(|l: &f64| l.max(0.0).sqrt()).collect();
        w.sort_by(|a, b| a.total_cmp(b));
        w.into_iter().skip(1).collect()
    }

    /// Target state of a rest-to-rest manoeuvre of displacement `d`: every mass at `d`, at rest.
    pub fn target(&self, d: f64) -> DVector<f64> {
        let p = self.masses();
        DVector::from_fn(2 * p, |i, _| if i < p { d } else { 0.0 })
    }
}

/// Checks a displacement: finite, in `[MIN_DISPLACEMENT, MAX_DISPLACEMENT]`.
pub fn validate_displacement(d: f64) -> Result<(), ParameterError> {
    if !d.is_finite() || d <= 0.0 {
        return Err(ParameterError::new("displacement", format!("must be a finite positive distance, got {}", human(d))));
    }
    if d < MIN_DISPLACEMENT {
        return Err(ParameterError::new("displacement", format!("must be at least {}, got {}", human(MIN_DISPLACEMENT), human(d))));
    }
    if d > MAX_DISPLACEMENT {
        return Err(ParameterError::new("displacement", format!("must be at most {}, got {}", human(MAX_DISPLACEMENT), human(d))));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn benchmark_matrices_match_eq_26() {
        let s = System::benchmark();
        let a = s.a();
        let expect = [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-1.0, 1.0, 0.0, 0.0],
            [0.5, -0.5, 0.0, 0.0],
        ];
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(a[(i, j)], expect[i][j], "A[{i}][{j}]");
            }
        }
        assert_eq!(s.b().as_slice(), &[0.0, 0.0, 1.0, 0.0]);
        // eq. (50): the v_1 row is zero, the rest is A.
        assert_eq!(s.a_stuck().row(2).iter().copied().collect::<Vec<_>>(), vec![0.0; 4]);
        assert_eq!(s.a_stuck().row(3), a.row(3));
    }

    #[test]
    fn benchmark_frequency_is_sqrt_1_5() {
        // Section 6: the flexible poles are s = +- i sqrt(1.5).
        let w = System::benchmark().flexible_frequencies();
        assert_eq!(w.len(), 1);
        assert!((w[0] - 1.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn damping_enters_both_masses() {
        let s = System::new(SystemParams { damping: vec![0.2], ..Default::default() }).unwrap();
        assert!((s.a()[(2, 2)] + 0.2).abs() < 1e-15 && (s.a()[(2, 3)] - 0.2).abs() < 1e-15);
        assert!((s.a()[(3, 3)] + 0.1).abs() < 1e-15 && (s.a()[(3, 2)] - 0.1).abs() < 1e-15);
    }

    fn rejects(params: SystemParams, parameter: &str) {
        let err = System::new(params).unwrap_err();
        assert_eq!(err.parameter, parameter, "{err}");
        assert!(err.to_string().contains(parameter));
    }

    #[test]
    fn rejects_non_positive_mass() {
        rejects(SystemParams { masses: vec![1.0, 0.0], ..Default::default() }, "masses");
        rejects(SystemParams { masses: vec![1.0, -2.0], ..Default::default() }, "masses");
    }
    #[test]
    fn rejects_non_finite_mass() {
        rejects(SystemParams { masses: vec![f64::NAN, 1.0], ..Default::default() }, "masses");
        rejects(SystemParams { masses: vec![f64::INFINITY, 1.0], ..Default::default() }, "masses");
    }
    #[test]
    fn rejects_too_few_and_too_many_masses() {
        rejects(SystemParams { masses: vec![1.0], stiffness: vec![], ..Default::default() }, "masses");
        rejects(SystemParams { masses: vec![1.0; MAX_MASSES + 1], stiffness: vec![1.0; MAX_MASSES], ..Default::default() }, "masses");
    }
    #[test]
    fn rejects_bad_stiffness() {
        rejects(SystemParams { stiffness: vec![0.0], ..Default::default() }, "stiffness");
        rejects(SystemParams { stiffness: vec![f64::NAN], ..Default::default() }, "stiffness");
        rejects(SystemParams { stiffness: vec![1.0, 1.0], ..Default::default() }, "stiffness");
    }
    #[test]
    fn rejects_negative_damping_and_wrong_length() {
        rejects(SystemParams { damping: vec![-0.1], ..Default::default() }, "damping");
        rejects(SystemParams { damping: vec![0.1, 0.1], ..Default::default() }, "damping");
    }
    #[test]
    fn rejects_friction_above_input_bound() {
        rejects(SystemParams { friction: 1.0, ..Default::default() }, "friction");
        rejects(SystemParams { friction: 1.5, ..Default::default() }, "friction");
        rejects(SystemParams { friction: -0.1, ..Default::default() }, "friction");
    }
    #[test]
    fn rejects_bad_input_bound_and_actuated_mass() {
        rejects(SystemParams { u_max: 0.0, ..Default::default() }, "u_max");
        rejects(SystemParams { actuated: 0, ..Default::default() }, "actuated");
        rejects(SystemParams { actuated: 3, ..Default::default() }, "actuated");
    }
    #[test]
    fn names_the_rejected_element_of_a_list() {
        let err = System::new(SystemParams { masses: vec![1.0, 0.0], ..Default::default() }).unwrap_err();
        assert_eq!((err.parameter, err.index), ("masses", Some(1)));
        assert!(err.reason.starts_with("mass 2 "), "{err}");
        let err = System::new(SystemParams { masses: vec![1.0, 1.0, 1.0], stiffness: vec![1.0, 1e308], ..Default::default() }).unwrap_err();
        assert_eq!((err.parameter, err.index), ("stiffness", Some(1)));
        assert!(err.reason.ends_with("got 1e308"), "a huge number is written for people: {err}");
        let err = System::new(SystemParams { damping: vec![-1e300], ..Default::default() }).unwrap_err();
        assert_eq!((err.parameter, err.index), ("damping", Some(0)));
        assert!(err.reason.ends_with("got -1e300"), "{err}");
        // The parameter as a whole: a wrong length, a scalar.
        let err = System::new(SystemParams { stiffness: vec![1.0, 1.0], ..Default::default() }).unwrap_err();
        assert_eq!((err.parameter, err.index), ("stiffness", None));
        let err = System::new(SystemParams { friction: 2.0, ..Default::default() }).unwrap_err();
        assert_eq!((err.parameter, err.index), ("friction", None));
    }

    /// The neighbouring doubles of a positive `v` (`f64::next_up` needs Rust 1.86).
    fn above(v: f64) -> f64 {
        f64::from_bits(v.to_bits() + 1)
    }
    fn below(v: f64) -> f64 {
        if v == 0.0 { -f64::from_bits(1) } else { f64::from_bits(v.to_bits() - 1) }
    }

    #[test]
    fn limits_are_the_rules_the_model_applies() {
        let base = SystemParams { u_max: 0.5, friction: 0.1, ..Default::default() };
        let l = Limits::for_params(&base);
        // Friction: 0 <= f_c < U, so the bound is U, exclusive.
        assert_eq!((l.friction.min, l.friction.max, l.friction.min_inclusive, l.friction.max_inclusive), (0.0, 0.5, true, false));
        let ok = |p: SystemParams| System::new(p).is_ok();
        assert!(ok(SystemParams { friction: l.friction.min, ..base.clone() }));
        assert!(ok(SystemParams { friction: below(0.5), ..base.clone() }));
        assert!(!ok(SystemParams { friction: l.friction.max, ..base.clone() }));
        // Masses, stiffness and U: closed intervals; both ends accepted, just outside rejected.
        for (bound, set) in [
            (l.masses, (|p: &mut SystemParams, v| p.masses[1] = v) as fn(&mut SystemParams, f64)),
            (l.stiffness, |p, v| p.stiffness[0] = v),
            (l.damping, |p, v| p.damping = vec![v]),
            (l.u_max, |p, v| {
                p.u_max = v;
                p.friction = 0.0;
            }),
        ] {
            for (v, accepted) in [(bound.min, true), (bound.max, true), (below(bound.min), false), (above(bound.max), false)] {
                let mut p = base.clone();
                set(&mut p, v);
                assert_eq!(ok(p), accepted, "value {v} against {bound:?}");
            }
        }
        for (v, accepted) in [(l.displacement.min, true), (l.displacement.max, true), (above(l.displacement.max), false)] {
            assert_eq!(validate_displacement(v).is_ok(), accepted, "d = {v}");
        }
        assert_eq!((l.mass_count.min, l.mass_count.max), (2.0, MAX_MASSES as f64));
    }

    #[test]
    fn rejects_bad_displacement() {
        for d in [0.0, -1.0, 1e-9, f64::NAN, f64::INFINITY, 2.0 * MAX_DISPLACEMENT] {
            assert_eq!(validate_displacement(d).unwrap_err().parameter, "displacement");
        }
        assert!(validate_displacement(1.0).is_ok());
    }
}
