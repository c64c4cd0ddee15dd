//! Every simulator option, declared once (as ripgrep declares each flag
//! once): its name, the kind of value it takes, its documentation and where
//! a sweep manifest records the setting it makes. The `rpas` flags, the
//! Python keywords, [`SimOptions::set`](super::SimOptions::set), the list
//! of options given and the replay of a manifest are all derived from
//! [`OPTIONS`]; what an option does is written once, where it is used
//! ([`SimOptions::settings_over`](super::SimOptions)).

use commlink::{OvertakingRule, StartState};
use mission_sim::{ArrivalRule, Autonomy, LostLinkPolicy};
use rcp_metrics::Named;

use super::{CaptureKind, IntegratorKind, JitterKind, StationKind};
use crate::LatencySplit;

/// The kind of value an option takes.
#[derive(Debug, Clone, Copy)]
pub enum OptionKind {
    /// One of a fixed set of names (the function lists them).
    Name(fn() -> Vec<&'static str>),
    /// A number, in the unit of its name (`_s`, `_hz`, ...).
    Number,
    /// A whole number.
    Integer,
    /// A file's path.
    Path,
}

/// One option's declaration.
#[derive(Debug, Clone, Copy)]
pub struct OptionDef {
    /// The name: a Python keyword, and the flag with `-` for `_`.
    pub name: &'static str,
    /// The kind of value.
    pub kind: OptionKind,
    /// What a value stands for in `--help` (`SECONDS`, `HZ`).
    pub value_name: &'static str,
    /// The documentation: what it sets, its range and its default.
    pub doc: &'static str,
    /// Where a sweep manifest's runner description records the setting,
    /// as `/`-separated keys (`station/frame_rate_hz`); the replay reads
    /// the option back from there. Empty: recorded through another option
    /// (`mean_outage_s` through the exact `outage_rate_per_s`).
    pub manifest: &'static str,
    /// Options it cannot be combined with.
    pub conflicts: &'static [&'static str],
}

impl OptionDef {
    /// The `rpas` flag: `--lost-link`.
    #[must_use]
    pub fn flag(&self) -> String {
        format!("--{}", self.name.replace('_', "-"))
    }
}

const fn name<T: Named>(
    name: &'static str,
    doc: &'static str,
    manifest: &'static str,
) -> OptionDef {
    OptionDef {
        name,
        kind: OptionKind::Name(T::names),
        value_name: "NAME",
        doc,
        manifest,
        conflicts: &[],
    }
}

const fn number(
    name: &'static str,
    value_name: &'static str,
    doc: &'static str,
    manifest: &'static str,
) -> OptionDef {
    OptionDef {
        name,
        kind: OptionKind::Number,
        value_name,
        doc,
        manifest,
        conflicts: &[],
    }
}

const fn conflicting(def: OptionDef, conflicts: &'static [&'static str]) -> OptionDef {
    OptionDef { conflicts, ..def }
}

/// Every option, in the order `--help` lists them.
pub static OPTIONS: &[OptionDef] = &[
    name::<Autonomy>(
        "autonomy",
        "Autonomy split: remote-pilot, remote-autopilot or onboard (default: the mission's; \
         paper-s1/s2: remote-pilot).",
        "autonomy",
    ),
    name::<LostLinkPolicy>(
        "lost_link",
        "Lost-link policy: zero-commands, hold-last or level-hold (default: the mission's; \
         paper-s1/s2: zero-commands).",
        "lost_link",
    ),
    name::<ArrivalRule>(
        "arrival",
        "Arrival rule: paper (link on at the application instant) or packet (on at downlink \
         and at uplink) (default: the mission's).",
        "arrival",
    ),
    name::<StationKind>(
        "station",
        "Station timing: continuous (the paper; default) or sampled (frames at \
         --frame-rate-hz through packet channels, held on board).",
        "station",
    ),
    number(
        "frame_rate_hz",
        "HZ",
        "Frame rate of the sampled station in Hz, in (0, 1000] (default 50).",
        "station/frame_rate_hz",
    ),
    name::<JitterKind>(
        "jitter",
        "Latency jitter of each frame (sampled station): none (default), uniform (on \
         [max(0, eps - W), eps + W], W = --jitter-s) or normal (sd --jitter-s, truncated to \
         3 sd and at 0).",
        "station/jitter",
    ),
    number(
        "jitter_s",
        "SECONDS",
        "Jitter width in s: the half-width (uniform) or the standard deviation (normal), in \
         [0, 1] (default 0).",
        "station/jitter_s",
    ),
    name::<OvertakingRule>(
        "overtaking",
        "What happens to a frame overtaken by a newer one (sampled station): drop-stale \
         (default), fifo or out-of-order.",
        "station/overtaking",
    ),
    number(
        "lost_link_timeout_s",
        "SECONDS",
        "Under the packet rule, declare the link lost when no command frame arrived for this \
         long, s, in (0, 60] (default: 1.5 frame periods plus the round-trip jitter spread).",
        "station/lost_link_timeout_s",
    ),
    name::<LatencySplit>(
        "latency_model",
        "Latency split of the one-way latency eps: symmetric (eps each way, the paper; \
         default), round-trip (eps/2 each way), uplink-only or downlink-only.",
        "latency_model",
    ),
    conflicting(
        number(
            "cycle_rate",
            "PER_S",
            "Link cycle rate lambda_on + lambda_off in 1/s, > 0 (default 1, the paper's).",
            "cycle_rate_per_s",
        ),
        &["mean_outage_s", "outage_rate_per_s"],
    ),
    conflicting(
        number(
            "mean_outage_s",
            "SECONDS",
            "Fixed mean outage duration 1/lambda_on in s instead of a fixed cycle rate, > 0.",
            "",
        ),
        &["cycle_rate", "outage_rate_per_s"],
    ),
    conflicting(
        number(
            "outage_rate_per_s",
            "PER_S",
            "Fixed outage rate lambda_on in 1/s (the mean outage is 1/lambda_on) instead of a \
             fixed cycle rate, > 0: --mean-outage-s given as its exact rate.",
            "outage_rate_per_s",
        ),
        &["cycle_rate", "mean_outage_s"],
    ),
    name::<IntegratorKind>(
        "integrator",
        "Integrator: dopri5 (adaptive Dormand-Prince 5(4), --rtol, --atol, --h-max; default) \
         or rk4 (fixed step --rk4-step).",
        "method/integrator",
    ),
    number(
        "rtol",
        "RTOL",
        "Dormand-Prince relative tolerance, in [1e-14, 0.1] (default 3e-9).",
        "method/rtol",
    ),
    number(
        "atol",
        "ATOL",
        "Dormand-Prince absolute tolerance, in [1e-14, 0.1] (default 3e-9).",
        "method/atol",
    ),
    number(
        "h_max",
        "SECONDS",
        "Dormand-Prince largest step in s, in (0, 10] (default 0.5).",
        "method/h_max_s",
    ),
    number(
        "rk4_step",
        "SECONDS",
        "RK4 step in s, in (0, 1] (default 1/240).",
        "method/h_s",
    ),
    name::<CaptureKind>(
        "capture",
        "Waypoint capture detection: exact (on the true state; default) or grid (on the grid \
         k / --capture-grid-hz, the benchmark's habit).",
        "capture_check/capture",
    ),
    number(
        "capture_grid_hz",
        "HZ",
        "Capture grid rate in Hz (with --capture grid), in (0, 10000] (default 30).",
        "capture_check/rate_hz",
    ),
    number(
        "fly_after_completion_s",
        "SECONDS",
        "Seconds flown after the last capture, in [0, 3600] (default 0).",
        "fly_after_completion_s",
    ),
    OptionDef {
        name: "max_steps",
        kind: OptionKind::Integer,
        value_name: "N",
        doc: "Most integrator steps per run, >= 1 (default 2000000).",
        manifest: "max_steps",
        conflicts: &[],
    },
    OptionDef {
        name: "link",
        kind: OptionKind::Path,
        value_name: "FILE",
        doc: "The link flown instead of the Markov chain: a link file (TOML; docs/links.md: \
              markov, semi-markov, gilbert-elliott or the replay of a measured log).",
        manifest: "link/file",
        conflicts: &[],
    },
    name::<StartState>(
        "link_start",
        "The link's state at t = 0: on (the paper's; default), off, or stationary (drawn from \
         the link's stationary law); overrides a link file's `start`.",
        "link/spec/start",
    ),
    number(
        "min_altitude_rate_hz",
        "HZ",
        "Rate (Hz) of the grid on which a sweep reads the minimum altitude, in (0, 1000] \
         (default 10).",
        "min_altitude_rate_hz",
    ),
];

/// The declaration of option `name`, with its index in [`OPTIONS`].
#[must_use]
pub fn option(name: &str) -> Option<(usize, &'static OptionDef)> {
    OPTIONS.iter().enumerate().find(|(_, d)| d.name == name)
}
