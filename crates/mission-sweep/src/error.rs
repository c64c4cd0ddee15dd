//! Errors of the sweep driver, the store and merge.

use std::path::PathBuf;

/// An error of a sweep, a resume, a merge or of reading a sweep's files.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A setting is outside its allowed range.
    #[error("{field} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        /// The setting (as the CLI flag names it, without `--`).
        field: &'static str,
        /// The offending value, as text.
        value: String,
        /// The allowed range.
        allowed: &'static str,
    },
    /// `--shard slurm` outside a task of a contiguous Slurm job array: a
    /// variable is missing, not a number or inconsistent with the others.
    #[error(
        "shard = slurm: {variable} {}: {problem}",
        value.as_ref().map_or_else(|| "is not set".to_string(), |v| format!("= {v}"))
    )]
    SlurmArray {
        /// The environment variable at fault (`SLURM_ARRAY_TASK_ID`, ...).
        variable: &'static str,
        /// Its value, `None` if it is not set.
        value: Option<String>,
        /// What it must be.
        problem: &'static str,
    },
    /// The output directory already holds a sweep: `resume` was not asked
    /// of a sweep, or it is the output of a merge (which always writes a new
    /// sweep).
    #[error(
        "{} already holds a sweep ({})",
        dir.display(),
        if *resumable {
            "pass --resume to continue it, or choose another --out"
        } else {
            "a merge writes a new sweep: choose another --out, or remove the directory first"
        }
    )]
    AlreadyExists {
        /// The directory.
        dir: PathBuf,
        /// Whether a resume would continue it (`false` for the output of
        /// a merge, which has no resume).
        resumable: bool,
    },
    /// Another process (or another [`super::SweepLock`] of this one) is
    /// sweeping, resuming or merging into the directory.
    #[error(
        "{} is in use by {}; wait for it to finish or stop it (its lock on {} is released when it exits)",
        dir.display(),
        holder.as_ref().map_or_else(
            || "another process (which has not yet written its name)".to_string(),
            |h| format!("another process: {h}")
        ),
        lock_file.display()
    )]
    Locked {
        /// The sweep directory.
        dir: PathBuf,
        /// Its lock file ([`super::LOCK_FILE`]).
        lock_file: PathBuf,
        /// Who holds the lock, as the lock file records it (`None` if it
        /// cannot be read yet).
        holder: Option<super::LockHolder>,
    },
    /// The caller stopped the sweep ([`super::Progress::cancelled`]): the
    /// chunks written are on disk and a resume continues it.
    #[error("the sweep was interrupted; the chunks written are kept and a resume continues it")]
    Interrupted,
    /// A directory given as a sweep holds no manifest, nor does any of its
    /// sub-directories.
    #[error(
        "{} holds no sweep: no {} in it or in its sub-directories",
        dir.display(),
        super::MANIFEST_FILE
    )]
    NoSweep {
        /// The directory.
        dir: PathBuf,
    },
    /// A sweep's manifest does not describe a runner that can be rebuilt
    /// (to fly one of its rows again).
    #[error("cannot rebuild the sweep's runner from its manifest: {field}: {reason}")]
    Rebuild {
        /// The manifest field at fault (a JSON path such as `runner.method`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A resume or merge met a sweep with different settings.
    #[error(
        "{} belongs to a different sweep: {field} differs (found {found}, expected {expected})",
        path.display()
    )]
    Mismatch {
        /// The manifest or chunk that does not match.
        path: PathBuf,
        /// The first setting that differs (a JSON path such as `design.pa_min`).
        field: String,
        /// Its value there.
        found: String,
        /// Its value in the sweep being resumed or merged.
        expected: String,
    },
    /// A shard is missing from a merge.
    #[error("shard {shard}/{count} is missing from the merge")]
    MissingShard {
        /// The shard, 1-based as on the command line.
        shard: u32,
        /// The number of shards.
        count: u32,
    },
    /// A shard appears twice in a merge.
    #[error("shard {shard}/{count} is given twice (also in {})", other.display())]
    DuplicateShard {
        /// The shard, 1-based as on the command line.
        shard: u32,
        /// The number of shards.
        count: u32,
        /// The other directory holding it.
        other: PathBuf,
    },
    /// A chunk of a sweep or shard is missing.
    #[error("{} is incomplete: chunk {chunk} is missing", dir.display())]
    MissingChunk {
        /// The sweep or shard directory.
        dir: PathBuf,
        /// The chunk index.
        chunk: u64,
    },
    /// A chunk file does not hold what its name and the manifest say.
    #[error("{}: {reason}", path.display())]
    BadChunk {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A runner could not be built or could not fly a sample.
    #[error("runner failed{}", sample.map(|i| format!(" on sample {i}")).unwrap_or_default())]
    Runner {
        /// The sample's index, if the failure was on a sample.
        sample: Option<u64>,
        /// The runner's error.
        source: super::RunnerError,
    },
    /// A file could not be read or written (the cause is the error's
    /// source).
    #[error("cannot read or write {}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A Parquet or Arrow error.
    #[error("{}: {message}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The error's message.
        message: String,
    },
    /// A manifest could not be parsed or written (the cause is the error's
    /// source).
    #[error("bad manifest {}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The JSON error.
        source: serde_json::Error,
    },
    /// The thread pool could not be built.
    #[error("threads: {0}")]
    ThreadPool(String),
}

impl SweepError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io { path, source }
    }

    pub(crate) fn parquet<E: std::fmt::Display>(
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(E) -> Self {
        let path = path.into();
        move |e| Self::Parquet {
            path,
            message: e.to_string(),
        }
    }
}
