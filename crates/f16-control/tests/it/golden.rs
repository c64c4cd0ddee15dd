//! The closed loop and the waypoint autopilot against golden data from the
//! reference implementation (see `test_data/README.md` for how it was made).

use std::collections::HashMap;

use f16_control::{
    Autopilot, LowLevelController, References, Waypoint, WaypointAutopilot,
    WaypointAutopilotSettings,
};
use f16_dynamics::{AeroModel, F16};

/// Rows of a CSV file as maps from column name to text.
fn rows(name: &str) -> Vec<HashMap<String, String>> {
    let path = format!("{}/test_data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(str::to_owned))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or_else(|e| panic!("{key}: {e}"))
}

/// Column names of the 16 closed-loop states.
fn state_name(k: usize) -> &'static str {
    f16_dynamics::idx::STATE_NAMES
        .iter()
        .chain(&f16_control::lowlevel::cl_idx::INTEGRATOR_NAMES)
        .nth(k)
        .copied()
        .unwrap()
}
const DERIVS: [&str; 16] = [
    "d_vt",
    "d_alpha",
    "d_beta",
    "d_phi",
    "d_theta",
    "d_psi",
    "d_p",
    "d_q",
    "d_r",
    "d_north",
    "d_east",
    "d_alt",
    "d_power",
    "d_int_e_nz",
    "d_int_e_ps",
    "d_int_e_nyr",
];

/// `|a - b| <= tol * max(1, |b|)`: relative, or absolute near zero.
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

fn refs(row: &HashMap<String, String>) -> References {
    References {
        nz_g: num(row, "nz_ref"),
        ps_radps: num(row, "ps_ref"),
        ny_r: num(row, "nyr_ref"),
        throttle: num(row, "throttle_ref"),
    }
}

#[test]
fn closed_loop_derivative_matches_the_reference() {
    let ctrl = LowLevelController::default();
    let mut worst = 0.0_f64;
    let data = rows("closed_loop_derivatives.csv");
    assert_eq!(data.len(), 456);
    for (i, row) in data.iter().enumerate() {
        let model = match row["model"].as_str() {
            "morelli" => F16::with_aero(AeroModel::Morelli),
            "stevens" => F16::with_aero(AeroModel::Stevens),
            other => panic!("unknown model {other}"),
        };
        let x: [f64; 16] = std::array::from_fn(|k| num(row, state_name(k)));
        let out = ctrl.closed_loop(&model, &x, &refs(row));
        for (k, name) in DERIVS.iter().enumerate() {
            let want = num(row, name);
            let err = (out.xdot[k] - want).abs() / want.abs().max(1.0);
            worst = worst.max(err);
            assert!(
                close(out.xdot[k], want, 1e-10),
                "row {i} {name}: {} vs {want}",
                out.xdot[k]
            );
        }
        for (k, name) in ["throttle", "elevator_deg", "aileron_deg", "rudder_deg"]
            .iter()
            .enumerate()
        {
            assert!(close(out.u[k], num(row, name), 1e-12), "row {i} {name}");
        }
        assert!(close(out.nz_g, num(row, "nz_g"), 1e-10), "row {i} nz");
        assert!(close(out.ps_radps, num(row, "ps"), 1e-10), "row {i} ps");
        assert!(close(out.ny_r, num(row, "ny_r"), 1e-10), "row {i} ny_r");
    }
    println!(
        "closed loop: worst relative error {worst:e} over {} rows",
        data.len()
    );
}

fn canonical_waypoints() -> Vec<Waypoint> {
    vec![
        Waypoint::new(1000.0, 3000.0, 4000.0),
        Waypoint::new(3000.0, 8000.0, 3900.0),
        Waypoint::new(-1000.0, 18000.0, 3750.0),
        Waypoint::new(500.0, 28000.0, 4000.0),
    ]
}

#[test]
fn waypoint_autopilot_matches_the_reference() {
    let data = rows("autopilot_outputs.csv");
    assert!(data.len() >= 200);
    let mut ap =
        WaypointAutopilot::new(canonical_waypoints(), WaypointAutopilotSettings::default())
            .unwrap();
    for (i, row) in data.iter().enumerate() {
        let index: usize = row["waypoint_index"].parse().unwrap();
        ap.set_target(index, 0.0);
        let x: [f64; 13] = std::array::from_fn(|k| num(row, state_name(k)));
        let r = ap.references(&x);
        for (name, got) in [
            ("nz_ref", r.nz_g),
            ("ps_ref", r.ps_radps),
            ("nyr_ref", r.ny_r),
            ("throttle_ref", r.throttle),
        ] {
            let want = num(row, name);
            assert!(
                close(got, want, 1e-10),
                "row {i} (wp {index}) {name}: {got} vs {want}"
            );
        }
        if index < 4 {
            let w = &canonical_waypoints()[index];
            assert!(
                close(w.slant_range_ft(&x), num(row, "slant_range_ft"), 1e-12),
                "row {i}"
            );
            assert!(close(
                WaypointAutopilot::heading_command_rad(w, &x),
                num(row, "heading_cmd_rad"),
                1e-12
            ));
            let captured = row["in_capture_range"] == "1";
            let mut probe = ap.clone();
            assert_eq!(probe.advance(1.0, &x), captured, "row {i}");
        }
    }
}

#[test]
fn autopilot_finishes_strictly_after_the_delay() {
    let mut ap = WaypointAutopilot::new(
        vec![Waypoint::new(0.0, 0.0, 1000.0)],
        WaypointAutopilotSettings::default(),
    )
    .unwrap();
    let mut x = [0.0; 13];
    x[11] = 1000.0;
    assert!(ap.advance(10.0, &x));
    assert!(!ap.advance(10.1, &x), "nothing left to capture");
    assert!(!ap.is_finished(15.0));
    assert!(ap.is_finished(15.000_001));
    ap.reset();
    assert_eq!(ap.target_index(), 0);
    assert!(!ap.is_finished(100.0));
}

#[test]
fn bad_waypoints_are_rejected() {
    let e = WaypointAutopilot::new(vec![], WaypointAutopilotSettings::default()).unwrap_err();
    assert!(e.to_string().contains("waypoints"), "{e}");
    let e = WaypointAutopilot::new(
        vec![Waypoint::new(0.0, f64::NAN, 0.0)],
        WaypointAutopilotSettings::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("north_ft"), "{e}");
}
