//! Envelopes of a sweep: success-rate and completion-time histograms over
//! `(eps, P_A)`, the communicability analysis and the maximum tolerable
//! latency per availability band.
//!
//! - [`histogram`]: a 2-D histogram at `n_eps x n_pa` bins with, per bin,
//!   the count, the success rate with its Wilson 95% interval
//!   ([`wilson_interval`]) and the mean and standard deviation of the
//!   completion time over successful runs.
//! - [`communicability_table`]: success rate and completion time against
//!   `P_comm = P_A exp(-lambda_off (tau_msg + eps))` for latency intervals
//!   of [`EnvelopeSettings::comm_eps_interval_s`] (the paper's figure).
//! - [`max_tolerable_latency`]: for each availability band, the largest
//!   latency up to which the success rate stays at or above a level, with
//!   a conservative and an optimistic bound from the Wilson intervals.
//!
//! ```
//! use mission_mc::envelope::{histogram, wilson_interval};
//! let (lo, hi) = wilson_interval(5, 10, 1.959_963_984_540_054).unwrap();
//! assert!((lo - 0.2366).abs() < 1e-4 && (hi - 0.7634).abs() < 1e-4);
//! let h = histogram(&[], (0.5, 1.0), (0.0, 0.1), 10, 10, 1.96);
//! assert_eq!(h.bins.len(), 100);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod output;

pub use output::{EnvelopeReport, build_report, write_report};

use rcp_metrics::{Bitrate, LinkFamily, Seconds, transaction_time};
use serde::Serialize;

use crate::sweep::SampleRow;

/// The two-sided 95% normal quantile `z = 1.959964`.
pub const Z_95: f64 = 1.959_963_984_540_054;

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
    /// Success levels of the maximum-tolerable-latency table. By default
    /// `[0.95, 0.99]`.
    pub levels: Vec<f64>,
    /// Availability bands of the maximum-tolerable-latency table. By default
    /// `10`.
    pub latency_pa_bins: usize,
    /// Latency bins of the maximum-tolerable-latency table. By default `20`.
    pub latency_eps_bins: usize,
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
            levels: vec![0.95, 0.99],
            latency_pa_bins: 10,
            latency_eps_bins: 20,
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
    Sweep(#[from] crate::sweep::SweepError),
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
            return bad("z", self.z.to_string(), "finite and > 0");
        }
        if !(self.message_bits.is_finite() && self.message_bits >= 0.0) {
            return bad(
                "message-bits",
                self.message_bits.to_string(),
                "finite and >= 0",
            );
        }
        if !(self.bitrate_bits_per_s.is_finite() && self.bitrate_bits_per_s > 0.0) {
            return bad(
                "bitrate",
                self.bitrate_bits_per_s.to_string(),
                "finite and > 0 bit/s",
            );
        }
        if !(self.comm_eps_interval_s.is_finite() && self.comm_eps_interval_s > 0.0) {
            return bad(
                "comm-eps-interval",
                self.comm_eps_interval_s.to_string(),
                "finite and > 0 s",
            );
        }
        if !(self.comm_bin_width > 0.0 && self.comm_bin_width <= 1.0) {
            return bad(
                "comm-bin-width",
                self.comm_bin_width.to_string(),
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

/// The Wilson score interval of a binomial proportion with `successes` of
/// `n` trials at normal quantile `z`:
///
/// `(p + z^2/2n -/+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`, `p = s/n`.
///
/// Returns `None` for `n = 0`; `successes` above `n` are clamped to `n`.
/// The interval always contains `p` (clamped so that round-off cannot put
/// `lo` a few ulps above `p = 0`, as it did for `0` of `1..=4` runs).
#[must_use]
pub fn wilson_interval(successes: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    #[allow(clippy::cast_precision_loss)]
    let (s, n) = (successes.min(n) as f64, n as f64);
    let p = s / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    Some(((centre - half).clamp(0.0, p), (centre + half).clamp(p, 1.0)))
}

/// One bin of a 2-D histogram over `(eps, P_A)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BinStats {
    /// Latency bin `[eps_lo_s, eps_hi_s)` (s; the last bin is closed).
    pub eps_lo_s: f64,
    /// Upper latency edge (s).
    pub eps_hi_s: f64,
    /// Availability bin `[pa_lo, pa_hi)` (the last bin is closed).
    pub pa_lo: f64,
    /// Upper availability edge.
    pub pa_hi: f64,
    /// Runs in the bin.
    pub count: u64,
    /// Successful runs.
    pub successes: u64,
    /// `successes / count`; `None` for an empty bin.
    pub success_rate: Option<f64>,
    /// Lower end of the Wilson interval of the success rate.
    pub wilson_lo: Option<f64>,
    /// Upper end of the Wilson interval.
    pub wilson_hi: Option<f64>,
    /// Mean completion time (s) of the successful runs.
    pub time_mean_s: Option<f64>,
    /// Sample standard deviation (s) of the completion time of the
    /// successful runs (`None` below two).
    pub time_std_s: Option<f64>,
}

/// A 2-D histogram over `(eps, P_A)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Histogram2d {
    /// Latency bins.
    pub n_eps: usize,
    /// Availability bins.
    pub n_pa: usize,
    /// `n_eps + 1` latency edges (s).
    pub eps_edges_s: Vec<f64>,
    /// `n_pa + 1` availability edges.
    pub pa_edges: Vec<f64>,
    /// Bins, availability-major: bin `(i_pa, j_eps)` is `bins[i_pa * n_eps + j_eps]`.
    pub bins: Vec<BinStats>,
}

impl Histogram2d {
    /// The bin at availability index `i_pa` and latency index `j_eps`.
    #[must_use]
    pub fn bin(&self, i_pa: usize, j_eps: usize) -> Option<&BinStats> {
        (j_eps < self.n_eps)
            .then(|| self.bins.get(i_pa * self.n_eps + j_eps))
            .flatten()
    }
}

impl Histogram2d {
    /// The bins as one Arrow record batch, availability-major: `eps_lo_s`,
    /// `eps_hi_s`, `pa_lo`, `pa_hi`, `count`, `successes`, `success_rate`,
    /// `wilson_lo`, `wilson_hi`, `time_mean_s`, `time_std_s` (the optional
    /// ones null where the bin has too few runs).
    ///
    /// # Errors
    /// An Arrow error if the columns do not fit the schema (they always do).
    pub fn to_batch(&self) -> Result<arrow_array::RecordBatch, arrow_schema::ArrowError> {
        use std::sync::Arc;

        use arrow_array::{ArrayRef, Float64Array, UInt64Array};
        use arrow_schema::{DataType, Field, Schema};
        let f64s = |f: &dyn Fn(&BinStats) -> f64| -> ArrayRef {
            Arc::new(Float64Array::from_iter_values(self.bins.iter().map(f)))
        };
        let opts = |f: &dyn Fn(&BinStats) -> Option<f64>| -> ArrayRef {
            Arc::new(Float64Array::from_iter(self.bins.iter().map(f)))
        };
        let u64s = |f: &dyn Fn(&BinStats) -> u64| -> ArrayRef {
            Arc::new(UInt64Array::from_iter_values(self.bins.iter().map(f)))
        };
        let field = |name: &str, t: DataType, nullable| Field::new(name, t, nullable);
        let schema = Schema::new(vec![
            field("eps_lo_s", DataType::Float64, false),
            field("eps_hi_s", DataType::Float64, false),
            field("pa_lo", DataType::Float64, false),
            field("pa_hi", DataType::Float64, false),
            field("count", DataType::UInt64, false),
            field("successes", DataType::UInt64, false),
            field("success_rate", DataType::Float64, true),
            field("wilson_lo", DataType::Float64, true),
            field("wilson_hi", DataType::Float64, true),
            field("time_mean_s", DataType::Float64, true),
            field("time_std_s", DataType::Float64, true),
        ]);
        arrow_array::RecordBatch::try_new(
            Arc::new(schema),
            vec![
                f64s(&|b| b.eps_lo_s),
                f64s(&|b| b.eps_hi_s),
                f64s(&|b| b.pa_lo),
                f64s(&|b| b.pa_hi),
                u64s(&|b| b.count),
                u64s(&|b| b.successes),
                opts(&|b| b.success_rate),
                opts(&|b| b.wilson_lo),
                opts(&|b| b.wilson_hi),
                opts(&|b| b.time_mean_s),
                opts(&|b| b.time_std_s),
            ],
        )
    }
}

/// The histogram of a sweep over its design's extent at `bins x bins` bins
/// with Wilson intervals at `z` (as `rpas envelope` computes each
/// resolution).
#[must_use]
pub fn sweep_histogram(
    manifest: &crate::sweep::Manifest,
    rows: &[SampleRow],
    bins: usize,
    z: f64,
) -> Histogram2d {
    let (pa_range, eps_range_s) = manifest.fingerprint.design.extent();
    histogram(rows, pa_range, eps_range_s, bins, bins, z)
}

/// The bin of `x` among `n` equal bins over `[lo, hi]` (the top edge in
/// the last bin), with a `1e-9` relative tolerance so that grid values on a
/// bin edge land in the bin above it despite rounding.
#[must_use]
pub fn bin_index(x: f64, lo: f64, hi: f64, n: usize) -> Option<usize> {
    if !(x.is_finite() && n > 0) {
        return None;
    }
    let width = hi - lo;
    if width <= 0.0 {
        // A degenerate extent (a single value): only that value, within rounding.
        return ((x - lo).abs() <= 1e-12 * lo.abs().max(1.0)).then_some(0);
    }
    #[allow(clippy::cast_precision_loss)]
    let f = (x - lo) / width * n as f64;
    if f < -1e-9 || f > n as f64 * (1.0 + 1e-9) {
        return None;
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let k = (f + 1e-9).floor().max(0.0) as usize;
    Some(k.min(n - 1))
}

#[allow(clippy::cast_precision_loss)]
fn edges(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect()
}

/// Success rate, Wilson interval, mean and standard deviation of the
/// completion time.
type AccStats = (Option<f64>, Option<(f64, f64)>, Option<f64>, Option<f64>);

/// Running count, successes and completion-time moments (Welford).
#[derive(Debug, Clone, Copy, Default)]
struct Acc {
    count: u64,
    successes: u64,
    mean: f64,
    m2: f64,
}

impl Acc {
    fn push(&mut self, success: bool, time_s: Option<f64>) {
        self.count += 1;
        if success {
            self.successes += 1;
            if let Some(t) = time_s {
                #[allow(clippy::cast_precision_loss)]
                let k = self.successes as f64;
                let d = t - self.mean;
                self.mean += d / k;
                self.m2 += d * (t - self.mean);
            }
        }
    }

    #[allow(clippy::cast_precision_loss)]
    fn stats(&self, z: f64) -> AccStats {
        let rate = (self.count > 0).then(|| self.successes as f64 / self.count as f64);
        let ci = wilson_interval(self.successes, self.count, z);
        let mean = (self.successes > 0).then_some(self.mean);
        let std = (self.successes > 1).then(|| (self.m2 / (self.successes as f64 - 1.0)).sqrt());
        (rate, ci, mean, std)
    }
}

/// The histogram of `rows` over `eps in [eps_lo, eps_hi]` (s) and
/// `P_A in [pa_lo, pa_hi]` at `n_eps x n_pa` bins. Rows outside the extent
/// are left out.
#[must_use]
pub fn histogram(
    rows: &[SampleRow],
    pa_range: (f64, f64),
    eps_range_s: (f64, f64),
    n_pa: usize,
    n_eps: usize,
    z: f64,
) -> Histogram2d {
    let (n_pa, n_eps) = (n_pa.max(1), n_eps.max(1));
    let mut acc = vec![Acc::default(); n_pa * n_eps];
    for r in rows {
        let (Some(i), Some(j)) = (
            bin_index(r.spec.p_a, pa_range.0, pa_range.1, n_pa),
            bin_index(r.spec.eps_s, eps_range_s.0, eps_range_s.1, n_eps),
        ) else {
            continue;
        };
        acc[i * n_eps + j].push(r.result.success, r.result.completion_time_s);
    }
    let eps_edges_s = edges(eps_range_s.0, eps_range_s.1, n_eps);
    let pa_edges = edges(pa_range.0, pa_range.1, n_pa);
    let bins = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let (i, j) = (k / n_eps, k % n_eps);
            let (success_rate, ci, time_mean_s, time_std_s) = a.stats(z);
            BinStats {
                eps_lo_s: eps_edges_s[j],
                eps_hi_s: eps_edges_s[j + 1],
                pa_lo: pa_edges[i],
                pa_hi: pa_edges[i + 1],
                count: a.count,
                successes: a.successes,
                success_rate,
                wilson_lo: ci.map(|c| c.0),
                wilson_hi: ci.map(|c| c.1),
                time_mean_s,
                time_std_s,
            }
        })
        .collect();
    Histogram2d {
        n_eps,
        n_pa,
        eps_edges_s,
        pa_edges,
        bins,
    }
}

/// One row of the communicability table: the runs of one latency interval
/// whose `P_comm` falls in one bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CommRow {
    /// Latency interval `(eps_lo_s, eps_hi_s]` (s; the first also holds
    /// `eps = eps_lo_s`).
    pub eps_lo_s: f64,
    /// Upper end of the latency interval (s).
    pub eps_hi_s: f64,
    /// `P_comm` bin `[p_comm_lo, p_comm_hi)`.
    pub p_comm_lo: f64,
    /// Upper edge of the `P_comm` bin.
    pub p_comm_hi: f64,
    /// Mean `P_comm` of the runs in the bin.
    pub p_comm_mean: f64,
    /// Runs.
    pub count: u64,
    /// Successful runs.
    pub successes: u64,
    /// Success rate.
    pub success_rate: f64,
    /// Wilson interval, lower end.
    pub wilson_lo: f64,
    /// Wilson interval, upper end.
    pub wilson_hi: f64,
    /// Mean completion time (s) of the successful runs.
    pub time_mean_s: Option<f64>,
    /// Standard deviation (s) of the completion time.
    pub time_std_s: Option<f64>,
}

/// `P_comm` of one run: `P_A exp(-lambda_off (tau_msg + eps))` with the
/// rates of availability `P_A` in the link family `family` (the sweep's).
///
/// # Errors
/// [`EnvelopeError::Rcp`] for an availability outside `[0, 1]`.
pub fn p_comm(
    p_a: f64,
    eps_s: f64,
    tau_msg_s: f64,
    family: LinkFamily,
) -> Result<f64, EnvelopeError> {
    let link = family.with_availability(p_a)?;
    Ok(link
        .communicability(
            Seconds::new_named("tau_msg_s", tau_msg_s)?,
            Seconds::new_named("eps_s", eps_s)?,
        )
        .get())
}

/// Success rate and completion time against `P_comm` for each latency
/// interval of width `settings.comm_eps_interval_s`, the paper's
/// communicability figure. Rows are sorted by interval, then `P_comm`.
///
/// # Errors
/// [`EnvelopeError`] for invalid settings or a row outside the link
/// formulas' domain.
pub fn communicability_table(
    rows: &[SampleRow],
    settings: &EnvelopeSettings,
) -> Result<Vec<CommRow>, EnvelopeError> {
    settings.validate()?;
    let tau = settings.tau_msg_s()?;
    let w = settings.comm_eps_interval_s;
    let bw = settings.comm_bin_width;
    let mut cells: std::collections::BTreeMap<(u64, u64), (Acc, f64)> =
        std::collections::BTreeMap::new();
    for r in rows {
        let pc = p_comm(r.spec.p_a, r.spec.eps_s, tau, settings.link_family)?;
        // Interval (j w, (j + 1) w], eps = 0 in the first.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let j = ((r.spec.eps_s / w - 1e-9).ceil() - 1.0).max(0.0) as u64;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let k = (pc / bw + 1e-9).floor().max(0.0) as u64;
        let cell = cells.entry((j, k)).or_default();
        cell.0.push(r.result.success, r.result.completion_time_s);
        cell.1 += pc;
    }
    let mut out = Vec::with_capacity(cells.len());
    for ((j, k), (acc, pc_sum)) in cells {
        let (rate, ci, time_mean_s, time_std_s) = acc.stats(settings.z);
        let (lo, hi) = ci.unwrap_or((0.0, 1.0));
        #[allow(clippy::cast_precision_loss)]
        out.push(CommRow {
            eps_lo_s: j as f64 * w,
            eps_hi_s: (j + 1) as f64 * w,
            p_comm_lo: k as f64 * bw,
            p_comm_hi: ((k + 1) as f64 * bw).min(1.0),
            p_comm_mean: pc_sum / acc.count as f64,
            count: acc.count,
            successes: acc.successes,
            success_rate: rate.unwrap_or(0.0),
            wilson_lo: lo,
            wilson_hi: hi,
            time_mean_s,
            time_std_s,
        });
    }
    Ok(out)
}

/// The maximum tolerable latency of one availability band at one level.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LatencyLimitRow {
    /// Availability band `[pa_lo, pa_hi)`.
    pub pa_lo: f64,
    /// Upper edge of the band.
    pub pa_hi: f64,
    /// The success level (e.g. `0.95`).
    pub level: f64,
    /// Runs in the band.
    pub count: u64,
    /// Estimate (s): the upper edge of the last latency bin of the leading
    /// run of bins (from the lowest latency up) whose success rate is `>=
    /// level`; `None` when even the lowest-latency bin is below it.
    pub eps_max_s: Option<f64>,
    /// Conservative bound (s): the same with the Wilson interval's lower
    /// end `>= level`.
    pub eps_max_lo_s: Option<f64>,
    /// Optimistic bound (s): the same with the Wilson interval's upper end
    /// `>= level`.
    pub eps_max_hi_s: Option<f64>,
    /// Whether the estimate reached the top of the swept latency range
    /// (the true limit may be higher).
    pub censored: bool,
}

/// For each availability band of `hist` and each level, the largest latency
/// up to which the success rate stays at or above the level, with bounds
/// from the Wilson intervals (see [`LatencyLimitRow`]). An empty bin ends
/// the leading run.
#[must_use]
pub fn max_tolerable_latency(hist: &Histogram2d, levels: &[f64]) -> Vec<LatencyLimitRow> {
    let mut out = Vec::new();
    for i in 0..hist.n_pa {
        let band: Vec<&BinStats> = (0..hist.n_eps).filter_map(|j| hist.bin(i, j)).collect();
        let count = band.iter().map(|b| b.count).sum();
        for &level in levels {
            let reach = |pick: &dyn Fn(&BinStats) -> Option<f64>| -> (Option<f64>, bool) {
                let n = band
                    .iter()
                    .take_while(|b| pick(b).is_some_and(|v| v >= level))
                    .count();
                if n == 0 {
                    (None, false)
                } else {
                    (Some(band[n - 1].eps_hi_s), n == band.len())
                }
            };
            let (eps_max_s, censored) = reach(&|b| b.success_rate);
            let (eps_max_lo_s, _) = reach(&|b| b.wilson_lo);
            let (eps_max_hi_s, _) = reach(&|b| b.wilson_hi);
            out.push(LatencyLimitRow {
                pa_lo: hist.pa_edges[i],
                pa_hi: hist.pa_edges[i + 1],
                level,
                count,
                eps_max_s,
                eps_max_lo_s,
                eps_max_hi_s,
                censored,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bin_index_puts_edges_in_the_bin_above_and_the_top_in_the_last() {
        assert_eq!(bin_index(0.03, 0.0, 0.1, 10), Some(3));
        assert_eq!(bin_index(0.1, 0.0, 0.1, 10), Some(9));
        assert_eq!(bin_index(0.0, 0.0, 0.1, 10), Some(0));
        assert_eq!(bin_index(0.7, 0.5, 1.0, 10), Some(4));
        assert_eq!(bin_index(1.2, 0.5, 1.0, 10), None);
        assert_eq!(bin_index(f64::NAN, 0.5, 1.0, 10), None);
    }
}
