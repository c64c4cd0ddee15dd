//! Monte Carlo sweeps of the C2-link simulator over the link's availability
//! `P_A` and one-way latency `eps`: the sample design, the parallel driver,
//! chunked Parquet output, resume, shards and merge, and what the front ends
//! (`rpas`, the Python package) share: the simulator options by name
//! ([`options`]), one flight's record ([`flight`]) and the RCP metrics'
//! record ([`rcp`]). [`rare`] estimates failure probabilities too small for
//! plain Monte Carlo by importance sampling of the link's outages.
//!
//! The layers above it: `mission-analysis` (envelopes, the fitted success
//! surface, interval statistics) reads what a sweep wrote, and
//! `mission-report` draws it. Neither plotting nor fitting is compiled into
//! a cluster worker or the Python package's sweeps.
//!
//!
//! A sweep is defined by its [`SweepSettings`] (design, number of samples,
//! master seed, chunk size) and by the [`RunnerFactory`] that builds one
//! [`SampleRunner`] per worker thread. Sample `i` depends only on
//! `(master_seed, i)`: its `(P_A, eps)` pair is drawn from
//! `commlink::substream_rng(master_seed, i, Substream::custom(4))` and the
//! runner draws its link trace from the same sample's other substreams, so
//! the rows are bit-identical on any thread count, any shard split and after
//! any resume.
//!
//! Results are written in chunks of [`SweepSettings::chunk_size`] samples,
//! `DIR/chunks/chunk-NNNNNNNN.parquet`, each written to a temporary file and
//! renamed into place once complete; `DIR/manifest.json` records the
//! settings, the runner's settings, the version and the timing. One process
//! at a time sweeps, resumes or merges into a directory: it holds the
//! advisory lock `DIR/.lock` meanwhile ([`SweepLock`]), and a second one is
//! refused with [`SweepError::Locked`] naming the holder.
//!
//! A shard is chosen by `K/M` or, in a Slurm job-array task, by
//! [`Shard::from_slurm_env`]; [`sweep_status`] reads the progress of a
//! sweep or of its shard directories (samples done, rate, ETA, the
//! incomplete shards) from the files alone, and [`compare_sweeps`] checks
//! two sweeps row for row, bit for bit.
//!
//! The real runner is [`SimRunnerFactory`] (the closed-loop simulator of
//! [`mission_sim`]); [`SyntheticRunnerFactory`] is a test double for the
//! machinery, flagged `test_double: true` in every manifest.
//!
//! ```
//! use mission_sweep::{
//!     Design, NoProgress, SweepSettings, SyntheticRunnerFactory, read_sweep, run_sweep,
//! };
//! let dir = std::env::temp_dir().join(format!("rpas-doc-sweep-{}", std::process::id()));
//! # let _ = std::fs::remove_dir_all(&dir);
//! let settings = SweepSettings { samples: 200, chunk_size: 64, ..SweepSettings::default() };
//! // A test double standing in for the simulator (never a result).
//! let factory = SyntheticRunnerFactory::default();
//! let outcome = run_sweep(&dir, &settings, &factory, "doc", false, &NoProgress)?;
//! assert_eq!(outcome.samples_run, 200);
//! let (manifest, rows) = read_sweep(&dir)?;
//! assert_eq!(rows.len(), 200);
//! assert!(manifest.fingerprint.runner["test_double"].as_bool().unwrap_or(false));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod compare;
mod design;
mod driver;
mod error;
pub mod flight;
mod link;
mod lock;
mod manifest;
mod merge;
pub mod options;
pub mod rare;
pub mod rcp;
mod replay;
mod sample;
mod shard;
mod sim_runner;
mod status;
mod store;
mod synthetic;

pub use compare::{RowDifference, SweepComparison, compare_sweeps};
pub use design::{Design, GridDesign, UniformDesign};
pub use driver::{NoProgress, Progress, SweepOutcome, SweepSettings, run_sweep};
pub use error::SweepError;
pub use link::LinkChoice;
pub use lock::{LOCK_FILE, LockHolder, SweepLock};
pub use manifest::{MANIFEST_FILE, Manifest, SweepFingerprint, Timing};
pub use merge::merge_shards;
pub use sample::{
    FailureKind, RunnerError, RunnerFactory, SampleResult, SampleRunner, SampleSpec, run_each,
};
pub use shard::Shard;
pub use sim_runner::{LatencySplit, SimRunner, SimRunnerFactory};
pub use status::{ShardStatus, SweepStatus, sweep_status};
pub use store::{
    CHUNKS_DIR, SampleRow, chunk_file_name, read_chunk, read_row, read_sweep, read_sweep_partial,
    rows_batch, write_chunk_atomic,
};
pub use synthetic::{SyntheticRunner, SyntheticRunnerFactory};
