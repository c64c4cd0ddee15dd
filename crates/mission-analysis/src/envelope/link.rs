//! The link a sweep flew, beside its envelope: the family and spec of a
//! sweep that did not fly the paper's link, and for a replayed log the
//! measured link's RCP metrics and outage-length distribution, from the
//! record the manifest keeps (`mission_sweep::LinkChoice::describe`), so no
//! log has to travel with the sweep.

use rcp_metrics::{MeasuredMetrics, Seconds};
use serde::Serialize;

/// The link of a sweep (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkSummary {
    /// The family: `markov`, `semi-markov`, `gilbert-elliott`, `replay`.
    pub family: String,
    /// The link file as given, `None` for a mission file's `[link]` table.
    pub file: Option<String>,
    /// The spec, as the manifest records it.
    pub spec: serde_json::Value,
    /// A replay's measured record; `None` for the model families.
    pub measured: Option<MeasuredSummary>,
}

/// The RCP metrics of a replayed link's record, its logs pooled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredSummary {
    /// Logs in the replay.
    pub logs: usize,
    /// The availability the sweep flew: the mean of the logs' on-fractions
    /// (each log is drawn equally often).
    pub availability: f64,
    /// The pooled records' length `D` (s).
    pub duration_s: f64,
    /// The pooled on-fraction `sum T_on / D`.
    pub pooled_availability: f64,
    /// Number of outages.
    pub outages: usize,
    /// Mean outage (s).
    pub mean_outage_s: f64,
    /// Median outage (s).
    pub median_outage_s: f64,
    /// 95th-percentile outage (s).
    pub p95_outage_s: f64,
    /// Longest outage (s).
    pub max_outage_s: f64,
    /// Mean on period (s).
    pub mean_on_s: f64,
    /// The transaction time `tau_msg` (s) of the continuity below.
    pub tau_msg_s: f64,
    /// The continuity `P_C(tau_msg) = sum max(0, T_on - tau_msg) / sum T_on`.
    pub continuity: f64,
    /// Every outage (s), sorted: the distribution's figure and CSV.
    pub outage_durations_s: Vec<f64>,
    /// The per-packet latency of each packet log, in the spec's order
    /// (empty for switch and telemetry logs).
    pub packet_latency: Vec<PacketLatency>,
}

/// The one-way latency statistics of a packet log (s), as the manifest
/// records them (`commlink::LatencyStats`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct PacketLatency {
    /// Packets sent.
    pub sent: u64,
    /// Packets received.
    pub received: u64,
    /// Mean (s).
    pub mean_s: f64,
    /// Median (s).
    pub median_s: f64,
    /// 95th percentile (s).
    pub p95_s: f64,
    /// Largest (s).
    pub max_s: f64,
}

/// The link of the manifest's runner description `runner` (its `link`
/// entry), with the continuity over `tau_msg_s`; `None` for the paper's
/// link (no entry).
///
/// # Errors
/// A message naming the manifest field that is missing or malformed.
pub fn link_summary(
    runner: &serde_json::Value,
    tau_msg_s: f64,
) -> Result<Option<LinkSummary>, String> {
    let Some(link) = runner.get("link") else {
        return Ok(None);
    };
    let spec = link.get("spec").cloned().unwrap_or_default();
    let family = spec
        .get("family")
        .and_then(serde_json::Value::as_str)
        .ok_or("manifest: `link.spec.family` is missing")?
        .to_string();
    let measured = match link.get("measured") {
        Some(m) => Some(measured_summary(m, tau_msg_s)?),
        None => None,
    };
    Ok(Some(LinkSummary {
        family,
        file: link
            .get("file")
            .and_then(serde_json::Value::as_str)
            .map(str::to_string),
        spec,
        measured,
    }))
}

/// The intervals `(start_s, end_s, on)` of one log's record in the
/// manifest: `initial_on`, `switches_s`, `duration_s`.
fn intervals(log: &serde_json::Value, k: usize) -> Result<Vec<(f64, f64, bool)>, String> {
    let field = |name: &str| format!("manifest: `link.measured.logs[{k}].{name}`");
    let mut on = log
        .get("initial_on")
        .and_then(serde_json::Value::as_bool)
        .ok_or_else(|| field("initial_on") + " is missing")?;
    let duration_s = log
        .get("duration_s")
        .and_then(serde_json::Value::as_f64)
        .ok_or_else(|| field("duration_s") + " is missing")?;
    let switches = log
        .get("switches_s")
        .and_then(serde_json::Value::as_array)
        .ok_or_else(|| field("switches_s") + " is missing")?;
    let mut out = Vec::with_capacity(switches.len() + 1);
    let mut from = 0.0;
    for s in switches {
        let t = s
            .as_f64()
            .ok_or_else(|| field("switches_s") + " holds a non-number")?;
        out.push((from, t, on));
        (from, on) = (t, !on);
    }
    out.push((from, duration_s, on));
    Ok(out)
}

fn measured_summary(m: &serde_json::Value, tau_msg_s: f64) -> Result<MeasuredSummary, String> {
    let logs = m
        .get("logs")
        .and_then(serde_json::Value::as_array)
        .ok_or("manifest: `link.measured.logs` is missing")?;
    let mut all = Vec::new();
    let mut packet_latency = Vec::new();
    for (k, log) in logs.iter().enumerate() {
        all.extend(intervals(log, k)?);
        if let Some(l) = log.get("latency") {
            packet_latency.push(
                serde_json::from_value(l.clone())
                    .map_err(|e| format!("manifest: `link.measured.logs[{k}].latency`: {e}"))?,
            );
        }
    }
    let mut outage_durations_s: Vec<f64> = all
        .iter()
        .filter(|iv| !iv.2 && iv.1 > iv.0)
        .map(|iv| iv.1 - iv.0)
        .collect();
    outage_durations_s.sort_by(f64::total_cmp);
    let metrics = MeasuredMetrics::from_intervals(all).map_err(|e| format!("manifest: {e}"))?;
    let tau = Seconds::new_named("tau_msg_s", tau_msg_s).map_err(|e| e.to_string())?;
    Ok(MeasuredSummary {
        logs: logs.len(),
        availability: m
            .get("availability")
            .and_then(serde_json::Value::as_f64)
            .ok_or("manifest: `link.measured.availability` is missing")?,
        duration_s: metrics.duration_s,
        pooled_availability: metrics.availability.get(),
        outages: metrics.outages,
        mean_outage_s: metrics.mean_outage_s,
        median_outage_s: metrics.median_outage_s,
        p95_outage_s: metrics.p95_outage_s,
        max_outage_s: metrics.max_outage_s,
        mean_on_s: metrics.mean_on_s,
        tau_msg_s,
        continuity: metrics.continuity(tau).get(),
        outage_durations_s,
        packet_latency,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_papers_link_has_no_summary_and_a_replay_its_record() {
        assert_eq!(link_summary(&json!({"autonomy": "onboard"}), 0.1), Ok(None));
        let runner = json!({"link": {
            "file": "l.toml",
            "spec": {"family": "replay", "format": "switches", "paths": ["a.csv", "b.csv"]},
            "measured": {"availability": 0.9, "logs": [
                {"initial_on": true, "duration_s": 10.0, "switches_s": [2.0, 3.0]},
                {"initial_on": false, "duration_s": 10.0, "switches_s": [0.5],
                 "latency": {"sent": 10, "received": 9, "mean_s": 0.1, "median_s": 0.09,
                             "p95_s": 0.2, "max_s": 0.3}},
            ]},
        }});
        let s = link_summary(&runner, 0.5).unwrap().unwrap();
        assert_eq!(s.family, "replay");
        assert_eq!(s.file.as_deref(), Some("l.toml"));
        let m = s.measured.unwrap();
        assert_eq!(m.logs, 2);
        assert_eq!(m.outage_durations_s, vec![0.5, 1.0]);
        assert!((m.pooled_availability - 18.5 / 20.0).abs() < 1e-15);
        // On periods 2, 7 and 9.5 s: P_C(0.5) = (1.5 + 6.5 + 9) / 18.5.
        assert!((m.continuity - 17.0 / 18.5).abs() < 1e-15);
        assert_eq!(m.packet_latency.len(), 1);
        assert_eq!(m.packet_latency[0].received, 9);
        let bad = json!({"link": {"spec": {"family": "replay"}, "measured": {"availability": 1.0, "logs": [{"duration_s": 1.0}]}}});
        let e = link_summary(&bad, 0.1).unwrap_err();
        assert!(e.contains("logs[0].initial_on"), "{e}");
    }
}
