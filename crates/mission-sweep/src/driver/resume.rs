//! Resume planning: which chunks of a shard are already on disk (each one
//! checked to belong to the sweep and the shard) and which are left to run.

use std::path::Path;

use super::SweepSettings;
use crate::error::SweepError;
use crate::store::{chunk_range, list_chunks, read_chunk_meta};

/// Which chunks of the shard are on disk and which are left to run.
pub(super) struct ResumePlan {
    /// The shard's chunks not on disk, in increasing order.
    pub(super) todo: Vec<u64>,
    /// Chunk files of the shard found on disk.
    pub(super) found: u64,
    /// Samples in the chunks found on disk.
    pub(super) found_samples: u64,
    /// Chunks of the shard.
    pub(super) shard_chunks: u64,
    /// Samples of the shard.
    pub(super) shard_samples: u64,
}

impl ResumePlan {
    /// Lists the chunk files in `dir`, checks that each belongs to the sweep
    /// `sweep_id` (of `n_chunks` chunks) and to `settings.shard`
    /// ([`SweepError::BadChunk`] otherwise), and plans the missing ones.
    pub(super) fn from_dir(
        dir: &Path,
        sweep_id: &str,
        n_chunks: u64,
        settings: &SweepSettings,
    ) -> Result<Self, SweepError> {
        let shard = settings.shard;
        let mut done = vec![false; usize::try_from(n_chunks).unwrap_or(usize::MAX).min(1 << 32)];
        let mut found = 0u64;
        let mut found_samples = 0u64;
        for (chunk, path) in list_chunks(dir)? {
            let (id, c) = read_chunk_meta(&path)?;
            let bad = |reason: String| SweepError::BadChunk {
                path: path.clone(),
                reason,
            };
            if id != sweep_id {
                return Err(bad(format!("belongs to sweep {id}, not {sweep_id}")));
            }
            if c != chunk || chunk >= n_chunks || !shard.owns(chunk) {
                return Err(bad(format!(
                    "chunk {c} does not belong to shard {shard} of this sweep"
                )));
            }
            if let Some(d) = usize::try_from(chunk).ok().and_then(|i| done.get_mut(i)) {
                *d = true;
            }
            found += 1;
            let r = chunk_range(chunk, settings.chunk_size, settings.samples);
            found_samples += r.end - r.start;
        }
        let todo: Vec<u64> = (0..n_chunks)
            .filter(|&c| {
                shard.owns(c)
                    && !usize::try_from(c)
                        .ok()
                        .and_then(|i| done.get(i).copied())
                        .unwrap_or(false)
            })
            .collect();
        let shard_chunks = (0..n_chunks).filter(|&c| shard.owns(c)).count() as u64;
        let shard_samples: u64 = (0..n_chunks)
            .filter(|&c| shard.owns(c))
            .map(|c| {
                let r = chunk_range(c, settings.chunk_size, settings.samples);
                r.end - r.start
            })
            .sum();
        Ok(Self {
            todo,
            found,
            found_samples,
            shard_chunks,
            shard_samples,
        })
    }
}
