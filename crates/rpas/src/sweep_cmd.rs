//! `rpas sweep`: a Monte Carlo sweep over `(P_A, eps)` into a directory of
//! Parquet chunks and a manifest.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use mission_sweep::{
    Design, GridDesign, Progress, RunnerFactory, Shard, SweepOutcome, SweepSettings,
    SyntheticRunnerFactory, UniformDesign, run_sweep,
};

use crate::output::errln;
use crate::sim_args::SimArgs;

/// Which sample design to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum DesignKind {
    /// The paper's: `P_A ~ U(pa-min, pa-max)`, `eps ~ U(eps-min, eps-max)`
    /// on grids of `pa-step` and `eps-step`.
    Paper,
    /// Every cell of `--pa-values x --eps-values`, `--replicates` times.
    Grid,
}

/// What flies each sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum RunnerKind {
    /// The closed-loop F-16 simulator.
    Simulator,
    /// A synthetic test double (invented outcomes for testing the sweep
    /// machinery; never results).
    Synthetic,
}

/// The design and runner flags shared by `rpas sweep` and `rpas report`.
#[derive(Debug, Clone, Args)]
pub(crate) struct DesignArgs {
    /// Mission preset or TOML file.
    #[arg(long, default_value = "paper-s1")]
    pub(crate) mission: String,

    /// Master seed S: sample i depends only on (S, i).
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,

    /// Sample design.
    #[arg(long, value_enum, default_value_t = DesignKind::Paper)]
    pub(crate) design: DesignKind,

    /// Lowest availability P_A (paper design), in [0, 1].
    #[arg(long, default_value_t = 0.5)]
    pub(crate) pa_min: f64,
    /// Highest availability P_A (paper design), in [pa-min, 1].
    #[arg(long, default_value_t = 1.0)]
    pub(crate) pa_max: f64,
    /// Availability grid step (paper design), > 0.
    #[arg(long, default_value_t = 1e-3)]
    pub(crate) pa_step: f64,
    /// Lowest one-way latency eps in s (paper design), >= 0.
    #[arg(long, default_value_t = 0.0)]
    pub(crate) eps_min: f64,
    /// Highest one-way latency eps in s (paper design), >= eps-min.
    #[arg(long, default_value_t = 0.1)]
    pub(crate) eps_max: f64,
    /// Latency grid step in s (paper design), > 0.
    #[arg(long, default_value_t = 1e-3)]
    pub(crate) eps_step: f64,

    /// Availabilities of a grid design, comma-separated, each in [0, 1].
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.7,0.9,1")]
    pub(crate) pa_values: Vec<f64>,
    /// Latencies (s) of a grid design, comma-separated, each >= 0.
    #[arg(long, value_delimiter = ',', default_value = "0,0.05,0.1")]
    pub(crate) eps_values: Vec<f64>,
    /// Samples per grid cell, >= 1.
    #[arg(long, default_value_t = 100)]
    pub(crate) replicates: u64,

    /// Samples per Parquet chunk, in 1..=10000000.
    #[arg(long, default_value_t = 1024)]
    pub(crate) chunk_size: u64,
    /// Worker threads (0: one per core). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub(crate) threads: usize,

    /// What flies each sample.
    #[arg(long, value_enum, default_value_t = RunnerKind::Simulator)]
    pub(crate) runner: RunnerKind,
    /// Sleep per sample of the synthetic runner, in microseconds (lets tests
    /// interrupt a sweep).
    #[arg(long, default_value_t = 0, hide = true)]
    pub(crate) synthetic_sleep_us: u64,

    /// Simulator settings (autonomy split, lost-link policy, arrival rule,
    /// station, latency model, link family, integrator, capture).
    #[command(flatten)]
    pub(crate) sim: SimArgs,
}

impl DesignArgs {
    pub(crate) fn design(&self) -> Design {
        match self.design {
            DesignKind::Paper => Design::Uniform(UniformDesign {
                pa_min: self.pa_min,
                pa_max: self.pa_max,
                pa_step: self.pa_step,
                eps_min_s: self.eps_min,
                eps_max_s: self.eps_max,
                eps_step_s: self.eps_step,
            }),
            DesignKind::Grid => Design::Grid(GridDesign {
                pa_values: self.pa_values.clone(),
                eps_values_s: self.eps_values.clone(),
                replicates: self.replicates,
            }),
        }
    }

    pub(crate) fn settings(&self, samples: Option<u64>, shard: Shard) -> Result<SweepSettings> {
        let design = self.design();
        let samples = match (samples, design.natural_samples()) {
            (Some(n), _) => n,
            (None, Some(n)) => n,
            (None, None) => 1000,
        };
        let settings = SweepSettings {
            design,
            samples,
            master_seed: self.seed,
            chunk_size: self.chunk_size,
            threads: self.threads,
            shard,
        };
        settings.validate()?;
        Ok(settings)
    }
}

/// Flags of `rpas sweep`.
#[derive(Debug, Args)]
pub(crate) struct SweepArgs {
    #[command(flatten)]
    pub(crate) design: DesignArgs,

    /// Number of samples of the whole sweep (default: 1000, or cells x
    /// replicates for a grid design).
    #[arg(long)]
    pub(crate) samples: Option<u64>,

    /// Output directory (chunks/ and manifest.json).
    #[arg(long)]
    pub(crate) out: PathBuf,

    /// Continue an interrupted sweep in --out: keep its chunks, run the rest
    /// (an empty --out starts the sweep).
    #[arg(long)]
    pub(crate) resume: bool,

    /// Run only shard K of M (1-based), or `slurm`: the shard of this Slurm
    /// job-array task (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of
    /// SLURM_ARRAY_TASK_COUNT), which implies --resume so that a requeued
    /// task continues its shard. Combine the shards with `rpas merge`.
    #[arg(long, value_name = "K/M|slurm", value_parser = parse_shard)]
    pub(crate) shard: Option<ShardArg>,

    /// No progress bar or summary.
    #[arg(long)]
    pub(crate) quiet: bool,
}

/// Where `rpas sweep` takes its shard from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ShardArg {
    /// `--shard K/M`.
    Fixed(Shard),
    /// `--shard slurm`: the variables of a Slurm job-array task.
    Slurm,
}

impl ShardArg {
    /// The shard: as given, or read from the Slurm variables (an error
    /// naming the variable outside a contiguous job array).
    fn resolve(self) -> Result<Shard> {
        Ok(match self {
            Self::Fixed(shard) => shard,
            Self::Slurm => Shard::from_slurm_env(|name| std::env::var(name).ok())?,
        })
    }
}

fn parse_shard(s: &str) -> std::result::Result<ShardArg, String> {
    if s.trim().eq_ignore_ascii_case("slurm") {
        return Ok(ShardArg::Slurm);
    }
    Shard::parse(s)
        .map(ShardArg::Fixed)
        .map_err(|e| format!("{e} (or slurm)"))
}

/// An indicatif progress bar with rate and ETA, hidden when stderr is not a
/// terminal.
pub(crate) struct Bar(ProgressBar);

impl Bar {
    pub(crate) fn new(quiet: bool, label: &str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
        if quiet || !std::io::stderr().is_terminal() {
            bar.set_draw_target(ProgressDrawTarget::hidden());
        }
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} {per_sec} ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar.set_prefix(label.to_string());
        Self(bar)
    }
}

impl Progress for Bar {
    fn start(&self, total: u64, done: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
        self.0.reset_eta();
    }
    fn advance(&self, samples: u64) {
        self.0.inc(samples);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// Runs one sweep with the runner the flags choose.
pub(crate) fn sweep_into(
    design: &DesignArgs,
    settings: &SweepSettings,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<SweepOutcome> {
    match design.runner {
        RunnerKind::Synthetic => {
            let factory = SyntheticRunnerFactory {
                sleep_us: design.synthetic_sleep_us,
                ..SyntheticRunnerFactory::default()
            };
            run(out, settings, &factory, &design.mission, resume, progress)
        }
        RunnerKind::Simulator => {
            let factory = design.sim.factory(&design.mission)?;
            run(out, settings, &factory, &design.mission, resume, progress)
        }
    }
}

fn run<F: RunnerFactory>(
    out: &Path,
    settings: &SweepSettings,
    factory: &F,
    mission: &str,
    resume: bool,
    progress: &dyn Progress,
) -> Result<SweepOutcome> {
    run_sweep(out, settings, factory, mission, resume, progress)
        .with_context(|| format!("sweep into {}", out.display()))
}

/// `rpas sweep`.
///
/// Under `--shard slurm` the sweep resumes whatever of its shard `--out`
/// already holds (a requeued or restarted task), and still refuses a
/// directory holding another sweep or shard, naming the field that differs.
pub(crate) fn run_cmd(args: &SweepArgs) -> Result<()> {
    let shard_arg = args.shard.unwrap_or(ShardArg::Fixed(Shard::default()));
    let shard = shard_arg.resolve()?;
    let from_slurm = shard_arg == ShardArg::Slurm;
    let settings = args.design.settings(args.samples, shard)?;
    if from_slurm && !args.quiet {
        errln!(
            "shard {shard} from the Slurm job array (SLURM_ARRAY_TASK_ID = {}); resuming {} if it holds this shard",
            std::env::var("SLURM_ARRAY_TASK_ID").unwrap_or_default(),
            args.out.display()
        )?;
    }
    let bar = Bar::new(args.quiet, "sweep");
    let resume = args.resume || from_slurm;
    let outcome = sweep_into(&args.design, &settings, &args.out, resume, &bar)?;
    if !args.quiet {
        #[allow(clippy::cast_precision_loss)]
        let rate = if outcome.elapsed_s > 0.0 {
            outcome.samples_run as f64 / outcome.elapsed_s
        } else {
            0.0
        };
        errln!(
            "sweep {} shard {shard}: {} samples run in {:.1} s ({rate:.0} samples/s), {} chunks written, {} kept; {}",
            outcome.sweep_id,
            outcome.samples_run,
            outcome.elapsed_s,
            outcome.chunks_written,
            outcome.chunks_found,
            if outcome.complete {
                "complete"
            } else {
                "incomplete"
            },
        )?;
        if args.design.runner == RunnerKind::Synthetic {
            errln!(
                "note: --runner synthetic is a test double; its outcomes are not simulation results"
            )?;
        }
    }
    Ok(())
}
