//! `rpas fly` takes the simulator flags of `rpas sweep`, and `rpas fly
//! --from-sweep DIR --sample I` flies row `I` of a sweep again with the
//! settings its manifest records, bit for bit.

use std::path::{Path, PathBuf};

use crate::common::{assert_bad, json, rpas};
use mission_sweep::{SampleRow, read_sweep};

/// Non-default settings in every part of the configuration: integrator,
/// capture check, lost-link policy, link family, latency split.
const SETTINGS: [&str; 12] = [
    "--integrator",
    "rk4",
    "--rk4-step",
    "0.005",
    "--capture",
    "grid",
    "--lost-link",
    "hold-last",
    "--mean-outage-s",
    "3",
    "--latency-model",
    "round-trip",
];

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-from-sweep-", name)
}

fn sweep(dir: &Path, samples: &str, extra: &[&str]) -> Vec<SampleRow> {
    let d = dir.to_str().unwrap();
    let mut args = vec![
        "sweep",
        "--mission",
        "paper-s2",
        "--samples",
        samples,
        "--seed",
        "5",
        "--chunk-size",
        "4",
        "--quiet",
        "--out",
        d,
    ];
    args.extend_from_slice(extra);
    let out = rpas(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    read_sweep(dir).unwrap().1
}

fn bits(v: &serde_json::Value) -> Option<u64> {
    v.as_f64().map(f64::to_bits)
}

#[test]
fn a_row_with_non_default_settings_is_flown_again_bit_for_bit() {
    let dir = scratch("rk4");
    let rows = sweep(&dir, "6", &SETTINGS);
    let d = dir.to_str().unwrap();
    for row in &rows {
        let i = row.spec.index.to_string();
        let v = json(&["fly", "--from-sweep", d, "--sample", &i, "--json"]);
        assert_eq!(v["from_sweep"]["row_matches"], true, "sample {i}: {v}");
        assert_eq!(v["success"], row.result.success, "sample {i}");
        assert_eq!(
            bits(&v["completion_time_s"]),
            row.result.completion_time_s.map(f64::to_bits),
            "sample {i}"
        );
        // The settings came from the manifest.
        assert_eq!(v["lost_link"], "hold-last");
        assert_eq!(v["latency_model"], "round-trip");
        assert!(
            v["configuration"]
                .as_str()
                .unwrap()
                .contains("capture on a 30 Hz grid")
        );
        assert_eq!(bits(&v["availability"]), Some(row.spec.p_a.to_bits()));
        assert_eq!(bits(&v["latency_s"]), Some(row.spec.eps_s.to_bits()));
        assert_eq!(
            bits(&v["uplink_latency_s"]),
            Some((0.5 * row.spec.eps_s).to_bits())
        );
    }
    // The same row from the flags by hand: the same path from flags to
    // settings as the sweep's.
    let row = &rows[3];
    let (p_a, eps) = (row.spec.p_a.to_string(), row.spec.eps_s.to_string());
    let mut args = vec![
        "fly",
        "--mission",
        "paper-s2",
        "--availability",
        &p_a,
        "--latency",
        &eps,
        "--seed",
        "5",
        "--sample",
        "3",
        "--json",
    ];
    args.extend_from_slice(&SETTINGS);
    let v = json(&args);
    assert_eq!(
        bits(&v["completion_time_s"]),
        row.result.completion_time_s.map(f64::to_bits)
    );
    assert_eq!(v["success"], row.result.success);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_row_of_a_default_sweep_is_flown_again_with_its_trajectory() {
    let dir = scratch("default");
    let rows = sweep(&dir, "3", &[]);
    let d = dir.to_str().unwrap();
    let csv = dir.join("row2.csv");
    let v = json(&[
        "fly",
        "--from-sweep",
        d,
        "--sample",
        "2",
        "--json",
        "--trajectory",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(v["from_sweep"]["row_matches"], true, "{v}");
    assert_eq!(
        bits(&v["completion_time_s"]),
        rows[2].result.completion_time_s.map(f64::to_bits)
    );
    assert!(std::fs::read_to_string(&csv).unwrap().lines().count() > 100);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn from_sweep_refuses_flags_that_would_change_the_row() {
    let dir = scratch("bad");
    sweep(&dir, "2", &[]);
    let d = dir.to_str().unwrap();
    assert_bad(&["fly", "--from-sweep", d, "--rtol", "1e-6"], "--rtol");
    assert_bad(
        &["fly", "--from-sweep", d, "--availability", "0.5"],
        "--availability",
    );
    assert_bad(&["fly", "--from-sweep", d, "--sample", "7"], "sample");
    // A sweep of the test double has no simulator to rebuild.
    let synth = scratch("synthetic");
    let s = synth.to_str().unwrap();
    let out = rpas(&[
        "sweep",
        "--runner",
        "synthetic",
        "--samples",
        "4",
        "--quiet",
        "--out",
        s,
    ]);
    assert!(out.status.success());
    assert_bad(&["fly", "--from-sweep", s], "runner");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&synth).ok();
}

#[test]
fn fly_takes_the_sweep_flags_and_checks_their_combinations() {
    // Integrator flags of the other integrator, a grid rate without the
    // grid, a sampled-station flag with the continuous station.
    assert_bad(&["fly", "--integrator", "rk4", "--rtol", "1e-6"], "--rtol");
    assert_bad(&["fly", "--rk4-step", "0.01"], "--rk4-step");
    assert_bad(&["fly", "--capture-grid-hz", "60"], "--capture-grid-hz");
    assert_bad(&["fly", "--frame-rate-hz", "20"], "--frame-rate-hz");
    assert_bad(&["fly", "--max-steps", "0"], "--max-steps");
    // A small step limit ends the run as a recorded failure.
    let v = json(&[
        "fly",
        "--mission",
        "paper-s2",
        "--max-steps",
        "50",
        "--json",
    ]);
    assert_eq!(v["failure_reason"], "step-limit");
    // --compat is a base that flags override.
    let v = json(&[
        "fly",
        "--mission",
        "aerobench-waypoint",
        "--compat",
        "aerobench",
        "--capture",
        "exact",
        "--json",
    ]);
    assert_eq!(v["autonomy"], "onboard");
    assert!(!v["configuration"].as_str().unwrap().contains("grid"));
}

/// A sweep over the user's own link (`--link FILE`): every row is flown
/// again from the manifest, which names the link file.
#[test]
fn a_row_of_a_semi_markov_link_sweep_is_flown_again_bit_for_bit() {
    let dir = scratch("semi-markov");
    std::fs::create_dir_all(&dir).unwrap();
    let link = dir.join("outages.toml");
    std::fs::write(
        &link,
        "family = \"semi-markov\"\non = { law = \"weibull\", shape = 0.6 }\noff = { law = \"lognormal\", mean_s = 1.5, cv = 2.0 }\n",
    )
    .unwrap();
    let out = dir.join("sweep");
    let rows = sweep(&out, "6", &["--link", link.to_str().unwrap()]);
    let d = out.to_str().unwrap();
    for row in &rows {
        let i = row.spec.index.to_string();
        let v = json(&["fly", "--from-sweep", d, "--sample", &i, "--json"]);
        assert_eq!(v["from_sweep"]["row_matches"], true, "sample {i}: {v}");
        assert_eq!(v["success"], row.result.success, "sample {i}");
    }
    assert_bad(
        &["fly", "--link", "/nonexistent.toml"],
        "--link: cannot read",
    );
}

#[test]
fn a_row_of_a_mission_with_a_link_table_is_flown_again_bit_for_bit() {
    // The example mission replays a MAVLink log from its `[link]` table.
    let mission = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/missions/paper-s2-tlog-link.toml");
    let mission = mission.to_str().unwrap();
    let dir = scratch("mission-link");
    let d = dir.to_str().unwrap();
    let out = rpas(&[
        "sweep",
        "--mission",
        mission,
        "--samples",
        "6",
        "--seed",
        "5",
        "--quiet",
        "--out",
        d,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (manifest, rows) = read_sweep(&dir).unwrap();
    let link = &manifest.fingerprint.runner["link"];
    assert_eq!(link["spec"]["format"], "tlog");
    assert_eq!(link["measured"]["logs"][0]["outages"], 2);
    for row in &rows {
        let i = row.spec.index.to_string();
        let v = json(&["fly", "--from-sweep", d, "--sample", &i, "--json"]);
        assert_eq!(v["from_sweep"]["row_matches"], true, "sample {i}: {v}");
    }
    // The envelope shows the measured link beside the results, from the
    // manifest alone: its outages (0.4 s and 2.6 s, as the log's writer
    // made them) as a CSV and a figure.
    let env = dir.join("envelope");
    let out = rpas(&["envelope", d, "--out", env.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(env.join("envelope.json")).unwrap()).unwrap();
    let m = &report["link"]["measured"];
    assert_eq!(report["link"]["family"], "replay");
    assert_eq!(m["outages"], 2);
    let outages: Vec<f64> = m["outage_durations_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        (outages[0] - 0.4).abs() < 1e-9 && (outages[1] - 2.6).abs() < 1e-9,
        "{outages:?}"
    );
    assert!((m["availability"].as_f64().unwrap() - 0.949_917).abs() < 1e-6);
    let csv = std::fs::read_to_string(env.join("link-outages.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(env.join("link-outages.png").exists());
    // And so does the report, without a failure-probability section (the
    // sampler tilts only the paper's link).
    let rep = dir.join("report");
    let out = rpas(&[
        "report",
        "--mission",
        mission,
        "--samples",
        "2",
        "--resolutions",
        "10",
        "--latency-scan-max-s",
        "0",
        "--quiet",
        "--out",
        rep.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(rep.join("index.html")).unwrap();
    assert!(html.contains("The link flown") && html.contains("P_C(tau_msg"));
    assert!(html.contains("envelope-remote-pilot/link-outages.png"));
    assert!(!html.contains("Failure probability at high availability"));
}
