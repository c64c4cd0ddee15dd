//! The parallel, resumable, shardable sweep driver.
//!
//! [`run_sweep`] checks the directory against the sweep (the manifest here,
//! the chunk files in `resume`), writes the opening manifest, runs the
//! missing chunks on a thread pool (`workers`) and closes the manifest.

mod resume;
mod workers;

use std::path::Path;
use std::time::Instant;

use crate::RunnerFactory;
use crate::design::Design;
use crate::error::SweepError;
use crate::lock::SweepLock;
use crate::manifest::{
    FORMAT, MANIFEST_FILE, Manifest, SweepFingerprint, Timing, first_difference,
};
use crate::shard::Shard;
use crate::store::{CHUNKS_DIR, list_chunks};
use resume::ResumePlan;
use workers::{SweepJob, Tally, WorkQueue};

/// The settings of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSettings {
    /// The sample design. By default the paper's ([`Design::default`]).
    pub design: Design,
    /// Number of samples of the whole sweep, `>= 1`; for a grid design it
    /// must equal `cells x replicates`. By default `1000`.
    pub samples: u64,
    /// The master seed `S`. By default `0`.
    pub master_seed: u64,
    /// Samples per chunk file, in `1..=10_000_000`. A killed sweep loses at
    /// most the chunks in flight (one per worker). By default `1024`.
    pub chunk_size: u64,
    /// Worker threads, `0` for one per core. By default `0`. The rows do not
    /// depend on it.
    pub threads: usize,
    /// Which shard to run. By default the whole sweep.
    pub shard: Shard,
}

impl Default for SweepSettings {
    fn default() -> Self {
        Self {
            design: Design::default(),
            samples: 1000,
            master_seed: 0,
            chunk_size: 1024,
            threads: 0,
            shard: Shard::default(),
        }
    }
}

impl SweepSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SweepError::OutOfRange`] naming the flag (`samples`, `chunk-size`,
    /// `threads`, `shard`, or a design flag).
    pub fn validate(&self) -> Result<(), SweepError> {
        self.design.validate()?;
        if self.samples == 0 {
            return Err(SweepError::OutOfRange {
                field: "samples",
                value: "0".into(),
                allowed: ">= 1",
            });
        }
        if let Some(n) = self.design.natural_samples()
            && n != self.samples
        {
            return Err(SweepError::OutOfRange {
                field: "samples",
                value: self.samples.to_string(),
                allowed: "equal to cells x replicates for a grid design",
            });
        }
        if !(1..=10_000_000).contains(&self.chunk_size) {
            return Err(SweepError::OutOfRange {
                field: "chunk-size",
                value: self.chunk_size.to_string(),
                allowed: "in 1..=10000000",
            });
        }
        if self.threads > 4096 {
            return Err(SweepError::OutOfRange {
                field: "threads",
                value: self.threads.to_string(),
                allowed: "in 0..=4096 (0: one per core)",
            });
        }
        if self.shard.count == 0 || self.shard.index >= self.shard.count {
            return Err(SweepError::OutOfRange {
                field: "shard",
                value: format!("{}/{}", self.shard.index + 1, self.shard.count),
                allowed: "K/M with 1 <= K <= M",
            });
        }
        Ok(())
    }
}

/// Receives the sweep's progress (the `rpas` binary draws a progress bar).
/// Called from the worker threads.
pub trait Progress: Sync {
    /// The shard has `total` samples, of which `done` were found on disk.
    fn start(&self, total: u64, done: u64) {
        let _ = (total, done);
    }
    /// `samples` more samples are done.
    fn advance(&self, samples: u64) {
        let _ = samples;
    }
    /// The sweep ended (successfully or not).
    fn finish(&self) {}
    /// Whether the caller wants the sweep stopped (asked after every
    /// sample, from the worker threads): the workers stop, the chunks
    /// written are kept and [`run_sweep`] returns
    /// [`SweepError::Interrupted`]; a resume continues the sweep.
    fn cancelled(&self) -> bool {
        false
    }
}

/// A [`Progress`] that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// What a call of [`run_sweep`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOutcome {
    /// Samples run in this call.
    pub samples_run: u64,
    /// Chunk files written in this call.
    pub chunks_written: u64,
    /// Chunk files of this shard found on disk and kept (resume).
    pub chunks_found: u64,
    /// Whether every chunk of the shard is now on disk.
    pub complete: bool,
    /// Wall-clock time (s) of this call's sampling.
    pub elapsed_s: f64,
    /// The sweep's identity ([`SweepFingerprint::sweep_id`]).
    pub sweep_id: String,
}

/// Runs (or, with `resume`, continues) the sweep `settings` into `dir`.
///
/// Chunks are handed to one worker per thread; each worker builds one
/// runner with `factory` and runs its chunk's samples in index order, then
/// writes the chunk atomically. Sample `i`'s row is a function of
/// `(settings.design, settings.master_seed, i)` and the factory's settings
/// only.
///
/// With `resume`, chunks already on disk are kept (after checking that they
/// belong to this sweep) and only the missing ones are run; the manifest
/// must describe the same sweep, else [`SweepError::Mismatch`] names the
/// first setting that differs. Without `resume`, a directory that already
/// holds a sweep is refused ([`SweepError::AlreadyExists`]).
///
/// The directory is locked ([`SweepLock`]) from before its manifest is read
/// until the call returns.
///
/// # Errors
/// Settings errors naming the flag, [`SweepError::Locked`] naming the
/// process that holds the directory, [`SweepError::Runner`] with the
/// sample's index, and I/O or Parquet errors naming the file.
pub fn run_sweep<F: RunnerFactory>(
    dir: &Path,
    settings: &SweepSettings,
    factory: &F,
    mission: &str,
    resume: bool,
    progress: &dyn Progress,
) -> Result<SweepOutcome, SweepError> {
    settings.validate()?;
    let sampler = settings.design.sampler()?;
    let fingerprint = fingerprint_of(settings, factory, mission);
    let sweep_id = fingerprint.sweep_id();
    // Held until this function returns, whatever it returns.
    let _lock = SweepLock::acquire(dir)?;
    let chunks_dir = dir.join(CHUNKS_DIR);
    std::fs::create_dir_all(&chunks_dir).map_err(SweepError::io(&chunks_dir))?;
    let mut timing = prior_timing(dir, &fingerprint, &sweep_id, settings.shard, resume)?;
    remove_stale_temporaries(&chunks_dir)?;
    let plan = ResumePlan::from_dir(dir, &sweep_id, fingerprint.chunks(), settings)?;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(settings.threads)
        .build()
        .map_err(|e| SweepError::ThreadPool(e.to_string()))?;
    let n_workers = pool.current_num_threads().max(1);
    // A resume that finds every chunk on disk runs nothing: it is not a
    // session (the manifest and `rpas status` count the sessions that ran).
    if !plan.todo.is_empty() {
        timing.threads = n_workers;
        timing.sessions += 1;
    }
    let mut manifest = opening_manifest(fingerprint, &sweep_id, settings.shard, timing, &plan);
    manifest.write(dir)?;

    progress.start(plan.shard_samples, plan.found_samples);
    let started = Instant::now();
    let job = SweepJob {
        settings,
        sampler: &sampler,
        factory,
        chunks_dir: &chunks_dir,
        sweep_id: &sweep_id,
        progress,
    };
    let queue = WorkQueue::new(&plan.todo);
    pool.scope(|scope| {
        for _ in 0..n_workers {
            scope.spawn(|_| job.run_worker(&queue));
        }
    });
    progress.finish();
    let elapsed_s = started.elapsed().as_secs_f64();
    let (tally, first_error) = queue.finish();
    close_session(&mut manifest, &plan, &tally, elapsed_s);
    manifest.write(dir)?;
    if let Some(e) = first_error {
        return Err(e);
    }
    Ok(SweepOutcome {
        samples_run: tally.samples_run,
        chunks_written: tally.written,
        chunks_found: plan.found,
        complete: manifest.complete,
        elapsed_s,
        sweep_id,
    })
}

/// The fingerprint of the sweep `settings` of `mission` flown by `factory`'s
/// runners: everything that decides its rows.
fn fingerprint_of<F: RunnerFactory>(
    settings: &SweepSettings,
    factory: &F,
    mission: &str,
) -> SweepFingerprint {
    SweepFingerprint {
        mission: mission.to_string(),
        design: settings.design.clone(),
        samples: settings.samples,
        master_seed: settings.master_seed,
        chunk_size: settings.chunk_size,
        runner: factory.describe(),
    }
}

/// The timing this session continues from, after checking what `dir`
/// already holds: with `resume` and a manifest of the same sweep and shard,
/// the old manifest's timing; with no manifest and no chunks, a fresh timing
/// started now. A manifest without `resume`, or chunks without a manifest,
/// is [`SweepError::AlreadyExists`]; an unreadable manifest is reported
/// rather than overwritten.
fn prior_timing(
    dir: &Path,
    fingerprint: &SweepFingerprint,
    sweep_id: &str,
    shard: Shard,
    resume: bool,
) -> Result<Timing, SweepError> {
    let mut timing = Timing {
        started_unix_s: unix_now_s(),
        ..Timing::default()
    };
    match Manifest::read(dir) {
        Ok(old) => {
            if !resume {
                return Err(SweepError::AlreadyExists {
                    dir: dir.to_path_buf(),
                    resumable: true,
                });
            }
            check_same_sweep(dir, &old, fingerprint, sweep_id, shard)?;
            timing = old.timing;
        }
        Err(_) if dir.join(MANIFEST_FILE).exists() => {
            // Unreadable manifest: report it rather than overwrite it.
            Manifest::read(dir)?;
        }
        Err(_) => {
            if !list_chunks(dir)?.is_empty() {
                return Err(SweepError::AlreadyExists {
                    dir: dir.to_path_buf(),
                    resumable: true,
                });
            }
        }
    }
    Ok(timing)
}

/// The manifest written before any sample runs: the sweep's identity, the
/// shard, the chunks found on disk and `timing` (already counting this
/// session, if it has chunks to run).
fn opening_manifest(
    fingerprint: SweepFingerprint,
    sweep_id: &str,
    shard: Shard,
    timing: Timing,
    plan: &ResumePlan,
) -> Manifest {
    Manifest {
        format: FORMAT.to_string(),
        sweep_id: sweep_id.to_string(),
        fingerprint,
        shard,
        complete: plan.todo.is_empty(),
        chunks_done: plan.found,
        version: env!("CARGO_PKG_VERSION").to_string(),
        timing,
    }
}

/// Adds this session's chunks, samples and time to `manifest` and marks it
/// complete when every chunk of the shard is on disk.
fn close_session(manifest: &mut Manifest, plan: &ResumePlan, tally: &Tally, elapsed_s: f64) {
    manifest.chunks_done = plan.found + tally.written;
    manifest.complete = manifest.chunks_done == plan.shard_chunks;
    manifest.timing.elapsed_s += elapsed_s;
    manifest.timing.samples_run += tally.samples_run;
    #[allow(clippy::cast_precision_loss)]
    if manifest.timing.elapsed_s > 0.0 {
        manifest.timing.samples_per_s =
            manifest.timing.samples_run as f64 / manifest.timing.elapsed_s;
    }
}

/// Checks that the manifest `old` found in `dir` describes the same sweep
/// (`sweep_id`, else the first field of `fingerprint` that differs) and the
/// same `shard` ([`SweepError::Mismatch`] otherwise).
fn check_same_sweep(
    dir: &Path,
    old: &Manifest,
    fingerprint: &SweepFingerprint,
    sweep_id: &str,
    shard: Shard,
) -> Result<(), SweepError> {
    let path = dir.join(MANIFEST_FILE);
    if old.sweep_id != sweep_id {
        let found = serde_json::to_value(&old.fingerprint).unwrap_or_default();
        let expected = serde_json::to_value(fingerprint).unwrap_or_default();
        let (field, found, expected) =
            first_difference(&found, &expected, "").unwrap_or_else(|| {
                (
                    "sweep_id".into(),
                    old.sweep_id.clone(),
                    sweep_id.to_string(),
                )
            });
        return Err(SweepError::Mismatch {
            path,
            field,
            found,
            expected,
        });
    }
    if old.shard != shard {
        return Err(SweepError::Mismatch {
            path,
            field: "shard".into(),
            found: old.shard.to_string(),
            expected: shard.to_string(),
        });
    }
    Ok(())
}

/// Deletes the hidden temporary files a killed sweep left behind.
fn remove_stale_temporaries(chunks_dir: &Path) -> Result<(), SweepError> {
    let entries = std::fs::read_dir(chunks_dir).map_err(SweepError::io(chunks_dir))?;
    for entry in entries {
        let entry = entry.map_err(SweepError::io(chunks_dir))?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.ends_with(".tmp") {
            std::fs::remove_file(entry.path()).map_err(SweepError::io(entry.path()))?;
        }
    }
    Ok(())
}

/// The current Unix time (s); `0` if the clock reads before 1970.
fn unix_now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}
