//! End-to-end tests of `rpas trim` and `rpas lqr`.

use crate::common::{assert_bad, json, rpas};

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn trim_json_reproduces_the_reference_trim() {
    let v = json(&[
        "trim", "--vt", "502", "--alt", "1000", "--aero", "stevens", "--json",
    ]);
    // The reference's trim (see crates/f16-dynamics/test_data).
    assert!(rel(v["alpha_rad"].as_f64().unwrap(), 0.038_875_055_965_889_62) < 1e-10);
    assert!(rel(v["throttle"].as_f64().unwrap(), 0.139_462_048_638_877_9) < 1e-10);
    assert!(
        rel(
            v["elevator_deg"].as_f64().unwrap(),
            -0.749_578_472_747_195_8
        ) < 1e-10
    );
    assert!(rel(v["power"].as_f64().unwrap(), 9.056_665_438_6) < 1e-9);
    assert!(v["residual"].as_f64().unwrap() < 1e-10);
}

#[test]
fn lqr_json_gives_the_benchmark_gains_by_default() {
    let v = json(&["lqr", "--json"]);
    let k_long: Vec<f64> = v["k_long"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let want = [
        -156.880_150_672_347_5,
        -31.037_008_068_526_642,
        -38.729_833_462_163_17,
    ];
    for (g, w) in k_long.iter().zip(want) {
        assert!(rel(*g, w) < 1e-6, "{g} vs {w}");
    }
    assert_eq!(v["k_lat"].as_array().unwrap().len(), 2);
    assert_eq!(v["k_lat"][0].as_array().unwrap().len(), 5);
    assert!(rel(v["k_lat"][1][4].as_f64().unwrap(), -53.726_359_058_926_05) < 1e-6);
}

#[test]
fn lqr_weights_change_the_design() {
    let v = json(&[
        "lqr",
        "--json",
        "--q-long",
        "100,0,150",
        "--vt",
        "600",
        "--alt",
        "5000",
    ]);
    let k0 = v["k_long"][0][0].as_f64().unwrap();
    assert!(rel(k0, -156.88) > 0.05, "weights had no effect: {k0}");
}

#[test]
fn bad_design_flags_exit_2_and_name_the_flag() {
    assert_bad(&["lqr", "--q-long", "1,2"], "--q-long");
    assert_bad(&["lqr", "--q-lat", "0,0,0,-1,1"], "--q-lat");
    assert_bad(&["lqr", "--r-lat", "1,0"], "r_lat[1]");
    assert_bad(&["trim", "--aero", "boeing"], "--aero");
    assert_bad(&["trim", "--vt", "nan"], "--vt");
    assert_bad(&["trim", "--vt", "-5"], "vt_ftps");
}

#[test]
fn trim_and_lqr_name_the_table_set() {
    let aerobench = json(&["trim", "--json"]);
    let nasa = json(&["trim", "--aero", "stevens-nasa", "--json"]);
    assert_eq!(aerobench["aero"], "stevens");
    assert_eq!(nasa["aero"], "stevens-nasa");
    let data = |v: &serde_json::Value| v["aero_data"].as_str().unwrap_or_default().to_owned();
    assert!(data(&aerobench).contains("AeroBench"), "{aerobench}");
    assert!(data(&nasa).contains("NASA"), "{nasa}");
    // The tables differ, so does the trim (NASA's C_Z at alpha 0..5 deg).
    let alpha = |v: &serde_json::Value| v["alpha_rad"].as_f64().unwrap();
    assert!(rel(alpha(&nasa), alpha(&aerobench)) > 1e-4);
    assert!(nasa["residual"].as_f64().unwrap() < 1e-10);

    let lqr = json(&["lqr", "--aero", "stevens-nasa", "--json"]);
    assert!(data(&lqr).contains("NASA"), "{lqr}");
    for args in [
        &["trim", "--aero", "stevens-nasa"][..],
        &["lqr", "--aero", "stevens-nasa"],
    ] {
        let out = rpas(args);
        assert!(out.status.success(), "{args:?}");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("stevens-nasa") && text.contains("NASA NESC"),
            "{text}"
        );
    }
    assert_bad(&["lqr", "--aero", "nasa"], "stevens-nasa");
}
