//! One flight as a record: the flight `rpas fly` and the Python package's
//! `fly()` make from a [`SimRunnerFactory`], `(P_A, eps)`, a seed and a
//! sample ([`FlightRequest`]), flown the way a sweep flies its rows, with
//! its summary, capture times and trajectory ([`Flown`]), its JSON
//! ([`flight_json`], the object of `rpas fly --json`) and its trajectory as
//! Arrow columns ([`trajectory_batch`], the columns of `rpas fly
//! --trajectory`).
//!
//! ```
//! use mission_sweep::flight::{FlightRequest, fly, flight_json};
//! use mission_sweep::SimRunnerFactory;
//! use mission_sim::Mission;
//!
//! let factory = SimRunnerFactory::new(Mission::paper_s2());
//! let request = FlightRequest::new(factory, 1.0, 0.0, 7, 0)?;
//! let flown = fly(&request, None)?;
//! assert_eq!(flight_json(&request, &flown)["success"], true);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt8Array, UInt64Array};
use arrow_schema::{ArrowError, DataType, Field, Schema};
use mission_sim::{
    CaptureCheck, Outcome, RunSummary, SimError, SimSettings, Station, Trajectory, TrajectoryRow,
};
use serde_json::{Value, json};

use crate::{SampleSpec, SimRunner, SimRunnerFactory};

/// A bad flight request or a flight that could not be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FlightError {
    /// An argument out of range: `{field} must be {allowed}, got {value}`.
    #[error("{field} must be {allowed}, got {}", rcp_metrics::Compact(*.value))]
    Argument {
        /// The argument (`availability`, `latency_s`, `uplink_latency_s`,
        /// `downlink_latency_s`, `trajectory_rate_hz`).
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The simulator refused the flight.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The runner could not be built. Its message is that of the
    /// simulator's error, which `source()` returns: a program that prints
    /// the chain of causes prints the source alone (as `rpas fly` does), so
    /// as not to repeat it.
    #[error("{source}")]
    Runner {
        /// The simulator's error.
        #[source]
        source: SimError,
    },
}

/// What to fly.
#[derive(Debug, Clone, PartialEq)]
pub struct FlightRequest {
    /// The mission and simulator settings.
    pub factory: SimRunnerFactory,
    /// `P_A`, `eps`, seed and sample (the link trace is that of sample
    /// `spec.index` of the sweep seeded `spec.master_seed`).
    pub spec: SampleSpec,
    /// Uplink latency, s (the split of `eps` unless overridden).
    pub eps_up_s: f64,
    /// Downlink latency, s.
    pub eps_down_s: f64,
}

impl FlightRequest {
    /// A flight at availability `p_a` and one-way latency `eps_s` (s, split
    /// by the factory's latency model) on the link trace of sample `sample`
    /// of the sweep seeded `seed`.
    ///
    /// # Errors
    /// [`FlightError::Argument`] naming `availability` (in `[0, 1]`) or
    /// `latency_s` (in `[0, 10]` s).
    pub fn new(
        factory: SimRunnerFactory,
        p_a: f64,
        eps_s: f64,
        seed: u64,
        sample: u64,
    ) -> Result<Self, FlightError> {
        check("availability", p_a, 0.0, 1.0, "in [0, 1]")?;
        check("latency_s", eps_s, 0.0, 10.0, "in [0, 10] s")?;
        let (eps_up_s, eps_down_s) = factory.latency.split_s(eps_s);
        Ok(Self {
            factory,
            spec: SampleSpec {
                index: sample,
                p_a,
                eps_s,
                master_seed: seed,
            },
            eps_up_s,
            eps_down_s,
        })
    }

    /// The same flight with the uplink and/or downlink latency (s) set
    /// instead of split from `eps`.
    ///
    /// # Errors
    /// [`FlightError::Argument`] naming `uplink_latency_s` or
    /// `downlink_latency_s` (in `[0, 10]` s).
    pub fn with_latencies(
        self,
        up_s: Option<f64>,
        down_s: Option<f64>,
    ) -> Result<Self, FlightError> {
        let up = up_s.unwrap_or(self.eps_up_s);
        let down = down_s.unwrap_or(self.eps_down_s);
        check("uplink_latency_s", up, 0.0, 10.0, "in [0, 10] s")?;
        check("downlink_latency_s", down, 0.0, 10.0, "in [0, 10] s")?;
        Ok(Self {
            eps_up_s: up,
            eps_down_s: down,
            ..self
        })
    }
}

fn check(
    field: &'static str,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &'static str,
) -> Result<(), FlightError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(FlightError::Argument {
            field,
            value: v,
            allowed,
        })
    }
}

/// A flown flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Flown {
    /// The simulator's summary.
    pub summary: RunSummary,
    /// The capture times, s.
    pub waypoint_times_s: Vec<f64>,
    /// The trajectory, if recorded.
    pub trajectory: Option<Trajectory>,
}

/// Flies `request` as a sweep flies its row (the same link trace, link
/// family and latency split), recording the trajectory at
/// `trajectory_rate_hz` (Hz) if given; recording changes nothing of the
/// flight.
///
/// # Errors
/// [`FlightError`] for a rate outside `(0, 10000]` Hz or a flight the
/// simulator refuses.
pub fn fly(request: &FlightRequest, trajectory_rate_hz: Option<f64>) -> Result<Flown, FlightError> {
    if let Some(rate) = trajectory_rate_hz
        && !(rate > 0.0 && rate <= 10_000.0)
    {
        return Err(FlightError::Argument {
            field: "trajectory_rate_hz",
            value: rate,
            allowed: "in (0, 10000] Hz",
        });
    }
    let mut runner: SimRunner = request
        .factory
        .build_runner()
        .map_err(|source| FlightError::Runner { source })?;
    let mut trajectory = trajectory_rate_hz.map(Trajectory::new);
    let summary = runner.fly_recorded(
        &request.spec,
        (request.eps_up_s, request.eps_down_s),
        trajectory.as_mut(),
    )?;
    Ok(Flown {
        summary,
        waypoint_times_s: runner.simulator().waypoint_times_s().to_vec(),
        trajectory,
    })
}

/// The settings in words: `remote-pilot / zero-commands / paper rule /
/// continuous station`, the capture grid if any.
#[must_use]
pub fn configuration(s: &SimSettings) -> String {
    format!(
        "{} / {} / {} rule / {}{}",
        s.autonomy.name(),
        s.lost_link.name(),
        s.arrival.name(),
        station_label(s.station),
        match s.capture {
            CaptureCheck::Exact => String::new(),
            CaptureCheck::Grid { rate_hz } => format!(" / capture on a {rate_hz} Hz grid"),
        }
    )
}

/// The station in words.
#[must_use]
pub fn station_label(station: Station) -> String {
    match station {
        Station::Continuous => "continuous station".to_owned(),
        Station::Sampled(st) => format!(
            "sampled station at {} Hz, jitter {} {} s",
            st.frame_rate_hz,
            st.jitter.name(),
            st.jitter.width_s()
        ),
    }
}

/// The flight as the JSON object of `rpas fly --json`.
#[must_use]
pub fn flight_json(request: &FlightRequest, flown: &Flown) -> Value {
    let f = &request.factory;
    let s = &f.settings;
    let sum = &flown.summary;
    json!({
        "mission": f.mission.name,
        "configuration": configuration(s),
        "autonomy": s.autonomy.name(),
        "lost_link": s.lost_link.name(),
        "arrival": s.arrival.name(),
        "station": s.station.name(),
        "latency_model": f.latency.name(),
        "availability": request.spec.p_a,
        "latency_s": request.spec.eps_s,
        "uplink_latency_s": request.eps_up_s,
        "downlink_latency_s": request.eps_down_s,
        "seed": request.spec.master_seed,
        "sample": request.spec.index,
        "success": sum.outcome.is_success(),
        "completion_time_s": sum.outcome.completion_time_s(),
        "failure_reason": sum.outcome.failure_reason().map(|r| r.name()),
        "failure_detail": sum.outcome.failure_reason().map(|r| r.to_string()),
        "failure_time_s": match sum.outcome {
            Outcome::Failure { time_s, .. } => Some(time_s),
            Outcome::Success { .. } => None,
        },
        "waypoint_times_s": flown.waypoint_times_s,
        "link_on_fraction": sum.link_on_fraction,
        "closest_miss_ft": if sum.closest_miss_ft.is_finite() { Some(sum.closest_miss_ft) } else { None },
        "steps": sum.steps_accepted,
        "steps_rejected": sum.steps_rejected,
        "rhs_evaluations": sum.rhs_evaluations,
    })
}

/// The columns of a trajectory file and table, in order: time, the 13
/// states, the 3 integrators, the 4 references, the 4 applied controls, the
/// link mask and the target waypoint.
pub const TRAJECTORY_COLUMNS: [&str; 27] = [
    "t_s",
    "vt_ft_s",
    "alpha_rad",
    "beta_rad",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "p_rad_s",
    "q_rad_s",
    "r_rad_s",
    "north_ft",
    "east_ft",
    "altitude_ft",
    "power",
    "int_e_nz",
    "int_e_ps",
    "int_e_nyr",
    "nz_ref_g",
    "ps_ref_rad_s",
    "nyr_ref",
    "throttle_ref",
    "throttle",
    "elevator_deg",
    "aileron_deg",
    "rudder_deg",
    "link_on",
    "target_waypoint",
];

/// The number of floating-point columns (all but the last two).
const N_FLOAT: usize = TRAJECTORY_COLUMNS.len() - 2;

/// The floating-point values of `r` in [`TRAJECTORY_COLUMNS`] order
/// (without the link mask and the target).
pub fn float_values(r: &TrajectoryRow) -> impl Iterator<Item = f64> + '_ {
    std::iter::once(r.t_s).chain(
        r.x.iter()
            .chain(&r.integrators)
            .chain(&r.references)
            .chain(&r.control)
            .copied(),
    )
}

/// The trajectory's Arrow schema: `Float64` columns, `link_on` `UInt8`,
/// `target_waypoint` `UInt64`.
#[must_use]
pub fn trajectory_schema() -> Arc<Schema> {
    let mut fields: Vec<Field> = TRAJECTORY_COLUMNS[..N_FLOAT]
        .iter()
        .map(|n| Field::new(*n, DataType::Float64, false))
        .collect();
    fields.push(Field::new(
        TRAJECTORY_COLUMNS[N_FLOAT],
        DataType::UInt8,
        false,
    ));
    fields.push(Field::new(
        TRAJECTORY_COLUMNS[N_FLOAT + 1],
        DataType::UInt64,
        false,
    ));
    Arc::new(Schema::new(fields))
}

/// The trajectory as one Arrow record batch.
///
/// # Errors
/// An [`ArrowError`] if the columns do not fit the schema (they always do).
pub fn trajectory_batch(traj: &Trajectory) -> Result<RecordBatch, ArrowError> {
    let mut floats: Vec<Vec<f64>> = (0..N_FLOAT)
        .map(|_| Vec::with_capacity(traj.rows.len()))
        .collect();
    for r in &traj.rows {
        for (col, v) in floats.iter_mut().zip(float_values(r)) {
            col.push(v);
        }
    }
    let mut columns: Vec<ArrayRef> = floats
        .into_iter()
        .map(|c| Arc::new(Float64Array::from(c)) as ArrayRef)
        .collect();
    columns.push(Arc::new(UInt8Array::from_iter_values(
        traj.rows.iter().map(|r| u8::from(r.link_on)),
    )));
    columns.push(Arc::new(UInt64Array::from_iter_values(
        traj.rows.iter().map(|r| r.target as u64),
    )));
    RecordBatch::try_new(trajectory_schema(), columns)
}
