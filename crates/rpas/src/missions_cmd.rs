//! `rpas missions`: list the built-in mission presets, or print one as a
//! mission file to start from (`--toml NAME`).

use anyhow::Result;
use clap::Args;
use mission_sim::mission::{Mission, PRESETS};
use serde_json::json;

use crate::output::{out, outln};

/// Flags of `rpas missions`.
#[derive(Debug, Args)]
pub(crate) struct MissionsArgs {
    /// Print one JSON array.
    #[arg(long)]
    json: bool,
    /// Print the preset (or mission file) NAME as a mission file to start
    /// from: `rpas missions --toml paper-s1 > my-mission.toml`.
    #[arg(long, value_name = "NAME", conflicts_with = "json")]
    toml: Option<String>,
}

pub(crate) fn run(args: &MissionsArgs) -> Result<()> {
    if let Some(name) = &args.toml {
        let m = Mission::load(name)?;
        out!("{}", m.to_toml()?)?;
        return Ok(());
    }
    let mut all = Vec::new();
    for name in PRESETS {
        let m = Mission::preset(name)?;
        if args.json {
            all.push(json!({
                "name": m.name,
                "description": m.description,
                "time_limit_s": m.time_limit_s,
                "capture_range_ft": m.capture_range_ft,
                "heading_rad": m.initial_state[5],
                "waypoints_east_north_alt_ft": m
                    .waypoints
                    .iter()
                    .map(|w| [w.east_ft, w.north_ft, w.alt_ft])
                    .collect::<Vec<_>>(),
                "autonomy": m.autonomy.name(),
                "lost_link": m.lost_link.name(),
                "arrival": m.arrival.name(),
            }));
        } else {
            outln!("{:<20} {}", m.name, m.description)?;
            let wps: Vec<String> = m
                .waypoints
                .iter()
                .map(|w| format!("({}, {}, {})", w.east_ft, w.north_ft, w.alt_ft))
                .collect();
            outln!(
                "{:<20} waypoints (east, north, alt ft): {}",
                "",
                wps.join(" ")
            )?;
            outln!(
                "{:<20} heading {:.4} rad, time limit {} s, default {} / {} / {} rule",
                "",
                m.initial_state[5],
                m.time_limit_s,
                m.autonomy.name(),
                m.lost_link.name(),
                m.arrival.name()
            )?;
        }
    }
    if args.json {
        outln!("{}", serde_json::Value::Array(all))?;
    }
    Ok(())
}
