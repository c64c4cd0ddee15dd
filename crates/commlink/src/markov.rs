//! The paper's two-state continuous-time Markov link.

use rand::RngExt;
use rcp_metrics::{LinkRates, Probability};

use crate::error::{Result, seconds};
use crate::model::{LinkModel, StartState, fill_alternating};
use crate::sampling::exponential;
use crate::seed::SampleRng;
use crate::trace::LinkTrace;

/// The two-state CTMC link of the paper: on-durations
/// `T_on ~ Exp(lambda_off)`, off-durations `T_off ~ Exp(lambda_on)`
/// (rates in 1/s, named after the state they lead to), with generator
/// `Q = [[-lambda_on, lambda_on], [lambda_off, -lambda_off]]` over
/// (off, on) and steady-state availability
/// `P_A = lambda_on / (lambda_on + lambda_off)`.
///
/// The degenerate links are legal: `lambda_off = 0` (`P_A = 1`, never off
/// once on) and `lambda_on = 0` (`P_A = 0`, never on once off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkovLink {
    rates: LinkRates,
    start: StartState,
}

impl MarkovLink {
    /// The link with the given rates and start state.
    #[must_use]
    pub const fn new(rates: LinkRates, start: StartState) -> Self {
        Self { rates, start }
    }

    /// The paper's link: availability `P_A`, `lambda_on + lambda_off = 1`/s
    /// (so `lambda_on = P_A`, `lambda_off = 1 - P_A`), starting on.
    ///
    /// # Errors
    /// [`crate::LinkError::Rcp`] naming `availability` unless `P_A` is in
    /// `[0, 1]`.
    pub fn paper(availability: f64) -> Result<Self> {
        Ok(Self::new(LinkRates::paper(availability)?, StartState::On))
    }

    /// The same link with another start state.
    #[must_use]
    pub const fn with_start(self, start: StartState) -> Self {
        Self { start, ..self }
    }

    /// The rates `lambda_on`, `lambda_off` (1/s).
    #[must_use]
    pub const fn rates(&self) -> LinkRates {
        self.rates
    }

    /// The start state.
    #[must_use]
    pub const fn start(&self) -> StartState {
        self.start
    }
}

impl LinkModel for MarkovLink {
    fn availability(&self) -> Probability {
        self.rates.availability()
    }

    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        let horizon_s = seconds("horizon_s", horizon_s)?;
        let initial_on = match self.start {
            StartState::On => true,
            StartState::Off => false,
            // u < P_A with u in [0, 1): always on at P_A = 1, never at 0.
            StartState::Stationary => rng.random::<f64>() < self.rates.availability().get(),
        };
        let (lambda_on, lambda_off) = (self.rates.lambda_on(), self.rates.lambda_off());
        // Memoryless: the residual dwell at a stationary start has the same
        // law as a full dwell.
        fill_alternating(out, initial_on, horizon_s, |on, _first| {
            exponential(rng, if on { lambda_off } else { lambda_on })
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::sample_rng;

    #[test]
    fn degenerate_links() {
        let mut rng = sample_rng(1, 0);
        let always = MarkovLink::paper(1.0).unwrap();
        let t = always.sample_trace(150.0, &mut rng).unwrap();
        assert!(t.initial_on() && t.switches_s().is_empty());
        let always = always.with_start(StartState::Stationary);
        assert!(always.sample_trace(150.0, &mut rng).unwrap().initial_on());

        let never = MarkovLink::paper(0.0)
            .unwrap()
            .with_start(StartState::Stationary);
        let t = never.sample_trace(150.0, &mut rng).unwrap();
        assert!(!t.initial_on() && t.switches_s().is_empty());
        // Starting on, a P_A = 0 link goes off once and stays off.
        let t = MarkovLink::paper(0.0)
            .unwrap()
            .sample_trace(1e6, &mut rng)
            .unwrap();
        assert_eq!(t.switches_s().len(), 1);
    }

    #[test]
    fn bad_horizon_names_the_field() {
        let link = MarkovLink::paper(0.9).unwrap();
        let mut rng = sample_rng(1, 0);
        for h in [f64::NAN, f64::INFINITY, -1.0] {
            let e = link.sample_trace(h, &mut rng).unwrap_err();
            assert!(e.to_string().contains("horizon_s"), "{e}");
        }
        assert!(link.sample_trace(0.0, &mut rng).is_ok());
        let e = MarkovLink::paper(1.01).unwrap_err();
        assert!(e.to_string().contains("availability"), "{e}");
    }
}
