//! The maximum tolerable latency per availability band, from a histogram's
//! bins ([`max_tolerable_latency`]) or a grid design's cells
//! ([`grid_latency_limits`]).

use serde::Serialize;

use super::{GridCell, Histogram2d};

/// The maximum tolerable latency of one availability band at one level.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LatencyLimitRow {
    /// Availability band `[pa_lo, pa_hi)` (a grid design's value: `pa_lo =
    /// pa_hi`).
    pub pa_lo: f64,
    /// Upper edge of the band.
    pub pa_hi: f64,
    /// The success level (e.g. `0.9`).
    pub level: f64,
    /// Runs in the band.
    pub count: u64,
    /// Estimate (s): the upper edge of the last latency bin (a grid's
    /// latency) of the leading run of bins, from the lowest latency up,
    /// whose success rate is `>= level`; `None` when even the lowest-latency
    /// bin is below it.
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

/// One latency step of a band: the latency it reaches (s), its success
/// rate and Wilson interval (`None`: no runs).
type Step = (f64, Option<f64>, Option<f64>, Option<f64>);

/// The rows of one band `(pa_lo, pa_hi, count)` with its steps, one per
/// level. A step without runs ends the leading run.
fn band_rows(band: (f64, f64, u64), steps: &[Step], levels: &[f64]) -> Vec<LatencyLimitRow> {
    let mut out = Vec::with_capacity(levels.len());
    for &level in levels {
        let reach = |pick: fn(&Step) -> Option<f64>| -> (Option<f64>, bool) {
            let n = steps
                .iter()
                .take_while(|s| pick(s).is_some_and(|v| v >= level))
                .count();
            if n == 0 {
                (None, false)
            } else {
                (Some(steps[n - 1].0), n == steps.len())
            }
        };
        let (eps_max_s, censored) = reach(|s| s.1);
        out.push(LatencyLimitRow {
            pa_lo: band.0,
            pa_hi: band.1,
            level,
            count: band.2,
            eps_max_s,
            eps_max_lo_s: reach(|s| s.2).0,
            eps_max_hi_s: reach(|s| s.3).0,
            censored,
        });
    }
    out
}

/// For each availability band of `hist` and each level, the largest latency
/// up to which the success rate stays at or above the level, with bounds
/// from the Wilson intervals (see [`LatencyLimitRow`]). An empty bin ends
/// the leading run.
#[must_use]
pub fn max_tolerable_latency(hist: &Histogram2d, levels: &[f64]) -> Vec<LatencyLimitRow> {
    let mut out = Vec::new();
    for i in 0..hist.n_pa {
        let band: Vec<Step> = (0..hist.n_eps)
            .filter_map(|j| hist.bin(i, j))
            .map(|b| (b.eps_hi_s, b.success_rate, b.wilson_lo, b.wilson_hi))
            .collect();
        let count = (0..hist.n_eps)
            .filter_map(|j| hist.bin(i, j))
            .map(|b| b.count)
            .sum();
        let (lo, hi) = (hist.pa_edges[i], hist.pa_edges[i + 1]);
        out.extend(band_rows((lo, hi, count), &band, levels));
    }
    out
}

/// The same per availability of a grid design: for each `P_A` of `cells`
/// (as [`super::grid_cells`] orders them) and each level, the largest grid
/// latency up to which every cell's rate stays at or above the level.
#[must_use]
pub fn grid_latency_limits(cells: &[GridCell], levels: &[f64]) -> Vec<LatencyLimitRow> {
    let mut out = Vec::new();
    for band in cells.chunk_by(|a, b| a.p_a.to_bits() == b.p_a.to_bits()) {
        let steps: Vec<Step> = band
            .iter()
            .map(|c| (c.eps_s, c.success_rate, c.wilson_lo, c.wilson_hi))
            .collect();
        let count = band.iter().map(|c| c.count).sum();
        let p_a = band[0].p_a;
        out.extend(band_rows((p_a, p_a, count), &steps, levels));
    }
    out
}
