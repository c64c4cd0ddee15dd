//! Why latency breaks the mission: a `P_A = 1` latency scan of the
//! nonlinear mission ([`latency_scan`]) beside the linear delay margins of
//! the inner loop (`f16_control::margins`), with a figure
//! ([`latency_scan_figure`]) and a paragraph drawn from the numbers
//! ([`explain`]).

use std::path::Path;

use f16_control::margins::{InnerLoopMargins, MarginSettings, inner_loop_margins};
use f16_control::{DesignSettings, LqrGains, design};
use f16_dynamics::idx;
use mission_sim::{FailureReason, Outcome};
use rayon::prelude::*;

use crate::plot::{FlightFrame, ScanMarker, ScanSeries, flight_figure, latency_scan_plot};
use crate::{Figure, OutcomeRun, ReportError};
use mission_sweep::{SampleSpec, SimRunnerFactory};

/// The fraction of the flight at a limit above which an actuator counts as
/// saturating.
const SATURATED: f64 = 0.05;

/// One latency of the scan.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanPoint {
    /// The one-way latency `eps`, s.
    pub eps_s: f64,
    /// The outcome.
    pub outcome: Outcome,
    /// Waypoints captured.
    pub waypoints: usize,
    /// The fraction of the flight (on the 10 Hz grid) during which the
    /// aileron command sat at a limit.
    pub aileron_at_limit: f64,
    /// The same for the rudder.
    pub rudder_at_limit: f64,
}

/// Flies `factory`'s mission at `P_A = 1` (the link always on, so the seed
/// does not matter) at each latency of `eps_s` (s), on every core.
///
/// # Errors
/// [`ReportError::Fly`] if a runner cannot be built or a latency flown.
pub fn latency_scan(
    factory: &SimRunnerFactory,
    eps_s: &[f64],
) -> Result<Vec<ScanPoint>, ReportError> {
    let mut f = factory.clone();
    f.min_altitude_rate_hz = 10.0;
    let lim = f.mission.controller.limits;
    eps_s
        .par_iter()
        .map_init(
            || f.build_runner(),
            |runner, &eps| {
                let runner = runner.as_mut().map_err(|e| ReportError::from(e.clone()))?;
                let spec = SampleSpec {
                    index: 0,
                    p_a: 1.0,
                    eps_s: eps,
                    master_seed: 0,
                };
                let sum = runner.fly_summary(&spec)?;
                let rows = &runner.trajectory().rows;
                let at_limit = |k: usize, [lo, hi]: [f64; 2]| {
                    let n = rows
                        .iter()
                        .filter(|r| r.control[k] <= lo + 1e-9 || r.control[k] >= hi - 1e-9)
                        .count();
                    #[allow(clippy::cast_precision_loss, reason = "row counts")]
                    let frac = n as f64 / rows.len().max(1) as f64;
                    frac
                };
                Ok(ScanPoint {
                    eps_s: eps,
                    outcome: sum.outcome,
                    waypoints: sum.waypoints_captured,
                    aileron_at_limit: at_limit(2, lim.aileron_deg),
                    rudder_at_limit: at_limit(3, lim.rudder_deg),
                })
            },
        )
        .collect()
}

/// The linear margins the scan is read against: the flown gains at the
/// benchmark's design point and at the mission's initial flight condition.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearMargins {
    /// At the design point (Stevens tables, 502 ft/s, 1,000 ft).
    pub design_point: InnerLoopMargins,
    /// At the mission's initial airspeed and altitude, with its
    /// aerodynamics.
    pub mission_trim: InnerLoopMargins,
    /// The mission's initial airspeed (ft/s) and altitude (ft).
    pub mission_vt_alt: (f64, f64),
}

/// The inner loop's linear margins for `factory`'s mission (see
/// [`LinearMargins`]).
///
/// # Errors
/// [`ReportError::Fly`] if a trim or the margin analysis fails.
pub fn linear_margins(factory: &SimRunnerFactory) -> Result<LinearMargins, ReportError> {
    let m = &factory.mission;
    let gains: LqrGains = m.controller.gains;
    let at = |settings: DesignSettings| -> Result<InnerLoopMargins, ReportError> {
        let d = design(&settings).map_err(|e| ReportError::fly(Some("trim for the margins"), e))?;
        inner_loop_margins(
            &d.linear,
            d.equilibrium.x[idx::ALPHA],
            &gains,
            &MarginSettings::default(),
        )
        .map_err(|e| ReportError::fly(Some("margins"), e))
    };
    let (vt, alt) = (m.initial_state[idx::VT], m.initial_state[idx::ALT]);
    Ok(LinearMargins {
        design_point: at(DesignSettings::default())?,
        mission_trim: at(DesignSettings {
            aero: m.aero,
            vt_ftps: vt,
            alt_ft: alt,
            ..DesignSettings::default()
        })?,
        mission_vt_alt: (vt, alt),
    })
}

/// The scan's figure into `out/latency-scan.png/.svg`: completion time and
/// outcome against `eps` for each split, the actuators' time at a limit,
/// and the linear `eps` margins marked.
///
/// # Errors
/// [`ReportError::Plot`] naming the file.
pub fn latency_scan_figure(
    out: &Path,
    scans: &[(&str, &[ScanPoint])],
    margins: &LinearMargins,
) -> Result<Figure, ReportError> {
    let series: Vec<ScanSeries> = scans
        .iter()
        .map(|(label, points)| ScanSeries {
            label: (*label).to_string(),
            points: points
                .iter()
                .map(|p| {
                    (
                        p.eps_s,
                        p.outcome.completion_time_s(),
                        p.outcome.failure_reason().map(|r| r.name()),
                        p.aileron_at_limit,
                    )
                })
                .collect(),
        })
        .collect();
    let eps = |m: &InnerLoopMargins| {
        [
            ("all inputs", m.all.delay_margin_s.map(|t| 0.5 * t)),
            ("elevator alone", m.elevator.delay_margin_s.map(|t| 0.5 * t)),
        ]
    };
    let mut markers = Vec::new();
    for (place, m) in [
        ("design point", &margins.design_point),
        ("mission trim", &margins.mission_trim),
    ] {
        for (what, e) in eps(m) {
            if let Some(eps_s) = e {
                markers.push(ScanMarker {
                    label: format!("linear eps margin, {what} ({place})"),
                    eps_s,
                    dashed: place == "design point",
                });
            }
        }
    }
    let p = latency_scan_plot(&out.join("latency-scan"), &series, &markers)?;
    Ok(Figure {
        png: p[0].clone(),
        caption: "P_A = 1 latency scan at 1 ms: completion time (dots) and failures (crosses at the bottom, by reason) against the one-way latency eps, with the inner loop's linear eps margins (half the delay margins) marked; below, the fraction of the flight with the aileron at a limit.".into(),
    })
}

/// The remote pilot's flights that show what the scan means: the last
/// success within the linear margin, the last success past it, the first
/// time-limit failure and the first envelope departure (those the scan
/// has), each drawn as a one-flight figure (`out/latency-flight-EPS.png`)
/// with its time histories of attitude and controls.
///
/// # Errors
/// [`ReportError`] from flying or drawing.
pub fn example_flights(
    out: &Path,
    factory: &SimRunnerFactory,
    points: &[ScanPoint],
    margins: &LinearMargins,
) -> Result<Vec<Figure>, ReportError> {
    let lin = margins
        .mission_trim
        .all
        .delay_margin_s
        .map_or(f64::INFINITY, |t| 0.5 * t);
    let last_ok = |keep: &dyn Fn(&ScanPoint) -> bool| {
        points
            .iter()
            .take_while(|p| p.outcome.is_success())
            .filter(|p| keep(p))
            .last()
    };
    let first = |reason: fn(&FailureReason) -> bool| {
        points
            .iter()
            .find(|p| p.outcome.failure_reason().as_ref().is_some_and(reason))
    };
    let picks = [
        (
            last_ok(&|p| p.eps_s <= lin),
            "the last success within the linear margin",
        ),
        (
            last_ok(&|p| p.eps_s > lin),
            "the last success past the linear margin",
        ),
        (
            first(|r| matches!(r, FailureReason::TimeLimit)),
            "the first time-limit failure",
        ),
        (
            first(|r| matches!(r, FailureReason::Envelope(_) | FailureReason::GroundImpact)),
            "the first departure from the envelope",
        ),
    ];
    let mut runner = factory.build_runner()?;
    let mission = &factory.mission;
    let wps: Vec<(f64, f64, f64)> = mission
        .waypoints
        .iter()
        .map(|w| (w.east_ft, w.north_ft, w.alt_ft))
        .collect();
    let mut figs = Vec::new();
    for (point, what) in picks {
        let Some(p) = point else { continue };
        let spec = SampleSpec {
            index: 0,
            p_a: 1.0,
            eps_s: p.eps_s,
            master_seed: 0,
        };
        let mut traj = mission_sim::Trajectory::new(30.0);
        let split = factory.latency.split_s(p.eps_s);
        let sum = runner.fly_recorded(&spec, split, Some(&mut traj))?;
        let outcome = match sum.outcome {
            Outcome::Success { completion_time_s } => {
                format!("success at {completion_time_s:.1} s")
            }
            Outcome::Failure { reason, time_s } => format!("{} at {time_s:.1} s", reason.name()),
        };
        let title = format!(
            "{}, {}, P_A = 1, eps = {} ({what}): {outcome}",
            mission.name,
            factory.settings.autonomy.name(),
            ms(p.eps_s)
        );
        let frame = FlightFrame {
            title: &title,
            waypoints_ft: &wps,
            capture_range_ft: mission.capture_range_ft,
        };
        let path = out.join(format!("latency-flight-{:.0}ms.png", 1e3 * p.eps_s));
        let png = flight_figure(&path, &frame, &traj)?;
        figs.push(Figure {
            png,
            caption: format!(
                "eps = {}, {what}: {outcome}; aileron at a limit {:.0}% of the flight.",
                ms(p.eps_s),
                100.0 * p.aileron_at_limit
            ),
        });
    }
    Ok(figs)
}

/// Consecutive latencies with the same outcome class: `(eps_lo, eps_hi,
/// class)`, the class `success` or the failure reason's name.
#[must_use]
pub fn outcome_runs(points: &[ScanPoint]) -> Vec<OutcomeRun> {
    let mut runs: Vec<OutcomeRun> = Vec::new();
    for p in points {
        let class = p.outcome.failure_reason().map_or("success", |r| r.name());
        match runs.last_mut() {
            Some(last) if last.2 == class => last.1 = p.eps_s,
            _ => runs.push((p.eps_s, p.eps_s, class)),
        }
    }
    runs
}

fn ms(s: f64) -> String {
    format!("{:.0} ms", 1e3 * s)
}

/// The linear margins' sentence.
fn margins_sentence(margins: &LinearMargins) -> Option<String> {
    let half = |t: Option<f64>| t.map(|t| 0.5 * t);
    let m = &margins.mission_trim;
    let (all, el, dp) = (
        half(m.all.delay_margin_s)?,
        half(m.elevator.delay_margin_s)?,
        half(margins.design_point.all.delay_margin_s)?,
    );
    Some(format!(
        "Linear margins of the flown gains: with every input delayed the inner loop tolerates eps = {} at the design point and {} at the mission's initial condition ({:.0} ft/s, {:.0} ft), set by the lateral (aileron) loop crossing over at {:.1} rad/s; the elevator loop alone tolerates {}.",
        ms(dp),
        ms(all),
        margins.mission_vt_alt.0,
        margins.mission_vt_alt.1,
        m.all.crossover_rad_s.unwrap_or(f64::NAN),
        ms(el)
    ))
}

/// When the aileron starts saturating, against the margin `all` (s).
fn onset_sentence(pilot: &[ScanPoint], all: f64) -> Option<String> {
    let on = pilot.iter().find(|p| p.aileron_at_limit > SATURATED)?;
    let before = on.eps_s < all;
    Some(format!(
        "The remote pilot's aileron starts saturating (at a limit for more than {:.0}% of the flight) at eps = {}, {} the linear margin{}.",
        100.0 * SATURATED,
        ms(on.eps_s),
        if before { "before" } else { "past" },
        if before {
            ": close to the margin the lateral loop, still stable, has so little phase margin left that the commanded rolls overshoot into the limits"
        } else {
            ""
        }
    ))
}

/// How far the mission survives, against the margin `all` (s).
fn survival_sentence(pilot: &[ScanPoint], all: f64) -> Option<String> {
    let ok = pilot.iter().take_while(|p| p.outcome.is_success()).last()?;
    let worst = pilot
        .iter()
        .filter(|p| p.eps_s > all && p.eps_s <= ok.eps_s)
        .map(|p| p.aileron_at_limit)
        .fold(None, |m: Option<f64>, a| Some(m.map_or(a, |m| m.max(a))));
    Some(match worst {
        Some(worst) => format!(
            "The remote pilot's mission survives past the linear margin: it completes every latency up to eps = {}, {} beyond it. There the linear lateral loop is unstable, but the aileron saturates (at a limit for up to {:.0}% of the flight): saturation lowers the loop's effective gain until the oscillation settles into a bounded roll limit cycle, and the aircraft still tracks its mean roll commands and captures every waypoint.",
            ms(ok.eps_s),
            ms(ok.eps_s - all),
            100.0 * worst
        ),
        None => format!(
            "The remote pilot's mission completes up to eps = {}, within the linear margin.",
            ms(ok.eps_s)
        ),
    })
}

/// The failures from the first one on, and the blockage.
fn failure_sentences(pilot: &[ScanPoint]) -> Vec<String> {
    let Some(f) = pilot.iter().find(|p| !p.outcome.is_success()) else {
        return Vec::new();
    };
    let runs: Vec<String> = outcome_runs(pilot)
        .iter()
        .filter(|r| r.0 >= f.eps_s)
        .map(|(lo, hi, c)| format!("{}-{}: {c}", ms(*lo), ms(*hi)))
        .collect();
    let mut text = vec![format!(
        "From eps = {} it fails ({}, {} waypoint(s) captured); by latency: {}.",
        ms(f.eps_s),
        f.outcome.failure_reason().map_or("-", |r| r.name()),
        f.waypoints,
        runs.join("; ")
    )];
    let blocked: Vec<&ScanPoint> = pilot
        .iter()
        .filter(|p| p.outcome.failure_reason() == Some(FailureReason::TimeLimit))
        .collect();
    if !blocked.is_empty() {
        let most = |f: fn(&ScanPoint) -> f64| blocked.iter().map(|p| f(p)).fold(0.0_f64, f64::max);
        text.push(format!(
            "The time-limit failures ({} latencies) are the latency blockage: the aircraft stays in the air but no longer reaches the next waypoint before the time limit, with the aileron at a limit for up to {:.0}% and the rudder for up to {:.0}% of the flight.",
            blocked.len(),
            100.0 * most(|p| p.aileron_at_limit),
            100.0 * most(|p| p.rudder_at_limit)
        ));
    }
    text
}

/// The first departure from the envelope, against the elevator's margin
/// `el` (s).
fn departure_sentence(pilot: &[ScanPoint], el: f64) -> Option<String> {
    let (eps, time_s) = pilot.iter().find_map(|p| match p.outcome {
        Outcome::Failure {
            reason: FailureReason::Envelope(_) | FailureReason::GroundImpact,
            time_s,
        } => Some((p.eps_s, time_s)),
        _ => None,
    })?;
    Some(format!(
        "Departures from the model's envelope begin at eps = {} (at t = {time_s:.1} s), {} the elevator loop's own linear margin ({}).",
        ms(eps),
        if eps > el { "past" } else { "before" },
        ms(el)
    ))
}

/// A paragraph on what the scan shows against the linear margins, every
/// figure in it read from `pilot` (the remote pilot's scan), `autopilot`
/// (the remote autopilot's) and `margins`.
#[must_use]
pub fn explain(pilot: &[ScanPoint], autopilot: &[ScanPoint], margins: &LinearMargins) -> String {
    let m = &margins.mission_trim;
    let lin_all = m.all.delay_margin_s.map(|t| 0.5 * t);
    let lin_el = m.elevator.delay_margin_s.map(|t| 0.5 * t);
    let mut text: Vec<String> = margins_sentence(margins).into_iter().collect();
    if let Some(all) = lin_all {
        text.extend(onset_sentence(pilot, all));
        text.extend(survival_sentence(pilot, all));
    }
    text.extend(failure_sentences(pilot));
    if let Some(el) = lin_el {
        text.extend(departure_sentence(pilot, el));
    }
    let ra_ok = autopilot.iter().filter(|p| p.outcome.is_success()).count();
    text.push(format!(
        "The remote autopilot completes {ra_ok} of {} latencies: its inner loop runs on board, so the delay sits only in the slow waypoint guidance, which the linear inner-loop margins do not bound.",
        autopilot.len()
    ));
    text.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use f16_control::margins::Margins;

    fn point(eps_ms: u32, outcome: Outcome, ail: f64) -> ScanPoint {
        ScanPoint {
            eps_s: f64::from(eps_ms) / 1000.0,
            outcome,
            waypoints: 1,
            aileron_at_limit: ail,
            rudder_at_limit: 0.5 * ail,
        }
    }

    fn ok(t: f64) -> Outcome {
        Outcome::Success {
            completion_time_s: t,
        }
    }

    fn margins(delay_s: f64) -> Margins {
        Margins {
            delay_margin_s: Some(delay_s),
            crossover_rad_s: Some(20.0),
            phase_margin_deg: Some(65.0),
            gain_margin_db: None,
            crossings: Vec::new(),
        }
    }

    fn inner(all_s: f64, elevator_s: f64) -> InnerLoopMargins {
        InnerLoopMargins {
            elevator: margins(elevator_s),
            aileron: margins(all_s),
            rudder: margins(0.3),
            lateral: margins(all_s),
            all: margins(all_s),
        }
    }

    /// A scan: success to 40 ms (saturated beyond 30), time limit to 60,
    /// envelope beyond.
    fn scan() -> Vec<ScanPoint> {
        (0..=80)
            .step_by(10)
            .map(|e| match e {
                0..=40 => point(e, ok(75.0), if e > 30 { 0.7 } else { 0.0 }),
                41..=60 => point(
                    e,
                    Outcome::Failure {
                        reason: FailureReason::TimeLimit,
                        time_s: 150.0,
                    },
                    0.8,
                ),
                _ => point(
                    e,
                    Outcome::Failure {
                        reason: FailureReason::GroundImpact,
                        time_s: 8.0,
                    },
                    0.9,
                ),
            })
            .collect()
    }

    #[test]
    fn outcome_runs_group_consecutive_latencies() {
        let runs = outcome_runs(&scan());
        assert_eq!(
            runs,
            vec![
                (0.0, 0.04, "success"),
                (0.05, 0.06, "time-limit"),
                (0.07, 0.08, "ground-impact")
            ]
        );
    }

    #[test]
    fn the_paragraph_reads_its_numbers_from_the_scan_and_the_margins() {
        let m = LinearMargins {
            design_point: inner(0.05, 0.14),
            mission_trim: inner(0.06, 0.13),
            mission_vt_alt: (540.0, 3800.0),
        };
        let ra: Vec<ScanPoint> = (0..=80)
            .step_by(10)
            .map(|e| point(e, ok(74.0), 0.0))
            .collect();
        let text = explain(&scan(), &ra, &m);
        println!("{text}");
        for needle in [
            "eps = 25 ms at the design point and 30 ms at the mission's initial condition",
            "elevator loop alone tolerates 65 ms",
            "completes every latency up to eps = 40 ms, 10 ms beyond it",
            "up to 70% of the flight",
            "starts saturating (at a limit for more than 5% of the flight) at eps = 40 ms, past the linear margin.",
            "From eps = 50 ms it fails (time-limit",
            "The time-limit failures (2 latencies)",
            "Departures from the model's envelope begin at eps = 70 ms (at t = 8.0 s), past",
            "The remote autopilot completes 9 of 9 latencies",
        ] {
            assert!(text.contains(needle), "missing {needle:?} in: {text}");
        }
        // A scan that fails within the linear margin says so.
        let early: Vec<ScanPoint> = scan()
            .into_iter()
            .map(|p| {
                if p.eps_s > 0.015 {
                    point(
                        70,
                        Outcome::Failure {
                            reason: FailureReason::TimeLimit,
                            time_s: 150.0,
                        },
                        0.0,
                    )
                } else {
                    p
                }
            })
            .collect();
        let text = explain(&early, &ra, &m);
        assert!(text.contains("within the linear margin"), "{text}");
    }
}
