//! RCP specifications as data, and compliance checks of a link against them.
//!
//! A specification bounds the four RCP parameters: transaction time (the
//! nominal time `TT` within which 95 % of transactions complete, and the
//! expiration time `ET` after which the transaction must be abandoned),
//! continuity at each of them, availability, and integrity.
//!
//! # How a link is judged
//! This crate knows the *technical* part of a transaction only: a message of
//! duration `tau_msg` crossing a two-state Markov link with one-way latency
//! `eps`, in a **single attempt** (no retransmission). Such a transaction,
//! started while the link is on, completes at `tau_msg + eps` if the link
//! stays on that long, which has probability `P_C(tau_msg + eps)`. Hence the
//! continuity within a time limit `T` is `P_C(tau_msg + eps)` when
//! `tau_msg + eps <= T` and 0 otherwise. Human and ground-network parts of an
//! RCP transaction are not modelled: add them to `eps` if they matter.

use crate::error::{RcpError, Result};
use crate::link::LinkRates;
use crate::units::{Probability, Seconds};

/// An RCP specification: the requirements of one RCP type.
#[derive(Debug, Clone, PartialEq)]
pub struct RcpSpec {
    /// The designator, e.g. `"RCP 240/D"`.
    pub name: String,
    /// Where the numbers come from (a document and edition), or a note that
    /// the user defined them.
    pub source: String,
    /// Expiration time `ET` (s): the longest a transaction may take before it
    /// is abandoned.
    pub expiration_time: Seconds,
    /// Nominal transaction time `TT` (s): the time within which 95 % of
    /// transactions complete. Must not exceed [`RcpSpec::expiration_time`].
    pub nominal_transaction_time: Seconds,
    /// Required continuity within `ET`.
    pub continuity_at_et: Probability,
    /// Required continuity within `TT`.
    pub continuity_at_tt: Probability,
    /// Required availability for safety.
    pub availability_safety: Probability,
    /// Required availability for efficiency (`None` when not specified).
    pub availability_efficiency: Option<Probability>,
    /// Integrity: the largest acceptable rate of undetected errors, per
    /// flight hour (`None` when not specified).
    pub integrity_per_flight_hour: Option<f64>,
}

impl RcpSpec {
    /// RCP 240/D of ICAO Doc 9869 *Performance-based Communication and
    /// Surveillance (PBCS) Manual*, 2nd edition (2017), for CPDLC: ET 240 s,
    /// TT 210 s, continuity 0.999 at ET and 0.95 at TT, availability 0.999
    /// (safety) and 0.9999 (efficiency), integrity 1e-5 per flight hour.
    #[must_use]
    pub fn rcp_240() -> Self {
        Self {
            name: "RCP 240/D".to_owned(),
            source: "ICAO Doc 9869, 2nd edition (2017)".to_owned(),
            expiration_time: Seconds(240.0),
            nominal_transaction_time: Seconds(210.0),
            continuity_at_et: Probability(0.999),
            continuity_at_tt: Probability(0.95),
            availability_safety: Probability(0.999),
            availability_efficiency: Some(Probability(0.9999)),
            integrity_per_flight_hour: Some(1e-5),
        }
    }

    /// The built-in specification called `name` (case-insensitive; `"rcp240"`,
    /// `"rcp-240"` and `"RCP 240/D"` all name [`RcpSpec::rcp_240`]).
    #[must_use]
    pub fn builtin(name: &str) -> Option<Self> {
        let key: String = name
            .chars()
            .filter(char::is_ascii_alphanumeric)
            .collect::<String>()
            .to_ascii_lowercase();
        match key.as_str() {
            "rcp240" | "rcp240d" => Some(Self::rcp_240()),
            _ => None,
        }
    }

    /// The names of the built-in specifications.
    pub const BUILTIN_NAMES: [&'static str; 1] = ["rcp240"];

    /// Checks the relations between fields that their types cannot: `TT <= ET`,
    /// `C(ET) >= C(TT)` (completing within the longer time is at least as
    /// likely), and a finite, non-negative integrity rate.
    ///
    /// # Errors
    /// [`RcpError::Inconsistent`] or [`RcpError::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if self.nominal_transaction_time > self.expiration_time {
            return Err(RcpError::Inconsistent {
                field: "nominal_transaction_time",
                value: self.nominal_transaction_time.get(),
                relation: "at most",
                other: "expiration_time",
                other_value: self.expiration_time.get(),
            });
        }
        if self.continuity_at_et < self.continuity_at_tt {
            return Err(RcpError::Inconsistent {
                field: "continuity_at_et",
                value: self.continuity_at_et.get(),
                relation: "at least",
                other: "continuity_at_tt",
                other_value: self.continuity_at_tt.get(),
            });
        }
        if let Some(i) = self.integrity_per_flight_hour {
            crate::units::non_negative("integrity_per_flight_hour", i)?;
        }
        Ok(())
    }

    /// Judges `link` against every criterion of the specification (see the
    /// [module documentation](self) for the single-attempt model).
    ///
    /// # Errors
    /// Those of [`RcpSpec::validate`].
    pub fn check(&self, link: &LinkPerformance) -> Result<ComplianceReport> {
        self.validate()?;
        let t = link.one_way_time_s();
        let p_c = link.rates.continuity(Seconds(t)).get();
        let within = |limit: Seconds| if t <= limit.get() { p_c } else { 0.0 };
        let a = link.rates.availability().get();
        let mut criteria = vec![
            Criterion::at_most("transaction_time_s", t, self.nominal_transaction_time.get()),
            Criterion::at_least(
                "continuity_at_tt",
                within(self.nominal_transaction_time),
                self.continuity_at_tt.get(),
            ),
            Criterion::at_least(
                "continuity_at_et",
                within(self.expiration_time),
                self.continuity_at_et.get(),
            ),
            Criterion::at_least("availability_safety", a, self.availability_safety.get()),
        ];
        if let Some(req) = self.availability_efficiency {
            criteria.push(Criterion::at_least("availability_efficiency", a, req.get()));
        }
        if let Some(req) = self.integrity_per_flight_hour {
            criteria.push(match link.integrity_per_flight_hour {
                Some(v) => Criterion::at_most("integrity_per_flight_hour", v, req),
                None => Criterion {
                    name: "integrity_per_flight_hour",
                    value: None,
                    requirement: req,
                    bound: Bound::AtMost,
                    status: Status::NotAssessed,
                },
            });
        }
        Ok(ComplianceReport {
            spec: self.name.clone(),
            criteria,
        })
    }
}

/// What is known of a link for a compliance check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkPerformance {
    /// The Markov link.
    pub rates: LinkRates,
    /// Transaction (message) time `tau_msg` (s).
    pub tau_msg: Seconds,
    /// One-way latency `eps` (s).
    pub latency: Seconds,
    /// Undetected-error rate per flight hour, when known. The on/off model
    /// says nothing about integrity, so without it the integrity criterion
    /// is reported as [`Status::NotAssessed`].
    pub integrity_per_flight_hour: Option<f64>,
}

impl LinkPerformance {
    /// The one-way time of a transaction, `tau_msg + eps` (s).
    #[must_use]
    pub fn one_way_time_s(&self) -> f64 {
        self.tau_msg.get() + self.latency.get()
    }
}

/// Which side of the requirement passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// The value must be `>=` the requirement.
    AtLeast,
    /// The value must be `<=` the requirement.
    AtMost,
}

/// The outcome of one criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The requirement is met.
    Pass,
    /// The requirement is not met.
    Fail,
    /// The link description has no value to judge (e.g. integrity).
    NotAssessed,
}

impl Status {
    /// `"pass"`, `"fail"` or `"not assessed"`.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Pass => "pass",
            Self::Fail => "fail",
            Self::NotAssessed => "not assessed",
        }
    }
}

/// One line of a compliance report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criterion {
    /// The criterion, named like the specification field it checks.
    pub name: &'static str,
    /// The link's value (`None` when not assessed).
    pub value: Option<f64>,
    /// The required value.
    pub requirement: f64,
    /// Which side of the requirement passes.
    pub bound: Bound,
    /// The outcome.
    pub status: Status,
}

impl Criterion {
    fn at_least(name: &'static str, value: f64, requirement: f64) -> Self {
        Self::judged(name, value, requirement, Bound::AtLeast)
    }

    fn at_most(name: &'static str, value: f64, requirement: f64) -> Self {
        Self::judged(name, value, requirement, Bound::AtMost)
    }

    fn judged(name: &'static str, value: f64, requirement: f64, bound: Bound) -> Self {
        let ok = match bound {
            Bound::AtLeast => value >= requirement,
            Bound::AtMost => value <= requirement,
        };
        Self {
            name,
            value: Some(value),
            requirement,
            bound,
            status: if ok { Status::Pass } else { Status::Fail },
        }
    }
}

/// The result of [`RcpSpec::check`]: every criterion with its value,
/// requirement and outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplianceReport {
    /// The name of the specification checked.
    pub spec: String,
    /// One entry per criterion, in a stable order.
    pub criteria: Vec<Criterion>,
}

impl ComplianceReport {
    /// `true` when no assessed criterion fails (criteria that could not be
    /// assessed do not count against the link; see
    /// [`ComplianceReport::fully_assessed`]).
    #[must_use]
    pub fn complies(&self) -> bool {
        self.criteria.iter().all(|c| c.status != Status::Fail)
    }

    /// `true` when every criterion could be assessed.
    #[must_use]
    pub fn fully_assessed(&self) -> bool {
        self.criteria
            .iter()
            .all(|c| c.status != Status::NotAssessed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(p_a: f64, eps: f64) -> LinkPerformance {
        LinkPerformance {
            rates: LinkRates::paper(p_a).unwrap(),
            tau_msg: Seconds::new(0.1867).unwrap(),
            latency: Seconds::new(eps).unwrap(),
            integrity_per_flight_hour: None,
        }
    }

    fn status(r: &ComplianceReport, name: &str) -> Status {
        r.criteria.iter().find(|c| c.name == name).unwrap().status
    }

    #[test]
    fn rcp_240_is_valid_and_found_by_name() {
        let s = RcpSpec::rcp_240();
        s.validate().unwrap();
        assert_eq!(RcpSpec::builtin("RCP 240/D"), Some(s.clone()));
        assert_eq!(RcpSpec::builtin("rcp-240"), Some(s));
        assert_eq!(RcpSpec::builtin("rcp 999"), None);
    }

    #[test]
    fn availability_decides_the_availability_criteria() {
        let spec = RcpSpec::rcp_240();
        let r = spec.check(&link(0.95, 0.05)).unwrap();
        assert_eq!(status(&r, "availability_safety"), Status::Fail);
        assert_eq!(status(&r, "transaction_time_s"), Status::Pass);
        assert_eq!(status(&r, "integrity_per_flight_hour"), Status::NotAssessed);
        assert!(!r.complies());
        let r = spec.check(&link(0.99995, 0.05)).unwrap();
        assert_eq!(status(&r, "availability_safety"), Status::Pass);
        assert_eq!(status(&r, "availability_efficiency"), Status::Pass);
        assert!(r.complies());
        assert!(!r.fully_assessed());
    }

    #[test]
    fn a_transaction_longer_than_tt_fails_continuity_at_tt() {
        let mut spec = RcpSpec::rcp_240();
        spec.nominal_transaction_time = Seconds::new(0.1).unwrap();
        let r = spec.check(&link(1.0, 0.05)).unwrap();
        assert_eq!(status(&r, "transaction_time_s"), Status::Fail);
        assert_eq!(status(&r, "continuity_at_tt"), Status::Fail);
        assert_eq!(status(&r, "continuity_at_et"), Status::Pass);
    }

    #[test]
    fn inconsistent_user_specs_are_rejected_by_field() {
        let mut spec = RcpSpec::rcp_240();
        spec.nominal_transaction_time = Seconds::new(300.0).unwrap();
        let e = spec.validate().unwrap_err();
        assert!(e.to_string().contains("nominal_transaction_time"), "{e}");
        let mut spec = RcpSpec::rcp_240();
        spec.integrity_per_flight_hour = Some(f64::NAN);
        let e = spec.check(&link(0.9, 0.0)).unwrap_err();
        assert!(e.to_string().contains("integrity_per_flight_hour"), "{e}");
    }
}
