//! Importance sampling of the Markov link's traces, for failure
//! probabilities too small for plain Monte Carlo (issue 23's link layer).
//!
//! A trace of the two-state link ([`crate::MarkovLink`], starting on) on
//! `[0, t_end]` with `N10` on-to-off and `N01` off-to-on switches, `T_on`
//! seconds on and `T_off` off has the density
//! `lambda_off^N10 lambda_on^N01 exp(-lambda_off T_on - lambda_on T_off)`
//! (the last, unfinished dwell contributes its survival term). Sampled
//! under other rates `lambda~` (longer, more frequent outages: a *tilt*),
//! each trace carries the likelihood ratio
//!
//! `ln L = N10 ln(lambda_off / lambda~_off) + N01 ln(lambda_on / lambda~_on)
//!        - (lambda_off - lambda~_off) T_on - (lambda_on - lambda~_on) T_off`
//!
//! ([`log_likelihood_ratio`]), and `p = E_nominal[1_fail] =
//! E_tilt[L 1_fail]`. `t_end` is when the flight's outcome is decided (the
//! end of the flight): a stopping time, so the ratio up to it is exact.
//!
//! [`TiltedMarkov`] adds two refinements:
//!
//! - *forcing*: with a horizon `H`, the first on-dwell is drawn from the
//!   exponential truncated to `[0, H]`, so every trace has an outage before
//!   `H`. Then `p = e^{-lambda_off H} f_0 + (1 - e^{-lambda_off H})
//!   E_Q[L 1_fail]`, `f_0` the outcome of the trace with no outage (one
//!   deterministic flight), and `L` includes the constant
//!   `(1 - e^{-lambda~_off H}) / (1 - e^{-lambda_off H})`. The ratio is
//!   taken up to `max(t_end, first switch)`, which is also a stopping time.
//! - a *defensive mixture*: with probability `alpha` a trace is drawn from
//!   the (forced) nominal law, so `L = 1 / (alpha + (1 - alpha) / L_Q) <=
//!   1 / alpha`: failure kinds the tilt misses keep a bounded weight.
//!
//! [`cross_entropy_rates`] is the closed-form cross-entropy update of the
//! tilt from pilot runs: each rate is the weighted count of its switches
//! over the weighted time spent in the state it leaves.
//!
//! ```
//! use commlink::importance::TiltedMarkov;
//! use commlink::{sample_rng, LinkTrace};
//! use rcp_metrics::LinkRates;
//!
//! // P_A = 0.999 with a 1 s mean outage, tilted to ten times more frequent
//! // outages of ten times the length, forced to an outage within 100 s.
//! let nominal = LinkRates::new(1.0, 1.0 / 999.0)?;
//! let tilt = LinkRates::new(0.1, 10.0 / 999.0)?;
//! let sampler = TiltedMarkov::new(nominal, tilt, Some(100.0), 0.1)?;
//! let mut rng = sample_rng(7, 0);
//! let mut trace = LinkTrace::default();
//! sampler.sample_into(150.0, &mut rng, &mut trace)?;
//! assert!(!trace.switches_s().is_empty() && trace.switches_s()[0] <= 100.0);
//! let w = sampler.log_weight(&trace, 150.0)?.exp();
//! assert!(w > 0.0 && w <= 1.0 / 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rand::RngExt;
use rcp_metrics::{LinkRates, Probability};

use crate::error::{LinkError, Result, seconds};
use crate::model::{LinkModel, fill_alternating};
use crate::sampling::exponential;
use crate::seed::SampleRng;
use crate::trace::LinkTrace;

/// What the likelihood ratio of a trace on `[0, t_end]` depends on.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TraceStats {
    /// On-to-off switches `N10` in `(0, t_end]`.
    pub n10: u32,
    /// Off-to-on switches `N01` in `(0, t_end]`.
    pub n01: u32,
    /// Time on `T_on` in `[0, t_end]` (s).
    pub t_on_s: f64,
    /// Time off `T_off` in `[0, t_end]` (s).
    pub t_off_s: f64,
}

impl TraceStats {
    /// The statistics of `trace` on `[0, min(t_end_s, horizon)]`.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `t_end_s` unless it is a finite duration
    /// `>= 0`.
    pub fn of(trace: &LinkTrace, t_end_s: f64) -> Result<Self> {
        let t_end_s = seconds("t_end_s", t_end_s)?;
        let mut stats = Self::default();
        for (start, end, on) in trace.intervals() {
            if start >= t_end_s && start > 0.0 {
                break;
            }
            if start > 0.0 {
                // The switch at `start` entered this interval's state.
                if on {
                    stats.n01 += 1;
                } else {
                    stats.n10 += 1;
                }
            }
            let dwell = end.min(t_end_s) - start;
            if on {
                stats.t_on_s += dwell;
            } else {
                stats.t_off_s += dwell;
            }
        }
        Ok(stats)
    }
}

/// `ln(p / q)` of a trace with statistics `stats` under the nominal rates
/// `nominal` (`p`) and the sampling rates `tilt` (`q`), both starting on:
/// `N10 ln(lambda_off / lambda~_off) + N01 ln(lambda_on / lambda~_on)
/// - (lambda_off - lambda~_off) T_on - (lambda_on - lambda~_on) T_off`.
///
/// `-inf` for a trace the nominal law cannot produce (a switch at a zero
/// nominal rate); `+inf` for one the tilt cannot (which it never samples).
#[must_use]
pub fn log_likelihood_ratio(nominal: LinkRates, tilt: LinkRates, stats: &TraceStats) -> f64 {
    let term = |n: u32, nominal: f64, tilt: f64| {
        if n == 0 {
            0.0
        } else {
            f64::from(n) * (nominal.ln() - tilt.ln())
        }
    };
    term(stats.n10, nominal.lambda_off(), tilt.lambda_off())
        + term(stats.n01, nominal.lambda_on(), tilt.lambda_on())
        - (nominal.lambda_off() - tilt.lambda_off()) * stats.t_on_s
        - (nominal.lambda_on() - tilt.lambda_on()) * stats.t_off_s
}

/// Traces of the Markov link (starting on) sampled under a tilt, optionally
/// forced to an outage before a horizon and mixed with the nominal law, with
/// their likelihood ratios (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltedMarkov {
    nominal: LinkRates,
    tilt: LinkRates,
    forcing_horizon_s: Option<f64>,
    defensive_alpha: f64,
}

impl TiltedMarkov {
    /// The sampler of `tilt`'s traces weighted towards `nominal`'s,
    /// forced to an outage within `forcing_horizon_s` (s) when given, with
    /// the nominal law's share `defensive_alpha` in `[0, 1)`.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `tilt.lambda_off` or
    /// `tilt.lambda_on` when the tilt cannot produce a switch the nominal
    /// law can (a zero tilted rate where the nominal one is positive: the
    /// tilt would not cover the failure set), naming `forcing_horizon_s`
    /// unless it is finite and `> 0` (and the nominal link can go off), and
    /// naming `defensive_alpha` outside `[0, 1)`.
    pub fn new(
        nominal: LinkRates,
        tilt: LinkRates,
        forcing_horizon_s: Option<f64>,
        defensive_alpha: f64,
    ) -> Result<Self> {
        let covers = |field, nominal: f64, tilt: f64| {
            if nominal > 0.0 && tilt <= 0.0 {
                Err(LinkError::OutOfRange {
                    field,
                    value: tilt,
                    allowed: "> 0 where the nominal rate is > 0 (the tilt must cover every trace the nominal link can fly)",
                })
            } else {
                Ok(())
            }
        };
        covers("tilt.lambda_off", nominal.lambda_off(), tilt.lambda_off())?;
        covers("tilt.lambda_on", nominal.lambda_on(), tilt.lambda_on())?;
        if let Some(h) = forcing_horizon_s
            && !(h.is_finite() && h > 0.0 && nominal.lambda_off() > 0.0)
        {
            return Err(LinkError::OutOfRange {
                field: "forcing_horizon_s",
                value: h,
                allowed: "finite and > 0, for a link that can go off (lambda_off > 0)",
            });
        }
        if !(0.0..1.0).contains(&defensive_alpha) {
            return Err(LinkError::OutOfRange {
                field: "defensive_alpha",
                value: defensive_alpha,
                allowed: "in [0, 1)",
            });
        }
        Ok(Self {
            nominal,
            tilt,
            forcing_horizon_s,
            defensive_alpha,
        })
    }

    /// The nominal rates.
    #[must_use]
    pub const fn nominal(&self) -> LinkRates {
        self.nominal
    }

    /// The sampling (tilted) rates.
    #[must_use]
    pub const fn tilt(&self) -> LinkRates {
        self.tilt
    }

    /// The forcing horizon `H` (s), if the traces are forced.
    #[must_use]
    pub const fn forcing_horizon_s(&self) -> Option<f64> {
        self.forcing_horizon_s
    }

    /// The nominal law's share `alpha` of the defensive mixture.
    #[must_use]
    pub const fn defensive_alpha(&self) -> f64 {
        self.defensive_alpha
    }

    /// The nominal probability that no outage starts within the forcing
    /// horizon, `e^{-lambda_off H}` (`0` without forcing: every trace is
    /// sampled).
    #[must_use]
    pub fn no_outage_probability(&self) -> f64 {
        self.forcing_horizon_s
            .map_or(0.0, |h| (-self.nominal.lambda_off() * h).exp())
    }

    /// Samples a trace over `[0, horizon_s]` into `out`: from the nominal
    /// law with probability `defensive_alpha`, else from the tilt; with
    /// forcing, the first on-dwell from the exponential truncated to the
    /// forcing horizon.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `horizon_s` unless it is a finite duration
    /// `>= 0`.
    pub fn sample_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        let horizon_s = seconds("horizon_s", horizon_s)?;
        let nominal = self.defensive_alpha > 0.0 && rng.random::<f64>() < self.defensive_alpha;
        let rates = if nominal { self.nominal } else { self.tilt };
        let (lambda_on, lambda_off) = (rates.lambda_on(), rates.lambda_off());
        let forcing = self.forcing_horizon_s;
        fill_alternating(out, true, horizon_s, |on, first| match (first, forcing) {
            (true, Some(h)) => truncated_exponential(rng, lambda_off, h),
            _ => exponential(rng, if on { lambda_off } else { lambda_on }),
        });
        Ok(())
    }

    /// `ln L` of a trace drawn by [`TiltedMarkov::sample_into`] whose
    /// outcome was decided at `t_end_s` (the flight's end): the density
    /// ratio of the (forced) nominal law to the sampling mixture, so that
    /// `p = no_outage_probability() f_0 + (1 - no_outage_probability())
    /// E[exp(ln L) 1_fail]` (without forcing, `p = E[exp(ln L) 1_fail]`).
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `t_end_s` unless it is a finite duration
    /// `>= 0`.
    pub fn log_weight(&self, trace: &LinkTrace, t_end_s: f64) -> Result<f64> {
        let mut until_s = seconds("t_end_s", t_end_s)?;
        let mut log_q_over = 0.0;
        if let Some(h) = self.forcing_horizon_s {
            // The first on-dwell is always part of the sampled information.
            if let Some(&first) = trace.switches_s().first() {
                until_s = until_s.max(first);
            }
            // ln((1 - e^{-lambda~ H}) / (1 - e^{-lambda H})), stably.
            log_q_over = (-(-self.tilt.lambda_off() * h).exp_m1()).ln()
                - (-(-self.nominal.lambda_off() * h).exp_m1()).ln();
        }
        let stats = TraceStats::of(trace, until_s)?;
        let log_lq = log_likelihood_ratio(self.nominal, self.tilt, &stats) + log_q_over;
        let alpha = self.defensive_alpha;
        if alpha == 0.0 {
            return Ok(log_lq);
        }
        // L = 1 / (alpha + (1 - alpha) / L_Q), in log space.
        Ok(-(alpha + (1.0 - alpha) * (-log_lq).exp()).ln())
    }
}

/// The sampler as a link a simulator can fly (its availability is the
/// nominal link's): [`LinkModel::sample_trace_into`] is
/// [`TiltedMarkov::sample_into`].
impl LinkModel for TiltedMarkov {
    fn availability(&self) -> Probability {
        self.nominal.availability()
    }

    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        self.sample_into(horizon_s, rng, out)
    }
}

/// A draw of the exponential with rate `rate_per_s` conditioned on being at
/// most `horizon_s` (inverse CDF; `horizon_s` for a zero rate).
fn truncated_exponential(rng: &mut SampleRng, rate_per_s: f64, horizon_s: f64) -> f64 {
    if rate_per_s <= 0.0 {
        return horizon_s;
    }
    // 1 - e^{-lambda H}, then t = -ln(1 - u (1 - e^{-lambda H})) / lambda.
    let mass = -(-rate_per_s * horizon_s).exp_m1();
    let u: f64 = rng.random();
    (-(-u * mass).ln_1p() / rate_per_s).min(horizon_s)
}

/// The cross-entropy update of the tilt from pilot traces: for each trace
/// its statistics and its weight `L 1_fail` (zero for a success),
/// `lambda~_off = sum(w N10) / sum(w T_on)` and
/// `lambda~_on = sum(w N01) / sum(w T_off)`. `None` when no pilot trace
/// failed (no weight) or the failures hold no switch of a kind: then run
/// more pilot flights, or start from a stronger tilt.
#[must_use]
pub fn cross_entropy_rates(pilots: &[(TraceStats, f64)]) -> Option<LinkRates> {
    let (mut n10, mut n01, mut t_on, mut t_off) = (0.0, 0.0, 0.0, 0.0);
    for (s, w) in pilots {
        if *w > 0.0 && w.is_finite() {
            n10 += w * f64::from(s.n10);
            n01 += w * f64::from(s.n01);
            t_on += w * s.t_on_s;
            t_off += w * s.t_off_s;
        }
    }
    if !(n10 > 0.0 && n01 > 0.0 && t_on > 0.0 && t_off > 0.0) {
        return None;
    }
    LinkRates::new(n01 / t_off, n10 / t_on).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::sample_rng;

    fn rates(on: f64, off: f64) -> LinkRates {
        LinkRates::new(on, off).unwrap()
    }

    /// Whether the first outage starts before `t_s` and lasts at least `d_s`,
    /// and when that is decided.
    fn first_outage(trace: &LinkTrace, t_s: f64, d_s: f64) -> (bool, f64) {
        match trace.switches_s() {
            [] => (false, t_s),
            [s1, ..] if *s1 >= t_s => (false, t_s),
            [s1] => (true, s1 + d_s),
            [s1, s2, ..] => (s2 - s1 >= d_s, s2.min(s1 + d_s)),
        }
    }

    /// `(estimate, standard error, mean weight, its standard error)` of
    /// `P(first outage before T, lasting >= d)` from `n` tilted traces.
    fn estimate(sampler: &TiltedMarkov, n: u32, t_s: f64, d_s: f64) -> (f64, f64, f64, f64) {
        let mut rng = sample_rng(11, 3);
        let mut trace = LinkTrace::default();
        let (mut s, mut s2, mut w1, mut w2) = (0.0, 0.0, 0.0, 0.0);
        let horizon = t_s + d_s + 1.0;
        for _ in 0..n {
            sampler.sample_into(horizon, &mut rng, &mut trace).unwrap();
            let (hit, t_end) = first_outage(&trace, t_s, d_s);
            let x = if hit {
                sampler.log_weight(&trace, t_end).unwrap().exp()
            } else {
                0.0
            };
            s += x;
            s2 += x * x;
            let w = sampler.log_weight(&trace, horizon).unwrap().exp();
            w1 += w;
            w2 += w * w;
        }
        let n = f64::from(n);
        let scale = 1.0 - sampler.no_outage_probability();
        let (m, mw) = (s / n, w1 / n);
        let se = ((s2 / n - m * m) / n).sqrt();
        let sew = ((w2 / n - mw * mw) / n).sqrt();
        (scale * m, scale * se, mw, sew)
    }

    #[test]
    fn a_rare_first_outage_is_estimated_to_its_closed_form() {
        // P_A = 0.999, mean outage 1 s: p = (1 - e^{-lambda_off T}) e^{-lambda_on d}.
        let nominal = rates(1.0, 1.0 / 999.0);
        let (t_s, d_s) = (100.0, 18.0);
        let exact = (-(-nominal.lambda_off() * t_s).exp_m1()) * (-nominal.lambda_on() * d_s).exp();
        assert!(exact > 1e-10 && exact < 2e-9, "{exact}");
        for (forcing, alpha) in [(Some(t_s), 0.0), (Some(t_s), 0.1), (None, 0.0)] {
            let tilt = rates(
                1.0 / d_s,
                if forcing.is_some() {
                    1.0 / 999.0
                } else {
                    1.0 / t_s
                },
            );
            let sampler = TiltedMarkov::new(nominal, tilt, forcing, alpha).unwrap();
            let (p, se, mw, sew) = estimate(&sampler, 20_000, t_s, d_s);
            let z = (p - exact) / se;
            assert!(
                z.abs() < 3.0,
                "{forcing:?} {alpha}: {p} vs {exact}, z = {z}"
            );
            assert!(
                se / exact < 0.05,
                "{forcing:?} {alpha}: relative error {}",
                se / exact
            );
            assert!(((mw - 1.0) / sew).abs() < 3.0, "mean weight {mw} +- {sew}");
        }
    }

    #[test]
    fn the_weight_is_one_under_the_nominal_law_and_bounded_by_the_mixture() {
        let nominal = rates(0.9, 0.1);
        let same = TiltedMarkov::new(nominal, nominal, None, 0.0).unwrap();
        let tilted = TiltedMarkov::new(nominal, rates(0.2, 0.5), Some(50.0), 0.25).unwrap();
        let mut rng = sample_rng(3, 1);
        let mut trace = LinkTrace::default();
        for _ in 0..500 {
            same.sample_into(150.0, &mut rng, &mut trace).unwrap();
            assert!(same.log_weight(&trace, 120.0).unwrap().abs() < 1e-12);
            tilted.sample_into(150.0, &mut rng, &mut trace).unwrap();
            assert!(trace.switches_s()[0] <= 50.0, "forced before the horizon");
            let w = tilted.log_weight(&trace, 150.0).unwrap().exp();
            assert!(w > 0.0 && w <= 1.0 / 0.25 + 1e-12, "{w}");
        }
    }

    #[test]
    fn statistics_and_ratio_follow_the_trace() {
        let trace = LinkTrace::from_switches(true, vec![2.0, 3.5, 10.0], 20.0).unwrap();
        let s = TraceStats::of(&trace, 12.0).unwrap();
        assert_eq!((s.n10, s.n01), (2, 1));
        assert!((s.t_on_s - 8.5).abs() < 1e-12 && (s.t_off_s - 3.5).abs() < 1e-12);
        let (nominal, tilt) = (rates(1.0, 0.01), rates(0.25, 0.1));
        let expected = 2.0 * (0.01_f64 / 0.1).ln() + (1.0_f64 / 0.25).ln()
            - (0.01 - 0.1) * 8.5
            - (1.0 - 0.25) * 3.5;
        assert!((log_likelihood_ratio(nominal, tilt, &s) - expected).abs() < 1e-12);
    }

    #[test]
    fn cross_entropy_moves_the_tilt_to_the_failures() {
        let long_outage = TraceStats {
            n10: 1,
            n01: 1,
            t_on_s: 20.0,
            t_off_s: 10.0,
        };
        let r = cross_entropy_rates(&[(long_outage, 2.0), (TraceStats::default(), 0.0)]).unwrap();
        assert!((r.lambda_off() - 0.05).abs() < 1e-12 && (r.lambda_on() - 0.1).abs() < 1e-12);
        assert!(
            cross_entropy_rates(&[(long_outage, 0.0)]).is_none(),
            "no failure: no update"
        );
    }

    #[test]
    fn bad_settings_name_their_field() {
        let nominal = rates(0.9, 0.1);
        let err = |r: Result<TiltedMarkov>| r.unwrap_err().to_string();
        assert!(
            err(TiltedMarkov::new(nominal, rates(0.9, 0.0), None, 0.0)).contains("tilt.lambda_off")
        );
        assert!(
            err(TiltedMarkov::new(nominal, nominal, Some(-1.0), 0.0)).contains("forcing_horizon_s")
        );
        assert!(err(TiltedMarkov::new(nominal, nominal, None, 1.0)).contains("defensive_alpha"));
    }

    proptest::proptest! {
        #[test]
        fn the_ratio_is_zero_for_no_tilt_and_antisymmetric(
            on in 0.01_f64..5.0, off in 0.001_f64..1.0,
            on2 in 0.01_f64..5.0, off2 in 0.001_f64..1.0,
            seed in 0_u64..1000, t_end in 0.0_f64..200.0,
        ) {
            let (a, b) = (rates(on, off), rates(on2, off2));
            let trace = MarkovLinkForTests(a).trace(seed);
            let s = TraceStats::of(&trace, t_end).unwrap();
            proptest::prop_assert!((s.t_on_s + s.t_off_s - t_end.min(150.0)).abs() < 1e-9);
            proptest::prop_assert!(log_likelihood_ratio(a, a, &s).abs() < 1e-12);
            let (ab, ba) = (log_likelihood_ratio(a, b, &s), log_likelihood_ratio(b, a, &s));
            proptest::prop_assert!((ab + ba).abs() <= 1e-9 * (1.0 + ab.abs()));
        }
    }

    /// A nominal trace over 150 s, for the properties.
    struct MarkovLinkForTests(LinkRates);

    impl MarkovLinkForTests {
        fn trace(&self, seed: u64) -> LinkTrace {
            use crate::model::LinkModel as _;
            let link = crate::MarkovLink::new(self.0, crate::StartState::On);
            link.sample_trace(150.0, &mut sample_rng(seed, 0)).unwrap()
        }
    }
}
