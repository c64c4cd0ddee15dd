//! The discrete-time Gilbert-Elliott packet-loss model and its exact mapping
//! from the CTMC link.

use rand::RngExt;
use rcp_metrics::{LinkRates, Probability};

use crate::error::{LinkError, Result, probability, saturating_probability, seconds};
use crate::model::{LinkModel, StartState};
use crate::seed::SampleRng;
use crate::trace::LinkTrace;

/// The per-packet parameters of a Gilbert-Elliott channel.
///
/// A hidden two-state chain, good (G) or bad (B), moves once per packet:
/// `P(G -> B) = p`, `P(B -> G) = r`. A packet sent in state G is lost with
/// probability `h_g`, in state B with `h_b`. Stationary law
/// `pi_B = p / (p + r)`, `pi_G = r / (p + r)`; mean loss rate
/// `pi_G h_g + pi_B h_b`. The default is the Gilbert model `h_g = 0`,
/// `h_b = 1` with `p = r = 0` (a link that stays in its start state).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GeParams {
    /// `p = P(G -> B)` per packet. By default 0.
    pub p: Probability,
    /// `r = P(B -> G)` per packet. By default 0.
    pub r: Probability,
    /// `h_g`, loss probability in the good state. By default 0.
    pub h_g: Probability,
    /// `h_b`, loss probability in the bad state. By default 0 (set it to 1 for
    /// the Gilbert model).
    pub h_b: Probability,
}

impl GeParams {
    /// The parameters from plain numbers.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `p`, `r`, `h_g` or `h_b` unless each is in
    /// `[0, 1]`.
    pub fn new(p: f64, r: f64, h_g: f64, h_b: f64) -> Result<Self> {
        Ok(Self {
            p: probability("p", p)?,
            r: probability("r", r)?,
            h_g: probability("h_g", h_g)?,
            h_b: probability("h_b", h_b)?,
        })
    }

    /// The exact mapping from the CTMC link observed at packet period
    /// `dt_s`: the state at the send instants `t_k = k dt` is a two-state
    /// Markov chain (the CTMC sampled at a fixed step is Markov) with
    ///
    /// `p = (lambda_off / nu) (1 - e^{-nu dt})`,
    /// `r = (lambda_on / nu) (1 - e^{-nu dt})`, `nu = lambda_on + lambda_off`,
    ///
    /// (`p = 1 - P_A(dt)` in `rcp-metrics`' notation), and `h_g = 0`,
    /// `h_b = 1`: a packet is lost exactly when the link is off at its send
    /// instant. Then `pi_B = lambda_off / nu = 1 - P_A`, the CTMC's
    /// unavailability.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `dt_s` unless it is finite and `> 0`.
    pub fn from_ctmc(rates: LinkRates, dt_s: f64) -> Result<Self> {
        let dt_s = packet_period(dt_s)?;
        let nu = rates.cycle_rate();
        // 1 - e^{-nu dt} without cancellation for small nu dt.
        let mix = -(-nu * dt_s).exp_m1();
        Ok(Self {
            p: saturating_probability(rates.lambda_off() / nu * mix),
            r: saturating_probability(rates.lambda_on() / nu * mix),
            h_g: Probability::ZERO,
            h_b: Probability::ONE,
        })
    }

    /// The stationary probability of the bad state, `pi_B = p / (p + r)`; 0
    /// when `p = r = 0` (the chain never leaves its start state, taken good).
    #[must_use]
    pub fn stationary_bad(&self) -> Probability {
        let (p, r) = (self.p.get(), self.r.get());
        if p + r > 0.0 {
            saturating_probability(p / (p + r))
        } else {
            Probability::ZERO
        }
    }

    /// The long-run packet loss rate `pi_G h_g + pi_B h_b`.
    #[must_use]
    pub fn loss_rate(&self) -> Probability {
        let pi_b = self.stationary_bad().get();
        saturating_probability((1.0 - pi_b) * self.h_g.get() + pi_b * self.h_b.get())
    }
}

fn packet_period(dt_s: f64) -> Result<f64> {
    let dt = seconds("dt_s", dt_s)?;
    if dt > 0.0 {
        Ok(dt)
    } else {
        Err(LinkError::OutOfRange {
            field: "dt_s",
            value: dt_s,
            allowed: "a finite packet period in (0, inf) s",
        })
    }
}

/// A Gilbert-Elliott link sending one packet every `packet_period_s`.
///
/// As a [`LinkModel`] its trace is on over `[k dt, (k + 1) dt)` when packet
/// `k` is delivered, so a simulator can use it in place of a continuous
/// link; [`GilbertElliott::sample_deliveries_into`] gives the per-packet
/// outcomes directly. Its availability is `1 - loss_rate`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GilbertElliott {
    params: GeParams,
    packet_period_s: f64,
    start: StartState,
}

impl GilbertElliott {
    /// The link with the given parameters, packet period `dt_s` (s) and start
    /// state ([`StartState::On`] is the good state).
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `dt_s` unless it is finite and `> 0`.
    pub fn new(params: GeParams, dt_s: f64, start: StartState) -> Result<Self> {
        Ok(Self {
            params,
            packet_period_s: packet_period(dt_s)?,
            start,
        })
    }

    /// The Gilbert-Elliott link equivalent to the CTMC `rates` at packet
    /// period `dt_s` ([`GeParams::from_ctmc`]), with the same start state.
    ///
    /// # Errors
    /// As [`GeParams::from_ctmc`].
    pub fn from_ctmc(rates: LinkRates, dt_s: f64, start: StartState) -> Result<Self> {
        Self::new(GeParams::from_ctmc(rates, dt_s)?, dt_s, start)
    }

    /// The per-packet parameters.
    #[must_use]
    pub const fn params(&self) -> GeParams {
        self.params
    }

    /// The packet period (s).
    #[must_use]
    pub const fn packet_period_s(&self) -> f64 {
        self.packet_period_s
    }

    /// Writes the outcome of packets `0..n_packets` into `out` (`true` =
    /// delivered), reusing its allocation. Per packet: the loss draw in the
    /// current state, then the state transition.
    pub fn sample_deliveries_into(
        &self,
        n_packets: usize,
        rng: &mut SampleRng,
        out: &mut Vec<bool>,
    ) {
        out.clear();
        out.reserve(n_packets);
        let GeParams { p, r, h_g, h_b } = self.params;
        let mut good = match self.start {
            StartState::On => true,
            StartState::Off => false,
            StartState::Stationary => rng.random::<f64>() >= self.params.stationary_bad().get(),
        };
        for _ in 0..n_packets {
            let h = if good { h_g } else { h_b }.get();
            // u < h with u in [0, 1): never lost at h = 0, always at h = 1.
            out.push(rng.random::<f64>() >= h);
            let leave = if good { p } else { r }.get();
            if rng.random::<f64>() < leave {
                good = !good;
            }
        }
    }
}

impl LinkModel for GilbertElliott {
    fn availability(&self) -> Probability {
        self.params.loss_rate().complement()
    }

    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        let horizon_s = seconds("horizon_s", horizon_s)?;
        let dt = self.packet_period_s;
        let packets = (horizon_s / dt).ceil();
        if packets > crate::trace::MAX_MASK_LEN as f64 {
            return Err(LinkError::OutOfRange {
                field: "dt_s",
                value: dt,
                allowed: "at least horizon_s / 2^32",
            });
        }
        #[expect(
            clippy::cast_possible_truncation,
            reason = "packets is finite, >= 0 and at most 2^32, checked above"
        )]
        let n = (packets as usize).max(1);
        let mut delivered = Vec::with_capacity(n);
        self.sample_deliveries_into(n, rng, &mut delivered);
        let first = delivered.first().copied().unwrap_or(true);
        out.reset(first, horizon_s);
        for (k, w) in delivered.windows(2).enumerate() {
            let t = (k + 1) as f64 * dt;
            if w[0] != w[1] && t <= horizon_s {
                out.push_switch(t);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rcp_metrics::Seconds;

    #[test]
    fn ctmc_mapping_is_the_transition_probability() {
        let rates = LinkRates::new(0.4, 0.1).unwrap();
        let dt = 0.25;
        let ge = GeParams::from_ctmc(rates, dt).unwrap();
        // p = P(off at dt | on at 0) = 1 - P_A(dt).
        let p_a_dt = rates.availability_at(Seconds::new(dt).unwrap()).get();
        assert_relative_eq!(ge.p.get(), 1.0 - p_a_dt, max_relative = 1e-12);
        assert_relative_eq!(
            ge.stationary_bad().get(),
            1.0 - rates.availability().get(),
            max_relative = 1e-12
        );
        assert_relative_eq!(ge.loss_rate().get(), 0.2, max_relative = 1e-12);
    }

    #[test]
    fn bad_input_names_the_field() {
        let e = GeParams::new(0.1, 1.5, 0.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("`r`"), "{e}");
        let rates = LinkRates::paper(0.9).unwrap();
        for dt in [0.0, -1.0, f64::NAN] {
            let e = GeParams::from_ctmc(rates, dt).unwrap_err();
            assert!(e.to_string().contains("dt_s"), "{e}");
        }
    }

    #[test]
    fn trace_is_piecewise_constant_per_packet() {
        let ge = GilbertElliott::new(
            GeParams::new(0.3, 0.3, 0.0, 1.0).unwrap(),
            0.5,
            StartState::On,
        )
        .unwrap();
        let mut rng = crate::seed::sample_rng(3, 0);
        let trace = ge.sample_trace(10.0, &mut rng).unwrap();
        assert!(trace.initial_on());
        for s in trace.switches_s() {
            assert_relative_eq!((s / 0.5).round() * 0.5, *s, epsilon = 1e-12);
        }
    }
}
