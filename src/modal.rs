//! Transition matrices of an undamped chain from its modes: `e^{A tau}` in closed form,
//! instead of a matrix exponential per segment.
//!
//! Without dampers both flow matrices of the plant are second-order,
//! `A = [[0, I], [-W, 0]]`: sliding `W = M^{-1} K`; stuck (eq. (50)) the same with the row of
//! the actuated mass `s` set to zero (`A^c`: its velocity stays put). For any function `f` of
//! `W`, with `W = S diag(mu) S^{-1}`,
//!
//! `e^{A tau} = [[c(W), s(W)], [-W s(W), c(W)]]`, `c(mu) = cos(sqrt(mu) tau)`,
//! `s(mu) = sin(sqrt(mu) tau) / sqrt(mu)`
//!
//! (both entire in `mu`: `c(0) = 1`, `s(0) = tau`, so the rigid mode needs no Jordan block).
//! Its derivative is `A e^{A tau}` and it is `I` at 0, which is what makes it the exponential.
//! The eigenvectors:
//! - sliding: `S = M^{-1/2} Q`, `S^{-1} = Q^T M^{1/2}` from the symmetric eigenproblem
//!   `M^{-1/2} K M^{-1/2} = Q diag(mu) Q^T` (real, `mu >= 0`, `mu = 0` the rigid mode);
//! - stuck: the chain anchored at mass `s` (mass `s` removed, its springs to ground) has the
//!   symmetric eigenproblem of the other `p - 1` masses, positive definite: its mode shapes,
//!   with 0 at `s`, are eigenvectors of `W^c` (row `s` is zero), and the last one is the
//!   rigid shift of every mass, `mu = 0` (`W 1 = 0`). `S^{-1}` by LU, once per plant.
//!
//! A transition then costs three `p x p` products and `p` sines and cosines, against some 20
//! products of `2p x 2p` matrices for the exponential (the Jacobian of the final state and the
//! costate walk need one per segment). Damped chains keep [`crate::propagation::expm`].

use nalgebra::{DMatrix, DVector};

use crate::model::{System, MAX_MASSES};

/// Largest block size that nalgebra multiplies column by column (above it, `matrixmultiply`'s
/// kernels, whose order of summation differs): [`Modes::transition`] multiplies blocks up to
/// this size itself, in the same order, so bit for bit as nalgebra would.
const SMALL: usize = 5;

/// The modes of one second-order flow matrix `[[0, I], [-W, 0]]`.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Eigenvalues of `W` (squared frequencies; 0 for the rigid mode).
    mu: Vec<f64>,
    /// Eigenvectors of `W` (columns).
    s: DMatrix<f64>,
    /// `S^{-1}`.
    s_inv: DMatrix<f64>,
}

impl Modes {
    /// The modes of the sliding flow `A`, `None` for a damped chain.
    pub fn sliding(system: &System) -> Option<Self> {
        if !system.is_undamped() {
            return None;
        }
        let m = &system.params().masses;
        let eig = system.symmetric_stiffness().symmetric_eigen();
        let mu = eig.eigenvalues.iter().map(|l| l.max(0.0)).collect();
        let (mut s, mut s_inv) = (eig.eigenvectors.clone(), eig.eigenvectors.transpose());
        for (i, mi) in m.iter().enumerate() {
            s.row_mut(i).scale_mut(1.0 / mi.sqrt());
            s_inv.column_mut(i).scale_mut(mi.sqrt());
        }
        Some(Self { mu, s, s_inv })
    }

    /// The modes of the stuck flow `A^c` (mass `s` held), `None` for a damped chain.
    pub fn stuck(system: &System) -> Option<Self> {
        if !system.is_undamped() {
            return None;
        }
        let p = system.masses();
        let held = system.actuated();
        let m = &system.params().masses;
        let free: Vec<usize> = (0..p).filter(|&i| i != held).collect();
        let full = system.symmetric_stiffness();
        let reduced = DMatrix::from_fn(p - 1, p - 1, |i, j| full[(free[i], free[j])]);
        let eig = reduced.symmetric_eigen();
        let mut s = DMatrix::zeros(p, p);
        for (k, col) in eig.eigenvectors.column_iter().enumerate() {
            for (i, &fi) in free.iter().enumerate() {
                s[(fi, k)] = col[i] / m[fi].sqrt();
            }
        }
        s.column_mut(p - 1).fill(1.0);
        let s_inv = s.clone().try_inverse()?;
        let mut mu: Vec<f64> = eig.eigenvalues.iter().map(|l| l.max(0.0)).collect();
        mu.push(0.0);
        Some(Self { mu, s, s_inv })
    }

    /// `e^{A tau}` for this flow (any sign of `tau`).
    pub fn transition(&self, tau: f64) -> DMatrix<f64> {
        let p = self.mu.len();
        let mut f = [(0.0, 0.0); MAX_MASSES];
        for (fk, &mu) in f.iter_mut().zip(&self.mu) {
            *fk = functions(mu, tau);
        }
        // Each block is S diag(g(mu)) S^{-1}, multiplied into its place (no product
        // temporaries: this runs for every segment of every run).
        let mut out = DMatrix::zeros(2 * p, 2 * p);
        let blocks: [(usize, usize, &dyn Fn(usize) -> f64); 3] = [(0, 0, &|k| f[k].0), (0, p, &|k| f[k].1), (p, 0, &|k| -self.mu[k] * f[k].1)];
        if p > SMALL {
            let mut work = self.s.clone();
            for (row, col, g) in blocks {
                for k in 0..p {
                    work.column_mut(k).copy_from(&self.s.column(k));
                    work.column_mut(k).scale_mut(g(k));
                }
                out.view_mut((row, col), (p, p)).gemm(1.0, &work, &self.s_inv, 0.0);
            }
        } else {
            // The same products as nalgebra's gemm at these sizes (column by column, the sum
            // over k in order from k = 0), on the stack and on plain slices.
            let (s, s_inv, n) = (self.s.as_slice(), self.s_inv.as_slice(), 2 * p);
            let mut work = [0.0; SMALL * SMALL];
            let o = out.as_mut_slice();
            for (row, col, g) in blocks {
                for k in 0..p {
                    let gk = g(k);
                    for i in 0..p {
                        work[k * p + i] = s[k * p + i] * gk;
                    }
                }
                for j in 0..p {
                    let sj = &s_inv[j * p..(j + 1) * p];
                    let oj = &mut o[(col + j) * n + row..(col + j) * n + row + p];
                    for i in 0..p {
                        let mut acc = work[i] * sj[0];
                        for k in 1..p {
                            acc = work[k * p + i] * sj[k] + acc;
                        }
                        oj[i] = acc;
                    }
                }
            }
        }
        for j in 0..p {
            for i in 0..p {
                out[(p + i, p + j)] = out[(i, j)];
            }
        }
        out
    }

    /// `int_0^tau e^{A (tau - sigma)} f dsigma` for a forcing `f = [0; f_v]` on the velocities
    /// only (the input and friction of the plant): `[(1 - c(W)) W^{-1} f_v; s(W) f_v]`.
    pub fn forced(&self, f: &DVector<f64>, tau: f64) -> DVector<f64> {
        let p = self.mu.len();
        debug_assert!(f.rows(0, p).iter().all(|&v| v == 0.0), "forcing on a position");
        let phi = &self.s_inv * f.rows(p, p);
        let (mut a, mut b) = (phi.clone(), phi);
        for (k, &mu) in self.mu.iter().enumerate() {
            let (_, sk, gk) = functions3(mu, tau);
            a[k] *= gk;
            b[k] *= sk;
        }
        let mut out = DVector::zeros(2 * p);
        out.rows_mut(0, p).copy_from(&(&self.s * a));
        out.rows_mut(p, p).copy_from(&(&self.s * b));
        out
    }

    /// Velocity `i` of `transition(tau) * x + forced(f, tau)`, bit for bit, without either
    /// matrix: row `p + i` of the transition built with the same products in the same order
    /// (as [`Modes::transition`] does for chains of at most `SMALL` masses), and nalgebra's
    /// order of the matrix-vector sums (column by column from the first). For the searches
    /// that evaluate one velocity many times along a segment (a graze's dip minimum), where
    /// the two matrices and their allocations cost more than the simulation.
    pub fn velocity_after(&self, x: &DVector<f64>, f: &DVector<f64>, tau: f64, i: usize) -> f64 {
        let p = self.mu.len();
        if p > SMALL {
            return (self.transition(tau) * x + self.forced(f, tau))[p + i];
        }
        let (s, s_inv) = (self.s.as_slice(), self.s_inv.as_slice());
        let mut c = [0.0; SMALL];
        let mut sn = [0.0; SMALL];
        let mut mus = [0.0; SMALL];
        for (k, &mu) in self.mu.iter().enumerate() {
            (c[k], sn[k], _) = functions3(mu, tau);
            mus[k] = -mu * sn[k];
        }
        // Row i of S diag(g) (the transition's `work`, formed once), then one entry of the
        // block S diag(g) S^{-1}: that row times column j of S^{-1}.
        let row = |g: &[f64; SMALL]| {
            let mut w = [0.0; SMALL];
            for k in 0..p {
                w[k] = s[k * p + i] * g[k];
            }
            w
        };
        let (wm, wc) = (row(&mus), row(&c));
        let entry = |w: &[f64; SMALL], j: usize| {
            let sj = &s_inv[j * p..(j + 1) * p];
            let mut acc = w[0] * sj[0];
            for k in 1..p {
                acc = w[k] * sj[k] + acc;
            }
            acc
        };
        let xs = x.as_slice();
        // Row p + i of the transition: the (p, 0) block (-mu s), then the (p, p) block (c).
        let mut y = entry(&wm, 0) * xs[0];
        for j in 1..p {
            y = entry(&wm, j) * xs[j] + y;
        }
        for j in 0..p {
            y = entry(&wc, j) * xs[p + j] + y;
        }
        // The forced part's velocity i: S (s(W) S^{-1} f_v).
        let fv = &f.as_slice()[p..];
        let mut b = [0.0; SMALL];
        for (k, bk) in b.iter_mut().enumerate().take(p) {
            let mut phi = s_inv[k] * fv[0];
            for j in 1..p {
                phi = s_inv[j * p + k] * fv[j] + phi;
            }
            *bk = phi * sn[k];
        }
        let mut gamma = s[i] * b[0];
        for k in 1..p {
            gamma = s[k * p + i] * b[k] + gamma;
        }
        y + gamma
    }

    /// `x(tau)` of `x' = A x + f` from `x` (with `f` as in [`Modes::forced`]), into `out`:
    /// in modal coordinates each mode turns through its angle, `O(p^2)`.
    pub fn advance_into(&self, x: &DVector<f64>, f: &DVector<f64>, tau: f64, out: &mut DVector<f64>) {
        let p = self.mu.len();
        assert!(p <= MAX_MASSES && x.len() == 2 * p && f.len() == 2 * p && out.len() == 2 * p, "a state of this chain");
        let (xs, fs) = (x.as_slice(), f.as_slice());
        // S^{-1} q, S^{-1} v, S^{-1} f_v (on the stack: this runs at every event)
        let (mut a, mut b, mut phi) = ([0.0; MAX_MASSES], [0.0; MAX_MASSES], [0.0; MAX_MASSES]);
        let si = self.s_inv.as_slice();
        for j in 0..p {
            let col = &si[j * p..(j + 1) * p];
            let (qj, vj, fj) = (xs[j], xs[p + j], fs[p + j]);
            for k in 0..p {
                a[k] += col[k] * qj;
                b[k] += col[k] * vj;
                phi[k] += col[k] * fj;
            }
        }
        for (k, &mu) in self.mu.iter().enumerate() {
            let (ck, sk, gk) = functions3(mu, tau);
            let (ak, bk) = (a[k], b[k]);
            a[k] = ck * ak + sk * bk + gk * phi[k];
            b[k] = -mu * sk * ak + ck * bk + sk * phi[k];
        }
        let os = out.as_mut_slice();
        os.fill(0.0);
        let sm = self.s.as_slice();
        for k in 0..p {
            let col = &sm[k * p..(k + 1) * p];
            for i in 0..p {
                os[i] += col[i] * a[k];
                os[p + i] += col[i] * b[k];
            }
        }
    }

    /// Modal coordinates `(S^{-1} q, S^{-1} v, S^{-1} f_v)` of a state and a forcing (none:
    /// zero), on the stack.
    fn coordinates(&self, x: &DVector<f64>, f: Option<&DVector<f64>>) -> [[f64; MAX_MASSES]; 3] {
        let p = self.mu.len();
        let (xs, si) = (x.as_slice(), self.s_inv.as_slice());
        let mut out = [[0.0; MAX_MASSES]; 3];
        for j in 0..p {
            let col = &si[j * p..(j + 1) * p];
            let fj = f.map_or(0.0, |f| f[p + j]);
            for k in 0..p {
                out[0][k] += col[k] * xs[j];
                out[1][k] += col[k] * xs[p + j];
                out[2][k] += col[k] * fj;
            }
        }
        out
    }

    /// The rigid mode: the one of least `mu` (0, to rounding, for a free chain).
    fn rigid(&self) -> usize {
        (0..self.mu.len()).min_by(|&i, &j| self.mu[i].total_cmp(&self.mu[j])).unwrap_or(0)
    }

    /// The longest `tau` in `[0, limit]` over which `sigma v_i` (the velocity of mass `i`)
    /// provably stays positive along `x' = A x + f` from `x`; 0 where this bound cannot show
    /// it for any `tau`.
    ///
    /// Each mode's velocity is `b_k(tau) = b_k cos(w_k tau) + g_k sin(w_k tau) / w_k`,
    /// `g_k = phi_k - mu_k a_k`: a vibration of constant amplitude `sqrt(b_k^2 + g_k^2 / mu_k)`,
    /// and for the rigid mode `b_r + g_r tau`, to within `mu_r (|b_r| tau^2 / 2 +
    /// |g_r| tau^3 / 6)` (where rounding leaves `mu_r` not quite 0). So `sigma v_i` is at least
    /// a line less the amplitudes, weighted by the mode shapes at mass `i`, and stays positive
    /// while that line is above them, with a relative margin of [`BOUND_MARGIN`] for rounding.
    pub fn velocity_positive_for(&self, x: &DVector<f64>, f: &DVector<f64>, i: usize, sigma: f64, limit: f64) -> f64 {
        let p = self.mu.len();
        let [a, b, phi] = self.coordinates(x, Some(f));
        let r = self.rigid();
        let shape = |k: usize| self.s[(i, k)];
        let (mu_r, g_r) = (self.mu[r], phi[r] - self.mu[r] * a[r]);
        let mut swing = shape(r).abs() * mu_r * limit * limit * (0.5 * b[r].abs() + g_r.abs() * limit / 6.0);
        for k in (0..p).filter(|&k| k != r) {
            let mu = self.mu[k];
            if !(mu > 0.0) {
                return 0.0;
            }
            let g = phi[k] - mu * a[k];
            swing += shape(k).abs() * (b[k] * b[k] + g * g / mu).sqrt();
        }
        let (start, slope) = (sigma * shape(r) * b[r], sigma * shape(r) * g_r);
        let clear = start - swing - BOUND_MARGIN * (start.abs() + swing + slope.abs() * limit);
        if !(clear > 0.0) {
            0.0
        } else if slope >= 0.0 {
            limit
        } else {
            (clear / -slope).min(limit)
        }
    }

    /// True when the force `gradient . x(tau) + u` provably stays inside `(-level, level)` for
    /// every `tau` in `[0, limit]` along the unforced flow `x' = A x` from `x` (a held mass:
    /// the stuck flow, whose forcing is 0). The gradient sees positions only (an undamped
    /// chain); each mode moves them as `a_k cos(w_k tau) + b_k sin(w_k tau) / w_k`, of
    /// amplitude `sqrt(a_k^2 + b_k^2 / mu_k)`, and the rigid mode (`mu = 0` exactly) as
    /// `a_r + b_r tau`.
    pub fn force_inside_for(&self, x: &DVector<f64>, gradient: &DVector<f64>, u: f64, level: f64, limit: f64) -> bool {
        let p = self.mu.len();
        let [a, b, _] = self.coordinates(x, None);
        let weight = |k: usize| (0..p).map(|j| gradient[j] * self.s[(j, k)]).sum::<f64>();
        let (mut centre, mut drift, mut swing) = (u, 0.0, 0.0);
        for k in 0..p {
            let (mu, w) = (self.mu[k], weight(k));
            if mu == 0.0 {
                centre += w * a[k];
                drift += (w * b[k]).abs();
            } else if mu > 0.0 {
                swing += w.abs() * (a[k] * a[k] + b[k] * b[k] / mu).sqrt();
            } else {
                return false;
            }
        }
        let reach = centre.abs() + drift * limit + swing;
        reach + BOUND_MARGIN * (reach + level) < level
    }

    /// `x(tau)` as [`Modes::advance_into`], and with it `z(tau) = dx(tau)/dr`, `r` a factor on
    /// every stiffness, from `z(0) = z`: `z' = A z + A_r x` with `A_r = dA/dr` (the augmented
    /// system of [`crate::robust`]). Scaling the springs scales `W` to `r W`, so the modes keep
    /// their shapes and `mu` becomes `r mu`: `z` is `z(0)` carried by the flow plus
    /// `mu d/dmu` (at `r = 1`) of each mode's closed-form motion, with
    /// `mu d/dmu c = -(tau / 2) mu s`, `mu d/dmu s = (tau c - s) / 2`,
    /// `mu d/dmu g = (tau / 2) s - g` (`g = (1 - c) / mu`, the forcing's) and
    /// `mu d/dmu (-mu s) = -mu (s + tau c) / 2`. Returns `(x(tau), z(tau))`.
    pub fn advance_with_stiffness_derivative(&self, x: &DVector<f64>, z: &DVector<f64>, f: &DVector<f64>, tau: f64) -> (DVector<f64>, DVector<f64>) {
        let p = self.mu.len();
        assert!(x.len() == 2 * p && z.len() == 2 * p && f.len() == 2 * p, "a state of this chain");
        let to_modes = |v: nalgebra::DVectorView<f64>| &self.s_inv * v;
        let (mut a, mut b, phi) = (to_modes(x.rows(0, p)), to_modes(x.rows(p, p)), to_modes(f.rows(p, p)));
        let (mut za, mut zb) = (to_modes(z.rows(0, p)), to_modes(z.rows(p, p)));
        for (k, &mu) in self.mu.iter().enumerate() {
            let (c, s, g) = functions3(mu, tau);
            let (ak, bk, fk) = (a[k], b[k], phi[k]);
            let half = 0.5 * (tau * c - s);
            let da = -0.5 * tau * mu * s * ak + half * bk + (0.5 * tau * s - g) * fk;
            let db = -0.5 * mu * (s + tau * c) * ak - 0.5 * tau * mu * s * bk + half * fk;
            (a[k], b[k]) = (c * ak + s * bk + g * fk, -mu * s * ak + c * bk + s * fk);
            (za[k], zb[k]) = (c * za[k] + s * zb[k] + da, -mu * s * za[k] + c * zb[k] + db);
        }
        let back = |q: &DVector<f64>, v: &DVector<f64>| {
            let mut out = DVector::zeros(2 * p);
            out.rows_mut(0, p).copy_from(&(&self.s * q));
            out.rows_mut(p, p).copy_from(&(&self.s * v));
            out
        };
        (back(&a, &b), back(&za, &zb))
    }
}

/// Relative margin of the bounds of [`Modes::velocity_positive_for`] and
/// [`Modes::force_inside_for`] against rounding: where a velocity or force comes closer than
/// that to its level, the simulation's exact step-by-step search decides.
const BOUND_MARGIN: f64 = 1e-9;

/// `(cos(sqrt(mu) tau), sin(sqrt(mu) tau) / sqrt(mu))`, continuous at `mu = 0` (`(1, tau)`).
fn functions(mu: f64, tau: f64) -> (f64, f64) {
    let (c, s, _) = functions3(mu, tau);
    (c, s)
}

/// [`functions`] and `(1 - cos(sqrt(mu) tau)) / mu` (`tau^2 / 2` at `mu = 0`), the integral
/// of the second over `[0, tau]`.
fn functions3(mu: f64, tau: f64) -> (f64, f64, f64) {
    let z = mu * tau * tau;
    if z < 1e-8 {
        // Taylor in z: the cosine to z^2 / 24, sin(x) / x to z^2 / 120, (1 - cos x) / x^2 to
        // z^2 / 720 (errors below z^3 / 720)
        (1.0 - z / 2.0 + z * z / 24.0, tau * (1.0 - z / 6.0 + z * z / 120.0), tau * tau * (0.5 - z / 24.0 + z * z / 720.0))
    } else {
        let w = mu.sqrt();
        let (sin, cos) = (w * tau).sin_cos();
        let half = (0.5 * w * tau).sin();
        (cos, sin / w, 2.0 * half * half / mu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::SystemParams;
    use crate::propagation::expm;

    /// Seeded xorshift values, uniform in `[-1, 1)`.
    fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    fn systems() -> Vec<System> {
        let p = |masses: Vec<f64>, stiffness: Vec<f64>, actuated: usize| SystemParams { masses, stiffness, actuated, ..Default::default() };
        [
            p(vec![1.0, 2.0], vec![1.0], 1),
            p(vec![0.2, 4.5], vec![4.0], 2),
            p(vec![1.0, 0.5, 2.0], vec![4.0, 0.3], 2),
            p(vec![1.0; 4], vec![1.0; 3], 1),
            p(vec![0.3, 1.0, 2.0, 0.7, 1.5, 0.1], vec![5.0, 0.1, 2.0, 1.0, 3.0], 4),
        ]
        .into_iter()
        .map(|p| System::new(p).unwrap())
        .collect()
    }

    #[test]
    fn modal_transitions_are_the_exponentials_of_both_flows() {
        // Against the scaling-and-squaring exponential (itself checked against nalgebra's and
        // closed forms in propagation), from tiny to long steps, forwards and backwards.
        for sys in systems() {
            for (modes, a) in [(Modes::sliding(&sys).unwrap(), sys.a()), (Modes::stuck(&sys).unwrap(), sys.a_stuck())] {
                for tau in [0.0, 1e-9, 1e-3, 0.37, 2.0, 17.0, -1.3] {
                    let ours = modes.transition(tau);
                    let theirs = expm(&(a * tau));
                    let err = (&ours - &theirs).amax();
                    assert!(err <= 1e-12 * theirs.amax().max(1.0), "{:?} tau {tau}: error {err:e}", sys.params());
                }
            }
        }
    }

    #[test]
    fn the_transition_is_bit_for_bit_the_block_product_of_nalgebra() {
        // Each block S diag(g(mu)) S^-1 as nalgebra multiplies it (the code before the blocks
        // were multiplied on the stack): the same bits for every chain, two to six masses (six
        // takes nalgebra's own path above SMALL).
        for sys in systems() {
            for modes in [Modes::sliding(&sys).unwrap(), Modes::stuck(&sys).unwrap()] {
                let p = modes.mu.len();
                for tau in [0.0, 1e-9, 1e-3, 0.37, 2.0, 17.0, -1.3] {
                    let f: Vec<(f64, f64)> = modes.mu.iter().map(|&mu| functions(mu, tau)).collect();
                    let mut reference = DMatrix::zeros(2 * p, 2 * p);
                    let blocks: [(usize, usize, &dyn Fn(usize) -> f64); 3] = [(0, 0, &|k| f[k].0), (0, p, &|k| f[k].1), (p, 0, &|k| -modes.mu[k] * f[k].1)];
                    for (row, col, g) in blocks {
                        let mut work = modes.s.clone();
                        for k in 0..p {
                            work.column_mut(k).scale_mut(g(k));
                        }
                        reference.view_mut((row, col), (p, p)).gemm(1.0, &work, &modes.s_inv, 0.0);
                    }
                    for j in 0..p {
                        for i in 0..p {
                            reference[(p + i, p + j)] = reference[(i, j)];
                        }
                    }
                    let ours = modes.transition(tau);
                    assert!(ours.iter().zip(reference.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "{:?} tau {tau}: {ours} vs {reference}", sys.params());
                }
            }
        }
    }

    #[test]
    fn the_event_bounds_hold_on_every_stretch_they_give_and_give_long_ones() {
        // Seeded random states and forcings on every chain of `systems()`: wherever
        // `velocity_positive_for` gives a stretch, `sigma v_s` sampled densely along the exact
        // flow (the modal step, checked above) stays positive on it; wherever
        // `force_inside_for` holds, the force on the held mass stays inside the level on the
        // stuck flow. And the bounds are not empty: each holds in over 100 of the 1,000
        // trials (a quarter of them with a large rigid velocity; levels up to 42).
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        let (mut stretches, mut holds) = (0, 0);
        for sys in systems() {
            let n = sys.dim();
            let (s, q) = (sys.actuated(), sys.velocity_index());
            let (sliding, stuck) = (Modes::sliding(&sys).unwrap(), Modes::stuck(&sys).unwrap());
            let gradient = sys.force_gradient();
            for trial in 0..200 {
                let mut x = DVector::from_fn(n, |_, _| 3.0 * next());
                // a rigid drift of every velocity, large in some trials
                let drift = if trial % 4 == 0 { 10.0 } else { next() };
                for i in 0..sys.masses() {
                    x[sys.masses() + i] += drift;
                }
                let f = sys.b() * (2.0 * next());
                let sigma = if x[q] >= 0.0 { 1.0 } else { -1.0 };
                let limit = 20.0 * next().abs();
                let free = sliding.velocity_positive_for(&x, &f, s, sigma, limit);
                assert!((0.0..=limit).contains(&free));
                if free > 0.0 {
                    stretches += 1;
                    let mut out = DVector::zeros(n);
                    for k in 0..=2000 {
                        sliding.advance_into(&x, &f, free * k as f64 / 2000.0, &mut out);
                        assert!(sigma * out[q] > 0.0, "{:?}: sigma v_s = {} at {} of {free}", sys.params(), sigma * out[q], free * k as f64 / 2000.0);
                    }
                }
                // stuck: the held mass at rest
                x[q] = 0.0;
                let (u, level) = (next(), 2.0 + 40.0 * next().abs());
                if stuck.force_inside_for(&x, &gradient, u, level, limit) {
                    holds += 1;
                    let (mut out, zero) = (DVector::zeros(n), DVector::zeros(n));
                    for k in 0..=2000 {
                        stuck.advance_into(&x, &zero, limit * k as f64 / 2000.0, &mut out);
                        let force = gradient.dot(&out) + u;
                        assert!(force.abs() < level, "{:?}: force {force} against {level}", sys.params());
                    }
                }
            }
        }
        assert!(stretches > 100 && holds > 100, "{stretches} stretches, {holds} holds");
    }

    #[test]
    fn a_velocity_after_a_step_is_the_matrices_product_bit_for_bit() {
        // Modes::velocity_after against transition(tau) x + forced(f, tau), to the bit, on
        // seeded random states, forcings and steps of both flows of chains of 2 to 6 masses.
        let mut next = uniform(0x9e37_79b9_7f4a_7c15);
        let mut compared = 0;
        for sys in systems() {
            let (n, p) = (sys.dim(), sys.masses());
            for (modes, forced) in [(Modes::sliding(&sys).unwrap(), true), (Modes::stuck(&sys).unwrap(), false)] {
                for _ in 0..200 {
                    let x = DVector::from_fn(n, |_, _| 3.0 * next());
                    let f = if forced { sys.b() * (2.0 * next()) } else { DVector::zeros(n) };
                    let tau = 10f64.powf(-9.0 + 10.0 * (0.5 + 0.5 * next()));
                    let full = modes.transition(tau) * &x + modes.forced(&f, tau);
                    for i in 0..p {
                        assert_eq!(modes.velocity_after(&x, &f, tau, i).to_bits(), full[p + i].to_bits(), "{:?} tau {tau} i {i}", sys.params());
                        compared += 1;
                    }
                }
            }
        }
        assert!(compared > 1000, "{compared}");
    }

    #[test]
    fn modal_steps_of_a_state_are_the_exact_flow() {
        // x(tau) with the plant's forcing (sliding: B (u - f_c), stuck: none) against the
        // augmented exponential of eq. (51), and the forced part alone.
        for sys in systems() {
            let n = sys.dim();
            let x = DVector::from_fn(n, |i, _| 0.3 * (i as f64 + 1.0).sin() + if i < n / 2 { 2.0 } else { 0.0 });
            let f = sys.b() * 0.6;
            for (modes, a, f) in [(Modes::sliding(&sys).unwrap(), sys.a(), f.clone()), (Modes::stuck(&sys).unwrap(), sys.a_stuck(), DVector::zeros(n))] {
                for tau in [0.0, 1e-9, 1e-3, 0.37, 2.0, 17.0] {
                    let (phi, gamma) = crate::propagation::augmented_exp(a, &f, tau);
                    let exact = &phi * &x + &gamma;
                    let mut ours = DVector::zeros(n);
                    modes.advance_into(&x, &f, tau, &mut ours);
                    let scale = exact.amax().max(1.0);
                    assert!((&ours - &exact).amax() <= 1e-12 * scale, "{:?} tau {tau}: {ours} vs {exact}", sys.params());
                    assert!((modes.forced(&f, tau) - &gamma).amax() <= 1e-12 * gamma.amax().max(1.0), "{:?} tau {tau}", sys.params());
                }
            }
        }
    }

    #[test]
    fn the_stiffness_derivative_of_a_modal_step_is_the_augmented_flow() {
        // [x; z] over a step of both flows against the exponential of the augmented matrix
        // [[A, 0], [A_r, A]] with the forcing on x (as crate::robust propagated it before),
        // A_r = dA/dr the spring block (stuck: with the held mass's row zero, as A^c has).
        for sys in systems() {
            let (n, p) = (sys.dim(), sys.masses());
            let x = DVector::from_fn(n, |i, _| 0.3 * (i as f64 + 1.0).sin() + if i < p { 2.0 } else { 0.0 });
            let z = DVector::from_fn(n, |i, _| 0.7 * (2.0 * i as f64 + 0.5).cos());
            let f = sys.b() * 0.6;
            for (modes, a, f) in [(Modes::sliding(&sys).unwrap(), sys.a(), f.clone()), (Modes::stuck(&sys).unwrap(), sys.a_stuck(), DVector::zeros(n))] {
                let mut big = DMatrix::zeros(2 * n, 2 * n);
                big.view_mut((0, 0), (n, n)).copy_from(a);
                big.view_mut((n, n), (n, n)).copy_from(a);
                big.view_mut((n + p, 0), (p, p)).copy_from(&a.view((p, 0), (p, p)));
                let mut forcing = DVector::zeros(2 * n);
                forcing.rows_mut(0, n).copy_from(&f);
                for tau in [0.0, 1e-9, 1e-3, 0.37, 2.0, 17.0] {
                    let (phi, gamma) = crate::propagation::augmented_exp(&big, &forcing, tau);
                    let mut w = DVector::zeros(2 * n);
                    w.rows_mut(0, n).copy_from(&x);
                    w.rows_mut(n, n).copy_from(&z);
                    let exact = phi * w + gamma;
                    let (xo, zo) = modes.advance_with_stiffness_derivative(&x, &z, &f, tau);
                    let scale = exact.amax().max(1.0);
                    assert!((&xo - exact.rows(0, n)).amax() <= 1e-12 * scale, "{:?} tau {tau}: x {xo} vs {}", sys.params(), exact.rows(0, n));
                    assert!((&zo - exact.rows(n, n)).amax() <= 1e-11 * scale, "{:?} tau {tau}: z {zo} vs {}", sys.params(), exact.rows(n, n));
                }
            }
        }
    }

    #[test]
    fn damped_chains_have_no_real_modes() {
        let sys = System::new(SystemParams { damping: vec![0.1], ..Default::default() }).unwrap();
        assert!(Modes::sliding(&sys).is_none() && Modes::stuck(&sys).is_none());
    }
}
