//! A smooth success surface fitted to a sweep's samples: penalized logistic
//! regression on a tensor-product B-spline basis in `(P_A, eps)`, with a
//! pointwise confidence band, its contours and the maximum tolerable
//! latency it implies.
//!
//! # Model
//! Each run is a Bernoulli trial. With `u = P_A` and `v = eps` (s),
//!
//! `logit p(u, v) = eta(u, v) = sum_ij beta_ij B_i(u) C_j(v)`,
//!
//! where `B_1..B_{K_A}` and `C_1..C_{K_eps}` are cubic B-splines on equally
//! spaced knots over the design's ranges of `P_A` and `eps` (fewer, and of
//! lower degree, where an axis holds fewer distinct values, as a grid
//! design does). Runs at the same `(P_A, eps)` are pooled into binomial
//! counts `(n_r, s_r)`. The coefficients maximize the penalized
//! log-likelihood (P-splines, Eilers & Marx 1996)
//!
//! `l_p(beta) = sum_r [s_r eta_r - n_r ln(1 + e^eta_r)] - beta' S beta / 2`,
//! `S = lambda_A D_A'D_A (x) I + lambda_eps I (x) D_eps'D_eps + 1e-6 I`,
//!
//! with `D` the second-difference matrices of the coefficients along each
//! axis (a roughness penalty; straight lines in `eta` are free) and a tiny
//! ridge that keeps the optimum finite when the data are separable. Newton's
//! method (iteratively reweighted least squares, with step halving) finds
//! `beta`: `beta <- beta + H^-1 g`, `g = X'(s - n mu) - S beta`,
//! `H = X'WX + S`, `W = diag(n mu (1 - mu))`.
//!
//! The smoothing parameters `(lambda_A, lambda_eps)` are chosen on a grid
//! ([`SurfaceSettings::lambdas`] on each axis) by the smallest
//! `AIC = deviance + 2 edf`, `edf = tr(H^-1 X'WX)` the effective number of
//! parameters (UBRE for a binomial model, Wood 2017 section 6.2), found by
//! a pattern search from the middle of the grid (move to the best of the
//! four neighbours while AIC falls).
//!
//! # Confidence band
//! The coefficients' covariance is `V = H^-1` at the optimum (the Bayesian
//! covariance of a penalized fit, Wahba 1983, Wood 2017 section 6.10): by
//! the delta method `se(eta(u, v)) = sqrt(b' V b)` with `b` the basis row at
//! `(u, v)`, and the band is `logistic(eta -/+ z se)`. It accounts for the
//! noise and for the smoothing bias on average: averaged over the surface,
//! its coverage is close to nominal (Nychka 1988, Marra & Wood 2012), not
//! at every point.
//!
//! ```
//! use mission_analysis::surface::{Observation, SurfaceSettings, fit_surface};
//! // Success falls with latency: 19 of 20 runs at eps = 0, 1 of 20 at 0.1 s.
//! let obs: Vec<Observation> = (0..=10)
//!     .flat_map(|i| (0..=10).map(move |j| (i, j)))
//!     .map(|(i, j)| {
//!         let (p_a, eps_s) = (0.5 + 0.05 * f64::from(i), 0.01 * f64::from(j));
//!         Observation { p_a, eps_s, runs: 20, successes: 19 - 18 * u64::from(j as u8) / 10 }
//!     })
//!     .collect();
//! let surface = fit_surface(&obs, ((0.5, 1.0), (0.0, 0.1)), &SurfaceSettings::default())?;
//! let top = surface.at(0.75, 0.0);
//! assert!(top.p > 0.85 && top.lo < top.p && top.p < top.hi);
//! assert!(surface.at(0.75, 0.1).p < 0.2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bspline;
mod newton;
mod query;

use nalgebra::{DMatrix, DVector};
use rcp_metrics::Compact;
use serde::Serialize;

pub use query::{Calibration, SurfaceLimit, SurfacePoint};

use mission_sweep::SampleRow;

use crate::stats::Z_95;
use bspline::{Basis1d, MAX_BASIS};
use newton::{Design, RIDGE};

/// Settings of the surface fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfaceSettings {
    /// B-splines along `P_A` (at most the number of distinct `P_A` values),
    /// in `1..=25`. By default `10`.
    pub basis_pa: usize,
    /// B-splines along `eps`, in `1..=25`. By default `10`.
    pub basis_eps: usize,
    /// Candidate smoothing parameters of each axis (the search moves on
    /// their grid of pairs). By default `1e-1, 1, ..., 1e5`.
    pub lambdas: Vec<f64>,
    /// Normal quantile of the band. By default [`Z_95`].
    pub z: f64,
    /// Fewest runs to fit; fewer give [`SurfaceError::TooFewRuns`]. By
    /// default `50`.
    pub min_runs: u64,
    /// Newton iterations per candidate. By default `100`.
    pub max_iterations: usize,
}

impl Default for SurfaceSettings {
    fn default() -> Self {
        Self {
            basis_pa: 10,
            basis_eps: 10,
            lambdas: (-1..=5).map(|k| 10f64.powi(k)).collect(),
            z: Z_95,
            min_runs: 50,
            max_iterations: 100,
        }
    }
}

impl SurfaceSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SurfaceError::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), SurfaceError> {
        let bad = |field, value: String, allowed| {
            Err(SurfaceError::OutOfRange {
                field,
                value,
                allowed,
            })
        };
        for (field, n) in [
            ("surface.basis_pa", self.basis_pa),
            ("surface.basis_eps", self.basis_eps),
        ] {
            if !(1..=MAX_BASIS).contains(&n) {
                return bad(field, n.to_string(), "in 1..=25");
            }
        }
        if self.lambdas.is_empty() || self.lambdas.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
            let text: Vec<String> = self
                .lambdas
                .iter()
                .map(|l| Compact(*l).to_string())
                .collect();
            return bad(
                "lambdas",
                format!("[{}]", text.join(", ")),
                "a non-empty list of finite values > 0",
            );
        }
        if !(self.z.is_finite() && self.z > 0.0) {
            return bad("z", Compact(self.z).to_string(), "finite and > 0");
        }
        if self.min_runs == 0 {
            return bad("min_runs", "0".into(), ">= 1");
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", "0".into(), ">= 1");
        }
        Ok(())
    }
}

/// Why no surface was fitted.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceError {
    /// A setting or the extent is out of range.
    #[error("surface fit: {field} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        /// The setting.
        field: &'static str,
        /// Its value, as text.
        value: String,
        /// The allowed range.
        allowed: &'static str,
    },
    /// Too few runs for a surface.
    #[error("surface fit: {runs} runs, at least {min_runs} are needed")]
    TooFewRuns {
        /// Runs given.
        runs: u64,
        /// The minimum ([`SurfaceSettings::min_runs`]).
        min_runs: u64,
    },
    /// Every run had the same outcome: the surface is flat at 0 or 1 and a
    /// logistic model has no finite estimate.
    #[error(
        "surface fit: {successes} of {runs} runs succeeded; a success surface needs both outcomes"
    )]
    NoVariation {
        /// Runs.
        runs: u64,
        /// Successes (`0` or `runs`).
        successes: u64,
    },
    /// Newton's method did not converge for any smoothing parameter.
    #[error("surface fit: Newton's method did not converge in {iterations} iterations")]
    NotConverged {
        /// The iteration limit.
        iterations: usize,
    },
    /// The penalized information matrix was not positive definite.
    #[error("surface fit: the penalized information matrix is not positive definite")]
    Singular,
}

/// Runs pooled at one `(P_A, eps)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Observation {
    /// Availability `P_A`.
    pub p_a: f64,
    /// One-way latency `eps` (s).
    pub eps_s: f64,
    /// Runs.
    pub runs: u64,
    /// Successful runs.
    pub successes: u64,
}

/// The rows of a sweep pooled by distinct `(P_A, eps)`, sorted by `P_A`
/// then `eps`.
#[must_use]
pub fn observations(rows: &[SampleRow]) -> Vec<Observation> {
    let mut pooled: std::collections::BTreeMap<(u64, u64), (u64, u64)> =
        std::collections::BTreeMap::new();
    for r in rows {
        let cell = pooled
            .entry((r.spec.p_a.to_bits(), r.spec.eps_s.to_bits()))
            .or_default();
        cell.0 += 1;
        cell.1 += u64::from(r.result.success);
    }
    pooled
        .into_iter()
        .map(|((pa, eps), (runs, successes))| Observation {
            p_a: f64::from_bits(pa),
            eps_s: f64::from_bits(eps),
            runs,
            successes,
        })
        .collect()
}

/// One candidate of the smoothing-parameter search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LambdaCandidate {
    /// `lambda_A`.
    pub lambda_pa: f64,
    /// `lambda_eps`.
    pub lambda_eps: f64,
    /// Its `AIC = deviance + 2 edf`.
    pub aic: f64,
    /// Its effective degrees of freedom.
    pub edf: f64,
}

/// A fitted success surface (see the [module docs](self)).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuccessSurface {
    /// The availability range of the basis.
    pub pa_range: (f64, f64),
    /// The latency range (s) of the basis.
    pub eps_range_s: (f64, f64),
    /// B-splines `(K_A, K_eps)`.
    pub basis: (usize, usize),
    /// Their degrees.
    pub degree: (usize, usize),
    /// The chosen `lambda_A`.
    pub lambda_pa: f64,
    /// The chosen `lambda_eps`.
    pub lambda_eps: f64,
    /// Effective degrees of freedom at the chosen parameters.
    pub edf: f64,
    /// Deviance of the fit.
    pub deviance: f64,
    /// `AIC = deviance + 2 edf`.
    pub aic: f64,
    /// Runs fitted.
    pub runs: u64,
    /// Successful runs.
    pub successes: u64,
    /// Distinct `(P_A, eps)` points.
    pub points: usize,
    /// Newton iterations of the chosen fit.
    pub iterations: usize,
    /// Normal quantile of the band.
    pub z: f64,
    /// Every candidate the search fitted, in the order fitted.
    pub candidates: Vec<LambdaCandidate>,
    /// The coefficients `beta_ij`, `P_A`-major.
    pub coefficients: Vec<f64>,
    /// Their covariance `H^-1`.
    #[serde(skip)]
    covariance: DMatrix<f64>,
    /// The bases.
    #[serde(skip)]
    bases: (Basis1d, Basis1d),
}

/// The number of distinct values of `f` over `obs`.
fn distinct(obs: &[Observation], f: impl Fn(&Observation) -> f64) -> usize {
    let mut v: Vec<u64> = obs.iter().map(|o| f(o).to_bits()).collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}

/// Checks the extent and the data.
fn check(
    obs: &[Observation],
    extent: ((f64, f64), (f64, f64)),
    settings: &SurfaceSettings,
) -> Result<(u64, u64), SurfaceError> {
    settings.validate()?;
    for (field, (lo, hi)) in [("pa_range", extent.0), ("eps_range_s", extent.1)] {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(SurfaceError::OutOfRange {
                field,
                value: format!("({}, {})", Compact(lo), Compact(hi)),
                allowed: "a finite range (lo, hi) with lo <= hi",
            });
        }
    }
    let runs: u64 = obs.iter().map(|o| o.runs).sum();
    let successes: u64 = obs.iter().map(|o| o.successes.min(o.runs)).sum();
    if runs < settings.min_runs {
        return Err(SurfaceError::TooFewRuns {
            runs,
            min_runs: settings.min_runs,
        });
    }
    if successes == 0 || successes == runs {
        return Err(SurfaceError::NoVariation { runs, successes });
    }
    Ok((runs, successes))
}

/// Fits the success surface to `obs` over `extent` `((pa_lo, pa_hi),
/// (eps_lo_s, eps_hi_s))` (the design's), choosing the smoothing parameters
/// by AIC (see the [module docs](self)).
///
/// # Errors
/// [`SurfaceError`]: bad settings or extent, fewer than
/// [`SurfaceSettings::min_runs`] runs, a single outcome, or no candidate
/// converged.
pub fn fit_surface(
    obs: &[Observation],
    extent: ((f64, f64), (f64, f64)),
    settings: &SurfaceSettings,
) -> Result<SuccessSurface, SurfaceError> {
    let (runs, successes) = check(obs, extent, settings)?;
    let ((pa_lo, pa_hi), (eps_lo, eps_hi)) = extent;
    let bu = Basis1d::new(
        pa_lo,
        pa_hi,
        settings.basis_pa.min(distinct(obs, |o| o.p_a)),
    );
    let bv = Basis1d::new(
        eps_lo,
        eps_hi,
        settings.basis_eps.min(distinct(obs, |o| o.eps_s)),
    );
    let points: Vec<(f64, f64, u64, u64)> = obs
        .iter()
        .filter(|o| o.runs > 0)
        .map(|o| (o.p_a, o.eps_s, o.runs, o.successes.min(o.runs)))
        .collect();
    let design = Design::new(&bu, &bv, &points);
    let pen_u = bu
        .penalty()
        .kronecker(&DMatrix::identity(bv.len(), bv.len()));
    let pen_v = DMatrix::identity(bu.len(), bu.len()).kronecker(&bv.penalty());
    let ridge = DMatrix::identity(design.k, design.k) * RIDGE;
    let mut lambdas = settings.lambdas.clone();
    lambdas.sort_by(f64::total_cmp);
    lambdas.dedup_by(|a, b| a.to_bits() == b.to_bits());
    // An axis without a penalty (a single function) needs one candidate.
    let grid_a = if bu.len() == 1 {
        &lambdas[..1]
    } else {
        &lambdas[..]
    };
    let grid_e = if bv.len() == 1 {
        &lambdas[..1]
    } else {
        &lambdas[..]
    };
    #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
    let rate = successes as f64 / runs as f64;
    let start = DVector::from_element(design.k, (rate / (1.0 - rate)).ln());
    let fit_at = |ia: usize, ie: usize, from: &DVector<f64>| {
        let (la, le) = (grid_a[ia], grid_e[ie]);
        let s = &pen_u * la + &pen_v * le + &ridge;
        newton::maximize(&design, &s, from, settings.max_iterations).map(|fit| {
            let c = LambdaCandidate {
                lambda_pa: la,
                lambda_eps: le,
                aic: fit.deviance + 2.0 * fit.edf,
                edf: fit.edf,
            };
            (c, fit)
        })
    };
    let (chosen, fit, candidates) = search(grid_a.len(), grid_e.len(), &start, fit_at)?;
    Ok(SuccessSurface {
        pa_range: extent.0,
        eps_range_s: extent.1,
        basis: (bu.len(), bv.len()),
        degree: (bu.degree(), bv.degree()),
        lambda_pa: chosen.lambda_pa,
        lambda_eps: chosen.lambda_eps,
        edf: fit.edf,
        deviance: fit.deviance,
        aic: chosen.aic,
        runs,
        successes,
        points: points.len(),
        iterations: fit.iterations,
        z: settings.z,
        candidates,
        coefficients: fit.beta.iter().copied().collect(),
        covariance: fit.covariance,
        bases: (bu, bv),
    })
}

/// A candidate's AIC and fit.
type Scored = (LambdaCandidate, newton::Fit);

/// The pattern search over the `n_a x n_e` grid of smoothing parameters:
/// from the middle of the grid, fit the four neighbours along the axes
/// (each from the current best's coefficients) and move to the one of least
/// AIC while it improves. AIC is smooth and in practice unimodal in
/// `log lambda`, so this finds the grid's minimum with a third of the fits
/// of the whole grid. Returns the best, its fit and every candidate in the
/// order tried.
///
/// # Errors
/// The last fit's error if no candidate converged.
fn search(
    n_a: usize,
    n_e: usize,
    start: &DVector<f64>,
    fit_at: impl Fn(usize, usize, &DVector<f64>) -> Result<Scored, SurfaceError>,
) -> Result<(LambdaCandidate, newton::Fit, Vec<LambdaCandidate>), SurfaceError> {
    let mut tried = std::collections::BTreeSet::new();
    let mut candidates = Vec::new();
    let mut last_err = None;
    let mut best: Option<((usize, usize), Scored)> = None;
    let mut queue = vec![(n_a / 2, n_e / 2)];
    while !queue.is_empty() {
        let from = best.as_ref().map_or(start, |(_, (_, f))| &f.beta).clone();
        let mut improved = None;
        for (ia, ie) in queue.drain(..) {
            if !tried.insert((ia, ie)) {
                continue;
            }
            match fit_at(ia, ie, &from) {
                Ok((c, fit)) => {
                    candidates.push(c);
                    let better = best.as_ref().is_none_or(|(_, (b, _))| c.aic < b.aic);
                    if better {
                        best = Some(((ia, ie), (c, fit)));
                        improved = Some((ia, ie));
                    }
                }
                Err(e) => last_err = Some(e),
            }
        }
        if let Some((ia, ie)) = improved {
            let mut next = vec![(ia + 1, ie), (ia, ie + 1)];
            if ia > 0 {
                next.push((ia - 1, ie));
            }
            if ie > 0 {
                next.push((ia, ie - 1));
            }
            queue = next
                .into_iter()
                .filter(|&(a, e)| a < n_a && e < n_e)
                .collect();
        }
    }
    match best {
        Some((_, (c, fit))) => Ok((c, fit, candidates)),
        None => Err(last_err.unwrap_or(SurfaceError::Singular)),
    }
}

/// [`fit_surface`] of a sweep's rows over `extent`.
///
/// # Errors
/// As [`fit_surface`].
pub fn fit_rows(
    rows: &[SampleRow],
    extent: ((f64, f64), (f64, f64)),
    settings: &SurfaceSettings,
) -> Result<SuccessSurface, SurfaceError> {
    fit_surface(&observations(rows), extent, settings)
}
