//! C2 link models for simulation (WIP).

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod channel;
mod delay_line;
mod error;
mod gilbert_elliott;
mod latency;
mod markov;
mod model;
mod sampling;
pub mod seed;
mod semi_markov;
mod trace;

pub use channel::{
    ChannelSettings, ChannelStats, DeliveryRule, PacketChannel, Received, SendOutcome,
};
pub use delay_line::{DelayLine, DelayLineSettings, Interpolation, MAX_DELAY_LINE_CAPACITY};
pub use error::{LinkError, Result};
pub use gilbert_elliott::{GeParams, GilbertElliott};
pub use latency::{LatencyModel, LinkLatency, OvertakingRule, TruncatedNormal};
pub use markov::MarkovLink;
pub use model::{LinkModel, StartState};
pub use seed::{SampleRng, Substream, sample_rng, substream_rng};
pub use semi_markov::{DwellLaw, SemiMarkovLink};
pub use trace::{LinkTrace, MAX_MASK_LEN, TraceCursor};
