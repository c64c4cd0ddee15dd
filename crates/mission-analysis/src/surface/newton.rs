//! The penalized binomial likelihood of the success surface and its Newton
//! (IRLS) maximization at fixed smoothing parameters.

use nalgebra::{DMatrix, DVector};

use super::SurfaceError;
use super::bspline::Basis1d;

/// A ridge `RIDGE * |beta|^2 / 2` added to the penalty: it leaves a fit to
/// data of both outcomes unchanged in practice (coefficients are logits of
/// order 10, the likelihood's curvature at least of order 1e-3), and keeps
/// the optimum finite when a linear function of `(P_A, eps)` separates
/// successes from failures (the difference penalties do not see such a
/// function).
pub(super) const RIDGE: f64 = 1e-6;

/// Newton iterations stop when the Newton decrement `g' H^{-1} g / 2` (the
/// predicted gain of the penalized log-likelihood) is below this.
const DECREMENT_TOL: f64 = 1e-9;

/// `ln(1 + e^eta)` without overflow.
pub(super) fn softplus(eta: f64) -> f64 {
    eta.max(0.0) + (-eta.abs()).exp().ln_1p()
}

/// The logistic function `1 / (1 + e^-eta)`.
pub(super) fn logistic(eta: f64) -> f64 {
    if eta >= 0.0 {
        1.0 / (1.0 + (-eta).exp())
    } else {
        let e = eta.exp();
        e / (1.0 + e)
    }
}

/// The model rows: one per distinct `(P_A, eps)`, with its runs `n`,
/// successes `s` and the nonzero entries of its basis row.
#[derive(Debug, Clone)]
pub(super) struct Design {
    /// Coefficients.
    pub(super) k: usize,
    /// Nonzero entries per row.
    stride: usize,
    /// Column of each nonzero entry, `stride` per row.
    cols: Vec<usize>,
    /// Value of each nonzero entry.
    vals: Vec<f64>,
    /// Runs per row.
    n: Vec<f64>,
    /// Successes per row.
    s: Vec<f64>,
    /// The saturated log-likelihood `sum s ln(s/n) + (n-s) ln((n-s)/n)`.
    saturated: f64,
}

/// The nonzero entries of the tensor-product basis row at `(u, v)`:
/// `B_i(u) C_j(v)` at column `i * n_v + j`.
pub(super) fn tensor_row(bu: &Basis1d, bv: &Basis1d, u: f64, v: f64) -> Vec<(usize, f64)> {
    let (fu, wu) = bu.eval(u);
    let (fv, wv) = bv.eval(v);
    let mut out = Vec::with_capacity(16);
    for (a, wa) in wu.iter().take(bu.degree() + 1).enumerate() {
        for (b, wb) in wv.iter().take(bv.degree() + 1).enumerate() {
            out.push(((fu + a) * bv.len() + fv + b, wa * wb));
        }
    }
    out
}

/// `x ln(x / n)` with `0 ln 0 = 0`.
fn xlogx(x: f64, n: f64) -> f64 {
    if x > 0.0 { x * (x / n).ln() } else { 0.0 }
}

impl Design {
    /// The design of `points` `(P_A, eps, runs, successes)` on the bases.
    pub(super) fn new(bu: &Basis1d, bv: &Basis1d, points: &[(f64, f64, u64, u64)]) -> Self {
        let stride = (bu.degree() + 1) * (bv.degree() + 1);
        let mut d = Self {
            k: bu.len() * bv.len(),
            stride,
            cols: Vec::with_capacity(points.len() * stride),
            vals: Vec::with_capacity(points.len() * stride),
            n: Vec::with_capacity(points.len()),
            s: Vec::with_capacity(points.len()),
            saturated: 0.0,
        };
        for &(u, v, n, s) in points {
            for (c, w) in tensor_row(bu, bv, u, v) {
                d.cols.push(c);
                d.vals.push(w);
            }
            #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
            let (n, s) = (n as f64, s as f64);
            d.saturated += xlogx(s, n) + xlogx(n - s, n);
            d.n.push(n);
            d.s.push(s);
        }
        d
    }

    /// The linear predictor of row `r`.
    fn eta(&self, r: usize, beta: &DVector<f64>) -> f64 {
        let span = r * self.stride..(r + 1) * self.stride;
        self.cols[span.clone()]
            .iter()
            .zip(&self.vals[span])
            .map(|(&c, &w)| w * beta[c])
            .sum()
    }

    /// The log-likelihood `sum s eta - n ln(1 + e^eta)` at `beta`.
    pub(super) fn log_lik(&self, beta: &DVector<f64>) -> f64 {
        (0..self.n.len())
            .map(|r| {
                let eta = self.eta(r, beta);
                self.s[r] * eta - self.n[r] * softplus(eta)
            })
            .sum()
    }

    /// The log-likelihood, its gradient `X'(s - n mu)` and the Fisher
    /// information `X' W X`, `W = diag(n mu (1 - mu))`, at `beta`.
    fn derivatives(&self, beta: &DVector<f64>) -> (f64, DVector<f64>, DMatrix<f64>) {
        let k = self.k;
        let b = beta.as_slice();
        let mut grad = vec![0.0; k];
        // Column-major, lower triangle only (columns within a row ascend).
        let mut info = vec![0.0; k * k];
        let mut ll = 0.0;
        for ((cols, vals), (&n, &s)) in self
            .cols
            .chunks_exact(self.stride)
            .zip(self.vals.chunks_exact(self.stride))
            .zip(self.n.iter().zip(&self.s))
        {
            let eta: f64 = cols.iter().zip(vals).map(|(&c, &w)| w * b[c]).sum();
            let mu = logistic(eta);
            ll += s * eta - n * softplus(eta);
            let resid = s - n * mu;
            let w = n * mu * (1.0 - mu);
            for (a, (&ca, &va)) in cols.iter().zip(vals).enumerate() {
                grad[ca] += va * resid;
                let wa = w * va;
                let column = &mut info[ca * k..(ca + 1) * k];
                for (&cb, &vb) in cols[a..].iter().zip(&vals[a..]) {
                    column[cb] += wa * vb;
                }
            }
        }
        let mut info = DMatrix::from_vec(k, k, info);
        // Mirror the accumulated triangle.
        for j in 0..k {
            for i in 0..j {
                info[(i, j)] = info[(j, i)];
            }
        }
        (ll, DVector::from_vec(grad), info)
    }
}

/// A fit at fixed smoothing parameters.
#[derive(Debug, Clone)]
pub(super) struct Fit {
    /// Coefficients.
    pub(super) beta: DVector<f64>,
    /// `(X'WX + S)^{-1}` at `beta`: the coefficients' covariance.
    pub(super) covariance: DMatrix<f64>,
    /// Effective degrees of freedom `tr((X'WX + S)^{-1} X'WX)`.
    pub(super) edf: f64,
    /// Deviance.
    pub(super) deviance: f64,
    /// Newton iterations taken.
    pub(super) iterations: usize,
}

/// The penalized objective `l(beta) - beta' S beta / 2`.
fn objective(d: &Design, s: &DMatrix<f64>, beta: &DVector<f64>) -> f64 {
    d.log_lik(beta) - 0.5 * beta.dot(&(s * beta))
}

/// Maximizes `l(beta) - beta' S beta / 2` by Newton's method with step
/// halving from `start`, at most `max_iterations` steps.
///
/// # Errors
/// [`SurfaceError::Singular`] if `X'WX + S` is not positive definite,
/// [`SurfaceError::NotConverged`] after `max_iterations`.
pub(super) fn maximize(
    d: &Design,
    s: &DMatrix<f64>,
    start: &DVector<f64>,
    max_iterations: usize,
) -> Result<Fit, SurfaceError> {
    let mut beta = start.clone();
    for it in 0..=max_iterations {
        let (ll, g, info) = d.derivatives(&beta);
        let grad = g - s * &beta;
        let h = &info + s;
        let chol = h.clone().cholesky().ok_or(SurfaceError::Singular)?;
        let step = chol.solve(&grad);
        let decrement = 0.5 * grad.dot(&step);
        if decrement <= DECREMENT_TOL {
            let covariance = chol.inverse();
            let edf = covariance.component_mul(&info.transpose()).sum();
            return Ok(Fit {
                deviance: 2.0 * (d.saturated - ll),
                beta,
                covariance,
                edf,
                iterations: it,
            });
        }
        if it == max_iterations {
            break;
        }
        let now = ll - 0.5 * beta.dot(&(s * &beta));
        let mut t = 1.0;
        loop {
            let trial = &beta + &step * t;
            if objective(d, s, &trial) >= now || t < 1e-8 {
                beta = trial;
                break;
            }
            t *= 0.5;
        }
    }
    Err(SurfaceError::NotConverged {
        iterations: max_iterations,
    })
}
