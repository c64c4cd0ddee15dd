//! The sweep's JSON manifest and its fingerprint.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::design::Design;
use crate::error::SweepError;
use crate::shard::Shard;

/// The manifest's file name inside a sweep directory.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The manifest's format tag.
pub(crate) const FORMAT: &str = "rpas-sweep/1";

/// Everything that decides the rows of a sweep. Two sweeps with the same
/// fingerprint produce the same rows; resume and merge require it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepFingerprint {
    /// The mission's name (a preset or a file).
    pub mission: String,
    /// The sample design.
    pub design: Design,
    /// Total number of samples of the whole sweep (all shards).
    pub samples: u64,
    /// The master seed `S`.
    pub master_seed: u64,
    /// Samples per chunk file.
    pub chunk_size: u64,
    /// The runner's settings ([`super::RunnerFactory::describe`]).
    pub runner: serde_json::Value,
}

impl SweepFingerprint {
    /// A 64-bit FNV-1a hash of the fingerprint's JSON, as 16 hex digits:
    /// the sweep's identity, also written into every chunk file.
    #[must_use]
    pub fn sweep_id(&self) -> String {
        let text = serde_json::to_string(self).unwrap_or_default();
        crate::sim_runner::fnv1a_hex(text.as_bytes())
    }

    /// The number of chunks of the whole sweep.
    #[must_use]
    pub fn chunks(&self) -> u64 {
        self.samples.div_ceil(self.chunk_size.max(1))
    }
}

/// Wall-clock timing of a sweep (summed over sessions and shards).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Timing {
    /// Unix time (s) at which the first session started.
    pub started_unix_s: f64,
    /// Wall-clock time (s) spent running samples, over all sessions.
    pub elapsed_s: f64,
    /// Samples run over all sessions (excludes samples found on resume).
    pub samples_run: u64,
    /// `samples_run / elapsed_s`.
    pub samples_per_s: f64,
    /// Worker threads of the last session.
    pub threads: usize,
    /// Number of sessions that had chunks to run (1 + number of resumes;
    /// a resume of a complete sweep or shard is not counted).
    pub sessions: u32,
}

/// The manifest of a sweep or shard directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Format tag, `rpas-sweep/1`.
    pub format: String,
    /// [`SweepFingerprint::sweep_id`] of `fingerprint`, as computed by the
    /// writer (never recomputed from the parsed JSON).
    pub sweep_id: String,
    /// What decides the rows.
    pub fingerprint: SweepFingerprint,
    /// Which shard of the sweep this directory holds.
    pub shard: Shard,
    /// Whether every chunk of the shard is written.
    pub complete: bool,
    /// Chunks written so far.
    pub chunks_done: u64,
    /// The `mission-mc` version that wrote it.
    pub version: String,
    /// Timing.
    pub timing: Timing,
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    ///
    /// # Errors
    /// [`SweepError::Io`] or [`SweepError::Json`] naming the file.
    pub fn read(dir: &Path) -> Result<Self, SweepError> {
        let path = dir.join(MANIFEST_FILE);
        let text = std::fs::read_to_string(&path).map_err(SweepError::io(&path))?;
        let m: Self = serde_json::from_str(&text).map_err(|source| SweepError::Json {
            path: path.clone(),
            source,
        })?;
        if m.format != FORMAT {
            return Err(SweepError::Mismatch {
                path,
                field: "format".into(),
                found: m.format,
                expected: FORMAT.into(),
            });
        }
        Ok(m)
    }

    /// Writes `dir/manifest.json` atomically (temporary file, then rename).
    ///
    /// # Errors
    /// [`SweepError::Io`] or [`SweepError::Json`] naming the file.
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let path = dir.join(MANIFEST_FILE);
        let text = serde_json::to_string_pretty(self).map_err(|source| SweepError::Json {
            path: path.clone(),
            source,
        })?;
        write_atomic(&path, text.as_bytes())
    }
}

/// Writes `bytes` to `path` through `path.tmp` and a rename.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    use std::io::Write;
    let tmp = tmp_path(path);
    let mut f = std::fs::File::create(&tmp).map_err(SweepError::io(&tmp))?;
    f.write_all(bytes).map_err(SweepError::io(&tmp))?;
    f.sync_all().map_err(SweepError::io(&tmp))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(SweepError::io(path))
}

/// `dir/.name.tmp` for `dir/name`: hidden, and never matching a chunk name.
pub(crate) fn tmp_path(path: &Path) -> std::path::PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// The first JSON path at which `found` and `expected` differ, with both
/// values as text.
pub(crate) fn first_difference(
    found: &serde_json::Value,
    expected: &serde_json::Value,
    prefix: &str,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    match (found, expected) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, vb) in b {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match a.get(k) {
                    Some(va) => {
                        if let Some(d) = first_difference(va, vb, &path) {
                            return Some(d);
                        }
                    }
                    None => return Some((path, "(absent)".into(), vb.to_string())),
                }
            }
            a.keys().find(|k| !b.contains_key(*k)).map(|k| {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                (path, a[k].to_string(), "(absent)".into())
            })
        }
        _ if found == expected => None,
        _ => Some((prefix.to_string(), found.to_string(), expected.to_string())),
    }
}
