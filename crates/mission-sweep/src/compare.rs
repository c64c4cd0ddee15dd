//! Row-for-row comparison of two complete sweeps: did a cluster's merged
//! shards reproduce a single-process sweep bit for bit?

use std::path::Path;

use crate::error::SweepError;
use crate::manifest::first_difference;
use crate::store::{SampleRow, read_sweep};

/// The first field at which two rows of the same position differ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowDifference {
    /// Position of the row (its sample index in a complete sweep).
    pub row: u64,
    /// The column (`p_a`, `completion_time_s`, ...).
    pub field: &'static str,
    /// Its value in the left sweep (floats with every digit).
    pub left: String,
    /// Its value in the right sweep.
    pub right: String,
}

/// What [`compare_sweeps`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepComparison {
    /// Rows of the left sweep.
    pub left_rows: u64,
    /// Rows of the right sweep.
    pub right_rows: u64,
    /// Rows compared (the shorter sweep's).
    pub rows_compared: u64,
    /// The first differing row and field, if any.
    pub first_difference: Option<RowDifference>,
    /// The first field at which the sweeps' fingerprints differ, with both
    /// values, if any (a different chunk size changes the fingerprint, not
    /// the rows).
    pub fingerprint_difference: Option<(String, String, String)>,
}

impl SweepComparison {
    /// Whether both sweeps hold the same rows, every field bit for bit.
    #[must_use]
    pub fn identical(&self) -> bool {
        self.left_rows == self.right_rows && self.first_difference.is_none()
    }
}

/// Reads the complete sweeps in `left` and `right` and compares them row for
/// row, in sample order, every column bit for bit (floats by their bits).
///
/// # Errors
/// As [`read_sweep`]: an incomplete sweep, a bad chunk, I/O and Parquet
/// errors naming the file.
pub fn compare_sweeps(left: &Path, right: &Path) -> Result<SweepComparison, SweepError> {
    let (left_manifest, left_rows) = read_sweep(left)?;
    let (right_manifest, right_rows) = read_sweep(right)?;
    let fingerprint_difference = first_difference(
        &serde_json::to_value(&left_manifest.fingerprint).unwrap_or_default(),
        &serde_json::to_value(&right_manifest.fingerprint).unwrap_or_default(),
        "",
    );
    let first_difference =
        left_rows
            .iter()
            .zip(&right_rows)
            .zip(0u64..)
            .find_map(|((a, b), row)| {
                row_difference(a, b).map(|(field, left, right)| RowDifference {
                    row,
                    field,
                    left,
                    right,
                })
            });
    Ok(SweepComparison {
        left_rows: left_rows.len() as u64,
        right_rows: right_rows.len() as u64,
        rows_compared: left_rows.len().min(right_rows.len()) as u64,
        first_difference,
        fingerprint_difference,
    })
}

/// The first column at which `a` and `b` differ, with both values.
fn row_difference(a: &SampleRow, b: &SampleRow) -> Option<(&'static str, String, String)> {
    let exact = |field, x: String, y: String| (x != y).then_some((field, x, y));
    let float = |field, x: f64, y: f64| {
        (x.to_bits() != y.to_bits()).then(|| (field, format!("{x:?}"), format!("{y:?}")))
    };
    let (s, t) = (&a.spec, &b.spec);
    let (r, q) = (&a.result, &b.result);
    exact("index", s.index.to_string(), t.index.to_string())
        .or_else(|| float("p_a", s.p_a, t.p_a))
        .or_else(|| float("eps_s", s.eps_s, t.eps_s))
        .or_else(|| exact("seed", s.master_seed.to_string(), t.master_seed.to_string()))
        .or_else(|| exact("success", r.success.to_string(), q.success.to_string()))
        .or_else(|| {
            let bits = |v: Option<f64>| v.map(f64::to_bits);
            (bits(r.completion_time_s) != bits(q.completion_time_s)).then(|| {
                (
                    "completion_time_s",
                    format!("{:?}", r.completion_time_s),
                    format!("{:?}", q.completion_time_s),
                )
            })
        })
        .or_else(|| {
            let name = |k: Option<super::FailureKind>| k.map_or("null", super::FailureKind::as_str);
            exact(
                "failure_reason",
                name(r.failure_reason).to_string(),
                name(q.failure_reason).to_string(),
            )
        })
        .or_else(|| float("end_time_s", r.end_time_s, q.end_time_s))
        .or_else(|| {
            exact(
                "waypoints_reached",
                r.waypoints_reached.to_string(),
                q.waypoints_reached.to_string(),
            )
        })
        .or_else(|| float("min_altitude_ft", r.min_altitude_ft, q.min_altitude_ft))
        .or_else(|| {
            float(
                "link_off_fraction",
                r.link_off_fraction,
                q.link_off_fraction,
            )
        })
}
