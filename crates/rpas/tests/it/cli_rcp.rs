//! End-to-end tests of `rpas rcp`: the printed numbers equal the library's
//! closed forms, and bad flags exit with code 2 and name the flag.

use crate::common::{assert_bad, json, rpas};

use approx::assert_relative_eq;
use rcp_metrics::{LinkRates, Seconds};

const ISSUE_EXAMPLE: [&str; 10] = [
    "rcp",
    "--availability",
    "0.95",
    "--latency",
    "0.05",
    "--message-bits",
    "448",
    "--bitrate",
    "2400",
    "--json",
];

#[test]
fn json_output_matches_the_closed_forms() {
    let v = json(&ISSUE_EXAMPLE);
    let tau = v["transaction_time_s"].as_f64().unwrap();
    assert_eq!(format!("{tau:.6}"), "0.186667");
    let link = LinkRates::paper(0.95).unwrap();
    let expected = link
        .communicability(
            Seconds::new(448.0 / 2400.0).unwrap(),
            Seconds::new(0.05).unwrap(),
        )
        .get();
    assert_relative_eq!(
        v["communicability"].as_f64().unwrap(),
        expected,
        max_relative = 1e-15
    );
    assert_relative_eq!(v["availability"].as_f64().unwrap(), 0.95);
    let p_c = (-link.lambda_off() * (448.0 / 2400.0 + 0.05)).exp();
    assert_relative_eq!(v["continuity"].as_f64().unwrap(), p_c, max_relative = 1e-15);
    let criteria = v["compliance"]["criteria"].as_array().unwrap();
    assert!(
        criteria
            .iter()
            .any(|c| c["name"] == "availability_safety" && c["status"] == "fail")
    );
    assert_eq!(v["compliance"]["complies"], false);
}

#[test]
fn required_communicability_reports_both_inverses() {
    let mut args = ISSUE_EXAMPLE.to_vec();
    args.extend(["--required-communicability", "0.9"]);
    let v = json(&args);
    let eps_max = v["max_latency_s"].as_f64().unwrap();
    let link = LinkRates::paper(0.95).unwrap();
    let at = |eps: f64| {
        link.communicability(
            Seconds::new(448.0 / 2400.0).unwrap(),
            Seconds::new(eps).unwrap(),
        )
        .get()
    };
    assert_relative_eq!(at(eps_max), 0.9, max_relative = 1e-12);
    let p_min = v["min_availability"].as_f64().unwrap();
    assert!(p_min < 0.95 && p_min > 0.9);
}

#[test]
fn preset_names_are_accepted_for_the_bitrate() {
    let v = json(&[
        "rcp",
        "--availability",
        "0.99",
        "--latency",
        "0",
        "--bitrate",
        "aeromacs",
        "--json",
    ]);
    assert_relative_eq!(v["transaction_time_s"].as_f64().unwrap(), 448.0 / 9.2e6);
}

#[test]
fn text_output_has_the_compliance_table() {
    let out = rpas(&ISSUE_EXAMPLE[..9]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("communicability P_comm            0.938825"),
        "{text}"
    );
    assert!(text.contains("RCP 240/D"), "{text}");
    assert!(text.contains("does not comply"), "{text}");
}

#[test]
fn bad_flags_exit_2_and_name_the_flag_and_range() {
    assert_bad(
        &["rcp", "--availability", "1.5", "--latency", "0.05"],
        "--availability",
    );
    assert_bad(
        &["rcp", "--availability", "1.5", "--latency", "0.05"],
        "[0, 1]",
    );
    assert_bad(
        &["rcp", "--availability", "NaN", "--latency", "0.05"],
        "[0, 1]",
    );
    assert_bad(
        &["rcp", "--availability", "0.9", "--latency", "-1"],
        "--latency",
    );
    assert_bad(
        &["rcp", "--availability", "0.9", "--latency", "x"],
        "--latency",
    );
    assert_bad(
        &[
            "rcp",
            "--availability",
            "0.9",
            "--latency",
            "0",
            "--bitrate",
            "0",
        ],
        "--bitrate",
    );
    assert_bad(
        &[
            "rcp",
            "--availability",
            "0.9",
            "--latency",
            "0",
            "--cycle-rate",
            "0",
        ],
        "--cycle-rate",
    );
    assert_bad(
        &[
            "rcp",
            "--availability",
            "0.9",
            "--latency",
            "0",
            "--mean-outage",
            "-2",
        ],
        "mean_outage_s",
    );
    assert_bad(
        &[
            "rcp",
            "--availability",
            "0.9",
            "--latency",
            "0",
            "--spec",
            "rcp9",
        ],
        "--spec",
    );
    assert_bad(&["rcp", "--availability", "0.9"], "--latency");
    assert_bad(
        &["rcp", "--availability", "0.9", "--latency", "0", "--bogus"],
        "--bogus",
    );
}

/// `rpas link`: the empirical RCP metrics of a Markov link file agree with
/// the closed forms; a replayed MAVLink log gives its record's outages.
#[test]
fn rpas_link_measures_a_link_file_against_the_closed_forms() {
    let dir = crate::common::scratch("rpas-link-", "markov");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("markov.toml");
    std::fs::write(&file, "family = \"markov\"\n").unwrap();
    let f = file.to_str().unwrap();
    let v = json(&[
        "link",
        f,
        "--availability",
        "0.99",
        "--transaction-time-s",
        "1",
        "--json",
    ]);
    // P_A over 1e5 s: sd about sqrt(2 P_A (1 - P_A) / (nu D)) = 4.4e-4.
    let p_a = v["availability"].as_f64().unwrap();
    assert!((p_a - 0.99).abs() < 2.2e-3, "{v}");
    // P_C(1 s) = e^{-lambda_off} = e^{-0.01}, about 1,000 on periods.
    let link = LinkRates::paper(0.99).unwrap();
    let closed = link.continuity(Seconds::new(1.0).unwrap()).get();
    assert!(
        (v["continuity"].as_f64().unwrap() - closed).abs() < 3e-3,
        "{v} vs {closed}"
    );
    assert!(v["outages"].as_u64().unwrap() > 800, "{v}");

    let tlog = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/links/c2-link.toml"
    );
    let v = json(&["link", tlog, "--json"]);
    assert_eq!(v["family"], "replay");
    assert_eq!(v["outages"], 2);
    assert!(
        (v["max_outage_s"].as_f64().unwrap() - 2.6).abs() < 1e-6,
        "{v}"
    );
    assert_bad(&["link", f, "--availability", "1.5"], "--availability");
    assert_bad(&["link", "/nonexistent.toml"], "cannot read");
}
