//! `rpas_c2.rcp`: the closed-form RCP metrics of a Markov link.

use mission_sweep::rcp::{RcpQuery, RcpQueryError, rcp_json};
use pyo3::prelude::*;
use rcp_metrics::{Bitrate, BitratePreset, LinkFamily, Rate};

use crate::convert::{json_to_py, value_error};

/// The closed-form RCP metrics of a two-state Markov C2 link, as the dict of
/// `rpas rcp --json` (the same keys and values).
///
/// Arguments: `availability` P_A in [0, 1]; `latency_s` the one-way latency
/// eps in s (>= 0); `message_bits` S_bits (>= 0) and `bitrate_bps` R_bitrate
/// in bit/s (> 0; or a preset name: "acars", "aeromacs", "vdl2") of the
/// transaction time tau_msg = S_bits / R_bitrate; `cycle_rate` lambda_on +
/// lambda_off in 1/s (the paper: 1) or `mean_outage_s` 1 / lambda_on
/// instead; `spec` the RCP specification checked ("rcp240");
/// `required_communicability` in [0, 1] adds the largest tolerable latency
/// and the smallest availability that meet it.
///
/// Raises `ValueError` naming the argument and its range.
#[pyfunction]
#[pyo3(signature = (availability, latency_s, message_bits = 448.0, bitrate_bps = None, cycle_rate = None, mean_outage_s = None, spec = "rcp240", required_communicability = None))]
#[allow(
    clippy::too_many_arguments,
    reason = "a Python function's keyword arguments"
)]
pub(crate) fn rcp<'py>(
    py: Python<'py>,
    availability: f64,
    latency_s: f64,
    message_bits: f64,
    bitrate_bps: Option<&Bound<'py, PyAny>>,
    cycle_rate: Option<f64>,
    mean_outage_s: Option<f64>,
    spec: &str,
    required_communicability: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let bitrate = bitrate_of(bitrate_bps)?;
    let family = match (cycle_rate, mean_outage_s) {
        (Some(_), Some(_)) => {
            return Err(value_error(
                "cycle_rate and mean_outage_s cannot be combined",
            ));
        }
        (None, Some(t)) => LinkFamily::mean_outage(t)
            .map_err(|_| value_error(format!("mean_outage_s must be finite and > 0 s, got {t}")))?,
        (nu, None) => {
            let nu = nu.unwrap_or(1.0);
            LinkFamily::CycleRate(Rate::new(nu).map_err(|_| {
                value_error(format!("cycle_rate must be finite and > 0 per s, got {nu}"))
            })?)
        }
    };
    let q = RcpQuery {
        availability,
        latency_s,
        message_bits,
        bitrate,
        family,
        spec: spec.to_string(),
        required_communicability,
    };
    let v = rcp_json(&q).map_err(|e| match e {
        RcpQueryError::Value { field, source } => value_error(format!("{field}: {source}")),
        other => value_error(other),
    })?;
    json_to_py(py, &v)
}

/// The bitrate argument: a number of bit/s or a preset name (default VHF
/// ACARS, 2400 bit/s).
fn bitrate_of(arg: Option<&Bound<'_, PyAny>>) -> PyResult<Bitrate> {
    let Some(arg) = arg else {
        return Ok(BitratePreset::VhfAcars.bitrate());
    };
    if let Ok(name) = arg.extract::<String>() {
        return BitratePreset::from_name(&name)
            .map(BitratePreset::bitrate)
            .ok_or_else(|| {
                let names: Vec<&str> = BitratePreset::ALL.iter().map(|p| p.name()).collect();
                value_error(format!(
                    "bitrate_bps must be a bitrate in bit/s or one of {}, got {name:?}",
                    names.join(", ")
                ))
            });
    }
    let bps: f64 = arg
        .extract()
        .map_err(|_| value_error("bitrate_bps must be a number of bit/s or a preset name"))?;
    Bitrate::new(bps).map_err(|_| {
        value_error(format!(
            "bitrate_bps must be a finite bitrate in (0, inf) bit/s, got {bps}"
        ))
    })
}
