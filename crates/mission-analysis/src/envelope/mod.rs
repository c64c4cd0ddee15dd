//! Envelopes of a sweep: success-rate and completion-time histograms over
//! `(eps, P_A)`, the cells of a grid design, the communicability analysis,
//! the maximum tolerable latency per availability band and the fitted
//! success surface ([`crate::surface`]).
//!
//! - [`histogram`]: a 2-D histogram at `n_eps x n_pa` bins with, per bin,
//!   the count, the success rate with its Wilson 95% interval
//!   ([`wilson_interval`]) and the mean and standard deviation of the
//!   completion time over successful runs. [`supported_resolutions`] keeps
//!   the resolutions whose bins expect at least
//!   [`EnvelopeSettings::min_bin_count`] runs.
//! - [`grid_cells`]: the same statistics per cell of a grid design.
//! - [`communicability_table`]: success rate and completion time against
//!   `P_comm = P_A exp(-lambda_off (tau_msg + eps))` for latency intervals
//!   of [`EnvelopeSettings::comm_eps_interval_s`] (the paper's figure).
//! - [`max_tolerable_latency`]: for each availability band, the largest
//!   latency up to which the success rate stays at or above a level, with
//!   a conservative and an optimistic bound from the Wilson intervals.
//! - [`link_summary`]: the link the sweep flew when it is not the paper's,
//!   and a replayed log's availability, continuity and outage-length
//!   distribution.
//!
//! ```
//! use mission_analysis::envelope::{histogram, wilson_interval};
//! let (lo, hi) = wilson_interval(5, 10, 1.959_963_984_540_054).unwrap();
//! assert!((lo - 0.2366).abs() < 1e-4 && (hi - 0.7634).abs() < 1e-4);
//! let h = histogram(&[], (0.5, 1.0), (0.0, 0.1), 10, 10, 1.96);
//! assert_eq!(h.bins.len(), 100);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cells;
mod communicability;
mod limits;
mod link;
mod output;

pub use crate::histogram::{
    BinStats, Histogram2d, SkippedResolution, histogram, supported_resolutions, sweep_histogram,
};
pub use crate::stats::{Z_95, bin_index, wilson_interval};
pub use cells::{GridCell, grid_cells};
pub use communicability::{CommRow, communicability_table, p_comm, supported_communicability};
pub use limits::{LatencyLimitRow, grid_latency_limits, max_tolerable_latency};
pub use link::{LinkSummary, MeasuredSummary, PacketLatency, link_summary};
pub use output::{EnvelopeReport, build_report, write_report};

use rcp_metrics::{Bitrate, Compact, LinkFamily, transaction_time};
use serde::Serialize;

use crate::surface::SurfaceSettings;

/// Settings of the envelope analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeSettings {
    /// Bins per axis of the histograms. By default `[10, 25, 50, 100]` (the
    /// paper's three columns and one finer).
    pub resolutions: Vec<usize>,
    /// Normal quantile of the intervals. By default [`Z_95`].
    pub z: f64,
    /// Message size `S_bits` (bits) of `tau_msg = S_bits / R_bitrate`. By
    /// default `448` (seven doubles, the paper).
    pub message_bits: f64,
    /// Bitrate `R_bitrate` (bit/s). By default `2400` (VHF ACARS, the paper).
    pub bitrate_bits_per_s: f64,
    /// How `P_A` maps to the link's rates: the sweep's own family (a cycle
    /// rate `lambda_on + lambda_off`, or a mean outage `1 / lambda_on`). By
    /// default the paper's `lambda_on + lambda_off = 1/s`. Written as
    /// `{"cycle_rate_per_s": nu}` or `{"mean_outage_s": t}`.
    #[serde(serialize_with = "serialize_family")]
    pub link_family: LinkFamily,
    /// Width (s) of the latency intervals of the communicability analysis.
    /// By default `0.01` (the paper).
    pub comm_eps_interval_s: f64,
    /// Width of the `P_comm` bins. By default `0.02`.
    pub comm_bin_width: f64,
    /// Success levels of the maximum tolerable latency. By default
    /// `[0.5, 0.8, 0.9, 0.95]`: a remote pilot in the paper's ranges
    /// reaches 95 % at most near `P_A = 1` and low latency, so that higher
    /// levels only fill a table with "not reached".
    pub levels: Vec<f64>,
    /// Availability bands of the maximum-tolerable-latency table. By default
    /// `10`.
    pub latency_pa_bins: usize,
    /// Latency bins of the maximum-tolerable-latency table. By default `20`.
    pub latency_eps_bins: usize,
    /// The fewest runs a histogram bin must expect (`runs / bins`) for its
    /// resolution to be computed, and the count below which a bin is
    /// marked as too sparse on the maps. With 20 runs the Wilson 95 %
    /// interval of a 50 % rate is about +/- 20 points, of a 90 % rate
    /// about +/- 13. By default `20`; `0` keeps every resolution.
    pub min_bin_count: u64,
    /// The fitted success surface ([`crate::surface`]); `None` skips it. By
    /// default [`SurfaceSettings::default`].
    pub surface: Option<SurfaceSettings>,
}

fn serialize_family<S: serde::Serializer>(f: &LinkFamily, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(1))?;
    match f {
        LinkFamily::CycleRate(nu) => m.serialize_entry("cycle_rate_per_s", &nu.get())?,
        LinkFamily::OutageRate(lambda_on) => {
            m.serialize_entry("mean_outage_s", &(1.0 / lambda_on.get()))?;
        }
        other => m.serialize_entry("link_family", &format!("{other:?}"))?,
    }
    m.end()
}

impl Default for EnvelopeSettings {
    fn default() -> Self {
        Self {
            resolutions: vec![10, 25, 50, 100],
            z: Z_95,
            message_bits: 448.0,
            bitrate_bits_per_s: 2400.0,
            link_family: LinkFamily::paper(),
            comm_eps_interval_s: 0.01,
            comm_bin_width: 0.02,
            levels: vec![0.5, 0.8, 0.9, 0.95],
            latency_pa_bins: 10,
            latency_eps_bins: 20,
            min_bin_count: 20,
            surface: Some(SurfaceSettings::default()),
        }
    }
}

/// An error of the envelope analysis.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum EnvelopeError {
    /// A setting is outside its allowed range.
    #[error("{field} = {value} is out of range: must be {allowed}")]
    OutOfRange {
        /// The setting (as the CLI flag names it).
        field: &'static str,
        /// The offending value, as text.
        value: String,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The link-metric formulas refused a value.
    #[error(transparent)]
    Rcp(#[from] rcp_metrics::RcpError),
    /// Reading the sweep failed.
    #[error(transparent)]
    Sweep(#[from] mission_sweep::SweepError),
    /// The surface settings are out of range.
    #[error(transparent)]
    Surface(#[from] crate::surface::SurfaceError),
    /// The manifest's record of the link is malformed (the message names
    /// the field).
    #[error("{0}")]
    Link(String),
    /// Writing an output file failed.
    #[error("{}: {message}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl EnvelopeSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`EnvelopeError::OutOfRange`] naming the flag.
    pub fn validate(&self) -> Result<(), EnvelopeError> {
        let bad = |field, value: String, allowed| {
            Err(EnvelopeError::OutOfRange {
                field,
                value,
                allowed,
            })
        };
        if self.resolutions.is_empty() || self.resolutions.iter().any(|&n| !(1..=1000).contains(&n))
        {
            return bad(
                "resolutions",
                format!("{:?}", self.resolutions),
                "a non-empty list of integers in 1..=1000",
            );
        }
        if !(self.z.is_finite() && self.z > 0.0) {
            return bad("z", Compact(self.z).to_string(), "finite and > 0");
        }
        if !(self.message_bits.is_finite() && self.message_bits >= 0.0) {
            return bad(
                "message-bits",
                Compact(self.message_bits).to_string(),
                "finite and >= 0",
            );
        }
        if !(self.bitrate_bits_per_s.is_finite() && self.bitrate_bits_per_s > 0.0) {
            return bad(
                "bitrate",
                Compact(self.bitrate_bits_per_s).to_string(),
                "finite and > 0 bit/s",
            );
        }
        if !(self.comm_eps_interval_s.is_finite() && self.comm_eps_interval_s > 0.0) {
            return bad(
                "comm-eps-interval",
                Compact(self.comm_eps_interval_s).to_string(),
                "finite and > 0 s",
            );
        }
        if !(self.comm_bin_width > 0.0 && self.comm_bin_width <= 1.0) {
            return bad(
                "comm-bin-width",
                Compact(self.comm_bin_width).to_string(),
                "in (0, 1]",
            );
        }
        if self.levels.iter().any(|l| !(*l > 0.0 && *l <= 1.0)) {
            return bad("levels", format!("{:?}", self.levels), "values in (0, 1]");
        }
        if !(1..=1000).contains(&self.latency_pa_bins) {
            return bad(
                "latency-pa-bins",
                self.latency_pa_bins.to_string(),
                "in 1..=1000",
            );
        }
        if !(1..=1000).contains(&self.latency_eps_bins) {
            return bad(
                "latency-eps-bins",
                self.latency_eps_bins.to_string(),
                "in 1..=1000",
            );
        }
        if let Some(surface) = &self.surface {
            surface.validate()?;
        }
        Ok(())
    }

    /// `tau_msg = S_bits / R_bitrate` (s).
    ///
    /// # Errors
    /// [`EnvelopeError::Rcp`] for an invalid size or bitrate.
    pub fn tau_msg_s(&self) -> Result<f64, EnvelopeError> {
        let rate = Bitrate::new(self.bitrate_bits_per_s)?;
        Ok(transaction_time(self.message_bits, rate)?.get())
    }
}
