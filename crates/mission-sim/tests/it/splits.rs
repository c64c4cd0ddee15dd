//! The autonomy splits and lost-link policies: every split reduces exactly
//! to the benchmark's closed loop at `eps = 0` on a perfect link, delays and
//! losses act where they should, and runs are reproducible.

#![allow(
    clippy::float_cmp,
    reason = "exact reductions and held commands are compared bit for bit on purpose"
)]

use commlink::LinkTrace;
use mission_sim::Mission;
use mission_sim::{ArrivalRule, Autonomy, LostLinkPolicy, SimSettings, Simulator, Trajectory};

fn perfect() -> LinkTrace {
    LinkTrace::from_switches(true, vec![], 200.0).unwrap()
}

fn fly(
    mission: &Mission,
    settings: SimSettings,
    trace: &LinkTrace,
    eps: f64,
) -> (mission_sim::RunSummary, Vec<f64>, Trajectory) {
    let mut sim = Simulator::new(mission, settings).unwrap();
    let mut traj = Trajectory::new(10.0);
    let s = sim.fly_trace(trace, eps, eps, Some(&mut traj)).unwrap();
    (s, sim.waypoint_times_s().to_vec(), traj)
}

#[test]
fn every_split_reduces_exactly_to_the_benchmark_at_zero_latency() {
    let mission = Mission::aerobench_waypoint();
    let base = SimSettings::default();
    let (s0, w0, t0) = fly(
        &mission,
        SimSettings {
            autonomy: Autonomy::Onboard,
            ..base
        },
        &perfect(),
        0.0,
    );
    assert!(s0.outcome.is_success());
    for autonomy in [Autonomy::RemotePilot, Autonomy::RemoteAutopilot] {
        for lost_link in [
            LostLinkPolicy::ZeroCommands,
            LostLinkPolicy::HoldLast,
            LostLinkPolicy::LevelHold,
        ] {
            for arrival in [ArrivalRule::Paper, ArrivalRule::Packet] {
                let settings = SimSettings {
                    autonomy,
                    lost_link,
                    arrival,
                    ..base
                };
                let (s, w, t) = fly(&mission, settings, &perfect(), 0.0);
                // Bit-identical: same outcome, capture times and trajectory.
                assert_eq!(s.outcome, s0.outcome, "{autonomy:?}");
                assert_eq!(w, w0, "{autonomy:?}");
                assert_eq!(t.rows, t0.rows, "{autonomy:?}");
                assert_eq!(s.steps_accepted, s0.steps_accepted);
            }
        }
    }
}

#[test]
fn onboard_ignores_the_link() {
    let mission = Mission::paper_s2();
    let settings = SimSettings {
        autonomy: Autonomy::Onboard,
        ..SimSettings::default()
    };
    let lossy = LinkTrace::from_switches(true, vec![3.0, 8.0, 20.0, 25.0], 200.0).unwrap();
    let (a, wa, _) = fly(&mission, settings, &perfect(), 0.0);
    let (b, wb, _) = fly(&mission, settings, &lossy, 0.08);
    assert_eq!(a.outcome, b.outcome);
    assert_eq!(wa, wb);
}

#[test]
fn small_latency_changes_the_remote_pilot_run_a_little() {
    let mission = Mission::paper_s2();
    let settings = mission.default_settings();
    let (a, wa, _) = fly(&mission, settings, &perfect(), 0.0);
    let (b, wb, _) = fly(&mission, settings, &perfect(), 0.005);
    assert!(a.outcome.is_success() && b.outcome.is_success());
    let (ta, tb) = (wa[wa.len() - 1], wb[wb.len() - 1]);
    eprintln!("paper-s2 remote pilot: eps 0 -> {ta:.4} s, eps 0.005 -> {tb:.4} s");
    assert!((ta - tb).abs() > 1e-6, "a delay must change the run");
    assert!(
        (ta - tb).abs() < 1.0,
        "a 10 ms delay must not change it much"
    );
}

#[test]
fn zero_commands_outage_under_remote_pilot_cuts_throttle_and_surfaces() {
    let mission = Mission::paper_s2();
    let settings = mission.default_settings();
    let trace = LinkTrace::from_switches(true, vec![5.0, 5.5], 200.0).unwrap();
    let (_, _, traj) = fly(&mission, settings, &trace, 0.02);
    for r in &traj.rows {
        if r.t_s > 5.0 && r.t_s < 5.5 {
            assert!(!r.link_on);
            assert_eq!(r.control, [0.0; 4], "t = {}", r.t_s);
        }
        if r.t_s > 5.6 && r.t_s < 6.0 {
            assert!(r.link_on);
            assert!(r.control[0] > 0.0);
        }
    }
}

#[test]
fn hold_last_holds_and_level_hold_flies_level() {
    let mission = Mission::paper_s2();
    let trace = LinkTrace::from_switches(true, vec![15.0, 35.0], 200.0).unwrap();
    let hold = SimSettings {
        lost_link: LostLinkPolicy::HoldLast,
        ..mission.default_settings()
    };
    let (_, _, traj) = fly(&mission, hold, &trace, 0.02);
    let held: Vec<_> = traj
        .rows
        .iter()
        .filter(|r| r.t_s > 15.0 && r.t_s < 35.0)
        .map(|r| r.control)
        .collect();
    assert!(held.windows(2).all(|w| w[0] == w[1]));
    let level = SimSettings {
        lost_link: LostLinkPolicy::LevelHold,
        ..mission.default_settings()
    };
    let (_, _, traj) = fly(&mission, level, &trace, 0.02);
    let at_34 = traj
        .rows
        .iter()
        .find(|r| (r.t_s - 34.0).abs() < 1e-9)
        .unwrap();
    let at_15 = traj
        .rows
        .iter()
        .find(|r| (r.t_s - 15.0).abs() < 1e-9)
        .unwrap();
    assert!(at_34.x[3].abs() < 0.05, "wings level: phi = {}", at_34.x[3]);
    assert!((at_34.x[11] - at_15.x[11]).abs() < 100.0, "altitude held");
    assert!((at_34.x[0] - at_15.x[0]).abs() < 10.0, "airspeed held");
}

#[test]
fn fly_is_reproducible_and_independent_of_the_previous_run() {
    let mission = Mission::paper_s1();
    let mut sim = Simulator::new(&mission, mission.default_settings()).unwrap();
    let a = sim.fly(0.95, 0.03, 7, 3).unwrap();
    let wa = sim.waypoint_times_s().to_vec();
    let _ = sim.fly(0.6, 0.09, 7, 4).unwrap();
    let b = sim.fly(0.95, 0.03, 7, 3).unwrap();
    assert_eq!(a, b);
    assert_eq!(wa, sim.waypoint_times_s());
    let mut fresh = Simulator::new(&mission, mission.default_settings()).unwrap();
    assert_eq!(fresh.fly(0.95, 0.03, 7, 3).unwrap(), a);
}

#[test]
fn bad_run_arguments_are_errors_naming_the_argument() {
    let mission = Mission::paper_s1();
    let mut sim = Simulator::new(&mission, mission.default_settings()).unwrap();
    let e = sim.fly(1.5, 0.01, 1, 0).unwrap_err().to_string();
    assert!(e.contains("p_a"), "{e}");
    let e = sim.fly(0.9, -0.01, 1, 0).unwrap_err().to_string();
    assert!(e.contains("eps"), "{e}");
    let e = sim.fly(0.9, f64::NAN, 1, 0).unwrap_err().to_string();
    assert!(e.contains("eps"), "{e}");
}
