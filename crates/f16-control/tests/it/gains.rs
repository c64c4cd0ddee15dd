//! The design pipeline (trim -> linearize -> augmented systems -> LQR)
//! reproduces the benchmark's published gains.

use f16_control::{DesignSettings, LqrGains, LqrWeights, design};

fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    let err = (got - want).abs() / want.abs();
    println!("{what}: relative error {err:.2e}");
    assert!(
        err <= tol,
        "{what}: got {got}, want {want}, relative error {err:e} > {tol:e}"
    );
}

fn assert_lat(got: &[[f64; 5]; 2], want: &[[f64; 5]; 2], tol: f64) {
    for (i, (g_row, w_row)) in got.iter().zip(want).enumerate() {
        for (j, (g, w)) in g_row.iter().zip(w_row).enumerate() {
            assert_rel(*g, *w, tol, &format!("K_lat[{i}][{j}]"));
        }
    }
}

#[test]
fn longitudinal_gains_match_the_benchmark() {
    let d = design(&DesignSettings::default()).unwrap();
    let want = LqrGains::aerobench().k_long;
    for (j, (got, want)) in d.gains.k_long.iter().zip(want).enumerate() {
        assert_rel(*got, want, 1e-6, &format!("K_long[{j}]"));
    }
    assert!(d.trim.residual_norm < 1e-10);
}

#[test]
fn manual_lateral_gains_match_the_matlab_benchmark() {
    let d = design(&DesignSettings::default()).unwrap();
    let want = LqrGains::aerobench_matlab().k_lat;
    assert_lat(&d.gains.k_lat, &want, 1e-6);
}

#[test]
fn optimized_lateral_gains_match_the_python_benchmark() {
    let settings = DesignSettings {
        weights: LqrWeights::aerobench_python(),
        ..DesignSettings::default()
    };
    let d = design(&settings).unwrap();
    let want = LqrGains::aerobench().k_lat;
    assert_lat(&d.gains.k_lat, &want, 1e-4);
}

#[test]
fn bad_weights_are_named() {
    let mut settings = DesignSettings::default();
    settings.weights.q_lat[3] = -1.0;
    let e = design(&settings).unwrap_err();
    assert!(e.to_string().contains("q_lat[3]"), "{e}");
    let mut settings = DesignSettings::default();
    settings.weights.r_long = 0.0;
    assert!(
        design(&settings)
            .unwrap_err()
            .to_string()
            .contains("r_long")
    );
}

#[test]
fn a_design_at_another_point_stabilizes_its_linear_model() {
    let settings = DesignSettings {
        vt_ftps: 700.0,
        alt_ft: 10_000.0,
        ..DesignSettings::default()
    };
    let d = design(&settings).unwrap();
    assert!(
        d.longitudinal
            .closed_loop_eigenvalues
            .iter()
            .all(|l| l.re < 0.0)
    );
    assert!(d.lateral.closed_loop_eigenvalues.iter().all(|l| l.re < 0.0));
    assert!((d.equilibrium.x[0] - 700.0).abs() < 1e-9);
}
