//! The mission file: its TOML schema and its parsing into a [`Mission`],
//! one helper per part (the initial state, the waypoints, the model and
//! gains, the airspace, the default configuration). Every range check names
//! its TOML key.

use std::f64::consts::PI;

use f16_control::{LowLevelController, LqrGains, Waypoint, WaypointAutopilotSettings};
use f16_dynamics::{AeroModel, Envelope, StateVector};
use serde::Deserialize;

use super::{
    Airspace, Mission, MissionError, MissionLink, parse_arrival, parse_autonomy, parse_lost_link,
};
use crate::{ArrivalRule, Autonomy, LostLinkPolicy};

/// The `[initial]` table: the initial state.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileInitial {
    vt_ftps: f64,
    alpha_deg: f64,
    alt_ft: f64,
    #[serde(default)]
    heading_rad: Option<f64>,
    #[serde(default)]
    heading_deg: Option<f64>,
    power: f64,
    #[serde(default)]
    beta_deg: f64,
    #[serde(default)]
    phi_deg: f64,
    #[serde(default)]
    theta_deg: Option<f64>,
    #[serde(default)]
    p_radps: f64,
    #[serde(default)]
    q_radps: f64,
    #[serde(default)]
    r_radps: f64,
    #[serde(default)]
    north_ft: f64,
    #[serde(default)]
    east_ft: f64,
}

/// One `[[waypoints]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileWaypoint {
    east_ft: f64,
    north_ft: f64,
    alt_ft: f64,
}

/// The optional `[airspace]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileAirspace {
    east_ft: [f64; 2],
    north_ft: [f64; 2],
    alt_ft: [f64; 2],
}

/// The whole mission file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileMission {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    time_limit_s: f64,
    #[serde(default)]
    capture_range_ft: Option<f64>,
    #[serde(default)]
    aero: Option<String>,
    #[serde(default)]
    gains: Option<String>,
    #[serde(default)]
    autonomy: Option<String>,
    #[serde(default)]
    lost_link: Option<String>,
    #[serde(default)]
    arrival: Option<String>,
    initial: FileInitial,
    waypoints: Vec<FileWaypoint>,
    #[serde(default)]
    airspace: Option<FileAirspace>,
    /// Read as a value first, so that its errors name the table.
    #[serde(default)]
    link: Option<toml::Value>,
}

/// `v` if it is finite and in `[lo, hi]`, else [`MissionError::OutOfRange`]
/// naming `key` and `allowed`.
fn range(
    key: impl Into<String>,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &'static str,
) -> Result<f64, MissionError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(MissionError::OutOfRange {
            key: key.into(),
            value: v,
            allowed,
        })
    }
}

/// Parses a mission file (see the [module docs](super)): the TOML, then each
/// part in the order its errors are reported (initial state, waypoints,
/// model, gains, airspace, capture range, time limit, default
/// configuration, link).
pub(super) fn parse(text: &str) -> Result<Mission, MissionError> {
    let f: FileMission = toml::from_str(text).map_err(|e| MissionError::Parse(e.to_string()))?;
    let initial_state = initial_state(&f.initial)?;
    let waypoints = waypoints(&f.waypoints)?;
    let aero = aero_model(f.aero.as_deref())?;
    let controller = controller(f.gains.as_deref())?;
    let airspace = airspace(f.airspace.as_ref())?;
    let capture_range_ft = range(
        "capture_range_ft",
        f.capture_range_ft.unwrap_or(250.0),
        1.0,
        1e5,
        "in [1, 1e5] ft",
    )?;
    let time_limit_s = range("time_limit_s", f.time_limit_s, 0.1, 1e5, "in [0.1, 1e5] s")?;
    let (autonomy, lost_link, arrival) = default_configuration(&f)?;
    let link = f.link.map(link).transpose()?;
    Ok(Mission {
        name: f.name.unwrap_or_else(|| "custom".to_owned()),
        description: f.description.unwrap_or_default(),
        initial_state,
        waypoints,
        capture_range_ft,
        time_limit_s,
        aero,
        controller,
        autopilot: WaypointAutopilotSettings::default(),
        airspace,
        envelope: Envelope::default(),
        autonomy,
        lost_link,
        arrival,
        link,
    })
}

/// The initial heading (rad) from `initial.heading_rad` or
/// `initial.heading_deg` (exclusive); `0` when neither is given.
fn heading_rad(i: &FileInitial) -> Result<f64, MissionError> {
    let d2r = PI / 180.0;
    match (i.heading_rad, i.heading_deg) {
        (Some(_), Some(_)) => Err(MissionError::Parse(
            "`initial.heading_rad` and `initial.heading_deg` are exclusive".into(),
        )),
        (Some(r), None) => range("initial.heading_rad", r, -10.0, 10.0, "in [-10, 10] rad"),
        (None, Some(d)) => Ok(range(
            "initial.heading_deg",
            d,
            -720.0,
            720.0,
            "in [-720, 720] deg",
        )? * d2r),
        (None, None) => Ok(0.0),
    }
}

/// The 13-state initial condition from the `[initial]` table, every value
/// range-checked: heading, alpha and theta first, then the others in state
/// order (the first bad key is the one reported).
fn initial_state(i: &FileInitial) -> Result<StateVector, MissionError> {
    let d2r = PI / 180.0;
    let heading = heading_rad(i)?;
    let alpha = range(
        "initial.alpha_deg",
        i.alpha_deg,
        -10.0,
        45.0,
        "in [-10, 45] deg",
    )? * d2r;
    let theta = match i.theta_deg {
        Some(t) => range("initial.theta_deg", t, -90.0, 90.0, "in [-90, 90] deg")? * d2r,
        None => 0.0,
    };
    let [vt, beta, phi] = speed_sideslip_bank(i)?;
    let [p, q, r] = body_rates(i)?;
    let [north, east, alt] = position(i)?;
    let power = range("initial.power", i.power, 0.0, 100.0, "in [0, 100] percent")?;
    Ok([
        vt, alpha, beta, phi, theta, heading, p, q, r, north, east, alt, power,
    ])
}

/// `initial.vt_ftps` (ft/s), `initial.beta_deg` and `initial.phi_deg` (as
/// rad), range-checked in that order.
fn speed_sideslip_bank(i: &FileInitial) -> Result<[f64; 3], MissionError> {
    let d2r = PI / 180.0;
    Ok([
        range(
            "initial.vt_ftps",
            i.vt_ftps,
            300.0,
            2500.0,
            "in [300, 2500] ft/s",
        )?,
        range(
            "initial.beta_deg",
            i.beta_deg,
            -30.0,
            30.0,
            "in [-30, 30] deg",
        )? * d2r,
        range(
            "initial.phi_deg",
            i.phi_deg,
            -180.0,
            180.0,
            "in [-180, 180] deg",
        )? * d2r,
    ])
}

/// The body rates `initial.p_radps`, `initial.q_radps`, `initial.r_radps`
/// (rad/s), range-checked in that order.
fn body_rates(i: &FileInitial) -> Result<[f64; 3], MissionError> {
    Ok([
        range(
            "initial.p_radps",
            i.p_radps,
            -10.0,
            10.0,
            "in [-10, 10] rad/s",
        )?,
        range(
            "initial.q_radps",
            i.q_radps,
            -10.0,
            10.0,
            "in [-10, 10] rad/s",
        )?,
        range(
            "initial.r_radps",
            i.r_radps,
            -10.0,
            10.0,
            "in [-10, 10] rad/s",
        )?,
    ])
}

/// The position `initial.north_ft`, `initial.east_ft`, `initial.alt_ft`
/// (ft), range-checked in that order.
fn position(i: &FileInitial) -> Result<[f64; 3], MissionError> {
    Ok([
        range(
            "initial.north_ft",
            i.north_ft,
            -1e6,
            1e6,
            "in [-1e6, 1e6] ft",
        )?,
        range("initial.east_ft", i.east_ft, -1e6, 1e6, "in [-1e6, 1e6] ft")?,
        range(
            "initial.alt_ft",
            i.alt_ft,
            0.0,
            50_000.0,
            "in [0, 50000] ft",
        )?,
    ])
}

/// The `[[waypoints]]`, at least one, each coordinate range-checked under
/// its key `waypoints[k].*`.
fn waypoints(file: &[FileWaypoint]) -> Result<Vec<Waypoint>, MissionError> {
    if file.is_empty() {
        return Err(MissionError::NoWaypoints);
    }
    let mut waypoints = Vec::with_capacity(file.len());
    for (k, w) in file.iter().enumerate() {
        waypoints.push(Waypoint::new(
            range(
                format!("waypoints[{k}].east_ft"),
                w.east_ft,
                -1e6,
                1e6,
                "in [-1e6, 1e6] ft",
            )?,
            range(
                format!("waypoints[{k}].north_ft"),
                w.north_ft,
                -1e6,
                1e6,
                "in [-1e6, 1e6] ft",
            )?,
            range(
                format!("waypoints[{k}].alt_ft"),
                w.alt_ft,
                0.0,
                50_000.0,
                "in [0, 50000] ft",
            )?,
        ));
    }
    Ok(waypoints)
}

/// The aerodynamic model named by `aero` (Morelli when absent).
fn aero_model(name: Option<&str>) -> Result<AeroModel, MissionError> {
    match name {
        None | Some("morelli") => Ok(AeroModel::Morelli),
        Some("stevens") => Ok(AeroModel::Stevens),
        Some("stevens-nasa") => Ok(AeroModel::StevensNasa),
        Some(s) => Err(MissionError::UnknownName {
            key: "aero",
            value: s.to_owned(),
            allowed: "morelli, stevens, stevens-nasa".into(),
        }),
    }
}

/// The inner-loop controller with the gains named by `gains` (the
/// benchmark's when absent).
fn controller(gains: Option<&str>) -> Result<LowLevelController, MissionError> {
    let mut controller = LowLevelController::default();
    match gains {
        None | Some("aerobench") => {}
        Some("aerobench-matlab") => controller.gains = LqrGains::aerobench_matlab(),
        Some(s) => {
            return Err(MissionError::UnknownName {
                key: "gains",
                value: s.to_owned(),
                allowed: "aerobench, aerobench-matlab".into(),
            });
        }
    }
    Ok(controller)
}

/// The `[airspace]` bounds, if given, each a finite `[min, max]` with
/// `min < max`.
fn airspace(file: Option<&FileAirspace>) -> Result<Option<Airspace>, MissionError> {
    let Some(a) = file else {
        return Ok(None);
    };
    for (key, [lo, hi]) in [
        ("airspace.east_ft", a.east_ft),
        ("airspace.north_ft", a.north_ft),
        ("airspace.alt_ft", a.alt_ft),
    ] {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(MissionError::OutOfRange {
                key: key.to_owned(),
                value: lo,
                allowed: "a finite range [min, max] with min < max",
            });
        }
    }
    Ok(Some(Airspace {
        east_ft: a.east_ft,
        north_ft: a.north_ft,
        alt_ft: a.alt_ft,
    }))
}

/// The `[link]` table as a link spec, checked; relative to the working
/// directory until [`Mission::load`] sets the file's folder.
fn link(table: toml::Value) -> Result<MissionLink, MissionError> {
    let bad = |e: &dyn std::fmt::Display| MissionError::Parse(format!("`[link]`: {e}"));
    let spec = commlink::LinkSpec::deserialize(table).map_err(|e| bad(&e))?;
    spec.validate().map_err(|e| bad(&e))?;
    Ok(MissionLink {
        spec,
        dir: std::path::PathBuf::new(),
    })
}

/// The mission's default configuration: `autonomy`, `lost_link` and
/// `arrival` (remote pilot, zero commands and the paper's rule when
/// absent).
fn default_configuration(
    f: &FileMission,
) -> Result<(Autonomy, LostLinkPolicy, ArrivalRule), MissionError> {
    let autonomy = f
        .autonomy
        .as_deref()
        .map_or(Ok(Autonomy::RemotePilot), |s| parse_autonomy("autonomy", s))?;
    let lost_link = f
        .lost_link
        .as_deref()
        .map_or(Ok(LostLinkPolicy::ZeroCommands), |s| {
            parse_lost_link("lost_link", s)
        })?;
    let arrival = f
        .arrival
        .as_deref()
        .map_or(Ok(ArrivalRule::Paper), |s| parse_arrival("arrival", s))?;
    Ok((autonomy, lost_link, arrival))
}
