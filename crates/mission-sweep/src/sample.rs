//! One sample of a sweep: its specification, its outcome, and the runner
//! traits that fly it.

use std::ops::ControlFlow;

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

    /// Flies `samples` and appends their outcomes to `out` in their order,
    /// calling `ended` as each sample ends (for progress). Each outcome must
    /// be the one [`SampleRunner::run`] gives for its sample: a runner that
    /// flies samples side by side (the simulator's lanes) overrides this,
    /// the default runs them one at a time. When `ended` breaks (the sweep
    /// is interrupted) the runner may stop early: `out` then holds the
    /// outcomes of the first samples only, maybe none.
    ///
    /// # Errors
    /// The position in `samples` of a sample that could not be flown, and
    /// its error (the outcomes before it may have been appended).
    fn run_batch(
        &mut self,
        samples: &[SampleSpec],
        out: &mut Vec<SampleResult>,
        ended: &mut dyn FnMut() -> ControlFlow<()>,
    ) -> Result<(), (usize, RunnerError)> {
        run_each(self, samples, out, ended)
    }
}

/// [`SampleRunner::run_batch`] one sample at a time (its default).
///
/// # Errors
/// As [`SampleRunner::run_batch`].
pub fn run_each<R: SampleRunner + ?Sized>(
    runner: &mut R,
    samples: &[SampleSpec],
    out: &mut Vec<SampleResult>,
    ended: &mut dyn FnMut() -> ControlFlow<()>,
) -> Result<(), (usize, RunnerError)> {
    for (k, sample) in samples.iter().enumerate() {
        out.push(runner.run(sample).map_err(|e| (k, e))?);
        if ended().is_break() {
            break;
        }
    }
    Ok(())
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
