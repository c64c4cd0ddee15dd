//! The importance-sampling estimate of a failure probability and its
//! diagnostics, from the weighted outcomes of the flights.

use serde::Serialize;

use crate::FailureKind;

/// The two-sided 95 % normal quantile `z_{0.975}`.
const Z_TWO_SIDED: f64 = 1.959_963_984_540_054;
/// The one-sided 95 % normal quantile `z_{0.95}`.
const Z_ONE_SIDED: f64 = 1.644_853_626_951_472_6;

/// One flight's contribution: its log weight `ln L` and how it failed
/// (`None`: success).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedOutcome {
    /// `ln L` of its link trace.
    pub log_weight: f64,
    /// Its failure kind, `None` for a success.
    pub failure: Option<FailureKind>,
}

/// The no-outage part of a forced estimate: `p = p0 f_0 + (1 - p0)
/// E_Q[L 1_fail]`, `p0 = e^{-lambda_off H}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NoOutageTerm {
    /// `p0`, the nominal probability of no outage before the horizon.
    pub probability: f64,
    /// How the no-outage flight ended: `None` for a success.
    #[serde(serialize_with = "kind_name")]
    pub failure: Option<FailureKind>,
}

#[allow(clippy::ref_option, clippy::trivially_copy_pass_by_ref)]
fn kind_name<S: serde::Serializer>(k: &Option<FailureKind>, s: S) -> Result<S::Ok, S::Error> {
    match k {
        Some(k) => s.serialize_str(k.as_str()),
        None => s.serialize_none(),
    }
}

/// The estimate of one failure kind's probability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KindEstimate {
    /// The kind's name ([`FailureKind::as_str`]).
    pub kind: &'static str,
    /// Flights that failed this way under the sampling law.
    pub failures: u64,
    /// The probability estimate.
    pub estimate: f64,
    /// Its standard deviation.
    pub std_dev: f64,
}

/// An importance-sampling estimate of a failure probability `p`, with the
/// diagnostics of OpenTURNS' `ProbabilitySimulationResult` and a few more.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbabilityEstimate {
    /// The estimate of `p`.
    pub estimate: f64,
    /// The variance of the estimate.
    pub variance: f64,
    /// Its standard deviation.
    pub std_dev: f64,
    /// The coefficient of variation `std_dev / estimate` (`None` at 0).
    pub coefficient_of_variation: Option<f64>,
    /// The two-sided 95 % normal interval, clamped to `[0, 1]`.
    pub interval_95: [f64; 2],
    /// The one-sided 95 % upper bound. With no failure observed, the
    /// bound `p0 f_0 + (1 - p0) 3.0 / (alpha N)` (the rule of three on the
    /// sampling law, times the mixture's largest weight `1 / alpha`);
    /// `None` then without a defensive share.
    pub upper_bound_95: Option<f64>,
    /// Flights `N`.
    pub flights: u64,
    /// Flights that failed under the sampling law.
    pub failures_observed: u64,
    /// The effective sample size of the failures `(sum L I)^2 / sum (L I)^2`.
    pub failure_ess: f64,
    /// The largest failure weight's share of their sum.
    pub max_weight_share: f64,
    /// The mean weight `mean L` over all flights (about 1 when the sampling
    /// law covers the nominal one) and its standard error.
    pub mean_weight: [f64; 2],
    /// The Pareto `k-hat` of the failure weights' tail (`None` with fewer
    /// than 10 failures); above 0.7 the variance is not to be trusted.
    pub pareto_k: Option<f64>,
    /// Per failure kind.
    pub per_kind: Vec<KindEstimate>,
    /// The no-outage term of a forced estimate.
    pub no_outage: Option<NoOutageTerm>,
    /// The speed-up against plain Monte Carlo with as many flights,
    /// `p (1 - p) / (N var)` (`None` at `p = 0` or zero variance).
    pub speedup: Option<f64>,
    /// Warnings a reader must see (a heavy tail, few failures).
    pub warnings: Vec<String>,
}

/// Sums of `x` and `x^2`.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    n: u64,
    sum: f64,
    sum_sq: f64,
}

impl Moments {
    fn push(&mut self, x: f64) {
        self.n += 1;
        self.sum += x;
        self.sum_sq += x * x;
    }

    fn mean(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sum / self.n as f64
        }
    }

    /// The variance of the mean (sample variance over `n`, with `n - 1`).
    fn variance_of_mean(&self) -> f64 {
        if self.n < 2 {
            return 0.0;
        }
        let n = self.n as f64;
        let var = (self.sum_sq - self.sum * self.sum / n).max(0.0) / (n - 1.0);
        var / n
    }
}

impl ProbabilityEstimate {
    /// The estimate from the flights' `outcomes`, with the no-outage term
    /// `no_outage` of a forced sampler and its defensive share `alpha`.
    #[must_use]
    pub fn from_outcomes(
        outcomes: &[WeightedOutcome],
        no_outage: Option<NoOutageTerm>,
        defensive_alpha: f64,
    ) -> Self {
        let (p0, f0) = no_outage.map_or((0.0, None), |t| (t.probability, t.failure));
        let scale = 1.0 - p0;
        let mut all = Moments::default();
        let mut weights = Moments::default();
        let mut per_kind = [Moments::default(); FailureKind::ALL.len()];
        let mut fail_counts = [0_u64; FailureKind::ALL.len()];
        let mut failure_weights = Vec::new();
        for o in outcomes {
            let w = o.log_weight.exp();
            weights.push(w);
            let x = if o.failure.is_some() { w } else { 0.0 };
            all.push(x);
            for (k, kind) in FailureKind::ALL.iter().enumerate() {
                let hit = o.failure == Some(*kind);
                per_kind[k].push(if hit { w } else { 0.0 });
                fail_counts[k] += u64::from(hit);
            }
            if o.failure.is_some() {
                failure_weights.push(w);
            }
        }
        let base = |kind: Option<FailureKind>| {
            if f0.is_some() && (kind.is_none() || f0 == kind) {
                p0
            } else {
                0.0
            }
        };
        let estimate = (base(None) + scale * all.mean()).clamp(0.0, 1.0);
        let variance = scale * scale * all.variance_of_mean();
        let std_dev = variance.sqrt();
        let failures_observed = failure_weights.len() as u64;
        let flights = outcomes.len() as u64;
        let upper_bound_95 = if failures_observed > 0 {
            Some((estimate + Z_ONE_SIDED * std_dev).min(1.0))
        } else if defensive_alpha > 0.0 && flights > 0 {
            Some((base(None) + scale * 3.0 / (defensive_alpha * flights as f64)).min(1.0))
        } else {
            None
        };
        let (sum, sum_sq, max) = failure_weights
            .iter()
            .fold((0.0, 0.0, 0.0_f64), |(s, q, m), &w| {
                (s + w, q + w * w, m.max(w))
            });
        let pareto_k = pareto_k_hat(&mut failure_weights);
        let mut warnings = Vec::new();
        if failures_observed < 30 {
            warnings.push(format!(
                "only {failures_observed} failures under the sampling law: the interval is rough"
            ));
        }
        if let Some(k) = pareto_k.filter(|k| *k > 0.7) {
            warnings.push(format!(
                "Pareto k-hat {k:.2} > 0.7: the weights' tail is too heavy for the variance to be trusted"
            ));
        }
        Self {
            estimate,
            variance,
            std_dev,
            coefficient_of_variation: (estimate > 0.0).then(|| std_dev / estimate),
            interval_95: [
                (estimate - Z_TWO_SIDED * std_dev).max(0.0),
                (estimate + Z_TWO_SIDED * std_dev).min(1.0),
            ],
            upper_bound_95,
            flights,
            failures_observed,
            failure_ess: if sum_sq > 0.0 {
                sum * sum / sum_sq
            } else {
                0.0
            },
            max_weight_share: if sum > 0.0 { max / sum } else { 0.0 },
            mean_weight: [weights.mean(), weights.variance_of_mean().sqrt()],
            pareto_k,
            per_kind: FailureKind::ALL
                .iter()
                .enumerate()
                .filter(|(k, kind)| fail_counts[*k] > 0 || f0 == Some(**kind))
                .map(|(k, kind)| KindEstimate {
                    kind: kind.as_str(),
                    failures: fail_counts[k],
                    estimate: base(Some(*kind)) + scale * per_kind[k].mean(),
                    std_dev: scale * per_kind[k].variance_of_mean().sqrt(),
                })
                .collect(),
            no_outage,
            speedup: (estimate > 0.0 && variance > 0.0)
                .then(|| estimate * (1.0 - estimate) / (flights as f64 * variance)),
            warnings,
        }
    }
}

/// The Pareto shape `k-hat` of the tail of `weights` (sorted in place):
/// the generalized Pareto fit of Zhang and Stephens (2009, Technometrics
/// 51, 316-325) with the weakly informative prior of Vehtari et al.
/// (2024, "Pareto smoothed importance sampling", JMLR 25(72)) to the
/// exceedances of the largest `M = min(n / 5, 3 sqrt(n))` weights over the
/// next one. `None` with fewer than 10 weights or a degenerate tail.
#[must_use]
pub fn pareto_k_hat(weights: &mut [f64]) -> Option<f64> {
    let n = weights.len();
    if n < 10 {
        return None;
    }
    weights.sort_by(f64::total_cmp);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let m = ((n as f64 / 5.0).min(3.0 * (n as f64).sqrt()) as usize).max(5);
    let threshold = weights[n - m - 1];
    let x: Vec<f64> = weights[n - m..].iter().map(|w| w - threshold).collect();
    if x[m - 1] <= 0.0 {
        return None;
    }
    generalized_pareto_shape(&x)
}

/// The Zhang-Stephens estimate of the generalized Pareto shape of the
/// sorted, positive exceedances `x`.
fn generalized_pareto_shape(x: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let prior = 3.0;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let grid = 30 + n.sqrt() as usize;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let quartile = x[((n / 4.0 + 0.5) as usize).saturating_sub(1)];
    if quartile <= 0.0 {
        return None;
    }
    let x_max = x[x.len() - 1];
    let mean_log1p = |theta: f64| x.iter().map(|xi| (-theta * xi).ln_1p()).sum::<f64>() / n;
    let thetas: Vec<f64> = (1..=grid)
        .map(|j| 1.0 / x_max + (1.0 - (grid as f64 / (j as f64 - 0.5)).sqrt()) / prior / quartile)
        .collect();
    // The profile log-likelihood of each theta.
    let log_lik: Vec<f64> = thetas
        .iter()
        .map(|&theta| {
            let k = mean_log1p(theta);
            n * ((-theta / k).ln() - k - 1.0)
        })
        .collect();
    let top = log_lik
        .iter()
        .copied()
        .filter(|l| l.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return None;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for (theta, l) in thetas.iter().zip(&log_lik) {
        if l.is_finite() {
            let w = (l - top).exp();
            num += w * theta;
            den += w;
        }
    }
    let theta_hat = num / den;
    let k = mean_log1p(theta_hat);
    // The weakly informative prior pulls k towards 0.5 with 10 pseudo-points.
    let k = (n * k + 10.0 * 0.5) / (n + 10.0);
    k.is_finite().then_some(k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    fn pareto_draws(shape: f64, n: usize, seed: u64) -> Vec<f64> {
        let mut rng = commlink::sample_rng(seed, 0);
        (0..n)
            .map(|_| {
                let u: f64 = rng.random();
                ((1.0 - u).powf(-shape) - 1.0) / shape
            })
            .collect()
    }

    #[test]
    fn pareto_k_recovers_the_shape_of_a_pareto_tail() {
        for shape in [0.2, 0.5, 0.9] {
            let mut w = pareto_draws(shape, 20_000, 3);
            let k = pareto_k_hat(&mut w).unwrap();
            assert!((k - shape).abs() < 0.15, "shape {shape}: k-hat {k}");
        }
        let mut light: Vec<f64> = (1..=1000).map(|i| f64::from(i) / 1000.0).collect();
        assert!(
            pareto_k_hat(&mut light).unwrap() < 0.0,
            "a bounded tail has k < 0"
        );
        assert_eq!(pareto_k_hat(&mut [1.0; 5]), None);
    }

    #[test]
    fn unit_weights_give_the_binomial_estimate() {
        let outcomes: Vec<WeightedOutcome> = (0..1000)
            .map(|i| WeightedOutcome {
                log_weight: 0.0,
                failure: (i % 10 == 0).then_some(FailureKind::GroundImpact),
            })
            .collect();
        let e = ProbabilityEstimate::from_outcomes(&outcomes, None, 0.0);
        assert!((e.estimate - 0.1).abs() < 1e-12);
        let sd = (0.1_f64 * 0.9 / 999.0).sqrt();
        assert!((e.std_dev - sd).abs() < 1e-12, "{} vs {sd}", e.std_dev);
        assert!((e.speedup.unwrap() - 999.0 / 1000.0).abs() < 1e-9);
        assert_eq!(e.failures_observed, 100);
        assert!((e.failure_ess - 100.0).abs() < 1e-9);
        assert!((e.mean_weight[0] - 1.0).abs() < 1e-15);
        assert_eq!(e.per_kind.len(), 1);
        assert_eq!(e.per_kind[0].kind, "ground-impact");
    }

    #[test]
    fn the_no_outage_term_and_the_zero_failure_bound() {
        let outcomes = vec![
            WeightedOutcome {
                log_weight: 0.0,
                failure: None,
            };
            100
        ];
        let term = NoOutageTerm {
            probability: 0.9,
            failure: None,
        };
        let e = ProbabilityEstimate::from_outcomes(&outcomes, Some(term), 0.1);
        assert!(e.estimate.abs() < 1e-300);
        let bound = 0.1 * 3.0 / (0.1 * 100.0);
        assert!((e.upper_bound_95.unwrap() - bound).abs() < 1e-15);
        assert!(
            ProbabilityEstimate::from_outcomes(&outcomes, Some(term), 0.0)
                .upper_bound_95
                .is_none()
        );
        let failing = NoOutageTerm {
            probability: 0.9,
            failure: Some(FailureKind::TimeLimit),
        };
        let e = ProbabilityEstimate::from_outcomes(&outcomes, Some(failing), 0.1);
        assert!((e.estimate - 0.9).abs() < 1e-15);
        assert_eq!(e.per_kind[0].kind, "time-limit");
    }
}
