//! One-way latency models: constant `eps`, uplink/downlink pairs and jitter.

use rand::RngExt;

use crate::error::{LinkError, Result, positive, seconds};
use crate::sampling::standard_normal;
use crate::seed::SampleRng;

/// The law of the one-way latency of a message (s).
///
/// Built only through its validating constructors; every draw is finite and
/// `>= 0`. The paper uses [`LatencyModel::constant`] `eps`, with total control
/// delay `2 eps` (uplink plus downlink, see [`LinkLatency::symmetric`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencyModel(Kind);

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Constant { eps_s: f64 },
    Uniform { min_s: f64, max_s: f64 },
    TruncatedNormal(TruncatedNormal),
}

/// The settings of a truncated-normal jitter: `N(mean_s, sd_s^2)` conditioned
/// on `[min_s, max_s]`, with `0 <= min_s <= mean_s <= max_s`.
///
/// Requiring the mean inside the window keeps the sampler's acceptance rate
/// above 1/3 (see [`LatencyModel::truncated_normal`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruncatedNormal {
    /// Mean of the untruncated normal (s).
    pub mean_s: f64,
    /// Standard deviation of the untruncated normal (s), `> 0`.
    pub sd_s: f64,
    /// Lower bound (s), `>= 0`.
    pub min_s: f64,
    /// Upper bound (s), finite.
    pub max_s: f64,
}

impl LatencyModel {
    /// A constant one-way latency `eps_s` (s); zero is legal.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `eps_s` unless it is finite and `>= 0`.
    pub fn constant(eps_s: f64) -> Result<Self> {
        Ok(Self(Kind::Constant {
            eps_s: seconds("eps_s", eps_s)?,
        }))
    }

    /// Uniform jitter on `[min_s, max_s]` (s).
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `min_s` or `max_s` unless each is finite and
    /// `>= 0`; [`LinkError::Inconsistent`] if `min_s > max_s`.
    pub fn uniform(min_s: f64, max_s: f64) -> Result<Self> {
        let (min_s, max_s) = ordered(seconds("min_s", min_s)?, seconds("max_s", max_s)?)?;
        Ok(Self(Kind::Uniform { min_s, max_s }))
    }

    /// Truncated-normal jitter. Sampled by rejection: from the normal itself
    /// when `max_s - min_s >= sd_s`, otherwise from a uniform proposal on
    /// `[min_s, max_s]` accepted with probability
    /// `exp(-(x - mean_s)^2 / (2 sd_s^2))`; with the mean inside the window
    /// both accept at least a third of the proposals. After 1000 rejections
    /// (probability below `1e-170`) the draw is `mean_s`.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `min_s`, `max_s` or `mean_s` unless finite
    /// and `>= 0`; [`LinkError::OutOfRange`] naming `sd_s` unless finite and
    /// `> 0`; [`LinkError::Inconsistent`] unless
    /// `min_s <= mean_s <= max_s`.
    pub fn truncated_normal(settings: TruncatedNormal) -> Result<Self> {
        let min_s = seconds("min_s", settings.min_s)?;
        let max_s = seconds("max_s", settings.max_s)?;
        let mean_s = seconds("mean_s", settings.mean_s)?;
        let sd_s = positive("sd_s", settings.sd_s, "finite and in (0, inf) s")?;
        ordered(min_s, max_s)?;
        if mean_s < min_s {
            return Err(LinkError::Inconsistent {
                field: "mean_s",
                value: mean_s,
                relation: "at least",
                other: "min_s",
                other_value: min_s,
            });
        }
        if mean_s > max_s {
            return Err(LinkError::Inconsistent {
                field: "mean_s",
                value: mean_s,
                relation: "at most",
                other: "max_s",
                other_value: max_s,
            });
        }
        Ok(Self(Kind::TruncatedNormal(TruncatedNormal {
            mean_s,
            sd_s,
            min_s,
            max_s,
        })))
    }

    /// The smallest and largest latency this model can draw (s).
    #[must_use]
    pub const fn bounds_s(&self) -> (f64, f64) {
        match self.0 {
            Kind::Constant { eps_s } => (eps_s, eps_s),
            Kind::Uniform { min_s, max_s } => (min_s, max_s),
            Kind::TruncatedNormal(t) => (t.min_s, t.max_s),
        }
    }

    /// One latency draw (s). A constant model draws nothing from `rng`; the
    /// uniform one draws one number, the truncated normal a variable count.
    pub fn sample_s(&self, rng: &mut SampleRng) -> f64 {
        match self.0 {
            Kind::Constant { eps_s } => eps_s,
            Kind::Uniform { min_s, max_s } => {
                // min + u (max - min), u in [0, 1): in [min, max].
                (max_s - min_s)
                    .mul_add(rng.random::<f64>(), min_s)
                    .min(max_s)
            }
            Kind::TruncatedNormal(t) => sample_truncated_normal(&t, rng),
        }
    }
}

impl Default for LatencyModel {
    /// Zero latency.
    fn default() -> Self {
        Self(Kind::Constant { eps_s: 0.0 })
    }
}

fn ordered(min_s: f64, max_s: f64) -> Result<(f64, f64)> {
    if min_s <= max_s {
        Ok((min_s, max_s))
    } else {
        Err(LinkError::Inconsistent {
            field: "min_s",
            value: min_s,
            relation: "at most",
            other: "max_s",
            other_value: max_s,
        })
    }
}

fn sample_truncated_normal(t: &TruncatedNormal, rng: &mut SampleRng) -> f64 {
    let width = t.max_s - t.min_s;
    for _ in 0..1000 {
        if width >= t.sd_s {
            let x = t.sd_s.mul_add(standard_normal(rng), t.mean_s);
            if (t.min_s..=t.max_s).contains(&x) {
                return x;
            }
        } else {
            let x = width.mul_add(rng.random::<f64>(), t.min_s).min(t.max_s);
            let z = (x - t.mean_s) / t.sd_s;
            if rng.random::<f64>() < (-0.5 * z * z).exp() {
                return x;
            }
        }
    }
    t.mean_s
}

/// The latencies of the two directions of the C2 link: uplink (ground
/// station to aircraft, commands) and downlink (aircraft to ground,
/// telemetry). The control delay seen by the pilot is their sum.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkLatency {
    /// Ground-to-aircraft latency. By default zero.
    pub uplink: LatencyModel,
    /// Aircraft-to-ground latency. By default zero.
    pub downlink: LatencyModel,
}

impl LinkLatency {
    /// The paper's link: the same constant `eps_s` both ways, so the control
    /// delay is `2 eps` (`u(t) = X(t) u(t - 2 eps)`).
    ///
    /// # Errors
    /// As [`LatencyModel::constant`].
    pub fn symmetric(eps_s: f64) -> Result<Self> {
        let l = LatencyModel::constant(eps_s)?;
        Ok(Self {
            uplink: l,
            downlink: l,
        })
    }

    /// The bounds of the round-trip control delay `uplink + downlink` (s).
    #[must_use]
    pub fn control_delay_bounds_s(&self) -> (f64, f64) {
        let (a, b) = self.uplink.bounds_s();
        let (c, d) = self.downlink.bounds_s();
        (a + c, b + d)
    }
}

/// What happens to a message that a newer message overtakes (arrives first),
/// which jitter makes possible.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OvertakingRule {
    /// The older message is discarded when it arrives after a newer one: the
    /// receiver never goes back to older data. The default, and what a
    /// zero-order-hold receiver of commands should do.
    #[default]
    DropStale,
    /// First in, first out: a message is held back until the one sent before
    /// it has arrived, `arrival_k = max(t_k + latency_k, arrival_{k-1})`.
    Fifo,
    /// Every message is delivered when it arrives, older ones after newer
    /// ones (the receiver may step back to older data).
    DeliverOutOfOrder,
}

impl rcp_metrics::Named for OvertakingRule {
    const ALL: &'static [Self] = &[Self::DropStale, Self::Fifo, Self::DeliverOutOfOrder];

    /// `drop-stale`, `fifo`, `out-of-order`: the names of flags, files and
    /// manifests.
    fn name(self) -> &'static str {
        match self {
            Self::DropStale => "drop-stale",
            Self::Fifo => "fifo",
            Self::DeliverOutOfOrder => "out-of-order",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::sample_rng;
    use approx::assert_relative_eq;

    #[test]
    fn draws_stay_within_bounds_and_have_the_right_mean() {
        let mut rng = sample_rng(5, 0);
        let n = 20_000;
        for model in [
            LatencyModel::uniform(0.02, 0.08).unwrap(),
            // Symmetric truncation: the mean stays mean_s. Both branches.
            LatencyModel::truncated_normal(TruncatedNormal {
                mean_s: 0.05,
                sd_s: 0.01,
                min_s: 0.03,
                max_s: 0.07,
            })
            .unwrap(),
            LatencyModel::truncated_normal(TruncatedNormal {
                mean_s: 0.05,
                sd_s: 0.1,
                min_s: 0.04,
                max_s: 0.06,
            })
            .unwrap(),
        ] {
            let (lo, hi) = model.bounds_s();
            let x: Vec<f64> = (0..n).map(|_| model.sample_s(&mut rng)).collect();
            assert!(x.iter().all(|v| (lo..=hi).contains(v)), "{model:?}");
            let mean = x.iter().sum::<f64>() / n as f64;
            // 5 sigma, sd at most (hi - lo) / 2.
            let tol = 5.0 * 0.5 * (hi - lo) / (n as f64).sqrt();
            assert!((mean - 0.05).abs() < tol, "{model:?}: {mean}");
        }
        let zero = LatencyModel::default();
        assert_relative_eq!(zero.sample_s(&mut rng), 0.0);
        let l = LinkLatency::symmetric(0.05).unwrap();
        assert_relative_eq!(l.control_delay_bounds_s().1, 0.1);
    }

    #[test]
    fn bad_latencies_name_their_field() {
        let e = LatencyModel::constant(-0.1).unwrap_err();
        assert!(e.to_string().contains("eps_s"), "{e}");
        let e = LatencyModel::uniform(0.2, 0.1).unwrap_err();
        assert!(
            matches!(e, LinkError::Inconsistent { field: "min_s", .. }),
            "{e}"
        );
        let e = LatencyModel::truncated_normal(TruncatedNormal {
            mean_s: 0.2,
            sd_s: 0.1,
            min_s: 0.0,
            max_s: 0.1,
        })
        .unwrap_err();
        assert!(
            matches!(
                e,
                LinkError::Inconsistent {
                    field: "mean_s",
                    ..
                }
            ),
            "{e}"
        );
        let e = LatencyModel::truncated_normal(TruncatedNormal {
            mean_s: 0.05,
            sd_s: 0.0,
            min_s: 0.0,
            max_s: 0.1,
        })
        .unwrap_err();
        assert!(e.to_string().contains("sd_s"), "{e}");
    }
}
