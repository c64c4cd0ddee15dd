//! `rpas_c2.failure_probability`, `rpas_c2.read_weights`.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use mission_sweep::Progress;
use mission_sweep::options::Style;
use mission_sweep::rare::{
    RareEventError, RareEventSettings, ScanSettings, VulnerabilityScan, WEIGHTS_FILE,
    estimate_failure_probability,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::json;

use crate::convert::{json_to_py, mission_of, options_of, sweep_error, value_error};

/// A stage's progress: flights done of the stage's total.
#[derive(Debug, Default)]
struct Counts {
    total: AtomicU64,
    done: AtomicU64,
}

struct Stage(Arc<Counts>);

impl Progress for Stage {
    fn start(&self, total: u64, done: u64) {
        self.0.total.store(total, Ordering::SeqCst);
        self.0.done.store(done, Ordering::SeqCst);
    }
    fn advance(&self, samples: u64) {
        self.0.done.fetch_add(samples, Ordering::SeqCst);
    }
}

fn rare_error(e: &RareEventError) -> PyErr {
    match e {
        RareEventError::Sweep(s) => sweep_error(s),
        RareEventError::Setting { .. } => value_error(
            e.to_string()
                .replace("`pilot-samples`", "`pilot_samples`")
                .replace("`ce-levels`", "`ce_levels`")
                .replace("`pa`", "`p_a`")
                .replace("`eps`", "`eps_s`")
                .replace("pass --no-forcing", "pass forcing=False"),
        ),
        _ => value_error(e),
    }
}

/// The failure probability of `mission` at availability `p_a` and one-way
/// latency `eps_s` (s) by importance sampling of the link's outages, as
/// `rpas rare` estimates it, into the directory `out` (its stages'
/// sweeps, `estimate.json`, `weights.parquet`; running again resumes).
///
/// Returns the dict of `estimate.json` (`estimate` holds the probability,
/// its variance, standard deviation, coefficient of variation, 95 %
/// interval and one-sided upper bound, the flights and failures, the
/// failures' effective sample size, the largest weight's share, the mean
/// weight, the Pareto k-hat, per-kind estimates and the speed-up against
/// plain Monte Carlo; `ce_history` the cross-entropy levels), with
/// `scan_estimate` (the vulnerability scan's single-outage estimate, when
/// `scan_points > 0`) and `scan` (its points `d*(t0)`). `read_weights(out)`
/// gives the final stage's rows with `log_weight`.
///
/// Raises `ValueError` naming a bad argument, `OSError` for a file-system
/// failure. Other keywords are simulator settings (see `fly`).
#[pyfunction]
#[pyo3(signature = (mission, p_a, out, eps_s = 0.0, *, samples = 10_000, pilot_samples = 1_000, ce_levels = 4, min_pilot_failures = 20, alpha = 0.1, forcing = true, seed = 0, threads = 0, scan_points = 0, progress = true, **settings))]
#[allow(
    clippy::too_many_arguments,
    reason = "a Python function's keyword arguments"
)]
pub(crate) fn failure_probability<'py>(
    py: Python<'py>,
    mission: &Bound<'py, PyAny>,
    p_a: f64,
    out: PathBuf,
    eps_s: f64,
    samples: u64,
    pilot_samples: u64,
    ce_levels: u32,
    min_pilot_failures: u64,
    alpha: f64,
    forcing: bool,
    seed: u64,
    threads: usize,
    scan_points: usize,
    progress: bool,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (mission, name) = mission_of(mission)?;
    let factory = options_of(settings)?
        .factory(mission)
        .map_err(|e| value_error(e.render(Style::Keyword)))?;
    let rare = RareEventSettings {
        p_a,
        eps_s,
        samples,
        pilot_samples,
        ce_levels,
        min_pilot_failures,
        defensive_alpha: alpha,
        forcing,
        master_seed: seed,
        threads,
        ..RareEventSettings::default()
    };
    rare.validate().map_err(|e| rare_error(&e))?;
    let counts = Arc::new(Counts::default());
    let worker = {
        let counts = Arc::clone(&counts);
        std::thread::spawn(move || {
            let stage = |_: &str| -> Box<dyn Progress> { Box::new(Stage(Arc::clone(&counts))) };
            let result = estimate_failure_probability(&out, &factory, &name, &rare, &stage)?;
            let scan = if scan_points > 0 {
                let s = ScanSettings {
                    eps_s,
                    points: scan_points,
                    threads,
                    ..ScanSettings::default()
                };
                Some(VulnerabilityScan::run(&factory, &s)?)
            } else {
                None
            };
            Ok::<_, RareEventError>((result, scan))
        })
    };
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(200)));
        py.check_signals()?;
        if progress {
            let (d, t) = (
                counts.done.load(Ordering::SeqCst),
                counts.total.load(Ordering::SeqCst),
            );
            eprint!("\rfailure_probability: stage {d}/{t} flights   ");
        }
    }
    if progress {
        eprintln!();
    }
    let (result, scan) = worker
        .join()
        .map_err(|_| value_error("the estimate's thread panicked"))?
        .map_err(|e| rare_error(&e))?;
    let mut value = serde_json::to_value(&result).map_err(value_error)?;
    if let Some(map) = value.as_object_mut() {
        let nominal = rcp_metrics::LinkRates::new(result.lambda_on_per_s, result.lambda_off_per_s)
            .map_err(value_error)?;
        map.insert(
            "scan_estimate".into(),
            json!(scan.as_ref().map(|s| s.failure_probability(nominal))),
        );
        map.insert(
            "scan".into(),
            serde_json::to_value(&scan).map_err(value_error)?,
        );
    }
    json_to_py(py, &value)
}

/// The final stage's rows of the estimate in `dir` with their weights, as
/// a pyarrow `Table`: the columns of `read_sweep` and `log_weight`, `n10`,
/// `n01`, `t_on_s`, `t_off_s` (`weights.parquet`).
///
/// Raises `OSError` if the file cannot be read.
#[pyfunction]
pub(crate) fn read_weights(py: Python<'_>, dir: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let path = dir.join(WEIGHTS_FILE);
    py.import("pyarrow.parquet")?
        .call_method1("read_table", (path.to_string_lossy().into_owned(),))
}
