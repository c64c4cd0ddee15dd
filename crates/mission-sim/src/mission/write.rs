//! A [`Mission`] written as a mission file ([`Mission::to_toml`]): the
//! inverse of the parser, so that a preset can be printed as a file to
//! start from and parses back to the same mission.

use std::f64::consts::PI;
use std::fmt::Write as _;

use f16_control::{LowLevelController, LqrGains, WaypointAutopilotSettings};
use f16_dynamics::Envelope;

use super::{Mission, MissionError};

/// A float as TOML: the shortest text that parses back to the same `f64`
/// (`540.0`, `0.39269908169872414`, `1e-7`).
fn num(x: f64) -> String {
    format!("{x:?}")
}

/// A string as a TOML basic string, escaped.
fn text(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

/// The degrees `d` that the parser turns back into `rad` exactly
/// (`d * (pi / 180) == rad`), with the fewest significant digits.
fn degrees(key: &'static str, rad: f64) -> Result<f64, MissionError> {
    let d2r = PI / 180.0;
    let d0 = rad / d2r;
    let exact = |d: f64| (d * d2r).to_bits() == rad.to_bits();
    (1..=17)
        .filter_map(|digits| format!("{d0:.*e}", digits - 1).parse::<f64>().ok())
        .chain([d0, d0.next_up(), d0.next_down()])
        .find(|&d| exact(d))
        .ok_or(MissionError::NotRepresentable {
            what: key,
            why: "no value in degrees converts back to the state's angle exactly",
        })
}

/// The name of the mission's gains in a file, if they are one of the
/// named sets and the rest of the controller is the benchmark's.
fn gains_name(c: &LowLevelController) -> Result<&'static str, MissionError> {
    let default = LowLevelController::default();
    if *c == default {
        return Ok("aerobench");
    }
    let matlab = LowLevelController {
        gains: LqrGains::aerobench_matlab(),
        ..default
    };
    if *c == matlab {
        return Ok("aerobench-matlab");
    }
    Err(MissionError::NotRepresentable {
        what: "controller",
        why: "a mission file names the gains `aerobench` or `aerobench-matlab` only",
    })
}

/// The `[initial]` table.
fn initial(h: &mut String, x: &f16_dynamics::StateVector) -> Result<(), MissionError> {
    let [
        vt,
        alpha,
        beta,
        phi,
        theta,
        psi,
        p,
        q,
        r,
        north,
        east,
        alt,
        power,
    ] = *x;
    let _ = writeln!(h, "\n[initial]");
    let _ = writeln!(h, "vt_ftps = {}", num(vt));
    let _ = writeln!(
        h,
        "alpha_deg = {}",
        num(degrees("initial.alpha_deg", alpha)?)
    );
    let _ = writeln!(h, "alt_ft = {}", num(alt));
    let _ = writeln!(h, "heading_rad = {}", num(psi));
    let _ = writeln!(h, "power = {}", num(power));
    for (key, rad) in [
        ("initial.beta_deg", beta),
        ("initial.phi_deg", phi),
        ("initial.theta_deg", theta),
    ] {
        if rad.to_bits() != 0 {
            let name = key.trim_start_matches("initial.");
            let _ = writeln!(h, "{name} = {}", num(degrees(key, rad)?));
        }
    }
    for (name, v) in [
        ("p_radps", p),
        ("q_radps", q),
        ("r_radps", r),
        ("north_ft", north),
        ("east_ft", east),
    ] {
        if v.to_bits() != 0 {
            let _ = writeln!(h, "{name} = {}", num(v));
        }
    }
    Ok(())
}

impl Mission {
    /// The mission as a mission file (see the [module docs](super)) that
    /// [`Mission::from_toml`] parses back to an equal mission.
    ///
    /// # Errors
    /// [`MissionError::NotRepresentable`] for what a file cannot say: a
    /// controller other than the named gains over the benchmark's
    /// equilibrium and limits, autopilot settings or a model envelope
    /// other than the defaults.
    pub fn to_toml(&self) -> Result<String, MissionError> {
        let gains = gains_name(&self.controller)?;
        if self.autopilot != WaypointAutopilotSettings::default() {
            return Err(MissionError::NotRepresentable {
                what: "autopilot",
                why: "a mission file has the benchmark's autopilot settings",
            });
        }
        if self.envelope != Envelope::default() {
            return Err(MissionError::NotRepresentable {
                what: "envelope",
                why: "a mission file has the default model envelope",
            });
        }
        let mut h = String::new();
        let _ = writeln!(
            h,
            "# Mission file written by `rpas missions --toml {}`: edit it and fly it",
            self.name
        );
        let _ = writeln!(
            h,
            "# with `rpas fly --mission FILE`; `mission_sim::mission` documents every key."
        );
        let _ = writeln!(h, "name = {}", text(&self.name));
        let _ = writeln!(h, "description = {}", text(&self.description));
        let _ = writeln!(h, "time_limit_s = {}", num(self.time_limit_s));
        let _ = writeln!(h, "capture_range_ft = {}", num(self.capture_range_ft));
        let _ = writeln!(h, "aero = {}", text(self.aero.name()));
        let _ = writeln!(h, "gains = {}", text(gains));
        let _ = writeln!(h, "autonomy = {}", text(self.autonomy.name()));
        let _ = writeln!(h, "lost_link = {}", text(self.lost_link.name()));
        let _ = writeln!(h, "arrival = {}", text(self.arrival.name()));
        initial(&mut h, &self.initial_state)?;
        for w in &self.waypoints {
            let _ = writeln!(h, "\n[[waypoints]]");
            let _ = writeln!(h, "east_ft = {}", num(w.east_ft));
            let _ = writeln!(h, "north_ft = {}", num(w.north_ft));
            let _ = writeln!(h, "alt_ft = {}", num(w.alt_ft));
        }
        if let Some(a) = &self.airspace {
            let _ = writeln!(h, "\n[airspace]");
            for (key, [lo, hi]) in [
                ("east_ft", a.east_ft),
                ("north_ft", a.north_ft),
                ("alt_ft", a.alt_ft),
            ] {
                let _ = writeln!(h, "{key} = [{}, {}]", num(lo), num(hi));
            }
        }
        if let Some(link) = &self.link {
            // Under a `link` key, so that nested tables are `[link.on]`.
            let mut table = toml::Table::new();
            let spec = toml::Value::try_from(&link.spec);
            table.insert(
                "link".into(),
                spec.map_err(|_| MissionError::NotRepresentable {
                    what: "link",
                    why: "its spec has no TOML form",
                })?,
            );
            let _ = write!(h, "\n{table}");
        }
        Ok(h)
    }
}
