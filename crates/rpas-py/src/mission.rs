//! `rpas_c2.missions` and `rpas_c2.Mission`.

use checks::waypoint_of;
use mission_sim::mission::PRESETS;
use pyo3::prelude::*;

use crate::convert::value_error;

/// The built-in mission presets' names.
#[pyfunction]
pub(crate) fn missions() -> Vec<&'static str> {
    PRESETS.to_vec()
}

/// A waypoint mission: initial state, waypoints, capture range, time limit
/// and the model (see `rpas missions`). Build one with `Mission.preset` or
/// `Mission.from_toml`; `waypoints` can be read and replaced.
#[pyclass(module = "rpas_c2", skip_from_py_object)]
#[derive(Debug, Clone)]
pub(crate) struct Mission {
    pub(crate) inner: mission_sim::Mission,
}

#[pymethods]
impl Mission {
    /// The preset `name` (one of `rpas_c2.missions()`).
    ///
    /// Raises `ValueError` for an unknown name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        mission_sim::Mission::preset(name)
            .map(|inner| Self { inner })
            .map_err(|e| value_error(format!("name: {e}")))
    }

    /// A mission from the TOML text of a mission file, or from the path of
    /// one (see `rpas missions` and `examples/missions/`).
    ///
    /// Raises `ValueError` naming the key at fault.
    #[staticmethod]
    fn from_toml(text_or_path: &str) -> PyResult<Self> {
        let path = std::path::Path::new(text_or_path);
        let text = if !text_or_path.contains('\n') && path.is_file() {
            std::fs::read_to_string(path).map_err(|e| {
                value_error(format!("text_or_path: cannot read {text_or_path}: {e}"))
            })?
        } else {
            text_or_path.to_string()
        };
        mission_sim::Mission::from_toml(&text)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// The mission's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// One line on what it is.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    /// The time limit, s.
    #[getter]
    fn time_limit_s(&self) -> f64 {
        self.inner.time_limit_s
    }

    /// The capture slant range, ft.
    #[getter]
    fn capture_range_ft(&self) -> f64 {
        self.inner.capture_range_ft
    }

    /// The waypoints `[(east_ft, north_ft, alt_ft), ...]`, flown in order.
    #[getter]
    fn waypoints(&self) -> Vec<(f64, f64, f64)> {
        self.inner
            .waypoints
            .iter()
            .map(|w| (w.east_ft, w.north_ft, w.alt_ft))
            .collect()
    }

    /// Replaces the waypoints: a non-empty list of `(east_ft, north_ft,
    /// alt_ft)`, each finite, the altitude in [0, 50000] ft.
    #[setter]
    fn set_waypoints(&mut self, waypoints: Vec<(f64, f64, f64)>) -> PyResult<()> {
        if waypoints.is_empty() {
            return Err(value_error("waypoints must hold at least one waypoint"));
        }
        let mut out = Vec::with_capacity(waypoints.len());
        for (k, &(e, n, a)) in waypoints.iter().enumerate() {
            out.push(waypoint_of(k, e, n, a)?);
        }
        self.inner.waypoints = out;
        Ok(())
    }

    /// The initial state as a dict of its 13 named states (ft, rad, rad/s,
    /// ft/s, percent).
    #[getter]
    fn initial_state(&self) -> std::collections::BTreeMap<&'static str, f64> {
        // The state columns of the trajectory table, so the names are the same.
        let names = &mission_sweep::flight::TRAJECTORY_COLUMNS[1..14];
        names
            .iter()
            .copied()
            .zip(self.inner.initial_state)
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Mission(name={:?}, waypoints={}, time_limit_s={})",
            self.inner.name,
            self.inner.waypoints.len(),
            self.inner.time_limit_s
        )
    }
}

/// Waypoint checks (the ranges of a mission file's waypoints).
mod checks {
    use f16_control::Waypoint;
    use pyo3::PyResult;

    use crate::convert::value_error;

    /// Waypoint `k` from its coordinates, checked.
    pub(super) fn waypoint_of(k: usize, e: f64, n: f64, a: f64) -> PyResult<Waypoint> {
        for (what, v, lo, hi) in [
            ("east_ft", e, -1e6, 1e6),
            ("north_ft", n, -1e6, 1e6),
            ("alt_ft", a, 0.0, 50_000.0),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(value_error(format!(
                    "waypoints[{k}].{what} must be in [{lo}, {hi}] ft, got {v}"
                )));
            }
        }
        Ok(Waypoint::new(e, n, a))
    }
}
