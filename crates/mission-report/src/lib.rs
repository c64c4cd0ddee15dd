//! Figures and the HTML report of a C2-link Monte Carlo sweep: the top
//! layer, over `mission-sweep` (the runs) and `mission-analysis` (their
//! envelopes and fitted surface). The only crate of the workspace that
//! depends on a plotting library.
//!
//! - [`plot`]: heatmaps with contours, the fitted surface, the cells of a
//!   grid design, communicability and latency-limit plots, trajectory,
//!   flight and delay-margin figures (PNG and SVG, the DejaVu font
//!   embedded).
//! - The report: a sweep's envelopes written with their figures
//!   ([`envelope_dir`], [`envelope_figures`]: the maps the sample count
//!   supports with sparse bins crossed out and an interval-width
//!   companion, the fitted success surface with its band, a grid design's
//!   cells, the communicability plot with Wilson bands, the maximum
//!   tolerable latency with its bounds), the difference maps of two
//!   configurations flown on the same samples ([`difference_figures`]),
//!   example trajectories and the latency-blockage strip
//!   ([`trajectory_figures`]), and the `index.html` that puts them side by
//!   side with short tables and a paragraph on how to read them
//!   ([`index_html`]).
//!
//! Running the sweeps (with progress bars, resumable) is the caller's: the
//! `rpas report` program runs them with [`mission_sweep::run_sweep`], then
//! calls these.
//!
//! ```
//! use mission_analysis::envelope::{Z_95, histogram};
//! use mission_report::plot::{Field, MapKind, heatmap};
//!
//! // An empty sweep's 10 x 10 success map: every cell crossed out.
//! let h = histogram(&[], (0.5, 1.0), (0.0, 0.1), 10, 10, Z_95);
//! let dir = std::env::temp_dir().join(format!("rpas-doc-report-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let files = heatmap(&dir.join("success"), &Field::success_percent(&h),
//!     MapKind::SuccessPercent, "No runs", "")?;
//! assert_eq!(files.len(), 2); // success.png and success.svg
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod figures;
mod html;
mod latency;
mod limits_table;
pub mod plot;
mod tables;

use std::path::{Path, PathBuf};

use f16_dynamics::idx;
use mission_sim::{Outcome, SimError};
use rcp_metrics::LinkFamily;

pub use figures::{difference_figures, envelope_figures};
pub use html::{IndexPage, LatencySection, OutcomeRun, RareRow, RareSection, Section, index_html};
pub use latency::{
    LinearMargins, ScanPoint, example_flights, explain, latency_scan, latency_scan_figure,
    linear_margins, outcome_runs,
};

use crate::plot::{PlotError, Track, track_figure};
use mission_analysis::envelope::{
    EnvelopeError, EnvelopeReport, EnvelopeSettings, build_report, write_report,
};
use mission_sweep::{Manifest, SampleSpec, SimRunnerFactory, read_sweep};

/// The warning printed on figures and pages of a test-double sweep.
pub const TEST_DOUBLE_NOTE: &str = "SYNTHETIC TEST DOUBLE - not simulation results";

/// A figure written and its one-line caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The PNG file (an SVG of the same stem is written beside it).
    pub png: PathBuf,
    /// One line on what it shows.
    pub caption: String,
}

/// An error while writing a report.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Reading the sweep or computing its envelopes failed.
    #[error(transparent)]
    Envelope(#[from] EnvelopeError),
    /// Drawing a figure failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A trajectory could not be flown, or the margins it is read against
    /// could not be computed; the cause is the error's source.
    #[error(
        "flying an example trajectory{}",
        step.map(|s| format!(": {s}")).unwrap_or_default()
    )]
    Fly {
        /// What failed, where more than the flight (`trim for the
        /// margins`, `margins`).
        step: Option<&'static str>,
        /// The cause: the simulator's [`SimError`], or the design's or the
        /// margin analysis's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The sweep's manifest records a link family that cannot be rebuilt.
    #[error(
        "the manifest's {field} = {} is not a valid link family",
        rcp_metrics::Compact(*.value)
    )]
    LinkFamily {
        /// The manifest field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

impl ReportError {
    /// [`ReportError::Fly`] caused by `source` at `step` (`None`: the
    /// flight itself).
    pub(crate) fn fly(
        step: Option<&'static str>,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Self::Fly {
            step,
            source: source.into(),
        }
    }
}

impl From<SimError> for ReportError {
    fn from(e: SimError) -> Self {
        Self::fly(None, e)
    }
}

/// The sweep's own link family as its manifest records it (a sweep without
/// one, e.g. of the test double, has the paper's).
///
/// # Errors
/// [`ReportError::LinkFamily`] for a recorded rate that is not valid.
pub fn link_family_of(manifest: &Manifest) -> Result<LinkFamily, ReportError> {
    let runner = &manifest.fingerprint.runner;
    let number = |key: &str| runner.get(key).and_then(serde_json::Value::as_f64);
    match (number("cycle_rate_per_s"), number("mean_outage_s")) {
        (_, Some(t)) => LinkFamily::mean_outage(t).map_err(|_| ReportError::LinkFamily {
            field: "mean_outage_s",
            value: t,
        }),
        (Some(nu), None) => rcp_metrics::Rate::new(nu)
            .map(LinkFamily::CycleRate)
            .map_err(|_| ReportError::LinkFamily {
                field: "cycle_rate_per_s",
                value: nu,
            }),
        (None, None) => Ok(LinkFamily::paper()),
    }
}

/// Reads the complete sweep in `dir`, writes its envelopes (CSV, JSON) into
/// `out` with `settings` (the link family replaced by the sweep's own) and,
/// with `figures`, their figures; `label` names the configuration in the
/// titles. The settings are checked before the sweep is read.
///
/// # Errors
/// [`ReportError`] from the settings, reading the sweep, the envelopes or a
/// figure.
pub fn envelope_dir(
    dir: &Path,
    out: &Path,
    settings: &EnvelopeSettings,
    figures: bool,
    label: &str,
) -> Result<(EnvelopeReport, Vec<Figure>), ReportError> {
    settings.validate()?;
    let (manifest, rows) = read_sweep(dir).map_err(EnvelopeError::from)?;
    let settings = EnvelopeSettings {
        link_family: link_family_of(&manifest)?,
        ..settings.clone()
    };
    let report = build_report(&manifest, &rows, &settings)?;
    write_report(out, &report)?;
    let figs = if figures {
        envelope_figures(out, &report, settings.comm_eps_interval_s, label)?
    } else {
        Vec::new()
    };
    Ok((report, figs))
}

/// Flies `(P_A, eps)` pairs (sample 0 of `seed`) with `factory`'s settings,
/// as tracks with their outcome.
///
/// # Errors
/// [`ReportError::Fly`] if a runner cannot be built or a pair flown.
pub fn fly_tracks(
    factory: &SimRunnerFactory,
    pairs: &[(f64, f64)],
    seed: u64,
) -> Result<Vec<Track>, ReportError> {
    let mut runner = factory.build_runner()?;
    let mut tracks = Vec::new();
    for &(p_a, eps_s) in pairs {
        let spec = SampleSpec {
            index: 0,
            p_a,
            eps_s,
            master_seed: seed,
        };
        let sum = runner.fly_summary(&spec)?;
        let outcome = match sum.outcome {
            Outcome::Success { completion_time_s } => {
                format!("success at {completion_time_s:.2} s")
            }
            Outcome::Failure { reason, time_s } => format!("{} at {time_s:.1} s", reason.name()),
        };
        let points = runner
            .trajectory()
            .rows
            .iter()
            .map(|r| (r.t_s, r.x[idx::EAST], r.x[idx::NORTH], r.x[idx::ALT]))
            .collect();
        tracks.push(Track {
            label: format!("P_A = {p_a}, eps = {eps_s:.3} s: {outcome}"),
            success: sum.outcome.is_success(),
            points,
        });
    }
    Ok(tracks)
}

/// One trajectory figure: the factory, the file stem, the `(P_A, eps)`
/// pairs and the caption.
type TrackJob<'a> = (&'a SimRunnerFactory, &'a str, &'a [(f64, f64)], &'a str);

/// Example trajectories of the remote pilot and the remote autopilot
/// (sample 0 of `seed`, the same link traces) and the latency-blockage strip
/// (the remote pilot at `P_A = 1`, eps 0.062..0.067 s, the paper's figure),
/// into `out`. The factories' minimum-altitude grid is the tracks' rate.
///
/// # Errors
/// [`ReportError`] from flying or drawing.
pub fn trajectory_figures(
    out: &Path,
    remote_pilot: &SimRunnerFactory,
    remote_autopilot: &SimRunnerFactory,
    seed: u64,
) -> Result<Vec<Figure>, ReportError> {
    let examples = [(1.0, 0.0), (1.0, 0.04), (0.95, 0.02), (0.9, 0.05)];
    let strip: Vec<(f64, f64)> = (62..=67).map(|k| (1.0, f64::from(k) / 1000.0)).collect();
    let jobs: [TrackJob<'_>; 3] = [
        (
            remote_pilot,
            "trajectories-remote-pilot",
            &examples,
            "Example trajectories, remote-pilot (sample 0's link trace).",
        ),
        (
            remote_autopilot,
            "trajectories-remote-autopilot",
            &examples,
            "Example trajectories, remote-autopilot (same link traces).",
        ),
        (
            remote_pilot,
            "blockage-strip",
            &strip,
            "Latency-blockage strip: remote-pilot at P_A = 1, eps = 0.062..0.067 s (the paper's figure), outcomes marked.",
        ),
    ];
    let mut figs = Vec::new();
    for (factory, name, pairs, caption) in jobs {
        let tracks = fly_tracks(factory, pairs, seed)?;
        let mission = &factory.mission;
        let wps: Vec<(f64, f64, f64)> = mission
            .waypoints
            .iter()
            .map(|w| (w.east_ft, w.north_ft, w.alt_ft))
            .collect();
        let title = format!("{}: {caption}", mission.name);
        let p = track_figure(
            &out.join(name),
            &title,
            &wps,
            mission.capture_range_ft,
            &tracks,
            "",
        )?;
        figs.push(Figure {
            png: p[0].clone(),
            caption: caption.to_string(),
        });
    }
    Ok(figs)
}
