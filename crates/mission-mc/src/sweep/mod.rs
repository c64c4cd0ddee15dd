//! Monte Carlo sweeps over the link's availability `P_A` and one-way
//! latency `eps`: the sample design, the parallel driver, chunked Parquet
//! output, resume, shards and merge.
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
//! use mission_mc::sweep::{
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

mod compare;
mod design;
mod driver;
mod error;
mod lock;
mod manifest;
mod merge;
mod replay;
mod sim_runner;
mod status;
mod store;
mod synthetic;

pub use compare::{RowDifference, SweepComparison, compare_sweeps};
pub use design::{Design, GridDesign, UniformDesign};
pub use driver::{NoProgress, Progress, Shard, SweepOutcome, SweepSettings, run_sweep};
pub use error::SweepError;
pub use lock::{LOCK_FILE, LockHolder, SweepLock};
pub use manifest::{MANIFEST_FILE, Manifest, SweepFingerprint, Timing};
pub use merge::merge_shards;
pub use sim_runner::{LatencySplit, SimRunner, SimRunnerFactory};
pub use status::{ShardStatus, SweepStatus, sweep_status};
pub use store::{
    CHUNKS_DIR, SampleRow, chunk_file_name, read_chunk, read_row, read_sweep, read_sweep_partial,
    rows_batch, write_chunk_atomic,
};
pub use synthetic::{SyntheticRunner, SyntheticRunnerFactory};

/// One Monte Carlo sample: everything a [`SampleRunner`] needs to fly it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleSpec {
    /// The sample's index `i` in the sweep, `0..samples`.
    pub index: u64,
    /// Link availability `P_A` in `[0, 1]`.
    pub p_a: f64,
    /// One-way latency `eps` (s), `>= 0`.
    pub eps_s: f64,
    /// The sweep's master seed `S`; the sample's random streams are
    /// `commlink::substream_rng(S, index, ..)`.
    pub master_seed: u64,
}

/// Why a run failed.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FailureKind {
    /// The mission's time limit passed before the last waypoint.
    TimeLimit,
    /// The aircraft hit the ground.
    GroundImpact,
    /// The state left the aerodynamic model's valid envelope.
    EnvelopeExceeded,
    /// The aircraft left the mission's airspace bounds.
    AirspaceExit,
    /// The state became NaN or infinite.
    NonFiniteState,
    /// Any other reason reported by a runner.
    Other,
}

impl FailureKind {
    /// Every reason, in the order of their codes.
    pub const ALL: [Self; 6] = [
        Self::TimeLimit,
        Self::GroundImpact,
        Self::EnvelopeExceeded,
        Self::AirspaceExit,
        Self::NonFiniteState,
        Self::Other,
    ];

    /// The kebab-case name written to the Parquet files.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::TimeLimit => "time-limit",
            Self::GroundImpact => "ground-impact",
            Self::EnvelopeExceeded => "envelope-exceeded",
            Self::AirspaceExit => "airspace-exit",
            Self::NonFiniteState => "non-finite-state",
            Self::Other => "other",
        }
    }

    /// The reason named `name` (as written by [`FailureKind::as_str`]).
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.as_str() == name)
    }
}

/// The outcome of one sample, one row of the sweep's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleResult {
    /// Whether every waypoint was captured in order within the time limit.
    pub success: bool,
    /// Mission completion time (s), the capture time of the last waypoint;
    /// `None` for a failed run.
    pub completion_time_s: Option<f64>,
    /// Why the run failed; `None` for a successful run.
    pub failure_reason: Option<FailureKind>,
    /// Simulated time (s) at which the run ended (completion or failure).
    pub end_time_s: f64,
    /// Number of waypoints captured.
    pub waypoints_reached: u32,
    /// Lowest altitude (ft) over the run.
    pub min_altitude_ft: f64,
    /// Fraction of the run's duration during which the link was off, in
    /// `[0, 1]`.
    pub link_off_fraction: f64,
}

/// An error a runner reports for one sample (a configuration or model error
/// it could not turn into a failed run).
pub type RunnerError = Box<dyn std::error::Error + Send + Sync>;

/// Flies one sample. One runner is built per worker thread by a
/// [`RunnerFactory`] and reused for every sample that worker runs, so a
/// runner can keep its buffers between runs.
///
/// A runner must be a pure function of the [`SampleSpec`] (and of its
/// factory's settings): the sweep's determinism rests on it.
pub trait SampleRunner {
    /// Flies `sample` and reports its outcome.
    ///
    /// # Errors
    /// A [`RunnerError`] when the sample cannot be flown at all; the sweep
    /// stops and reports it with the sample's index.
    fn run(&mut self, sample: &SampleSpec) -> Result<SampleResult, RunnerError>;
}

/// Builds the per-worker [`SampleRunner`]s of a sweep and describes their
/// settings for the manifest.
pub trait RunnerFactory: Sync {
    /// The runner type.
    type Runner: SampleRunner;

    /// Builds one runner (called once per worker thread).
    ///
    /// # Errors
    /// A [`RunnerError`] if the runner cannot be built from its settings.
    fn build(&self) -> Result<Self::Runner, RunnerError>;

    /// Every setting that changes a sample's outcome, as JSON. It becomes
    /// part of the sweep's fingerprint: a resume or merge with different
    /// runner settings is refused.
    fn describe(&self) -> serde_json::Value;
}
