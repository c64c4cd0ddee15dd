//! The runner descriptions that sweep manifests record, pinned: a change
//! to how options are declared, parsed or recorded must leave the manifest
//! JSON of every existing configuration, and so every existing sweep ID,
//! exactly as it was.
//!
//! `tests/data/manifest_pins.json` holds, for each configuration below, the
//! runner's `describe()` as compact JSON and the sweep ID of the paper's
//! design of 1,000 samples with seed 7 and chunks of 100. It was written by
//! this test (`RPAS_WRITE_MANIFEST_PINS=1 cargo test -p mission-sweep --test
//! it manifest_pin`) at commit 85ce6cc, before the options were declared
//! once (issue 24); regenerate it only in a change that must change
//! manifests, and say why in its commit.

use std::collections::BTreeMap;
use std::path::PathBuf;

use mission_sim::Mission;
use mission_sweep::options::{OptionValue, SimOptions};
use mission_sweep::{Design, RunnerFactory, SweepFingerprint};

fn text(s: &str) -> OptionValue {
    OptionValue::Text(s.into())
}

/// A pinned configuration: its name, the preset and the options over it.
type Configuration = (&'static str, &'static str, Vec<(&'static str, OptionValue)>);

/// The pinned configurations.
fn configurations() -> Vec<Configuration> {
    use OptionValue::{Integer, Number};
    vec![
        ("s1-default", "paper-s1", vec![]),
        ("s2-default", "paper-s2", vec![]),
        (
            "s2-autopilot-level-hold-packet",
            "paper-s2",
            vec![
                ("autonomy", text("remote-autopilot")),
                ("lost_link", text("level-hold")),
                ("arrival", text("packet")),
            ],
        ),
        (
            "s1-sampled-uniform-fifo",
            "paper-s1",
            vec![
                ("station", text("sampled")),
                ("frame_rate_hz", Number(20.0)),
                ("jitter", text("uniform")),
                ("jitter_s", Number(0.01)),
                ("overtaking", text("fifo")),
                ("lost_link_timeout_s", Number(0.3)),
            ],
        ),
        (
            "s1-sampled-default",
            "paper-s1",
            vec![("station", text("sampled"))],
        ),
        (
            "s2-rk4-grid",
            "paper-s2",
            vec![
                ("integrator", text("rk4")),
                ("rk4_step", Number(0.005)),
                ("capture", text("grid")),
                ("capture_grid_hz", Number(60.0)),
            ],
        ),
        (
            "s1-dopri-tolerances",
            "paper-s1",
            vec![
                ("rtol", Number(1e-8)),
                ("atol", Number(1e-7)),
                ("h_max", Number(0.25)),
                ("max_steps", Integer(500_000)),
                ("fly_after_completion_s", Number(5.0)),
                ("min_altitude_rate_hz", Number(20.0)),
            ],
        ),
        (
            "s2-mean-outage",
            "paper-s2",
            vec![
                ("mean_outage_s", Number(0.3)),
                ("latency_model", text("round-trip")),
            ],
        ),
        (
            "s1-cycle-rate",
            "paper-s1",
            vec![
                ("cycle_rate", Number(2.5)),
                ("latency_model", text("uplink-only")),
            ],
        ),
    ]
}

/// `(describe() as compact JSON, sweep ID)` of every configuration.
fn current() -> BTreeMap<String, (String, String)> {
    configurations()
        .into_iter()
        .map(|(name, mission, options)| {
            let mut o = SimOptions::default();
            for (option, value) in options {
                o.set(option, value).expect(option);
            }
            let f = o.factory(Mission::load(mission).unwrap()).unwrap();
            let runner = f.describe();
            let fingerprint = SweepFingerprint {
                mission: mission.into(),
                design: Design::default(),
                samples: 1_000,
                master_seed: 7,
                chunk_size: 100,
                runner: runner.clone(),
            };
            (
                name.to_string(),
                (runner.to_string(), fingerprint.sweep_id()),
            )
        })
        .collect()
}

fn pins_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/manifest_pins.json")
}

#[test]
fn every_pinned_configuration_describes_itself_and_hashes_as_before() {
    let now = current();
    if std::env::var_os("RPAS_WRITE_MANIFEST_PINS").is_some() {
        let text = serde_json::to_string_pretty(&now).unwrap();
        std::fs::write(pins_path(), text + "\n").unwrap();
    }
    let pinned: BTreeMap<String, (String, String)> =
        serde_json::from_str(&std::fs::read_to_string(pins_path()).unwrap()).unwrap();
    assert_eq!(
        pinned.keys().collect::<Vec<_>>(),
        now.keys().collect::<Vec<_>>()
    );
    for (name, (json, id)) in &pinned {
        let (now_json, now_id) = &now[name];
        assert_eq!(now_json, json, "{name}: the runner description changed");
        assert_eq!(now_id, id, "{name}: the sweep ID changed");
    }
}
