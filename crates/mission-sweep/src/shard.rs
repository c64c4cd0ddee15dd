//! Shards of a sweep: which chunks one process of several runs, from the
//! CLI's `K/M` or from a scheduler's environment (`scheduler`).

mod scheduler;

use serde::{Deserialize, Serialize};

use crate::error::SweepError;

/// One shard of a sweep: the chunks `c` with `c mod count == index`.
///
/// From the CLI's `K/M` ([`Shard::parse`]) or from the variables of a Slurm
/// job-array task ([`Shard::from_slurm_env`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based shard index, `< count` (the CLI's `K/M` is 1-based).
    pub index: u32,
    /// Number of shards `M >= 1`.
    pub count: u32,
}

impl Default for Shard {
    /// The whole sweep: shard 1/1.
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl Shard {
    /// Parses the CLI form `K/M` (1-based `K` in `1..=M`).
    ///
    /// # Errors
    /// [`SweepError::OutOfRange`] naming `shard`.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::OutOfRange {
            field: "shard",
            value: text.to_string(),
            allowed: "K/M with integers 1 <= K <= M",
        };
        let (k, m) = text.split_once('/').ok_or_else(bad)?;
        let k: u32 = k.trim().parse().map_err(|_| bad())?;
        let m: u32 = m.trim().parse().map_err(|_| bad())?;
        if k == 0 || k > m {
            return Err(bad());
        }
        Ok(Self {
            index: k - 1,
            count: m,
        })
    }

    /// Whether chunk `chunk` belongs to this shard.
    #[must_use]
    pub fn owns(&self, chunk: u64) -> bool {
        chunk % u64::from(self.count.max(1)) == u64::from(self.index)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index + 1, self.count)
    }
}
