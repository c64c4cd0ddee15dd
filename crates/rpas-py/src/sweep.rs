//! `rpas_c2.sweep`, `rpas_c2.read_sweep`, `rpas_c2.envelope`.

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use mission_analysis::envelope::{Z_95, sweep_histogram};
use mission_sweep::options::{SimOptions, Style};
use mission_sweep::{
    Design, Progress, SweepError, SweepSettings, UniformDesign, read_sweep as read_rows,
    rows_batch, run_sweep,
};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{mission_of, options_of, sweep_error, table, value_error};

/// The names of the simulator settings that `fly` and `sweep` take as
/// keywords (the `rpas` flags with underscores).
#[pyfunction]
pub(crate) fn option_names() -> Vec<&'static str> {
    SimOptions::names()
}

/// The sweep's progress, shared by the workers and the waiting thread.
#[derive(Debug, Default)]
struct Shared {
    total: AtomicU64,
    done: AtomicU64,
    found: AtomicU64,
    cancel: AtomicBool,
}

impl Progress for Shared {
    fn start(&self, total: u64, done: u64) {
        self.total.store(total, Ordering::SeqCst);
        self.found.store(done, Ordering::SeqCst);
    }
    fn advance(&self, samples: u64) {
        self.done.fetch_add(samples, Ordering::SeqCst);
    }
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }
}

/// The paper's design over the ranges of the keywords.
fn design_of(ranges: (f64, f64, f64, f64)) -> Design {
    let (pa_min, pa_max, eps_min, eps_max) = ranges;
    let d = UniformDesign::default();
    Design::Uniform(UniformDesign {
        pa_min,
        pa_max,
        eps_min_s: eps_min,
        eps_max_s: eps_max,
        ..d
    })
}

/// One progress line on standard error: samples, rate, ETA.
fn report(p: &Shared, started: Instant, last: bool) {
    let done = p.done.load(Ordering::SeqCst);
    let left = p
        .total
        .load(Ordering::SeqCst)
        .saturating_sub(p.found.load(Ordering::SeqCst) + done);
    let secs = started.elapsed().as_secs_f64();
    #[allow(clippy::cast_precision_loss, reason = "sample counts")]
    let rate = if secs > 0.0 { done as f64 / secs } else { 0.0 };
    #[allow(clippy::cast_precision_loss, reason = "sample counts")]
    let eta = if rate > 0.0 {
        left as f64 / rate
    } else {
        f64::NAN
    };
    let mut err = std::io::stderr();
    let _ = write!(
        err,
        "\rsweep: {done} run, {left} left, {rate:.1} samples/s, ETA {eta:.0} s{}",
        if last { "\n" } else { "   " }
    );
    let _ = err.flush();
}

/// Runs a Monte Carlo sweep over `(P_A, eps)` with the real sweep driver,
/// as `rpas sweep` does, into the directory `out` (chunked Parquet and a
/// manifest), and returns its rows as a pyarrow `Table`.
///
/// `mission`: a `Mission`, a preset name or a mission file path (the name
/// recorded in the manifest). `samples` >= 1; `seed` the master seed (row
/// `i` depends only on `(seed, i)`, bit-identical for any `threads`;
/// `threads=0`: one per core). The design is the paper's: `P_A ~ U(pa_min,
/// pa_max)`, `eps ~ U(eps_min_s, eps_max_s)` on 1e-3 grids. `resume=True`
/// continues an interrupted sweep in `out`. `progress` prints samples, rate
/// and ETA on standard error. Other keywords are simulator settings with
/// the `rpas` flags' names (see `fly`).
///
/// The GIL is released while the sweep runs; Ctrl-C stops it cleanly
/// (raising `KeyboardInterrupt`) and leaves a directory that `resume=True`
/// continues. Raises `ValueError` naming a bad argument, `OSError` for a
/// file-system failure.
#[pyfunction]
#[pyo3(signature = (mission, samples, seed, out, threads = 0, progress = true, *, resume = false, chunk_size = 1024, pa_min = 0.5, pa_max = 1.0, eps_min_s = 0.0, eps_max_s = 0.1, **settings))]
#[allow(
    clippy::too_many_arguments,
    reason = "a Python function's keyword arguments"
)]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    mission: &Bound<'py, PyAny>,
    samples: u64,
    seed: u64,
    out: PathBuf,
    threads: usize,
    progress: bool,
    resume: bool,
    chunk_size: u64,
    pa_min: f64,
    pa_max: f64,
    eps_min_s: f64,
    eps_max_s: f64,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (mission, name) = mission_of(mission)?;
    let factory = options_of(settings)?
        .factory(mission)
        .map_err(|e| value_error(e.render(Style::Keyword)))?;
    let sweep_settings = SweepSettings {
        design: design_of((pa_min, pa_max, eps_min_s, eps_max_s)),
        samples,
        master_seed: seed,
        chunk_size,
        threads,
        ..SweepSettings::default()
    };
    sweep_settings.validate().map_err(|e| {
        value_error(
            e.to_string()
                .replace("pa-", "pa_")
                .replace("eps-", "eps_")
                .replace("chunk-size", "chunk_size"),
        )
    })?;
    let shared = Arc::new(Shared::default());
    let worker = {
        let (shared, out) = (Arc::clone(&shared), out.clone());
        std::thread::spawn(move || {
            run_sweep(
                &out,
                &sweep_settings,
                &factory,
                &name,
                resume,
                shared.as_ref(),
            )
        })
    };
    let started = Instant::now();
    let mut interrupted = false;
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(100)));
        if !interrupted && py.check_signals().is_err() {
            // Ctrl-C: the workers stop after their current sample.
            shared.cancel.store(true, Ordering::SeqCst);
            interrupted = true;
        }
        if progress {
            report(&shared, started, false);
        }
    }
    if progress {
        report(&shared, started, true);
    }
    let outcome = worker
        .join()
        .map_err(|_| value_error("the sweep's thread panicked"))?;
    match outcome {
        Ok(_) => read_sweep(py, out),
        Err(SweepError::Interrupted) => Err(PyKeyboardInterrupt::new_err(format!(
            "sweep interrupted; the chunks written are kept in {}: call sweep(..., resume=True) to continue",
            out.display()
        ))),
        Err(e) => Err(sweep_error(&e)),
    }
}

/// The rows of the complete sweep in `dir` as a pyarrow `Table` (the
/// columns of its Parquet chunks: `index`, `p_a`, `eps_s`, `seed`,
/// `success`, `completion_time_s`, `failure_reason`, `end_time_s`,
/// `waypoints_reached`, `min_altitude_ft`, `link_off_fraction`), sorted by
/// index.
///
/// Raises `ValueError` for an incomplete or foreign directory, `OSError`
/// for a file-system failure.
#[pyfunction]
pub(crate) fn read_sweep(py: Python<'_>, dir: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let (_, rows) = py.detach(|| read_rows(&dir)).map_err(|e| sweep_error(&e))?;
    table(py, rows_batch(&rows).map_err(value_error)?)
}

/// The envelope of the complete sweep in `dir`: its `bins x bins`
/// histogram over `(eps, P_A)` on the design's extent, one row per cell
/// (availability-major) with `count`, `successes`, `success_rate` and its
/// Wilson 95 % bounds `wilson_lo`, `wilson_hi`, and the mean and standard
/// deviation of the completion time of the successful runs, as a pyarrow
/// `Table`.
///
/// Raises `ValueError` for `bins` outside 1..=1000 or a bad directory.
#[pyfunction]
#[pyo3(signature = (dir, bins = 25))]
pub(crate) fn envelope(py: Python<'_>, dir: PathBuf, bins: usize) -> PyResult<Bound<'_, PyAny>> {
    if !(1..=1000).contains(&bins) {
        return Err(value_error(format!("bins must be in 1..=1000, got {bins}")));
    }
    let (manifest, rows) = py.detach(|| read_rows(&dir)).map_err(|e| sweep_error(&e))?;
    let h = sweep_histogram(&manifest, &rows, bins, Z_95);
    table(py, h.to_batch().map_err(value_error)?)
}
