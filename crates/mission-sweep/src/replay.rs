//! Flying a sweep's row again: the [`SimRunnerFactory`] rebuilt from the
//! sweep's manifest, so that sample `i` can be re-flown (with a trajectory,
//! a figure) bit for bit as the sweep flew it.
//!
//! The manifest records the runner's [`RunnerFactory::describe`] output.
//! [`SimRunnerFactory::from_manifest`] reads every simulator option back
//! from where its declaration ([`crate::options::OPTIONS`]) says the
//! manifest records it, builds the factory from those options over the
//! default settings, and then checks that the rebuilt factory describes
//! itself exactly as recorded, so nothing that changes a row can be missed
//! or misread.

use mission_sim::{Mission, SimSettings};
use serde_json::Value;

use crate::manifest::first_difference;
use crate::options::{OPTIONS, OptionDef, OptionKind, OptionValue, SimOptions, Style};
use crate::rare::ImportanceLink;
use crate::{Manifest, RunnerFactory, SimRunnerFactory, SweepError};

fn rebuild(field: &str, reason: impl Into<String>) -> SweepError {
    SweepError::Rebuild {
        field: format!("runner.{field}"),
        reason: reason.into(),
    }
}

/// The value the runner description `r` records at the declaration's
/// `/`-separated path; a composite setting (`station`, an object when the
/// station is sampled) records its own kind under its own name. `None`
/// where nothing (or `null`) is recorded.
fn recorded<'a>(r: &'a Value, path: &str) -> Option<&'a Value> {
    let mut v = r;
    for key in path.split('/') {
        v = v.get(key)?;
    }
    if let (Value::Object(map), Some(last)) = (v, path.rsplit('/').next()) {
        v = map.get(last)?;
    }
    (!v.is_null()).then_some(v)
}

/// The option value of `def` recorded as `v`.
fn option_value(def: &OptionDef, v: &Value) -> Result<OptionValue, SweepError> {
    let path = def.manifest.replace('/', ".");
    match (def.kind, v) {
        (OptionKind::Name(_) | OptionKind::Path, Value::String(s)) => {
            Ok(OptionValue::Text(s.clone()))
        }
        (OptionKind::Integer, _) => v
            .as_u64()
            .map(OptionValue::Integer)
            .ok_or_else(|| rebuild(&path, "not a whole number")),
        (OptionKind::Number, _) => v
            .as_f64()
            .map(OptionValue::Number)
            .ok_or_else(|| rebuild(&path, "not a number")),
        (OptionKind::Name(_) | OptionKind::Path, _) => Err(rebuild(&path, "not a name")),
    }
}

/// The simulator options the runner description `r` records.
fn recorded_options(r: &Value) -> Result<SimOptions, SweepError> {
    let mut options = SimOptions::default();
    for def in OPTIONS.iter().filter(|d| !d.manifest.is_empty()) {
        if let Some(v) = recorded(r, def.manifest) {
            let value = option_value(def, v)?;
            options
                .set(def.name, value)
                .map_err(|e| rebuild(&def.manifest.replace('/', "."), e.to_string()))?;
        }
    }
    Ok(options)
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
        let runner = r
            .get("runner")
            .and_then(Value::as_str)
            .ok_or_else(|| rebuild("runner", "missing or not a string"))?;
        if runner != "simulator" {
            return Err(rebuild(
                "runner",
                format!("the sweep ran {runner:?}, not the simulator"),
            ));
        }
        let name = &manifest.fingerprint.mission;
        let mission = Mission::load(name)
            .map_err(|e| rebuild("mission", format!("cannot load {name:?}: {e}")))?;
        let options = recorded_options(r)?;
        let mut f = options
            .factory_over(mission, Some(SimSettings::default()))
            .map_err(|e| rebuild(&e.option, e.render(Style::Keyword)))?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::option;

    /// Every option is read back from the manifest of a configuration
    /// that gives it (or, for `mean_outage_s`, through the exact rate its
    /// declaration names).
    #[test]
    fn every_declared_option_is_recorded_where_its_declaration_says() {
        let text = |s: &str| OptionValue::Text(s.into());
        let link = std::env::temp_dir().join(format!("rpas-replay-{}.toml", std::process::id()));
        std::fs::write(&link, "family = \"markov\"\nstart = \"stationary\"\n").unwrap();
        let configurations = [
            vec![
                ("station", text("sampled")),
                ("jitter", text("normal")),
                ("jitter_s", OptionValue::Number(0.01)),
                ("frame_rate_hz", OptionValue::Number(20.0)),
                ("overtaking", text("fifo")),
                ("lost_link_timeout_s", OptionValue::Number(0.5)),
                ("autonomy", text("remote-autopilot")),
                ("lost_link", text("level-hold")),
                ("arrival", text("packet")),
                ("latency_model", text("round-trip")),
                ("cycle_rate", OptionValue::Number(2.0)),
                ("integrator", text("rk4")),
                ("rk4_step", OptionValue::Number(0.01)),
                ("capture", text("grid")),
                ("capture_grid_hz", OptionValue::Number(60.0)),
                ("fly_after_completion_s", OptionValue::Number(2.0)),
                ("max_steps", OptionValue::Integer(9)),
                ("min_altitude_rate_hz", OptionValue::Number(5.0)),
                ("link_start", text("off")),
            ],
            vec![
                ("rtol", OptionValue::Number(1e-6)),
                ("atol", OptionValue::Number(1e-7)),
                ("h_max", OptionValue::Number(0.2)),
                ("outage_rate_per_s", OptionValue::Number(3.0)),
                ("link", text(link.to_str().unwrap())),
            ],
        ];
        let mut seen = std::collections::BTreeSet::new();
        for c in configurations {
            let mut o = SimOptions::default();
            for (name, v) in &c {
                o.set(name, v.clone()).unwrap();
            }
            let d = o.factory(Mission::paper_s2()).unwrap().describe();
            let back = recorded_options(&d).unwrap();
            for (name, _) in &c {
                let (_, def) = option(name).unwrap();
                assert!(recorded(&d, def.manifest).is_some(), "{name}");
                assert!(back.given().contains(name), "{name} not read back");
                seen.insert(*name);
            }
        }
        let unseen: Vec<_> = OPTIONS
            .iter()
            .filter(|d| !seen.contains(d.name) && !d.manifest.is_empty())
            .map(|d| d.name)
            .collect();
        assert!(unseen.is_empty(), "untested: {unseen:?}");
        std::fs::remove_file(link).unwrap();
    }
}
