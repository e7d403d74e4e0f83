//! Exact propagation of `x' = A x + f` (constant `f`) over a segment.
//!
//! Two forms of the same exponential are used:
//! - the augmented matrix exponential of eq. (51),
//!   `exp([[A, f], [0, 0]] t) = [[e^{At}, int_0^t e^{A(t-tau)} f dtau], [0, 1]]`, for whole
//!   segments and cached fixed steps;
//! - its Taylor series on short steps (`||A||_1 tau <= 1/2`, 18 terms: the remainder is below
//!   `0.5^19 / 19! < 2e-23` relative), which gives the state as a polynomial in `tau` so that event instants
//!   (a velocity reaching zero, a force reaching the friction level) are found as polynomial
//!   roots to machine precision.

use nalgebra::{DMatrix, DVector};

/// Number of Taylor terms used on a step of length at most [`max_step`].
/// With `||A||_1 tau <= 1/2`, the remainder is below `0.5^19 / 19! < 2e-23`.
pub const TAYLOR_TERMS: usize = 18;

/// `e^{At}` and `int_0^t e^{A(t - tau)} f dtau` from the augmented exponential (eq. (51)).
pub fn augmented_exp(a: &DMatrix<f64>, f: &DVector<f64>, t: f64) -> (DMatrix<f64>, DVector<f64>) {
    let n = a.nrows();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n)).copy_from(&(a * t));
    m.view_mut((0, n), (n, 1)).copy_from(&(f * t));
    let e = expm(&m);
    (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, 1)).column(0).into_owned())
}

/// Matrix exponential by scaling and squaring with a Taylor series: `M / 2^s` has 1-norm at
/// most 1/2, its series is summed up to the first term whose norm bound `||M/2^s||^k / k!` is
/// below `1e-18` (at most 20 terms), and the result is squared `s` times.
/// For the small matrices here this is several times faster than a Pade approximant with
/// norm estimation, and as accurate (checked against closed forms and nalgebra's `exp` in
/// the tests).
pub fn expm(m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let norm = one_norm(m);
    // (capped: beyond 2^1100 the result overflows anyway, and an infinite norm must not
    // turn into billions of squarings)
    let s = if norm > 0.5 { ((norm / 0.5).log2().ceil() as i32).min(1100) } else { 0 };
    let scaled_norm = norm * 0.5f64.powi(s);
    // Terms needed: the first k with ||M/2^s||^k / k! <= 1e-18 (the k-th term's norm bound).
    let mut terms = 0;
    let mut bound = 1.0;
    while terms < 20 && bound > 1e-18 {
        terms += 1;
        bound *= scaled_norm / terms as f64;
    }
    let a = m * 0.5f64.powi(s);
    let mut sum = DMatrix::identity(n, n);
    let mut term = DMatrix::identity(n, n);
    let mut next = DMatrix::zeros(n, n);
    for k in 1..=terms {
        next.gemm(1.0 / k as f64, &term, &a, 0.0);
        std::mem::swap(&mut term, &mut next);
        sum += &term;
    }
    for _ in 0..s {
        next.gemm(1.0, &sum, &sum, 0.0);
        std::mem::swap(&mut sum, &mut next);
    }
    sum
}

fn one_norm(m: &DMatrix<f64>) -> f64 {
    m.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// The affine flow `x' = A x + f` with a cached exact step of fixed length.
#[derive(Debug, Clone)]
pub struct Flow {
    a: DMatrix<f64>,
    f: DVector<f64>,
    step: f64,
    phi: DMatrix<f64>,
    gamma: DVector<f64>,
}

/// Largest step for Taylor evaluation of `e^{A tau}`: `1 / (2 ||A||_1)`, at most 1.
pub fn max_step(a: &DMatrix<f64>) -> f64 {
    let norm = a.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    if norm > 0.0 {
        (0.5 / norm).min(1.0)
    } else {
        1.0
    }
}

impl Flow {
    /// Builds the flow and caches the exact step of length `step`.
    pub fn new(a: DMatrix<f64>, f: DVector<f64>, step: f64) -> Self {
        let (phi, gamma) = augmented_exp(&a, &f, step);
        Self { a, f, step, phi, gamma }
    }

    /// The cached step length.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The system matrix.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// The constant forcing.
    pub fn f(&self) -> &DVector<f64> {
        &self.f
    }

    /// `x(tau)` from `x(0) = x`, exact. Uses the cached step when `tau` equals it (to 1e-13 relative), the Taylor
    /// series for `tau <= max_step`, and the augmented exponential otherwise.
    pub fn advance(&self, x: &DVector<f64>, tau: f64) -> DVector<f64> {
        if (tau - self.step).abs() <= 1e-13 * self.step {
            &self.phi * x + &self.gamma
        } else if tau.abs() <= max_step(&self.a) {
            self.taylor(x, tau)
        } else {
            let (phi, gamma) = augmented_exp(&self.a, &self.f, tau);
            phi * x + gamma
        }
    }

    /// In-place [`Flow::advance`]: `x <- x(tau)`, using `tmp` as scratch (no allocation on the
    /// cached step).
    pub fn advance_mut(&self, x: &mut DVector<f64>, tau: f64, tmp: &mut DVector<f64>) {
        if (tau - self.step).abs() <= 1e-13 * self.step {
            tmp.copy_from(&self.gamma);
            tmp.gemv(1.0, &self.phi, x, 1.0);
            std::mem::swap(x, tmp);
        } else {
            *x = self.advance(x, tau);
        }
    }

    /// The Taylor series of this flow over `tau` (accurate for `tau <= max_step(A)`).
    pub fn taylor(&self, x: &DVector<f64>, tau: f64) -> DVector<f64> {
        taylor(&self.a, &self.f, x, tau)
    }
}

/// The Taylor series of the flow `x' = A x + f` from `x` over `tau` (accurate for
/// `||A||_1 tau <= 1/2`, see [`max_step`]).
pub fn taylor(a: &DMatrix<f64>, f: &DVector<f64>, x: &DVector<f64>, tau: f64) -> DVector<f64> {
    let mut d = a * x + f;
    let mut out = x.clone();
    let mut c = 1.0;
    let mut next = d.clone();
    for k in 1..=TAYLOR_TERMS {
        c *= tau / k as f64;
        out.axpy(c, &d, 1.0);
        // Terms shrink at least geometrically (ratio ||A|| tau / k <= 1/2): stop once the
        // last one is below rounding.
        if k == TAYLOR_TERMS || (c * d.amax()).abs() <= 1e-18 * out.amax() {
            break;
        }
        next.gemv(1.0, a, &d, 0.0);
        std::mem::swap(&mut d, &mut next);
    }
    out
}

/// Taylor coefficients (divided by `k!`) of `rows[0] . x(tau)` for the flow `x' = A x + f`,
/// `k = 0 ..= TAYLOR_TERMS`, where `rows[k] = rows[0] A^k` (see [`power_rows`]).
pub fn coefficients(a: &DMatrix<f64>, f: &DVector<f64>, rows: &[DVector<f64>], x: &DVector<f64>) -> [f64; TAYLOR_TERMS + 1] {
    let d = a * x + f;
    let mut c = [0.0; TAYLOR_TERMS + 1];
    c[0] = rows[0].dot(x);
    let mut fact = 1.0;
    for k in 1..=TAYLOR_TERMS {
        fact *= k as f64;
        c[k] = rows[k - 1].dot(&d) / fact;
    }
    c
}

/// `row A^k` for `k = 0 ..= TAYLOR_TERMS`, as column vectors.
pub fn power_rows(row: &DVector<f64>, a: &DMatrix<f64>) -> Vec<DVector<f64>> {
    let at = a.transpose();
    let mut rows = Vec::with_capacity(TAYLOR_TERMS + 1);
    rows.push(row.clone());
    for k in 1..=TAYLOR_TERMS {
        let next = &at * &rows[k - 1];
        rows.push(next);
    }
    rows
}

/// Evaluates `sum c_k tau^k` and its derivative.
pub fn poly_eval(c: &[f64], tau: f64) -> (f64, f64) {
    let mut v = 0.0;
    let mut dv = 0.0;
    for &ck in c.iter().rev() {
        dv = dv * tau + v;
        v = v * tau + ck;
    }
    (v, dv)
}

/// First `tau` in `(0, tau_max]` where the polynomial `g` goes from positive to `<= 0`,
/// assuming `g > 0` just after 0 (or `g(0) > 0`). Checks sub-intervals for sign changes and
/// for interior minima that dip below zero, then refines by safeguarded Newton to machine
/// precision.
pub fn first_descent_root(c: &[f64], tau_max: f64) -> Option<f64> {
    const PIECES: usize = 4;
    // Quick rejection: g(tau) >= c_0 - sum_{k>=1} |c_k| tau_max^k > 0 on the whole step.
    if c[0] > 0.0 {
        let mut bound = 0.0;
        for &ck in c[1..].iter().rev() {
            bound = (bound + ck.abs()) * tau_max;
        }
        if c[0] > bound {
            return None;
        }
    }
    let h = tau_max / PIECES as f64;
    // The start counts as positive even when g(0) = 0 (a stop or a breakaway just happened):
    // only a later sign change is a root.
    let mut a = 0.0;
    let mut dga = poly_eval(c, 0.0).1;
    for i in 1..=PIECES {
        let b = if i == PIECES { tau_max } else { h * i as f64 };
        let (gb, dgb) = poly_eval(c, b);
        if gb <= 0.0 {
            return Some(refine(c, a, b));
        }
        if dga < 0.0 && dgb > 0.0 {
            // An interior minimum: locate it on g' and test its value.
            let m = bisect_derivative(c, a, b);
            if poly_eval(c, m).0 <= 0.0 {
                return Some(refine(c, a, m));
            }
        }
        a = b;
        dga = dgb;
    }
    None
}

fn bisect_derivative(c: &[f64], mut a: f64, mut b: f64) -> f64 {
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if poly_eval(c, m).1 < 0.0 {
            a = m;
        } else {
            b = m;
        }
        if b - a <= f64::EPSILON * b.abs().max(1e-300) {
            break;
        }
    }
    0.5 * (a + b)
}

/// Root of `g` in `[a, b]` with `g(a) > 0 >= g(b)` (the left end may be the start at 0).
fn refine(c: &[f64], mut a: f64, mut b: f64) -> f64 {
    let mut t = b;
    for _ in 0..100 {
        let (g, dg) = poly_eval(c, t);
        if g > 0.0 {
            a = t;
        } else {
            b = t;
        }
        let newton = if dg != 0.0 { t - g / dg } else { f64::NAN };
        let next = if newton > a && newton < b { newton } else { 0.5 * (a + b) };
        if (next - t).abs() <= 4.0 * f64::EPSILON * next.abs().max(1e-300) || b - a <= 4.0 * f64::EPSILON * b.abs() {
            t = next;
            break;
        }
        t = next;
    }
    // Return the smallest point where g <= 0 so the event is never missed.
    if poly_eval(c, t).0 > 0.0 {
        b
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::System;

    #[test]
    fn augmented_exp_matches_closed_form_oscillator() {
        // x'' = -x + 1: x(t) = 1 - cos t from rest at 0.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let f = DVector::from_vec(vec![0.0, 1.0]);
        let (phi, gamma) = augmented_exp(&a, &f, 2.0);
        assert!((gamma[0] - (1.0 - 2f64.cos())).abs() < 1e-14);
        assert!((gamma[1] - 2f64.sin()).abs() < 1e-14);
        assert!((phi[(0, 0)] - 2f64.cos()).abs() < 1e-14);
    }

    #[test]
    fn expm_of_a_non_finite_matrix_returns_quickly() {
        let m = DMatrix::from_element(3, 3, f64::INFINITY);
        assert!(expm(&m).iter().all(|v| !v.is_finite()));
        let m = DMatrix::from_element(3, 3, f64::NAN);
        assert!(expm(&m).iter().all(|v| v.is_nan()));
    }

    #[test]
    fn expm_matches_nalgebra_on_a_stiff_damped_matrix() {
        let s = System::new(crate::model::SystemParams {
            masses: vec![1.0, 0.5, 2.0],
            stiffness: vec![40.0, 3.0],
            damping: vec![0.3, 0.1],
            ..Default::default()
        })
        .unwrap();
        for t in [1e-3, 0.7, 5.0, 40.0] {
            let m = s.a() * t;
            let ours = expm(&m);
            let theirs = m.clone().exp();
            assert!((&ours - &theirs).amax() <= 1e-12 * theirs.amax().max(1.0), "t = {t}");
        }
    }

    #[test]
    fn taylor_agrees_with_augmented_exponential() {
        let s = System::benchmark();
        let f = s.b() * 0.6;
        let flow = Flow::new(s.a().clone(), f.clone(), 0.1);
        let x = DVector::from_vec(vec![0.3, -0.2, 0.5, 0.1]);
        let tau = 0.9 * max_step(s.a());
        let (phi, gamma) = augmented_exp(s.a(), &f, tau);
        let exact = phi * &x + gamma;
        assert!((flow.taylor(&x, tau) - exact).amax() < 1e-15);
        // the cached step and a long step agree with composition of short ones
        let mut y = x.clone();
        for _ in 0..30 {
            y = flow.advance(&y, 0.1);
        }
        let long = flow.advance(&x, 3.0);
        assert!((y - long).amax() < 1e-13);
    }

    #[test]
    fn descent_root_of_cosine_polynomial() {
        // g(t) = cos(t) - 0.5 has its first root at pi/3.
        let mut c = vec![0.0; TAYLOR_TERMS + 1];
        let mut fact = 1.0;
        for k in 0..=TAYLOR_TERMS {
            if k > 0 {
                fact *= k as f64;
            }
            c[k] = match k % 4 { 0 => 1.0, 2 => -1.0, _ => 0.0 } / fact;
        }
        c[0] -= 0.5;
        let r = first_descent_root(&c, 1.2).unwrap();
        assert!((r - std::f64::consts::FRAC_PI_3).abs() < 1e-15, "{r}");
        assert!(first_descent_root(&c, 1.0).is_none());
    }
}
