//! The importance-sampled link a sweep's runner flies: the tilt, the
//! forcing horizon and the defensive share, recorded in the manifest.

use commlink::LinkTrace;
use commlink::importance::{TiltedMarkov, TraceStats};
use rcp_metrics::LinkRates;
use serde_json::{Value, json};

/// How a runner samples the link instead of the nominal Markov law: the
/// tilted rates, the forcing horizon `H` (s) and the defensive mixture's
/// nominal share `alpha` (see [`commlink::importance`]). The nominal rates
/// come from each sample's `P_A` and the runner's link family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImportanceLink {
    /// The sampling rates `lambda~_on`, `lambda~_off` (1/s).
    pub tilt: LinkRates,
    /// The forcing horizon `H` (s): every trace has an outage starting
    /// before it. `None`: no forcing.
    pub forcing_horizon_s: Option<f64>,
    /// The nominal law's share `alpha` in `[0, 1)` of the defensive mixture.
    pub defensive_alpha: f64,
}

impl ImportanceLink {
    /// The sampler of this link around the nominal rates `nominal`.
    ///
    /// # Errors
    /// [`commlink::LinkError::OutOfRange`] naming the tilt, `H` or `alpha`
    /// (see [`TiltedMarkov::new`]).
    pub fn sampler(&self, nominal: LinkRates) -> Result<TiltedMarkov, commlink::LinkError> {
        TiltedMarkov::new(
            nominal,
            self.tilt,
            self.forcing_horizon_s,
            self.defensive_alpha,
        )
    }

    /// The manifest's `importance` object.
    #[must_use]
    pub fn describe(&self) -> Value {
        json!({
            "tilt_lambda_on_per_s": self.tilt.lambda_on(),
            "tilt_lambda_off_per_s": self.tilt.lambda_off(),
            "forcing_horizon_s": self.forcing_horizon_s,
            "defensive_alpha": self.defensive_alpha,
        })
    }

    /// The link recorded by [`ImportanceLink::describe`]; `Err` names the
    /// field missing or out of range.
    pub(crate) fn from_json(v: &Value) -> Result<Self, (&'static str, String)> {
        let number = |field: &'static str| {
            v.get(field)
                .and_then(Value::as_f64)
                .ok_or((field, "missing or not a number".to_string()))
        };
        let tilt = LinkRates::new(
            number("tilt_lambda_on_per_s")?,
            number("tilt_lambda_off_per_s")?,
        )
        .map_err(|e| ("tilt_lambda_on_per_s", e.to_string()))?;
        let forcing_horizon_s = match v.get("forcing_horizon_s") {
            None | Some(Value::Null) => None,
            Some(_) => Some(number("forcing_horizon_s")?),
        };
        Ok(Self {
            tilt,
            forcing_horizon_s,
            defensive_alpha: number("defensive_alpha")?,
        })
    }
}

/// One flown trace's share in an importance-sampling estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceWeight {
    /// `ln L`, the log of the likelihood ratio of the nominal (forced) law
    /// to the sampling law, up to the flight's end.
    pub log_weight: f64,
    /// The trace's statistics up to the same time (for the cross-entropy
    /// update).
    pub stats: TraceStats,
}

impl TraceWeight {
    /// The weight of `trace`, sampled by `sampler`, of a flight that ended
    /// at `end_time_s`.
    ///
    /// # Errors
    /// [`commlink::LinkError`] naming `t_end_s` if it is not a duration.
    pub fn of(
        sampler: &TiltedMarkov,
        trace: &LinkTrace,
        end_time_s: f64,
    ) -> Result<Self, commlink::LinkError> {
        let until_s = match (sampler.forcing_horizon_s(), trace.switches_s().first()) {
            (Some(_), Some(&first)) => end_time_s.max(first),
            _ => end_time_s,
        };
        Ok(Self {
            log_weight: sampler.log_weight(trace, end_time_s)?,
            stats: TraceStats::of(trace, until_s)?,
        })
    }
}
