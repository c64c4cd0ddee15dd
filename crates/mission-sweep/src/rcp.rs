//! The closed-form RCP metrics of one link as a record: availability,
//! continuity, communicability, transaction time and compliance with an RCP
//! specification (`rcp_metrics`), the numbers of `rpas rcp --json` and of the
//! Python package's `rcp()`, computed in one place.
//!
//! ```
//! use mission_sweep::rcp::{RcpQuery, rcp_json};
//!
//! let q = RcpQuery::paper(0.95, 0.05); // P_A, eps (s); 448 bits at 2400 bit/s
//! let v = rcp_json(&q)?;
//! assert!(v["communicability"].as_f64().unwrap() < 0.95);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use rcp_metrics::{
    Bitrate, Bound, ComplianceReport, LatencyLimit, LinkFamily, LinkPerformance, LinkRates,
    Probability, RcpError, RcpSpec, Seconds, transaction_time,
};
use serde_json::{Value, json};

/// What to compute: the link, the message and the specification.
#[derive(Debug, Clone, PartialEq)]
pub struct RcpQuery {
    /// Steady-state availability `P_A`, in `[0, 1]`.
    pub availability: f64,
    /// One-way latency `eps`, s, `>= 0`.
    pub latency_s: f64,
    /// Message size `S_bits`, bits, `>= 0`.
    pub message_bits: f64,
    /// Bitrate `R_bitrate`.
    pub bitrate: Bitrate,
    /// What is held fixed while `P_A` varies (the paper: cycle rate 1/s).
    pub family: LinkFamily,
    /// The specification checked (built in: `rcp240`).
    pub spec: String,
    /// A required communicability: also the largest tolerable latency and
    /// the smallest availability that meet it.
    pub required_communicability: Option<f64>,
}

impl RcpQuery {
    /// The paper's link and message at `P_A = availability` and `eps =
    /// latency_s`: cycle rate 1/s, 448 bits at 2400 bit/s (VHF ACARS),
    /// checked against RCP 240.
    #[must_use]
    pub fn paper(availability: f64, latency_s: f64) -> Self {
        Self {
            availability,
            latency_s,
            message_bits: 448.0,
            bitrate: rcp_metrics::BitratePreset::VhfAcars.bitrate(),
            family: LinkFamily::paper(),
            spec: "rcp240".into(),
            required_communicability: None,
        }
    }
}

/// A bad query: the field and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RcpQueryError {
    /// A value the formulas refuse.
    #[error("invalid value for {field}: {source}")]
    Value {
        /// The field (`availability`, `latency_s`, `message_bits`, ...).
        field: &'static str,
        /// Why.
        source: RcpError,
    },
    /// An unknown specification.
    #[error("invalid value for spec: unknown specification `{name}` (built in: {builtin})")]
    Spec {
        /// The name given.
        name: String,
        /// The built-in names.
        builtin: String,
    },
}

/// Everything an [`RcpQuery`] computes, before formatting.
#[derive(Debug, Clone)]
pub struct RcpOutcome {
    /// The link's rates.
    pub rates: LinkRates,
    /// The transaction time `tau_msg = S_bits / R_bitrate`.
    pub tau_msg: Seconds,
    /// The one-way latency `eps`.
    pub eps: Seconds,
    /// The continuity `P_C(tau_msg + eps)`.
    pub continuity: Probability,
    /// The communicability `P_comm`.
    pub communicability: Probability,
    /// The specification checked.
    pub spec: RcpSpec,
    /// Its compliance report.
    pub report: ComplianceReport,
    /// With a required communicability: `(required, max latency, min
    /// availability)`.
    pub inverse: Option<(Probability, Option<LatencyLimit>, Probability)>,
}

/// Computes the query's metrics.
///
/// # Errors
/// [`RcpQueryError`] naming the field the formulas refuse, or an unknown
/// specification.
pub fn rcp_outcome(q: &RcpQuery) -> Result<RcpOutcome, RcpQueryError> {
    let bad = |field| move |source| RcpQueryError::Value { field, source };
    let rates = q
        .family
        .with_availability(q.availability)
        .map_err(bad("availability"))?;
    let tau_msg = transaction_time(q.message_bits, q.bitrate).map_err(bad("message_bits"))?;
    let eps = Seconds::new_named("latency_s", q.latency_s).map_err(bad("latency_s"))?;
    let one_way =
        Seconds::new_named("tau_msg + eps", tau_msg.get() + eps.get()).map_err(bad("latency_s"))?;
    let spec = RcpSpec::builtin(&q.spec).ok_or_else(|| RcpQueryError::Spec {
        name: q.spec.clone(),
        builtin: RcpSpec::BUILTIN_NAMES.join(", "),
    })?;
    let link = LinkPerformance {
        rates,
        tau_msg,
        latency: eps,
        integrity_per_flight_hour: None,
    };
    let report = spec.check(&link).map_err(bad("spec"))?;
    let inverse = match q.required_communicability {
        Some(r) => {
            let req = Probability::new_named("required_communicability", r)
                .map_err(bad("required_communicability"))?;
            Some((
                req,
                rates.max_latency_for(req, tau_msg),
                q.family.min_availability_for(req, tau_msg, eps),
            ))
        }
        None => None,
    };
    Ok(RcpOutcome {
        rates,
        tau_msg,
        eps,
        continuity: rates.continuity(one_way),
        communicability: rates.communicability(tau_msg, eps),
        spec,
        report,
        inverse,
    })
}

/// The query's metrics as the JSON object of `rpas rcp --json`.
///
/// # Errors
/// As [`rcp_outcome`].
pub fn rcp_json(q: &RcpQuery) -> Result<Value, RcpQueryError> {
    Ok(to_json(q, &rcp_outcome(q)?))
}

/// `>=` or `<=`.
#[must_use]
pub const fn bound_str(b: Bound) -> &'static str {
    match b {
        Bound::AtLeast => ">=",
        Bound::AtMost => "<=",
    }
}

/// JSON numbers cannot be infinite: an unlimited latency is `null`.
fn finite_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// The outcome of `q` as JSON.
#[must_use]
pub fn to_json(q: &RcpQuery, out: &RcpOutcome) -> Value {
    let criteria: Vec<Value> = out
        .report
        .criteria
        .iter()
        .map(|c| {
            json!({
                "name": c.name,
                "value": c.value,
                "requirement": c.requirement,
                "bound": bound_str(c.bound),
                "status": c.status.as_str(),
            })
        })
        .collect();
    let mut v = json!({
        "availability": out.rates.availability().get(),
        "continuity": out.continuity.get(),
        "communicability": out.communicability.get(),
        "transaction_time_s": out.tau_msg.get(),
        "latency_s": out.eps.get(),
        "one_way_time_s": out.tau_msg.get() + out.eps.get(),
        "lambda_on_per_s": out.rates.lambda_on(),
        "lambda_off_per_s": out.rates.lambda_off(),
        "message_bits": q.message_bits,
        "bitrate_bps": q.bitrate.bits_per_s(),
        "compliance": {
            "spec": out.spec.name,
            "source": out.spec.source,
            "complies": out.report.complies(),
            "fully_assessed": out.report.fully_assessed(),
            "criteria": criteria,
        },
    });
    if let Some((req, max_eps, min_pa)) = out.inverse {
        v["required_communicability"] = json!(req.get());
        v["max_latency_s"] = match max_eps {
            None => Value::Null,
            Some(l) => finite_or_null(l.as_secs()),
        };
        v["max_latency_unlimited"] = json!(matches!(max_eps, Some(LatencyLimit::Unlimited)));
        v["max_latency_attainable"] = json!(max_eps.is_some());
        v["min_availability"] = json!(min_pa.get());
    }
    v
}
