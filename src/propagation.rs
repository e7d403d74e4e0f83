//! Exact propagation of `x' = A x + f` (constant `f`) over a segment.
//!
//! Two forms of the same exponential are used:
//! - the augmented matrix exponential of eq. (51),
//!   `exp([[A, f], [0, 0]] t) = [[e^{At}, int_0^t e^{A(t-tau)} f dtau], [0, 1]]`, for whole
//!   segments and cached fixed steps;
//! - its Taylor series on short steps (`||D^-1 A D||_1 tau <= 1` for a balancing diagonal `D`,
//!   18 terms: the remainder is below `1 / 19! < 1e-17` relative, under rounding), which gives
//!   the state as a polynomial in `tau` so that event instants (a velocity reaching zero, a
//!   force reaching the friction level) are found as polynomial roots to machine precision,
//!   the first on each step and none skipped ([`first_descent_root`]).

use nalgebra::{DMatrix, DVector};

/// Number of Taylor terms used on a step of length at most [`max_step`].
/// With `||D^-1 A D||_1 tau <= 1` ([`max_step`]), the remainder is below `1 / 19! < 1e-17`.
pub const TAYLOR_TERMS: usize = 18;

/// `y <- A x + beta y`: the operations of nalgebra's `y.gemv(1.0, a, x, beta)` in its order
/// (column by column, `A_ij x_j + y_i`; with `beta = 0` the old `y` is not read), so bit for
/// bit its result, on plain slices: without the generic strides and checks of the general
/// routine, which cost several times the arithmetic on these 4 x 4 products. They run at
/// every exact step of every simulation, Taylor term and sample. (Out of line: inlined, its
/// 4 x 4 body grew three callers of the wasm build by 0.7 KB, for no measured speed.)
#[inline(never)]
pub(crate) fn gemv(y: &mut DVector<f64>, a: &DMatrix<f64>, x: &DVector<f64>, beta: f64) {
    let n = y.len();
    assert!(a.nrows() == n && a.ncols() == x.len(), "gemv: dimensions mismatch");
    let (ys, xs, cols) = (y.as_mut_slice(), x.as_slice(), a.as_slice());
    // The two-mass chain's 4 x 4 products (the page's default) with their size known to the
    // compiler, which unrolls them; any other size takes the general loop.
    if n == 4 && xs.len() == 4 {
        gemv4(ys, cols, xs, beta)
    } else {
        gemv_general(ys, cols, xs, beta)
    }
}

/// `out <- A x + beta y0` ([`gemv`] on a copy of `y0`): an exact step `e^{A h} x + gamma`, a
/// vector field `A x + f`.
pub(crate) fn affine(out: &mut DVector<f64>, a: &DMatrix<f64>, x: &DVector<f64>, beta: f64, y0: &DVector<f64>) {
    debug_assert!(a.nrows() == out.len() && a.ncols() == x.len() && y0.len() == out.len(), "affine: dimensions mismatch");
    affine_slices(out.as_mut_slice(), a.as_slice(), x.as_slice(), beta, y0.as_slice());
}

/// [`affine`] on plain slices (`a` the matrix's columns; the sampler steps states kept in
/// one buffer).
pub(crate) fn affine_slices(out: &mut [f64], a: &[f64], x: &[f64], beta: f64, y0: &[f64]) {
    // The 4 x 4 case reads `y0` in place of the copy (the same operations: bit for bit).
    if let (Ok(o), Ok(&[x0, x1, x2, x3]), Ok(c), Ok(y)) = (<&mut [f64; 4]>::try_from(&mut *out), <&[f64; 4]>::try_from(x), <&[f64; 16]>::try_from(a), <&[f64; 4]>::try_from(y0)) {
        affine4(o, c, [x0, x1, x2, x3], beta, y);
        return;
    }
    out.copy_from_slice(y0);
    gemv_general(out, a, x, beta);
}

/// [`gemv`] for a 4 x 4 matrix, each entry's sum written out (constant indices: no bounds
/// checks, and no loop for the optimiser to keep, in wasm too).
#[inline(always)]
fn gemv4(ys: &mut [f64], cols: &[f64], xs: &[f64], beta: f64) {
    let (Ok(y), Ok(&[x0, x1, x2, x3]), Ok(c)) = (<&mut [f64; 4]>::try_from(ys), <&[f64; 4]>::try_from(xs), <&[f64; 16]>::try_from(cols)) else {
        unreachable!("sizes checked by gemv")
    };
    let y0 = *y;
    affine4(y, c, [x0, x1, x2, x3], beta, &y0);
}

/// `out <- A x + beta y` for a 4 x 4 `A` (columns `c`), each entry's sum written out: the one
/// body of [`gemv4`] and of [`affine`]'s 4 x 4 case (with `beta = 0`, `y` is not read).
#[inline(always)]
fn affine4(out: &mut [f64; 4], c: &[f64; 16], [x0, x1, x2, x3]: [f64; 4], beta: f64, y: &[f64; 4]) {
    for i in 0..4 {
        let first = if beta == 0.0 { c[i] * x0 } else { c[i] * x0 + beta * y[i] };
        out[i] = c[12 + i] * x3 + (c[8 + i] * x2 + (c[4 + i] * x1 + first));
    }
}

/// [`gemv`] for any size.
fn gemv_general(ys: &mut [f64], cols: &[f64], xs: &[f64], beta: f64) {
    let n = ys.len();
    let Some((&x0, rest)) = xs.split_first() else {
        ys.iter_mut().for_each(|v| *v = if beta == 0.0 { 0.0 } else { *v * beta });
        return;
    };
    let (first, later) = cols.split_at(n);
    if beta == 0.0 {
        ys.iter_mut().zip(first).for_each(|(v, &aij)| *v = aij * x0);
    } else {
        ys.iter_mut().zip(first).for_each(|(v, &aij)| *v = aij * x0 + beta * *v);
    }
    for (col, &xj) in later.chunks_exact(n).zip(rest) {
        ys.iter_mut().zip(col).for_each(|(v, &aij)| *v = aij * xj + *v);
    }
}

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
        product_into(&mut next, 1.0 / k as f64, &term, &a);
        std::mem::swap(&mut term, &mut next);
        sum += &term;
    }
    for _ in 0..s {
        product_into(&mut next, 1.0, &sum, &sum);
        std::mem::swap(&mut sum, &mut next);
    }
    sum
}

/// `out = alpha x y` for the small square matrices of the model (at most 13 x 13), column by
/// column. A general `gemm` packs its operands into freshly allocated buffers on every call,
/// which for matrices this small costs more than the arithmetic (a fifth of a warm solve went
/// to the allocator).
fn product_into(out: &mut DMatrix<f64>, alpha: f64, x: &DMatrix<f64>, y: &DMatrix<f64>) {
    let (n, inner) = (x.nrows(), x.ncols());
    debug_assert!(y.nrows() == inner && out.nrows() == n && out.ncols() == y.ncols());
    if n == 0 || inner == 0 {
        out.fill(0.0);
        return;
    }
    // Column j of the result is the sum of the columns of x weighted by column j of y; the
    // first nonzero weight writes the column (no separate clearing pass, which for these
    // short columns went through a call to memset).
    for (col, ycol) in out.as_mut_slice().chunks_exact_mut(n).zip(y.as_slice().chunks_exact(inner)) {
        let mut written = false;
        for (&ykj, xcol) in ycol.iter().zip(x.as_slice().chunks_exact(n)) {
            let s = alpha * ykj;
            if s == 0.0 {
                continue;
            }
            if written {
                for (o, v) in col.iter_mut().zip(xcol) {
                    *o += s * v;
                }
            } else {
                for (o, v) in col.iter_mut().zip(xcol) {
                    *o = s * v;
                }
                written = true;
            }
        }
        if !written {
            col.fill(0.0);
        }
    }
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
    /// [`max_step`] of `a`: the longest step taken by the Taylor series.
    taylor_step: f64,
}

/// Largest step for Taylor evaluation of `e^{A tau}`: `1 / ||D^-1 A D||_1` for the diagonal
/// scaling `D` of [`balanced_norm`], at most 1. The Taylor polynomial of `e^{A tau} x` is the
/// same in any coordinates, and in the scaled ones (`y = D^-1 x`, `y' = D^-1 A D y`) the
/// remainder of [`TAYLOR_TERMS`] terms is below `1 / 19!` relative, under rounding.
///
/// Until session 30 the bound was `1 / ||A||_1`: a light pushed mass on a stiff spring gives
/// `A` a large spring column (`k / m_1`) beside unit columns (`x' = v`), so that norm exceeds
/// the fastest vibration's frequency, about its square root, by up to 6 times in the page's
/// slider box, and the simulation took that many more steps than it needs. (Until session 26
/// it was half that again, for nothing but the rounding the event search works to.)
pub fn max_step(a: &DMatrix<f64>) -> f64 {
    let norm = balanced_norm(a);
    if norm > 0.0 {
        (1.0 / norm).min(1.0)
    } else {
        1.0
    }
}

/// Power steps of [`balanced_norm`] (it settles in about ten on the page's chains).
const BALANCING_STEPS: usize = 24;

/// Largest ratio of two entries of the scaling `D` of [`balanced_norm`]. The remainder of the
/// Taylor series is below `1 / 19!` of the state's size in the scaled coordinates, so at
/// most this ratio times that, about `eps`, in the plant's own. A chain of the page's slider
/// box needs at most 10 (the frequency of its springs, which weighs velocities against
/// positions); a matrix that only feeds some coordinates (the doubled system of
/// [`crate::reachable`], whose integral block feeds nothing) would otherwise scale those
/// without limit and lose the others' accuracy.
const BALANCING_SPREAD: f64 = 16.0;

/// `min ||D^-1 A D||_1` over positive diagonal `D` with entries within [`BALANCING_SPREAD`]
/// of each other, nearly: the smallest of `||A||_1` and the norms of the scalings met on the
/// way to the optimum. Without the limit that optimum is the spectral radius of `|A|` (the
/// entrywise absolute values), reached by `D = diag(1 / y)` for the left Perron vector `y`
/// of `|A|`: column `i` of the scaled matrix sums to `(y^T |A|)_i / y_i`, and any positive
/// `y` gives such a norm (the Collatz-Wielandt bound). `y` comes from power steps on
/// `|A| + s I`, shifted by the latest norm `s` so that the `+-w` pairs of a chain's spectrum
/// do not stall them, each clamped to the spread. For a chain, `[[0, I], [-M^-1 K, -M^-1 C]]`,
/// this weighs velocities against positions by about the frequency of the springs.
pub fn balanced_norm(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    let mut best = one_norm(a);
    if n > MAX_BALANCED {
        return best;
    }
    let cols = a.as_slice();
    let (mut y, mut z) = ([1.0; MAX_BALANCED], [0.0; MAX_BALANCED]);
    let (y, z) = (&mut y[..n], &mut z[..n]);
    for _ in 0..BALANCING_STEPS {
        let top = y.iter().fold(0.0, |m: f64, &v| m.max(v));
        if !(top > 0.0 && top.is_finite()) {
            break;
        }
        y.iter_mut().for_each(|yi| *yi = (*yi / top).max(1.0 / BALANCING_SPREAD));
        for (zi, col) in z.iter_mut().zip(cols.chunks_exact(n)) {
            *zi = col.iter().zip(y.iter()).map(|(aji, yj)| aji.abs() * yj).sum();
        }
        let norm = z.iter().zip(y.iter()).map(|(zi, yi)| zi / yi).fold(0.0, f64::max);
        if norm < best {
            best = norm;
        }
        y.iter_mut().zip(z.iter()).for_each(|(yi, zi)| *yi = zi + best * *yi);
    }
    best
}

/// Largest matrix [`balanced_norm`] takes: the doubled state of the longest chain.
const MAX_BALANCED: usize = 4 * crate::model::MAX_MASSES;

impl Flow {
    /// Builds the flow and caches the exact step of length `step`.
    pub fn new(a: DMatrix<f64>, f: DVector<f64>, step: f64) -> Self {
        let (phi, gamma) = augmented_exp(&a, &f, step);
        let taylor_step = max_step(&a);
        Self { a, f, step, phi, gamma, taylor_step }
    }

    /// The flow with its exact step of length `step` given (`phi = e^{A step}`, `gamma` its
    /// forced part), computed by the caller in another exact way (the plant's modes), and
    /// [`max_step`] of `a` (the plant keeps it for its two flow matrices).
    pub fn with_step(a: DMatrix<f64>, f: DVector<f64>, step: f64, phi: DMatrix<f64>, gamma: DVector<f64>, taylor_step: f64) -> Self {
        Self { a, f, step, phi, gamma, taylor_step }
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

    /// The cached exact step `e^{A step}`.
    pub fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }

    /// The forced part of the cached step, `int_0^step e^{A (step - s)} f ds`.
    pub fn gamma(&self) -> &DVector<f64> {
        &self.gamma
    }

    /// `x(tau)` from `x(0) = x`, exact. Uses the cached step when `tau` equals it (to 1e-13 relative), the Taylor
    /// series for `tau <= max_step`, and the augmented exponential otherwise.
    pub fn advance(&self, x: &DVector<f64>, tau: f64) -> DVector<f64> {
        if (tau - self.step).abs() <= 1e-13 * self.step {
            &self.phi * x + &self.gamma
        } else if tau.abs() <= self.taylor_step {
            self.taylor(x, tau)
        } else {
            let (phi, gamma) = augmented_exp(&self.a, &self.f, tau);
            phi * x + gamma
        }
    }

    /// In-place [`Flow::advance`]: `x <- x(tau)`, using `scratch` as work space (no allocation
    /// on the cached step nor on a Taylor step: the samplers take one of each per segment).
    // (Out of line: its Taylor and exponential branches are rare in the sampler's walk.)
    #[inline(never)]
    pub fn advance_mut(&self, x: &mut DVector<f64>, tau: f64, scratch: &mut TaylorScratch) {
        if (tau - self.step).abs() <= 1e-13 * self.step {
            affine(&mut scratch.out, &self.phi, x, 1.0, &self.gamma);
            std::mem::swap(x, &mut scratch.out);
        } else if tau.abs() <= self.taylor_step {
            taylor_into(&self.a, &self.f, x, tau, scratch);
            std::mem::swap(x, &mut scratch.out);
        } else {
            let (phi, gamma) = augmented_exp(&self.a, &self.f, tau);
            affine(&mut scratch.out, &phi, x, 1.0, &gamma);
            std::mem::swap(x, &mut scratch.out);
        }
    }

    /// The Taylor series of this flow over `tau` (accurate for `tau <= max_step(A)`).
    pub fn taylor(&self, x: &DVector<f64>, tau: f64) -> DVector<f64> {
        taylor(&self.a, &self.f, x, tau)
    }
}

/// The Taylor series of the flow `x' = A x + f` from `x` over `tau` (accurate for
/// `tau <= max_step(A)`).
pub fn taylor(a: &DMatrix<f64>, f: &DVector<f64>, x: &DVector<f64>, tau: f64) -> DVector<f64> {
    let mut scratch = TaylorScratch::new(x.len());
    taylor_into(a, f, x, tau, &mut scratch);
    scratch.out
}

/// Work vectors of [`taylor_into`], kept by a caller that takes many Taylor steps (the
/// simulation, the certificate) so that a step allocates nothing.
#[derive(Debug, Clone)]
pub struct TaylorScratch {
    /// The result of the last [`taylor_into`] (or of any step written here).
    pub out: DVector<f64>,
    /// The series' terms, sized at the first [`taylor_into`] (an undamped chain steps by its
    /// modes and never needs them: two allocations fewer per simulation).
    d: DVector<f64>,
    next: DVector<f64>,
}

impl TaylorScratch {
    /// Scratch for states of dimension `n`.
    pub fn new(n: usize) -> Self {
        Self { out: DVector::zeros(n), d: DVector::zeros(0), next: DVector::zeros(0) }
    }
}

/// [`taylor`] into `scratch.out`, allocating nothing after its first call.
pub fn taylor_into(a: &DMatrix<f64>, f: &DVector<f64>, x: &DVector<f64>, tau: f64, scratch: &mut TaylorScratch) {
    let TaylorScratch { out, d, next } = scratch;
    if d.len() != x.len() {
        *d = DVector::zeros(x.len());
        *next = DVector::zeros(x.len());
    }
    affine(d, a, x, 1.0, f);
    out.as_mut_slice().copy_from_slice(x.as_slice());
    // Terms shrink at least geometrically in the balanced coordinates of `max_step` (ratio
    // ||D^-1 A D|| tau / k <= 1/2), and in these within the scaling's spread: stop once the last one
    // is below rounding of the result, whose size is that of `x + tau x'` to within a factor
    // e^(1/2) (measured once: two `amax` per term cost as much as the term).
    let size = amax(x).max(tau.abs() * amax(d));
    let mut c = 1.0;
    for k in 1..=TAYLOR_TERMS {
        c *= tau / k as f64;
        out.axpy(c, d, 1.0);
        if k == TAYLOR_TERMS || (c * amax(d)).abs() <= 1e-19 * size {
            break;
        }
        gemv(next, a, d, 0.0);
        std::mem::swap(d, next);
    }
}

/// Largest `|v_i|` (nalgebra's `amax` goes through generic SIMD comparisons, several times
/// slower on these short vectors, and a Taylor step calls this twice per term).
fn amax(v: &DVector<f64>) -> f64 {
    v.as_slice().iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Taylor coefficients (divided by `k!`) of one linear function `row . x(tau)` along the flow
/// `x' = A x + f`, `k = 0 ..= TAYLOR_TERMS`: the polynomials whose roots are the simulation's
/// events (a velocity reaching zero, a force reaching the friction level) and the
/// certificate's switching function. The `k`-th derivative at 0 is
/// `row A^(k-1) (A x + f) = row A^k x + row A^(k-1) f`, so the coefficients are `R x + F`
/// with the matrix `R` of rows `row A^k / k!` (built once per flow) and the forcing's share
/// `F` (once per segment, [`EventRows::forcing`]).
#[derive(Debug, Clone)]
pub struct EventRows {
    /// `(TAYLOR_TERMS + 1) x n`, row `k` = `row A^k / k!`.
    r: DMatrix<f64>,
}

/// The forcing's share of [`EventRows::coefficients`]: `F_0 = 0`, `F_k = row A^(k-1) f / k!`.
pub type Forcing = [f64; TAYLOR_TERMS + 1];

impl EventRows {
    /// The rows of `row . x` for the flow matrix `a`.
    pub fn new(row: &DVector<f64>, a: &DMatrix<f64>) -> Self {
        let n = row.len();
        let at = a.transpose();
        let mut r = DMatrix::zeros(TAYLOR_TERMS + 1, n);
        // row A^k (as a column), each from the last without a product temporary (a plant
        // builds two of these per solve).
        let (mut power, mut next) = (row.clone(), DVector::zeros(n));
        let mut fact = 1.0;
        for k in 0..=TAYLOR_TERMS {
            if k > 0 {
                gemv(&mut next, &at, &power, 0.0);
                std::mem::swap(&mut power, &mut next);
                fact *= k as f64;
            }
            for j in 0..n {
                r[(k, j)] = power[j] / fact;
            }
        }
        Self { r }
    }

    /// `F` for the constant forcing `f` (all zero for `f = 0`).
    pub fn forcing(&self, f: &DVector<f64>) -> Forcing {
        // row A^(k-1) f / k! = (R f)_(k-1) / k
        let rf = self.coefficients(&[0.0; TAYLOR_TERMS + 1], f);
        let mut out = [0.0; TAYLOR_TERMS + 1];
        for k in 1..=TAYLOR_TERMS {
            out[k] = rf[k - 1] / k as f64;
        }
        out
    }

    /// The coefficients `R x + F` at the state `x`, allocating nothing.
    pub fn coefficients(&self, forcing: &Forcing, x: &DVector<f64>) -> [f64; TAYLOR_TERMS + 1] {
        let mut c = *forcing;
        let rs = self.r.as_slice();
        for (j, &xj) in x.iter().enumerate() {
            let col = &rs[j * (TAYLOR_TERMS + 1)..(j + 1) * (TAYLOR_TERMS + 1)];
            for (ck, rk) in c.iter_mut().zip(col) {
                *ck += rk * xj;
            }
        }
        c
    }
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

/// First `tau` in `(0, tau_max]` where the polynomial `g(tau) = sum c_k tau^k` goes from
/// positive to `<= 0`; the start counts as positive when `g(0) = 0` (a stop or a breakaway just
/// happened: only a later crossing is a root), and `Some(0)` is returned when `g(0) < 0` (the
/// level is already crossed).
///
/// No crossing is skipped, however close to another or however shallow, down to rounding: on
/// an interval the Bernstein coefficients of `g` bound it, and their sign changes bound the
/// number of its roots there, with the same parity (Descartes' rule of signs in the Bernstein
/// basis). An interval whose coefficients are all positive has no root; one whose coefficients
/// change sign once and end `<= 0` has exactly one, which [`refine`] brackets to machine
/// precision; any other is halved (de Casteljau) and its left half searched first, so the root
/// found is the first. Halving stops at intervals a few ulps wide, where a dip that does not
/// reach the interval's end is below rounding and does not count.
pub fn first_descent_root(c: &[f64], tau_max: f64) -> Option<f64> {
    let (&c0, higher) = c.split_first()?;
    if !(tau_max > 0.0) {
        return None;
    }
    if c0 < 0.0 {
        return Some(0.0);
    }
    // Quick rejections (most steps). With the tail T_j(tau) = sum_{k>=j} |c_k| tau^k, which
    // grows with tau: first g(tau) >= L(tau) = c_0 + c_1 tau - T_2(tau), concave with
    // L(0) = c_0 >= 0, so L(tau_max) > 0 makes g > 0 on (0, tau_max]; then, where a descent is
    // under way, g(tau) >= p(tau) - T_4(tau_max) with the cubic p of the first four terms, so
    // that the cubic's minimum on [0, tau_max] above the tail makes g > 0 there too.
    if higher.is_empty() {
        return None; // a non-negative constant
    }
    let coefficient = |k: usize| c.get(k).copied().unwrap_or(0.0);
    let (c1, c2, c3) = (coefficient(1), coefficient(2), coefficient(3));
    // T_4(tau_max) = tau^4 (even + tau odd), the even and odd powers summed by Horner in tau^2
    // as two independent chains (one chain of 15 dependent steps was most of the cost of the
    // calls these tests settle)
    let t = tau_max;
    let t2 = t * t;
    let (mut even, mut odd) = (0.0, 0.0);
    for pair in c.get(4..).unwrap_or_default().chunks(2).rev() {
        even = even * t2 + pair[0].abs();
        if let Some(ck) = pair.get(1) {
            odd = odd * t2 + ck.abs();
        }
    }
    let tail4 = t2 * t2 * (even + t * odd);
    if c0 + c1 * t > t2 * (c2.abs() + t * c3.abs()) + tail4 {
        return None;
    }
    if c0 > 0.0 && cubic_minimum(c0, c1, c2, c3, t) > tail4 + 4.0 * f64::EPSILON * (c0 + t * (c1.abs() + t * (c2.abs() + t * c3.abs()))) {
        return None;
    }
    let len = c.len();
    let mut stack = [0.0; BERNSTEIN_LEN];
    let mut heap = Vec::new();
    let b = scratch(&mut stack, &mut heap, len);
    // Bernstein coefficients on [0, tau_max]: with e_k = c_k tau_max^k / C(n, k),
    // b_j = sum_k C(j, k) e_k, the binomial transform (repeated running sums).
    let n = len - 1;
    let mut power = 1.0;
    if len == BERNSTEIN_LEN {
        for ((bk, &ck), &inverse) in b.iter_mut().zip(c).zip(&INVERSE_BINOMIALS) {
            *bk = ck * power * inverse;
            power *= tau_max;
        }
    } else {
        let mut binomial = 1.0;
        for (k, (bk, &ck)) in b.iter_mut().zip(c).enumerate() {
            *bk = ck * power / binomial;
            power *= tau_max;
            binomial = binomial * (n - k) as f64 / (k + 1) as f64;
        }
    }
    match <&mut [f64; BERNSTEIN_LEN]>::try_from(&mut *b) {
        Ok(fixed) => running_sums_fixed(fixed),
        Err(_) => running_sums(b),
    }
    first_root_in(c, b, 0.0, tau_max, 0)
}

/// The least value of `c0 + c1 tau + c2 tau^2 + c3 tau^3` on `[0, t]`: at an end or where
/// its derivative `c1 + 2 c2 tau + 3 c3 tau^2` vanishes inside.
fn cubic_minimum(c0: f64, c1: f64, c2: f64, c3: f64, t: f64) -> f64 {
    let p = |tau: f64| c0 + tau * (c1 + tau * (c2 + tau * c3));
    let mut least = c0.min(p(t));
    let mut inside = |tau: f64| {
        if tau > 0.0 && tau < t {
            least = least.min(p(tau));
        }
    };
    if c3 == 0.0 {
        if c2 != 0.0 {
            inside(-c1 / (2.0 * c2));
        }
    } else {
        let disc = c2 * c2 - 3.0 * c3 * c1;
        if disc >= 0.0 {
            // the roots of 3 c3 tau^2 + 2 c2 tau + c1, without cancellation
            let q = -(c2 + disc.sqrt().copysign(c2));
            inside(q / (3.0 * c3));
            if q != 0.0 {
                inside(c1 / q);
            }
        }
    }
    least
}

/// `b_j <- sum_k C(j, k) b_k`, the binomial transform as `n` rounds of running sums.
fn running_sums(b: &mut [f64]) {
    let n = b.len() - 1;
    for r in 1..=n {
        for j in (r..=n).rev() {
            b[j] += b[j - 1];
        }
    }
}

/// [`running_sums`] on the event polynomials' length: the same additions in the same order,
/// with the length known to the compiler, which drops the bounds checks and unrolls (the
/// slice version spent most of the time of a root search).
fn running_sums_fixed(b: &mut [f64; BERNSTEIN_LEN]) {
    for r in 1..BERNSTEIN_LEN {
        for j in (r..BERNSTEIN_LEN).rev() {
            b[j] += b[j - 1];
        }
    }
}

/// Coefficients kept on the stack by [`first_descent_root`] (longer polynomials use the heap).
const BERNSTEIN_LEN: usize = TAYLOR_TERMS + 1;

/// `1 / C(TAYLOR_TERMS, k)`, `k = 0 ..= TAYLOR_TERMS`, for the Bernstein conversion of the
/// event polynomials (a chain of divisions per step otherwise).
const INVERSE_BINOMIALS: [f64; BERNSTEIN_LEN] = {
    let mut out = [0.0; BERNSTEIN_LEN];
    let mut binomial: u64 = 1;
    let mut k = 0;
    while k < BERNSTEIN_LEN {
        out[k] = 1.0 / binomial as f64;
        binomial = binomial * (TAYLOR_TERMS - k) as u64 / (k + 1) as u64;
        k += 1;
    }
    out
};

/// Deepest halving in [`first_root_in`]: `2^-60` of a step is far below an ulp of the time.
const MAX_HALVINGS: usize = 60;

/// `len` scratch values, on `stack` when they fit, else on `heap`.
fn scratch<'a, const N: usize>(stack: &'a mut [f64; N], heap: &'a mut Vec<f64>, len: usize) -> &'a mut [f64] {
    if len <= N {
        &mut stack[..len]
    } else {
        heap.resize(len, 0.0);
        heap
    }
}

/// First root of `g` (power coefficients `c`) in `(lo, hi]`, given its Bernstein coefficients
/// `b` on `[lo, hi]` with `b_0 = g(lo) >= 0`; see [`first_descent_root`].
fn first_root_in(c: &[f64], b: &[f64], lo: f64, hi: f64, halvings: usize) -> Option<f64> {
    let n = b.len() - 1;
    // Sign changes of b_1 .. b_n after b_0 (counted positive); a zero counts as non-positive,
    // so "no change" certifies g > 0 on (lo, hi].
    let mut changes = 0;
    let mut positive = true;
    for &bj in &b[1..] {
        if (bj > 0.0) != positive {
            changes += 1;
            positive = !positive;
        }
    }
    let end_crossed = !(b[n] > 0.0);
    if changes == 0 {
        return None;
    }
    if changes == 1 {
        // (one change from positive: the end is crossed) Newton starts where the control
        // polygon crosses zero, within the square of the interval of the root (a step or two
        // of Newton fewer than from the interval's end).
        let j = 1 + b[1..].iter().position(|&bj| !(bj > 0.0)).unwrap_or(n - 1);
        let s = (j - 1) as f64 + b[j - 1] / (b[j - 1] - b[j]);
        return Some(refine_from(c, lo, hi, lo + (hi - lo) * (s / n as f64)));
    }
    let mid = 0.5 * (lo + hi);
    if halvings >= MAX_HALVINGS || !(mid > lo && mid < hi) || hi - lo <= 16.0 * f64::EPSILON * hi {
        return if end_crossed { Some(refine(c, lo, hi)) } else { None };
    }
    // de Casteljau at the midpoint: the left half's coefficients are the first entries of the
    // successive averages, the right half's the last (left in place in `right`).
    if let Ok(fixed) = <&[f64; BERNSTEIN_LEN]>::try_from(b) {
        let (left, right) = de_casteljau_fixed(fixed);
        return first_root_in(c, &left, lo, mid, halvings + 1).or_else(|| first_root_in(c, &right, mid, hi, halvings + 1));
    }
    let mut stack = [0.0; 2 * BERNSTEIN_LEN];
    let mut heap = Vec::new();
    let (left, right) = scratch(&mut stack, &mut heap, 2 * b.len()).split_at_mut(b.len());
    right.copy_from_slice(b);
    left[0] = b[0];
    for r in 1..=n {
        for j in 0..=n - r {
            right[j] = 0.5 * (right[j] + right[j + 1]);
        }
        left[r] = right[0];
    }
    first_root_in(c, left, lo, mid, halvings + 1).or_else(|| first_root_in(c, right, mid, hi, halvings + 1))
}

/// The midpoint split of [`first_root_in`] on the event polynomials' length: the same
/// averages in the same order, with the length known to the compiler (no bounds checks,
/// unrolled; the slice version was most of the cost of a subdivision).
fn de_casteljau_fixed(b: &[f64; BERNSTEIN_LEN]) -> ([f64; BERNSTEIN_LEN], [f64; BERNSTEIN_LEN]) {
    let n = BERNSTEIN_LEN - 1;
    let mut right = *b;
    let mut left = [0.0; BERNSTEIN_LEN];
    left[0] = b[0];
    for r in 1..=n {
        for j in 0..=n - r {
            right[j] = 0.5 * (right[j] + right[j + 1]);
        }
        left[r] = right[0];
    }
    (left, right)
}

/// Most Newton steps [`refine`] takes before it only bisects (Newton from inside the
/// bracket converges in a handful of steps on these short, smooth pieces).
const NEWTON_STEPS: usize = 12;

/// Root of `g` in `(a, b]`, given `g(a) > 0 >= g(b)` (or `a` the start, where `g(0) = 0`):
/// the right end of that bracket once it is narrowed to at most `8 eps b`, or an iterate where
/// `g` evaluates to exactly 0 (the root to rounding).
///
/// The right end of a closed bracket is a point where `g` was evaluated `<= 0` (the event is
/// never taken before its instant) and within rounding of the root. Safeguarded Newton alone
/// does not close the bracket: on a convex descent it converges from the left, where `g > 0`,
/// and its iterates never move `b` from the end of the interval the root was isolated in. So
/// once a Newton step is below the tolerance the next iterate is placed that tolerance across
/// the root; Newton steps that leave the bracket, and all after [`NEWTON_STEPS`], bisect (which
/// also copes with rounding noise near the root).
pub(crate) fn refine(c: &[f64], a: f64, b: f64) -> f64 {
    refine_from(c, a, b, b)
}

/// [`refine`] with Newton's first iterate `start` (in `(a, b]`; else the end `b`).
fn refine_from(c: &[f64], mut a: f64, mut b: f64, start: f64) -> f64 {
    let mut t = if start > a && start <= b { start } else { b };
    // Bisection alone narrows any bracket in [0, b] to 8 eps b within 50 halvings.
    for i in 0..NEWTON_STEPS + 64 {
        let (g, dg) = poly_eval(c, t);
        if g == 0.0 {
            // The root itself (to rounding): nothing left to bracket. Going on would find
            // Newton's next iterate equal to `t`, outside the open bracket, and bisect the
            // whole interval left of it, where `g > 0`, one halving at a time.
            return t;
        }
        if g > 0.0 {
            a = t;
        } else {
            b = t;
        }
        let tol = 4.0 * f64::EPSILON * b;
        if b - a <= 2.0 * tol {
            break;
        }
        let bisection = 0.5 * (a + b);
        let newton = if i < NEWTON_STEPS && dg != 0.0 { t - g / dg } else { f64::NAN };
        t = if !(newton > a && newton < b) {
            bisection
        } else if (newton - t).abs() > tol {
            newton
        } else {
            // Converged from one side: step across the root to close the bracket.
            let across = if g > 0.0 { newton + tol } else { newton - tol };
            if across > a && across < b {
                across
            } else {
                bisection
            }
        };
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::System;

    #[test]
    fn the_balanced_norm_of_a_chain_is_about_its_fastest_frequency() {
        // Two masses on a spring vibrate at w = sqrt(k (1/m1 + 1/m2)), the spectral radius of
        // A: no norm is below it, and the balanced one is within 1% of it, where ||A||_1 is
        // 1 + k (1/m1 + 1/m2) (the spring column) once that exceeds 1: 6 times w for a light
        // pushed mass on a stiff spring (m1 = 0.13, m2 = 4.17, k = 4.14, a slow point of the
        // page's slider box).
        for (m1, m2, k) in [(1.0, 2.0, 1.0), (0.128, 4.174, 4.142), (0.279, 4.557, 1.993), (4.0, 4.5, 0.1), (0.1, 0.1, 5.0)] {
            let s = System::new(crate::model::SystemParams { masses: vec![m1, m2], stiffness: vec![k], ..Default::default() }).unwrap();
            let w: f64 = (k * (1.0 / m1 + 1.0 / m2)).sqrt();
            let balanced = balanced_norm(s.a());
            assert!(balanced >= w * (1.0 - 1e-12) && balanced <= 1.01 * w, "m = {m1}, {m2}, k = {k}: balanced {balanced}, w {w}");
        }
    }

    #[test]
    fn gemv_gives_the_bits_of_nalgebras_gemv() {
        // Seeded pseudo-random matrices of every size from 1 to 8 (4 takes the written-out
        // path), with beta 0 (the old y, here NaN, is not read), 1 and others.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        for n in 1..=8 {
            for beta in [0.0, 1.0, -0.7, 2.5] {
                let a = DMatrix::from_fn(n, n, |_, _| next());
                let x = DVector::from_fn(n, |_, _| next());
                let y0 = DVector::from_fn(n, |_, _| if beta == 0.0 { f64::NAN } else { next() });
                let mut theirs = y0.clone();
                theirs.gemv(1.0, &a, &x, beta);
                let mut ours = y0.clone();
                gemv(&mut ours, &a, &x, beta);
                assert!(ours.iter().zip(theirs.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "n {n} beta {beta}: {ours} vs {theirs}");
            }
        }
    }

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
    fn descent_root_of_a_convex_descent_is_exact_not_the_end_of_its_piece() {
        // g(t) = e^{-lambda t} - level is convex and decreasing: Newton from the end of the
        // piece overshoots to the left of the root and then converges from the side where
        // g > 0, so a bracket that is not closed from the right would leave the piece end as
        // the answer. Its root is ln(1 / level) / lambda.
        let lambda = 3.0;
        let mut base = [0.0; TAYLOR_TERMS + 1];
        let mut term = 1.0;
        for (k, ck) in base.iter_mut().enumerate() {
            if k > 0 {
                term *= -lambda / k as f64;
            }
            *ck = term;
        }
        for i in 1..400 {
            let level = 0.5 + 0.3 * i as f64 / 400.0;
            let mut c = base;
            c[0] -= level;
            let expect = (1.0 / level).ln() / lambda;
            // tau_max 0.5: lambda tau_max = 1.5, the 18-term series is exact to 2e-14 (the 19th term)
            let r = first_descent_root(&c, 0.5).unwrap();
            assert!(poly_eval(&c, r).0 <= 0.0, "level {level}: g(root) > 0");
            assert!((r - expect).abs() <= 1e-12 * expect, "level {level}: root {r}, expected {expect}");
            // the bracket is closed: just before the returned point g is still positive
            assert!(poly_eval(&c, r * (1.0 - 16.0 * f64::EPSILON)).0 > 0.0, "level {level}: root {r} not tight");
        }
    }

    #[test]
    fn event_rows_give_the_taylor_polynomial_of_the_event_function() {
        // row . x(tau) along x' = A x + f, from the exact flow, against the polynomial of
        // EventRows (R x + F), on a damped three-mass chain and several states and steps.
        let s = System::new(crate::model::SystemParams {
            masses: vec![1.0, 0.5, 2.0],
            stiffness: vec![4.0, 3.0],
            damping: vec![0.3, 0.1],
            ..Default::default()
        })
        .unwrap();
        let a = s.a();
        let f = s.b() * 0.7;
        let row = DVector::from_vec(vec![0.2, -1.0, 0.5, 1.5, 0.0, -0.3]);
        let rows = EventRows::new(&row, a);
        let forcing = rows.forcing(&f);
        let h = max_step(a);
        for (i, x) in [vec![0.0; 6], vec![0.3, -0.2, 0.5, 0.1, 1.0, -2.0], vec![5.0, 5.1, 4.9, 0.0, 0.2, -0.1]].into_iter().enumerate() {
            let x = DVector::from_vec(x);
            let c = rows.coefficients(&forcing, &x);
            for tau in [0.0, 0.3 * h, h] {
                let (phi, gamma) = augmented_exp(a, &f, tau);
                let exact = row.dot(&(phi * &x + gamma));
                let poly = poly_eval(&c, tau).0;
                assert!((poly - exact).abs() <= 1e-14 * (1.0 + exact.abs()), "state {i}, tau {tau}: {poly} vs {exact}");
            }
        }
    }

    #[test]
    fn a_root_evaluated_exactly_is_returned_as_it_is() {
        // g(t) = 0.5 - t has the exact root 0.5 (a power of two): Newton lands on it, g = 0
        // there, and refine returns it at once (before, it bisected its way back to it from
        // the left); the early exit must give exactly the root.
        let c = [0.5, -1.0];
        assert_eq!(first_descent_root(&c, 1.0), Some(0.5));
        assert_eq!(refine(&c, 0.0, 1.0), 0.5);
    }

    #[test]
    fn descent_root_finds_a_dip_between_rising_ends() {
        // g(t) = (t - 0.1)(t - 0.15)(t + 0.01) rises at 0 and at 0.25 and is positive at both,
        // but dips below zero on (0.1, 0.15): a scan of values and slopes at the ends of
        // quarter steps would step over it. Its first root is 0.1.
        let mut c = [0.0; TAYLOR_TERMS + 1];
        c[..4].copy_from_slice(&[0.00015, 0.0125, -0.24, 1.0]);
        let r = first_descent_root(&c, 1.0).unwrap();
        assert!((r - 0.1).abs() < 1e-15, "{r}");
    }

    #[test]
    fn descent_root_resolves_grazing_down_to_rounding() {
        // (t - 1/4)^2 + d touches zero for d = 0: no root for d > 0, roots at 1/4 -+ sqrt(-d)
        // for d < 0, however small (d a power of two, so the coefficients are exact). Rounding
        // of g near its minimum (eps / 16) limits the root to about eps / (32 sqrt(-d)).
        for d in [2f64.powi(-20), 2f64.powi(-40), 2f64.powi(-50)] {
            let c = [0.0625 + d, -0.5, 1.0];
            assert_eq!(first_descent_root(&c, 0.5), None, "d = {d}");
            let c = [0.0625 - d, -0.5, 1.0];
            let r = first_descent_root(&c, 0.5).unwrap();
            let expect = 0.25 - d.sqrt();
            let tol = 1e-15 + f64::EPSILON / d.sqrt();
            assert!((r - expect).abs() <= tol, "d = {d}: {r} vs {expect}");
        }
    }

    #[test]
    fn descent_root_at_the_start_and_before_it() {
        // g(0) = 0 rising: the start is not a root; g(0) < 0: the level is already crossed.
        let c = [0.0, 1.0, -2.0];
        assert!((first_descent_root(&c, 1.0).unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(first_descent_root(&[-1e-18, 1.0], 1.0), Some(0.0));
        assert_eq!(first_descent_root(&[], 1.0), None);
        assert_eq!(first_descent_root(&[1.0, -2.0], f64::NAN), None);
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

