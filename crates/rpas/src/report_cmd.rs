//! `rpas report`: sweep, envelopes and figures of the paper's configuration
//! (`remote-pilot`) and of `remote-autopilot` on the same samples, into a
//! folder with an `index.html` (the figures and the page are
//! `mission_report`'s).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use mission_report::{
    LatencySection, Section, difference_figures, example_flights, explain, index_html,
    latency_scan, latency_scan_figure, linear_margins, outcome_runs, trajectory_figures,
};
use mission_sim::Autonomy;
use mission_sweep::{Shard, SimRunnerFactory, SweepSettings, SyntheticRunnerFactory, run_sweep};

use crate::envelope_cmd::{EnvelopeFlags, envelope_dir};
use crate::output::errln;
use crate::sweep_cmd::{Bar, DesignArgs, RunnerKind};

/// Flags of `rpas report`.
#[derive(Debug, Args)]
pub(crate) struct ReportArgs {
    #[command(flatten)]
    design: DesignArgs,
    /// Samples per configuration (the paper: 1124413).
    #[arg(long, default_value_t = 5_000)]
    samples: u64,
    /// Output folder (index.html, sweeps, envelopes, figures). An existing
    /// folder of the same report is resumed.
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    envelope: EnvelopeFlags,
    /// Largest one-way latency (s) of the P_A = 1 latency scan, in (0, 10];
    /// 0 skips the scan.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.1)]
    latency_scan_max_s: f64,
    /// Latency step (s) of the scan, in [1e-4, 1].
    #[arg(long, value_name = "SECONDS", default_value_t = 0.001)]
    latency_scan_step_s: f64,
}

/// The two autonomy splits compared side by side.
const SPLITS: [(&str, Autonomy); 2] = [
    ("remote-pilot", Autonomy::RemotePilot),
    ("remote-autopilot", Autonomy::RemoteAutopilot),
];

/// The simulator factory of `autonomy` with the report's flags.
fn factory(args: &ReportArgs, autonomy: Autonomy) -> Result<SimRunnerFactory> {
    let mut f = args.design.sim.factory(&args.design.mission)?;
    f.settings.autonomy = autonomy;
    Ok(f)
}

/// Runs (or resumes) the sweep of one split into `out/sweep-SPLIT`.
fn sweep_split(
    args: &ReportArgs,
    settings: &SweepSettings,
    (split, autonomy): (&str, Autonomy),
) -> Result<PathBuf> {
    let dir = args.out.join(format!("sweep-{split}"));
    let bar = Bar::new(args.quiet, split);
    let mission = &args.design.mission;
    let done = match args.design.runner {
        RunnerKind::Synthetic => {
            // Test double: the "remote-autopilot" stand-in simply
            // tolerates more latency. Invented, not simulated.
            let factory = SyntheticRunnerFactory {
                eps_half_s: if autonomy == Autonomy::RemotePilot {
                    0.07
                } else {
                    0.2
                },
                sleep_us: args.design.synthetic_sleep_us,
            };
            run_sweep(&dir, settings, &factory, mission, true, &bar)
        }
        RunnerKind::Simulator => {
            // Same samples (same seed and design), same settings; only the
            // autonomy split differs.
            let factory = factory(args, autonomy)?;
            run_sweep(&dir, settings, &factory, mission, true, &bar)
        }
    };
    done.with_context(|| format!("sweep into {}", dir.display()))?;
    Ok(dir)
}

/// Checks `--latency-scan-max-s` and `--latency-scan-step-s`.
fn check_latency_scan(args: &ReportArgs) -> Result<()> {
    let (max, step) = (args.latency_scan_max_s, args.latency_scan_step_s);
    if max == 0.0 {
        return Ok(());
    }
    if !(max > 0.0 && max <= 10.0) {
        anyhow::bail!(
            "--latency-scan-max-s must be in (0, 10] s (0: no scan), got {}",
            rcp_metrics::Compact(max)
        );
    }
    if !(1e-4..=1.0).contains(&step) {
        anyhow::bail!(
            "--latency-scan-step-s must be in [1e-4, 1] s, got {}",
            rcp_metrics::Compact(step)
        );
    }
    Ok(())
}

/// Checks every flag before anything is written or flown (a bad flag must
/// not wait for two sweeps to be reported), and returns the sweep
/// settings.
fn validate(args: &ReportArgs) -> Result<SweepSettings> {
    let settings = args.design.settings(Some(args.samples), Shard::default())?;
    args.envelope.validate()?;
    check_latency_scan(args)?;
    if args.design.runner == RunnerKind::Simulator {
        for (_, autonomy) in SPLITS {
            factory(args, autonomy)?;
        }
    }
    Ok(settings)
}

/// The latency scan of both splits against the linear margins.
fn latency_section(args: &ReportArgs) -> Result<Option<LatencySection>> {
    let (max, step) = (args.latency_scan_max_s, args.latency_scan_step_s);
    if max == 0.0 || args.design.runner != RunnerKind::Simulator {
        return Ok(None);
    }
    check_latency_scan(args)?;
    let n = (max / step).round();
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "at most 1e5"
    )]
    let eps: Vec<f64> = (0..=n as u32).map(|k| f64::from(k) * step).collect();
    let pilot_factory = factory(args, Autonomy::RemotePilot)?;
    let pilot = latency_scan(&pilot_factory, &eps)?;
    let autopilot = latency_scan(&factory(args, Autonomy::RemoteAutopilot)?, &eps)?;
    let margins = linear_margins(&pilot_factory)?;
    let figure = latency_scan_figure(
        &args.out,
        &[("remote-pilot", &pilot), ("remote-autopilot", &autopilot)],
        &margins,
    )?;
    let flights = example_flights(&args.out, &pilot_factory, &pilot, &margins)?;
    Ok(Some(LatencySection {
        figure,
        flights,
        paragraph: explain(&pilot, &autopilot, &margins),
        runs: vec![
            ("remote-pilot".into(), outcome_runs(&pilot)),
            ("remote-autopilot".into(), outcome_runs(&autopilot)),
        ],
        margins,
    }))
}

/// `rpas report`.
pub(crate) fn run(args: &ReportArgs) -> Result<()> {
    let started = Instant::now();
    let settings = validate(args)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("create {}", args.out.display()))?;
    let mut sections = Vec::new();
    for split in SPLITS {
        let sweep_dir = sweep_split(args, &settings, split)?;
        let env_dir = args.out.join(format!("envelope-{}", split.0));
        let (report, figures) = envelope_dir(&sweep_dir, &env_dir, &args.envelope, true, split.0)?;
        sections.push(Section {
            label: split.0.to_string(),
            report,
            figures,
        });
    }
    let test_double = sections.iter().any(|s| s.report.test_double);
    let diffs = difference_figures(
        &args.out,
        (&sections[0].report, &sections[1].report),
        (SPLITS[0].0, SPLITS[1].0),
    )?;
    let tracks = if args.design.runner == RunnerKind::Simulator {
        // Tracks on a 10 Hz grid, whatever --min-altitude-rate-hz says.
        let mut pilot = factory(args, Autonomy::RemotePilot)?;
        let mut autopilot = factory(args, Autonomy::RemoteAutopilot)?;
        pilot.min_altitude_rate_hz = 10.0;
        autopilot.min_altitude_rate_hz = 10.0;
        trajectory_figures(&args.out, &pilot, &autopilot, args.design.seed)?
    } else {
        Vec::new()
    };
    let latency = latency_section(args)?;
    let html = index_html(
        &args.out,
        &sections,
        &diffs,
        &tracks,
        latency.as_ref(),
        started.elapsed().as_secs_f64(),
    );
    let index = args.out.join("index.html");
    std::fs::write(&index, html).with_context(|| format!("write {}", index.display()))?;
    errln!("report written to {}", index.display())?;
    if test_double {
        errln!(
            "note: --runner synthetic is a test double; the report's numbers are not simulation results"
        )?;
    }
    Ok(())
}
