//! `rpas envelope`: envelopes (CSV, JSON) and figures (PNG, SVG) of a sweep.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use mission_analysis::envelope::{EnvelopeReport, EnvelopeSettings};
use mission_analysis::surface::SurfaceSettings;
use mission_report::Figure;

use crate::output::errln;

/// Flags of the envelope analysis shared by `rpas envelope` and `rpas report`.
#[derive(Debug, Clone, Args)]
pub(crate) struct EnvelopeFlags {
    /// Histogram bins per axis, comma-separated, each in 1..=1000.
    #[arg(long, value_delimiter = ',', default_value = "10,25,50,100")]
    resolutions: Vec<usize>,
    /// Success levels of the maximum tolerable latency, in (0, 1].
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.8,0.9,0.95")]
    levels: Vec<f64>,
    /// Message size S_bits (bits) of tau_msg = S_bits / R_bitrate.
    #[arg(long, default_value_t = 448.0)]
    message_bits: f64,
    /// Bitrate R_bitrate (bit/s); 2400 is VHF ACARS (the paper).
    #[arg(long, default_value_t = 2400.0)]
    bitrate: f64,
    /// Width (s) of the latency intervals of the communicability plot.
    #[arg(long, default_value_t = 0.01)]
    comm_eps_interval: f64,
    /// Availability bands of the maximum-tolerable-latency table.
    #[arg(long, default_value_t = 10)]
    latency_pa_bins: usize,
    /// Latency bins of the maximum-tolerable-latency table.
    #[arg(long, default_value_t = 20)]
    latency_eps_bins: usize,
    /// Runs a histogram bin must expect (runs / bins) for its resolution
    /// to be drawn (the coarsest always is), and the count below which a
    /// bin is crossed out; 0 keeps every resolution.
    #[arg(long, default_value_t = 20)]
    min_bin_count: u64,
    /// Skip the fitted success surface.
    #[arg(long)]
    no_surface: bool,
    /// B-splines per axis of the fitted surface, in 1..=25.
    #[arg(long, value_name = "N", default_value_t = 10)]
    surface_basis: usize,
}

impl EnvelopeFlags {
    /// Checks the flags (before any sweep is read or run).
    pub(crate) fn validate(&self) -> Result<()> {
        Ok(self.settings().validate()?)
    }

    /// The envelope settings of these flags (the link family is the
    /// sweep's own, set when the sweep is read).
    fn settings(&self) -> EnvelopeSettings {
        EnvelopeSettings {
            resolutions: self.resolutions.clone(),
            levels: self.levels.clone(),
            message_bits: self.message_bits,
            bitrate_bits_per_s: self.bitrate,
            comm_eps_interval_s: self.comm_eps_interval,
            latency_pa_bins: self.latency_pa_bins,
            latency_eps_bins: self.latency_eps_bins,
            min_bin_count: self.min_bin_count,
            surface: (!self.no_surface).then(|| SurfaceSettings {
                basis_pa: self.surface_basis,
                basis_eps: self.surface_basis,
                ..SurfaceSettings::default()
            }),
            ..EnvelopeSettings::default()
        }
    }
}

/// Flags of `rpas envelope`.
#[derive(Debug, Args)]
pub(crate) struct EnvelopeArgs {
    /// A complete sweep directory (from `rpas sweep` or `rpas merge`).
    dir: PathBuf,
    /// Output directory (default: DIR/envelope).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Skip the figures (CSV and JSON only).
    #[arg(long)]
    no_figures: bool,
    #[command(flatten)]
    flags: EnvelopeFlags,
}

/// Reads the sweep in `dir`, writes its envelopes (and figures) into `out`.
pub(crate) fn envelope_dir(
    dir: &Path,
    out: &Path,
    flags: &EnvelopeFlags,
    figures: bool,
    label: &str,
) -> Result<(EnvelopeReport, Vec<Figure>)> {
    mission_report::envelope_dir(dir, out, &flags.settings(), figures, label)
        .with_context(|| format!("envelopes of the sweep {}", dir.display()))
}

/// `rpas envelope`.
pub(crate) fn run(args: &EnvelopeArgs) -> Result<()> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.dir.join("envelope"));
    let (report, figs) = envelope_dir(&args.dir, &out, &args.flags, !args.no_figures, "sweep")?;
    errln!(
        "envelope of sweep {}: {} runs, success {:.2}% [{:.2}, {:.2}], {} figures in {}",
        report.sweep_id,
        report.runs,
        100.0 * report.success_rate,
        100.0 * report.success_rate_ci.0,
        100.0 * report.success_rate_ci.1,
        figs.len(),
        out.display()
    )?;
    if report.test_double {
        errln!(
            "note: this sweep ran the synthetic test double; its envelopes are not simulation results"
        )?;
    }
    Ok(())
}
