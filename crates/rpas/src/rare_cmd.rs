//! `rpas rare`: failure probabilities too small for plain Monte Carlo, by
//! importance sampling of the link's outages, beside the vulnerability
//! scan's single-outage estimate (`docs/rare-events.md`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use mission_sweep::rare::{
    RareEventResult, RareEventSettings, ScanSettings, VulnerabilityScan,
    estimate_failure_probability,
};
use mission_sweep::{Progress, Shard, SimRunnerFactory};
use serde_json::json;

use crate::output::{errln, outln};

fn shard_flag(text: &str) -> std::result::Result<Shard, String> {
    Shard::parse(text).map_err(|e| e.to_string())
}
use crate::sim_args::SimArgs;
use crate::sweep_cmd::Bar;

/// Flags of `rpas rare`.
#[derive(Debug, Args)]
pub(crate) struct RareArgs {
    /// Mission preset or TOML file.
    #[arg(long, default_value = "paper-s2")]
    pub(crate) mission: String,
    /// Availabilities P_A to estimate at, comma-separated, each in (0, 1).
    #[arg(long, value_delimiter = ',', default_value = "0.999")]
    pub(crate) pa: Vec<f64>,
    /// One-way latencies eps (s), comma-separated, each in [0, 10].
    #[arg(long, value_delimiter = ',', default_value = "0")]
    pub(crate) eps: Vec<f64>,
    /// Flights of the final stage, per cell, >= 2.
    #[arg(long, default_value_t = 10_000)]
    pub(crate) samples: u64,
    /// Flights of each cross-entropy level, >= 2.
    #[arg(long, default_value_t = 1_000)]
    pub(crate) pilot_samples: u64,
    /// The most cross-entropy levels, in 1..=50.
    #[arg(long, default_value_t = 4)]
    pub(crate) ce_levels: u32,
    /// Failures a level needs for a cross-entropy update (with fewer, the
    /// next level's outages are three times longer).
    #[arg(long, default_value_t = 20)]
    pub(crate) min_pilot_failures: u64,
    /// The nominal law's share of the final stage's defensive mixture, in
    /// [0, 1).
    #[arg(long, default_value_t = 0.1)]
    pub(crate) alpha: f64,
    /// Do not force an outage into every trace (needed for a sampled
    /// station).
    #[arg(long)]
    pub(crate) no_forcing: bool,
    /// A given tilt instead of the cross-entropy pilots: the sampling
    /// outage-end rate lambda~_on (1/s, > 0); needs --tilt-lambda-off.
    #[arg(long, requires = "tilt_lambda_off")]
    pub(crate) tilt_lambda_on: Option<f64>,
    /// A given tilt: the sampling outage rate lambda~_off (1/s, > 0);
    /// needs --tilt-lambda-on.
    #[arg(long, requires = "tilt_lambda_on")]
    pub(crate) tilt_lambda_off: Option<f64>,
    /// Outage start times of the vulnerability scan (0: no scan).
    #[arg(long, default_value_t = 48)]
    pub(crate) scan_points: usize,
    /// Master seed S.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Samples per Parquet chunk of each stage.
    #[arg(long, default_value_t = 1024)]
    pub(crate) chunk_size: u64,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub(crate) threads: usize,
    /// Fly only shard K of M (1-based) of each final stage (the pilots are
    /// flown whole by every shard: one tilt). Merge the shards' `final/`
    /// directories with `rpas merge` into one `--out`'s cell and run again
    /// without --shard for the whole estimate (docs/rare-events.md).
    #[arg(long, value_name = "K/M", value_parser = shard_flag)]
    pub(crate) shard: Option<Shard>,
    /// Output directory: one folder per cell (`pa-P_eps-E/`, with its
    /// stages' sweeps, `estimate.json` and `weights.parquet`) and the scan
    /// per latency (`scan-eps-E.json`, `vulnerability-eps-E.png/.svg`).
    /// Running again resumes.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
    /// No progress bars.
    #[arg(long)]
    pub(crate) quiet: bool,
    /// Simulator settings.
    #[command(flatten)]
    pub(crate) sim: SimArgs,
}

/// The folder of the cell `(p_a, eps_s)`.
pub(crate) fn cell_dir(out: &Path, p_a: f64, eps_s: f64) -> PathBuf {
    out.join(format!("pa-{p_a}_eps-{eps_s}"))
}

/// Runs the scan at `eps_s`, writes it and its figure.
fn scan(args: &RareArgs, factory: &SimRunnerFactory, eps_s: f64) -> Result<VulnerabilityScan> {
    let settings = ScanSettings {
        eps_s,
        points: args.scan_points,
        threads: args.threads,
        ..ScanSettings::default()
    };
    let scan = VulnerabilityScan::run(factory, &settings).context("vulnerability scan")?;
    let stem = args.out.join(format!("vulnerability-eps-{eps_s}"));
    let json_path = args.out.join(format!("scan-eps-{eps_s}.json"));
    let text = serde_json::to_string_pretty(&scan)?;
    std::fs::write(&json_path, text).with_context(|| format!("write {}", json_path.display()))?;
    mission_report::plot::vulnerability_figure(&stem, &scan, &args.mission)
        .with_context(|| format!("figure {}", stem.display()))?;
    Ok(scan)
}

/// `rpas rare`.
pub(crate) fn run(args: &RareArgs) -> Result<()> {
    let factory = args.sim.factory(&args.mission)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("create {}", args.out.display()))?;
    let tilt = match (args.tilt_lambda_on, args.tilt_lambda_off) {
        (Some(on), Some(off)) => Some(
            rcp_metrics::LinkRates::new(on, off)
                .context("--tilt-lambda-on and --tilt-lambda-off")?,
        ),
        _ => None,
    };
    let mut settings = Vec::new();
    for &eps_s in &args.eps {
        for &p_a in &args.pa {
            let s = RareEventSettings {
                p_a,
                eps_s,
                samples: args.samples,
                pilot_samples: args.pilot_samples,
                ce_levels: args.ce_levels,
                min_pilot_failures: args.min_pilot_failures,
                defensive_alpha: args.alpha,
                forcing: !args.no_forcing,
                master_seed: args.seed,
                chunk_size: args.chunk_size,
                threads: args.threads,
                tilt,
                shard: args.shard.unwrap_or_default(),
            };
            s.validate().map_err(|e| anyhow::anyhow!("--{e}"))?;
            settings.push(s);
        }
    }
    let quiet = args.quiet;
    let mut results: Vec<(RareEventResult, Option<f64>)> = Vec::new();
    let mut scans = Vec::new();
    for &eps_s in &args.eps {
        let scan = if args.scan_points > 0 {
            Some(scan(args, &factory, eps_s)?)
        } else {
            None
        };
        for s in settings
            .iter()
            .filter(|s| s.eps_s.to_bits() == eps_s.to_bits())
        {
            let dir = cell_dir(&args.out, s.p_a, eps_s);
            let label = format!("P_A {} eps {eps_s}", s.p_a);
            let progress = |stage: &str| -> Box<dyn Progress> {
                Box::new(Bar::new(quiet, &format!("{label} {stage}")))
            };
            let result = estimate_failure_probability(&dir, &factory, &args.mission, s, &progress)
                .with_context(|| format!("estimate into {}", dir.display()))?;
            let nominal =
                rcp_metrics::LinkRates::new(result.lambda_on_per_s, result.lambda_off_per_s)?;
            let scan_p = scan.as_ref().map(|sc| sc.failure_probability(nominal));
            results.push((result, scan_p));
        }
        scans.extend(scan);
    }
    if args.json {
        let cells: Vec<_> = results
            .iter()
            .map(|(r, scan_p)| json!({ "result": r, "scan_estimate": scan_p }))
            .collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(&json!({ "cells": cells, "scans": scans }))?
        )?;
        return Ok(());
    }
    print_table(&results)?;
    for sc in &scans {
        let bad = sc.non_monotone_s();
        if !bad.is_empty() {
            errln!(
                "warning: at eps = {} s the failing outage durations are not monotone at {} start times (first t0 = {:.1} s): d* there is a boundary, not the shortest fatal outage",
                sc.eps_s,
                bad.len(),
                bad[0]
            )?;
        }
    }
    Ok(())
}

fn sci(x: f64) -> String {
    format!("{x:.3e}")
}

fn print_table(results: &[(RareEventResult, Option<f64>)]) -> Result<()> {
    outln!(
        "{:>9} {:>6} {:>10} {:>23} {:>10} {:>6} {:>7} {:>8} {:>7} {:>6} {:>9} {:>10}",
        "P_A",
        "eps_s",
        "p",
        "95% interval",
        "upper 95%",
        "CoV",
        "flights",
        "failures",
        "ESS",
        "k-hat",
        "speed-up",
        "scan p"
    )?;
    for (r, scan_p) in results {
        let e = &r.estimate;
        outln!(
            "{:>9} {:>6} {:>10} {:>23} {:>10} {:>6} {:>7} {:>8} {:>7.0} {:>6} {:>9} {:>10}",
            r.p_a,
            r.eps_s,
            sci(e.estimate),
            format!("[{}, {}]", sci(e.interval_95[0]), sci(e.interval_95[1])),
            e.upper_bound_95.map_or_else(|| "-".into(), sci),
            e.coefficient_of_variation
                .map_or_else(|| "-".into(), |c| format!("{:.1}%", 100.0 * c)),
            e.flights,
            e.failures_observed,
            e.failure_ess,
            e.pareto_k.map_or_else(|| "-".into(), |k| format!("{k:.2}")),
            e.speedup.map_or_else(|| "-".into(), |s| format!("{s:.3e}")),
            scan_p.map_or_else(|| "-".into(), sci),
        )?;
    }
    for (r, _) in results {
        let e = &r.estimate;
        let kinds: Vec<String> = e
            .per_kind
            .iter()
            .map(|k| format!("{} {} (+- {})", k.kind, sci(k.estimate), sci(k.std_dev)))
            .collect();
        outln!(
            "P_A {} eps {} s: tilt lambda_on {:.4} /s (mean outage {:.2} s), lambda_off {:.3e} /s after {} cross-entropy levels ({} pilot flights); mean weight {:.3} +- {:.3}; largest weight {:.1}% of the failures'; {}",
            r.p_a,
            r.eps_s,
            r.tilt_lambda_on_per_s,
            1.0 / r.tilt_lambda_on_per_s,
            r.tilt_lambda_off_per_s,
            r.ce_history.len(),
            r.pilot_flights,
            e.mean_weight[0],
            e.mean_weight[1],
            100.0 * e.max_weight_share,
            if kinds.is_empty() {
                "no failure".to_string()
            } else {
                kinds.join(", ")
            },
        )?;
        for w in &e.warnings {
            errln!("warning: P_A {} eps {} s: {w}", r.p_a, r.eps_s)?;
        }
    }
    Ok(())
}
