//! Trajectory files of `rpas fly`: the column names shared by the CSV and
//! the Parquet outputs, the choice of format by extension, and the Parquet
//! writer (written and synced as a hidden temporary file, then renamed, as
//! the sweep's chunks are).

use std::fs::File;
use std::path::Path;

use anyhow::{Context, Result, bail};
use mission_sim::Trajectory;
use mission_sweep::flight::trajectory_batch;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

/// The columns of a trajectory file (the library's).
pub(crate) use mission_sweep::flight::TRAJECTORY_COLUMNS as COLUMNS;

/// A trajectory file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TrajectoryFormat {
    /// Comma-separated text with a header line.
    Csv,
    /// Apache Parquet (Snappy), one row group.
    Parquet,
}

impl TrajectoryFormat {
    /// The format of `path` by its extension (`.csv` or `.parquet`, any
    /// case); an error naming `--trajectory` otherwise.
    pub(crate) fn of(path: &str) -> Result<Self> {
        let ext = Path::new(path)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("csv") => Ok(Self::Csv),
            Some("parquet") => Ok(Self::Parquet),
            _ => bail!("--trajectory must name a .csv or .parquet file, got {path:?}"),
        }
    }
}

/// The hidden temporary file next to `path`: `.NAME.tmp`.
fn tmp_path(path: &Path) -> std::path::PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Writes `traj` to the Parquet file `path` atomically (temporary file,
/// sync, rename).
pub(crate) fn write_parquet(path: &str, traj: &Trajectory) -> Result<()> {
    let path = Path::new(path);
    let tmp = tmp_path(path);
    let batch = trajectory_batch(traj).context("--trajectory: cannot build the Parquet columns")?;
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!("mission-mc {}", env!("CARGO_PKG_VERSION")))
        .build();
    let file = File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let mut writer = ArrowWriter::try_new(file, batch.schema(), Some(props))
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    writer
        .write(&batch)
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    let file = writer
        .into_inner()
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    file.sync_all()
        .with_context(|| format!("cannot sync {}", tmp.display()))?;
    drop(file);
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
}
