//! The seam simulators see: [`LinkModel`], and the start-state setting.

use rcp_metrics::Probability;

use crate::error::Result;
use crate::seed::{SampleRng, Substream, substream_rng};
use crate::trace::LinkTrace;

/// The state of the link at `t = 0` (named `on`, `off`, `stationary` in
/// files and flags).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartState {
    /// On at `t = 0` (the paper's simulations; `P_A(t)` and `P_C` are
    /// conditioned on it). The default.
    #[default]
    On,
    /// Off at `t = 0` (a flight that starts in an outage).
    Off,
    /// Drawn from the stationary law: on with probability `P_A`, and the first
    /// dwell drawn from the stationary residual-life law (for a Markov link,
    /// the ordinary dwell law), so that the whole trace is stationary.
    Stationary,
}

impl rcp_metrics::Named for StartState {
    const ALL: &'static [Self] = &[Self::On, Self::Off, Self::Stationary];

    fn name(self) -> &'static str {
        match self {
            Self::On => "on",
            Self::Off => "off",
            Self::Stationary => "stationary",
        }
    }
}

/// A model of link availability that can sample on/off traces.
///
/// Simulators take a `&dyn LinkModel` (or a generic `L: LinkModel`) and do
/// not care whether it is the paper's Markov link ([`crate::MarkovLink`]), a
/// semi-Markov link ([`crate::SemiMarkovLink`]) or a per-packet
/// Gilbert-Elliott link ([`crate::GilbertElliott`]).
pub trait LinkModel {
    /// The long-run fraction of time the link is on (for the Markov link,
    /// `P_A = lambda_on / (lambda_on + lambda_off)`).
    fn availability(&self) -> Probability;

    /// Samples a trace over `[0, horizon_s]` into `out`, reusing its
    /// allocation. All randomness comes from `rng`.
    ///
    /// # Errors
    /// [`crate::LinkError`] naming `horizon_s` if it is not a finite duration
    /// `>= 0`.
    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()>;

    /// Samples a new trace over `[0, horizon_s]`.
    ///
    /// # Errors
    /// As [`LinkModel::sample_trace_into`].
    fn sample_trace(&self, horizon_s: f64, rng: &mut SampleRng) -> Result<LinkTrace> {
        let mut out = LinkTrace::default();
        self.sample_trace_into(horizon_s, rng, &mut out)?;
        Ok(out)
    }

    /// The trace of Monte Carlo sample `sample_index` of the sweep seeded by
    /// `master_seed`, drawn from
    /// [`substream_rng`]`(master_seed, sample_index, Substream::LINK)`: the
    /// same on any thread and in any order.
    ///
    /// # Errors
    /// As [`LinkModel::sample_trace_into`].
    fn trace_for_sample(
        &self,
        master_seed: u64,
        sample_index: u64,
        horizon_s: f64,
    ) -> Result<LinkTrace> {
        let mut rng = substream_rng(master_seed, sample_index, Substream::LINK);
        self.sample_trace(horizon_s, &mut rng)
    }
}

/// Fills `out` with an alternating renewal trace: `dwell(on, is_first)`
/// returns the duration (s) of an interval in state `on` (`inf` for an
/// absorbing state); `is_first` marks the interval that starts at `t = 0`.
pub(crate) fn fill_alternating(
    out: &mut LinkTrace,
    initial_on: bool,
    horizon_s: f64,
    mut dwell: impl FnMut(bool, bool) -> f64,
) {
    out.reset(initial_on, horizon_s);
    let mut t = 0.0_f64;
    let mut on = initial_on;
    let mut d = dwell(on, true);
    loop {
        let t_next = t + d;
        // Also stops on an infinite (absorbing state) or NaN duration.
        if t_next.is_nan() || t_next > horizon_s {
            break;
        }
        if t_next > t {
            out.push_switch(t_next);
        } else if out.pop_switch().is_none() {
            // A dwell too short to move `t` (probability ~2^-53): merge it
            // with its neighbours instead of storing two equal times.
            out.flip_initial();
        }
        on = !on;
        t = t_next;
        d = dwell(on, false);
    }
}
