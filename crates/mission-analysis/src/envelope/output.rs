//! The envelope report of a sweep, as JSON and CSV files.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{
    CommRow, EnvelopeError, EnvelopeSettings, GridCell, Histogram2d, LatencyLimitRow, LinkSummary,
    SkippedResolution, grid_cells, grid_latency_limits, histogram, link_summary,
    max_tolerable_latency, supported_communicability, supported_resolutions, wilson_interval,
};
use crate::surface::{
    Calibration, SuccessSurface, SurfaceLimit, SurfacePoint, fit_surface, observations,
};
use mission_sweep::{Design, Manifest, SampleRow};

/// Availabilities at which the surface's maximum tolerable latency is
/// reported (over the design's range).
const SURFACE_LIMIT_PA_POINTS: usize = 201;

/// Latencies the surface's maximum tolerable latency is searched on.
const SURFACE_LIMIT_EPS_POINTS: usize = 201;

/// Points per axis of `surface.csv`.
const SURFACE_CSV_POINTS: usize = 51;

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
    /// The link flown when it is not the paper's, with a replayed log's
    /// RCP metrics and outage lengths (continuity over `tau_msg_s`).
    pub link: Option<LinkSummary>,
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
    /// One histogram per resolution the sweep supports (none for a grid
    /// design: see `cells`).
    pub histograms: Vec<Histogram2d>,
    /// The requested resolutions left out because their bins would expect
    /// fewer than [`EnvelopeSettings::min_bin_count`] runs.
    pub resolutions_skipped: Vec<SkippedResolution>,
    /// The cells of a grid design (empty for the uniform design).
    pub cells: Vec<GridCell>,
    /// The communicability table.
    pub communicability: Vec<CommRow>,
    /// Its `P_comm` bin width: [`EnvelopeSettings::comm_bin_width`], widened
    /// until a point holds on average
    /// [`EnvelopeSettings::min_bin_count`] runs.
    pub communicability_bin_width: f64,
    /// The maximum tolerable latency per availability band (a grid's
    /// availability) and level.
    pub latency_limits: Vec<LatencyLimitRow>,
    /// The fitted success surface, if fitted.
    pub surface: Option<SuccessSurface>,
    /// Why no surface was fitted (too few runs, one outcome only, ...).
    pub surface_error: Option<String>,
    /// The surface's maximum tolerable latency at 201 availabilities over
    /// the design's range and each level.
    pub surface_limits: Vec<SurfaceLimit>,
    /// The surface against the coarsest histogram's Wilson intervals.
    pub calibration: Option<Calibration>,
    /// The settings used.
    pub settings: EnvelopeSettings,
}

/// The histograms, skipped resolutions, grid cells and latency limits of
/// the rows: per cell for a grid design, per supported resolution
/// otherwise.
type Binned = (
    Vec<Histogram2d>,
    Vec<SkippedResolution>,
    Vec<GridCell>,
    Vec<LatencyLimitRow>,
);

/// See [`Binned`].
fn binned(manifest: &Manifest, rows: &[SampleRow], settings: &EnvelopeSettings) -> Binned {
    let (pa_range, eps_range_s) = manifest.fingerprint.design.extent();
    if let Design::Grid(grid) = &manifest.fingerprint.design {
        let cells = grid_cells(rows, grid, settings.z);
        let limits = grid_latency_limits(&cells, &settings.levels);
        return (Vec::new(), Vec::new(), cells, limits);
    }
    let (kept, skipped) = supported_resolutions(
        &settings.resolutions,
        rows.len() as u64,
        settings.min_bin_count,
    );
    let histograms = kept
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
    let limits = max_tolerable_latency(&coarse, &settings.levels);
    (histograms, skipped, Vec::new(), limits)
}

/// The surface, why it is missing, its latency limits and its calibration
/// against `coarsest` (if any).
type Fitted = (
    Option<SuccessSurface>,
    Option<String>,
    Vec<SurfaceLimit>,
    Option<Calibration>,
);

/// See [`Fitted`].
fn fitted(
    manifest: &Manifest,
    rows: &[SampleRow],
    settings: &EnvelopeSettings,
    coarsest: Option<&Histogram2d>,
) -> Fitted {
    let Some(s) = &settings.surface else {
        return (None, None, Vec::new(), None);
    };
    let obs = observations(rows);
    match fit_surface(&obs, manifest.fingerprint.design.extent(), s) {
        Ok(surface) => {
            let limits = surface.latency_limits(
                &settings.levels,
                SURFACE_LIMIT_PA_POINTS,
                SURFACE_LIMIT_EPS_POINTS,
            );
            let calibration = coarsest.map(|h| surface.calibration(&obs, h));
            (Some(surface), None, limits, calibration)
        }
        Err(e) => (None, Some(e.to_string()), Vec::new(), None),
    }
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
    let (histograms, resolutions_skipped, cells, latency_limits) = binned(manifest, rows, settings);
    let (surface, surface_error, surface_limits, calibration) =
        fitted(manifest, rows, settings, histograms.first());
    let (communicability_bin_width, communicability) = supported_communicability(rows, settings)?;
    let runs = rows.len() as u64;
    let successes = rows.iter().filter(|r| r.result.success).count() as u64;
    #[allow(clippy::cast_precision_loss)]
    let success_rate = if runs > 0 {
        successes as f64 / runs as f64
    } else {
        0.0
    };
    let runner = manifest.fingerprint.runner.clone();
    let tau_msg_s = settings.tau_msg_s()?;
    let link = link_summary(&runner, tau_msg_s).map_err(EnvelopeError::Link)?;
    Ok(EnvelopeReport {
        test_double: runner
            .get("test_double")
            .and_then(serde_json::Value::as_bool)
            .unwrap_or(false),
        sweep_id: manifest.sweep_id.clone(),
        mission: manifest.fingerprint.mission.clone(),
        runner,
        link,
        runs,
        successes,
        success_rate,
        success_rate_ci: wilson_interval(successes, runs, settings.z).unwrap_or((0.0, 1.0)),
        sweep_elapsed_s: manifest.timing.elapsed_s,
        sweep_samples_per_s: manifest.timing.samples_per_s,
        tau_msg_s,
        pa_range,
        eps_range_s,
        histograms,
        resolutions_skipped,
        cells,
        communicability,
        communicability_bin_width,
        latency_limits,
        surface,
        surface_error,
        surface_limits,
        calibration,
        settings: settings.clone(),
    })
}

/// Writes `report` into `dir`: `envelope.json` (everything),
/// `success-NxN.csv` per histogram, `cells.csv` for a grid design,
/// `communicability.csv`, `max-latency.csv` and, with a surface,
/// `surface.csv` (the surface and its band on a 51 x 51 grid) and
/// `max-latency-surface.csv`, and for a replayed link `link-outages.csv`
/// (every outage, s, sorted). Returns the paths written.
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
    let mut csv = |name: String, write: &dyn Fn(&Path) -> Result<(), csv::Error>| {
        let path = dir.join(name);
        write(&path).map_err(|e| werr(&path)(&e))?;
        written.push(path);
        Ok::<(), EnvelopeError>(())
    };
    for h in &report.histograms {
        csv(format!("success-{}x{}.csv", h.n_eps, h.n_pa), &|p| {
            write_csv(p, &h.bins)
        })?;
    }
    if !report.cells.is_empty() {
        csv("cells.csv".into(), &|p| write_csv(p, &report.cells))?;
    }
    csv("communicability.csv".into(), &|p| {
        write_csv(p, &report.communicability)
    })?;
    csv("max-latency.csv".into(), &|p| {
        write_csv(p, &report.latency_limits)
    })?;
    if let Some(s) = &report.surface {
        let grid: Vec<SurfacePoint> = s.grid(SURFACE_CSV_POINTS, SURFACE_CSV_POINTS);
        csv("surface.csv".into(), &|p| write_csv(p, &grid))?;
        csv("max-latency-surface.csv".into(), &|p| {
            write_csv(p, &report.surface_limits)
        })?;
    }
    if let Some(m) = report.link.as_ref().and_then(|l| l.measured.as_ref()) {
        #[derive(Serialize)]
        struct Outage {
            outage_s: f64,
        }
        let rows: Vec<Outage> = m
            .outage_durations_s
            .iter()
            .map(|&outage_s| Outage { outage_s })
            .collect();
        csv("link-outages.csv".into(), &|p| write_csv(p, &rows))?;
    }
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
