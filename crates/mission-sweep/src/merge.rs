//! Merging the shards of a sweep into one sweep directory.

use std::path::{Path, PathBuf};

use crate::error::SweepError;
use crate::lock::SweepLock;
use crate::manifest::{MANIFEST_FILE, Manifest, first_difference, tmp_path};
use crate::shard::Shard;
use crate::store::{CHUNKS_DIR, chunk_file_name, list_chunks, read_chunk_meta};

/// Merges the shard directories `shards` (the output of `rpas sweep --shard
/// K/M` for every `K`) into the new sweep directory `out`.
///
/// Checks that every shard belongs to the same sweep (same
/// [`super::SweepFingerprint::sweep_id`] and shard count), that every
/// shard `1..=M` is given exactly once and is complete, and that every chunk
/// file holds the chunk its name says and belongs to its shard. Chunk files
/// are copied (through a temporary file and a rename); the shards are left
/// untouched. Returns the merged manifest. `out` is locked ([`SweepLock`])
/// while the chunks and the manifest are written.
///
/// # Errors
/// [`SweepError::Mismatch`], [`SweepError::MissingShard`],
/// [`SweepError::DuplicateShard`], [`SweepError::MissingChunk`],
/// [`SweepError::BadChunk`], [`SweepError::AlreadyExists`] if `out` holds a
/// sweep, [`SweepError::Locked`] naming the process that holds `out`, and
/// I/O errors naming the file.
pub fn merge_shards(shards: &[PathBuf], out: &Path) -> Result<Manifest, SweepError> {
    let Some(first_dir) = shards.first() else {
        return Err(SweepError::OutOfRange {
            field: "shards",
            value: "none".into(),
            allowed: "at least one shard directory",
        });
    };
    refuse_existing(out)?;
    let first = Manifest::read(first_dir)?;
    let manifests = read_shard_manifests(shards, &first)?;
    // Every chunk, from the shard that owns it, checked before anything is
    // written to `out`.
    let n_chunks = first.fingerprint.chunks();
    let mut sources: Vec<(u64, PathBuf)> = Vec::new();
    for (dir, m) in &manifests {
        sources.extend(shard_chunks(dir, m, &first.sweep_id, n_chunks)?);
    }
    sources.sort_unstable_by_key(|(c, _)| *c);
    // Checked again under the lock: another merge may have written `out`
    // since.
    let _lock = SweepLock::acquire(out)?;
    refuse_existing(out)?;
    copy_chunks(&sources, out)?;
    let merged = merged_manifest(&first, &manifests, n_chunks);
    merged.write(out)?;
    Ok(merged)
}

/// [`SweepError::AlreadyExists`] if `out` holds a sweep (a merge writes a
/// new one).
fn refuse_existing(out: &Path) -> Result<(), SweepError> {
    if out.join(MANIFEST_FILE).exists() {
        return Err(SweepError::AlreadyExists {
            dir: out.to_path_buf(),
            resumable: false,
        });
    }
    Ok(())
}

/// Reads the manifest of every shard directory in `shards` and checks that
/// each belongs to the sweep of `first` (the first shard's manifest) with its
/// shard count, and that every shard `1..=M` is there exactly once.
fn read_shard_manifests(
    shards: &[PathBuf],
    first: &Manifest,
) -> Result<Vec<(PathBuf, Manifest)>, SweepError> {
    let count = first.shard.count;
    let mut seen: Vec<Option<PathBuf>> = vec![None; count as usize];
    let mut manifests = Vec::with_capacity(shards.len());
    for dir in shards {
        let m = Manifest::read(dir)?;
        check_same_sweep(dir, &m, first)?;
        let slot = seen
            .get_mut(m.shard.index as usize)
            .ok_or_else(|| SweepError::Mismatch {
                path: dir.join(MANIFEST_FILE),
                field: "shard.index".into(),
                found: m.shard.index.to_string(),
                expected: format!("< {count}"),
            })?;
        if let Some(other) = slot {
            return Err(SweepError::DuplicateShard {
                shard: m.shard.index + 1,
                count,
                other: other.clone(),
            });
        }
        *slot = Some(dir.clone());
        manifests.push((dir.clone(), m));
    }
    if let Some(k) = seen.iter().position(Option::is_none) {
        return Err(SweepError::MissingShard {
            shard: u32::try_from(k).unwrap_or(u32::MAX) + 1,
            count,
        });
    }
    Ok(manifests)
}

/// Checks that the manifest `m` of the shard directory `dir` describes the
/// sweep of `first` (else [`SweepError::Mismatch`] names the first field of
/// the fingerprint that differs) with the same shard count.
fn check_same_sweep(dir: &Path, m: &Manifest, first: &Manifest) -> Result<(), SweepError> {
    let count = first.shard.count;
    if m.sweep_id != first.sweep_id {
        let found = serde_json::to_value(&m.fingerprint).unwrap_or_default();
        let expected = serde_json::to_value(&first.fingerprint).unwrap_or_default();
        let (field, found, expected) =
            first_difference(&found, &expected, "").unwrap_or_else(|| {
                (
                    "sweep_id".into(),
                    m.sweep_id.clone(),
                    first.sweep_id.clone(),
                )
            });
        return Err(SweepError::Mismatch {
            path: dir.join(MANIFEST_FILE),
            field,
            found,
            expected,
        });
    }
    if m.shard.count != count {
        return Err(SweepError::Mismatch {
            path: dir.join(MANIFEST_FILE),
            field: "shard.count".into(),
            found: m.shard.count.to_string(),
            expected: count.to_string(),
        });
    }
    Ok(())
}

/// The chunk files of the shard directory `dir` (manifest `m`), checked:
/// each holds the chunk its name says, of the sweep `sweep_id` (of
/// `n_chunks` chunks) and of its shard ([`SweepError::BadChunk`]), and no
/// chunk of the shard is missing ([`SweepError::MissingChunk`]).
fn shard_chunks(
    dir: &Path,
    m: &Manifest,
    sweep_id: &str,
    n_chunks: u64,
) -> Result<Vec<(u64, PathBuf)>, SweepError> {
    let present = list_chunks(dir)?;
    for (chunk, path) in &present {
        let (id, c) = read_chunk_meta(path)?;
        if id != sweep_id || c != *chunk || !m.shard.owns(*chunk) || *chunk >= n_chunks {
            return Err(SweepError::BadChunk {
                path: path.clone(),
                reason: format!(
                    "not chunk {chunk} of shard {} of sweep {}",
                    m.shard, sweep_id
                ),
            });
        }
    }
    let mut it = present.iter().map(|(c, _)| *c).peekable();
    for chunk in (0..n_chunks).filter(|&c| m.shard.owns(c)) {
        if it.next() != Some(chunk) {
            return Err(SweepError::MissingChunk {
                dir: dir.to_path_buf(),
                chunk,
            });
        }
    }
    Ok(present)
}

/// Copies the chunk files `sources` into `out/chunks`, each through a
/// temporary file and a rename.
fn copy_chunks(sources: &[(u64, PathBuf)], out: &Path) -> Result<(), SweepError> {
    let out_chunks = out.join(CHUNKS_DIR);
    std::fs::create_dir_all(&out_chunks).map_err(SweepError::io(&out_chunks))?;
    for (chunk, src) in sources {
        let dst = out_chunks.join(chunk_file_name(*chunk));
        let tmp = tmp_path(&dst);
        std::fs::copy(src, &tmp).map_err(SweepError::io(&tmp))?;
        std::fs::rename(&tmp, &dst).map_err(SweepError::io(&dst))?;
    }
    Ok(())
}

/// The manifest of the merged sweep: `first`'s, as the whole complete sweep
/// of `n_chunks` chunks, with the timings of the shards `manifests` summed
/// (the earliest start).
fn merged_manifest(first: &Manifest, manifests: &[(PathBuf, Manifest)], n_chunks: u64) -> Manifest {
    let mut merged = first.clone();
    merged.shard = Shard::default();
    merged.complete = true;
    merged.chunks_done = n_chunks;
    merged.timing.elapsed_s = manifests.iter().map(|(_, m)| m.timing.elapsed_s).sum();
    merged.timing.samples_run = manifests.iter().map(|(_, m)| m.timing.samples_run).sum();
    merged.timing.threads = manifests.iter().map(|(_, m)| m.timing.threads).sum();
    merged.timing.sessions = manifests.iter().map(|(_, m)| m.timing.sessions).sum();
    merged.timing.started_unix_s = manifests
        .iter()
        .map(|(_, m)| m.timing.started_unix_s)
        .fold(f64::INFINITY, f64::min);
    #[allow(clippy::cast_precision_loss)]
    if merged.timing.elapsed_s > 0.0 {
        // Samples per second of shard-time (the throughput of one shard).
        merged.timing.samples_per_s = merged.timing.samples_run as f64 / merged.timing.elapsed_s;
    }
    merged
}
