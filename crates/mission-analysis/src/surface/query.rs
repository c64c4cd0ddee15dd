//! What a fitted surface answers: its value and band at a point, on a grid,
//! the maximum tolerable latency per availability, and how well it agrees
//! with a histogram's Wilson intervals.

use serde::Serialize;

use super::newton::{logistic, tensor_row};
use super::{Observation, SuccessSurface};
use crate::histogram::Histogram2d;
use crate::stats::bin_index;

/// The surface at one `(P_A, eps)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfacePoint {
    /// Availability `P_A`.
    pub p_a: f64,
    /// One-way latency `eps` (s).
    pub eps_s: f64,
    /// Fitted success probability `logistic(eta)`.
    pub p: f64,
    /// Lower end of the band, `logistic(eta - z se)`.
    pub lo: f64,
    /// Upper end of the band, `logistic(eta + z se)`.
    pub hi: f64,
    /// Standard error of `eta` (logit scale), `sqrt(b' V b)`.
    pub se_logit: f64,
}

/// The maximum tolerable latency the surface implies at one `P_A` and
/// level: the first latency, from the lowest up, at which the fitted
/// success probability falls below the level (linearly interpolated
/// between grid latencies).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfaceLimit {
    /// Availability `P_A`.
    pub p_a: f64,
    /// The level (e.g. `0.9`).
    pub level: f64,
    /// Estimate (s), from the fitted surface; `None` when it is below the
    /// level at the lowest latency.
    pub eps_max_s: Option<f64>,
    /// Conservative bound (s), from the band's lower surface.
    pub eps_max_lo_s: Option<f64>,
    /// Optimistic bound (s), from the band's upper surface.
    pub eps_max_hi_s: Option<f64>,
    /// Whether the estimate reaches the top of the latency range.
    pub censored: bool,
}

/// How the surface agrees with a histogram: the bins whose Wilson interval
/// holds the surface's mean over the bin's runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Calibration {
    /// The histogram's latency bins.
    pub n_eps: usize,
    /// Its availability bins.
    pub n_pa: usize,
    /// Bins with runs.
    pub bins: usize,
    /// Of those, bins whose Wilson interval holds the surface's mean.
    pub inside: usize,
}

/// `n` equally spaced values over `[lo, hi]` (one: `lo`).
#[allow(clippy::cast_precision_loss, reason = "n is a grid size")]
fn linspace((lo, hi): (f64, f64), n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

/// The latency at which `values` (over `eps`) first falls below `level`,
/// linearly interpolated; `None` if the first is below, the last latency
/// (and `true`) if none is.
fn first_below(eps: &[f64], values: &[f64], level: f64) -> (Option<f64>, bool) {
    match values.iter().position(|&v| v < level) {
        Some(0) => (None, false),
        Some(k) => {
            let (v0, v1) = (values[k - 1], values[k]);
            let t = ((v0 - level) / (v0 - v1)).clamp(0.0, 1.0);
            (Some(eps[k - 1] + t * (eps[k] - eps[k - 1])), false)
        }
        None => (eps.last().copied(), true),
    }
}

impl SuccessSurface {
    /// The linear predictor `eta` and its standard error at `(p_a, eps_s)`
    /// (clamped to the surface's ranges).
    #[must_use]
    pub fn eta(&self, p_a: f64, eps_s: f64) -> (f64, f64) {
        let row = tensor_row(&self.bases.0, &self.bases.1, p_a, eps_s);
        let eta = row.iter().map(|&(c, w)| w * self.coefficients[c]).sum();
        let var: f64 = row
            .iter()
            .flat_map(|&(a, wa)| row.iter().map(move |&(b, wb)| (a, b, wa * wb)))
            .map(|(a, b, w)| w * self.covariance[(a, b)])
            .sum();
        (eta, var.max(0.0).sqrt())
    }

    /// The surface and its band at `(p_a, eps_s)`.
    #[must_use]
    pub fn at(&self, p_a: f64, eps_s: f64) -> SurfacePoint {
        let (eta, se) = self.eta(p_a, eps_s);
        SurfacePoint {
            p_a,
            eps_s,
            p: logistic(eta),
            lo: logistic(eta - self.z * se),
            hi: logistic(eta + self.z * se),
            se_logit: se,
        }
    }

    /// The surface at `n_pa x n_eps` equally spaced points over its ranges,
    /// availability-major (point `(i, j)` at `i * n_eps + j`).
    #[must_use]
    pub fn grid(&self, n_pa: usize, n_eps: usize) -> Vec<SurfacePoint> {
        let eps = linspace(self.eps_range_s, n_eps);
        linspace(self.pa_range, n_pa)
            .into_iter()
            .flat_map(|p_a| eps.iter().map(move |&e| (p_a, e)))
            .map(|(p_a, e)| self.at(p_a, e))
            .collect()
    }

    /// The maximum tolerable latency (see [`SurfaceLimit`]) at `p_a` for
    /// each of `levels`, searched on `n_eps` latencies over the surface's
    /// range.
    #[must_use]
    pub fn limits_at(&self, p_a: f64, levels: &[f64], n_eps: usize) -> Vec<SurfaceLimit> {
        let eps = linspace(self.eps_range_s, n_eps.max(2));
        let col: Vec<SurfacePoint> = eps.iter().map(|&e| self.at(p_a, e)).collect();
        let pick = |f: fn(&SurfacePoint) -> f64| col.iter().map(f).collect::<Vec<f64>>();
        let (p, lo, hi) = (pick(|s| s.p), pick(|s| s.lo), pick(|s| s.hi));
        levels
            .iter()
            .map(|&level| {
                let (eps_max_s, censored) = first_below(&eps, &p, level);
                SurfaceLimit {
                    p_a,
                    level,
                    eps_max_s,
                    eps_max_lo_s: first_below(&eps, &lo, level).0,
                    eps_max_hi_s: first_below(&eps, &hi, level).0,
                    censored,
                }
            })
            .collect()
    }

    /// [`SuccessSurface::limits_at`] at `n_pa` availabilities over the
    /// surface's range; `P_A`-major.
    #[must_use]
    pub fn latency_limits(&self, levels: &[f64], n_pa: usize, n_eps: usize) -> Vec<SurfaceLimit> {
        linspace(self.pa_range, n_pa)
            .into_iter()
            .flat_map(|p_a| self.limits_at(p_a, levels, n_eps))
            .collect()
    }

    /// How the surface agrees with `hist` (of the same runs as `obs`): for
    /// each bin with runs, whether its Wilson interval holds the surface's
    /// mean over the bin's runs `sum n_r p(P_A_r, eps_r) / sum n_r`.
    #[must_use]
    pub fn calibration(&self, obs: &[Observation], hist: &Histogram2d) -> Calibration {
        let (n_pa, n_eps) = (hist.n_pa, hist.n_eps);
        let (pa, eps) = (&hist.pa_edges, &hist.eps_edges_s);
        let mut sums = vec![(0.0_f64, 0_u64); n_pa * n_eps];
        for o in obs {
            let (Some(i), Some(j)) = (
                bin_index(o.p_a, pa[0], pa[n_pa], n_pa),
                bin_index(o.eps_s, eps[0], eps[n_eps], n_eps),
            ) else {
                continue;
            };
            #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
            let w = o.runs as f64;
            let cell = &mut sums[i * n_eps + j];
            cell.0 += w * self.at(o.p_a, o.eps_s).p;
            cell.1 += o.runs;
        }
        let mut c = Calibration {
            n_eps,
            n_pa,
            bins: 0,
            inside: 0,
        };
        for (b, &(sum, runs)) in hist.bins.iter().zip(&sums) {
            let (Some(lo), Some(hi)) = (b.wilson_lo, b.wilson_hi) else {
                continue;
            };
            if runs == 0 {
                continue;
            }
            #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
            let mean = sum / runs as f64;
            c.bins += 1;
            c.inside += usize::from(lo <= mean && mean <= hi);
        }
        c
    }
}
