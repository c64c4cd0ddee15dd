//! `sweep-audit`: release-mode measurements of the simulator sweep that are
//! too slow for debug tests (run with `cargo run --release -p rpas
//! --bin sweep-audit -- MODE ...`).
//!
//! - `throughput --samples N --threads T`: a `paper-s1` sweep (paper design)
//!   through the real driver into a scratch directory; prints samples/s and
//!   the projected time of the paper's 1,124,413 samples.
//! - `profile --samples N`: flies N samples on one thread and reports where
//!   the time goes: right-hand-side evaluations, steps, time per evaluation,
//!   the slowest samples.
//! - `audit --samples N`: the accuracy audit of issue 7: every sample flown
//!   with the default tolerance and with a tenfold tighter one; outcomes
//!   must be equal and completion times within 1 ms, except for borderline
//!   runs (closest approach to the first waypoint not captured within 1 ft
//!   of the capture range, a capture at a closing speed below 1 ft/s, or a
//!   completion or a departure from the envelope within 1 ms before the
//!   time limit), which are counted and listed. A run whose completion
//!   differs by more than 1 ms is flown once more at the tight tolerance
//!   with the initial airspeed scaled by `1 + rtol`: if that alone moves
//!   the completion by more than 1 ms the run is reported as
//!   ill-conditioned (the mission itself, not the tolerance, limits it).

use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use mission_sim::integrate::Method;
use mission_sim::mission::Mission;
use mission_sweep::{
    Design, NoProgress, RunnerFactory, SampleSpec, SimRunner, SimRunnerFactory, SweepSettings,
    run_sweep,
};

/// The paper's full sweep size.
const PAPER_SAMPLES: f64 = 1_124_413.0;

#[derive(Debug, Parser)]
#[command(name = "sweep-audit")]
struct Cli {
    /// Mission preset or TOML file.
    #[arg(long, default_value = "paper-s1", global = true)]
    mission: String,
    /// Master seed.
    #[arg(long, default_value_t = 0, global = true)]
    seed: u64,
    /// Autonomy split (default: the mission's).
    #[arg(long, global = true)]
    autonomy: Option<String>,
    /// Dormand-Prince rtol = atol of the default settings (default: the
    /// simulator's default).
    #[arg(long, global = true)]
    tol: Option<f64>,
    #[command(subcommand)]
    mode: Mode,
}

#[derive(Debug, Subcommand)]
enum Mode {
    /// Sweep throughput through the real driver.
    Throughput {
        /// Samples.
        #[arg(long, default_value_t = 4000)]
        samples: u64,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Samples per chunk.
        #[arg(long, default_value_t = 64)]
        chunk_size: u64,
    },
    /// Where the time goes, on one thread.
    Profile {
        /// Samples.
        #[arg(long, default_value_t = 500)]
        samples: u64,
    },
    /// Latency blockage: outcomes at `P_A = 1` on an eps grid, with the
    /// default settings and with the step halved (tolerances / 32 for the
    /// 5th-order Dormand-Prince, and `h_max` halved).
    Blockage {
        /// Lowest eps, s.
        #[arg(long, default_value_t = 0.0)]
        eps_min: f64,
        /// Highest eps, s.
        #[arg(long, default_value_t = 0.1)]
        eps_max: f64,
        /// Grid step, s.
        #[arg(long, default_value_t = 0.001)]
        eps_step: f64,
    },
    /// One sample flown at tolerances 1e-5 .. 1e-11: outcome, capture times
    /// and steps, to see which tolerance a result has converged at.
    Converge {
        /// Sample index.
        #[arg(long)]
        index: u64,
        /// Also fly at 1e-11 with the initial airspeed scaled by
        /// `1 + perturb`: the mission's own sensitivity, to compare with the
        /// tolerance's effect.
        #[arg(long)]
        perturb: Option<f64>,
        /// Fly this availability instead of the sample's.
        #[arg(long)]
        p_a: Option<f64>,
        /// Fly this latency (s) instead of the sample's.
        #[arg(long)]
        eps: Option<f64>,
    },
    /// Default tolerance vs a tenfold tighter one.
    Audit {
        /// Samples.
        #[arg(long, default_value_t = 1000)]
        samples: u64,
        /// Tightening factor of rtol and atol.
        #[arg(long, default_value_t = 10.0)]
        factor: f64,
    },
}

fn factory(cli: &Cli) -> Result<SimRunnerFactory> {
    let mission = Mission::load(&cli.mission).context("--mission")?;
    let mut f = SimRunnerFactory::new(mission);
    if let Some(a) = &cli.autonomy {
        f.settings.autonomy = mission_sim::mission::parse_autonomy("--autonomy", a)?;
    }
    if let Some(tol) = cli.tol {
        if let Method::Dopri5 { h_max_s, .. } = f.settings.method {
            f.settings.method = Method::Dopri5 {
                rtol: tol,
                atol: tol,
                h_max_s,
            };
        }
        f.settings.validate().context("--tol")?;
    }
    Ok(f)
}

/// `method` with its tolerances divided by `tol_div` and its largest step
/// multiplied by `h_mul`; RK4's fixed step is divided by `tol_div`.
fn scaled(method: Method, tol_div: f64, h_mul: f64) -> Method {
    match method {
        Method::Dopri5 {
            rtol,
            atol,
            h_max_s,
        } => Method::Dopri5 {
            rtol: rtol / tol_div,
            atol: atol / tol_div,
            h_max_s: h_max_s * h_mul,
        },
        Method::Rk4 { h_s } => Method::Rk4 { h_s: h_s / tol_div },
    }
}

fn specs(seed: u64, samples: u64) -> Result<Vec<SampleSpec>> {
    let design = Design::default();
    (0..samples).map(|i| Ok(design.spec(seed, i)?)).collect()
}

#[allow(clippy::cast_precision_loss, reason = "counts far below 2^52")]
fn main() -> Result<()> {
    let cli = Cli::parse();
    let f = factory(&cli)?;
    match cli.mode {
        Mode::Throughput {
            samples,
            threads,
            chunk_size,
        } => {
            let dir = std::env::temp_dir().join(format!("sweep-audit-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            let settings = SweepSettings {
                samples,
                master_seed: cli.seed,
                chunk_size,
                threads,
                ..SweepSettings::default()
            };
            let out = run_sweep(&dir, &settings, &f, &cli.mission, false, &NoProgress)?;
            std::fs::remove_dir_all(&dir)?;
            let rate = out.samples_run as f64 / out.elapsed_s;
            println!(
                "throughput mission={} autonomy={} threads={} samples={} elapsed_s={:.2} samples_per_s={:.1} projected_paper_size_s={:.0} ({:.1} min)",
                cli.mission,
                f.settings.autonomy.name(),
                if threads == 0 {
                    rayon::current_num_threads()
                } else {
                    threads
                },
                out.samples_run,
                out.elapsed_s,
                rate,
                PAPER_SAMPLES / rate,
                PAPER_SAMPLES / rate / 60.0
            );
        }
        Mode::Profile { samples } => {
            let mut r: SimRunner = f.build().map_err(|e| anyhow::anyhow!("{e}"))?;
            let specs = specs(cli.seed, samples)?;
            let mut rows = Vec::new();
            let t_all = Instant::now();
            for s in &specs {
                let t0 = Instant::now();
                let sum = r.fly_summary(s)?;
                rows.push((t0.elapsed().as_secs_f64(), *s, sum));
            }
            let total_s = t_all.elapsed().as_secs_f64();
            let evals: u64 = rows.iter().map(|x| x.2.rhs_evaluations).sum();
            let acc: u64 = rows.iter().map(|x| x.2.steps_accepted).sum();
            let rej: u64 = rows.iter().map(|x| x.2.steps_rejected).sum();
            let redone: u64 = rows.iter().map(|x| x.2.steps_redone).sum();
            let passes: u64 = rows.iter().map(|x| x.2.corrector_passes).sum();
            let search: u64 = rows.iter().map(|x| x.2.event_search_evaluations).sum();
            let succ = rows.iter().filter(|x| x.2.outcome.is_success()).count();
            let sim_time: f64 = rows
                .iter()
                .map(|x| match x.2.outcome {
                    mission_sim::Outcome::Success { completion_time_s } => completion_time_s,
                    mission_sim::Outcome::Failure { time_s, .. } => time_s,
                })
                .sum();
            println!(
                "profile mission={} autonomy={} samples={samples} successes={succ} wall_s={total_s:.3} samples_per_s_1thread={:.1}",
                cli.mission,
                f.settings.autonomy.name(),
                samples as f64 / total_s
            );
            println!(
                "  rhs_evals={evals} ({:.0}/sample) steps_accepted={acc} ({:.0}/sample) rejected={rej} simulated_s={sim_time:.0} ({:.1}/sample) ns_per_rhs_eval={:.0} evals_per_simulated_s={:.0}",
                evals as f64 / samples as f64,
                acc as f64 / samples as f64,
                sim_time / samples as f64,
                1e9 * total_s / evals as f64,
                evals as f64 / sim_time
            );
            // Dormand-Prince: 6 new evaluations per attempted step (FSAL).
            let share = |n: u64| 100.0 * n as f64 / evals as f64;
            println!(
                "  evaluations: accepted steps {:.1}%, rejected steps {:.1}%, steps redone at events {:.1}%, corrector passes {:.1}%, saturation-switch search {:.1}%, other {:.1}%",
                share(6 * acc),
                share(6 * rej),
                share(6 * redone),
                share(6 * passes),
                share(search),
                100.0 - share(6 * (acc + rej + redone + passes) + search)
            );
            rows.sort_by(|a, b| b.0.total_cmp(&a.0));
            let top: f64 = rows.iter().take(rows.len() / 100 + 1).map(|x| x.0).sum();
            println!(
                "  slowest 1% of samples take {:.1}% of the time; slowest:",
                100.0 * top / total_s
            );
            for (t, s, sum) in rows.iter().take(8) {
                println!(
                    "    i={} P_A={:.3} eps={:.3} wall_ms={:.1} evals={} accepted={} rejected={} outcome={:?}",
                    s.index,
                    s.p_a,
                    s.eps_s,
                    1e3 * t,
                    sum.rhs_evaluations,
                    sum.steps_accepted,
                    sum.steps_rejected,
                    sum.outcome
                );
            }
        }
        Mode::Blockage {
            eps_min,
            eps_max,
            eps_step,
        } => {
            let mut half = f.clone();
            // Halving the step: a 5th-order method's tolerances / 2^5 and
            // h_max halved; RK4's step halved.
            half.settings.method = match f.settings.method {
                Method::Rk4 { .. } => scaled(f.settings.method, 2.0, 1.0),
                Method::Dopri5 { .. } => scaled(f.settings.method, 32.0, 0.5),
            };
            let n = ((eps_max - eps_min) / eps_step).round();
            if !(n.is_finite() && (0.0..=100_000.0).contains(&n)) {
                anyhow::bail!("--eps-step: the grid must have at most 100000 points");
            }
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let n = n as u64;
            for (label, fac) in [("default", &f), ("half-step", &half)] {
                let mut r: SimRunner = fac.build().map_err(|e| anyhow::anyhow!("{e}"))?;
                let mut pattern = String::new();
                let mut ok = Vec::new();
                for k in 0..=n {
                    let eps = eps_min + eps_step * k as f64;
                    let s = SampleSpec {
                        index: 0,
                        p_a: 1.0,
                        eps_s: eps,
                        master_seed: cli.seed,
                    };
                    let sum = r.fly_summary(&s)?;
                    let good = sum.outcome.is_success();
                    pattern.push(if good { 'S' } else { '.' });
                    ok.push((eps, good, sum.outcome));
                }
                // Non-monotone: a success at a larger eps than a failure.
                let first_fail = ok.iter().position(|x| !x.1);
                let late_successes: Vec<f64> = first_fail
                    .map(|i| ok[i..].iter().filter(|x| x.1).map(|x| x.0).collect())
                    .unwrap_or_default();
                println!(
                    "blockage {label} mission={} autonomy={} P_A=1 eps={eps_min}..{eps_max} step {eps_step}: {pattern}",
                    cli.mission,
                    fac.settings.autonomy.name()
                );
                println!(
                    "  first failure at eps={:?}; successes after it: {} at eps={:?}",
                    first_fail.map(|i| ok[i].0),
                    late_successes.len(),
                    late_successes
                        .iter()
                        .map(|e| format!("{e:.3}"))
                        .collect::<Vec<_>>()
                );
            }
        }
        Mode::Converge {
            index,
            perturb,
            p_a,
            eps,
        } => {
            let mut spec = Design::default().spec(cli.seed, index)?;
            spec.p_a = p_a.unwrap_or(spec.p_a);
            spec.eps_s = eps.unwrap_or(spec.eps_s);
            println!(
                "sample i={index} P_A={:.3} eps={:.3} mission={} autonomy={}",
                spec.p_a,
                spec.eps_s,
                cli.mission,
                f.settings.autonomy.name()
            );
            let mut trajs: Vec<Vec<[f64; 13]>> = Vec::new();
            for k in 5..=11 {
                let tol = 10f64.powi(-k);
                let mut g = f.clone();
                g.settings.method = Method::Dopri5 {
                    rtol: tol,
                    atol: tol,
                    h_max_s: 0.5,
                };
                let mut r: SimRunner = g.build().map_err(|e| anyhow::anyhow!("{e}"))?;
                let sum = r.fly_summary(&spec)?;
                let times: Vec<String> = r
                    .simulator()
                    .waypoint_times_s()
                    .iter()
                    .map(|t| format!("{t:.6}"))
                    .collect();
                println!(
                    "  tol=1e-{k}: {:?} captures=[{}] accepted={} rejected={} evals={}",
                    sum.outcome,
                    times.join(", "),
                    sum.steps_accepted,
                    sum.steps_rejected,
                    sum.rhs_evaluations
                );
                trajs.push(r.trajectory().rows.iter().map(|row| row.x).collect());
            }
            // Where the runs part from the tightest: position gap (ft) on
            // the 10 Hz grid.
            let best = &trajs[trajs.len() - 1];
            for (k, tr) in trajs.iter().enumerate() {
                let mut line = String::new();
                let mut next = 1e-6;
                for (i, (a, b)) in tr.iter().zip(best).enumerate() {
                    let d =
                        ((a[9] - b[9]).powi(2) + (a[10] - b[10]).powi(2) + (a[11] - b[11]).powi(2))
                            .sqrt();
                    while d > next && next < 1e3 {
                        line.push_str(&format!(" {next:.0e}ft@{:.1}s", i as f64 / 10.0));
                        next *= 10.0;
                    }
                }
                println!(
                    "  tol=1e-{} vs 1e-11, first time the position gap exceeds:{line}",
                    k + 5
                );
            }
            if let Some(p) = perturb {
                let mut g = f.clone();
                g.settings.method = Method::Dopri5 {
                    rtol: 1e-11,
                    atol: 1e-11,
                    h_max_s: 0.5,
                };
                g.mission.initial_state[f16_dynamics::idx::VT] *= 1.0 + p;
                let mut r: SimRunner = g.build().map_err(|e| anyhow::anyhow!("{e}"))?;
                let sum = r.fly_summary(&spec)?;
                println!(
                    "  tol=1e-11, initial airspeed x (1 + {p:e}): {:?} captures={:?}",
                    sum.outcome,
                    r.simulator().waypoint_times_s()
                );
            }
        }
        Mode::Audit { samples, factor } => {
            let mut tight = f.clone();
            tight.settings.method = scaled(f.settings.method, factor, 1.0);
            let mut a: SimRunner = f.build().map_err(|e| anyhow::anyhow!("{e}"))?;
            let mut b: SimRunner = tight.build().map_err(|e| anyhow::anyhow!("{e}"))?;
            // The mission's own conditioning: the tight run again with the
            // initial airspeed scaled by (1 + rtol), a perturbation the size
            // of one step's allowed error.
            let rel = match f.settings.method {
                Method::Dopri5 { rtol, .. } => rtol,
                Method::Rk4 { .. } => 1e-9,
            };
            let mut perturbed = tight.clone();
            perturbed.mission.initial_state[f16_dynamics::idx::VT] *= 1.0 + rel;
            let mut c: SimRunner = perturbed.build().map_err(|e| anyhow::anyhow!("{e}"))?;
            let mut ill = 0;
            let range = f.mission.capture_range_ft;
            let limit = f.mission.time_limit_s;
            let (mut equal, mut within, mut borderline, mut flips, mut late) = (0, 0, 0, 0, 0);
            let mut max_dt: f64 = 0.0;
            let mut successes = 0;
            for s in specs(cli.seed, samples)? {
                let x = a.fly_summary(&s)?;
                let y = b.fly_summary(&s)?;
                let border = |r: &mission_sim::RunSummary| {
                    use mission_sim::{FailureReason, Outcome};
                    let near_limit = match r.outcome {
                        // A departure in the last instant before the limit.
                        Outcome::Failure { reason, time_s } => {
                            reason != FailureReason::TimeLimit && limit - time_s < 1e-3
                        }
                        // Completed in the last instant before the limit.
                        Outcome::Success { completion_time_s } => limit - completion_time_s < 1e-3,
                    };
                    (r.closest_miss_ft - range).abs() < 1.0
                        || r.min_capture_closing_speed_ftps < 1.0
                        || near_limit
                };
                let is_border = border(&x) || border(&y);
                if is_border {
                    borderline += 1;
                }
                let same = x.outcome.is_success() == y.outcome.is_success()
                    && x.outcome.failure_reason().map(|r| r.name())
                        == y.outcome.failure_reason().map(|r| r.name());
                if same {
                    equal += 1;
                } else {
                    flips += 1;
                    println!(
                        "  outcome differs (borderline={is_border}): i={} P_A={:.3} eps={:.3} default={:?} tight={:?}",
                        s.index, s.p_a, s.eps_s, x.outcome, y.outcome
                    );
                }
                if let (Some(ta), Some(tb)) =
                    (x.outcome.completion_time_s(), y.outcome.completion_time_s())
                {
                    successes += 1;
                    let d = (ta - tb).abs();
                    max_dt = max_dt.max(d);
                    if d <= 1e-3 {
                        within += 1;
                    } else {
                        late += 1;
                        let z = c.fly_summary(&s)?;
                        let own = z
                            .outcome
                            .completion_time_s()
                            .map_or(f64::INFINITY, |tz| (tz - tb).abs());
                        let ill_conditioned = own > 1e-3;
                        if ill_conditioned {
                            ill += 1;
                        }
                        println!(
                            "  completion differs by {:.3} ms (borderline={is_border}): i={} P_A={:.3} eps={:.3}; the mission itself moves {:.3} ms for a {rel:e} change of the initial airspeed{}",
                            1e3 * d,
                            s.index,
                            s.p_a,
                            s.eps_s,
                            1e3 * own,
                            if ill_conditioned {
                                " (ill-conditioned)"
                            } else {
                                ""
                            }
                        );
                    }
                }
            }
            println!(
                "audit mission={} autonomy={} samples={samples} tighter_by={factor}: outcomes_equal={equal} outcome_flips={flips} both_successful={successes} completion_within_1ms={within} completion_beyond_1ms={late} (ill-conditioned {ill}) max_completion_diff_ms={:.6} borderline_runs={borderline}",
                cli.mission,
                f.settings.autonomy.name(),
                1e3 * max_dt
            );
        }
    }
    Ok(())
}
