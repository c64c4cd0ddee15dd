//! The progress of a sweep on disk, read from its manifests and chunk files
//! only (what `rpas status` prints on a cluster's login node while the
//! shards run elsewhere).
//!
//! A shard's samples done are the samples of its chunk files. Its rate comes
//! from the file times: the driver writes the manifest when a session opens
//! and when it closes, so while a session runs the chunks newer than the
//! manifest are this session's, and `rate = their samples / (newest chunk -
//! manifest)`; once the session has closed (or before its first chunk) the
//! rate is the manifest's recorded [`super::Timing::samples_per_s`]. Every
//! time is the file system's, so the login node's clock does not enter.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::error::SweepError;
use crate::manifest::{MANIFEST_FILE, Manifest};
use crate::shard::Shard;
use crate::store::{chunk_range, list_chunks};

/// The progress of one sweep or shard directory.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardStatus {
    /// The directory.
    pub dir: PathBuf,
    /// The shard it holds (`1/1` for a whole or merged sweep).
    pub shard: Shard,
    /// Samples in the shard's chunk files on disk.
    pub samples_done: u64,
    /// Samples of the shard.
    pub samples_total: u64,
    /// The shard's chunk files on disk.
    pub chunks_done: u64,
    /// Chunks of the shard.
    pub chunks_total: u64,
    /// Sessions recorded in the manifest (1 + the number of resumes,
    /// counting a running one).
    pub sessions: u32,
    /// Samples per second of the running session (or, before its first
    /// chunk and once it has closed, of every recorded session); `None`
    /// when nothing has been timed yet.
    pub samples_per_s: Option<f64>,
    /// Unix time (s) of the last write (manifest or chunk), by the file
    /// system's clock.
    pub last_write_unix_s: f64,
}

impl ShardStatus {
    /// Whether every chunk of the shard is on disk.
    #[must_use]
    pub fn complete(&self) -> bool {
        self.chunks_done >= self.chunks_total
    }

    /// Estimated seconds until the shard is complete at its rate: `0` when
    /// complete, `None` without a rate.
    #[must_use]
    pub fn eta_s(&self) -> Option<f64> {
        if self.complete() {
            return Some(0.0);
        }
        #[allow(clippy::cast_precision_loss)]
        let left = self.samples_total.saturating_sub(self.samples_done) as f64;
        self.samples_per_s.filter(|r| *r > 0.0).map(|r| left / r)
    }
}

/// The progress of one sweep split into `shard_count` shards: every shard
/// directory found, and the shards with none.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStatus {
    /// The sweep's identity ([`super::SweepFingerprint::sweep_id`]).
    pub sweep_id: String,
    /// The mission's name.
    pub mission: String,
    /// Samples of the whole sweep (all shards).
    pub samples: u64,
    /// Number of shards `M` the sweep is split into.
    pub shard_count: u32,
    /// The shard directories found, by shard index.
    pub shards: Vec<ShardStatus>,
    /// The shards of `1..=M` with no directory among those given (not
    /// started, or not given).
    pub missing: Vec<Shard>,
}

impl SweepStatus {
    /// Samples on disk, over every shard found.
    #[must_use]
    pub fn samples_done(&self) -> u64 {
        self.shards.iter().map(|s| s.samples_done).sum()
    }

    /// Whether every shard is there and complete.
    #[must_use]
    pub fn complete(&self) -> bool {
        self.missing.is_empty() && self.shards.iter().all(ShardStatus::complete)
    }

    /// The shards not complete, found or missing, by index.
    #[must_use]
    pub fn incomplete(&self) -> Vec<Shard> {
        let mut out: Vec<Shard> = self
            .shards
            .iter()
            .filter(|s| !s.complete())
            .map(|s| s.shard)
            .chain(self.missing.iter().copied())
            .collect();
        out.sort_unstable_by_key(|s| s.index);
        out
    }

    /// The summed rate of the incomplete shards found (the ones that may be
    /// running); `None` if none of them has a rate.
    #[must_use]
    pub fn samples_per_s(&self) -> Option<f64> {
        self.shards
            .iter()
            .filter(|s| !s.complete())
            .filter_map(|s| s.samples_per_s)
            .reduce(|a, b| a + b)
    }

    /// Estimated seconds until the sweep is complete, the shards running
    /// side by side: the longest shard's [`ShardStatus::eta_s`]; `0` when
    /// complete, `None` while a shard is missing or has no rate.
    #[must_use]
    pub fn eta_s(&self) -> Option<f64> {
        if !self.missing.is_empty() {
            return None;
        }
        self.shards
            .iter()
            .map(ShardStatus::eta_s)
            .try_fold(0.0_f64, |acc, eta| eta.map(|e| acc.max(e)))
    }
}

/// The progress of the sweeps in `dirs`: each is a sweep or shard directory
/// (it holds a manifest), or a directory whose sub-directories are (the
/// shards of a job array side by side). Directories are grouped by sweep and
/// shard count, in the order first met; a merged sweep next to its shards is
/// a group of its own (`1/1`).
///
/// # Errors
/// [`SweepError::NoSweep`] for a directory with no manifest in it or its
/// sub-directories, [`SweepError::DuplicateShard`] for two directories
/// holding the same shard of a sweep, and I/O or JSON errors naming the
/// file.
pub fn sweep_status(dirs: &[PathBuf]) -> Result<Vec<SweepStatus>, SweepError> {
    let mut groups: Vec<SweepStatus> = Vec::new();
    for dir in sweep_dirs(dirs)? {
        let manifest = Manifest::read(&dir)?;
        let shard = shard_status(&dir, &manifest)?;
        let count = manifest.shard.count;
        let group = match groups
            .iter_mut()
            .position(|g| g.sweep_id == manifest.sweep_id && g.shard_count == count)
        {
            Some(k) => &mut groups[k],
            None => {
                groups.push(SweepStatus {
                    sweep_id: manifest.sweep_id.clone(),
                    mission: manifest.fingerprint.mission.clone(),
                    samples: manifest.fingerprint.samples,
                    shard_count: count,
                    shards: Vec::new(),
                    missing: Vec::new(),
                });
                let last = groups.len() - 1;
                &mut groups[last]
            }
        };
        if let Some(other) = group.shards.iter().find(|s| s.shard == shard.shard) {
            return Err(SweepError::DuplicateShard {
                shard: shard.shard.index + 1,
                count,
                other: other.dir.clone(),
            });
        }
        group.shards.push(shard);
    }
    for group in &mut groups {
        group.shards.sort_unstable_by_key(|s| s.shard.index);
        group.missing = (0..group.shard_count)
            .map(|index| Shard {
                index,
                count: group.shard_count,
            })
            .filter(|m| group.shards.iter().all(|s| s.shard != *m))
            .collect();
    }
    Ok(groups)
}

/// The sweep or shard directories among `dirs` and their sub-directories.
fn sweep_dirs(dirs: &[PathBuf]) -> Result<Vec<PathBuf>, SweepError> {
    let mut out = Vec::new();
    for dir in dirs {
        if dir.join(MANIFEST_FILE).exists() {
            out.push(dir.clone());
            continue;
        }
        let entries = std::fs::read_dir(dir).map_err(SweepError::io(dir))?;
        let mut found = Vec::new();
        for entry in entries {
            let path = entry.map_err(SweepError::io(dir))?.path();
            if path.join(MANIFEST_FILE).is_file() {
                found.push(path);
            }
        }
        if found.is_empty() {
            return Err(SweepError::NoSweep { dir: dir.clone() });
        }
        found.sort();
        out.extend(found);
    }
    Ok(out)
}

/// The progress of the shard directory `dir` with manifest `manifest`.
fn shard_status(dir: &Path, manifest: &Manifest) -> Result<ShardStatus, SweepError> {
    let fp = &manifest.fingerprint;
    let shard = manifest.shard;
    let n_chunks = fp.chunks();
    let session_start = modified_unix_s(&dir.join(MANIFEST_FILE))?;
    let mut status = ShardStatus {
        dir: dir.to_path_buf(),
        shard,
        samples_done: 0,
        samples_total: (0..n_chunks)
            .filter(|&c| shard.owns(c))
            .map(|c| chunk_samples(c, fp.chunk_size, fp.samples))
            .sum(),
        chunks_done: 0,
        chunks_total: (0..n_chunks).filter(|&c| shard.owns(c)).count() as u64,
        sessions: manifest.timing.sessions,
        samples_per_s: None,
        last_write_unix_s: session_start,
    };
    let mut session_samples = 0u64;
    for (chunk, path) in list_chunks(dir)? {
        if chunk >= n_chunks || !shard.owns(chunk) {
            continue;
        }
        let samples = chunk_samples(chunk, fp.chunk_size, fp.samples);
        status.chunks_done += 1;
        status.samples_done += samples;
        let written = modified_unix_s(&path)?;
        if written >= session_start {
            session_samples += samples;
        }
        status.last_write_unix_s = status.last_write_unix_s.max(written);
    }
    let session_s = status.last_write_unix_s - session_start;
    #[allow(clippy::cast_precision_loss)]
    let session_rate =
        (session_samples > 0 && session_s > 0.0).then(|| session_samples as f64 / session_s);
    let recorded = Some(manifest.timing.samples_per_s).filter(|r| *r > 0.0);
    status.samples_per_s = session_rate.or(recorded);
    Ok(status)
}

/// Samples of chunk `chunk`.
fn chunk_samples(chunk: u64, chunk_size: u64, samples: u64) -> u64 {
    let r = chunk_range(chunk, chunk_size, samples);
    r.end - r.start
}

/// The modification time of `path` as Unix seconds.
fn modified_unix_s(path: &Path) -> Result<f64, SweepError> {
    let modified = std::fs::metadata(path)
        .and_then(|m| m.modified())
        .map_err(SweepError::io(path))?;
    Ok(modified
        .duration_since(SystemTime::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0))
}
