//! `rpas status`: the progress of a sweep or of its shard directories
//! (samples done of the total, rate, ETA, per shard, and the shards still
//! incomplete), read from the files alone: what a cluster user checks from
//! the login node while the array runs.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use mission_sweep::{Shard, ShardStatus, SweepStatus, sweep_status};
use serde_json::{Value, json};

use crate::output::outln;

/// Flags of `rpas status`.
#[derive(Debug, Args)]
pub(crate) struct StatusArgs {
    /// Sweep or shard directories (`rpas sweep --out`), or directories
    /// holding them side by side (the `OUT` of `OUT/shard-1 .. OUT/shard-M`).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,

    /// One JSON object `{"sweeps": [...]}` on stdout instead of the table.
    #[arg(long)]
    json: bool,
}

/// `rpas status`.
pub(crate) fn run(args: &StatusArgs) -> Result<()> {
    let groups = sweep_status(&args.dirs).context("status")?;
    let now_s = unix_now_s();
    if args.json {
        let sweeps: Vec<Value> = groups.iter().map(|g| sweep_json(g, now_s)).collect();
        outln!("{}", json!({ "sweeps": sweeps }))?;
        return Ok(());
    }
    for (k, g) in groups.iter().enumerate() {
        if k > 0 {
            outln!()?;
        }
        print_table(g, now_s)?;
    }
    Ok(())
}

/// One sweep as text: a summary and a line per shard.
fn print_table(g: &SweepStatus, now_s: f64) -> Result<()> {
    outln!(
        "sweep {} ({}, {} samples in {} shard{})",
        g.sweep_id,
        g.mission,
        g.samples,
        g.shard_count,
        if g.shard_count == 1 { "" } else { "s" }
    )?;
    #[allow(clippy::cast_precision_loss)]
    let percent = 100.0 * g.samples_done() as f64 / g.samples.max(1) as f64;
    // The summed rate is that of the shards still to finish: a complete
    // sweep has none, and says so rather than "rate unknown".
    let progress = if g.complete() {
        "complete".to_string()
    } else {
        format!(
            "{}, ETA {}; incomplete: {}",
            rate_text(g.samples_per_s()),
            eta_text(g.eta_s()),
            shard_list(&g.incomplete())
        )
    };
    outln!(
        "  {}/{} samples ({percent:.1} %), {progress}",
        g.samples_done(),
        g.samples,
    )?;
    outln!(
        "  {:<7} {:>17} {:>11} {:>10} {:>9} {:>9} {:>11}  dir",
        "shard",
        "samples",
        "chunks",
        "samples/s",
        "ETA",
        "sessions",
        "last write"
    )?;
    for s in &g.shards {
        outln!(
            "  {:<7} {:>17} {:>11} {:>10} {:>9} {:>9} {:>11}  {}",
            s.shard.to_string(),
            format!("{}/{}", s.samples_done, s.samples_total),
            format!("{}/{}", s.chunks_done, s.chunks_total),
            s.samples_per_s.map_or("-".into(), |r| format!("{r:.1}")),
            if s.complete() {
                "done".into()
            } else {
                eta_text(s.eta_s())
            },
            s.sessions,
            format!("{} ago", duration_text(now_s - s.last_write_unix_s)),
            s.dir.display(),
        )?;
    }
    for m in &g.missing {
        outln!(
            "  {:<7} {:>17}  (no directory: not started, or not given)",
            m.to_string(),
            "-"
        )?;
    }
    Ok(())
}

/// One sweep as JSON.
fn sweep_json(g: &SweepStatus, now_s: f64) -> Value {
    let names = |shards: &[Shard]| -> Vec<String> { shards.iter().map(Shard::to_string).collect() };
    json!({
        "sweep_id": g.sweep_id,
        "mission": g.mission,
        "samples": g.samples,
        "shard_count": g.shard_count,
        "samples_done": g.samples_done(),
        "complete": g.complete(),
        "samples_per_s": g.samples_per_s(),
        "eta_s": g.eta_s(),
        "incomplete": names(&g.incomplete()),
        "missing": names(&g.missing),
        "shards": g.shards.iter().map(|s| shard_json(s, now_s)).collect::<Vec<_>>(),
    })
}

/// One shard as JSON.
fn shard_json(s: &ShardStatus, now_s: f64) -> Value {
    json!({
        "shard": s.shard.to_string(),
        "dir": s.dir.display().to_string(),
        "samples_done": s.samples_done,
        "samples_total": s.samples_total,
        "chunks_done": s.chunks_done,
        "chunks_total": s.chunks_total,
        "complete": s.complete(),
        "sessions": s.sessions,
        "samples_per_s": s.samples_per_s,
        "eta_s": s.eta_s(),
        "last_write_unix_s": s.last_write_unix_s,
        "last_write_age_s": (now_s - s.last_write_unix_s).max(0.0),
    })
}

/// `1/4, 3/4`.
fn shard_list(shards: &[Shard]) -> String {
    shards
        .iter()
        .map(Shard::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

fn rate_text(rate: Option<f64>) -> String {
    rate.map_or_else(
        || "rate unknown".to_string(),
        |r| format!("{r:.1} samples/s"),
    )
}

fn eta_text(eta_s: Option<f64>) -> String {
    eta_s.map_or_else(|| "?".to_string(), duration_text)
}

/// A duration for people: seconds, minutes, hours or days.
fn duration_text(s: f64) -> String {
    let s = s.max(0.0);
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7_200.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 172_800.0 {
        format!("{:.1} h", s / 3_600.0)
    } else {
        format!("{:.1} d", s / 86_400.0)
    }
}

/// The current Unix time (s), for the ages of the last writes.
fn unix_now_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}
