//! The interval statistics every analysis shares: the normal quantile
//! [`Z_95`], the Wilson score interval of a binomial proportion
//! ([`wilson_interval`]), the bin of a value among equal bins
//! ([`bin_index`]), and the running count, success rate and completion-time
//! moments of a set of runs (Welford's update).
//!
//! A leaf: it depends on no other module of the crate, so that the
//! histograms, the envelopes and the fitted surface can all use it.
//!
//! ```
//! use mission_analysis::stats::{Z_95, bin_index, wilson_interval};
//! let (lo, hi) = wilson_interval(5, 10, Z_95).unwrap();
//! assert!(lo < 0.5 && 0.5 < hi);
//! assert_eq!(bin_index(0.25, 0.0, 1.0, 4), Some(1));
//! ```

/// The two-sided 95% normal quantile `z = 1.959964`.
pub const Z_95: f64 = 1.959_963_984_540_054;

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

/// Success rate, Wilson interval, mean and standard deviation of the
/// completion time.
pub(crate) type AccStats = (Option<f64>, Option<(f64, f64)>, Option<f64>, Option<f64>);

/// Running count, successes and completion-time moments (Welford).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Acc {
    /// Runs.
    pub(crate) count: u64,
    /// Successful runs.
    pub(crate) successes: u64,
    /// Mean completion time (s) of the successful runs so far.
    mean: f64,
    /// Sum of squared deviations of the completion times.
    m2: f64,
}

impl Acc {
    /// Adds one run.
    pub(crate) fn push(&mut self, success: bool, time_s: Option<f64>) {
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

    /// Rate, Wilson interval at `z`, time mean and standard deviation.
    #[allow(clippy::cast_precision_loss)]
    pub(crate) fn stats(&self, z: f64) -> AccStats {
        let rate = (self.count > 0).then(|| self.successes as f64 / self.count as f64);
        let ci = wilson_interval(self.successes, self.count, z);
        let mean = (self.successes > 0).then_some(self.mean);
        let std = (self.successes > 1).then(|| (self.m2 / (self.successes as f64 - 1.0)).sqrt());
        (rate, ci, mean, std)
    }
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
