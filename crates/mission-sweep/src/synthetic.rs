//! A cheap synthetic runner: a **test double** for the simulator.
//!
//! Its outcomes are an invented, deterministic function of `(P_A, eps,
//! master_seed, index)`, chosen only so that tests and demos of the sweep,
//! envelope and figure code have something with structure to look at. They
//! are not simulation results and must never be reported as such: the
//! runner's [`RunnerFactory::describe`] carries `"test_double": true`, which
//! every envelope and report copies into its output.

use commlink::{Substream, substream_rng};
use rand::RngExt;
use serde_json::json;

use crate::{FailureKind, RunnerError, RunnerFactory, SampleResult, SampleRunner, SampleSpec};

/// The substream the synthetic runner draws from (distinct from the
/// design's).
const SYNTHETIC_SUBSTREAM: u8 = 5;

/// Builds [`SyntheticRunner`]s (a test double, see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRunnerFactory {
    /// Latency (s) at which the invented success probability has halved at
    /// `P_A = 1`. By default `0.07`.
    pub eps_half_s: f64,
    /// Sleep per sample (microseconds), so that tests can interrupt a
    /// sweep mid-run. By default `0`.
    pub sleep_us: u64,
}

impl Default for SyntheticRunnerFactory {
    fn default() -> Self {
        Self {
            eps_half_s: 0.07,
            sleep_us: 0,
        }
    }
}

impl RunnerFactory for SyntheticRunnerFactory {
    type Runner = SyntheticRunner;

    fn build(&self) -> Result<SyntheticRunner, RunnerError> {
        if !(self.eps_half_s.is_finite() && self.eps_half_s > 0.0) {
            return Err(format!("eps_half_s = {} must be finite and > 0", self.eps_half_s).into());
        }
        let substream = Substream::custom(SYNTHETIC_SUBSTREAM).map_err(|e| e.to_string())?;
        Ok(SyntheticRunner {
            settings: self.clone(),
            substream,
        })
    }

    fn describe(&self) -> serde_json::Value {
        // `sleep_us` changes no outcome and is left out of the fingerprint.
        json!({
            "runner": "synthetic",
            "test_double": true,
            "eps_half_s": self.eps_half_s,
        })
    }
}

/// The synthetic runner (a test double, see the module docs).
#[derive(Debug, Clone)]
pub struct SyntheticRunner {
    settings: SyntheticRunnerFactory,
    substream: Substream,
}

impl SyntheticRunner {
    /// The invented success probability:
    /// `max(0, 1 - 3 (1 - P_A)^2) / (1 + (eps / eps_half)^6)`.
    #[must_use]
    pub fn success_probability(&self, p_a: f64, eps_s: f64) -> f64 {
        let x = eps_s / self.settings.eps_half_s;
        (1.0 - 3.0 * (1.0 - p_a).powi(2)).max(0.0) / (1.0 + x.powi(6))
    }
}

impl SampleRunner for SyntheticRunner {
    fn run(&mut self, sample: &SampleSpec) -> Result<SampleResult, RunnerError> {
        if self.settings.sleep_us > 0 {
            std::thread::sleep(std::time::Duration::from_micros(self.settings.sleep_us));
        }
        let mut rng = substream_rng(sample.master_seed, sample.index, self.substream);
        let u: f64 = rng.random();
        let jitter: f64 = rng.random();
        let success = u < self.success_probability(sample.p_a, sample.eps_s);
        let base_s = 76.0 + 40.0 * (1.0 - sample.p_a) + 60.0 * sample.eps_s + 2.0 * jitter;
        let off = (1.0 - sample.p_a) * (0.5 + jitter);
        Ok(if success {
            SampleResult {
                success,
                completion_time_s: Some(base_s),
                failure_reason: None,
                end_time_s: base_s,
                waypoints_reached: 4,
                min_altitude_ft: 3790.0 - 10.0 * jitter,
                link_off_fraction: off.min(1.0),
            }
        } else {
            let reason = if jitter < 0.5 {
                FailureKind::TimeLimit
            } else {
                FailureKind::GroundImpact
            };
            SampleResult {
                success,
                completion_time_s: None,
                failure_reason: Some(reason),
                end_time_s: if reason == FailureKind::TimeLimit {
                    150.0
                } else {
                    20.0 + 100.0 * jitter
                },
                waypoints_reached: u32::from(u >= 0.25)
                    + u32::from(u >= 0.5)
                    + u32::from(u >= 0.75),
                min_altitude_ft: if reason == FailureKind::GroundImpact {
                    0.0
                } else {
                    3500.0
                },
                link_off_fraction: off.min(1.0),
            }
        })
    }
}
