//! The frictionless minimum-time rest-to-rest manoeuvre of any linear chain (damped or not)
//! from the support function of its reachable set, with as many switches as the optimum has.
//!
//! With friction off the plant is linear, `x' = A x + B u`, `|u| <= U`, `x(0) = 0`. The set
//! `R(T)` of states reachable at `T` is convex, with support function
//! `h_T(eta) = U int_0^T |eta^T phi(s)| ds`, `phi(s) = e^{A s} B` (the impulse response). The
//! target `x_d` lies in `R(T)` exactly when `eta^T x_d <= h_T(eta)` for every `eta`, that is
//! when `U G(T) >= 1` with
//!
//! `G(T) = min { int_0^T |eta^T phi(s)| ds : eta^T x_d = 1 }`,
//!
//! a convex problem in `eta`, and `G` grows with `T` (`dG/dT = |eta^T phi(T)|` at the
//! minimiser). The minimum time `T*` solves `U G(T*) = 1`, and the optimal input is
//! `u(t) = U sign(eta^T phi(T* - t))`: its switches are the zeros of the switching function,
//! however many there are (Neustadt's minimum-norm formulation of the linear time-optimal
//! problem). Unlike Newton on `2p - 1` switch times continued from the undamped chain, this
//! needs no start and no assumed number of switches: with damping the optimum may have more
//! (two masses, `m = 0.485, 2.998`, `k = 3.03`, `c = 0.165`, `U = 0.386`, `d = 12.96`, the
//! pushed mass the second: five switches, a short pulse just before `t_f`), and the
//! continuation of the three-switch profile ends at a fold before the model's damping.
//!
//! The integrals are exact between zeros: `[phi; W]` with `W(s) = int_0^s phi` obeys
//! `[phi; W]' = [[A, 0], [I, 0]] [phi; W]`, propagated by its matrix exponential on a grid of
//! at most 1/32 of the fastest period, and each sign change is refined to a zero by Newton
//! with bisection. The inner minimisation is Newton with backtracking on the hyperplane
//! `eta^T x_d = 1` (Hessian `sum_j 2 phi(z_j) phi(z_j)^T / |eta^T A phi(z_j)|` over the
//! zeros `z_j`), the outer one safeguarded Newton in `T`.

use nalgebra::{DMatrix, DVector};

use crate::error::SolveError;
use crate::model::System;
use crate::propagation::{expm, max_step, poly_eval, refine, TAYLOR_TERMS};

/// Grid steps per period of the fastest flexible mode (a pair of zeros closer than a step can
/// be missed; the polish afterwards is exact).
const STEPS_PER_PERIOD: f64 = 32.0;

/// Fewest grid steps on `[0, T]`.
const MIN_STEPS: usize = 200;

/// Iterations of the inner (in `eta`) and outer (in `T`) searches, and the most evaluations
/// of the support function one inner search may spend (steps refused included), which bounds
/// a search that makes no progress.
const INNER_ITERATIONS: usize = 60;
const OUTER_ITERATIONS: usize = 80;
const INNER_EVALUATIONS: usize = 240;

/// The impulse response `phi(s) = e^{A s} B` and its integral `W(s)` on a grid, for one `T`.
struct Response {
    /// Doubled system `[[A, 0], [I, 0]]`.
    big: DMatrix<f64>,
    /// `A` (for the slope of the switching function).
    a: DMatrix<f64>,
    /// Grid instants `s_k` and `[phi; W](s_k)`.
    s: Vec<f64>,
    y: Vec<DVector<f64>>,
    /// `A phi(s_k)`, the slope of `phi` at the grid instants.
    dphi: Vec<DVector<f64>>,
    n: usize,
    /// Input bound `U` and the constant bias of the net input `u - bias`.
    umax: f64,
    bias: f64,
}

impl Response {
    fn new(system: &System, bias: f64, t: f64) -> Self {
        let a = system.a().clone();
        let n = a.nrows();
        let mut big = DMatrix::zeros(2 * n, 2 * n);
        big.view_mut((0, 0), (n, n)).copy_from(&a);
        big.view_mut((n, 0), (n, n)).fill_with_identity();
        let fastest = system.flexible_frequencies().into_iter().fold(0.0f64, f64::max);
        // A step short enough for the fastest mode, and for the Taylor series of `at`.
        let h_max = if fastest > 0.0 { std::f64::consts::TAU / fastest / STEPS_PER_PERIOD } else { t }.min(max_step(&big));
        let steps = ((t / h_max).ceil() as usize).max(MIN_STEPS);
        let h = t / steps as f64;
        let step = expm(&(&big * h));
        let mut y0 = DVector::zeros(2 * n);
        y0.rows_mut(0, n).copy_from(system.b());
        let mut y = Vec::with_capacity(steps + 1);
        y.push(y0);
        for k in 0..steps {
            let next = &step * &y[k];
            y.push(next);
        }
        let s = (0..=steps).map(|k| if k == steps { t } else { k as f64 * h }).collect();
        let dphi = y.iter().map(|yk| &a * yk.rows(0, n)).collect();
        Self { big, a, s, y, dphi, n, umax: system.u_max(), bias }
    }

    /// `[phi; W]` at `s` in grid cell `k` (`s_k <= s <= s_{k+1}`): the Taylor series of the
    /// doubled system's exponential (the cell is at most [`max_step`] long).
    fn at(&self, k: usize, s: f64) -> DVector<f64> {
        let tau = s - self.s[k];
        let mut term = self.y[k].clone();
        let mut sum = term.clone();
        for j in 1..=TAYLOR_TERMS {
            term = &self.big * term * (tau / j as f64);
            sum += &term;
        }
        sum
    }

    /// The switching function `eta^T phi(s_k + tau)` on cell `k` as a polynomial in `tau`.
    fn cell_polynomial(&self, k: usize, eta: &DVector<f64>) -> [f64; TAYLOR_TERMS + 1] {
        let mut c = [0.0; TAYLOR_TERMS + 1];
        let mut v = self.phi(&self.y[k]).into_owned();
        let mut fact = 1.0;
        for (j, cj) in c.iter_mut().enumerate() {
            if j > 0 {
                v = &self.a * v;
                fact *= j as f64;
            }
            *cj = eta.dot(&v) / fact;
        }
        c
    }

    fn phi<'a>(&self, y: &'a DVector<f64>) -> nalgebra::DVectorView<'a, f64> {
        y.rows(0, self.n)
    }

    fn w<'a>(&self, y: &'a DVector<f64>) -> nalgebra::DVectorView<'a, f64> {
        y.rows(self.n, self.n)
    }

    /// The zeros of `eta^T phi` on `(0, T)`, each with `[phi; W]` there: a sign change between
    /// grid points, and where the function turns back towards zero inside a cell (its slope
    /// changes sign there), the two zeros of a dip that crosses zero between grid points (a
    /// short pulse, narrower than a cell: at `m = 0.262, 4.18`, `k = 4.63` the undamped
    /// optimum's pulse is 0.039 wide, the cell 0.045).
    fn zeros(&self, eta: &DVector<f64>) -> Vec<(f64, DVector<f64>)> {
        let values: Vec<f64> = self.y.iter().map(|y| eta.dot(&self.phi(y))).collect();
        let mut out = Vec::new();
        let mut push = |k: usize, tau: f64| out.push((self.s[k] + tau, self.at(k, self.s[k] + tau)));
        for k in 0..self.s.len() - 1 {
            let (fa, fb) = (values[k], values[k + 1]);
            if fa == 0.0 && k > 0 {
                push(k, 0.0);
                continue;
            }
            let h = self.s[k + 1] - self.s[k];
            if fa * fb < 0.0 {
                let c = self.cell_polynomial(k, eta);
                push(k, root_in(&c, 0.0, h, fa > 0.0));
                continue;
            }
            // Heading towards zero at the start of the cell and away from it at the end: a dip
            // (or a peak) inside, which may cross zero.
            let (da, db) = (eta.dot(&self.dphi[k]), eta.dot(&self.dphi[k + 1]));
            if !(fa * da < 0.0 && fb * db > 0.0) {
                continue;
            }
            let c = self.cell_polynomial(k, eta);
            let dc: Vec<f64> = (1..c.len()).map(|j| j as f64 * c[j]).collect();
            let turn = root_in(&dc, 0.0, h, da > 0.0);
            let extreme = poly_eval(&c, turn).0;
            if extreme * fa < 0.0 {
                push(k, root_in(&c, 0.0, turn, fa > 0.0));
                push(k, root_in(&c, turn, h, extreme > 0.0));
            }
        }
        out
    }

    /// `F(eta) = int_0^T (U |eta^T phi| - bias eta^T phi)` (the support function of the reachable
    /// set in direction `eta`), its gradient, and the zeros.
    fn objective(&self, eta: &DVector<f64>) -> (f64, DVector<f64>, Vec<(f64, DVector<f64>)>) {
        let zeros = self.zeros(eta);
        let mut g = DVector::zeros(self.n);
        let first = &self.y[0];
        let mut prev_w = self.w(first).into_owned();
        let mut bounds: Vec<DVector<f64>> = zeros.iter().map(|(_, y)| self.w(y).into_owned()).collect();
        bounds.push(self.w(&self.y[self.y.len() - 1]).into_owned());
        // Every zero found is a sign change (of the grid values around it), so the sign
        // alternates from the one at s = 0+.
        let y1 = &self.y[1];
        let s0 = sigma_sign(eta.dot(&self.phi(first)), eta.dot(&self.phi(y1)));
        let mut sign = s0;
        for w in &bounds {
            g += (w - &prev_w) * sign;
            prev_w = w.clone();
            sign = -sign;
        }
        g = g * self.umax - self.w(&self.y[self.y.len() - 1]) * self.bias;
        (eta.dot(&g), g, zeros)
    }
}

/// The root of the polynomial `c` in `[lo, hi]`, where it changes sign once (positive at `lo`
/// when `positive_at_lo`): the events' bracketed Newton ([`crate::propagation::refine`]), on
/// `c` or `-c` so that the polynomial falls through zero.
fn root_in(c: &[f64], lo: f64, hi: f64, positive_at_lo: bool) -> f64 {
    if positive_at_lo {
        refine(c, lo, hi)
    } else {
        let neg: Vec<f64> = c.iter().map(|v| -v).collect();
        refine(&neg, lo, hi)
    }
}

/// The sign of the switching function just after `s = 0`, from its value there (or, where that
/// is zero, at the next grid point).
fn sigma_sign(at0: f64, next: f64) -> f64 {
    if at0 != 0.0 { at0.signum() } else { next.signum() }
}

/// The minimiser of `F` on `eta^T x_d = 1` from `eta0` (projected onto it), with `G = F` there:
/// Levenberg-Marquardt on the Hessian above (zero where there are no zeros yet, where `F` is
/// linear and the damping `mu` sets the step).
fn minimise(resp: &Response, xd: &DVector<f64>, basis: &DMatrix<f64>, eta0: &DVector<f64>) -> Option<(f64, DVector<f64>)> {
    let base = xd / xd.norm_squared();
    let mut xi = basis.transpose() * (eta0 - &base);
    let eta_of = |xi: &DVector<f64>| &base + basis * xi;
    let (mut f, mut g, mut zeros) = resp.objective(&eta_of(&xi));
    let gr0 = (basis.transpose() * &g).norm();
    let mut mu = gr0 / eta_of(&xi).norm().max(1e-300);
    let mut first = true;
    let mut evaluations = 1;
    for _ in 0..INNER_ITERATIONS {
        let gr = basis.transpose() * &g;
        if gr.norm() <= 1e-13 * g.norm() {
            break;
        }
        let eta = eta_of(&xi);
        let mut h = DMatrix::zeros(resp.n, resp.n);
        for (_, y) in &zeros {
            let phi = resp.phi(y).into_owned();
            let slope = eta.dot(&(&resp.a * &phi)).abs().max(1e-300);
            h += &phi * phi.transpose() * (2.0 * resp.umax / slope);
        }
        let hr = basis.transpose() * h * basis;
        if first && !zeros.is_empty() {
            // With zeros the Hessian sets the scale: start close to Newton's step.
            mu = 1e-6 * hr.diagonal().amax();
        }
        first = false;
        let mut accepted = false;
        for _ in 0..30 {
            if evaluations >= INNER_EVALUATIONS {
                break;
            }
            let mut m = hr.clone();
            for i in 0..m.nrows() {
                m[(i, i)] += mu;
            }
            let Some(step) = m.lu().solve(&(-&gr)) else {
                mu = (mu * 8.0).max(1e-300);
                continue;
            };
            let slope = gr.dot(&step);
            let trial = &xi + &step;
            evaluations += 1;
            let (ft, gt, zt) = resp.objective(&eta_of(&trial));
            if ft.is_finite() && ft <= f + 1e-4 * slope {
                let done = f - ft <= 1e-15 * f.abs();
                xi = trial;
                (f, g, zeros) = (ft, gt, zt);
                mu *= 0.25;
                accepted = !done;
                break;
            }
            mu = (mu * 8.0).max(1e-300);
        }
        if !accepted {
            break;
        }
    }
    f.is_finite().then(|| (f, eta_of(&xi)))
}

/// True when the bang-bang profile `theta` (`[T_1 .. T_n, t_f]`, starting at `+U`), which
/// brings the linear plant with net input `u - bias` to `x_d` at rest, is its minimum-time
/// profile: some `eta` with `eta^T x_d = 1` has a switching function `eta^T phi(t_f - t)`
/// that is positive from the start and changes sign exactly at the switches, to `1e-7` of
/// `t_f`. Then the input maximises `eta^T x(t_f)`, so `x_d` is on the boundary of `R(t_f)`,
/// and no earlier time reaches it (Pontryagin's conditions are sufficient for the linear
/// problem). A cheap check for a warm start: one grid of the impulse response, no search.
pub fn is_minimum_time(system: &System, d: f64, bias: f64, theta: &[f64]) -> bool {
    let Ok(free) = system.with_friction(0.0) else { return false };
    let xd = free.target(d);
    let tf = theta[theta.len() - 1];
    let Some(eta) = costate_through(&free, &xd, theta) else { return false };
    let resp = Response::new(&free, bias, tf);
    let start = eta.dot(&resp.phi(&resp.y[resp.y.len() - 1]));
    let zeros: Vec<f64> = resp.zeros(&eta).iter().rev().map(|(z, _)| tf - z).collect();
    start > 0.0 && zeros.len() == theta.len() - 1 && zeros.iter().zip(theta).all(|(z, t)| (z - t).abs() <= 1e-7 * tf)
}

/// The `eta` with `eta^T x_d = 1` whose switching function `eta^T phi(t_f - t)` vanishes at the
/// switches of `profile` (least squares), for a warm start; `None` if there is none.
fn costate_through(system: &System, xd: &DVector<f64>, profile: &[f64]) -> Option<DVector<f64>> {
    let (n, tf) = (xd.len(), profile[profile.len() - 1]);
    let switches = &profile[..profile.len() - 1];
    let mut rows = DMatrix::zeros(switches.len() + 1, n);
    for (i, &t) in switches.iter().enumerate() {
        let phi = expm(&(system.a() * (tf - t))) * system.b();
        rows.set_row(i, &(phi.transpose() / phi.norm().max(1e-300)));
    }
    rows.set_row(switches.len(), &(xd.transpose() / xd.norm_squared()));
    let mut rhs = DVector::zeros(switches.len() + 1);
    rhs[switches.len()] = 1.0 / xd.norm_squared();
    let eta = rows.svd(true, true).solve(&rhs, 1e-12).ok()?;
    (eta.iter().all(|v| v.is_finite()) && (eta.dot(xd) - 1.0).abs() < 1e-6).then_some(eta)
}

/// An orthonormal basis of the complement of `v` (Gram-Schmidt on the unit vectors).
fn complement(v: &DVector<f64>) -> DMatrix<f64> {
    let n = v.len();
    let mut basis: Vec<DVector<f64>> = vec![v.normalize()];
    for i in 0..n {
        let mut e = DVector::zeros(n);
        e[i] = 1.0;
        for b in &basis {
            let c = b.dot(&e);
            e -= b * c;
        }
        if e.norm() > 1e-8 && basis.len() < n {
            basis.push(e.normalize());
        }
    }
    DMatrix::from_columns(&basis[1..])
}

/// The minimum-time profile `[T_1 .. T_n, t_f]` of `system` with its friction replaced by a
/// constant `bias` of the net input `u - bias` (`0`: the frictionless optimum; `f_c`: the
/// friction-biased profile, in which the pushed mass slides forwards throughout), for
/// displacement `d`, the input starting at `+U`, with as many switches as the optimum has (see
/// the module docs). `warm`, a profile of a nearby problem, gives the start: its `t_f`, and the
/// `eta` whose switching function vanishes at its switches. Not polished: `t_f` is found to
/// about `1e-12` of itself, the switch times are the zeros of the switching function there
/// (where it crosses zero slowly, a few `1e-7` off), for Newton on the exact final state to
/// finish ([`crate::frictionless::polish`]).
pub fn minimum_time_profile(system: &System, d: f64, bias: f64, warm: Option<&[f64]>) -> Result<Vec<f64>, SolveError> {
    let free = system.with_friction(0.0)?;
    let xd = free.target(d);
    let basis = complement(&xd);
    let (umax, m) = (free.u_max(), free.total_mass());
    let fail = |iterations| SolveError::NotConverged { iterations, residual: f64::NAN };
    if !(bias >= 0.0 && bias < umax) {
        return Err(fail(0));
    }
    // The rigid body alone (accelerating with U - bias, braking with U + bias) is faster than
    // the chain.
    let (acc, dec) = ((umax - bias) / m, (umax + bias) / m);
    let rigid = (2.0 * d / (acc * (1.0 + acc / dec))).sqrt() * (1.0 + acc / dec);
    let warm = warm.filter(|w| w.len() >= 2 && w[w.len() - 1] > rigid && w.iter().all(|t| t.is_finite()));
    let mut eta = match warm.and_then(|w| costate_through(&free, &xd, w)) {
        Some(e) => e,
        None => &xd / xd.norm_squared(),
    };
    let eval = |t: f64, eta: &mut DVector<f64>| -> Option<(f64, f64, Response)> {
        let resp = Response::new(&free, bias, t);
        let (g, e) = minimise(&resp, &xd, &basis, eta)?;
        let sigma = e.dot(&resp.phi(&resp.y[resp.y.len() - 1]));
        *eta = e;
        Some((g - 1.0, umax * sigma.abs() - bias * sigma, resp))
    };
    // Bracket T* between a T where the target is out of reach and one where it is inside.
    let (mut lo, mut hi) = (rigid, 0.0f64);
    let (mut t, mut last) = (warm.map_or(rigid, |w| w[w.len() - 1]), None);
    for k in 0..OUTER_ITERATIONS {
        let (h, slope, resp) = eval(t, &mut eta).ok_or_else(|| fail(k))?;
        if h < 0.0 {
            lo = lo.max(t);
        } else {
            hi = if hi > 0.0 { hi.min(t) } else { t };
        }
        last = Some((t, resp));
        let newton = t - h / slope;
        let next = if hi == 0.0 {
            if slope > 0.0 && newton > t && newton < 4.0 * t { newton } else { 1.5 * t }
        } else if slope > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if h.abs() <= 1e-14 || (hi > 0.0 && hi - lo <= 1e-14 * hi) || (next - t).abs() <= 1e-14 * t {
            break;
        }
        t = next;
    }
    let (t, resp) = last.ok_or_else(|| fail(0))?;
    let zeros = resp.zeros(&eta);
    // u(t) = U sign(eta^T phi(T - t)): the switches in t, ascending.
    let mut theta: Vec<f64> = zeros.iter().rev().map(|(z, _)| t - z).collect();
    let start_sign = eta.dot(&resp.phi(&resp.y[resp.y.len() - 1]));
    if !(start_sign > 0.0) || theta.is_empty() {
        return Err(fail(OUTER_ITERATIONS));
    }
    theta.push(t);
    Ok(theta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frictionless::{biased_optimum, frictionless_optimum, linear_final_state};
    use crate::model::SystemParams;

    /// The chain of the module docs, with damping `c`.
    fn damped(c: f64) -> System {
        System::new(SystemParams {
            masses: vec![0.4850768915175451, 2.9981420702426074],
            stiffness: vec![3.0281845461718366],
            damping: vec![c],
            actuated: 2,
            friction: 0.3364195667792836,
            u_max: 0.386342351059731,
            ..Default::default()
        })
        .unwrap()
    }
    const D: f64 = 12.964333888738572;

    fn assert_profile(got: &[f64], want: &[f64], tol: f64) {
        assert_eq!(got.len(), want.len(), "{got:?} against {want:?}");
        for (a, b) in got.iter().zip(want) {
            assert!((a - b).abs() < tol, "{got:?} against {want:?}");
        }
    }

    #[test]
    fn undamped_benchmark_is_the_closed_form_optimum() {
        let s = System::benchmark();
        let theta = minimum_time_profile(&s, 1.0, 0.0, None).unwrap();
        let (closed, _) = frictionless_optimum(&s, 1.0).unwrap();
        assert_profile(&theta, &closed, 1e-8);
    }

    #[test]
    fn a_damped_optimum_with_five_switches_matches_the_independent_reference() {
        // scripts/damped_min_time_reference.py: a linear programme over 1,200 input intervals
        // gives the structure (five switches: a short pulse before t_f), then Newton on the
        // Pontryagin conditions of that structure (scipy's expm, no shared code).
        let want = [10.347457353339461, 11.670481683235282, 12.194312503339432, 21.326462343472226, 21.419558411260137, 21.928768482462939];
        let s = damped(0.1654);
        let theta = minimum_time_profile(&s, D, 0.0, None).unwrap();
        assert_profile(&theta, &want, 1e-9);
        // The solver's frictionless optimum is this one, polished on the exact final state
        // (the continuation in damping from the undamped three-switch optimum ends at a fold).
        let (polished, _) = frictionless_optimum(&s, D).unwrap();
        assert_profile(&polished, &want, 1e-9);
        let (x, _) = linear_final_state(&s.with_friction(0.0).unwrap(), &polished, false);
        assert!((x - s.target(D)).amax() < 1e-11);
        // Twice the damping: three switches again, of another shape (the main switch early,
        // a short pulse at the end).
        // Its first switch is a slow crossing of the switching function, where the zero
        // found is 2.5e-7 off until polished.
        let want = [10.804615773284988, 21.414246749520178, 21.647357509674340, 22.075453066878438];
        let s = damped(0.3308);
        assert_profile(&minimum_time_profile(&s, D, 0.0, None).unwrap(), &want, 1e-6);
        assert_profile(&frictionless_optimum(&s, D).unwrap().0, &want, 1e-9);
    }

    #[test]
    fn three_undamped_masses_get_their_seven_switch_optimum() {
        // scripts/damped_min_time_reference.py (LP, then Newton on the Pontryagin conditions):
        // 5.855973975582758 with seven switches; the multi-start Newton on five switches that
        // `frictionless_optimum` used before stops at an extremal of 8.043.
        let want = [0.526955567603644, 0.673828252441227, 2.565087396902400, 2.927986987791396, 3.290886578680413, 5.182145723141525, 5.329018407979071, 5.855973975582758];
        let k = 3.8466746731134425;
        let params = SystemParams { masses: vec![0.4520127324123644, 3.24032584451719, 0.9791268134389436], stiffness: vec![k, k], actuated: 3, friction: 0.0, u_max: 0.8209015705742091, ..Default::default() };
        let s = System::new(params).unwrap();
        let d = 1.2199436348539794;
        let theta = minimum_time_profile(&s, d, 0.0, None).unwrap();
        assert_profile(&theta, &want, 1e-6);
        assert!((theta[7] - want[7]).abs() < 1e-9, "{theta:?}");
        assert_profile(&frictionless_optimum(&s, d).unwrap().0, &want, 1e-9);
    }

    #[test]
    fn a_warm_start_gives_the_cold_answer() {
        let near = minimum_time_profile(&damped(0.16), D, 0.0, None).unwrap();
        let s = damped(0.1654);
        let cold = minimum_time_profile(&s, D, 0.0, None).unwrap();
        let warm = minimum_time_profile(&s, D, 0.0, Some(&near)).unwrap();
        assert_profile(&warm, &cold, 1e-9);
        // A start with the wrong number of switches (the undamped optimum's three) too.
        let undamped = minimum_time_profile(&damped(0.0), D, 0.0, None).unwrap();
        assert_eq!(undamped.len(), 4);
        assert_profile(&minimum_time_profile(&s, D, 0.0, Some(&undamped)).unwrap(), &cold, 1e-9);
    }

    #[test]
    fn the_biased_optimum_of_an_undamped_chain_is_the_continuations() {
        // biased_optimum continues the undamped chain's profile in the bias by Newton on its
        // three switches; the support function gets there with no start.
        let s = System::benchmark();
        let (start, _) = frictionless_optimum(&s, 14.0).unwrap();
        let (continued, _) = biased_optimum(&s.with_friction(0.0).unwrap(), 14.0, 0.4, &start).unwrap();
        let theta = minimum_time_profile(&s, 14.0, 0.4, None).unwrap();
        assert_profile(&theta, &continued, 1e-8);
    }

    #[test]
    fn the_minimum_time_check_tells_the_optimum_from_another_extremal() {
        // From c = 0.1323 (three switches, as the LP of scripts/damped_min_time_reference.py
        // finds) the three-switch extremal continues to about c = 0.1385, where it folds; on
        // the way it is no longer the optimum, which gains a short pulse from c = 0.1328 on.
        // At c = 0.1358 it reaches the target 0.005 later than the five-switch optimum, and its
        // switching function has two more zeros than it has switches.
        let free = |c: f64| damped(c).with_friction(0.0).unwrap();
        let mut three = frictionless_optimum(&free(0.1323), D).unwrap().0;
        for j in 1..=7 {
            three = crate::frictionless::polish(&free(0.1323 + 0.0005 * j as f64), D, three, 30).unwrap().0;
        }
        let s = free(0.1358);
        let (best, _) = frictionless_optimum(&s, D).unwrap();
        assert_eq!((three.len(), best.len()), (4, 6), "{three:?} {best:?}");
        assert!(three[3] > best[3 + 2] + 4e-3, "{three:?} {best:?}");
        assert!(is_minimum_time(&s, D, 0.0, &best));
        assert!(!is_minimum_time(&s, D, 0.0, &three), "{three:?}");
        // Three masses: the seven-switch optimum passes (test above).
        let k = 3.8466746731134425;
        let params = SystemParams { masses: vec![0.4520127324123644, 3.24032584451719, 0.9791268134389436], stiffness: vec![k, k], actuated: 3, friction: 0.0, u_max: 0.8209015705742091, ..Default::default() };
        let s = System::new(params).unwrap();
        let d = 1.2199436348539794;
        assert!(is_minimum_time(&s, d, 0.0, &frictionless_optimum(&s, d).unwrap().0));
    }

    #[test]
    fn a_bias_outside_the_input_bound_is_refused() {
        let s = System::benchmark();
        assert!(minimum_time_profile(&s, 1.0, 1.0, None).is_err());
        assert!(minimum_time_profile(&s, 1.0, -0.1, None).is_err());
    }
}
