//! The simulator's options by name: one path from the `rpas` flags (and the
//! Python package's keywords) to a [`SimRunnerFactory`].
//!
//! Every option is declared once, in [`OPTIONS`] (name, kind, doc, where a
//! manifest records it); the flags, the keywords, [`SimOptions::set`],
//! [`SimOptions::given`] and the replay of a manifest are derived from that
//! declaration, and what an option does is written once, where
//! [`SimOptions::factory_over`] applies it.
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

use std::collections::BTreeMap;

use commlink::{LinkSpec, OvertakingRule, StartState};
use mission_sim::{Mission, SimSettings};
use rcp_metrics::Named;

use crate::{LatencySplit, LinkChoice, SimRunnerFactory};

mod defs;
mod error;
mod settings;

pub use defs::{OPTIONS, OptionDef, OptionKind, option};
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

/// The name table of each kind.
macro_rules! named {
    ($t:ty, [$($v:ident => $n:literal),+ $(,)?]) => {
        impl Named for $t {
            const ALL: &'static [Self] = &[$(Self::$v),+];

            fn name(self) -> &'static str {
                match self {
                    $(Self::$v => $n,)+
                }
            }
        }
    };
}

named!(IntegratorKind, [Dopri5 => "dopri5", Rk4 => "rk4"]);
named!(CaptureKind, [Exact => "exact", Grid => "grid"]);
named!(StationKind, [Continuous => "continuous", Sampled => "sampled"]);
named!(JitterKind, [None => "none", Uniform => "uniform", Normal => "normal"]);

/// The overtaking rules by name: `drop-stale`, `fifo`, `out-of-order`.
#[must_use]
pub fn overtaking_from_name(name: &str) -> Option<OvertakingRule> {
    OvertakingRule::from_name(name)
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

/// A value that has been checked against its declaration.
#[derive(Debug, Clone, PartialEq)]
enum Given {
    Name(&'static str),
    Path(String),
    Number(f64),
    Integer(u64),
}

/// The options given (see the module docs); one not given keeps the base.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimOptions {
    /// By index in [`OPTIONS`], so that they list in declaration order.
    given: BTreeMap<usize, Given>,
}

impl SimOptions {
    /// Every option's name, in declaration order.
    #[must_use]
    pub fn names() -> Vec<&'static str> {
        OPTIONS.iter().map(|d| d.name).collect()
    }

    /// Sets option `name` from `value` (names as the module docs say).
    ///
    /// # Errors
    /// [`OptionError`] for an unknown option, a value of the wrong type or
    /// an unknown name; numbers are checked when the options are used.
    pub fn set(&mut self, name: &str, value: OptionValue) -> Result<(), OptionError> {
        let (index, def) = option(name).ok_or_else(|| OptionError::new(name, Problem::Unknown))?;
        let wrong = |expected| OptionError::new(name, Problem::Type { expected });
        let given = match (def.kind, value) {
            (OptionKind::Name(names), OptionValue::Text(text)) => {
                let names = names();
                let found = names.iter().find(|n| **n == text).copied();
                Given::Name(found.ok_or_else(|| {
                    OptionError::new(
                        name,
                        Problem::Name {
                            value: text,
                            allowed: names.join(", "),
                        },
                    )
                })?)
            }
            (OptionKind::Name(_), _) => return Err(wrong("a name")),
            (OptionKind::Path, OptionValue::Text(path)) => Given::Path(path),
            (OptionKind::Path, _) => return Err(wrong("a file path")),
            (OptionKind::Integer, OptionValue::Integer(n)) => Given::Integer(n),
            (OptionKind::Integer, _) => return Err(wrong("a whole number")),
            (OptionKind::Number, OptionValue::Number(x)) => Given::Number(x),
            #[allow(clippy::cast_precision_loss, reason = "a user's whole number")]
            (OptionKind::Number, OptionValue::Integer(n)) => Given::Number(n as f64),
            (OptionKind::Number, OptionValue::Text(_)) => return Err(wrong("a number")),
        };
        self.given.insert(index, given);
        Ok(())
    }

    /// The names of the options given, in declaration order.
    #[must_use]
    pub fn given(&self) -> Vec<&'static str> {
        self.given.keys().map(|&i| OPTIONS[i].name).collect()
    }

    /// Whether option `name` is given.
    fn is_given(&self, name: &str) -> bool {
        self.value(name).is_some()
    }

    fn value(&self, name: &str) -> Option<&Given> {
        let found = option(name);
        debug_assert!(found.is_some(), "{name} is not declared in OPTIONS");
        found.and_then(|(i, _)| self.given.get(&i))
    }

    /// The number given for option `name`.
    fn number(&self, name: &str) -> Option<f64> {
        match self.value(name)? {
            Given::Number(x) => Some(*x),
            _ => None,
        }
    }

    /// The whole number given for option `name`.
    fn integer(&self, name: &str) -> Option<u64> {
        match self.value(name)? {
            Given::Integer(n) => Some(*n),
            _ => None,
        }
    }

    /// The path given for option `name`.
    fn path(&self, name: &str) -> Option<&str> {
        match self.value(name)? {
            Given::Path(p) => Some(p),
            _ => None,
        }
    }

    /// The value named for option `name` (checked against `T`'s names when
    /// it was set).
    fn choice<T: Named>(&self, name: &str) -> Option<T> {
        match self.value(name)? {
            Given::Name(n) => T::from_name(n),
            _ => None,
        }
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
        if let Some(split) = self.choice::<LatencySplit>("latency_model") {
            f.latency = split;
        }
        if let Some(rate) = self.number("min_altitude_rate_hz") {
            if !(rate.is_finite() && rate > 0.0 && rate <= 1000.0) {
                return Err(OptionError::range(
                    "min_altitude_rate_hz",
                    rate,
                    "in (0, 1000] Hz",
                ));
            }
            f.min_altitude_rate_hz = rate;
        }
        let link = match self.path("link") {
            Some(path) => LinkChoice::from_file(path),
            None => LinkChoice::of_mission(&f.mission),
        };
        f.link = link.map_err(|reason| OptionError::new("link", Problem::Invalid { reason }))?;
        if let Some(start) = self.choice::<StartState>("link_start") {
            match &mut f.link.spec {
                LinkSpec::Markov { start: s }
                | LinkSpec::SemiMarkov { start: s, .. }
                | LinkSpec::GilbertElliott { start: s, .. } => *s = start,
                LinkSpec::Replay { .. } => {
                    let reason = "a replayed log starts as it was recorded".to_string();
                    return Err(OptionError::new("link_start", Problem::Invalid { reason }));
                }
            }
        }
        f.link
            .check(&f.settings)
            .map_err(|reason| OptionError::new("link", Problem::Invalid { reason }))?;
        Ok(f)
    }
}

#[cfg(test)]
mod tests;
