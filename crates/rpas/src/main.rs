//! `rpas`: the command-line program of the rpas-c2 toolkit.
//!
//! Subcommands:
//! - `rpas rcp`: the closed-form Required Communication Performance metrics
//!   of a two-state Markov C2 link and a compliance table against an RCP
//!   specification.
//! - `rpas fly`: fly one mission with the link in the loop; `rpas
//!   missions`: list the mission presets.
//! - `rpas trim`, `rpas lqr`: trim of the F-16 and the LQR inner-loop
//!   design.
//! - `rpas sweep`, `rpas merge`, `rpas status`, `rpas compare`: Monte Carlo
//!   sweeps (sharded by `K/M` or a Slurm job array), their shards merged,
//!   their progress, and two sweeps compared row for row.
//! - `rpas rare`: failure probabilities too small for plain Monte Carlo
//!   (importance sampling of the link's outages) and the vulnerability
//!   scan.
//!
//! Bad flags (unknown, malformed or out of range) print a message naming the
//! flag and the allowed range and exit with code 2; a failure of the file
//! system (a file that cannot be read or written) exits with code 1;
//! `rpas compare` exits with code 3 when the sweeps' rows differ. Output
//! whose reader has gone (`rpas missions | head -1`) ends the program
//! quietly with status 0.

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod compare_cmd;
mod design_cmd;
mod envelope_cmd;
mod fly_cmd;
mod fly_output;
mod link_cmd;
mod margins_cmd;
mod margins_plot;
mod merge_cmd;
mod missions_cmd;
mod output;
mod rare_cmd;
mod rcp_cmd;
mod report_cmd;
mod sim_args;
mod status_cmd;
mod sweep_cmd;

/// How the C2 link's latency and loss change the chance that a remotely
/// piloted aircraft completes its mission.
#[derive(Debug, Parser)]
#[command(name = "rpas", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Closed-form RCP metrics of a two-state Markov link: availability,
    /// continuity, communicability, transaction time and RCP compliance.
    Rcp(rcp_cmd::RcpArgs),
    /// RCP metrics of any link (a link file: docs/links.md): availability,
    /// continuity, communicability and outage statistics of its record or
    /// of a long sampled trace.
    Link(link_cmd::LinkArgs),
    /// Fly one mission with the C2 link in the loop and print the outcome.
    Fly(fly_cmd::FlyArgs),
    /// List the built-in mission presets.
    Missions(missions_cmd::MissionsArgs),
    /// Steady-flight trim of the F-16 (level, climb, turn or pull-up).
    Trim(design_cmd::TrimArgs),
    /// The benchmark's LQR inner-loop design at a trim point and weights.
    Lqr(design_cmd::LqrArgs),
    /// Stability and delay margins of the LQR inner loop (elevator,
    /// aileron, rudder, lateral, all inputs) at a design point.
    Margins(margins_cmd::MarginsArgs),
    /// Monte Carlo sweep over (P_A, eps) into Parquet chunks and a manifest
    /// (resumable, shardable, bit-identical on any thread count).
    Sweep(sweep_cmd::SweepArgs),
    /// Combine the shards of a sweep (`rpas sweep --shard K/M`) into one.
    Merge(merge_cmd::MergeArgs),
    /// Progress of a sweep or of its shard directories: samples done, rate,
    /// ETA per shard, and the shards still incomplete.
    Status(status_cmd::StatusArgs),
    /// Compare two complete sweeps row for row, bit for bit (exit code 3
    /// when they differ).
    Compare(compare_cmd::CompareArgs),
    /// Envelopes of a sweep: success and completion-time histograms with
    /// Wilson intervals, communicability, maximum tolerable latency; CSV,
    /// JSON and figures.
    Envelope(envelope_cmd::EnvelopeArgs),
    /// Failure probability at one or more (P_A, eps) cells by importance
    /// sampling of the link's outages (down to 1e-5 and below), with its
    /// diagnostics and the vulnerability scan d*(t0).
    Rare(rare_cmd::RareArgs),
    /// Sweep, envelopes and figures of remote-pilot and remote-autopilot on
    /// the same samples, into a folder with an index.html.
    Report(report_cmd::ReportArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Rcp(args) => rcp_cmd::run(&args),
        Command::Link(args) => link_cmd::run(&args),
        Command::Fly(args) => fly_cmd::run(&args),
        Command::Missions(args) => missions_cmd::run(&args),
        Command::Trim(args) => design_cmd::run_trim(&args),
        Command::Lqr(args) => design_cmd::run_lqr(&args),
        Command::Margins(args) => margins_cmd::run(&args),
        Command::Sweep(args) => sweep_cmd::run_cmd(&args),
        Command::Merge(args) => merge_cmd::run(&args),
        Command::Status(args) => status_cmd::run(&args),
        Command::Compare(args) => compare_cmd::run(&args),
        Command::Envelope(args) => envelope_cmd::run(&args),
        Command::Report(args) => report_cmd::run(&args),
        Command::Rare(args) => rare_cmd::run(&args),
    };
    match result.and_then(|()| output::flush_stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of stdout or stderr has gone (`| head -1`): nothing
        // more can be shown, and nothing went wrong (as `rg` does).
        Err(e) if output::is_pipe_closed(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // Nowhere left to report a failure to write to stderr.
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            exit_code(&e)
        }
    }
}

/// 1 for a failure of the file system (a file that cannot be read or
/// written, a full disk), 2 for bad input (a flag, a value out of range, a
/// malformed mission file or sweep), 3 for sweeps whose rows differ
/// (`rpas compare`).
fn exit_code(e: &anyhow::Error) -> ExitCode {
    if e.downcast_ref::<compare_cmd::RowsDiffer>().is_some() {
        return ExitCode::from(3);
    }
    let io = e
        .chain()
        .any(|cause| cause.downcast_ref::<std::io::Error>().is_some());
    ExitCode::from(if io { 1 } else { 2 })
}
