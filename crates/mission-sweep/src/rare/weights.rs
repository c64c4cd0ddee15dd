//! The final stage's rows with their importance weights:
//! `DIR/weights.parquet`.

use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt32Array};
use arrow_schema::{ArrowError, DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use super::TraceWeight;
use crate::manifest::write_atomic;
use crate::{SampleRow, SweepError, rows_batch};

/// One flight of an estimate: the sweep's row and its trace's weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightedRow {
    /// The sweep's row.
    pub row: SampleRow,
    /// `ln L` and the trace statistics.
    pub weight: TraceWeight,
}

/// The rows as one Arrow record batch: the sweep's columns
/// ([`crate::rows_batch`]) and `log_weight` (`ln L`), `n10`, `n01` (the
/// trace's on-to-off and off-to-on switches) and `t_on_s`, `t_off_s` (s),
/// up to the flight's end (or the forced first outage, if later).
///
/// # Errors
/// An Arrow error if the columns do not fit the schema (they always do).
pub fn weights_batch(rows: &[WeightedRow]) -> Result<RecordBatch, ArrowError> {
    let plain: Vec<SampleRow> = rows.iter().map(|r| r.row).collect();
    let base = rows_batch(&plain)?;
    let mut fields: Vec<Field> = base
        .schema()
        .fields()
        .iter()
        .map(|f| f.as_ref().clone())
        .collect();
    let mut columns: Vec<ArrayRef> = base.columns().to_vec();
    let f64s = |f: &dyn Fn(&TraceWeight) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(
            rows.iter().map(|r| f(&r.weight)),
        ))
    };
    let u32s = |f: &dyn Fn(&TraceWeight) -> u32| -> ArrayRef {
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| f(&r.weight)),
        ))
    };
    for (name, column) in [
        ("log_weight", f64s(&|w| w.log_weight)),
        ("n10", u32s(&|w| w.stats.n10)),
        ("n01", u32s(&|w| w.stats.n01)),
        ("t_on_s", f64s(&|w| w.stats.t_on_s)),
        ("t_off_s", f64s(&|w| w.stats.t_off_s)),
    ] {
        fields.push(Field::new(name, column.data_type().clone(), false));
        columns.push(column);
    }
    debug_assert!(matches!(
        fields[fields.len() - 5].data_type(),
        DataType::Float64
    ));
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)
}

/// Writes `rows` to the Parquet file `path`, atomically.
///
/// # Errors
/// [`SweepError::Io`] or [`SweepError::Parquet`] naming the file.
pub fn write_weights(path: &Path, rows: &[WeightedRow]) -> Result<(), SweepError> {
    let batch = weights_batch(rows).map_err(SweepError::parquet(path))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!("mission-sweep {}", env!("CARGO_PKG_VERSION")))
        .build();
    let mut bytes = Vec::new();
    let mut writer = ArrowWriter::try_new(&mut bytes, batch.schema(), Some(props))
        .map_err(SweepError::parquet(path))?;
    writer.write(&batch).map_err(SweepError::parquet(path))?;
    writer.close().map_err(SweepError::parquet(path))?;
    write_atomic(path, &bytes)
}
