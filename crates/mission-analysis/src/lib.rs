//! The analysis of a C2-link Monte Carlo sweep (what `mission-sweep`
//! wrote): success-rate and completion-time envelopes over the link's
//! availability `P_A` and one-way latency `eps`, and a smooth success
//! surface fitted to the runs.
//!
//! The modules, each using only those above it:
//!
//! - [`stats`]: the normal quantile `Z_95`, Wilson score intervals,
//!   equal-width bin indices, running completion-time moments.
//! - [`histogram`]: 2-D histograms over `(eps, P_A)` with, per bin, the
//!   count, the success rate with its Wilson 95 % interval and the mean
//!   and standard deviation of the completion time; the resolutions a
//!   sweep's size supports.
//! - [`surface`]: a smooth success surface fitted to the samples
//!   (penalized logistic regression on a tensor-product B-spline basis in
//!   `(P_A, eps)`) with a delta-method confidence band, its contours and
//!   the maximum tolerable latency it implies, and its calibration against
//!   a histogram.
//! - [`envelope`]: everything a report shows, built from a sweep: the
//!   histograms at the supported resolutions, a grid design's cells, the
//!   communicability analysis against the closed-form `P_comm`, the maximum
//!   tolerable latency per availability band, the fitted surface; written
//!   as JSON and CSV.
//!
//! Figures of all this are `mission-report`'s.
//!
//! ```
//! use mission_analysis::envelope::{histogram, wilson_interval};
//! use mission_sweep::{SampleResult, SampleRow, SampleSpec};
//!
//! let rows: Vec<SampleRow> = (0..100_u32)
//!     .map(|i| {
//!         let spec = SampleSpec {
//!             index: u64::from(i),
//!             p_a: 0.5 + 0.005 * f64::from(i),
//!             eps_s: 0.001 * f64::from(i),
//!             master_seed: 0,
//!         };
//!         let success = i % 3 != 0;
//!         let result = SampleResult {
//!             success,
//!             completion_time_s: success.then_some(300.0),
//!             failure_reason: None,
//!             end_time_s: 300.0,
//!             waypoints_reached: 4,
//!             min_altitude_ft: 1000.0,
//!             link_off_fraction: 0.0,
//!         };
//!         SampleRow { spec, result }
//!     })
//!     .collect();
//! let h = histogram(&rows, (0.5, 1.0), (0.0, 0.1), 2, 2, 1.96);
//! assert_eq!(h.bins.len(), 4);
//! assert_eq!(h.bins.iter().map(|b| b.count).sum::<u64>(), 100);
//! let (lo, hi) = wilson_interval(67, 100, 1.96).unwrap();
//! assert!(lo < 0.67 && 0.67 < hi);
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod envelope;
pub mod histogram;
pub mod stats;
pub mod surface;
