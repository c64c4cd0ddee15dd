//! The simulator flags, one set shared by `rpas fly`, `rpas sweep` and
//! `rpas report`: every setting of [`SimSettings`] plus the sweep's latency
//! split and the minimum-altitude grid. A flag that is not given keeps the
//! base configuration (the mission's own, or `rpas fly --compat`'s), so the
//! same flags give the same [`SimRunnerFactory`] in every subcommand; its
//! `describe()` is what a sweep's manifest records, and `rpas fly
//! --from-sweep` rebuilds it from there.
//!
//! The flags are a clap face of `mission_sweep::options::SimOptions`, which
//! holds the logic (the Python package uses the same with keywords); names
//! are parsed with the library's own parsers, so a flag accepts exactly what
//! a mission file or a keyword accepts.

use anyhow::{Context, Result};
use clap::Args;
use commlink::OvertakingRule;
use mission_sim::mission::{parse_arrival, parse_autonomy, parse_lost_link};
use mission_sim::{ArrivalRule, Autonomy, LostLinkPolicy, Mission, SimSettings};
use mission_sweep::options::{
    CaptureKind, IntegratorKind, JitterKind, SimOptions, StationKind, Style, overtaking_from_name,
};
use mission_sweep::{LatencySplit, SimRunnerFactory};

/// A clap value parser from a library `from_name`.
fn named<T>(
    parse: fn(&str) -> Option<T>,
    allowed: &'static str,
) -> impl Fn(&str) -> std::result::Result<T, String> + Clone {
    move |s| parse(s).ok_or_else(|| format!("must be one of {allowed}, got {s:?}"))
}

fn autonomy_flag(s: &str) -> std::result::Result<Autonomy, String> {
    parse_autonomy("--autonomy", s).map_err(|e| e.to_string())
}

fn lost_link_flag(s: &str) -> std::result::Result<LostLinkPolicy, String> {
    parse_lost_link("--lost-link", s).map_err(|e| e.to_string())
}

fn arrival_flag(s: &str) -> std::result::Result<ArrivalRule, String> {
    parse_arrival("--arrival", s).map_err(|e| e.to_string())
}

/// The station flags.
#[derive(Debug, Clone, Args)]
pub(crate) struct StationArgs {
    /// Station timing: continuous (the paper; default) or sampled (frames
    /// at --frame-rate-hz through packet channels, held on board).
    #[arg(long, value_parser = named(StationKind::from_name, StationKind::NAMES))]
    pub(crate) station: Option<StationKind>,
    /// Frame rate of the sampled station in Hz, in (0, 1000] (default 50).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub(crate) frame_rate_hz: Option<f64>,
    /// Latency jitter of each frame (sampled station): none (default),
    /// uniform (on [max(0, eps - W), eps + W], W = --jitter-s) or normal
    /// (sd --jitter-s, truncated to 3 sd and at 0).
    #[arg(long, value_parser = named(JitterKind::from_name, JitterKind::NAMES))]
    pub(crate) jitter: Option<JitterKind>,
    /// Jitter width in s: the half-width (uniform) or the standard deviation
    /// (normal), in [0, 1] (default 0).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub(crate) jitter_s: Option<f64>,
    /// What happens to a frame overtaken by a newer one (sampled station):
    /// drop-stale (default), fifo or out-of-order.
    #[arg(long, value_parser = named(overtaking_from_name, "drop-stale, fifo, out-of-order"))]
    pub(crate) overtaking: Option<OvertakingRule>,
    /// Under the packet rule, declare the link lost when no command frame
    /// arrived for this long, s, in (0, 60] (default: 1.5 frame periods
    /// plus the round-trip jitter spread).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub(crate) lost_link_timeout_s: Option<f64>,
}

/// Simulator flags (see the module docs). Every flag is optional: one that
/// is not given keeps the base configuration.
#[derive(Debug, Clone, Args)]
pub(crate) struct SimArgs {
    /// Autonomy split: remote-pilot, remote-autopilot or onboard (default:
    /// the mission's; paper-s1/s2: remote-pilot).
    #[arg(long, value_parser = autonomy_flag)]
    pub(crate) autonomy: Option<Autonomy>,
    /// Lost-link policy: zero-commands, hold-last or level-hold (default:
    /// the mission's; paper-s1/s2: zero-commands).
    #[arg(long, value_parser = lost_link_flag)]
    pub(crate) lost_link: Option<LostLinkPolicy>,
    /// Arrival rule: paper (link on at the application instant) or packet
    /// (on at downlink and at uplink) (default: the mission's).
    #[arg(long, value_parser = arrival_flag)]
    pub(crate) arrival: Option<ArrivalRule>,
    /// Station timing, frame rate, jitter.
    #[command(flatten)]
    pub(crate) station: StationArgs,
    /// Latency split of the one-way latency eps: symmetric (eps each way,
    /// the paper; default), round-trip (eps/2 each way), uplink-only or
    /// downlink-only.
    #[arg(long, value_parser = named(LatencySplit::from_name, "symmetric, round-trip, uplink-only, downlink-only"))]
    pub(crate) latency_model: Option<LatencySplit>,
    /// Link cycle rate lambda_on + lambda_off in 1/s, > 0 (default 1, the
    /// paper's).
    #[arg(
        long,
        value_name = "PER_S",
        conflicts_with = "mean_outage_s",
        allow_hyphen_values = true
    )]
    pub(crate) cycle_rate: Option<f64>,
    /// Fixed mean outage duration 1/lambda_on in s instead of a fixed cycle
    /// rate, > 0.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub(crate) mean_outage_s: Option<f64>,
    /// Integrator: dopri5 (adaptive Dormand-Prince 5(4), --rtol, --atol,
    /// --h-max; default) or rk4 (fixed step --rk4-step).
    #[arg(long, value_parser = named(IntegratorKind::from_name, IntegratorKind::NAMES))]
    pub(crate) integrator: Option<IntegratorKind>,
    /// Dormand-Prince relative tolerance, in [1e-14, 0.1] (default 3e-9).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) rtol: Option<f64>,
    /// Dormand-Prince absolute tolerance, in [1e-14, 0.1] (default 3e-9).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) atol: Option<f64>,
    /// Dormand-Prince largest step in s, in (0, 10] (default 0.5).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub(crate) h_max: Option<f64>,
    /// RK4 step in s, in (0, 1] (default 1/240).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub(crate) rk4_step: Option<f64>,
    /// Waypoint capture detection: exact (on the true state; default) or
    /// grid (on the grid k / --capture-grid-hz, the benchmark's habit).
    #[arg(long, value_parser = named(CaptureKind::from_name, CaptureKind::NAMES))]
    pub(crate) capture: Option<CaptureKind>,
    /// Capture grid rate in Hz (with --capture grid), in (0, 10000]
    /// (default 30).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub(crate) capture_grid_hz: Option<f64>,
    /// Seconds flown after the last capture, in [0, 3600] (default 0).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub(crate) fly_after_completion_s: Option<f64>,
    /// Most integrator steps per run, >= 1 (default 2000000).
    #[arg(long)]
    pub(crate) max_steps: Option<u64>,
    /// Rate (Hz) of the grid on which a sweep reads the minimum altitude,
    /// in (0, 1000] (default 10).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub(crate) min_altitude_rate_hz: Option<f64>,
}

impl SimArgs {
    /// The options these flags give.
    pub(crate) fn options(&self) -> SimOptions {
        let st = &self.station;
        SimOptions {
            autonomy: self.autonomy,
            lost_link: self.lost_link,
            arrival: self.arrival,
            station: st.station,
            frame_rate_hz: st.frame_rate_hz,
            jitter: st.jitter,
            jitter_s: st.jitter_s,
            overtaking: st.overtaking,
            lost_link_timeout_s: st.lost_link_timeout_s,
            latency_model: self.latency_model,
            cycle_rate: self.cycle_rate,
            mean_outage_s: self.mean_outage_s,
            integrator: self.integrator,
            rtol: self.rtol,
            atol: self.atol,
            h_max: self.h_max,
            rk4_step: self.rk4_step,
            capture: self.capture,
            capture_grid_hz: self.capture_grid_hz,
            fly_after_completion_s: self.fly_after_completion_s,
            max_steps: self.max_steps,
            min_altitude_rate_hz: self.min_altitude_rate_hz,
        }
    }

    /// The runner factory of `mission` (a preset name or a TOML path) with
    /// these flags over the mission's own configuration.
    pub(crate) fn factory(&self, mission: &str) -> Result<SimRunnerFactory> {
        self.factory_over(mission, None)
    }

    /// The runner factory of `mission` with these flags over `base` (the
    /// mission's own configuration when `None`).
    pub(crate) fn factory_over(
        &self,
        mission: &str,
        base: Option<SimSettings>,
    ) -> Result<SimRunnerFactory> {
        let mission = Mission::load(mission).context("--mission")?;
        self.options()
            .factory_over(mission, base)
            .map_err(|e| anyhow::anyhow!(e.render(Style::Flag)))
    }

    /// The flags given (for `rpas fly --from-sweep`, which takes every
    /// setting from the sweep).
    pub(crate) fn given_flags(&self) -> Vec<String> {
        self.options()
            .given()
            .iter()
            .map(|o| format!("--{}", o.replace('_', "-")))
            .collect()
    }
}
