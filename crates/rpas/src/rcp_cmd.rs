//! `rpas rcp`: closed-form RCP metrics and compliance of a Markov link.

use anyhow::{Context, Result};
use clap::Args;
use mission_sweep::rcp::{RcpOutcome, RcpQuery, RcpQueryError, bound_str, rcp_outcome, to_json};
use rcp_metrics::{
    Bitrate, BitratePreset, Compact, LatencyLimit, LinkFamily, Probability, Seconds,
};

use crate::output::outln;

/// Flags of `rpas rcp`.
#[derive(Debug, Args)]
pub(crate) struct RcpArgs {
    /// Steady-state availability P_A of the link, in [0, 1].
    #[arg(long, value_name = "P_A", value_parser = parse_probability, allow_hyphen_values = true)]
    availability: f64,

    /// One-way latency eps in seconds (the control delay is 2 eps), >= 0.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds, allow_hyphen_values = true)]
    latency: f64,

    /// Message size S_bits in bits (the paper: 7 doubles = 448 bits).
    #[arg(long, value_name = "BITS", default_value_t = 448.0, value_parser = parse_bits, allow_hyphen_values = true)]
    message_bits: f64,

    /// Bitrate R_bitrate in bit/s, or a preset name: acars (2400),
    /// aeromacs (9.2e6), vdl2 (31500).
    #[arg(long, value_name = "BPS|PRESET", default_value = "2400", value_parser = parse_bitrate)]
    bitrate: Bitrate,

    /// Cycle rate lambda_on + lambda_off in 1/s (the paper: 1, so that
    /// lambda_on = P_A).
    #[arg(
        long,
        value_name = "PER_S",
        default_value_t = 1.0,
        conflicts_with = "mean_outage"
    )]
    cycle_rate: f64,

    /// Mean outage duration (1 / lambda_on) in seconds, instead of
    /// the cycle rate.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    mean_outage: Option<f64>,

    /// RCP specification to check against (built in: rcp240).
    #[arg(long, value_name = "NAME", default_value = "rcp240")]
    spec: String,

    /// Required communicability: also report the largest tolerable one-way
    /// latency and the smallest availability that meet it.
    #[arg(long, value_name = "P", value_parser = parse_probability, allow_hyphen_values = true)]
    required_communicability: Option<f64>,

    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

fn parse_probability(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("not a number: {e}"))?;
    Probability::new_named("value", v)
        .map(Probability::get)
        .map_err(|_| format!("must be a probability in [0, 1], got {}", Compact(v)))
}

fn parse_seconds(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("not a number: {e}"))?;
    Seconds::new(v).map(Seconds::get).map_err(|_| {
        format!(
            "must be a finite duration in [0, inf) s, got {}",
            Compact(v)
        )
    })
}

fn parse_bits(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("not a number: {e}"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "must be a finite size in [0, inf) bits, got {}",
            Compact(v)
        ))
    }
}

fn parse_bitrate(s: &str) -> std::result::Result<Bitrate, String> {
    if let Some(p) = BitratePreset::from_name(s) {
        return Ok(p.bitrate());
    }
    let names: Vec<&str> = BitratePreset::ALL.iter().map(|p| p.name()).collect();
    let v: f64 = s.parse().map_err(|_| {
        format!(
            "expected a bitrate in bit/s or one of {}, got `{s}`",
            names.join(", ")
        )
    })?;
    Bitrate::new(v).map_err(|_| format!("must be a finite bitrate in (0, inf) bit/s, got {v}"))
}

impl RcpArgs {
    /// The query of these flags.
    fn query(&self) -> Result<RcpQuery> {
        let family = match self.mean_outage {
            Some(t) => LinkFamily::mean_outage(t).context("invalid value for --mean-outage")?,
            None => LinkFamily::CycleRate(
                rcp_metrics::Rate::new_named("cycle_rate_per_s", self.cycle_rate)
                    .context("invalid value for --cycle-rate")?,
            ),
        };
        Ok(RcpQuery {
            availability: self.availability,
            latency_s: self.latency,
            message_bits: self.message_bits,
            bitrate: self.bitrate,
            family,
            spec: self.spec.clone(),
            required_communicability: self.required_communicability,
        })
    }
}

/// The library's error with the field written as the flag.
fn flag_error(e: &RcpQueryError) -> anyhow::Error {
    let flag = |field: &str| match field {
        "latency_s" => "--latency".to_string(),
        f => format!("--{}", f.replace('_', "-")),
    };
    match e {
        RcpQueryError::Value { field, source } => {
            anyhow::anyhow!("invalid value for {}: {source}", flag(field))
        }
        RcpQueryError::Spec { name, builtin } => anyhow::anyhow!(
            "invalid value for --spec: unknown specification `{name}` (built in: {builtin})"
        ),
        other => anyhow::anyhow!("{other}"),
    }
}

pub(crate) fn run(args: &RcpArgs) -> Result<()> {
    let q = args.query()?;
    let out = rcp_outcome(&q).map_err(|e| flag_error(&e))?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&to_json(&q, &out))?)?;
    } else {
        print_table(args, &out)?;
    }
    Ok(())
}

fn print_table(args: &RcpArgs, out: &RcpOutcome) -> Result<()> {
    let r = &out.rates;
    outln!("Two-state Markov C2 link")?;
    outln!(
        "  availability P_A                  {:.6}",
        r.availability().get()
    )?;
    outln!(
        "  lambda_on / lambda_off            {:.6} / {:.6} 1/s",
        r.lambda_on(),
        r.lambda_off()
    )?;
    outln!(
        "  mean on / off duration            {:.4} / {:.4} s",
        r.mean_on_duration_s(),
        r.mean_off_duration_s()
    )?;
    outln!(
        "  transaction time tau_msg          {:.6} s ({} bits at {} bit/s)",
        out.tau_msg.get(),
        args.message_bits,
        args.bitrate.bits_per_s()
    )?;
    outln!("  one-way latency eps               {:.6} s", out.eps.get())?;
    outln!(
        "  continuity P_C(tau_msg + eps)     {:.6}",
        out.continuity.get()
    )?;
    outln!(
        "  communicability P_comm            {:.6}",
        out.communicability.get()
    )?;
    if let Some((req, max_eps, min_pa)) = out.inverse {
        let eps = match max_eps {
            None => "unattainable (even at eps = 0)".to_owned(),
            Some(LatencyLimit::Unlimited) => "unlimited".to_owned(),
            Some(LatencyLimit::AtMost(s)) => format!("{:.6} s", s.get()),
        };
        outln!("  for P_comm >= {:.6}:", req.get())?;
        outln!("    largest one-way latency         {eps}")?;
        outln!("    smallest availability at eps    {:.6}", min_pa.get())?;
    }
    outln!()?;
    outln!(
        "Compliance with {} ({}), single attempt:",
        out.spec.name,
        out.spec.source
    )?;
    outln!(
        "  {:<27} {:>14} {:>16}  status",
        "criterion",
        "value",
        "requirement"
    )?;
    for c in &out.report.criteria {
        let value = c
            .value
            .map_or_else(|| "-".to_owned(), |v| format!("{v:.6}"));
        outln!(
            "  {:<27} {:>14} {:>2} {:>13}  {}",
            c.name,
            value,
            bound_str(c.bound),
            format!("{}", c.requirement),
            c.status.as_str()
        )?;
    }
    let verdict = if !out.report.complies() {
        "does not comply"
    } else if out.report.fully_assessed() {
        "complies"
    } else {
        "complies with every assessed criterion"
    };
    outln!("  => {verdict}")?;
    Ok(())
}
