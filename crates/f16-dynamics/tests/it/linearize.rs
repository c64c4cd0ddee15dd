//! Linearization tests: golden Jacobians at the reference trim, the
//! benchmark's output conventions, and property tests of the Jacobians
//! against plain central differences at two step sizes.

use approx::assert_relative_eq;
use f16_dynamics::linearize::{NUM_OUTPUTS, central_difference_jacobians, out};
use f16_dynamics::{
    AeroModel, F16, LinearizeSettings, NUM_CONTROLS, NUM_STATES, engine, idx, linearize,
};
use proptest::prelude::*;

/// The exact trim point (row 1 of the golden derivative files).
const X_TRIM: [f64; NUM_STATES] = [
    502.0,
    0.038875056,
    0.0,
    0.0,
    0.038875056,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    0.0,
    1000.0,
    9.0566654386,
];
const U_TRIM: [f64; NUM_CONTROLS] = [0.1394620486, -0.7495784727, 0.0, 0.0];

/// `linearization_stevens_trim.csv` as (matrix, row, col, value).
fn golden() -> Vec<(String, usize, usize, f64)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/test_data/linearization_stevens_trim.csv"
    );
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let int = |s: &str| s.parse::<usize>().unwrap_or_else(|e| panic!("{s:?}: {e}"));
            let value = f[3]
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("{:?}: {e}", f[3]));
            (f[0].to_owned(), int(f[1]), int(f[2]), value)
        })
        .collect()
}

#[test]
fn jacobians_match_the_golden_central_differences() {
    let lin = linearize(
        &F16::default(),
        &X_TRIM,
        &U_TRIM,
        &LinearizeSettings::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let entries = golden();
    assert_eq!(entries.len(), 289);
    let mut worst = 0.0_f64;
    for (m, i, j, want) in entries {
        let got = match m.as_str() {
            "A" => lin.a[(i, j)],
            "B" => lin.b[(i, j)],
            "C_nz_ny_az_ay" => lin.c_accel[(i, j)],
            "D_nz_ny_az_ay" => lin.d_accel[(i, j)],
            other => panic!("unknown matrix {other}"),
        };
        worst = worst.max((got - want).abs() / want.abs().max(1.0));
        // The golden file's own accuracy is about 3e-8 (see its README).
        assert_relative_eq!(got, want, epsilon = 1e-6, max_relative = 1e-6);
    }
    println!("max scaled difference to the golden Jacobians: {worst:e}");
}

#[test]
fn output_matrix_uses_the_benchmark_conventions() {
    let lin = linearize(
        &F16::default(),
        &X_TRIM,
        &U_TRIM,
        &LinearizeSettings::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let gain = 57.3 * std::f64::consts::PI / 180.0;
    for (row, state) in [
        (out::Q, idx::Q),
        (out::ALPHA, idx::ALPHA),
        (out::THETA, idx::THETA),
        (out::P, idx::P),
        (out::R, idx::R),
        (out::BETA, idx::BETA),
        (out::PHI, idx::PHI),
    ] {
        for j in 0..NUM_STATES {
            let want = if j == state { gain } else { 0.0 };
            assert_relative_eq!(lin.c[(row, j)], want);
        }
    }
    assert_relative_eq!(lin.c[(out::VT, idx::VT)], 1.0);
    for j in 0..NUM_STATES {
        assert_relative_eq!(lin.c[(out::AZ, j)], lin.c_accel[(2, j)] / -32.2);
        assert_relative_eq!(lin.c[(out::AY, j)], lin.c_accel[(3, j)] / 32.2);
    }
    for j in 0..NUM_CONTROLS {
        assert_relative_eq!(lin.d[(out::AZ, j)], lin.d_accel[(2, j)] / -32.2);
        for row in 0..NUM_OUTPUTS {
            if row != out::AZ && row != out::AY {
                assert_relative_eq!(lin.d[(row, j)], 0.0);
            }
        }
    }
    // Elevator per degree: trailing edge down pitches the nose down.
    assert!(lin.b[(idx::Q, idx::ELEVATOR)] < 0.0);
}

/// A coordinate `lo + width * k + offset` with the offset away from the cell
/// edges: states strictly inside table cells, where the model is smooth.
fn in_cell(lo: f64, width: f64, cells: i32) -> impl Strategy<Value = f64> {
    (0..cells, 0.1..0.9_f64).prop_map(move |(k, t)| lo + width * (f64::from(k) + t))
}

prop_compose! {
    fn smooth_point()(
        vt in 350.0..850.0_f64,
        alpha_deg in in_cell(-10.0, 5.0, 10),
        beta_deg in in_cell(-20.0, 5.0, 8),
        phi in -1.0..1.0_f64,
        theta in -1.0..1.0_f64,
        psi in -3.0..3.0_f64,
        p in -1.0..1.0_f64,
        q in -1.0..1.0_f64,
        r in -1.0..1.0_f64,
        alt in in_cell(0.0, 10_000.0, 3),
        power in prop_oneof![3.0..47.0_f64, 53.0..97.0_f64],
        throttle in prop_oneof![0.05..0.74_f64, 0.80..0.98_f64],
        elevator in in_cell(-24.0, 12.0, 4),
        aileron in -20.0..20.0_f64,
        rudder in -28.0..28.0_f64,
    ) -> ([f64; NUM_STATES], [f64; NUM_CONTROLS]) {
        (
            [
                vt,
                alpha_deg.to_radians(),
                beta_deg.to_radians(),
                phi,
                theta,
                psi,
                p,
                q,
                r,
                100.0,
                -100.0,
                alt,
                power,
            ],
            [throttle, elevator, aileron, rudder],
        )
    }
}

/// Keeps the Mach number away from the thrust table's 0.2 breakpoints and
/// the engine's power error away from the time-constant kinks at 25 and 50.
fn away_from_kinks(x: &[f64; NUM_STATES], u: &[f64; NUM_CONTROLS]) -> bool {
    let mach = f16_dynamics::atmosphere::air_data(x[idx::VT], x[idx::ALT]).mach;
    let cell = (5.0 * mach).fract();
    let cpow = engine::commanded_power(u[idx::THROTTLE]);
    let power = x[idx::POWER];
    let dp = if cpow >= 50.0 {
        60.0 - power
    } else {
        cpow - power
    };
    let engine_smooth = (dp - 25.0).abs() > 1.0 && (dp - 50.0).abs() > 1.0;
    (0.05..0.95).contains(&cell) && engine_smooth
}

/// `|M - R|_F / (1 + |M|_F)` for the rows of the state derivative.
fn rel_frobenius<const C: usize>(
    m: &nalgebra::SMatrix<f64, NUM_STATES, C>,
    r: &nalgebra::SMatrix<f64, NUM_STATES, C>,
) -> f64 {
    (m - r).norm() / (1.0 + m.norm())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 128,
        // Integration tests have no lib.rs beside them: keep failures in the
        // crate's proptest-regressions/ folder.
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(
                "proptest-regressions/linearize.txt",
            ),
        )),
        ..ProptestConfig::default()
    })]

    /// The Richardson-extrapolated Jacobians agree with plain central
    /// differences at a coarse (1e-3) and a fine (1e-5) relative step, and
    /// the agreement improves (or stays at round-off) as the step shrinks.
    #[test]
    fn jacobians_agree_with_central_differences_at_two_steps(
        (x, u) in smooth_point(),
        morelli in any::<bool>(),
    ) {
        prop_assume!(away_from_kinks(&x, &u));
        let aero = if morelli { AeroModel::Morelli } else { AeroModel::Stevens };
        let model = F16::with_aero(aero);
        let lin = linearize(&model, &x, &u, &LinearizeSettings::default())
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let (a1, b1) = central_difference_jacobians(&model, &x, &u, 1e-3);
        let (a2, b2) = central_difference_jacobians(&model, &x, &u, 1e-5);
        let (ea1, eb1) = (rel_frobenius(&lin.a, &a1), rel_frobenius(&lin.b, &b1));
        let (ea2, eb2) = (rel_frobenius(&lin.a, &a2), rel_frobenius(&lin.b, &b2));
        prop_assert!(ea1 < 1e-4 && eb1 < 1e-4, "coarse: A {ea1:e}, B {eb1:e}");
        prop_assert!(ea2 < 1e-7 && eb2 < 1e-7, "fine: A {ea2:e}, B {eb2:e}");
        prop_assert!(ea2 <= ea1.max(1e-9), "A error grew: {ea1:e} -> {ea2:e}");
    }
}
