//! `rpas link FILE`: the RCP metrics of a link file's link
//! (`docs/links.md`): availability, continuity and communicability over
//! the transaction time, and the outage statistics, from
//! `rcp_metrics::MeasuredMetrics`. A replay is measured on its whole
//! record; any other family on one long trace sampled at `--availability`.

use anyhow::{Context, Result};
use clap::Args;
use commlink::{LinkModel, LinkTrace, MeasuredLink, Substream, substream_rng};
use mission_sweep::LinkChoice;
use rcp_metrics::{LinkFamily, MeasuredMetrics, Seconds};
use serde_json::json;

use crate::output::outln;

/// Flags of `rpas link`.
#[derive(Debug, Args)]
pub(crate) struct LinkArgs {
    /// The link file (TOML; docs/links.md).
    file: String,
    /// Availability P_A of a non-replayed link, in [0, 1].
    #[arg(long, default_value_t = 0.99, allow_hyphen_values = true)]
    availability: f64,
    /// Length (s) of the trace sampled for a non-replayed link, in
    /// (0, 1e7].
    #[arg(long, value_name = "SECONDS", default_value_t = 100_000.0)]
    horizon_s: f64,
    /// Transaction time tau_msg (s), >= 0.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    transaction_time_s: f64,
    /// One-way latency eps (s), >= 0.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    latency: f64,
    /// Seed of the sampled trace.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &LinkArgs) -> Result<()> {
    let link = LinkChoice::from_file(&args.file).map_err(|e| anyhow::anyhow!("FILE: {e}"))?;
    let tau = Seconds::new_named("transaction_time_s", args.transaction_time_s)
        .context("--transaction-time-s")?;
    let eps = Seconds::new_named("latency", args.latency).context("--latency")?;
    let (records, source) = match &link.measured[..] {
        [] => {
            if !(args.horizon_s > 0.0 && args.horizon_s <= 1e7) {
                anyhow::bail!("--horizon-s must be in (0, 1e7] s, got {}", args.horizon_s);
            }
            let model = link
                .spec
                .model(args.availability, LinkFamily::paper(), 50.0, &[])
                .context("--availability")?;
            let mut rng = substream_rng(args.seed, 0, Substream::LINK);
            let trace = model.sample_trace(args.horizon_s, &mut rng)?;
            let what = format!(
                "a {} s trace at P_A = {} (seed {})",
                args.horizon_s, args.availability, args.seed
            );
            (vec![trace], what)
        }
        logs => {
            let names: Vec<&str> = logs.iter().map(MeasuredLink::source).collect();
            let records = logs.iter().map(|m| m.record().clone()).collect();
            (records, format!("the records of {}", names.join(", ")))
        }
    };
    // Several logs are measured as one record of all their intervals.
    let m = MeasuredMetrics::from_intervals(records.iter().flat_map(LinkTrace::intervals))?;
    let window = Seconds::new(tau.get() + eps.get())?;
    let continuity = m.continuity(window).get();
    let communicability = m.communicability(tau, eps).get();
    if args.json {
        let v = json!({
            "file": args.file,
            "family": link.spec.family(),
            "measured_on": source,
            "duration_s": m.duration_s,
            "availability": m.availability.get(),
            "outages": m.outages,
            "mean_outage_s": m.mean_outage_s,
            "median_outage_s": m.median_outage_s,
            "p95_outage_s": m.p95_outage_s,
            "max_outage_s": m.max_outage_s,
            "mean_on_s": m.mean_on_s,
            "transaction_time_s": tau.get(),
            "latency_s": eps.get(),
            "continuity": continuity,
            "communicability": communicability,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?)?;
        return Ok(());
    }
    outln!(
        "link           {} link of {} ({source})",
        link.spec.family(),
        args.file
    )?;
    outln!("length         {:.1} s", m.duration_s)?;
    outln!("availability   P_A = {:.6}", m.availability.get())?;
    outln!(
        "outages        {} (mean {:.3} s, median {:.3} s, 95 % {:.3} s, longest {:.3} s)",
        m.outages,
        m.mean_outage_s,
        m.median_outage_s,
        m.p95_outage_s,
        m.max_outage_s
    )?;
    outln!("mean on        {:.3} s", m.mean_on_s)?;
    outln!(
        "continuity     P_C(tau_msg + eps = {:.3} s) = {continuity:.6}",
        window.get()
    )?;
    outln!("communicability P_comm = P_A P_C = {communicability:.6}")?;
    Ok(())
}
