//! Chunked Parquet storage of a sweep's rows.
//!
//! One row per sample, columns `index` (u64), `p_a`, `eps_s` (f64), `seed`
//! (u64, the master seed), `success` (bool), `completion_time_s` (f64,
//! null on failure), `failure_reason` (utf8, null on success),
//! `end_time_s` (f64), `waypoints_reached` (u32), `min_altitude_ft`,
//! `link_off_fraction` (f64). Each file's key-value metadata holds
//! `rpas.sweep_id` and `rpas.chunk`, so a file cannot be merged into the
//! wrong sweep or under the wrong name.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::error::SweepError;
use crate::manifest::{Manifest, tmp_path};
use crate::{FailureKind, SampleResult, SampleSpec};

/// The sub-directory of a sweep directory holding the chunk files.
pub const CHUNKS_DIR: &str = "chunks";

const KEY_SWEEP_ID: &str = "rpas.sweep_id";
const KEY_CHUNK: &str = "rpas.chunk";

/// One sample and its outcome: one row of a chunk file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleRow {
    /// The sample.
    pub spec: SampleSpec,
    /// Its outcome.
    pub result: SampleResult,
}

/// The file name of chunk `chunk`: `chunk-NNNNNNNN.parquet`.
#[must_use]
pub fn chunk_file_name(chunk: u64) -> String {
    format!("chunk-{chunk:08}.parquet")
}

/// The chunk index of a file named by [`chunk_file_name`].
pub(crate) fn parse_chunk_name(name: &str) -> Option<u64> {
    name.strip_prefix("chunk-")?
        .strip_suffix(".parquet")?
        .parse()
        .ok()
}

fn schema() -> Arc<Schema> {
    Arc::new(Schema::new(vec![
        Field::new("index", DataType::UInt64, false),
        Field::new("p_a", DataType::Float64, false),
        Field::new("eps_s", DataType::Float64, false),
        Field::new("seed", DataType::UInt64, false),
        Field::new("success", DataType::Boolean, false),
        Field::new("completion_time_s", DataType::Float64, true),
        Field::new("failure_reason", DataType::Utf8, true),
        Field::new("end_time_s", DataType::Float64, false),
        Field::new("waypoints_reached", DataType::UInt32, false),
        Field::new("min_altitude_ft", DataType::Float64, false),
        Field::new("link_off_fraction", DataType::Float64, false),
    ]))
}

/// Writes `rows` as chunk `chunk` of sweep `sweep_id` to `path`,
/// atomically: the file is written and synced as a hidden temporary file in
/// the same directory, then renamed onto `path`. A reader (or a resume)
/// never sees a partial chunk.
///
/// # Errors
/// [`SweepError::Io`] or [`SweepError::Parquet`] naming the file.
pub fn write_chunk_atomic(
    path: &Path,
    rows: &[SampleRow],
    sweep_id: &str,
    chunk: u64,
) -> Result<(), SweepError> {
    let tmp = tmp_path(path);
    let batch = to_batch(rows).map_err(SweepError::parquet(path))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!("mission-mc {}", env!("CARGO_PKG_VERSION")))
        .set_key_value_metadata(Some(vec![
            KeyValue::new(KEY_SWEEP_ID.to_string(), sweep_id.to_string()),
            KeyValue::new(KEY_CHUNK.to_string(), chunk.to_string()),
        ]))
        .build();
    let file = File::create(&tmp).map_err(SweepError::io(&tmp))?;
    let mut writer = ArrowWriter::try_new(file, batch.schema(), Some(props))
        .map_err(SweepError::parquet(&tmp))?;
    writer.write(&batch).map_err(SweepError::parquet(&tmp))?;
    let file = writer.into_inner().map_err(SweepError::parquet(&tmp))?;
    file.sync_all().map_err(SweepError::io(&tmp))?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(SweepError::io(path))
}

/// The rows as one Arrow record batch, with the columns of the chunk files
/// (`index`, `p_a`, `eps_s`, `seed`, `success`, `completion_time_s`,
/// `failure_reason`, `end_time_s`, `waypoints_reached`, `min_altitude_ft`,
/// `link_off_fraction`).
///
/// # Errors
/// An Arrow error if the columns do not fit the schema (they always do).
pub fn rows_batch(rows: &[SampleRow]) -> Result<RecordBatch, arrow_schema::ArrowError> {
    to_batch(rows)
}

fn to_batch(rows: &[SampleRow]) -> Result<RecordBatch, arrow_schema::ArrowError> {
    let col_u64 = |f: &dyn Fn(&SampleRow) -> u64| -> ArrayRef {
        Arc::new(UInt64Array::from_iter_values(rows.iter().map(f)))
    };
    let col_f64 = |f: &dyn Fn(&SampleRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(f)))
    };
    let columns: Vec<ArrayRef> = vec![
        col_u64(&|r| r.spec.index),
        col_f64(&|r| r.spec.p_a),
        col_f64(&|r| r.spec.eps_s),
        col_u64(&|r| r.spec.master_seed),
        Arc::new(BooleanArray::from_iter(
            rows.iter().map(|r| Some(r.result.success)),
        )),
        Arc::new(Float64Array::from_iter(
            rows.iter().map(|r| r.result.completion_time_s),
        )),
        Arc::new(StringArray::from_iter(
            rows.iter()
                .map(|r| r.result.failure_reason.map(FailureKind::as_str)),
        )),
        col_f64(&|r| r.result.end_time_s),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| r.result.waypoints_reached),
        )),
        col_f64(&|r| r.result.min_altitude_ft),
        col_f64(&|r| r.result.link_off_fraction),
    ];
    RecordBatch::try_new(schema(), columns)
}

/// The `(sweep_id, chunk)` stored in a chunk file's metadata (reads only
/// the footer).
pub(crate) fn read_chunk_meta(path: &Path) -> Result<(String, u64), SweepError> {
    let file = File::open(path).map_err(SweepError::io(path))?;
    let builder =
        ParquetRecordBatchReaderBuilder::try_new(file).map_err(SweepError::parquet(path))?;
    let kv = builder.metadata().file_metadata().key_value_metadata();
    let get = |key: &str| {
        kv.and_then(|kv| kv.iter().find(|e| e.key == key))
            .and_then(|e| e.value.clone())
    };
    let bad = |reason: &str| SweepError::BadChunk {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    };
    let id = get(KEY_SWEEP_ID).ok_or_else(|| bad("no rpas.sweep_id metadata"))?;
    let chunk = get(KEY_CHUNK)
        .and_then(|c| c.parse().ok())
        .ok_or_else(|| bad("no rpas.chunk metadata"))?;
    Ok((id, chunk))
}

/// Reads every row of one chunk file.
///
/// # Errors
/// [`SweepError::Io`], [`SweepError::Parquet`], or [`SweepError::BadChunk`]
/// for a missing column or an unknown failure reason.
pub fn read_chunk(path: &Path) -> Result<Vec<SampleRow>, SweepError> {
    let file = File::open(path).map_err(SweepError::io(path))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.build())
        .map_err(SweepError::parquet(path))?;
    let mut rows = Vec::new();
    for batch in reader {
        let batch = batch.map_err(SweepError::parquet(path))?;
        append_rows(path, &batch, &mut rows)?;
    }
    Ok(rows)
}

fn column<'a, T: Array + 'static>(
    path: &Path,
    batch: &'a RecordBatch,
    name: &str,
) -> Result<&'a T, SweepError> {
    batch
        .column_by_name(name)
        .and_then(|c| c.as_any().downcast_ref::<T>())
        .ok_or_else(|| SweepError::BadChunk {
            path: path.to_path_buf(),
            reason: format!("column {name} is missing or has the wrong type"),
        })
}

fn append_rows(
    path: &Path,
    batch: &RecordBatch,
    rows: &mut Vec<SampleRow>,
) -> Result<(), SweepError> {
    let index = column::<UInt64Array>(path, batch, "index")?;
    let p_a = column::<Float64Array>(path, batch, "p_a")?;
    let eps = column::<Float64Array>(path, batch, "eps_s")?;
    let seed = column::<UInt64Array>(path, batch, "seed")?;
    let success = column::<BooleanArray>(path, batch, "success")?;
    let time = column::<Float64Array>(path, batch, "completion_time_s")?;
    let reason = column::<StringArray>(path, batch, "failure_reason")?;
    let end = column::<Float64Array>(path, batch, "end_time_s")?;
    let wps = column::<UInt32Array>(path, batch, "waypoints_reached")?;
    let alt = column::<Float64Array>(path, batch, "min_altitude_ft")?;
    let off = column::<Float64Array>(path, batch, "link_off_fraction")?;
    for k in 0..batch.num_rows() {
        let failure_reason = if reason.is_null(k) {
            None
        } else {
            let name = reason.value(k);
            Some(
                FailureKind::from_name(name).ok_or_else(|| SweepError::BadChunk {
                    path: path.to_path_buf(),
                    reason: format!("unknown failure_reason {name:?}"),
                })?,
            )
        };
        rows.push(SampleRow {
            spec: SampleSpec {
                index: index.value(k),
                p_a: p_a.value(k),
                eps_s: eps.value(k),
                master_seed: seed.value(k),
            },
            result: SampleResult {
                success: success.value(k),
                completion_time_s: (!time.is_null(k)).then(|| time.value(k)),
                failure_reason,
                end_time_s: end.value(k),
                waypoints_reached: wps.value(k),
                min_altitude_ft: alt.value(k),
                link_off_fraction: off.value(k),
            },
        });
    }
    Ok(())
}

/// The chunk files present in `dir/chunks`, as `(chunk, path)` sorted by
/// chunk. Temporary files and other names are ignored.
pub(crate) fn list_chunks(dir: &Path) -> Result<Vec<(u64, PathBuf)>, SweepError> {
    let chunks_dir = dir.join(CHUNKS_DIR);
    let mut out = Vec::new();
    let entries = match std::fs::read_dir(&chunks_dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => {
            return Err(SweepError::Io {
                path: chunks_dir,
                source: e,
            });
        }
    };
    for entry in entries {
        let entry = entry.map_err(SweepError::io(&chunks_dir))?;
        if let Some(c) = entry.file_name().to_str().and_then(parse_chunk_name) {
            out.push((c, entry.path()));
        }
    }
    out.sort_unstable_by_key(|(c, _)| *c);
    Ok(out)
}

/// The expected sample range of chunk `chunk`.
pub(crate) fn chunk_range(chunk: u64, chunk_size: u64, samples: u64) -> std::ops::Range<u64> {
    let start = chunk.saturating_mul(chunk_size).min(samples);
    start..start.saturating_add(chunk_size).min(samples)
}

/// Reads a complete sweep directory: its manifest and every row, sorted by
/// sample index.
///
/// # Errors
/// [`SweepError::MissingChunk`] if the sweep (all its shards) is not
/// complete; [`SweepError::BadChunk`] for a chunk of another sweep or with
/// the wrong rows; I/O and Parquet errors naming the file.
pub fn read_sweep(dir: &Path) -> Result<(Manifest, Vec<SampleRow>), SweepError> {
    let (manifest, rows, missing) = read_sweep_inner(dir)?;
    if let Some(&chunk) = missing.first() {
        return Err(SweepError::MissingChunk {
            dir: dir.to_path_buf(),
            chunk,
        });
    }
    Ok((manifest, rows))
}

/// The manifest and the stored row of sample `index` of the sweep (or
/// shard) in `dir`, read from the one chunk that holds it.
///
/// # Errors
/// [`SweepError::OutOfRange`] naming `sample` for an index outside the
/// sweep; [`SweepError::MissingChunk`] if this directory does not hold its
/// chunk (another shard, or not yet run); I/O and Parquet errors naming the
/// file.
pub fn read_row(dir: &Path, index: u64) -> Result<(Manifest, SampleRow), SweepError> {
    let manifest = Manifest::read(dir)?;
    let fp = &manifest.fingerprint;
    if index >= fp.samples {
        return Err(SweepError::OutOfRange {
            field: "sample",
            value: index.to_string(),
            allowed: "below the sweep's number of samples",
        });
    }
    let chunk = index / fp.chunk_size.max(1);
    let path = dir.join(CHUNKS_DIR).join(chunk_file_name(chunk));
    if !path.exists() {
        return Err(SweepError::MissingChunk {
            dir: dir.to_path_buf(),
            chunk,
        });
    }
    let row = read_chunk(&path)?
        .into_iter()
        .find(|r| r.spec.index == index)
        .ok_or_else(|| SweepError::BadChunk {
            path: path.clone(),
            reason: format!("holds no row for sample {index}"),
        })?;
    Ok((manifest, row))
}

/// Like [`read_sweep`] for an interrupted or single-shard sweep: returns the
/// rows of the chunks present and the list of missing chunks.
///
/// # Errors
/// As [`read_sweep`], except for missing chunks.
pub fn read_sweep_partial(dir: &Path) -> Result<(Manifest, Vec<SampleRow>, Vec<u64>), SweepError> {
    read_sweep_inner(dir)
}

fn read_sweep_inner(dir: &Path) -> Result<(Manifest, Vec<SampleRow>, Vec<u64>), SweepError> {
    let manifest = Manifest::read(dir)?;
    let fp = &manifest.fingerprint;
    let present = list_chunks(dir)?;
    let mut rows = Vec::new();
    let mut missing = Vec::new();
    let mut it = present.iter().peekable();
    for chunk in 0..fp.chunks() {
        match it.peek() {
            Some((c, path)) if *c == chunk => {
                let chunk_rows = read_checked_chunk(path, &manifest.sweep_id, chunk, fp)?;
                rows.extend(chunk_rows);
                it.next();
            }
            _ => missing.push(chunk),
        }
    }
    if let Some((c, path)) = it.next() {
        return Err(SweepError::BadChunk {
            path: path.clone(),
            reason: format!("chunk {c} is beyond the sweep's {} chunks", fp.chunks()),
        });
    }
    Ok((manifest, rows, missing))
}

fn read_checked_chunk(
    path: &Path,
    sweep_id: &str,
    chunk: u64,
    fp: &super::SweepFingerprint,
) -> Result<Vec<SampleRow>, SweepError> {
    let (id, c) = read_chunk_meta(path)?;
    let bad = |reason: String| SweepError::BadChunk {
        path: path.to_path_buf(),
        reason,
    };
    if id != sweep_id {
        return Err(bad(format!("belongs to sweep {id}, not {sweep_id}")));
    }
    if c != chunk {
        return Err(bad(format!("holds chunk {c}, not {chunk}")));
    }
    let rows = read_chunk(path)?;
    let range = chunk_range(chunk, fp.chunk_size, fp.samples);
    let ok = rows.len() as u64 == range.end - range.start
        && rows
            .iter()
            .zip(range.clone())
            .all(|(r, i)| r.spec.index == i);
    if !ok {
        return Err(bad(format!(
            "does not hold samples {}..{} in order",
            range.start, range.end
        )));
    }
    Ok(rows)
}
