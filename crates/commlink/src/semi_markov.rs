//! A semi-Markov (alternating renewal) link with non-exponential dwell times.

use std::sync::Arc;

use rand::RngExt;
use rcp_metrics::Probability;

use crate::error::{LinkError, Result, positive, saturating_probability, seconds};
use crate::model::{LinkModel, StartState, fill_alternating};
use crate::sampling::{exponential, gamma_at_least_one, gamma_fn, open_unit, standard_normal};
use crate::seed::SampleRng;
use crate::trace::LinkTrace;

/// The law of one dwell time (an on period or an outage), in seconds.
///
/// Built only through its validating constructors. Sampling is by inversion
/// (exponential, Weibull), Box-Muller (log-normal) or resampling (the
/// empirical law of measured durations), see each constructor.
#[derive(Debug, Clone, PartialEq)]
pub struct DwellLaw(Law);

#[derive(Debug, Clone, PartialEq)]
enum Law {
    Exponential {
        rate_per_s: f64,
    },
    Weibull {
        shape: f64,
        scale_s: f64,
    },
    LogNormal {
        mu: f64,
        sigma: f64,
    },
    /// Measured durations (s) and their running sums (for the
    /// length-biased draw of the residual life).
    Empirical {
        durations_s: Arc<[f64]>,
        cumulative_s: Arc<[f64]>,
    },
}

impl DwellLaw {
    /// `Exp(rate)`: `P(T > t) = e^{-rate t}`, mean `1 / rate` (s). With an
    /// exponential law in both states the link is the paper's CTMC.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `rate_per_s` unless it is finite and `> 0`.
    pub fn exponential(rate_per_s: f64) -> Result<Self> {
        let rate_per_s = rcp_metrics::Rate::new_named("rate_per_s", rate_per_s)?.get();
        Ok(Self(Law::Exponential { rate_per_s }))
    }

    /// Weibull with shape `k` and scale `lambda_s` (s):
    /// `P(T > t) = exp(-(t / lambda_s)^k)`, mean `lambda_s Gamma(1 + 1/k)`;
    /// sampled as `lambda_s (-ln U)^{1/k}`. `k < 1` gives the heavy-tailed
    /// outages of land-mobile satellite channels, `k = 1` is exponential.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `shape` unless it is in `[0.1, 100]`
    /// (outside it the mean overflows or the law is a near-constant), or
    /// `scale_s` unless it is finite and `> 0`.
    pub fn weibull(shape: f64, scale_s: f64) -> Result<Self> {
        if !(0.1..=100.0).contains(&shape) {
            return Err(LinkError::OutOfRange {
                field: "shape",
                value: shape,
                allowed: "in [0.1, 100]",
            });
        }
        let scale_s = positive("scale_s", scale_s, "a finite duration in (0, inf) s")?;
        Ok(Self(Law::Weibull { shape, scale_s }))
    }

    /// Log-normal: `ln(T / 1 s) ~ N(mu, sigma^2)`, median `e^mu` s, mean
    /// `e^{mu + sigma^2 / 2}` s; sampled as `exp(mu + sigma Z)` with `Z` from
    /// Box-Muller.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `mu` unless it is in `[-50, 50]`, or
    /// `sigma` unless it is in `(0, 5]`.
    pub fn log_normal(mu: f64, sigma: f64) -> Result<Self> {
        if !(-50.0..=50.0).contains(&mu) {
            return Err(LinkError::OutOfRange {
                field: "mu",
                value: mu,
                allowed: "in [-50, 50] (ln of seconds)",
            });
        }
        if !(sigma > 0.0 && sigma <= 5.0) {
            return Err(LinkError::OutOfRange {
                field: "sigma",
                value: sigma,
                allowed: "in (0, 5]",
            });
        }
        Ok(Self(Law::LogNormal { mu, sigma }))
    }

    /// The log-normal law with the given mean (s) and coefficient of
    /// variation `cv = sd / mean`: `sigma^2 = ln(1 + cv^2)`,
    /// `mu = ln(mean) - sigma^2 / 2`.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `mean_s` or `cv` unless both are
    /// finite and `> 0` and the resulting `mu`, `sigma` are in range (see
    /// [`DwellLaw::log_normal`]).
    pub fn log_normal_from_mean(mean_s: f64, cv: f64) -> Result<Self> {
        let mean_s = positive("mean_s", mean_s, "a finite duration in (0, inf) s")?;
        let cv = positive("cv", cv, "finite and in (0, inf)")?;
        let sigma2 = cv.mul_add(cv, 1.0).ln();
        Self::log_normal(mean_s.ln() - 0.5 * sigma2, sigma2.sqrt())
    }

    /// The empirical law of measured durations `durations_s` (s): each
    /// draw is one of them, uniformly (the measured distribution, resampled).
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `durations_s` unless it holds at
    /// least one duration and every one is finite and `> 0`.
    pub fn empirical(durations_s: &[f64]) -> Result<Self> {
        if durations_s.is_empty() {
            return Err(LinkError::OutOfRange {
                field: "durations_s",
                value: f64::NAN,
                allowed: "at least one measured duration",
            });
        }
        for &d in durations_s {
            positive(
                "durations_s",
                d,
                "measured durations, each finite and > 0 s",
            )?;
        }
        let mut sum = 0.0;
        let cumulative_s: Vec<f64> = durations_s
            .iter()
            .map(|d| {
                sum += d;
                sum
            })
            .collect();
        Ok(Self(Law::Empirical {
            durations_s: durations_s.into(),
            cumulative_s: cumulative_s.into(),
        }))
    }

    /// The same family with every duration multiplied by `factor` (> 0):
    /// the mean scales by `factor`, the shape is kept.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `factor` unless it is finite and
    /// `> 0`, or the scaled law's parameter when it leaves its range.
    pub fn scaled(&self, factor: f64) -> Result<Self> {
        let factor = positive("factor", factor, "finite and > 0")?;
        match &self.0 {
            Law::Exponential { rate_per_s } => Self::exponential(rate_per_s / factor),
            Law::Weibull { shape, scale_s } => Self::weibull(*shape, scale_s * factor),
            Law::LogNormal { mu, sigma } => Self::log_normal(mu + factor.ln(), *sigma),
            Law::Empirical { durations_s, .. } => {
                Self::empirical(&durations_s.iter().map(|d| d * factor).collect::<Vec<_>>())
            }
        }
    }

    /// The mean dwell time `E[T]` (s).
    #[must_use]
    pub fn mean_s(&self) -> f64 {
        match &self.0 {
            Law::Empirical {
                durations_s,
                cumulative_s,
            } => cumulative_s.last().copied().unwrap_or(0.0) / durations_s.len() as f64,
            Law::Exponential { rate_per_s } => 1.0 / rate_per_s,
            Law::Weibull { shape, scale_s } => scale_s * gamma_fn(1.0 + 1.0 / shape),
            Law::LogNormal { mu, sigma } => (mu + 0.5 * sigma * sigma).exp(),
        }
    }

    /// One dwell time (s).
    pub fn sample_s(&self, rng: &mut SampleRng) -> f64 {
        match &self.0 {
            Law::Exponential { rate_per_s } => exponential(rng, *rate_per_s),
            Law::Weibull { shape, scale_s } => scale_s * (-open_unit(rng).ln()).powf(1.0 / shape),
            Law::LogNormal { mu, sigma } => sigma.mul_add(standard_normal(rng), *mu).exp(),
            Law::Empirical { durations_s, .. } => {
                durations_s[rng.random_range(0..durations_s.len())]
            }
        }
    }

    /// A draw from the stationary residual-life law (the remaining dwell seen
    /// from a random time): `U L` with `U ~ Uniform(0, 1]` and `L` from the
    /// length-biased law `t f(t) / E[T]`. For Weibull(`k`, `lambda_s`),
    /// `L = lambda_s G^{1/k}` with `G ~ Gamma(1 + 1/k)`; for log-normal,
    /// `L` is log-normal with `mu + sigma^2`; for the empirical law, `L` is
    /// a measured duration drawn with probability proportional to its
    /// length; the exponential is memoryless.
    pub fn sample_residual_s(&self, rng: &mut SampleRng) -> f64 {
        match &self.0 {
            Law::Exponential { rate_per_s } => exponential(rng, *rate_per_s),
            Law::Empirical {
                durations_s,
                cumulative_s,
            } => {
                let total = cumulative_s.last().copied().unwrap_or(0.0);
                let u = rng.random::<f64>() * total;
                let i = cumulative_s
                    .partition_point(|&c| c <= u)
                    .min(durations_s.len() - 1);
                open_unit(rng) * durations_s[i]
            }
            Law::Weibull { shape, scale_s } => {
                let g = gamma_at_least_one(rng, 1.0 + 1.0 / shape);
                open_unit(rng) * scale_s * g.powf(1.0 / shape)
            }
            Law::LogNormal { mu, sigma } => {
                let l = sigma
                    .mul_add(standard_normal(rng), sigma.mul_add(*sigma, *mu))
                    .exp();
                open_unit(rng) * l
            }
        }
    }
}

/// An alternating renewal link: on periods from `on`, outages from `off`,
/// independent. Its steady-state availability is, by the renewal-reward
/// theorem, `P_A = E[T_on] / (E[T_on] + E[T_off])`.
///
/// With exponential laws of rates `lambda_off` (on) and `lambda_on` (off) it
/// is the paper's [`crate::MarkovLink`] (same law; a different stream of
/// draws only for [`StartState::Stationary`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SemiMarkovLink {
    /// Law of the on durations `T_on`.
    pub on: DwellLaw,
    /// Law of the outage durations `T_off`.
    pub off: DwellLaw,
    /// The state at `t = 0`; [`StartState::Stationary`] draws the state with
    /// probability `P_A` and its first dwell from the residual-life law.
    pub start: StartState,
}

impl SemiMarkovLink {
    /// The link with the given dwell laws, starting on.
    #[must_use]
    pub const fn new(on: DwellLaw, off: DwellLaw) -> Self {
        Self {
            on,
            off,
            start: StartState::On,
        }
    }

    /// The same link with another start state.
    #[must_use]
    pub fn with_start(self, start: StartState) -> Self {
        Self { start, ..self }
    }
}

impl LinkModel for SemiMarkovLink {
    fn availability(&self) -> Probability {
        let (m_on, m_off) = (self.on.mean_s(), self.off.mean_s());
        saturating_probability(m_on / (m_on + m_off))
    }

    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        let horizon_s = seconds("horizon_s", horizon_s)?;
        let stationary = self.start == StartState::Stationary;
        let initial_on = match self.start {
            StartState::On => true,
            StartState::Off => false,
            StartState::Stationary => rng.random::<f64>() < self.availability().get(),
        };
        let (on_law, off_law) = (&self.on, &self.off);
        fill_alternating(out, initial_on, horizon_s, |on, first| {
            let law = if on { on_law } else { off_law };
            if first && stationary {
                law.sample_residual_s(rng)
            } else {
                law.sample_s(rng)
            }
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::sample_rng;
    use approx::assert_relative_eq;

    #[test]
    fn means_and_availability() {
        let w = DwellLaw::weibull(1.0, 2.0).unwrap();
        assert_relative_eq!(w.mean_s(), 2.0, max_relative = 1e-13);
        let w = DwellLaw::weibull(0.5, 1.0).unwrap();
        assert_relative_eq!(w.mean_s(), 2.0, max_relative = 1e-13); // Gamma(3)
        let l = DwellLaw::log_normal_from_mean(3.0, 0.5).unwrap();
        assert_relative_eq!(l.mean_s(), 3.0, max_relative = 1e-13);
        let link = SemiMarkovLink::new(DwellLaw::exponential(0.05).unwrap(), w);
        assert_relative_eq!(link.availability().get(), 20.0 / 22.0, max_relative = 1e-13);
    }

    #[test]
    fn bad_parameters_name_their_field() {
        let field = |r: Result<DwellLaw>| match r {
            Err(LinkError::OutOfRange { field, .. }) => field,
            Err(LinkError::Rcp(rcp_metrics::RcpError::OutOfRange { field, .. })) => field,
            other => panic!("unexpected {other:?}"),
        };
        assert_eq!(field(DwellLaw::exponential(0.0)), "rate_per_s");
        assert_eq!(field(DwellLaw::weibull(0.0, 1.0)), "shape");
        assert_eq!(field(DwellLaw::weibull(1.0, f64::NAN)), "scale_s");
        assert_eq!(field(DwellLaw::log_normal(f64::NAN, 1.0)), "mu");
        assert_eq!(field(DwellLaw::log_normal(0.0, -1.0)), "sigma");
        assert_eq!(field(DwellLaw::log_normal_from_mean(-1.0, 1.0)), "mean_s");
    }

    #[test]
    fn sample_means_match() {
        // n = 40_000; tolerance 5 standard errors, sd computed from the sample.
        let mut rng = sample_rng(21, 0);
        let n = 40_000;
        for law in [
            DwellLaw::weibull(0.7, 1.5).unwrap(),
            DwellLaw::log_normal_from_mean(2.0, 0.8).unwrap(),
        ] {
            let x: Vec<f64> = (0..n).map(|_| law.sample_s(&mut rng)).collect();
            let mean = x.iter().sum::<f64>() / n as f64;
            let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
            let tol = 5.0 * sd / (n as f64).sqrt();
            assert!((mean - law.mean_s()).abs() < tol, "{law:?}: {mean}");
        }
    }
}
