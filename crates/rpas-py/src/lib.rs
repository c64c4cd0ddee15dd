//! The Python module `rpas_c2` (its Rust extension `rpas_c2._rpas_c2`):
//! the toolkit from Jupyter, pandas and polars, backed by the same Rust
//! crates as the `rpas` program (no second implementation).
//!
//! - `rcp(...)`: the closed-form RCP metrics, the dict of `rpas rcp --json`
//!   ([`mission_sweep::rcp`]).
//! - `missions()`, `Mission`: the presets and mission files, waypoints
//!   editable ([`mission_sim::Mission`]).
//! - `fly(...)` -> `Flight`: one flight, the fields of `rpas fly --json` and
//!   its trajectory as a pyarrow `Table` ([`mission_sweep::flight`]).
//! - `sweep(...)`, `read_sweep(dir)`, `envelope(dir, bins)`: the real sweep
//!   driver (the GIL released, Ctrl-C stops cleanly and leaves a resumable
//!   directory), its rows and its histogram cells with Wilson bounds as
//!   pyarrow `Table`s ([`mission_sweep`], [`mission_analysis::envelope`]).
//! - `failure_probability(...)`, `read_weights(dir)`: failure probabilities
//!   too small for plain Monte Carlo, the dict of `rpas rare`'s
//!   `estimate.json`, and the final stage's weighted rows as a pyarrow
//!   `Table` ([`mission_sweep::rare`]).
//!
//! Simulator settings are keyword arguments with the `rpas` flags' names
//! (`autonomy="remote-autopilot"`, `lost_link="hold-last"`,
//! `integrator="rk4"`, ...), parsed by [`mission_sweep::options::SimOptions`].
//! Bad input raises `ValueError` naming the argument and its range; nothing
//! panics across the boundary. Tested from Python (`tests/`).

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod convert;
mod flight;
mod mission;
mod rare;
mod rcp;
mod sweep;

use pyo3::prelude::*;

/// The Rust extension of the `rpas_c2` package.
#[pymodule]
fn _rpas_c2(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(rcp::rcp, m)?)?;
    m.add_function(wrap_pyfunction!(mission::missions, m)?)?;
    m.add_class::<mission::Mission>()?;
    m.add_class::<flight::Flight>()?;
    m.add_function(wrap_pyfunction!(flight::fly, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::read_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::envelope, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::option_names, m)?)?;
    m.add_function(wrap_pyfunction!(rare::failure_probability, m)?)?;
    m.add_function(wrap_pyfunction!(rare::read_weights, m)?)?;
    Ok(())
}
