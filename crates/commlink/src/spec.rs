//! [`LinkSpec`]: a link as data (a mission file's `[link]` table, a link
//! file, a sweep manifest), and [`AnyLink`], the model it builds for one
//! sample.
//!
//! What the sweep's availability axis `P_A` means depends on the family,
//! and is stated here once:
//!
//! | family | parameters | `P_A` |
//! |---|---|---|
//! | `markov` | `start` | the chain's availability; the rates come from the link family (cycle rate or mean outage) |
//! | `semi-markov` | `on`, `off` dwell laws, `start` | the mean on-fraction `E[T_on] / (E[T_on] + E[T_off])`: the outage law `off` is kept as given and the on law is scaled to `E[T_on] = P_A / (1 - P_A) E[T_off]` |
//! | `gilbert-elliott` | `loss_good`, `loss_bad`, `start` | the good state's share of the underlying chain (rates as `markov`), sampled at the station's frame period |
//! | `replay` | `format`, `path` (or `paths`, several logs: one drawn per flight), `timeout_s`, `window`, `wrap` | not used: the measured record has its own availability |
//!
//! ```
//! use commlink::{LinkModel, LinkSpec};
//! use rcp_metrics::LinkFamily;
//!
//! let spec: LinkSpec = toml_like(r#"{"family": "semi-markov",
//!     "on": {"law": "weibull", "shape": 0.8},
//!     "off": {"law": "lognormal", "mean_s": 2.0, "cv": 1.5}}"#);
//! let link = spec.model(0.99, LinkFamily::paper(), 50.0, &[])?;
//! assert!((link.availability().get() - 0.99).abs() < 1e-12);
//! # fn toml_like(s: &str) -> LinkSpec { serde_json::from_str(s).unwrap() }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rcp_metrics::{LinkFamily, Probability};
use serde::{Deserialize, Serialize};

use crate::error::{LinkError, Result};
use crate::gilbert_elliott::{GeParams, GilbertElliott};
use crate::log_set::LogSet;
use crate::markov::MarkovLink;
use crate::measured::{MeasuredLink, Window};
use crate::model::{LinkModel, StartState};
use crate::seed::SampleRng;
use crate::semi_markov::{DwellLaw, SemiMarkovLink};
use crate::trace::LinkTrace;

/// A link, as data (see the module docs for each family's parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "family", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LinkSpec {
    /// The paper's two-state Markov chain.
    Markov {
        /// The state at `t = 0`: `on` (the paper's) or `stationary`.
        #[serde(default)]
        start: StartState,
    },
    /// An alternating renewal link with non-exponential dwells.
    SemiMarkov {
        /// The on-period law; its mean is set by `P_A` (give no `mean_s`).
        on: DwellSpec,
        /// The outage law, as given.
        off: DwellSpec,
        /// The state at `t = 0`.
        #[serde(default)]
        start: StartState,
    },
    /// Gilbert-Elliott packet loss at the station's frame period.
    GilbertElliott {
        /// Loss probability of a frame in the good state, in `[0, 1]`.
        loss_good: f64,
        /// Loss probability of a frame in the bad state, in `[0, 1]`.
        loss_bad: f64,
        /// The state at `t = 0`.
        #[serde(default)]
        start: StartState,
    },
    /// A measured link log, replayed.
    Replay {
        /// The log's format.
        format: LogFormat,
        /// The log file (relative paths from the file that names it).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        path: Option<String>,
        /// Several log files instead of `path`: each flight flies one,
        /// drawn uniformly ([`LogSet`]).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        paths: Vec<String>,
        /// The gap (s) after the last received packet or frame at which the
        /// link counts as lost (`packets` and `tlog` logs), > 0.
        #[serde(default)]
        timeout_s: Option<f64>,
        /// Which window of the log a flight flies.
        #[serde(default)]
        window: Window,
        /// Whether a flight longer than the log wraps around it.
        #[serde(default)]
        wrap: bool,
        /// The MAVLink system to follow (`tlog`; default: the first seen).
        #[serde(default)]
        system_id: Option<u8>,
        /// The MAVLink component to follow (`tlog`; default: the first
        /// seen of the system).
        #[serde(default)]
        component_id: Option<u8>,
    },
}

impl Default for LinkSpec {
    /// The paper's Markov link, starting on.
    fn default() -> Self {
        Self::Markov {
            start: StartState::On,
        }
    }
}

/// The format of a replayed log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LogFormat {
    /// CSV `t_s,state` ([`MeasuredLink::from_switch_csv`]).
    Switches,
    /// CSV `seq,send_s,recv_s` ([`MeasuredLink::from_packet_csv`]).
    Packets,
    /// A MAVLink telemetry log (`.tlog`).
    Tlog,
}

/// One dwell law, as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DwellSpec {
    /// Exponential of mean `mean_s`.
    Exponential {
        /// The mean (s); absent for the on law.
        #[serde(default)]
        mean_s: Option<f64>,
    },
    /// Weibull of shape `shape` and mean `mean_s`.
    Weibull {
        /// The shape `k`, in `[0.1, 100]` (`k < 1`: heavy-tailed).
        shape: f64,
        /// The mean (s); absent for the on law.
        #[serde(default)]
        mean_s: Option<f64>,
    },
    /// Log-normal of mean `mean_s` and coefficient of variation `cv`.
    Lognormal {
        /// `sd / mean`, > 0.
        cv: f64,
        /// The mean (s); absent for the on law.
        #[serde(default)]
        mean_s: Option<f64>,
    },
    /// The measured durations, resampled (scaled to the mean for the on
    /// law).
    Empirical {
        /// The durations (s), each > 0.
        durations_s: Vec<f64>,
    },
}

impl DwellSpec {
    /// The given mean (s), if any.
    const fn given_mean_s(&self) -> Option<f64> {
        match self {
            Self::Exponential { mean_s }
            | Self::Weibull { mean_s, .. }
            | Self::Lognormal { mean_s, .. } => *mean_s,
            Self::Empirical { .. } => None,
        }
    }

    /// The law of mean `mean_s` (s) in this family (the durations'
    /// own mean for an empirical law when `mean_s` is `None`).
    fn law(&self, mean_s: Option<f64>, side: &'static str) -> Result<DwellLaw> {
        let need = || {
            mean_s.ok_or(LinkError::OutOfRange {
                field: side,
                value: f64::NAN,
                allowed: "a law with `mean_s` (finite and > 0 s)",
            })
        };
        match self {
            Self::Exponential { .. } => DwellLaw::exponential(1.0 / need()?),
            Self::Weibull { shape, .. } => {
                let unit = DwellLaw::weibull(*shape, 1.0)?;
                unit.scaled(need()? / unit.mean_s())
            }
            Self::Lognormal { cv, .. } => DwellLaw::log_normal_from_mean(need()?, *cv),
            Self::Empirical { durations_s } => {
                let law = DwellLaw::empirical(durations_s)?;
                match mean_s {
                    Some(m) => law.scaled(m / law.mean_s()),
                    None => Ok(law),
                }
            }
        }
    }
}

impl LinkSpec {
    /// The family's name: `markov`, `semi-markov`, `gilbert-elliott`,
    /// `replay`.
    #[must_use]
    pub const fn family(&self) -> &'static str {
        match self {
            Self::Markov { .. } => "markov",
            Self::SemiMarkov { .. } => "semi-markov",
            Self::GilbertElliott { .. } => "gilbert-elliott",
            Self::Replay { .. } => "replay",
        }
    }

    /// Whether this is the paper's link (Markov, starting on): the link
    /// every sweep flew before links were data.
    #[must_use]
    pub fn is_paper_default(&self) -> bool {
        *self == Self::default()
    }

    /// A replay's log files, in order (`path`, or `paths`); empty for the
    /// other families.
    #[must_use]
    pub fn log_paths(&self) -> Vec<&str> {
        match self {
            Self::Replay { path, paths, .. } => {
                path.iter().chain(paths).map(String::as_str).collect()
            }
            _ => Vec::new(),
        }
    }

    /// Checks the parameters that do not depend on `P_A`.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming the field (`on.mean_s`, which `P_A`
    /// sets; `off`, a law without its mean; `loss_good`; `timeout_s`;
    /// `path`, given with `paths` or neither).
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Markov { .. } => Ok(()),
            Self::SemiMarkov { on, off, .. } => {
                if let Some(m) = on.given_mean_s() {
                    return Err(LinkError::OutOfRange {
                        field: "on.mean_s",
                        value: m,
                        allowed: "absent: the availability axis P_A sets the mean on period",
                    });
                }
                on.law(Some(1.0), "on")?;
                off.law(off.given_mean_s(), "off").map(|_| ())
            }
            Self::GilbertElliott {
                loss_good,
                loss_bad,
                ..
            } => GeParams::new(0.5, 0.5, *loss_good, *loss_bad).map(|_| ()),
            Self::Replay {
                path: Some(_),
                paths,
                ..
            } if !paths.is_empty() => Err(LinkError::OutOfRange {
                field: "path",
                value: f64::NAN,
                allowed: "one log `path` or a list `paths`, not both",
            }),
            Self::Replay {
                path: None, paths, ..
            } if paths.is_empty() => Err(LinkError::OutOfRange {
                field: "paths",
                value: 0.0,
                allowed: "a log `path` or a list `paths` of at least one log",
            }),
            Self::Replay {
                format, timeout_s, ..
            } => match (format, timeout_s) {
                (LogFormat::Switches, None) => Ok(()),
                (LogFormat::Switches, Some(t)) => Err(LinkError::OutOfRange {
                    field: "timeout_s",
                    value: *t,
                    allowed: "absent for a switch log (its states are given)",
                }),
                (_, Some(t)) if t.is_finite() && *t > 0.0 => Ok(()),
                (_, t) => Err(LinkError::OutOfRange {
                    field: "timeout_s",
                    value: t.unwrap_or(f64::NAN),
                    allowed: "given for a packet or tlog log, finite and > 0 s",
                }),
            },
        }
    }

    /// The link of one sample at availability `p_a`, with the Markov rates
    /// of `family` and the station's frame rate `frame_rate_hz` (for
    /// Gilbert-Elliott); `measured` holds the loaded records of a `replay`,
    /// one per log path (one log flies as [`AnyLink::Measured`], several
    /// as [`AnyLink::Logs`]).
    ///
    /// # Errors
    /// [`LinkError`] naming `p_a` or the parameter out of range;
    /// [`LinkError::OutOfRange`] naming `path` for a replay without its
    /// records.
    pub fn model(
        &self,
        p_a: f64,
        family: LinkFamily,
        frame_rate_hz: f64,
        measured: &[MeasuredLink],
    ) -> Result<AnyLink> {
        let p = Probability::new_named("p_a", p_a)?.get();
        Ok(match self {
            Self::Markov { start } => {
                AnyLink::Markov(MarkovLink::new(family.with_availability(p)?, *start))
            }
            Self::SemiMarkov { on, off, start } => {
                let off_law = off.law(off.given_mean_s(), "off")?;
                // E[T_on] = P_A / (1 - P_A) E[T_off]; P_A = 1: never off
                // once on (an on period longer than any flight).
                let mean_on_s = if p < 1.0 {
                    p / (1.0 - p) * off_law.mean_s()
                } else {
                    f64::MAX / 4.0
                };
                let on_law = on.law(Some(mean_on_s.max(f64::MIN_POSITIVE)), "on")?;
                AnyLink::SemiMarkov(SemiMarkovLink::new(on_law, off_law).with_start(*start))
            }
            Self::GilbertElliott {
                loss_good,
                loss_bad,
                start,
            } => {
                let rates = family.with_availability(p)?;
                let dt_s = 1.0 / frame_rate_hz;
                let chain = GeParams::from_ctmc(rates, dt_s)?;
                let params = GeParams::new(chain.p.get(), chain.r.get(), *loss_good, *loss_bad)?;
                AnyLink::GilbertElliott(GilbertElliott::new(params, dt_s, *start)?)
            }
            Self::Replay { .. } => match measured {
                [] => {
                    return Err(LinkError::OutOfRange {
                        field: "path",
                        value: f64::NAN,
                        allowed: "a loaded log (load the replay's log first)",
                    });
                }
                [one] => AnyLink::Measured(one.clone()),
                many => AnyLink::Logs(LogSet::new(many.to_vec())?),
            },
        })
    }
}

/// The link a [`LinkSpec`] builds for one sample.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyLink {
    /// The Markov chain.
    Markov(MarkovLink),
    /// A semi-Markov link.
    SemiMarkov(SemiMarkovLink),
    /// Gilbert-Elliott packet loss.
    GilbertElliott(GilbertElliott),
    /// A measured record.
    Measured(MeasuredLink),
    /// Several measured records, one drawn per flight.
    Logs(LogSet),
}

impl LinkModel for AnyLink {
    fn availability(&self) -> Probability {
        match self {
            Self::Markov(l) => l.availability(),
            Self::SemiMarkov(l) => l.availability(),
            Self::GilbertElliott(l) => l.availability(),
            Self::Measured(l) => l.availability(),
            Self::Logs(l) => l.availability(),
        }
    }

    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        match self {
            Self::Markov(l) => l.sample_trace_into(horizon_s, rng, out),
            Self::SemiMarkov(l) => l.sample_trace_into(horizon_s, rng, out),
            Self::GilbertElliott(l) => l.sample_trace_into(horizon_s, rng, out),
            Self::Measured(l) => l.sample_trace_into(horizon_s, rng, out),
            Self::Logs(l) => l.sample_trace_into(horizon_s, rng, out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::sample_rng;

    fn spec(json: &str) -> LinkSpec {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn the_default_is_the_papers_link_and_draws_its_traces() {
        let d = spec(r#"{"family": "markov"}"#);
        assert!(d.is_paper_default());
        let link = d.model(0.9, LinkFamily::paper(), 50.0, &[]).unwrap();
        let paper = MarkovLink::paper(0.9).unwrap();
        for i in 0..20 {
            assert_eq!(
                link.sample_trace(100.0, &mut sample_rng(5, i)).unwrap(),
                paper.sample_trace(100.0, &mut sample_rng(5, i)).unwrap()
            );
        }
        assert!(!spec(r#"{"family": "markov", "start": "stationary"}"#).is_paper_default());
    }

    #[test]
    fn a_semi_markov_link_has_the_stated_availability_in_every_law() {
        for on in [
            r#"{"law": "exponential"}"#,
            r#"{"law": "weibull", "shape": 0.6}"#,
            r#"{"law": "lognormal", "cv": 2.0}"#,
            r#"{"law": "empirical", "durations_s": [1.0, 5.0, 30.0]}"#,
        ] {
            let s = spec(&format!(
                r#"{{"family": "semi-markov", "on": {on}, "off": {{"law": "empirical", "durations_s": [0.2, 0.5, 4.0]}}}}"#
            ));
            s.validate().unwrap();
            for p_a in [0.5, 0.99, 0.99999] {
                let link = s.model(p_a, LinkFamily::paper(), 50.0, &[]).unwrap();
                assert!(
                    (link.availability().get() - p_a).abs() < 1e-12,
                    "{on} {p_a}"
                );
            }
        }
    }

    #[test]
    fn bad_specs_name_the_field() {
        let field = |s: &LinkSpec| match s.validate().unwrap_err() {
            LinkError::OutOfRange { field, .. } => field.to_string(),
            e => e.to_string(),
        };
        let s = spec(
            r#"{"family": "semi-markov", "on": {"law": "exponential", "mean_s": 3.0}, "off": {"law": "exponential", "mean_s": 1.0}}"#,
        );
        assert_eq!(field(&s), "on.mean_s");
        let s = spec(
            r#"{"family": "semi-markov", "on": {"law": "exponential"}, "off": {"law": "weibull", "shape": 0.5}}"#,
        );
        assert_eq!(field(&s), "off");
        let s = spec(
            r#"{"family": "semi-markov", "on": {"law": "weibull", "shape": 500.0}, "off": {"law": "exponential", "mean_s": 1.0}}"#,
        );
        assert_eq!(field(&s), "shape");
        let s = spec(r#"{"family": "replay", "format": "packets", "path": "x.csv"}"#);
        assert_eq!(field(&s), "timeout_s");
        let s = spec(r#"{"family": "gilbert-elliott", "loss_good": 0.0, "loss_bad": 1.5}"#);
        assert!(
            field(&s).contains("h_b") || field(&s).contains("loss"),
            "{}",
            field(&s)
        );
        for bad in [
            r#"{"family": "markov", "colour": 1}"#,
            r#"{"family": "satellite"}"#,
            r#"{"family": "semi-markov", "on": {"law": "gamma"}, "off": {"law": "exponential", "mean_s": 1.0}}"#,
        ] {
            assert!(serde_json::from_str::<LinkSpec>(bad).is_err(), "{bad}");
        }
    }
}
