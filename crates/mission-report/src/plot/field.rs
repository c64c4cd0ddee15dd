//! [`Field`]: a gridded quantity over `(eps, P_A)` as a heatmap draws it,
//! from a histogram's bins or a fitted surface.

use mission_analysis::envelope::{BinStats, Histogram2d};
use mission_analysis::surface::{SuccessSurface, SurfacePoint};

/// A gridded field over `(eps, P_A)` to draw: cell edges, one value per
/// cell (NaN for no data) and the cells to mark as too sparse,
/// availability-major as in [`Histogram2d`].
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// `n_eps + 1` latency edges (s).
    pub eps_edges_s: Vec<f64>,
    /// `n_pa + 1` availability edges.
    pub pa_edges: Vec<f64>,
    /// `n_pa * n_eps` values.
    pub values: Vec<f64>,
    /// Cells drawn crossed out (too few runs for their value to be read);
    /// empty: none.
    pub sparse: Vec<bool>,
}

/// `n + 1` equally spaced edges over `[lo, hi]`.
#[allow(clippy::cast_precision_loss, reason = "n is a grid size")]
fn edges((lo, hi): (f64, f64), n: usize) -> Vec<f64> {
    (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect()
}

impl Field {
    /// The success rate (%) of each bin of `h`.
    #[must_use]
    pub fn success_percent(h: &Histogram2d) -> Self {
        Self::from_hist(h, |b| b.success_rate.map_or(f64::NAN, |r| 100.0 * r))
    }

    /// The mean completion time (s) of each bin of `h`.
    #[must_use]
    pub fn completion_time(h: &Histogram2d) -> Self {
        Self::from_hist(h, |b| b.time_mean_s.unwrap_or(f64::NAN))
    }

    /// The width (percentage points) of each bin's Wilson interval.
    #[must_use]
    pub fn wilson_width(h: &Histogram2d) -> Self {
        Self::from_hist(h, |b| match (b.wilson_lo, b.wilson_hi) {
            (Some(lo), Some(hi)) => 100.0 * (hi - lo),
            _ => f64::NAN,
        })
    }

    /// One value per bin of `h`, from its statistics by `f`.
    fn from_hist(h: &Histogram2d, f: impl Fn(&BinStats) -> f64) -> Self {
        Self {
            eps_edges_s: h.eps_edges_s.clone(),
            pa_edges: h.pa_edges.clone(),
            values: h.bins.iter().map(f).collect(),
            sparse: Vec::new(),
        }
    }

    /// The same field with the bins of `h` that hold fewer than `min` runs
    /// (with `successes`, fewer than `min` successful runs: the sample of a
    /// mean completion time) marked sparse.
    #[must_use]
    pub fn mark_sparse(mut self, h: &Histogram2d, min: u64, successes: bool) -> Self {
        self.sparse = h
            .bins
            .iter()
            .map(|b| (if successes { b.successes } else { b.count }) < min)
            .collect();
        self
    }

    /// `pick` of the surface at the centres of `n x n` cells over its
    /// ranges, in percent (`pick` returns a probability).
    #[must_use]
    pub fn from_surface(s: &SuccessSurface, n: usize, pick: fn(&SurfacePoint) -> f64) -> Self {
        Self::from_surface_over(s, (n, s.pa_range), pick)
    }

    /// [`Field::from_surface`] over the availabilities `pa_range` only, at
    /// `n x n` cells.
    #[must_use]
    pub fn from_surface_over(
        s: &SuccessSurface,
        (n, pa_range): (usize, (f64, f64)),
        pick: fn(&SurfacePoint) -> f64,
    ) -> Self {
        let n = n.max(1);
        let (eps_edges_s, pa_edges) = (edges(s.eps_range_s, n), edges(pa_range, n));
        let (xs, ys) = (Self::centres(&eps_edges_s), Self::centres(&pa_edges));
        let values = ys
            .iter()
            .flat_map(|&p_a| xs.iter().map(move |&eps| (p_a, eps)))
            .map(|(p_a, eps)| 100.0 * pick(&s.at(p_a, eps)))
            .collect();
        Self {
            eps_edges_s,
            pa_edges,
            values,
            sparse: Vec::new(),
        }
    }

    /// `self - other`, cell by cell (same grid required, else `None`); a
    /// cell is sparse if it is in either.
    #[must_use]
    pub fn minus(&self, other: &Self) -> Option<Self> {
        (self.values.len() == other.values.len()).then(|| Self {
            eps_edges_s: self.eps_edges_s.clone(),
            pa_edges: self.pa_edges.clone(),
            values: self
                .values
                .iter()
                .zip(&other.values)
                .map(|(a, b)| a - b)
                .collect(),
            sparse: (0..self.values.len())
                .map(|k| self.is_sparse(k) || other.is_sparse(k))
                .collect(),
        })
    }

    /// Whether cell `k` is marked sparse.
    pub(super) fn is_sparse(&self, k: usize) -> bool {
        self.sparse.get(k).copied().unwrap_or(false)
    }

    /// The centres of the cells between consecutive `edges`.
    pub(super) fn centres(edges: &[f64]) -> Vec<f64> {
        edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
    }
}
