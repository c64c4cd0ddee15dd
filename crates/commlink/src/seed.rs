//! Reproducible random streams derived from `(master_seed, sample_index)`.
//!
//! Every random draw of this crate comes from a [`SampleRng`] (ChaCha8)
//! built by [`substream_rng`]:
//!
//! 1. `ChaCha8Rng::seed_from_u64(master_seed)`: the 256-bit key is expanded
//!    from the 64-bit seed by `rand_core`'s fixed PCG32 expansion;
//! 2. `set_stream(sample_index)`: the 64-bit ChaCha nonce is the sample index,
//!    so each Monte Carlo sample has its own stream of `2^68` words;
//! 3. `set_word_pos(substream << 64)`: the stream is cut into 16 substreams of
//!    `2^64` 32-bit words each, one per consumer ([`Substream::LINK`] for the
//!    availability trace, [`Substream::UPLINK`] and [`Substream::DOWNLINK`]
//!    for latency jitter, ...), so that drawing more link switches never
//!    shifts the latency draws of the same sample.
//!
//! Nothing else enters the stream: not the thread, not the order in which
//! samples are run, not a global generator. Sample `i` of a sweep gets the
//! same trace on any thread and in any order; on another machine it gets the
//! same uniform draws, and the same durations up to the last-bit differences
//! of the platform's `ln`/`exp`/`cos`.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{LinkError, Result};

/// The random generator every sampler of this crate takes: ChaCha8.
pub type SampleRng = ChaCha8Rng;

/// One of the 16 independent substreams of a sample's stream (see the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Substream(u8);

impl Substream {
    /// The availability trace (link on/off switches). Substream 0.
    pub const LINK: Self = Self(0);
    /// Uplink latency jitter (ground to aircraft). Substream 1.
    pub const UPLINK: Self = Self(1);
    /// Downlink latency jitter (aircraft to ground). Substream 2.
    pub const DOWNLINK: Self = Self(2);
    /// Per-packet draws of a discrete link (Gilbert-Elliott losses). Substream 3.
    pub const PACKETS: Self = Self(3);

    /// A substream for the caller's own use, `index` in `4..=15`.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `substream` otherwise.
    pub fn custom(index: u8) -> Result<Self> {
        if (4..=15).contains(&index) {
            Ok(Self(index))
        } else {
            Err(LinkError::OutOfRange {
                field: "substream",
                value: f64::from(index),
                allowed: "in 4..=15 (0..=3 are reserved)",
            })
        }
    }

    /// The substream's index in `0..=15`.
    #[must_use]
    pub const fn index(self) -> u8 {
        self.0
    }
}

/// The generator of sample `sample_index` of the sweep seeded by
/// `master_seed`, positioned at the start of `substream`.
#[must_use]
pub fn substream_rng(master_seed: u64, sample_index: u64, substream: Substream) -> SampleRng {
    let mut rng = ChaCha8Rng::seed_from_u64(master_seed);
    rng.set_stream(sample_index);
    rng.set_word_pos(u128::from(substream.0) << 64);
    rng
}

/// The link-trace generator of sample `sample_index`:
/// `substream_rng(master_seed, sample_index, Substream::LINK)`.
#[must_use]
pub fn sample_rng(master_seed: u64, sample_index: u64) -> SampleRng {
    substream_rng(master_seed, sample_index, Substream::LINK)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn substreams_are_distinct_and_repeatable() {
        let a: u64 = substream_rng(7, 3, Substream::LINK).random();
        let b: u64 = substream_rng(7, 3, Substream::UPLINK).random();
        let c: u64 = substream_rng(7, 4, Substream::LINK).random();
        let d: u64 = substream_rng(8, 3, Substream::LINK).random();
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
        assert_eq!(a, sample_rng(7, 3).random::<u64>());
    }

    #[test]
    fn custom_substream_range_is_checked() {
        assert!(Substream::custom(3).is_err());
        assert!(Substream::custom(16).is_err());
        assert_eq!(Substream::custom(15).map(Substream::index), Ok(15));
    }
}
