//! Histograms over `(eps, P_A)`: [`histogram`] with, per bin, the count,
//! the success rate with its Wilson interval and the completion-time
//! moments; which resolutions a sweep's size supports
//! ([`supported_resolutions`]).

use serde::Serialize;

use mission_sweep::SampleRow;

use crate::stats::{Acc, bin_index};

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
    manifest: &mission_sweep::Manifest,
    rows: &[SampleRow],
    bins: usize,
    z: f64,
) -> Histogram2d {
    let (pa_range, eps_range_s) = manifest.fingerprint.design.extent();
    histogram(rows, pa_range, eps_range_s, bins, bins, z)
}

#[allow(clippy::cast_precision_loss)]
fn edges(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect()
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

/// A resolution left out because the sweep is too small for it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SkippedResolution {
    /// Bins per axis.
    pub bins: usize,
    /// Runs a bin would expect, `runs / bins^2`.
    pub expected_per_bin: f64,
}

/// The resolutions (bins per axis) of `requested` that `runs` samples
/// support, and those left out: `n x n` bins are kept when each expects at
/// least `min_bin_count` runs (`runs / n^2 >= min_bin_count`). The coarsest
/// requested resolution is always kept, so that there is a map to look at
/// (its sparse bins are marked).
#[must_use]
pub fn supported_resolutions(
    requested: &[usize],
    runs: u64,
    min_bin_count: u64,
) -> (Vec<usize>, Vec<SkippedResolution>) {
    let coarsest = requested.iter().copied().min().unwrap_or(1);
    let (mut kept, mut skipped) = (Vec::new(), Vec::new());
    for &n in requested {
        #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
        let expected_per_bin = runs as f64 / (n * n).max(1) as f64;
        #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
        if n == coarsest || expected_per_bin >= min_bin_count as f64 {
            kept.push(n);
        } else {
            skipped.push(SkippedResolution {
                bins: n,
                expected_per_bin,
            });
        }
    }
    (kept, skipped)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolutions_need_their_expected_count_and_the_coarsest_stays() {
        let (kept, skipped) = supported_resolutions(&[10, 25, 50, 100], 5000, 20);
        assert_eq!(kept, vec![10]);
        assert_eq!(skipped.len(), 3);
        assert!((skipped[0].expected_per_bin - 8.0).abs() < 1e-12);
        let (kept, _) = supported_resolutions(&[10, 25, 50, 100], 1_124_413, 20);
        assert_eq!(kept, vec![10, 25, 50, 100]);
        let (kept, skipped) = supported_resolutions(&[25, 10], 600, 20);
        assert_eq!((kept, skipped.len()), (vec![10], 1));
        let (kept, _) = supported_resolutions(&[10, 100], 10, 0);
        assert_eq!(kept, vec![10, 100]);
    }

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
