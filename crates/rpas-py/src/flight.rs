//! `rpas_c2.fly` and `rpas_c2.Flight`.

use mission_sim::SimSettings;
use mission_sweep::flight::{
    FlightError, FlightRequest, flight_json, fly as fly_flight, trajectory_batch,
};
use mission_sweep::options::Style;
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{json_to_py, mission_of, options_of, table, value_error};

/// One flight: its attributes are the fields of `rpas fly --json`
/// (`success`, `completion_time_s`, `failure_reason`, `failure_detail`,
/// `failure_time_s`, `waypoint_times_s`, `link_on_fraction`,
/// `closest_miss_ft`, `steps`, `configuration`, `availability`,
/// `latency_s`, `uplink_latency_s`, `downlink_latency_s`, `seed`,
/// `sample`, ...); `trajectory()` is its trajectory as a pyarrow `Table`.
#[pyclass(module = "rpas_c2")]
pub(crate) struct Flight {
    record: Py<PyDict>,
    trajectory: Option<arrow_array::RecordBatch>,
}

#[pymethods]
impl Flight {
    /// A field of the flight's record (see the class docs).
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.record
            .bind(py)
            .get_item(name)?
            .ok_or_else(|| PyAttributeError::new_err(format!("Flight has no field {name:?}")))
    }

    /// The flight's record as a dict (the object of `rpas fly --json`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.record.bind(py).copy()
    }

    /// The trajectory as a pyarrow `Table` with the columns of `rpas fly
    /// --trajectory` (time, the 13 states, the integrators, references,
    /// controls, the link mask and the target waypoint) on the grid of
    /// `trajectory_rate_hz`.
    ///
    /// Raises `ValueError` if the flight was flown with
    /// `trajectory_rate_hz=None`.
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let batch = self
            .trajectory
            .clone()
            .ok_or_else(|| value_error("no trajectory: fly with trajectory_rate_hz set"))?;
        table(py, batch)
    }

    /// The names of the flight's fields.
    fn fields(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.record.bind(py).keys().extract()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let r = self.record.bind(py);
        let get = |k: &str| -> PyResult<String> {
            Ok(r.get_item(k)?
                .map_or_else(|| "None".to_string(), |v| v.to_string()))
        };
        Ok(format!(
            "Flight(mission={}, success={}, completion_time_s={}, failure_reason={})",
            get("mission")?,
            get("success")?,
            get("completion_time_s")?,
            get("failure_reason")?
        ))
    }
}

/// The keyword arguments' name for a flight error's field.
fn flight_error(e: FlightError) -> PyErr {
    value_error(e)
}

/// Flies one mission with the C2 link in the loop, as `rpas fly` does.
///
/// `mission`: a `Mission`, a preset name (`missions()`) or a mission file
/// path. `availability` P_A in [0, 1]; `latency_s` the one-way latency eps
/// in [0, 10] s, split into uplink and downlink by `latency_model`
/// (symmetric: eps both ways, the paper's control delay 2 eps);
/// `uplink_latency_s` / `downlink_latency_s` override the split. The link
/// trace is that of sample `sample` of the sweep seeded `seed`, so a sweep's
/// row is flown again bit for bit with its seed and index. The trajectory is
/// recorded at `trajectory_rate_hz` (None: not at all); `compat="aerobench"`
/// starts from the benchmark's settings. Other keywords are simulator
/// settings with the `rpas` flags' names (`autonomy="remote-autopilot"`,
/// `lost_link="hold-last"`, `integrator="rk4"`, `rk4_step=0.005`,
/// `capture="grid"`, `station="sampled"`, `jitter="uniform"`, ...;
/// `option_names()` lists them).
///
/// Raises `ValueError` naming the argument and its range.
#[pyfunction]
#[pyo3(
    signature = (mission, availability = 1.0, latency_s = 0.0, seed = 0, sample = 0, *, uplink_latency_s = None, downlink_latency_s = None, trajectory_rate_hz = Some(30.0), compat = None, **settings),
    text_signature = "(mission, availability=1.0, latency_s=0.0, seed=0, sample=0, *, uplink_latency_s=None, downlink_latency_s=None, trajectory_rate_hz=30.0, compat=None, **settings)"
)]
#[allow(
    clippy::too_many_arguments,
    reason = "a Python function's keyword arguments"
)]
pub(crate) fn fly(
    py: Python<'_>,
    mission: &Bound<'_, PyAny>,
    availability: f64,
    latency_s: f64,
    seed: u64,
    sample: u64,
    uplink_latency_s: Option<f64>,
    downlink_latency_s: Option<f64>,
    trajectory_rate_hz: Option<f64>,
    compat: Option<&str>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<Flight> {
    let (mission, _) = mission_of(mission)?;
    let options = options_of(settings)?;
    let base = match compat {
        None => None,
        Some("aerobench") => Some(SimSettings::aerobench()),
        Some(other) => {
            return Err(value_error(format!(
                "compat must be \"aerobench\", got {other:?}"
            )));
        }
    };
    let factory = options
        .factory_over(mission, base)
        .map_err(|e| value_error(e.render(Style::Keyword)))?;
    let request = FlightRequest::new(factory, availability, latency_s, seed, sample)
        .and_then(|r| r.with_latencies(uplink_latency_s, downlink_latency_s))
        .map_err(flight_error)?;
    let flown = py
        .detach(|| fly_flight(&request, trajectory_rate_hz))
        .map_err(flight_error)?;
    let record = json_to_py(py, &flight_json(&request, &flown))?
        .cast_into::<PyDict>()
        .map_err(|_| value_error("the flight's record is not a dict"))?
        .unbind();
    let trajectory = match &flown.trajectory {
        Some(t) => Some(trajectory_batch(t).map_err(value_error)?),
        None => None,
    };
    Ok(Flight { record, trajectory })
}
