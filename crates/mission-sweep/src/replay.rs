//! Flying a sweep's row again: the [`SimRunnerFactory`] rebuilt from the
//! sweep's manifest, so that sample `i` can be re-flown (with a trajectory,
//! a figure) bit for bit as the sweep flew it.
//!
//! The manifest records the runner's [`RunnerFactory::describe`] output;
//! [`SimRunnerFactory::from_manifest`] parses every field of it back and
//! then checks that the rebuilt factory describes itself exactly as
//! recorded, so nothing that changes a row can be missed or misread.

use mission_sim::integrate::Method;
use mission_sim::mission::{parse_arrival, parse_autonomy, parse_lost_link};
use mission_sim::{CaptureCheck, Jitter, Mission, SampledStation, Station};
use rcp_metrics::{LinkFamily, Rate};
use serde_json::Value;

use crate::manifest::first_difference;
use crate::rare::ImportanceLink;
use crate::{LatencySplit, Manifest, RunnerFactory, SimRunnerFactory, SweepError};

fn rebuild(field: &str, reason: impl Into<String>) -> SweepError {
    SweepError::Rebuild {
        field: format!("runner.{field}"),
        reason: reason.into(),
    }
}

fn text<'a>(v: &'a Value, field: &str) -> Result<&'a str, SweepError> {
    v.get(field)
        .and_then(Value::as_str)
        .ok_or_else(|| rebuild(field, "missing or not a string"))
}

fn number(v: &Value, field: &str) -> Result<f64, SweepError> {
    v.get(field)
        .and_then(Value::as_f64)
        .ok_or_else(|| rebuild(field, "missing or not a number"))
}

fn optional_number(v: &Value, field: &str) -> Result<Option<f64>, SweepError> {
    match v.get(field) {
        None | Some(Value::Null) => Ok(None),
        Some(x) => x
            .as_f64()
            .map(Some)
            .ok_or_else(|| rebuild(field, "not a number")),
    }
}

/// The station of the manifest's `station` field.
fn station(v: &Value) -> Result<Station, SweepError> {
    if v.as_str() == Some("continuous") {
        return Ok(Station::Continuous);
    }
    let field = |k: &str| format!("station.{k}");
    let width = number(v, "jitter_s").map_err(|_| rebuild(&field("jitter_s"), "missing"))?;
    let jitter = match v.get("jitter").and_then(Value::as_str) {
        Some("none") => Jitter::None,
        Some("uniform") => Jitter::Uniform {
            half_width_s: width,
        },
        Some("normal") => Jitter::TruncatedNormal { sd_s: width },
        other => {
            return Err(rebuild(
                &field("jitter"),
                format!("unknown jitter {other:?}"),
            ));
        }
    };
    let overtaking = match v.get("overtaking").and_then(Value::as_str) {
        Some("drop-stale") => commlink::OvertakingRule::DropStale,
        Some("fifo") => commlink::OvertakingRule::Fifo,
        Some("out-of-order") => commlink::OvertakingRule::DeliverOutOfOrder,
        other => {
            return Err(rebuild(
                &field("overtaking"),
                format!("unknown rule {other:?}"),
            ));
        }
    };
    Ok(Station::Sampled(SampledStation {
        frame_rate_hz: number(v, "frame_rate_hz")
            .map_err(|_| rebuild(&field("frame_rate_hz"), "missing"))?,
        jitter,
        overtaking,
        lost_link_timeout_s: optional_number(v, "lost_link_timeout_s")
            .map_err(|_| rebuild(&field("lost_link_timeout_s"), "not a number"))?,
    }))
}

/// The integrator of the manifest's `method` field.
fn method(v: &Value) -> Result<Method, SweepError> {
    let bad = |k: &str| rebuild(&format!("method.{k}"), "missing or not a number");
    match v.get("integrator").and_then(Value::as_str) {
        Some("rk4") => Ok(Method::Rk4 {
            h_s: number(v, "h_s").map_err(|_| bad("h_s"))?,
        }),
        Some("dopri5") => Ok(Method::Dopri5 {
            rtol: number(v, "rtol").map_err(|_| bad("rtol"))?,
            atol: number(v, "atol").map_err(|_| bad("atol"))?,
            h_max_s: number(v, "h_max_s").map_err(|_| bad("h_max_s"))?,
        }),
        other => Err(rebuild(
            "method.integrator",
            format!("unknown integrator {other:?}"),
        )),
    }
}

/// The capture check of the manifest's `capture_check` field.
fn capture(v: &Value) -> Result<CaptureCheck, SweepError> {
    match v.get("capture").and_then(Value::as_str) {
        Some("exact") => Ok(CaptureCheck::Exact),
        Some("grid") => Ok(CaptureCheck::Grid {
            rate_hz: number(v, "rate_hz")
                .map_err(|_| rebuild("capture_check.rate_hz", "missing"))?,
        }),
        other => Err(rebuild(
            "capture_check.capture",
            format!("unknown capture check {other:?}"),
        )),
    }
}

/// The link family: the exact outage rate `lambda_on` when recorded (a
/// mean-outage family), else the cycle rate.
fn link_family(r: &Value) -> Result<LinkFamily, SweepError> {
    if let Some(lambda_on) = optional_number(r, "outage_rate_per_s")? {
        let rate = Rate::new(lambda_on).map_err(|e| rebuild("outage_rate_per_s", e.to_string()))?;
        return Ok(LinkFamily::OutageRate(rate));
    }
    match optional_number(r, "cycle_rate_per_s")? {
        Some(nu) => Ok(LinkFamily::CycleRate(
            Rate::new(nu).map_err(|e| rebuild("cycle_rate_per_s", e.to_string()))?,
        )),
        None => Err(rebuild(
            "cycle_rate_per_s",
            "neither a cycle rate nor an outage rate is recorded",
        )),
    }
}

impl SimRunnerFactory {
    /// The factory whose runners produced the rows of the sweep `manifest`
    /// describes: the mission loaded from the preset name or file the sweep
    /// recorded (its digest must match: an edited mission file is refused),
    /// and every simulator setting read back from the runner's description.
    ///
    /// # Errors
    /// [`SweepError::Rebuild`] naming the field: a test double's sweep, a
    /// mission that cannot be loaded or has changed, or a description that
    /// the rebuilt factory does not reproduce exactly.
    pub fn from_manifest(manifest: &Manifest) -> Result<Self, SweepError> {
        let r = &manifest.fingerprint.runner;
        let runner = text(r, "runner")?;
        if runner != "simulator" {
            return Err(rebuild(
                "runner",
                format!("the sweep ran {runner:?}, not the simulator"),
            ));
        }
        let name = &manifest.fingerprint.mission;
        let mission = Mission::load(name)
            .map_err(|e| rebuild("mission", format!("cannot load {name:?}: {e}")))?;
        let named =
            |field: &'static str| move |e: mission_sim::MissionError| rebuild(field, e.to_string());
        let mut f = Self::new(mission);
        let s = &mut f.settings;
        s.autonomy = parse_autonomy("autonomy", text(r, "autonomy")?).map_err(named("autonomy"))?;
        s.lost_link =
            parse_lost_link("lost_link", text(r, "lost_link")?).map_err(named("lost_link"))?;
        s.arrival = parse_arrival("arrival", text(r, "arrival")?).map_err(named("arrival"))?;
        s.station = station(r.get("station").unwrap_or(&Value::Null))?;
        s.method = method(r.get("method").unwrap_or(&Value::Null))?;
        s.capture = capture(r.get("capture_check").unwrap_or(&Value::Null))?;
        s.link_family = link_family(r)?;
        s.fly_after_completion_s = number(r, "fly_after_completion_s")?;
        s.max_steps = r
            .get("max_steps")
            .and_then(Value::as_u64)
            .ok_or_else(|| rebuild("max_steps", "missing or not an integer"))?;
        let split = text(r, "latency_model")?;
        f.latency = LatencySplit::from_name(split)
            .ok_or_else(|| rebuild("latency_model", format!("unknown split {split:?}")))?;
        f.min_altitude_rate_hz = number(r, "min_altitude_rate_hz")?;
        if let Some(v) = r.get("importance") {
            f.importance = Some(
                ImportanceLink::from_json(v)
                    .map_err(|(field, why)| rebuild(&format!("importance.{field}"), why))?,
            );
        }
        // Every field read back: the rebuilt factory must describe itself
        // exactly as recorded.
        if let Some((field, found, expected)) = first_difference(&f.describe(), r, "runner") {
            let why = if field.ends_with("mission_digest") {
                format!("the mission {name:?} has changed since the sweep")
            } else {
                format!("rebuilt as {found}, recorded as {expected}")
            };
            return Err(SweepError::Rebuild { field, reason: why });
        }
        Ok(f)
    }
}
