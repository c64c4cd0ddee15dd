//! Conversions across the boundary: JSON records to Python objects, Arrow
//! batches to pyarrow `Table`s, keyword settings to simulator options, and
//! Rust errors to Python exceptions.

use arrow_array::RecordBatch;
use arrow_pyarrow::{IntoPyArrow, Table};
use mission_sim::Mission;
use mission_sweep::options::{OptionValue, SimOptions, Style};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use crate::mission::Mission as PyMission;

/// A `ValueError` with `message`.
pub(crate) fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// A JSON value as the Python object `json.loads` makes of its text (so a
/// dict equals what `rpas ... --json` prints, key for key and bit for bit).
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(value_error)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// One Arrow batch as a pyarrow `Table`.
pub(crate) fn table<'py>(py: Python<'py>, batch: RecordBatch) -> PyResult<Bound<'py, PyAny>> {
    let schema = batch.schema();
    Table::try_new(vec![batch], schema)
        .map_err(value_error)?
        .into_pyarrow(py)
}

/// A mission argument: a `Mission`, a preset name or a mission file path.
pub(crate) fn mission_of(arg: &Bound<'_, PyAny>) -> PyResult<(Mission, String)> {
    if let Ok(m) = arg.extract::<PyRef<'_, PyMission>>() {
        return Ok((m.inner.clone(), m.inner.name.clone()));
    }
    let Ok(name) = arg.extract::<String>() else {
        return Err(value_error(
            "mission must be a Mission, a preset name (rpas_c2.missions()) or a mission file path",
        ));
    };
    let m = Mission::load(&name).map_err(|e| value_error(format!("mission: {e}")))?;
    Ok((m, name))
}

/// One keyword value as a simulator option value.
fn option_value(name: &str, v: &Bound<'_, PyAny>) -> PyResult<OptionValue> {
    if v.is_instance_of::<PyBool>() {
        return Err(value_error(format!(
            "{name} must be a name or a number, not a bool"
        )));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(OptionValue::Text(v.extract::<String>()?));
    }
    if v.is_instance_of::<PyInt>() {
        return match v.extract::<u64>() {
            Ok(n) => Ok(OptionValue::Integer(n)),
            Err(_) => Ok(OptionValue::Number(v.extract::<f64>()?)),
        };
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(OptionValue::Number(v.extract::<f64>()?));
    }
    Err(value_error(format!("{name} must be a name or a number")))
}

/// The simulator options of keyword `settings` (names as the `rpas` flags
/// with underscores), every one checked by name.
pub(crate) fn options_of(settings: Option<&Bound<'_, PyDict>>) -> PyResult<SimOptions> {
    let mut o = SimOptions::default();
    if let Some(kw) = settings {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            let value = option_value(&name, &v)?;
            o.set(&name, value)
                .map_err(|e| value_error(e.render(Style::Keyword)))?;
        }
    }
    Ok(o)
}

/// A sweep error as a Python exception: a file-system failure is an
/// `OSError`, anything else a `ValueError` with the driver's message.
pub(crate) fn sweep_error(e: &mission_sweep::SweepError) -> PyErr {
    let mut message = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        message.push_str(&format!(": {s}"));
        source = s.source();
    }
    match e {
        mission_sweep::SweepError::Io { .. } => PyOSError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}
