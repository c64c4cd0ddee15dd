//! The cells of a grid design: each `(P_A, eps)` of the grid with its runs,
//! success rate, Wilson interval and completion time, instead of uniform
//! bins that would leave most of the plane empty.

use serde::Serialize;

use mission_sweep::{GridDesign, SampleRow};

use crate::stats::Acc;

/// One cell of a grid design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridCell {
    /// Availability `P_A`.
    pub p_a: f64,
    /// One-way latency `eps` (s).
    pub eps_s: f64,
    /// Runs in the cell.
    pub count: u64,
    /// Successful runs.
    pub successes: u64,
    /// `successes / count`; `None` for a cell without runs.
    pub success_rate: Option<f64>,
    /// Lower end of the Wilson interval of the success rate.
    pub wilson_lo: Option<f64>,
    /// Upper end of the Wilson interval.
    pub wilson_hi: Option<f64>,
    /// Mean completion time (s) of the successful runs.
    pub time_mean_s: Option<f64>,
    /// Sample standard deviation (s) of the completion time (`None` below
    /// two successful runs).
    pub time_std_s: Option<f64>,
}

/// The values of `v` sorted and without repeats.
fn sorted_unique(v: &[f64]) -> Vec<f64> {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| a.to_bits() == b.to_bits());
    v
}

/// Every cell of `grid` (sorted by `P_A`, then `eps`) with the statistics
/// of the `rows` flown at it, Wilson intervals at `z`. Rows at other values
/// are left out; cells not yet flown have no rate.
#[must_use]
pub fn grid_cells(rows: &[SampleRow], grid: &GridDesign, z: f64) -> Vec<GridCell> {
    let pa = sorted_unique(&grid.pa_values);
    let eps = sorted_unique(&grid.eps_values_s);
    let mut acc = vec![Acc::default(); pa.len() * eps.len()];
    let find = |v: &[f64], x: f64| v.binary_search_by(|a| a.total_cmp(&x)).ok();
    for r in rows {
        if let (Some(i), Some(j)) = (find(&pa, r.spec.p_a), find(&eps, r.spec.eps_s)) {
            acc[i * eps.len() + j].push(r.result.success, r.result.completion_time_s);
        }
    }
    let mut out = Vec::with_capacity(acc.len());
    for (k, a) in acc.iter().enumerate() {
        let (rate, ci, time_mean_s, time_std_s) = a.stats(z);
        out.push(GridCell {
            p_a: pa[k / eps.len()],
            eps_s: eps[k % eps.len()],
            count: a.count,
            successes: a.successes,
            success_rate: rate,
            wilson_lo: ci.map(|c| c.0),
            wilson_hi: ci.map(|c| c.1),
            time_mean_s,
            time_std_s,
        });
    }
    out
}
