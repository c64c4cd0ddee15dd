//! `rpas fly`: fly one mission with the C2 link in the loop, from the
//! simulator flags of `rpas sweep` (the same path from flags to settings),
//! or a row of a sweep again with `--from-sweep DIR --sample I`.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use commlink::LinkModel;
use mission_report::plot::{FlightFrame, flight_figure};
use mission_sim::{Outcome, SimSettings, Trajectory};
use mission_sweep::flight::{FlightError, FlightRequest, Flown, configuration, flight_json, fly};
use mission_sweep::{SampleResult, SimRunner, SimRunnerFactory, read_row};
use serde_json::{Value, json};

use crate::fly_output::{self, TrajectoryFormat};
use crate::output::{errln, outln};
use crate::sim_args::SimArgs;

/// Flags of `rpas fly`.
#[derive(Debug, Args)]
pub(crate) struct FlyArgs {
    /// A preset (`rpas missions` lists them) or a mission TOML file
    /// (default paper-s1).
    #[arg(long, value_name = "NAME|FILE")]
    mission: Option<String>,

    /// Link availability P_A in [0, 1] (default 1).
    #[arg(long, value_name = "P_A", allow_hyphen_values = true)]
    availability: Option<f64>,

    /// One-way latency eps in seconds, in [0, 10] (default 0), split into
    /// uplink and downlink by --latency-model (symmetric: eps both ways,
    /// control delay 2 eps).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    latency: Option<f64>,

    /// Uplink latency in seconds (overrides the split of --latency).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    uplink_latency: Option<f64>,

    /// Downlink latency in seconds (overrides the split of --latency).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    downlink_latency: Option<f64>,

    /// Master seed of the link trace (default 0).
    #[arg(long)]
    seed: Option<u64>,

    /// Monte Carlo sample index: the link trace is that of sample INDEX of
    /// the sweep seeded --seed; with --from-sweep, the row to fly again
    /// (default 0).
    #[arg(long, value_name = "INDEX", default_value_t = 0)]
    sample: u64,

    /// Fly row --sample of the sweep in DIR again, with the settings its
    /// manifest records (bit-identical to the row; the simulator flags,
    /// --mission, --availability, --latency and --seed come from the sweep).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["mission", "availability", "latency", "uplink_latency", "downlink_latency", "seed", "compat"])]
    from_sweep: Option<PathBuf>,

    /// Simulator settings (the flags of `rpas sweep`).
    #[command(flatten)]
    sim: SimArgs,

    /// Benchmark-compatible base settings: `aerobench` (on board, capture
    /// on the 1/30 s grid, 5 s flown after the last capture); simulator
    /// flags given as well override them.
    #[arg(long, value_name = "NAME")]
    compat: Option<String>,

    /// Print one JSON object.
    #[arg(long)]
    json: bool,

    /// Write the trajectory to this file: CSV (`.csv`) or Parquet
    /// (`.parquet`), by extension.
    #[arg(long, value_name = "FILE")]
    trajectory: Option<String>,

    /// Draw the flight (track, altitude, alpha, airspeed, controls, link
    /// mask) into this PNG (`.png`) or SVG (`.svg`) file.
    #[arg(long, value_name = "FILE")]
    plot: Option<String>,

    /// Output rate of the trajectory, Hz, in (0, 10000].
    #[arg(long, value_name = "HZ", default_value_t = 30.0)]
    rate: f64,
}

/// What to fly, the mission as given, and the sweep row it replays.
struct Flight {
    mission_arg: String,
    request: FlightRequest,
    row: Option<(PathBuf, SampleResult)>,
}

/// The flight the flags ask for.
fn flight_of_flags(args: &FlyArgs) -> Result<Flight> {
    let mission_arg = args.mission.clone().unwrap_or_else(|| "paper-s1".into());
    let base = match args.compat.as_deref() {
        None => None,
        Some("aerobench") => Some(SimSettings::aerobench()),
        Some(other) => bail!("--compat must be `aerobench`, got {other:?}"),
    };
    let factory = args.sim.factory_over(&mission_arg, base)?;
    let flag_error = |e: mission_sweep::flight::FlightError| match e {
        mission_sweep::flight::FlightError::Argument {
            field,
            value,
            allowed,
        } => {
            let flag = match field {
                "latency_s" => "--latency",
                "uplink_latency_s" => "--uplink-latency",
                "downlink_latency_s" => "--downlink-latency",
                _ => "--availability",
            };
            anyhow::anyhow!(
                "{flag} must be {allowed}, got {}",
                rcp_metrics::Compact(value)
            )
        }
        other => anyhow::Error::new(other),
    };
    let request = FlightRequest::new(
        factory,
        args.availability.unwrap_or(1.0),
        args.latency.unwrap_or(0.0),
        args.seed.unwrap_or(0),
        args.sample,
    )
    .and_then(|r| r.with_latencies(args.uplink_latency, args.downlink_latency))
    .map_err(flag_error)?;
    Ok(Flight {
        mission_arg,
        request,
        row: None,
    })
}

/// Row `args.sample` of the sweep in `dir`, with the sweep's settings.
fn flight_of_sweep(args: &FlyArgs, dir: &Path) -> Result<Flight> {
    if let Some(flag) = args.sim.given_flags().first() {
        bail!(
            "{flag} cannot be combined with --from-sweep: the sweep's manifest gives every setting"
        );
    }
    let (manifest, row) = read_row(dir, args.sample)
        .with_context(|| format!("--from-sweep {} --sample {}", dir.display(), args.sample))?;
    let factory = SimRunnerFactory::from_manifest(&manifest)
        .with_context(|| format!("--from-sweep {}", dir.display()))?;
    let (eps_up_s, eps_down_s) = factory.latency.split_s(row.spec.eps_s);
    Ok(Flight {
        mission_arg: manifest.fingerprint.mission.clone(),
        request: FlightRequest {
            factory,
            spec: row.spec,
            eps_up_s,
            eps_down_s,
        },
        row: Some((dir.to_path_buf(), row.result)),
    })
}

/// The outputs asked for, checked before flying.
struct Outputs {
    trajectory: Option<(String, TrajectoryFormat)>,
    plot: Option<String>,
}

fn outputs(args: &FlyArgs) -> Result<Outputs> {
    if !(args.rate > 0.0 && args.rate <= 10_000.0) {
        bail!(
            "--rate must be in (0, 10000] Hz, got {}",
            rcp_metrics::Compact(args.rate)
        );
    }
    let trajectory = match &args.trajectory {
        Some(p) => Some((p.clone(), TrajectoryFormat::of(p)?)),
        None => None,
    };
    if let Some(p) = &args.plot {
        let ext = Path::new(p)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !matches!(ext.as_deref(), Some("png" | "svg")) {
            bail!("--plot must name a .png or .svg file, got {p:?}");
        }
    }
    Ok(Outputs {
        trajectory,
        plot: args.plot.clone(),
    })
}

/// A sweep row flown again exactly as the sweep flew it (the sweep's runner
/// with its minimum-altitude trajectory), for the comparison with the row.
fn replay_row(flight: &Flight) -> Result<Option<SampleResult>> {
    if flight.row.is_none() {
        return Ok(None);
    }
    let mut runner: SimRunner = flight.request.factory.build_runner()?;
    let s = runner.fly_summary(&flight.request.spec)?;
    Ok(Some(runner.result_of(&s)))
}

pub(crate) fn run(args: &FlyArgs) -> Result<()> {
    // The output flags first: nothing is read or flown for a bad one.
    let out = outputs(args)?;
    let flight = match &args.from_sweep {
        Some(dir) => flight_of_sweep(args, dir)?,
        None => flight_of_flags(args)?,
    };
    let record = (out.trajectory.is_some() || out.plot.is_some()).then_some(args.rate);
    let replayed_row = replay_row(&flight)?;
    let flown = fly(&flight.request, record).map_err(|e| match e {
        // Its message is the simulator's: report that error alone, once.
        FlightError::Runner { source } => anyhow::Error::new(source),
        other => anyhow::Error::new(other),
    })?;
    if let (Some((path, format)), Some(t)) = (&out.trajectory, &flown.trajectory) {
        match format {
            TrajectoryFormat::Csv => write_csv(path, t)?,
            TrajectoryFormat::Parquet => fly_output::write_parquet(path, t)?,
        }
    }
    if let (Some(path), Some(t)) = (&out.plot, &flown.trajectory) {
        plot(&flight, &flown, path, t)?;
    }
    let row_check = match (&flight.row, &replayed_row) {
        (Some((dir, stored)), Some(again)) => Some((dir, stored, stored == again)),
        _ => None,
    };
    if let Some((dir, _, false)) = row_check {
        errln!(
            "warning: sample {} flown again differs from its row in {}",
            flight.request.spec.index,
            dir.display()
        )?;
    }
    if args.json {
        let mut v = flight_json(&flight.request, &flown);
        v["mission_arg"] = json!(flight.mission_arg);
        if let Some((dir, stored, matches)) = row_check {
            v["from_sweep"] = json!({
                "dir": dir.display().to_string(),
                "sample": flight.request.spec.index,
                "row": row_json(stored),
                "row_matches": matches,
            });
        }
        outln!("{v}")?;
    } else {
        print_text(&flight, &flown)?;
        if let Some((dir, _, matches)) = row_check {
            outln!(
                "sweep row      sample {} of {}: {}",
                flight.request.spec.index,
                dir.display(),
                if matches {
                    "flown again bit for bit"
                } else {
                    "DIFFERS from the stored row"
                }
            )?;
        }
    }
    Ok(())
}

fn write_csv(path: &str, traj: &Trajectory) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("cannot create {path}"))?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "{}", fly_output::COLUMNS.join(","))?;
    for r in &traj.rows {
        write!(w, "{}", r.t_s)?;
        for v in
            r.x.iter()
                .chain(&r.integrators)
                .chain(&r.references)
                .chain(&r.control)
        {
            write!(w, ",{v}")?;
        }
        writeln!(w, ",{},{}", u8::from(r.link_on), r.target)?;
    }
    w.flush()?;
    Ok(())
}

fn outcome_words(o: &Outcome) -> String {
    match o {
        Outcome::Success { completion_time_s } => format!("success at {completion_time_s:.2} s"),
        Outcome::Failure { reason, time_s } => {
            format!("failure at {time_s:.2} s ({})", reason.name())
        }
    }
}

fn plot(flight: &Flight, flown: &Flown, path: &str, t: &Trajectory) -> Result<()> {
    let mission = &flight.request.factory.mission;
    let title = format!(
        "{}: {}, P_A = {}, eps up {} s / down {} s: {}",
        mission.name,
        flight.request.factory.settings.autonomy.name(),
        flight.request.spec.p_a,
        flight.request.eps_up_s,
        flight.request.eps_down_s,
        outcome_words(&flown.summary.outcome)
    );
    let wps: Vec<(f64, f64, f64)> = mission
        .waypoints
        .iter()
        .map(|w| (w.east_ft, w.north_ft, w.alt_ft))
        .collect();
    let frame = FlightFrame {
        title: &title,
        waypoints_ft: &wps,
        capture_range_ft: mission.capture_range_ft,
    };
    flight_figure(Path::new(path), &frame, t).context("--plot")?;
    Ok(())
}

/// A sweep row as JSON (the columns of the sweep's Parquet files).
fn row_json(r: &SampleResult) -> Value {
    json!({
        "success": r.success,
        "completion_time_s": r.completion_time_s,
        "failure_reason": r.failure_reason.map(|k| k.as_str()),
        "end_time_s": r.end_time_s,
        "waypoints_reached": r.waypoints_reached,
        "min_altitude_ft": r.min_altitude_ft,
        "link_off_fraction": r.link_off_fraction,
    })
}

fn print_text(flight: &Flight, flown: &Flown) -> Result<()> {
    let mission = &flight.request.factory.mission;
    let s = &flown.summary;
    outln!("mission        {} ({})", mission.name, mission.description)?;
    outln!(
        "configuration  {}",
        configuration(&flight.request.factory.settings)
    )?;
    let link = &flight.request.factory.link;
    if !link.is_paper_default() {
        let measured: Vec<String> = link
            .measured
            .iter()
            .map(|m| {
                format!(
                    " ({}: on {:.1} % of its {} s, {} outages)",
                    m.source(),
                    100.0 * m.availability().get(),
                    m.duration_s(),
                    m.outages_s().len()
                )
            })
            .collect();
        let file = link.file.as_deref().unwrap_or("the mission file's [link]");
        outln!(
            "link file      {} link of {file}{}",
            link.spec.family(),
            measured.concat()
        )?;
    }
    outln!(
        "link           P_A = {}, eps up {} s, eps down {} s, seed {} sample {}",
        flight.request.spec.p_a,
        flight.request.eps_up_s,
        flight.request.eps_down_s,
        flight.request.spec.master_seed,
        flight.request.spec.index
    )?;
    match s.outcome {
        Outcome::Success { completion_time_s } => {
            outln!("outcome        success, completed at {completion_time_s:.3} s")?;
        }
        Outcome::Failure { reason, time_s } => {
            outln!("outcome        failure at {time_s:.3} s: {reason}")?;
        }
    }
    let list: Vec<String> = flown
        .waypoint_times_s
        .iter()
        .map(|t| format!("{t:.3}"))
        .collect();
    outln!(
        "waypoints      {}/{} captured at [{}] s",
        flown.waypoint_times_s.len(),
        mission.waypoints.len(),
        list.join(", ")
    )?;
    outln!(
        "link on        {:.1} % of the flight",
        100.0 * s.link_on_fraction
    )?;
    Ok(())
}
