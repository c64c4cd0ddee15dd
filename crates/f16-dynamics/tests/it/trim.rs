//! Trim tests: the reference wings-level trim of issue 4 and of
//! `test_data/trim_reference.csv`, the four benchmark orientations, and
//! unreachable trims.

use approx::assert_relative_eq;
use f16_dynamics::{AeroModel, F16, TrimCondition, TrimError, TrimSettings, TrimTarget, idx, trim};

/// Reads the `root_vtdot_alphadot_qdot` row of `trim_reference.csv`: the
/// best estimate of the exact Stevens trim at 502 ft/s, 1000 ft.
fn reference_root() -> Vec<f64> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/test_data/trim_reference.csv");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let line = text
        .lines()
        .find(|l| l.starts_with("root_vtdot_alphadot_qdot,"))
        .unwrap_or_else(|| panic!("no root row in {path}"));
    line.split(',')
        .skip(2)
        .map(|f| f.parse::<f64>().unwrap_or_else(|e| panic!("{f:?}: {e}")))
        .collect()
}

fn trim_ok(model: &F16, target: &TrimTarget) -> f16_dynamics::Trim {
    trim(model, target, &TrimSettings::default()).unwrap_or_else(|e| panic!("{target:?}: {e}"))
}

#[test]
fn wings_level_reproduces_the_reference_trim() {
    let t = trim_ok(&F16::default(), &TrimTarget::wings_level(502.0, 1000.0));
    println!(
        "reference trim: residual {:e} after {} iterations",
        t.residual_norm, t.iterations
    );
    assert!(t.residual_norm < 1e-10);
    // Issue 4's 10-digit values.
    assert_relative_eq!(t.state.alpha_rad, 0.038_875_056_0, max_relative = 1e-8);
    assert_relative_eq!(t.state.theta_rad, 0.038_875_056_0, max_relative = 1e-8);
    assert_relative_eq!(t.control.throttle, 0.139_462_048_6, max_relative = 1e-8);
    assert_relative_eq!(
        t.control.elevator_deg,
        -0.749_578_472_7,
        max_relative = 1e-8
    );
    assert_relative_eq!(t.state.power, 9.056_665_438_6, max_relative = 1e-8);
    // The root-solved reference (all derivatives below 5e-16).
    let root = reference_root();
    let names = ["alpha", "throttle", "elevator"];
    for (k, (got, col)) in [
        (t.state.alpha_rad, idx::ALPHA),
        (t.control.throttle, 13 + idx::THROTTLE),
        (t.control.elevator_deg, 13 + idx::ELEVATOR),
    ]
    .into_iter()
    .enumerate()
    {
        let want = root[col];
        println!("{}: {got:.17} vs {want:.17}", names[k]);
        assert_relative_eq!(got, want, max_relative = 1e-10);
    }
    assert_relative_eq!(t.control.aileron_deg, 0.0, epsilon = 1e-12);
    assert_relative_eq!(t.control.rudder_deg, 0.0, epsilon = 1e-12);
    assert!(t.active_bounds.is_empty());
}

#[test]
fn climb_with_zero_gamma_is_wings_level() {
    let model = F16::default();
    let level = trim_ok(&model, &TrimTarget::wings_level(502.0, 1000.0));
    let climb = trim_ok(
        &model,
        &TrimTarget {
            vt_ftps: 502.0,
            alt_ft: 1000.0,
            condition: TrimCondition::Climb { gamma_rad: 0.0 },
        },
    );
    assert_relative_eq!(
        climb.state.alpha_rad,
        level.state.alpha_rad,
        max_relative = 1e-10
    );
    assert_relative_eq!(
        climb.control.throttle,
        level.control.throttle,
        max_relative = 1e-10
    );
}

/// Every orientation trims with both aerodynamic models, and the resulting
/// point satisfies the orientation's kinematic conditions.
#[test]
fn all_orientations_trim_with_both_models() {
    let gamma = 5.0_f64.to_radians();
    let w = 6.0_f64.to_radians();
    let qdot = 2.0_f64.to_radians();
    let conditions = [
        TrimCondition::WingsLevel,
        TrimCondition::Climb { gamma_rad: gamma },
        TrimCondition::Turn { turn_rate_radps: w },
        TrimCondition::PullUp {
            pitch_rate_radps: qdot,
        },
    ];
    for aero in AeroModel::ALL {
        let model = F16::with_aero(aero);
        for condition in conditions {
            let target = TrimTarget {
                vt_ftps: 600.0,
                alt_ft: 5000.0,
                condition,
            };
            let t = trim_ok(&model, &target);
            println!(
                "{aero} {condition:?}: residual {:e}, {} iterations",
                t.residual_norm, t.iterations
            );
            let d = model.state_derivative(&t.x(), &t.u());
            for i in [idx::VT, idx::ALPHA, idx::BETA, idx::P, idx::Q, idx::R] {
                assert!(d[i].abs() < 1e-9, "{aero} {condition:?}: d[{i}] = {}", d[i]);
            }
            match condition {
                TrimCondition::WingsLevel | TrimCondition::PullUp { .. } => {
                    assert!(d[idx::ALT].abs() < 1e-9);
                }
                TrimCondition::Climb { gamma_rad } => {
                    assert_relative_eq!(d[idx::ALT], 600.0 * gamma_rad.sin(), max_relative = 1e-9);
                }
                TrimCondition::Turn { turn_rate_radps } => {
                    assert!(d[idx::ALT].abs() < 1e-9);
                    assert_relative_eq!(d[idx::PSI], turn_rate_radps, max_relative = 1e-9);
                    // A right turn banks right.
                    assert!(t.state.phi_rad > 0.3);
                }
            }
            if let TrimCondition::PullUp { pitch_rate_radps } = condition {
                assert_relative_eq!(d[idx::THETA], pitch_rate_radps, max_relative = 1e-9);
            }
        }
    }
}

#[test]
fn too_fast_for_the_engine_reports_the_throttle_bound() {
    // A steep climb at high speed needs more thrust than maximum afterburner.
    let target = TrimTarget {
        vt_ftps: 900.0,
        alt_ft: 30_000.0,
        condition: TrimCondition::Climb {
            gamma_rad: 30.0_f64.to_radians(),
        },
    };
    match trim(&F16::default(), &target, &TrimSettings::default()) {
        Err(TrimError::BoundActive {
            variable,
            bound,
            residual_norm,
            ..
        }) => {
            assert_eq!(variable, "throttle");
            assert_relative_eq!(bound, 1.0);
            assert!(residual_norm > 1e-3);
        }
        other => panic!("expected the throttle bound, got {other:?}"),
    }
}

#[test]
fn invalid_targets_are_rejected() {
    let model = F16::default();
    let settings = TrimSettings::default();
    let bad = TrimTarget::wings_level(-10.0, 1000.0);
    assert!(matches!(
        trim(&model, &bad, &settings),
        Err(TrimError::Parameter(
            f16_dynamics::ParameterError::OutOfRange {
                field: "vt_ftps",
                ..
            }
        ))
    ));
    let bad_settings = TrimSettings {
        throttle_range: (1.0, 0.0),
        ..TrimSettings::default()
    };
    assert!(matches!(
        trim(
            &model,
            &TrimTarget::wings_level(502.0, 1000.0),
            &bad_settings
        ),
        Err(TrimError::Parameter(_))
    ));
}
