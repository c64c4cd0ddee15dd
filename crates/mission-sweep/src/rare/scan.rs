//! The vulnerability scan: for outage start times `t0` across the mission,
//! the shortest single outage that makes it fail, `d*(t0)`.
//!
//! Each point flies deterministic single-outage traces (on, off at `t0`,
//! on again at `t0 + d`) on a geometric grid of durations, checks that the
//! failing durations form an up-set (once fatal, longer outages stay fatal;
//! a point where that fails is reported, not hidden), and bisects between
//! the longest surviving and the shortest fatal grid duration. In the
//! single-outage regime (`lambda_off H << 1`) the failure probability is
//! `p(P_A) ~ p0 f_0 + integral_0^H lambda_off e^{-lambda_off t0}
//! e^{-lambda_on d*(t0)} dt0` ([`VulnerabilityScan::failure_probability`]).

use commlink::LinkTrace;
use mission_sim::{Outcome, RunSummary};
use rayon::prelude::*;
use rcp_metrics::LinkRates;
use serde::Serialize;

use super::RareEventError;
use crate::{FailureKind, SimRunner, SimRunnerFactory};

/// The settings of a [`VulnerabilityScan`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanSettings {
    /// The one-way latency `eps` (s) flown.
    pub eps_s: f64,
    /// Outage start times: the midpoints of `points` equal parts of
    /// `[0, H]`, `H` the end of the flight with no outage. By default 48.
    pub points: usize,
    /// Durations of the grid at each point, geometric from 0.1 s to the end
    /// of the trace. By default 10.
    pub durations: usize,
    /// The bisection's tolerance (s) on `d*`: it stops when the bracket is
    /// shorter than this or than 0.5 % of `d*`. By default 0.02 s.
    pub tolerance_s: f64,
    /// Worker threads, `0` for one per core.
    pub threads: usize,
}

impl Default for ScanSettings {
    fn default() -> Self {
        Self {
            eps_s: 0.0,
            points: 48,
            durations: 10,
            tolerance_s: 0.02,
            threads: 0,
        }
    }
}

/// One outage start time of the scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScanPoint {
    /// The outage's start time `t0` (s).
    pub t0_s: f64,
    /// The shortest fatal outage `d*(t0)` (s, within the tolerance); `None`
    /// if even an outage to the end of the trace is survived.
    pub d_star_s: Option<f64>,
    /// How the flight with the outage `d*` failed.
    pub failure: Option<&'static str>,
    /// Whether the failing grid durations form an up-set.
    pub monotone: bool,
}

/// `d*(t0)` across the mission (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VulnerabilityScan {
    /// The one-way latency `eps` (s) flown.
    pub eps_s: f64,
    /// `H`: when the flight with no outage ended (s).
    pub horizon_s: f64,
    /// How the flight with no outage ended (`None`: success).
    pub no_outage_failure: Option<&'static str>,
    /// The waypoint capture times of the flight with no outage (s).
    pub waypoint_times_s: Vec<f64>,
    /// The scanned points, in increasing `t0`.
    pub points: Vec<ScanPoint>,
    /// The flights flown.
    pub flights: u64,
}

/// The single outage `[t0, t0 + d)` on a trace of `horizon_s`.
fn single_outage(t0_s: f64, d_s: f64, horizon_s: f64) -> Result<LinkTrace, RareEventError> {
    let mut switches = vec![t0_s];
    if t0_s + d_s < horizon_s {
        switches.push(t0_s + d_s);
    }
    Ok(LinkTrace::from_switches(true, switches, horizon_s)?)
}

pub(crate) fn failure_of(summary: &RunSummary) -> Option<FailureKind> {
    match summary.outcome {
        Outcome::Success { .. } => None,
        Outcome::Failure { reason, .. } => Some(crate::sim_runner::map_reason(reason)),
    }
}

/// The end time of a summary's flight (s).
pub(crate) fn end_time_of(summary: &RunSummary) -> f64 {
    match summary.outcome {
        Outcome::Success { completion_time_s } => completion_time_s,
        Outcome::Failure { time_s, .. } => time_s,
    }
}

impl VulnerabilityScan {
    /// Scans the mission of `factory` (module docs).
    ///
    /// # Errors
    /// [`RareEventError::Setting`] naming `points`, `durations` or
    /// `tolerance_s` out of range; the simulator's error.
    pub fn run(
        factory: &SimRunnerFactory,
        settings: &ScanSettings,
    ) -> Result<Self, RareEventError> {
        check_settings(settings)?;
        let mut runner = factory.build_runner()?;
        let trace_end_s = runner.simulator().trace_horizon_s();
        let always_on = LinkTrace::from_switches(true, Vec::new(), trace_end_s)?;
        let f0 = runner.fly_given_trace(&always_on, settings.eps_s)?;
        let horizon_s = end_time_of(&f0);
        let waypoint_times_s = runner.simulator().waypoint_times_s().to_vec();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(settings.threads)
            .build()
            .map_err(|e| RareEventError::ThreadPool(e.to_string()))?;
        let n = settings.points;
        let scanned: Vec<Result<(ScanPoint, u64), RareEventError>> = pool.install(|| {
            (0..n)
                .into_par_iter()
                .map_init(
                    || factory.build_runner(),
                    |runner, k| {
                        let runner = runner
                            .as_mut()
                            .map_err(|e| RareEventError::Sim(e.clone()))?;
                        let t0_s = horizon_s * (k as f64 + 0.5) / n as f64;
                        scan_point(runner, settings, t0_s, trace_end_s)
                    },
                )
                .collect()
        });
        let mut points = Vec::with_capacity(n);
        let mut flights = 1;
        for p in scanned {
            let (point, flown) = p?;
            points.push(point);
            flights += flown;
        }
        Ok(Self {
            eps_s: settings.eps_s,
            horizon_s,
            no_outage_failure: failure_of(&f0).map(FailureKind::as_str),
            waypoint_times_s,
            points,
            flights,
        })
    }

    /// The start times (s) at which the failing durations are not an
    /// up-set: there the bisection's `d*` is the boundary it found, not
    /// necessarily the shortest fatal outage.
    #[must_use]
    pub fn non_monotone_s(&self) -> Vec<f64> {
        self.points
            .iter()
            .filter(|p| !p.monotone)
            .map(|p| p.t0_s)
            .collect()
    }

    /// The single-outage estimate of the failure probability at the link
    /// rates `rates`: `p0 f_0 + sum_k dt lambda_off e^{-lambda_off t0_k}
    /// e^{-lambda_on d*(t0_k)}` (the midpoint rule on the scan's points,
    /// `p0 = e^{-lambda_off H}`). Trustworthy where `lambda_off H << 1`.
    #[must_use]
    pub fn failure_probability(&self, rates: LinkRates) -> f64 {
        let (on, off) = (rates.lambda_on(), rates.lambda_off());
        let f0 = if self.no_outage_failure.is_some() {
            (-off * self.horizon_s).exp()
        } else {
            0.0
        };
        let dt = self.horizon_s / self.points.len().max(1) as f64;
        let integral: f64 = self
            .points
            .iter()
            .filter_map(|p| {
                p.d_star_s
                    .map(|d| dt * off * (-off * p.t0_s).exp() * (-on * d).exp())
            })
            .sum();
        (f0 + integral).min(1.0)
    }
}

fn check_settings(s: &ScanSettings) -> Result<(), RareEventError> {
    let bad = |field, value: f64, allowed| {
        Err(RareEventError::Setting {
            field,
            value,
            allowed,
        })
    };
    if !(1..=100_000).contains(&s.points) {
        return bad("scan_points", s.points as f64, "in 1..=100000");
    }
    if !(2..=1000).contains(&s.durations) {
        return bad("scan_durations", s.durations as f64, "in 2..=1000");
    }
    if !(s.tolerance_s.is_finite() && s.tolerance_s > 0.0) {
        return bad("scan_tolerance_s", s.tolerance_s, "finite and > 0 s");
    }
    if !(0.0..=10.0).contains(&s.eps_s) {
        return bad("eps_s", s.eps_s, "in [0, 10] s");
    }
    Ok(())
}

/// `d*(t0_s)` and the flights it took.
fn scan_point(
    runner: &mut SimRunner,
    settings: &ScanSettings,
    t0_s: f64,
    trace_end_s: f64,
) -> Result<(ScanPoint, u64), RareEventError> {
    let d_max = trace_end_s - t0_s;
    let d_min = 0.1_f64.min(d_max);
    let j_max = settings.durations - 1;
    let mut flights = 0;
    let mut fly = |runner: &mut SimRunner, d: f64| -> Result<Option<FailureKind>, RareEventError> {
        flights += 1;
        let trace = single_outage(t0_s, d, trace_end_s)?;
        Ok(failure_of(&runner.fly_given_trace(&trace, settings.eps_s)?))
    };
    let grid: Vec<f64> = (0..=j_max)
        .map(|j| d_min * (d_max / d_min).powf(j as f64 / j_max as f64))
        .collect();
    let mut fails = Vec::with_capacity(grid.len());
    for &d in &grid {
        fails.push(fly(runner, d)?);
    }
    let first = fails.iter().position(Option::is_some);
    let monotone = first.is_none_or(|j| fails[j..].iter().all(Option::is_some));
    let Some(j) = first else {
        let point = ScanPoint {
            t0_s,
            d_star_s: None,
            failure: None,
            monotone,
        };
        return Ok((point, flights));
    };
    let (mut lo, mut hi, mut kind) = (if j == 0 { 0.0 } else { grid[j - 1] }, grid[j], fails[j]);
    while hi - lo > settings.tolerance_s.max(0.005 * hi) {
        let mid = 0.5 * (lo + hi);
        match fly(runner, mid)? {
            Some(k) => (hi, kind) = (mid, Some(k)),
            None => lo = mid,
        }
    }
    let point = ScanPoint {
        t0_s,
        d_star_s: Some(hi),
        failure: kind.map(FailureKind::as_str),
        monotone,
    };
    Ok((point, flights))
}
