//! The simulator's options by name: one path from the `rpas` flags (and the
//! Python package's keywords) to a [`SimRunnerFactory`].
//!
//! Every option is optional: one that is not given keeps the base
//! configuration (the mission's own, or the benchmark's settings of `rpas
//! fly --compat aerobench`), so the same options give the same factory in
//! every front end, and its `describe()` is what a sweep's manifest records.
//! The names are those of the `rpas` flags with underscores
//! (`lost_link` for `--lost-link`); [`OptionError`] names the option and
//! renders it either way.
//!
//! ```
//! use mission_sweep::options::{OptionValue, SimOptions};
//! use mission_sim::Mission;
//!
//! let mut o = SimOptions::default();
//! o.set("autonomy", OptionValue::Text("remote-autopilot".into()))?;
//! o.set("rtol", OptionValue::Number(1e-8))?;
//! let f = o.factory(Mission::paper_s2())?;
//! assert_eq!(f.settings.autonomy.name(), "remote-autopilot");
//! assert!(o.set("rtol", OptionValue::Number(f64::NAN)).is_ok()); // checked when used
//! assert!(o.factory(Mission::paper_s2()).is_err());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use commlink::OvertakingRule;
use mission_sim::mission::{parse_arrival, parse_autonomy, parse_lost_link};
use mission_sim::{ArrivalRule, Autonomy, LostLinkPolicy, Mission, SimSettings};

use crate::{LatencySplit, SimRunnerFactory};

mod error;
mod settings;

pub use error::{OptionError, Problem, Style};

/// The integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Adaptive Dormand-Prince 5(4) (`rtol`, `atol`, `h_max`).
    Dopri5,
    /// Fixed-step RK4 (`rk4_step`).
    Rk4,
}

/// Waypoint capture detection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaptureKind {
    /// Located exactly on the true state.
    Exact,
    /// Checked on the grid `k / capture_grid_hz`.
    Grid,
}

/// How the station runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StationKind {
    /// A continuous function of the delayed measurements (the paper).
    Continuous,
    /// Frames at `frame_rate_hz` through packet channels.
    Sampled,
}

/// Latency jitter of the sampled station's frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JitterKind {
    /// Every frame takes exactly `eps`.
    None,
    /// Uniform on `[max(0, eps - W), eps + W]`, `W = jitter_s`.
    Uniform,
    /// Normal of mean `eps` and sd `jitter_s`, truncated to 3 sd and at 0.
    Normal,
}

/// The names each kind accepts, in order.
macro_rules! named {
    ($t:ty, $allowed:literal, [$($v:ident => $n:literal),+ $(,)?]) => {
        impl $t {
            /// The names accepted, as one string for messages.
            pub const NAMES: &'static str = $allowed;

            /// The value named `name`.
            #[must_use]
            pub fn from_name(name: &str) -> Option<Self> {
                match name {
                    $($n => Some(Self::$v),)+
                    _ => None,
                }
            }

            /// The name of the value.
            #[must_use]
            pub const fn name(self) -> &'static str {
                match self {
                    $(Self::$v => $n,)+
                }
            }
        }
    };
}

named!(IntegratorKind, "dopri5, rk4", [Dopri5 => "dopri5", Rk4 => "rk4"]);
named!(CaptureKind, "exact, grid", [Exact => "exact", Grid => "grid"]);
named!(StationKind, "continuous, sampled", [Continuous => "continuous", Sampled => "sampled"]);
named!(JitterKind, "none, uniform, normal", [None => "none", Uniform => "uniform", Normal => "normal"]);

/// The overtaking rules by name: `drop-stale`, `fifo`, `out-of-order`.
#[must_use]
pub fn overtaking_from_name(name: &str) -> Option<OvertakingRule> {
    match name {
        "drop-stale" => Some(OvertakingRule::DropStale),
        "fifo" => Some(OvertakingRule::Fifo),
        "out-of-order" => Some(OvertakingRule::DeliverOutOfOrder),
        _ => None,
    }
}

/// An option's value as a front end hands it over.
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// A name (`"remote-autopilot"`).
    Text(String),
    /// A number.
    Number(f64),
    /// A whole number.
    Integer(u64),
}

/// Every simulator option (see the module docs); `None`: keep the base.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimOptions {
    /// Autonomy split.
    pub autonomy: Option<Autonomy>,
    /// Lost-link policy.
    pub lost_link: Option<LostLinkPolicy>,
    /// Arrival rule.
    pub arrival: Option<ArrivalRule>,
    /// Station timing.
    pub station: Option<StationKind>,
    /// Frame rate of the sampled station, Hz (default 50).
    pub frame_rate_hz: Option<f64>,
    /// Latency jitter of the sampled station's frames.
    pub jitter: Option<JitterKind>,
    /// Jitter width, s.
    pub jitter_s: Option<f64>,
    /// What happens to an overtaken frame.
    pub overtaking: Option<OvertakingRule>,
    /// The packet rule's lost-link timeout, s.
    pub lost_link_timeout_s: Option<f64>,
    /// How `eps` splits into uplink and downlink latency.
    pub latency_model: Option<LatencySplit>,
    /// Link cycle rate `lambda_on + lambda_off`, 1/s.
    pub cycle_rate: Option<f64>,
    /// Mean outage `1 / lambda_on`, s.
    pub mean_outage_s: Option<f64>,
    /// Integrator.
    pub integrator: Option<IntegratorKind>,
    /// Dormand-Prince relative tolerance.
    pub rtol: Option<f64>,
    /// Dormand-Prince absolute tolerance.
    pub atol: Option<f64>,
    /// Dormand-Prince largest step, s.
    pub h_max: Option<f64>,
    /// RK4 step, s.
    pub rk4_step: Option<f64>,
    /// Capture detection.
    pub capture: Option<CaptureKind>,
    /// Capture grid rate, Hz.
    pub capture_grid_hz: Option<f64>,
    /// Seconds flown after the last capture.
    pub fly_after_completion_s: Option<f64>,
    /// Most integrator steps per run.
    pub max_steps: Option<u64>,
    /// Rate (Hz) of the grid on which a sweep reads the minimum altitude.
    pub min_altitude_rate_hz: Option<f64>,
}

/// A name option's parser, as a function of its text.
fn by_name<T>(
    option: &str,
    text: &str,
    parse: impl Fn(&str) -> Option<T>,
    allowed: &'static str,
) -> Result<T, OptionError> {
    parse(text).ok_or_else(|| {
        OptionError::new(
            option,
            Problem::Name {
                value: text.to_string(),
                allowed,
            },
        )
    })
}

impl SimOptions {
    /// Every option's name.
    pub const NAMES: [&'static str; 22] = [
        "autonomy",
        "lost_link",
        "arrival",
        "station",
        "frame_rate_hz",
        "jitter",
        "jitter_s",
        "overtaking",
        "lost_link_timeout_s",
        "latency_model",
        "cycle_rate",
        "mean_outage_s",
        "integrator",
        "rtol",
        "atol",
        "h_max",
        "rk4_step",
        "capture",
        "capture_grid_hz",
        "fly_after_completion_s",
        "max_steps",
        "min_altitude_rate_hz",
    ];

    /// Sets option `name` from `value` (names as the module docs say).
    ///
    /// # Errors
    /// [`OptionError`] for an unknown option, a value of the wrong type or
    /// an unknown name; numbers are checked when the options are used.
    pub fn set(&mut self, name: &str, value: OptionValue) -> Result<(), OptionError> {
        let wrong = |expected| OptionError::new(name, Problem::Type { expected });
        match (name, value) {
            (
                "autonomy" | "lost_link" | "arrival" | "station" | "jitter" | "overtaking"
                | "latency_model" | "integrator" | "capture",
                OptionValue::Text(text),
            ) => self.set_name(name, &text),
            (
                "autonomy" | "lost_link" | "arrival" | "station" | "jitter" | "overtaking"
                | "latency_model" | "integrator" | "capture",
                _,
            ) => Err(wrong("a name")),
            ("max_steps", OptionValue::Integer(n)) => {
                self.max_steps = Some(n);
                Ok(())
            }
            ("max_steps", _) => Err(wrong("a whole number")),
            (_, OptionValue::Number(x)) => {
                *self.number_slot(name)? = Some(x);
                Ok(())
            }
            #[allow(clippy::cast_precision_loss, reason = "a user's whole number")]
            (_, OptionValue::Integer(n)) => {
                *self.number_slot(name)? = Some(n as f64);
                Ok(())
            }
            (_, OptionValue::Text(_)) => {
                self.number_slot(name)?;
                Err(wrong("a number"))
            }
        }
    }

    /// Sets the name option `name` from `text`.
    fn set_name(&mut self, name: &str, text: &str) -> Result<(), OptionError> {
        let bad = |allowed| {
            OptionError::new(
                name,
                Problem::Name {
                    value: text.to_string(),
                    allowed,
                },
            )
        };
        match name {
            "autonomy" => {
                self.autonomy = Some(
                    parse_autonomy("autonomy", text)
                        .map_err(|_| bad("remote-pilot, remote-autopilot, onboard"))?,
                );
            }
            "lost_link" => {
                self.lost_link = Some(
                    parse_lost_link("lost_link", text)
                        .map_err(|_| bad("zero-commands, hold-last, level-hold"))?,
                );
            }
            "arrival" => {
                self.arrival =
                    Some(parse_arrival("arrival", text).map_err(|_| bad("paper, packet"))?);
            }
            "station" => {
                self.station = Some(by_name(
                    name,
                    text,
                    StationKind::from_name,
                    StationKind::NAMES,
                )?);
            }
            "jitter" => {
                self.jitter = Some(by_name(
                    name,
                    text,
                    JitterKind::from_name,
                    JitterKind::NAMES,
                )?);
            }
            "overtaking" => {
                self.overtaking = Some(by_name(
                    name,
                    text,
                    overtaking_from_name,
                    "drop-stale, fifo, out-of-order",
                )?);
            }
            "latency_model" => {
                self.latency_model = Some(by_name(
                    name,
                    text,
                    LatencySplit::from_name,
                    "symmetric, round-trip, uplink-only, downlink-only",
                )?);
            }
            "integrator" => {
                self.integrator = Some(by_name(
                    name,
                    text,
                    IntegratorKind::from_name,
                    IntegratorKind::NAMES,
                )?);
            }
            "capture" => {
                self.capture = Some(by_name(
                    name,
                    text,
                    CaptureKind::from_name,
                    CaptureKind::NAMES,
                )?);
            }
            _ => return Err(OptionError::new(name, Problem::Unknown)),
        }
        Ok(())
    }

    /// The slot of a numeric option.
    fn number_slot(&mut self, name: &str) -> Result<&mut Option<f64>, OptionError> {
        Ok(match name {
            "frame_rate_hz" => &mut self.frame_rate_hz,
            "jitter_s" => &mut self.jitter_s,
            "lost_link_timeout_s" => &mut self.lost_link_timeout_s,
            "cycle_rate" => &mut self.cycle_rate,
            "mean_outage_s" => &mut self.mean_outage_s,
            "rtol" => &mut self.rtol,
            "atol" => &mut self.atol,
            "h_max" => &mut self.h_max,
            "rk4_step" => &mut self.rk4_step,
            "capture_grid_hz" => &mut self.capture_grid_hz,
            "fly_after_completion_s" => &mut self.fly_after_completion_s,
            "min_altitude_rate_hz" => &mut self.min_altitude_rate_hz,
            _ => return Err(OptionError::new(name, Problem::Unknown)),
        })
    }

    /// The names of the options given.
    #[must_use]
    pub fn given(&self) -> Vec<&'static str> {
        let flags = [
            self.autonomy.is_some(),
            self.lost_link.is_some(),
            self.arrival.is_some(),
            self.station.is_some(),
            self.frame_rate_hz.is_some(),
            self.jitter.is_some(),
            self.jitter_s.is_some(),
            self.overtaking.is_some(),
            self.lost_link_timeout_s.is_some(),
            self.latency_model.is_some(),
            self.cycle_rate.is_some(),
            self.mean_outage_s.is_some(),
            self.integrator.is_some(),
            self.rtol.is_some(),
            self.atol.is_some(),
            self.h_max.is_some(),
            self.rk4_step.is_some(),
            self.capture.is_some(),
            self.capture_grid_hz.is_some(),
            self.fly_after_completion_s.is_some(),
            self.max_steps.is_some(),
            self.min_altitude_rate_hz.is_some(),
        ];
        Self::NAMES
            .iter()
            .zip(flags)
            .filter_map(|(n, g)| g.then_some(*n))
            .collect()
    }

    /// The runner factory of `mission` with these options over its own
    /// configuration.
    ///
    /// # Errors
    /// [`OptionError`] naming the option at fault.
    pub fn factory(&self, mission: Mission) -> Result<SimRunnerFactory, OptionError> {
        self.factory_over(mission, None)
    }

    /// The runner factory of `mission` with these options over `base` (the
    /// mission's own configuration when `None`).
    ///
    /// # Errors
    /// [`OptionError`] naming the option at fault.
    pub fn factory_over(
        &self,
        mission: Mission,
        base: Option<SimSettings>,
    ) -> Result<SimRunnerFactory, OptionError> {
        let mut f = SimRunnerFactory::new(mission);
        if let Some(base) = base {
            f.settings = base;
        }
        f.settings = self.settings_over(f.settings)?;
        if let Some(split) = self.latency_model {
            f.latency = split;
        }
        if let Some(rate) = self.min_altitude_rate_hz {
            if !(rate.is_finite() && rate > 0.0 && rate <= 1000.0) {
                return Err(OptionError::range(
                    "min_altitude_rate_hz",
                    rate,
                    "in (0, 1000] Hz",
                ));
            }
            f.min_altitude_rate_hz = rate;
        }
        Ok(f)
    }
}

#[cfg(test)]
mod tests;
