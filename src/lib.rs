//! `rpas-c2`: an umbrella over the workspace crates.
//!
//! Each layer is a crate usable on its own; this crate re-exports them under
//! short names so that the top-level examples and cross-crate tests can use
//! the whole stack through one dependency.
//!
//! - [`rcp`]: closed-form Required Communication Performance metrics
//!   (the `rcp-metrics` crate).
//! - [`link`]: sampled C2 link traces, latency, delay lines and packet
//!   channels (the `commlink` crate).
//! - [`f16`](mod@f16): the nonlinear F-16 model, envelope check, trim and
//!   linearization (the `f16-dynamics` crate).
//! - [`control`]: Riccati/LQR design, the inner loop and the waypoint
//!   autopilot (the `f16-control` crate).
//! - [`sim`]: missions and the simulator with the link in the loop (the
//!   `mission-sim` crate).
//! - [`sweep`]: Monte Carlo sweeps: designs, the resumable sharded
//!   driver, the Parquet store (the `mission-sweep` crate).
//! - [`analysis`]: envelopes with Wilson intervals and the fitted success
//!   surface (the `mission-analysis` crate).
//! - [`report`]: figures and the HTML report (the `mission-report` crate).

pub use commlink as link;
pub use f16_control as control;
pub use f16_dynamics as f16;
pub use mission_analysis as analysis;
pub use mission_report as report;
pub use mission_sim as sim;
pub use mission_sweep as sweep;
pub use rcp_metrics as rcp;
