//! `rpas report`: sweep, envelopes and figures of the paper's configuration
//! (`remote-pilot`) and of `remote-autopilot` on the same samples, the
//! failure probabilities of both at high availability (importance sampling)
//! with their vulnerability scans, into a folder with an `index.html` (the
//! figures and the page are `mission_report`'s).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use mission_report::plot::vulnerability_figure;
use mission_report::{
    Figure, IndexPage, LatencySection, RareRow, RareSection, Section, difference_figures,
    example_flights, explain, index_html, latency_scan, latency_scan_figure, linear_margins,
    outcome_runs, trajectory_figures,
};
use mission_sim::Autonomy;
use mission_sweep::rare::{
    RareEventSettings, ScanSettings, VulnerabilityScan, estimate_failure_probability,
};
use mission_sweep::{
    Progress, Shard, SimRunnerFactory, SweepSettings, SyntheticRunnerFactory, run_sweep,
};
use rcp_metrics::LinkRates;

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
    /// Availabilities of the failure-probability section (importance
    /// sampling, `rpas rare`), each in (0, 1), at eps = 0.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.99,0.999,0.9999,0.99999"
    )]
    rare_pa: Vec<f64>,
    /// Final-stage flights of each of its estimates (0: no section).
    #[arg(long, default_value_t = 1_000)]
    rare_samples: u64,
    /// Flights of each cross-entropy level of its estimates.
    #[arg(long, default_value_t = 300)]
    rare_pilot_samples: u64,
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
    check_rare(args)?;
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

/// The settings of the failure-probability section's estimate at `p_a`.
fn rare_settings(args: &ReportArgs, p_a: f64) -> RareEventSettings {
    RareEventSettings {
        p_a,
        samples: args.rare_samples,
        pilot_samples: args.rare_pilot_samples,
        master_seed: args.design.seed,
        threads: args.design.threads,
        ..RareEventSettings::default()
    }
}

/// Checks the failure-probability section's flags.
fn check_rare(args: &ReportArgs) -> Result<()> {
    if args.rare_samples == 0 {
        return Ok(());
    }
    for &p_a in &args.rare_pa {
        rare_settings(args, p_a)
            .validate()
            .map_err(|e| anyhow::anyhow!("--rare-{e}"))?;
    }
    Ok(())
}

/// The failure probabilities of both splits at `--rare-pa` and their
/// vulnerability scans, into `out/rare-SPLIT/`.
fn rare_section(args: &ReportArgs) -> Result<Option<RareSection>> {
    if args.rare_samples == 0
        || args.rare_pa.is_empty()
        || args.design.runner != RunnerKind::Simulator
    {
        return Ok(None);
    }
    let mut section = RareSection {
        rows: Vec::new(),
        figures: Vec::new(),
    };
    for (split, autonomy) in SPLITS {
        let factory = factory(args, autonomy)?;
        if !factory.link.is_paper_default() {
            // The page's link section says why there is no section.
            if !args.quiet {
                errln!(
                    "note: no failure-probability section: the importance sampler tilts only the paper's Markov link, and this report flies a {} link",
                    factory.link.spec.family()
                )?;
            }
            return Ok(None);
        }
        let dir = args.out.join(format!("rare-{split}"));
        let scan = VulnerabilityScan::run(
            &factory,
            &ScanSettings {
                threads: args.design.threads,
                ..ScanSettings::default()
            },
        )?;
        let stem = dir.join("vulnerability");
        std::fs::create_dir_all(&dir).with_context(|| format!("create {}", dir.display()))?;
        let files = vulnerability_figure(&stem, &scan, &args.design.mission)?;
        section.figures.push(Figure {
            png: files[0].clone(),
            caption: format!(
                "{split}: the shortest fatal outage d*(t0) over the mission (eps = 0), the waypoint captures dashed"
            ),
        });
        for &p_a in &args.rare_pa {
            let cell = dir.join(format!("pa-{p_a}"));
            let quiet = args.quiet;
            let progress = |stage: &str| -> Box<dyn Progress> {
                Box::new(Bar::new(quiet, &format!("{split} P_A {p_a} {stage}")))
            };
            let result = estimate_failure_probability(
                &cell,
                &factory,
                &args.design.mission,
                &rare_settings(args, p_a),
                &progress,
            )
            .with_context(|| format!("estimate into {}", cell.display()))?;
            let rates = LinkRates::new(result.lambda_on_per_s, result.lambda_off_per_s)?;
            section.rows.push(RareRow {
                label: split.to_string(),
                scan_estimate: Some(scan.failure_probability(rates)),
                result,
            });
        }
    }
    Ok(Some(section))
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
    let rare = rare_section(args)?;
    let page = IndexPage {
        sections: &sections,
        diffs: &diffs,
        trajectories: &tracks,
        latency: latency.as_ref(),
        rare: rare.as_ref(),
        total_s: started.elapsed().as_secs_f64(),
    };
    let html = index_html(&args.out, &page);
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
