//! The envelope report of a sweep, as JSON and CSV files.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{
    CommRow, EnvelopeError, EnvelopeSettings, Histogram2d, LatencyLimitRow, communicability_table,
    histogram, max_tolerable_latency, wilson_interval,
};
use crate::sweep::{Manifest, SampleRow};

/// Every envelope of one sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeReport {
    /// `true` when the sweep's runner is a test double: then nothing here
    /// is a simulation result.
    pub test_double: bool,
    /// The sweep's identity.
    pub sweep_id: String,
    /// The mission.
    pub mission: String,
    /// The runner's settings, from the manifest.
    pub runner: serde_json::Value,
    /// Runs.
    pub runs: u64,
    /// Successful runs.
    pub successes: u64,
    /// Overall success rate.
    pub success_rate: f64,
    /// Its Wilson interval `(lo, hi)`.
    pub success_rate_ci: (f64, f64),
    /// Sweep wall-clock time (s), from the manifest.
    pub sweep_elapsed_s: f64,
    /// Sweep throughput (samples/s), from the manifest.
    pub sweep_samples_per_s: f64,
    /// `tau_msg` (s) of the communicability analysis.
    pub tau_msg_s: f64,
    /// The availability range of the histograms.
    pub pa_range: (f64, f64),
    /// The latency range (s) of the histograms.
    pub eps_range_s: (f64, f64),
    /// One histogram per resolution.
    pub histograms: Vec<Histogram2d>,
    /// The communicability table.
    pub communicability: Vec<CommRow>,
    /// The maximum tolerable latency per availability band and level.
    pub latency_limits: Vec<LatencyLimitRow>,
    /// The settings used.
    pub settings: EnvelopeSettings,
}

/// Computes every envelope of the sweep `rows` described by `manifest`.
///
/// # Errors
/// [`EnvelopeError`] for invalid settings.
pub fn build_report(
    manifest: &Manifest,
    rows: &[SampleRow],
    settings: &EnvelopeSettings,
) -> Result<EnvelopeReport, EnvelopeError> {
    settings.validate()?;
    let (pa_range, eps_range_s) = manifest.fingerprint.design.extent();
    let histograms = settings
        .resolutions
        .iter()
        .map(|&n| histogram(rows, pa_range, eps_range_s, n, n, settings.z))
        .collect();
    let coarse = histogram(
        rows,
        pa_range,
        eps_range_s,
        settings.latency_pa_bins,
        settings.latency_eps_bins,
        settings.z,
    );
    let runs = rows.len() as u64;
    let successes = rows.iter().filter(|r| r.result.success).count() as u64;
    #[allow(clippy::cast_precision_loss)]
    let success_rate = if runs > 0 {
        successes as f64 / runs as f64
    } else {
        0.0
    };
    let runner = manifest.fingerprint.runner.clone();
    Ok(EnvelopeReport {
        test_double: runner
            .get("test_double")
            .and_then(serde_json::Value::as_bool)
            .unwrap_or(false),
        sweep_id: manifest.sweep_id.clone(),
        mission: manifest.fingerprint.mission.clone(),
        runner,
        runs,
        successes,
        success_rate,
        success_rate_ci: wilson_interval(successes, runs, settings.z).unwrap_or((0.0, 1.0)),
        sweep_elapsed_s: manifest.timing.elapsed_s,
        sweep_samples_per_s: manifest.timing.samples_per_s,
        tau_msg_s: settings.tau_msg_s()?,
        pa_range,
        eps_range_s,
        histograms,
        communicability: communicability_table(rows, settings)?,
        latency_limits: max_tolerable_latency(&coarse, &settings.levels),
        settings: settings.clone(),
    })
}

/// Writes `report` into `dir`: `envelope.json` (everything),
/// `success-NxN.csv` per histogram, `communicability.csv` and
/// `max-latency.csv`. Returns the paths written.
///
/// # Errors
/// [`EnvelopeError::Write`] naming the file.
pub fn write_report(dir: &Path, report: &EnvelopeReport) -> Result<Vec<PathBuf>, EnvelopeError> {
    let werr = |path: &Path| {
        let path = path.to_path_buf();
        move |e: &dyn std::fmt::Display| EnvelopeError::Write {
            path,
            message: e.to_string(),
        }
    };
    std::fs::create_dir_all(dir).map_err(|e| werr(dir)(&e))?;
    let mut written = Vec::new();
    let json_path = dir.join("envelope.json");
    let text = serde_json::to_string_pretty(report).map_err(|e| werr(&json_path)(&e))?;
    std::fs::write(&json_path, text).map_err(|e| werr(&json_path)(&e))?;
    written.push(json_path);
    for h in &report.histograms {
        let path = dir.join(format!("success-{}x{}.csv", h.n_eps, h.n_pa));
        write_csv(&path, &h.bins).map_err(|e| werr(&path)(&e))?;
        written.push(path);
    }
    let path = dir.join("communicability.csv");
    write_csv(&path, &report.communicability).map_err(|e| werr(&path)(&e))?;
    written.push(path);
    let path = dir.join("max-latency.csv");
    write_csv(&path, &report.latency_limits).map_err(|e| werr(&path)(&e))?;
    written.push(path);
    Ok(written)
}

fn write_csv<T: Serialize>(path: &Path, rows: &[T]) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_path(path)?;
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}
