//! Missions: initial state, waypoints, capture range, time limit, model,
//! controller and airspace, from TOML files or built-in presets.
//!
//! # Mission file
//! ```toml
//! name = "my-mission"
//! description = "two waypoints"
//! time_limit_s = 150.0          # required
//! capture_range_ft = 250.0      # default 250
//! aero = "morelli"              # "morelli" (default), "stevens" or "stevens-nasa"
//! gains = "aerobench"           # "aerobench" (default) or "aerobench-matlab"
//! autonomy = "remote-pilot"     # default configuration of the mission
//! lost_link = "zero-commands"
//! arrival = "paper"
//!
//! [initial]
//! vt_ftps = 540.0
//! alpha_deg = 2.1215
//! alt_ft = 3800.0
//! heading_rad = 0.0             # or heading_deg
//! power = 9.0
//! # optional, default 0: beta_deg, phi_deg, theta_deg,
//! # p_radps, q_radps, r_radps, north_ft, east_ft
//!
//! [[waypoints]]
//! east_ft = 2000.0
//! north_ft = 6000.0
//! alt_ft = 4000.0
//!
//! [airspace]                    # optional: leaving it ends the run
//! east_ft = [-12000.0, 4000.0]
//! north_ft = [-1000.0, 21000.0]
//! alt_ft = [1000.0, 10000.0]
//!
//! [link]                        # optional: the paper's Markov link when absent
//! family = "replay"             # markov, semi-markov, gilbert-elliott, replay
//! format = "tlog"               # a replay's log: switches, packets or tlog
//! path = "c2-link.tlog"         # relative to the mission file
//! timeout_s = 0.5
//! ```
//! Unknown keys are errors; every error names its TOML key. The `[link]`
//! table has the keys of a link file (`commlink::LinkSpec`,
//! `docs/links.md`); a sweep's `--link FILE` flies another link instead.
//! [`Mission::to_toml`] writes a mission (a preset, say) as such a file.

mod file;
mod write;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use commlink::LinkSpec;
use f16_control::{LowLevelController, Waypoint, WaypointAutopilotSettings};
use f16_dynamics::{AeroModel, Envelope, StateVector};
use rcp_metrics::Named;

use crate::{ArrivalRule, Autonomy, LostLinkPolicy, SimSettings};

/// Rectangular airspace bounds; leaving them ends the run as a failure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Airspace {
    /// East range `[min, max]`, ft.
    pub east_ft: [f64; 2],
    /// North range `[min, max]`, ft.
    pub north_ft: [f64; 2],
    /// Altitude range `[min, max]`, ft.
    pub alt_ft: [f64; 2],
}

/// A mission file's `[link]` table: the link the mission flies unless a
/// sweep names another.
#[derive(Clone, PartialEq)]
pub struct MissionLink {
    /// The link.
    pub spec: LinkSpec,
    /// The folder a replay's `path` is relative to: the mission file's
    /// (empty for a mission parsed from text: the working directory). Not
    /// part of the mission's identity (its `Debug`): the log's content is.
    pub dir: PathBuf,
}

impl std::fmt::Debug for MissionLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.spec.fmt(f)
    }
}

/// A waypoint mission.
///
/// Its `Debug` text is its identity in a sweep manifest (the mission
/// digest): a mission without a `[link]` writes no `link` field, as before
/// missions had links.
#[derive(Clone, PartialEq)]
pub struct Mission {
    /// Short name (a preset's name).
    pub name: String,
    /// One line on what it is.
    pub description: String,
    /// The 13-state initial condition.
    pub initial_state: StateVector,
    /// Waypoints, flown in order.
    pub waypoints: Vec<Waypoint>,
    /// Capture slant range, ft (strictly less captures). Default 250.
    pub capture_range_ft: f64,
    /// Time limit, s.
    pub time_limit_s: f64,
    /// Aerodynamic model. Default Morelli (the benchmark's simulation).
    pub aero: AeroModel,
    /// The inner loop (gains, equilibrium, limits).
    pub controller: LowLevelController,
    /// The waypoint autopilot's gains (the benchmark's).
    pub autopilot: WaypointAutopilotSettings,
    /// Optional airspace bounds.
    pub airspace: Option<Airspace>,
    /// The model envelope (leaving it ends the run).
    pub envelope: Envelope,
    /// The mission's default configuration: autonomy split.
    pub autonomy: Autonomy,
    /// The mission's default lost-link policy.
    pub lost_link: LostLinkPolicy,
    /// The mission's default arrival rule.
    pub arrival: ArrivalRule,
    /// The mission's link (a mission file's `[link]` table); `None`: the
    /// paper's Markov link.
    pub link: Option<MissionLink>,
}

impl std::fmt::Debug for Mission {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Mission");
        d.field("name", &self.name)
            .field("description", &self.description)
            .field("initial_state", &self.initial_state)
            .field("waypoints", &self.waypoints)
            .field("capture_range_ft", &self.capture_range_ft)
            .field("time_limit_s", &self.time_limit_s)
            .field("aero", &self.aero)
            .field("controller", &self.controller)
            .field("autopilot", &self.autopilot)
            .field("airspace", &self.airspace)
            .field("envelope", &self.envelope)
            .field("autonomy", &self.autonomy)
            .field("lost_link", &self.lost_link)
            .field("arrival", &self.arrival);
        if let Some(link) = &self.link {
            d.field("link", link);
        }
        d.finish()
    }
}

/// Bad mission file or preset name.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MissionError {
    /// The file is not valid TOML, has an unknown key, a missing key or a
    /// value of the wrong type (the message names the key).
    #[error("mission file: {0}")]
    Parse(String),
    /// A value is out of range.
    #[error(
        "mission file: `{key}` must be {allowed}, got {}",
        rcp_metrics::Compact(*.value)
    )]
    OutOfRange {
        /// The TOML key.
        key: String,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A string value is not one of the allowed names.
    #[error("mission file: `{key}` must be one of {allowed}, got {value:?}")]
    UnknownName {
        /// The TOML key.
        key: &'static str,
        /// The value given.
        value: String,
        /// The allowed names.
        allowed: String,
    },
    /// No waypoints.
    #[error("mission file: `waypoints` must hold at least one waypoint")]
    NoWaypoints,
    /// Unknown preset.
    #[error("unknown mission preset {0:?}; `rpas missions` lists them")]
    UnknownPreset(String),
    /// A mission that a mission file cannot describe (custom gains or
    /// autopilot settings, say), from [`Mission::to_toml`].
    #[error("the mission's {what} cannot be written to a mission file: {why}")]
    NotRepresentable {
        /// What cannot be written.
        what: &'static str,
        /// Why.
        why: &'static str,
    },
    /// The file could not be read.
    #[error("cannot read mission file {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        message: String,
    },
}

/// Parses the name of a settings value (one of `T::allowed()`, the names
/// of its one name table).
///
/// # Errors
/// [`MissionError::UnknownName`] naming `key` and the allowed names.
pub fn parse_name<T: Named>(key: &'static str, s: &str) -> Result<T, MissionError> {
    T::from_name(s).ok_or_else(|| MissionError::UnknownName {
        key,
        value: s.to_owned(),
        allowed: T::allowed(),
    })
}

/// Parses an autonomy name (`remote-pilot`, `remote-autopilot`, `onboard`).
///
/// # Errors
/// [`MissionError::UnknownName`] naming `key`.
pub fn parse_autonomy(key: &'static str, s: &str) -> Result<Autonomy, MissionError> {
    parse_name(key, s)
}

/// Parses a lost-link policy name (`zero-commands`, `hold-last`,
/// `level-hold`).
///
/// # Errors
/// [`MissionError::UnknownName`] naming `key`.
pub fn parse_lost_link(key: &'static str, s: &str) -> Result<LostLinkPolicy, MissionError> {
    parse_name(key, s)
}

/// Parses an arrival rule name (`paper`, `packet`).
///
/// # Errors
/// [`MissionError::UnknownName`] naming `key`.
pub fn parse_arrival(key: &'static str, s: &str) -> Result<ArrivalRule, MissionError> {
    parse_name(key, s)
}

/// The names of the built-in presets.
pub const PRESETS: [&str; 3] = ["aerobench-waypoint", "paper-s1", "paper-s2"];

/// The paper's initial condition at the origin: 540 ft/s, alpha = theta =
/// 2.1215 deg, 3800 ft, power 9, heading `psi_rad`.
fn paper_initial(psi_rad: f64) -> StateVector {
    let alpha = 2.1215_f64 * (PI / 180.0);
    [
        540.0, alpha, 0.0, 0.0, 0.0, psi_rad, 0.0, 0.0, 0.0, 0.0, 0.0, 3800.0, 9.0,
    ]
}

impl Mission {
    /// A mission named `name` from the paper's initial condition at heading
    /// `psi` (rad), with `waypoints` as `(east_ft, north_ft, alt_ft)` and
    /// the time limit; every other field at its default.
    fn base(
        name: &str,
        description: &str,
        psi: f64,
        waypoints: &[(f64, f64, f64)],
        time_limit_s: f64,
    ) -> Self {
        Self {
            name: name.to_owned(),
            description: description.to_owned(),
            initial_state: paper_initial(psi),
            waypoints: waypoints
                .iter()
                .map(|&(e, n, a)| Waypoint::new(e, n, a))
                .collect(),
            capture_range_ft: 250.0,
            time_limit_s,
            aero: AeroModel::Morelli,
            controller: LowLevelController::default(),
            autopilot: WaypointAutopilotSettings::default(),
            airspace: None,
            envelope: Envelope::default(),
            autonomy: Autonomy::RemotePilot,
            lost_link: LostLinkPolicy::ZeroCommands,
            arrival: ArrivalRule::Paper,
            link: None,
        }
    }

    /// The benchmark's canonical waypoint mission (AeroBench
    /// `run_waypoint.py`): vt 540 ft/s, alpha 2.1215 deg (theta 0), 3800 ft,
    /// heading pi/8, power 9; four waypoints; Morelli aerodynamics; the
    /// benchmark's gains; time limit 70 s. Default configuration: on board.
    #[must_use]
    pub fn aerobench_waypoint() -> Self {
        let mut m = Self::base(
            "aerobench-waypoint",
            "AeroBench canonical waypoint mission (4 waypoints, 70 s)",
            PI / 8.0,
            &[
                (1000.0, 3000.0, 4000.0),
                (3000.0, 8000.0, 3900.0),
                (-1000.0, 18000.0, 3750.0),
                (500.0, 28000.0, 4000.0),
            ],
            70.0,
        );
        m.autonomy = Autonomy::Onboard;
        m
    }

    /// The paper's scenario 1 (the hard case), reconstructed: heading 0,
    /// four waypoints with a minimum-radius turn; time limit 150 s; the
    /// paper's configuration (remote pilot, zero commands, paper rule).
    #[must_use]
    pub fn paper_s1() -> Self {
        Self::base(
            "paper-s1",
            "Paper scenario 1, reconstructed (hard: 4 waypoints, minimum-radius turn)",
            0.0,
            &[
                (2000.0, 6000.0, 4000.0),
                (3000.0, 14000.0, 4300.0),
                (-4000.0, 19000.0, 4500.0),
                (-10000.0, 8000.0, 4200.0),
            ],
            150.0,
        )
    }

    /// The paper's scenario 2 (the simple case), reconstructed: heading
    /// pi/8, three waypoints; time limit 150 s; the paper's configuration.
    #[must_use]
    pub fn paper_s2() -> Self {
        Self::base(
            "paper-s2",
            "Paper scenario 2, reconstructed (simple: 3 waypoints)",
            PI / 8.0,
            &[
                (2000.0, 6000.0, 4000.0),
                (1000.0, 13000.0, 4100.0),
                (-1000.0, 20000.0, 4100.0),
            ],
            150.0,
        )
    }

    /// A built-in preset by name (see [`PRESETS`]).
    ///
    /// # Errors
    /// [`MissionError::UnknownPreset`].
    pub fn preset(name: &str) -> Result<Self, MissionError> {
        match name {
            "aerobench-waypoint" => Ok(Self::aerobench_waypoint()),
            "paper-s1" => Ok(Self::paper_s1()),
            "paper-s2" => Ok(Self::paper_s2()),
            _ => Err(MissionError::UnknownPreset(name.to_owned())),
        }
    }

    /// A preset name or a path to a TOML file.
    ///
    /// # Errors
    /// As [`Mission::preset`] or [`Mission::from_toml`], or
    /// [`MissionError::Io`].
    pub fn load(name_or_path: &str) -> Result<Self, MissionError> {
        if PRESETS.contains(&name_or_path) {
            return Self::preset(name_or_path);
        }
        if std::path::Path::new(name_or_path).exists() || name_or_path.ends_with(".toml") {
            let text = std::fs::read_to_string(name_or_path).map_err(|e| MissionError::Io {
                path: name_or_path.to_owned(),
                message: e.to_string(),
            })?;
            let mut mission = Self::from_toml(&text)?;
            if let Some(link) = &mut mission.link {
                link.dir = Path::new(name_or_path)
                    .parent()
                    .map(Path::to_path_buf)
                    .unwrap_or_default();
            }
            return Ok(mission);
        }
        Self::preset(name_or_path)
    }

    /// The simulator settings of this mission's default configuration.
    #[must_use]
    pub fn default_settings(&self) -> SimSettings {
        SimSettings {
            autonomy: self.autonomy,
            lost_link: self.lost_link,
            arrival: self.arrival,
            ..SimSettings::default()
        }
    }

    /// Parses a mission file (see the [module docs](self)).
    ///
    /// # Errors
    /// [`MissionError`] naming the TOML key.
    pub fn from_toml(text: &str) -> Result<Self, MissionError> {
        file::parse(text)
    }
}
