//! Validation against the reference implementation (AeroBenchVVPython): the
//! canonical waypoint mission and the reconstructed paper scenarios with a
//! perfect link in the benchmark-compatible settings. Golden data and how it
//! was produced: `test_data/README.md`.

use commlink::LinkTrace;
use mission_sim::Mission;
use mission_sim::{Autonomy, SimSettings, Simulator, Trajectory};

fn golden_t60() -> (f64, Vec<f64>) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/test_data/aerobench_reference_t60.csv"
    ))
    .unwrap();
    let line = text.lines().find(|l| l.starts_with("1e-12,")).unwrap();
    let v: Vec<f64> = line
        .split(',')
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    (v[0], v[1..].to_vec())
}

fn golden_captures(mission: &str, tol: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/test_data/reference_captures.csv"
    ))
    .unwrap();
    text.lines()
        .skip(1)
        .filter(|l| l.starts_with(&format!("{mission},{tol},")))
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect()
}

fn perfect() -> LinkTrace {
    LinkTrace::from_switches(true, vec![], 200.0).unwrap()
}

#[test]
fn aerobench_waypoint_matches_the_reference_at_60_s() {
    let mission = Mission::aerobench_waypoint();
    let mut sim = Simulator::new(&mission, SimSettings::aerobench()).unwrap();
    let mut traj = Trajectory::new(30.0);
    let s = sim
        .fly_trace(&perfect(), 0.0, 0.0, Some(&mut traj))
        .unwrap();
    assert!(s.outcome.is_success(), "{:?}", s.outcome);
    // Captures on the 1/30 s grid: the reference's tight run.
    let want = golden_captures("aerobench-waypoint", "1e-12");
    let got = sim.waypoint_times_s();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-6, "capture {g} vs reference {w}");
    }
    let (t_ref, x_ref) = golden_t60();
    let row = traj
        .rows
        .iter()
        .find(|r| (r.t_s - 60.0).abs() < 1e-9)
        .unwrap();
    assert!((row.t_s - t_ref).abs() < 1e-9);
    let dpos = ((row.x[9] - x_ref[9]).powi(2)
        + (row.x[10] - x_ref[10]).powi(2)
        + (row.x[11] - x_ref[11]).powi(2))
    .sqrt();
    let dvt = (row.x[0] - x_ref[0]).abs();
    eprintln!("t = 60 s: position error {dpos:.3e} ft, airspeed error {dvt:.3e} ft/s");
    for (i, (a, b)) in row.x.iter().zip(&x_ref).enumerate() {
        eprintln!("  state {i}: {:.3e}", (a - b).abs());
    }
    for (i, (a, b)) in row.integrators.iter().zip(&x_ref[13..]).enumerate() {
        eprintln!("  integrator {i}: {:.3e}", (a - b).abs());
    }
    assert!(dpos < 0.5, "position error {dpos} ft");
    assert!(dvt < 0.01, "airspeed error {dvt} ft/s");
}

#[test]
fn paper_scenarios_capture_times_match_the_reference() {
    for name in ["paper-s1", "paper-s2"] {
        let mission = Mission::preset(name).unwrap();
        let settings = SimSettings {
            autonomy: Autonomy::Onboard,
            ..SimSettings::aerobench()
        };
        let mut sim = Simulator::new(&mission, settings).unwrap();
        let s = sim.fly_trace(&perfect(), 0.0, 0.0, None).unwrap();
        assert!(s.outcome.is_success(), "{name}: {:?}", s.outcome);
        let want = golden_captures(name, "1e-10");
        let got = sim.waypoint_times_s();
        assert_eq!(got.len(), want.len(), "{name}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() < 1e-6, "{name}: capture {g} vs reference {w}");
        }
    }
}

/// The track of `paper-s1` with a perfect link in the benchmark-compatible
/// settings spans the ranges the mission's reconstruction documents (issue
/// 6: east -11563..3783 ft, north 0..20062 ft, altitude 3790..4519 ft,
/// airspeed 540..559 ft/s), inside the airspace the paper describes.
#[test]
fn paper_s1_track_spans_the_documented_ranges() {
    let mission = Mission::paper_s1();
    let settings = SimSettings {
        autonomy: Autonomy::Onboard,
        ..SimSettings::aerobench()
    };
    let mut sim = Simulator::new(&mission, settings).unwrap();
    let mut traj = Trajectory::new(30.0);
    let s = sim
        .fly_trace(&perfect(), 0.0, 0.0, Some(&mut traj))
        .unwrap();
    assert!(s.outcome.is_success(), "{:?}", s.outcome);
    let span = |i: usize| {
        traj.rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.x[i]), hi.max(r.x[i]))
            })
    };
    // (state index, documented span, tolerance): the documented figures
    // are rounded to whole units.
    for (name, i, want, tol) in [
        ("east_ft", 10, (-11563.0, 3783.0), 5.0),
        ("north_ft", 9, (0.0, 20062.0), 5.0),
        ("altitude_ft", 11, (3790.0, 4519.0), 2.0),
        ("vt_ft_s", 0, (540.0, 559.0), 1.0),
    ] {
        let got = span(i);
        assert!(
            (got.0 - want.0).abs() < tol && (got.1 - want.1).abs() < tol,
            "{name}: span {got:?}, documented {want:?}"
        );
    }
}
