//! The two-state (on/off) continuous-time Markov chain (CTMC) of the C2 link
//! and its closed-form metrics: availability, continuity and communicability.
//!
//! The link is *on* (`X(t) = 1`, service available) or *off* (`X(t) = 0`).
//! With the paper's convention the rates are named after the state they lead
//! **to**:
//!
//! - `lambda_on` (1/s): rate of the off -> on transition, so the outage
//!   duration is `T_off ~ Exp(lambda_on)` with mean `1 / lambda_on`;
//! - `lambda_off` (1/s): rate of the on -> off transition, so the on duration
//!   is `T_on ~ Exp(lambda_off)` with mean `1 / lambda_off`.

use crate::error::{RcpError, Result};
use crate::units::{Probability, Rate, Seconds, non_negative};

/// The transition rates of the two-state Markov link, in 1/s.
///
/// Invariant: both rates are finite and `>= 0`, and their sum (the *cycle
/// rate*) is `> 0`. A zero `lambda_off` is a link that never fails
/// (`P_A = 1`); a zero `lambda_on` is a link that never recovers (`P_A = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkRates {
    lambda_on: f64,
    lambda_off: f64,
}

impl LinkRates {
    /// The link from its two rates, `lambda_on` (off -> on) and `lambda_off`
    /// (on -> off), both in 1/s.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] naming `lambda_on_per_s` or `lambda_off_per_s`
    /// when a rate is NaN, infinite or negative, or both are zero.
    pub fn new(lambda_on_per_s: f64, lambda_off_per_s: f64) -> Result<Self> {
        let lambda_on = non_negative("lambda_on_per_s", lambda_on_per_s)?;
        let lambda_off = non_negative("lambda_off_per_s", lambda_off_per_s)?;
        if lambda_on + lambda_off > 0.0 {
            Ok(Self {
                lambda_on,
                lambda_off,
            })
        } else {
            Err(RcpError::OutOfRange {
                field: "lambda_on_per_s + lambda_off_per_s",
                value: lambda_on + lambda_off,
                allowed: "positive (at least one rate must be > 0)",
            })
        }
    }

    /// The link with steady-state availability `P_A` and cycle rate
    /// `nu = lambda_on + lambda_off` (1/s):
    /// `lambda_on = P_A * nu`, `lambda_off = (1 - P_A) * nu`.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] naming `availability` or `cycle_rate_per_s`.
    pub fn from_availability(availability: f64, cycle_rate_per_s: f64) -> Result<Self> {
        let p_a = Probability::new_named("availability", availability)?.get();
        let nu = Rate::new_named("cycle_rate_per_s", cycle_rate_per_s)?.get();
        Ok(Self {
            lambda_on: p_a * nu,
            lambda_off: (1.0 - p_a) * nu,
        })
    }

    /// The paper's link: availability `P_A` with `lambda_on + lambda_off = 1`
    /// per second, hence `lambda_on = P_A` and `lambda_off = 1 - P_A`.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] naming `availability`.
    pub fn paper(availability: f64) -> Result<Self> {
        Self::from_availability(availability, 1.0)
    }

    /// The link with steady-state availability `P_A` and mean outage
    /// duration `E[T_off] = 1 / lambda_on` (s):
    /// `lambda_on = 1 / E[T_off]`, `lambda_off = lambda_on * (1 - P_A) / P_A`.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] naming `availability` (which must be in
    /// `(0, 1]`: a link that is never on has no outage "duration") or
    /// `mean_outage_s` (which must be finite and `> 0`).
    pub fn from_availability_and_mean_outage(
        availability: f64,
        mean_outage_s: f64,
    ) -> Result<Self> {
        let p_a = Probability::new_named("availability", availability)?.get();
        if p_a <= 0.0 {
            return Err(RcpError::OutOfRange {
                field: "availability",
                value: availability,
                allowed: "in (0, 1] when a mean outage duration is given",
            });
        }
        let t_off = mean_outage_s;
        if !(t_off.is_finite() && t_off > 0.0) {
            return Err(RcpError::OutOfRange {
                field: "mean_outage_s",
                value: t_off,
                allowed: "a finite duration in (0, inf) s",
            });
        }
        let lambda_on = 1.0 / t_off;
        Ok(Self {
            lambda_on,
            lambda_off: lambda_on * (1.0 - p_a) / p_a,
        })
    }

    /// `lambda_on` (1/s), the off -> on rate.
    #[must_use]
    pub const fn lambda_on(&self) -> f64 {
        self.lambda_on
    }

    /// `lambda_off` (1/s), the on -> off rate.
    #[must_use]
    pub const fn lambda_off(&self) -> f64 {
        self.lambda_off
    }

    /// The cycle rate `lambda_on + lambda_off` (1/s), which sets how fast
    /// `P_A(t)` relaxes to the steady state.
    #[must_use]
    pub fn cycle_rate(&self) -> f64 {
        self.lambda_on + self.lambda_off
    }

    /// Mean on duration `E[T_on] = 1 / lambda_off` (s); infinite when
    /// `lambda_off = 0`.
    #[must_use]
    pub fn mean_on_duration_s(&self) -> f64 {
        1.0 / self.lambda_off
    }

    /// Mean outage duration `E[T_off] = 1 / lambda_on` (s); infinite when
    /// `lambda_on = 0`.
    #[must_use]
    pub fn mean_off_duration_s(&self) -> f64 {
        1.0 / self.lambda_on
    }

    /// Steady-state availability
    /// `P_A = lim_{t->inf} P_A(t) = lambda_on / (lambda_on + lambda_off)`,
    /// the long-run fraction of time the link is on.
    #[must_use]
    pub fn availability(&self) -> Probability {
        Probability::saturating(self.lambda_on / self.cycle_rate())
    }

    /// Transient availability `P_A(t)`, the probability that the link is on at
    /// time `t` given it was on at `t = 0` (the solution of
    /// `dP_A/dt = lambda_on - (lambda_on + lambda_off) P_A`, `P_A(0) = 1`):
    ///
    /// `P_A(t) = (1 - P_A) * exp(-(lambda_on + lambda_off) t) + P_A`,
    /// with `P_A` the steady state.
    #[must_use]
    pub fn availability_at(&self, t: Seconds) -> Probability {
        // Evaluated as 1 - (1 - P_A)(1 - e^{-nu t}) with `expm1`, which is
        // exactly 1 at t = 0 and accurate when nu t is small.
        let nu = self.cycle_rate();
        let unavailability = self.lambda_off / nu;
        Probability::saturating(1.0 - unavailability * -(-nu * t.get()).exp_m1())
    }

    /// Continuity `P_C(tau) = P(T_on >= tau) = exp(-lambda_off * tau)`: the
    /// probability that a link that is on stays on for `tau` seconds.
    #[must_use]
    pub fn continuity(&self, tau: Seconds) -> Probability {
        Probability::saturating((-self.lambda_off * tau.get()).exp())
    }

    /// Communicability
    /// `P_comm = P_A * exp(-lambda_off * (tau_msg + eps))`: the probability
    /// that a message of duration `tau_msg` (s) sent at a random time gets
    /// through a link with one-way latency `eps` (s), i.e. that the link is on
    /// at the send instant and stays on for `tau_msg + eps`.
    ///
    /// The paper writes it as the ratio of integrals
    /// `P_A * [int_{c}^{inf} (tau - c) f(tau) dtau] / [int_0^inf tau f(tau) dtau]`
    /// with `c = tau_msg + eps` and `f` the density of the on durations; with
    /// `f(tau) = lambda_off exp(-lambda_off tau)` the ratio is
    /// `exp(-lambda_off c)`. When `lambda_on + lambda_off = 1` this is
    /// [`communicability_normalized`].
    #[must_use]
    pub fn communicability(&self, tau_msg: Seconds, eps: Seconds) -> Probability {
        let c = tau_msg.get() + eps.get();
        Probability::saturating(self.availability().get() * (-self.lambda_off * c).exp())
    }

    /// The largest one-way latency `eps` (s) at which
    /// [`LinkRates::communicability`] stays at or above `required` for
    /// messages of duration `tau_msg`:
    ///
    /// `eps_max = ln(P_A / P_req) / lambda_off - tau_msg`.
    ///
    /// Returns `None` when even `eps = 0` does not reach `required`, and
    /// [`LatencyLimit::Unlimited`] when no latency can bring `P_comm` below it
    /// (`required = 0`, or `lambda_off = 0` with `P_A >= required`).
    #[must_use]
    pub fn max_latency_for(&self, required: Probability, tau_msg: Seconds) -> Option<LatencyLimit> {
        let p_a = self.availability().get();
        let req = required.get();
        if req <= 0.0 {
            return Some(LatencyLimit::Unlimited);
        }
        if p_a < req {
            return None;
        }
        if self.lambda_off <= 0.0 {
            return Some(LatencyLimit::Unlimited);
        }
        let eps_max = (p_a / req).ln() / self.lambda_off - tau_msg.get();
        if !eps_max.is_finite() {
            return Some(LatencyLimit::Unlimited);
        }
        if eps_max < 0.0 {
            // Guard against a rounding error right at the boundary: accept it
            // if the closed form at eps = 0 still meets the requirement.
            if self.communicability(tau_msg, Seconds::ZERO).get() >= req {
                return Some(LatencyLimit::AtMost(Seconds::ZERO));
            }
            return None;
        }
        Some(LatencyLimit::AtMost(Seconds(eps_max)))
    }
}

/// The paper's normalized communicability (`lambda_on + lambda_off = 1` per
/// second, so `lambda_off = 1 - P_A`):
///
/// `P_comm = P_A * exp(-(1 - P_A) * (tau_msg + eps))`,
///
/// with `P_A` the availability, `tau_msg` the transaction time (s) and `eps`
/// the one-way latency (s).
#[must_use]
pub fn communicability_normalized(
    availability: Probability,
    tau_msg: Seconds,
    eps: Seconds,
) -> Probability {
    let p_a = availability.get();
    Probability::saturating(p_a * (-(1.0 - p_a) * (tau_msg.get() + eps.get())).exp())
}

/// How the rates of a link change when its availability changes: what a
/// link designer holds fixed while trading availability for latency.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum LinkFamily {
    /// Fixed cycle rate `nu = lambda_on + lambda_off` (1/s); the paper uses
    /// `nu = 1`. See [`LinkRates::from_availability`].
    CycleRate(Rate),
    /// Fixed off -> on rate `lambda_on` (1/s), i.e. a fixed mean outage
    /// duration `E[T_off] = 1 / lambda_on`. See
    /// [`LinkRates::from_availability_and_mean_outage`] and
    /// [`LinkFamily::mean_outage`].
    OutageRate(Rate),
}

impl LinkFamily {
    /// The paper's family: cycle rate 1/s.
    #[must_use]
    pub fn paper() -> Self {
        Self::CycleRate(Rate(1.0))
    }

    /// A family with a fixed mean outage duration in seconds.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] naming `mean_outage_s` unless it is finite and
    /// `> 0`.
    pub fn mean_outage(mean_outage_s: f64) -> Result<Self> {
        // Stored as the rate lambda_on = 1 / E[T_off].
        let t = Rate::new_named("mean_outage_s", mean_outage_s)?;
        Rate::new_named("mean_outage_s", 1.0 / t.get()).map(Self::OutageRate)
    }

    /// The member of the family with availability `P_A`.
    ///
    /// # Errors
    /// As [`LinkRates::from_availability`] or
    /// [`LinkRates::from_availability_and_mean_outage`].
    pub fn with_availability(&self, availability: f64) -> Result<LinkRates> {
        match *self {
            Self::CycleRate(nu) => LinkRates::from_availability(availability, nu.get()),
            Self::OutageRate(lambda_on) => {
                LinkRates::from_availability_and_mean_outage(availability, 1.0 / lambda_on.get())
            }
        }
    }

    /// The smallest availability `P_A` for which the family's link reaches
    /// communicability `required` for messages of duration `tau_msg` (s) at
    /// one-way latency `eps` (s).
    ///
    /// In both families `P_comm` increases strictly with `P_A` and equals 1 at
    /// `P_A = 1`, so the answer always exists; it is found by bisection to
    /// about 1e-15 (at most 200 steps), then the returned `P_A` is checked to
    /// meet `required`.
    #[must_use]
    pub fn min_availability_for(
        &self,
        required: Probability,
        tau_msg: Seconds,
        eps: Seconds,
    ) -> Probability {
        let req = required.get();
        if req <= 0.0 {
            return Probability::ZERO;
        }
        let meets = |p: f64| -> bool {
            self.with_availability(p)
                .map(|l| l.communicability(tau_msg, eps).get() >= req)
                .unwrap_or(false)
        };
        // Invariant: meets(hi) is true (P_comm(1) = 1 >= req), meets(lo) false.
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if meets(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Probability::saturating(hi)
    }
}

/// The answer to "how much one-way latency can the link take?".
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LatencyLimit {
    /// Any latency meets the requirement.
    Unlimited,
    /// Latencies up to and including this one meet the requirement.
    AtMost(Seconds),
}

impl LatencyLimit {
    /// The limit in seconds, `f64::INFINITY` when unlimited.
    #[must_use]
    pub fn as_secs(self) -> f64 {
        match self {
            Self::Unlimited => f64::INFINITY,
            Self::AtMost(s) => s.get(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn s(v: f64) -> Seconds {
        Seconds::new(v).unwrap()
    }

    #[test]
    fn paper_convention_gives_lambda_on_equal_to_availability() {
        let l = LinkRates::paper(0.95).unwrap();
        assert_relative_eq!(l.lambda_on(), 0.95);
        assert_relative_eq!(l.lambda_off(), 0.05, epsilon = 1e-15);
        assert_relative_eq!(l.availability().get(), 0.95);
    }

    #[test]
    fn mean_outage_constructor_round_trips() {
        let l = LinkRates::from_availability_and_mean_outage(0.99, 2.0).unwrap();
        assert_relative_eq!(l.mean_off_duration_s(), 2.0);
        assert_relative_eq!(l.availability().get(), 0.99, max_relative = 1e-14);
        // Mean on duration: P_A / (1 - P_A) * E[T_off] = 198 s.
        assert_relative_eq!(l.mean_on_duration_s(), 198.0, max_relative = 1e-12);
    }

    #[test]
    fn degenerate_links_are_legal() {
        let always = LinkRates::paper(1.0).unwrap();
        assert_relative_eq!(always.continuity(s(1e6)).get(), 1.0);
        assert_eq!(
            always.max_latency_for(Probability::new(0.99).unwrap(), s(0.2)),
            Some(LatencyLimit::Unlimited)
        );
        let never = LinkRates::paper(0.0).unwrap();
        assert_relative_eq!(never.communicability(s(0.0), s(0.0)).get(), 0.0);
        assert_eq!(
            never.max_latency_for(Probability::new(0.5).unwrap(), s(0.0)),
            None
        );
    }

    #[test]
    fn bad_rates_name_their_field() {
        let e = LinkRates::new(f64::NAN, 1.0).unwrap_err();
        assert!(
            matches!(
                e,
                RcpError::OutOfRange {
                    field: "lambda_on_per_s",
                    ..
                }
            ),
            "{e}"
        );
        let e = LinkRates::new(1.0, -1.0).unwrap_err();
        assert!(
            matches!(
                e,
                RcpError::OutOfRange {
                    field: "lambda_off_per_s",
                    ..
                }
            ),
            "{e}"
        );
        assert!(LinkRates::new(0.0, 0.0).is_err());
        let e = LinkRates::paper(1.5).unwrap_err();
        assert!(e.to_string().contains("`availability`"), "{e}");
        assert!(e.to_string().contains("[0, 1]"), "{e}");
        let e = LinkRates::from_availability_and_mean_outage(0.0, 1.0).unwrap_err();
        assert!(
            matches!(
                e,
                RcpError::OutOfRange {
                    field: "availability",
                    ..
                }
            ),
            "{e}"
        );
        let e = LinkRates::from_availability_and_mean_outage(0.9, 0.0).unwrap_err();
        assert!(
            matches!(
                e,
                RcpError::OutOfRange {
                    field: "mean_outage_s",
                    ..
                }
            ),
            "{e}"
        );
        assert!(LinkRates::from_availability(0.9, f64::INFINITY).is_err());
    }

    #[test]
    fn communicability_at_the_paper_acars_point() {
        // P_A = 0.95, eps = 0.05 s, tau_msg = 448 / 2400 s.
        let l = LinkRates::paper(0.95).unwrap();
        let tau = s(448.0 / 2400.0);
        let expected = 0.95 * (-0.05_f64 * (448.0 / 2400.0 + 0.05)).exp();
        assert_relative_eq!(
            l.communicability(tau, s(0.05)).get(),
            expected,
            max_relative = 1e-15
        );
        // 0.95 * exp(-0.0118333...) by hand.
        assert_relative_eq!(expected, 0.938_824_585, max_relative = 1e-9);
    }

    #[test]
    fn max_latency_is_the_boundary() {
        let l = LinkRates::paper(0.97).unwrap();
        let req = Probability::new(0.95).unwrap();
        let tau = s(0.18);
        let LatencyLimit::AtMost(eps) = l.max_latency_for(req, tau).unwrap() else {
            panic!("expected a finite limit");
        };
        assert_relative_eq!(
            l.communicability(tau, eps).get(),
            0.95,
            max_relative = 1e-12
        );
        assert!(l.communicability(tau, s(eps.get() * 1.01)).get() < 0.95);
    }

    #[test]
    fn min_availability_is_the_boundary() {
        let fam = LinkFamily::paper();
        let req = Probability::new(0.9).unwrap();
        let (tau, eps) = (s(0.1867), s(0.08));
        let p = fam.min_availability_for(req, tau, eps).get();
        let at = |p: f64| {
            fam.with_availability(p)
                .unwrap()
                .communicability(tau, eps)
                .get()
        };
        assert!(at(p) >= 0.9);
        assert!(at(p - 1e-12) < 0.9);
    }
}
