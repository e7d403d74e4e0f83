//! Damped Newton's method with a bounded number of iterations, shared by the frictionless and
//! the friction solvers.

use nalgebra::{DMatrix, DVector};

/// What Newton's method ended with.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonOutcome {
    pub theta: Vec<f64>,
    /// Largest component of the residual at `theta`.
    pub residual: f64,
    pub iterations: usize,
    pub converged: bool,
    /// The last freshly evaluated Jacobian, for warm starts of a nearby problem.
    pub jacobian: Option<DMatrix<f64>>,
}

/// Solves `r(theta) = 0` for square systems.
///
/// `eval(theta, with_jacobian)` returns the residual and, when asked, the Jacobian, or `None`
/// when `theta` is not admissible (the step is then shortened). Each iteration takes the
/// Newton step (least-squares through an SVD, so a near-singular Jacobian at a structure change
/// does not blow up) and halves it until the residual decreases. Stops when the largest
/// residual component is at most `tol`, or after `max_iter` iterations.
///
/// With `broyden`, the Jacobian is evaluated once and then updated by Broyden's rank-one
/// formula after each full step; it is evaluated afresh whenever a full step is refused.
/// That saves the `2p` extra simulations of a finite-difference Jacobian per iteration.
/// `jacobian0`, when given (a nearby problem's last Jacobian), is used instead of the first
/// evaluation; like a Broyden update it is replaced by a fresh evaluation as soon as its full
/// step is refused.
pub fn newton<F>(mut eval: F, theta0: Vec<f64>, tol: f64, max_iter: usize, broyden: bool, jacobian0: Option<DMatrix<f64>>) -> NewtonOutcome
where
    F: FnMut(&[f64], bool) -> Option<(DVector<f64>, Option<DMatrix<f64>>)>,
{
    let mut theta = theta0;
    let Some((mut r, _)) = eval(&theta, false) else {
        return NewtonOutcome { theta, residual: f64::INFINITY, iterations: 0, converged: false, jacobian: None };
    };
    let mut norm = r.amax();
    let mut iterations = 0;
    let n = theta.len();
    let mut jac: Option<DMatrix<f64>> = jacobian0.filter(|j| j.nrows() == r.len() && j.ncols() == n);
    let mut last: Option<DMatrix<f64>> = None;
    while norm > tol && iterations < max_iter {
        iterations += 1;
        let fresh = jac.is_none();
        let j = match jac.take() {
            Some(j) => j,
            None => match eval(&theta, true) {
                Some((_, Some(j))) => j,
                _ => break,
            },
        };
        if fresh {
            last = Some(j.clone());
        }
        let Some(delta) = newton_step(&j, &r) else { break };
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..12 {
            let trial: Vec<f64> = theta.iter().zip(delta.iter()).map(|(t, d)| t + alpha * d).collect();
            if let Some((rt, _)) = eval(&trial, false) {
                let nt = rt.amax();
                if nt < norm * (1.0 - 1e-4 * alpha) || nt <= tol {
                    if broyden && alpha == 1.0 {
                        // J += (dr - J dtheta) dtheta^T / |dtheta|^2
                        let dr = &rt - &r;
                        let dd = delta.norm_squared();
                        if dd > 0.0 {
                            jac = Some(&j + (dr - &j * &delta) * delta.transpose() / dd);
                        }
                    }
                    theta = trial;
                    r = rt;
                    norm = nt;
                    accepted = true;
                    break;
                }
            }
            if !fresh {
                // A stale Jacobian (Broyden's update or `jacobian0`): re-evaluate rather than
                // creep along its direction.
                break;
            }
            alpha *= 0.5;
        }
        if !accepted && fresh {
            break;
        }
    }
    NewtonOutcome { theta, residual: norm, iterations, converged: norm <= tol, jacobian: last }
}

/// Smallest ratio of the smallest to the largest pivot of the LU factors for which
/// [`newton_step`] trusts them; below it the step goes through an SVD.
const LU_PIVOT_RATIO: f64 = 1e-10;

/// The Newton step `delta` with `J delta = -r`: by LU with partial pivoting when its pivots
/// show `J` to be safely regular (a square system far from singular, the usual case, where
/// this is the same step at a fraction of the cost of an SVD), else least squares through an
/// SVD that ignores singular values below `1e-13` of the largest (near a structure change).
fn newton_step(j: &DMatrix<f64>, r: &DVector<f64>) -> Option<DVector<f64>> {
    if j.is_square() {
        let lu = j.clone().lu();
        let pivots = lu.u().diagonal().map(f64::abs);
        let (lo, hi) = (pivots.min(), pivots.max());
        if hi.is_finite() && lo > LU_PIVOT_RATIO * hi {
            if let Some(delta) = lu.solve(&(-r)) {
                if delta.iter().all(|v| v.is_finite()) {
                    return Some(delta);
                }
            }
        }
    }
    let svd = j.clone().svd(true, true);
    let smax = svd.singular_values.max();
    svd.solve(&(-r), smax * 1e-13).ok()
}

/// Forward-difference Jacobian of `f` at `theta` (columns), given `f(theta) = r0`.
/// Returns `None` when a perturbed point is not admissible.
pub fn forward_jacobian<F>(mut f: F, theta: &[f64], r0: &DVector<f64>, rel_step: f64) -> Option<DMatrix<f64>>
where
    F: FnMut(&[f64]) -> Option<DVector<f64>>,
{
    let mut j = DMatrix::zeros(r0.len(), theta.len());
    for k in 0..theta.len() {
        j.set_column(k, &difference(&mut f, theta, r0, rel_step, k)?);
    }
    Some(j)
}

/// [`forward_jacobian`] of a `Sync` function, its columns shared out between this thread and
/// the helper ([`crate::parallel::share`]: where `f` resumes a run from the unknown before the
/// perturbed one, as the solver's do, the first columns cost most): the same differences, so
/// the same matrix.
pub fn forward_jacobian_parallel(f: &(dyn Fn(&[f64]) -> Option<DVector<f64>> + Sync), theta: &[f64], r0: &DVector<f64>, rel_step: f64) -> Option<DMatrix<f64>> {
    let mut column = |k: usize, _: &dyn Fn() -> bool| difference(&mut |p: &[f64]| f(p), theta, r0, rel_step, k);
    let mut other = column;
    let columns = crate::parallel::share(theta.len(), &mut column, &mut other, &|c: &Option<DVector<f64>>| c.is_none());
    let mut j = DMatrix::zeros(r0.len(), theta.len());
    for (k, c) in columns.iter().enumerate() {
        j.set_column(k, c.as_ref()?.as_ref()?);
    }
    Some(j)
}

/// Column `k` of [`forward_jacobian`] (`f` behind `dyn`: one copy of this for every caller,
/// and the wasm build stays small).
fn difference(f: &mut dyn FnMut(&[f64]) -> Option<DVector<f64>>, theta: &[f64], r0: &DVector<f64>, rel_step: f64, k: usize) -> Option<DVector<f64>> {
    let mut pert = theta.to_vec();
    let h = rel_step * theta[k].abs().max(1.0);
    // Forwards, falling back to the other side where that is not admissible.
    let mut sign = 1.0;
    pert[k] = theta[k] + h;
    let r = match f(&pert) {
        Some(r) => r,
        None => {
            sign = -1.0;
            pert[k] = theta[k] - h;
            f(&pert)?
        }
    };
    Some((r - r0) / (sign * h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_nonlinear_system() {
        // x^2 + y^2 = 4, x y = 1 has a root near (1.932, 0.5176).
        let f = |t: &[f64]| Some(DVector::from_vec(vec![t[0] * t[0] + t[1] * t[1] - 4.0, t[0] * t[1] - 1.0]));
        let out = newton(
            |t, jac| {
                let r = f(t)?;
                let j = if jac { forward_jacobian(f, t, &r, 1e-7) } else { None };
                Some((r, j))
            },
            vec![2.0, 0.3],
            1e-13,
            30,
            false,
            None,
        );
        assert!(out.converged, "{out:?}");
        let (x, y) = (out.theta[0], out.theta[1]);
        let expect_x = ((4.0 + 12f64.sqrt()) / 2.0).sqrt();
        assert!((x - expect_x).abs() < 1e-12 && (y - 1.0 / expect_x).abs() < 1e-12);
    }

    #[test]
    fn the_lu_step_is_the_svd_step_and_a_singular_jacobian_takes_least_squares() {
        // A regular system: the LU step solves it; a rank-one one: the SVD's minimum-norm
        // least-squares step (for J = [[1, 1], [1, 1]], r = (-2, -2): delta = (1, 1)).
        let j = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, -1.0, 0.0, 2.0, 5.0]);
        let r = DVector::from_vec(vec![1.0, -2.0, 0.5]);
        let delta = newton_step(&j, &r).unwrap();
        assert!((&j * &delta + &r).amax() < 1e-14);
        let svd = j.clone().svd(true, true).solve(&(-&r), 1e-13).unwrap();
        assert!((&delta - svd).amax() < 1e-14);
        let singular = DMatrix::from_element(2, 2, 1.0);
        let delta = newton_step(&singular, &DVector::from_vec(vec![-2.0, -2.0])).unwrap();
        assert!((delta[0] - 1.0).abs() < 1e-14 && (delta[1] - 1.0).abs() < 1e-14, "{delta}");
    }

    #[test]
    fn the_parallel_difference_jacobian_is_the_serial_one_bit_for_bit() {
        // f(x) = (x0 x1 - sin x2, e^{x1} + x0^3 x2, x2 / (1 + x0^2)), refused (None) where
        // x1 > 1.3: the second column then steps backwards, in both versions.
        let f = |x: &[f64]| (x[1] <= 1.3).then(|| DVector::from_vec(vec![x[0] * x[1] - x[2].sin(), x[1].exp() + x[0].powi(3) * x[2], x[2] / (1.0 + x[0] * x[0])]));
        for theta in [vec![0.3, -1.2, 2.5], vec![1.7, 1.3, -0.4]] {
            let r0 = f(&theta).unwrap();
            let serial = forward_jacobian(f, &theta, &r0, 1e-7).unwrap();
            let parallel = forward_jacobian_parallel(&f, &theta, &r0, 1e-7).unwrap();
            assert_eq!(serial, parallel);
            assert!((serial[(0, 0)] - theta[1]).abs() < 1e-5);
        }
        // a point refused on both sides of one unknown gives no Jacobian, in both
        let g = |x: &[f64]| (x[0] == 0.5).then(|| DVector::from_vec(vec![x[0], x[1]]));
        let theta = [0.5, 2.0];
        let r0 = g(&theta).unwrap();
        assert!(forward_jacobian(g, &theta, &r0, 1e-7).is_none());
        assert!(forward_jacobian_parallel(&g, &theta, &r0, 1e-7).is_none());
    }

    #[test]
    fn reports_non_convergence() {
        // x^2 + 1 = 0 has no real root.
        let out = newton(|t, _| Some((DVector::from_vec(vec![t[0] * t[0] + 1.0]), Some(DMatrix::from_element(1, 1, 2.0 * t[0])))), vec![0.5], 1e-12, 20, false, None);
        assert!(!out.converged);
        assert!(out.iterations <= 20);
    }
}
