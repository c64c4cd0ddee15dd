//! RCP metrics of a measured (or sampled) link record: the empirical
//! counterparts of the Markov link's closed forms, from the record's on and
//! off intervals.
//!
//! With on periods `T_on,i` and outages `T_off,j` over a record of length
//! `D`:
//!
//! - availability `P_A = sum_i T_on,i / D`;
//! - continuity over `tau`, the fraction of on time from which the link
//!   stays on for at least `tau`:
//!   `P_C(tau) = sum_i max(0, T_on,i - tau) / sum_i T_on,i`
//!   (for exponential on periods of rate `lambda_off` its expectation is
//!   the paper's `e^{-lambda_off tau}`);
//! - communicability `P_comm = P_A P_C(tau_msg + eps)`, as the paper's
//!   `P_A e^{-lambda_off (tau_msg + eps)}`;
//! - the outage statistics (count, mean, median, 95th percentile, largest).
//!
//! The record's first and last intervals are cut by its ends and counted as
//! recorded (a long record makes this small).
//!
//! ```
//! use rcp_metrics::{MeasuredMetrics, Seconds};
//!
//! // On 10 s, off 2 s, on 28 s.
//! let m = MeasuredMetrics::from_intervals([(0.0, 10.0, true), (10.0, 12.0, false), (12.0, 40.0, true)])?;
//! assert_eq!(m.availability.get(), 38.0 / 40.0);
//! assert_eq!(m.outages, 1);
//! let p_c = m.continuity(Seconds::new(5.0)?); // (5 + 23) / 38
//! assert!((p_c.get() - 28.0 / 38.0).abs() < 1e-15);
//! # Ok::<(), rcp_metrics::RcpError>(())
//! ```

use crate::error::{RcpError, Result};
use crate::units::{Probability, Seconds};

/// The RCP metrics of a link record (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredMetrics {
    /// The record's length `D` (s).
    pub duration_s: f64,
    /// `P_A`, the on fraction.
    pub availability: Probability,
    /// Number of outages.
    pub outages: usize,
    /// Mean outage (s); 0 without outages.
    pub mean_outage_s: f64,
    /// Median outage (s), interpolated between order statistics.
    pub median_outage_s: f64,
    /// 95th-percentile outage (s), interpolated between order statistics.
    pub p95_outage_s: f64,
    /// Longest outage (s).
    pub max_outage_s: f64,
    /// Mean on period (s).
    pub mean_on_s: f64,
    /// The on periods (s), for [`MeasuredMetrics::continuity`].
    on_periods_s: Vec<f64>,
}

impl MeasuredMetrics {
    /// The metrics of the intervals `(start_s, end_s, on)` of a record, in
    /// order and contiguous from its start.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] naming `intervals` when one is not finite,
    /// has `end < start`, or the record is empty (zero length).
    pub fn from_intervals(intervals: impl IntoIterator<Item = (f64, f64, bool)>) -> Result<Self> {
        let mut on_periods_s = Vec::new();
        let mut outages_s = Vec::new();
        let mut duration_s = 0.0;
        for (a, b, on) in intervals {
            if !(a.is_finite() && b.is_finite() && b >= a) {
                return Err(RcpError::OutOfRange {
                    field: "intervals",
                    value: b - a,
                    allowed: "finite intervals with end >= start",
                });
            }
            let d = b - a;
            duration_s += d;
            if d > 0.0 {
                if on {
                    on_periods_s.push(d);
                } else {
                    outages_s.push(d);
                }
            }
        }
        if duration_s <= 0.0 {
            return Err(RcpError::OutOfRange {
                field: "intervals",
                value: duration_s,
                allowed: "a record of positive length",
            });
        }
        let on_s: f64 = on_periods_s.iter().sum();
        outages_s.sort_by(f64::total_cmp);
        let n = outages_s.len();
        // Linear interpolation between order statistics (type 7).
        let quantile = |q: f64| {
            if n == 0 {
                return 0.0;
            }
            #[allow(clippy::cast_precision_loss, reason = "a count of outages")]
            let h = q * (n - 1) as f64;
            #[expect(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "h in [0, n - 1]"
            )]
            let i = (h.floor() as usize).min(n - 1);
            let j = (i + 1).min(n - 1);
            #[allow(clippy::cast_precision_loss, reason = "an index")]
            let frac = h - i as f64;
            outages_s[i] + frac * (outages_s[j] - outages_s[i])
        };
        #[allow(clippy::cast_precision_loss, reason = "counts of intervals")]
        let mean = |v: &[f64]| {
            if v.is_empty() {
                0.0
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        Ok(Self {
            duration_s,
            availability: Probability::new_named(
                "availability",
                (on_s / duration_s).clamp(0.0, 1.0),
            )?,
            outages: n,
            mean_outage_s: mean(&outages_s),
            median_outage_s: quantile(0.5),
            p95_outage_s: quantile(0.95),
            max_outage_s: outages_s.last().copied().unwrap_or(0.0),
            mean_on_s: mean(&on_periods_s),
            on_periods_s,
        })
    }

    /// `P_C(tau)`: the fraction of on time from which the link stays on for
    /// at least `tau` (1 for `tau = 0`; 0 when the link is never on).
    #[must_use]
    pub fn continuity(&self, tau: Seconds) -> Probability {
        let total: f64 = self.on_periods_s.iter().sum();
        if total <= 0.0 {
            return Probability::ZERO;
        }
        let kept: f64 = self
            .on_periods_s
            .iter()
            .map(|t| (t - tau.get()).max(0.0))
            .sum();
        Probability::new((kept / total).clamp(0.0, 1.0)).unwrap_or(Probability::ZERO)
    }

    /// `P_comm = P_A P_C(tau_msg + eps)`.
    #[must_use]
    pub fn communicability(&self, tau_msg: Seconds, eps: Seconds) -> Probability {
        let tau = Seconds::new(tau_msg.get() + eps.get()).unwrap_or(tau_msg);
        let p = self.availability.get() * self.continuity(tau).get();
        Probability::new(p.clamp(0.0, 1.0)).unwrap_or(Probability::ZERO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Continuity is a probability, 1 at zero, non-increasing in tau;
        /// availability is the on fraction.
        #[test]
        fn continuity_is_a_non_increasing_probability(
            durations in proptest::collection::vec(0.01f64..100.0, 1..40),
            tau1 in 0.0f64..50.0,
            dtau in 0.0f64..50.0,
        ) {
            let mut t = 0.0;
            let intervals: Vec<_> = durations.iter().enumerate().map(|(i, d)| {
                let iv = (t, t + d, i % 2 == 0);
                t += d;
                iv
            }).collect();
            let m = MeasuredMetrics::from_intervals(intervals).unwrap();
            let c0 = m.continuity(Seconds::new(0.0).unwrap()).get();
            prop_assert!((c0 - 1.0).abs() < 1e-12);
            let c1 = m.continuity(Seconds::new(tau1).unwrap()).get();
            let c2 = m.continuity(Seconds::new(tau1 + dtau).unwrap()).get();
            prop_assert!((0.0..=1.0).contains(&c1) && c2 <= c1 + 1e-15);
            let on: f64 = durations.iter().step_by(2).sum();
            prop_assert!((m.availability.get() - on / t).abs() < 1e-12);
            prop_assert_eq!(m.outages, durations.len() / 2);
        }
    }

    #[test]
    fn bad_records_name_the_field() {
        assert!(MeasuredMetrics::from_intervals([]).is_err());
        assert!(MeasuredMetrics::from_intervals([(0.0, f64::NAN, true)]).is_err());
        assert!(MeasuredMetrics::from_intervals([(2.0, 1.0, true)]).is_err());
    }

    #[test]
    fn outage_quantiles_interpolate() {
        let m = MeasuredMetrics::from_intervals([
            (0.0, 1.0, true),
            (1.0, 1.4, false),
            (1.4, 5.0, true),
            (5.0, 7.6, false),
        ])
        .unwrap();
        assert!((m.median_outage_s - 1.5).abs() < 1e-12);
        assert!((m.p95_outage_s - (0.4 + 0.95 * 2.2)).abs() < 1e-12);
        assert!((m.max_outage_s - 2.6).abs() < 1e-12);
    }
}
