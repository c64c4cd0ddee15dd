//! Monte Carlo sweeps of the C2-link simulator over the link's availability
//! `P_A` and one-way latency `eps`, and their analysis: the top layer of
//! rpas-c2, on which the `rpas` program is built.
//!
//! - [`sweep`]: sample designs (the paper's uniform design on a 1e-3 grid,
//!   a grid with replicates), the parallel driver [`sweep::run_sweep`] over
//!   a [`sweep::RunnerFactory`] (the simulator's is
//!   [`sweep::SimRunnerFactory`]), chunked Parquet written atomically,
//!   resume, shards and [`sweep::merge_shards`], the JSON manifest. Sample
//!   `i` depends only on the master seed and `i`: rows are bit-identical on
//!   any thread count and shard split.
//! - [`envelope`]: 2-D histograms with Wilson 95 % intervals,
//!   completion-time statistics, the communicability analysis against the
//!   closed-form `P_comm`, the maximum tolerable latency.
//! - [`surface`]: a smooth success surface fitted to the samples
//!   (penalized logistic regression on a tensor-product B-spline basis in
//!   `(P_A, eps)`) with a delta-method confidence band, its contours and the
//!   maximum tolerable latency it implies.
//! - `plot` and `report` (feature `figures`): heatmaps with contours,
//!   communicability and latency plots, trajectory and flight figures, and
//!   the figures and HTML page of a report.
//!
//! One flight is `mission_sim::Simulator`; this crate flies many.
//!
//! ```
//! use mission_mc::sweep::{NoProgress, SimRunnerFactory, SweepSettings, read_sweep, run_sweep};
//! use mission_sim::Mission;
//!
//! let dir = std::env::temp_dir().join(format!("rpas-doc-lib-{}", std::process::id()));
//! # let _ = std::fs::remove_dir_all(&dir);
//! let factory = SimRunnerFactory::new(Mission::paper_s2());
//! let settings = SweepSettings { samples: 4, chunk_size: 2, ..SweepSettings::default() };
//! let outcome = run_sweep(&dir, &settings, &factory, "paper-s2", false, &NoProgress)?;
//! assert_eq!(outcome.samples_run, 4);
//! let (_manifest, rows) = read_sweep(&dir)?;
//! assert!(rows.iter().all(|r| r.spec.p_a >= 0.5 && r.spec.eps_s <= 0.1));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod envelope;
pub mod flight;
pub mod options;
#[cfg(feature = "figures")]
pub mod plot;
pub mod rcp;
#[cfg(feature = "figures")]
pub mod report;
pub mod surface;
pub mod sweep;
