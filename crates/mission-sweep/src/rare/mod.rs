//! Failure probabilities too small for plain Monte Carlo: importance
//! sampling of the link's outages, and where in the mission an outage is
//! fatal (issue 23).
//!
//! At one `(P_A, eps)` cell, [`estimate_failure_probability`]:
//!
//! 1. flies the mission once with no outage (`f_0`, ending at `H`): with
//!    *forcing*, every sampled trace has an outage starting before `H`, and
//!    `p = e^{-lambda_off H} f_0 + (1 - e^{-lambda_off H}) E_Q[L 1_fail]`
//!    (a flight whose first outage starts after `H` flies exactly as `f_0`
//!    up to `H`, when `f_0`'s outcome was decided);
//! 2. chooses the *tilt* `lambda~_on`, `lambda~_off` by the cross-entropy
//!    method on pilot sweeps (`DIR/pilot-K`): each level's update is the
//!    weighted count of switches over the weighted time in the state
//!    ([`commlink::importance::cross_entropy_rates`]); a level with too few
//!    failures lengthens the outages threefold instead;
//! 3. flies fresh samples (`DIR/final`) from the *defensive mixture* of the
//!    tilt with the (forced) nominal law, `L = 1 / (alpha + (1 - alpha) /
//!    L_Q)`, and estimates `p` with its diagnostics
//!    ([`ProbabilityEstimate`]).
//!
//! Every stage is an ordinary sweep (a single-cell grid, resumable,
//! locked, bit-identical on any thread count; any row flown again with
//! `rpas fly --from-sweep DIR/final --index I`); the runner records the
//! tilt in its manifest. The weights are recomputed from each row's
//! `(seed, index)` and end time (the trace is drawn again from the sample's
//! stream) and written with the rows to `DIR/weights.parquet`; the result
//! goes to `DIR/estimate.json`.
//!
//! [`VulnerabilityScan`] is the independent estimator: the shortest fatal
//! outage `d*(t0)` across the mission.
//!
//! ```no_run
//! use mission_sim::Mission;
//! use mission_sweep::SimRunnerFactory;
//! use mission_sweep::rare::{RareEventSettings, estimate_failure_probability};
//! let factory = SimRunnerFactory::new(Mission::paper_s2());
//! let settings = RareEventSettings { p_a: 0.99999, ..RareEventSettings::default() };
//! let dir = std::path::Path::new("rare-s2");
//! let result = estimate_failure_probability(dir, &factory, "paper-s2", &settings, &|_| {
//!     Box::new(mission_sweep::NoProgress)
//! })?;
//! println!("p = {:.3e} +- {:.1e}", result.estimate.estimate, result.estimate.std_dev);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod estimator;
mod link;
mod scan;
mod stats;
mod weights;

pub use estimator::{
    CeLevel, ESTIMATE_FILE, FINAL_STAGE, RareEventResult, RareEventSettings, WEIGHTS_FILE,
    estimate_failure_probability, stage_seed,
};
pub use link::{ImportanceLink, TraceWeight};
pub use scan::{ScanPoint, ScanSettings, VulnerabilityScan};
pub use stats::{KindEstimate, NoOutageTerm, ProbabilityEstimate, WeightedOutcome, pareto_k_hat};
pub use weights::{WeightedRow, weights_batch, write_weights};

/// An error of a rare-event estimate or a vulnerability scan.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RareEventError {
    /// A setting is outside its allowed range.
    #[error("`{field}` must be {allowed}, got {}", rcp_metrics::Compact(*.value))]
    Setting {
        /// The setting (as the CLI flag names it, without `--`).
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The link cannot be tilted: only the paper's Markov link (starting
    /// on) is importance-sampled; other families are refused, never
    /// estimated silently by plain sampling.
    #[error(
        "--link: the importance sampler tilts only the paper's Markov link (starting on), not a {family} link; estimate it with plain sampling (rpas sweep) instead"
    )]
    Untiltable {
        /// The link's family.
        family: &'static str,
    },
    /// The simulator refused its settings or a run.
    #[error(transparent)]
    Sim(#[from] mission_sim::SimError),
    /// A link or its tilt could not be built.
    #[error(transparent)]
    Link(#[from] commlink::LinkError),
    /// The link rates of `P_A` could not be built.
    #[error(transparent)]
    Rates(#[from] rcp_metrics::RcpError),
    /// A stage's sweep failed.
    #[error(transparent)]
    Sweep(#[from] crate::SweepError),
    /// The thread pool could not be built.
    #[error("cannot build the thread pool: {0}")]
    ThreadPool(String),
}
