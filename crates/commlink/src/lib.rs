//! C2 link models for simulation: the paper's two-state Markov on/off link
//! as sampled traces, beyond-the-paper link models behind one trait, latency
//! models, a delay line and a packet channel, all driven by reproducible
//! ChaCha streams.
//!
//! Symbols follow the paper and `rcp-metrics`:
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `X(t)` | link state, 1 = on, 0 = off | - |
//! | `lambda_on` | off -> on rate; outages last `T_off ~ Exp(lambda_on)` | 1/s |
//! | `lambda_off` | on -> off rate; on periods last `T_on ~ Exp(lambda_off)` | 1/s |
//! | `P_A` | availability `lambda_on / (lambda_on + lambda_off)` | - |
//! | `tau_msg` | transaction time of a message | s |
//! | `eps` | one-way latency; control delay `2 eps` | s |
//! | `P_comm` | communicability `P_A e^{-lambda_off (tau_msg + eps)}` | - |
//!
//! Main items:
//! - [`LinkModel`], the seam simulators see: `availability()` and
//!   `sample_trace_into(horizon_s, rng, out)`; implemented by
//!   [`MarkovLink`] (the paper's CTMC, built from `rcp_metrics::LinkRates`),
//!   [`SemiMarkovLink`] (Weibull, log-normal, exponential or empirical
//!   [`DwellLaw`]s), [`GilbertElliott`] (per-packet good/bad chain,
//!   [`GeParams`], with the exact mapping [`GeParams::from_ctmc`]) and
//!   [`MeasuredLink`] (the record of a real link from a switch or packet
//!   log, flown by windows);
//! - [`LinkSpec`], a link as data (`serde`: a mission file's `[link]`
//!   table, a sweep manifest), what the availability axis `P_A` means for
//!   each family, and [`AnyLink`], the model it builds for one sample;
//! - [`LinkTrace`], a sampled `X(t)` on `[0, horizon_s]` stored as switching
//!   times: [`LinkTrace::is_on`], [`LinkTrace::next_switch_after`],
//!   [`LinkTrace::is_on_throughout`], [`LinkTrace::mask`] (the paper's square
//!   wave) and a [`TraceCursor`] for monotone queries in `O(1)` amortized;
//! - [`LatencyModel`] (constant, uniform, [`TruncatedNormal`] jitter),
//!   [`LinkLatency`] (uplink and downlink) and [`OvertakingRule`];
//! - [`DelayLine`], a bounded, allocation-free ring of `[f64; N]` samples
//!   read with zero-order hold or linear [`Interpolation`];
//! - [`PacketChannel`], messages over a trace with a [`DeliveryRule`] and a
//!   zero-order-hold receiver that knows the age of what it holds;
//! - [`importance`]: the Markov link's traces under a tilt of its rates,
//!   forced to an outage before a horizon and mixed with the nominal law,
//!   with their likelihood ratios and the cross-entropy update of the tilt:
//!   the link layer of failure probabilities too small for plain Monte
//!   Carlo;
//! - [`seed`]: every draw comes from [`substream_rng`]`(master_seed,
//!   sample_index, substream)`, so sample `i` of a sweep is the same on any
//!   thread, in any order.
//!
//! Bad input (NaN, negative or zero rates, probabilities outside `[0, 1]`,
//! negative latencies, a non-finite horizon) returns a [`LinkError`] naming
//! the field; `P_A = 1`, `P_A = 0` and zero latency are legal.
//!
//! # Example
//! A paper link with `P_A = 0.95`, one 150 s trace of Monte Carlo sample 0,
//! and its on-fraction.
//!
//! ```
//! use commlink::{LinkModel, MarkovLink};
//!
//! let link = MarkovLink::paper(0.95)?; // lambda_on = 0.95 /s, lambda_off = 0.05 /s
//! let trace = link.trace_for_sample(2024, 0, 150.0)?; // master seed 2024, sample 0
//!
//! let mut cursor = trace.cursor();
//! let on_at_10s = cursor.is_on(10.0);
//! println!(
//!     "{} switches, on-fraction {:.3} (P_A = {}), on at 10 s: {on_at_10s}",
//!     trace.switches_s().len(),
//!     trace.on_fraction(),
//!     link.availability(),
//! );
//! assert!((0.0..=1.0).contains(&trace.on_fraction()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod channel;
mod delay_line;
mod error;
mod gilbert_elliott;
pub mod importance;
mod latency;
mod log_set;
mod markov;
mod measured;
mod model;
mod sampling;
pub mod seed;
mod semi_markov;
mod spec;
mod trace;

pub use channel::{
    ChannelSettings, ChannelStats, DeliveryRule, PacketChannel, Received, SendOutcome,
};
pub use delay_line::{DelayLine, DelayLineSettings, Interpolation, MAX_DELAY_LINE_CAPACITY};
pub use error::{LinkError, Result};
pub use gilbert_elliott::{GeParams, GilbertElliott};
pub use latency::{LatencyModel, LinkLatency, OvertakingRule, TruncatedNormal};
pub use log_set::LogSet;
pub use markov::MarkovLink;
pub use measured::{LatencyStats, MeasuredLink, Window};
pub use model::{LinkModel, StartState};
pub use seed::{SampleRng, Substream, sample_rng, substream_rng};
pub use semi_markov::{DwellLaw, SemiMarkovLink};
pub use spec::{AnyLink, DwellSpec, LinkSpec, LogFormat};
pub use trace::{LinkTrace, MAX_MASK_LEN, TraceCursor};
