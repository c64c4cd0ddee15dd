//! `rpas missions --toml`, the example mission files, and floats in error
//! messages written compactly.

use std::path::PathBuf;

use crate::common::{assert_bad, rpas};
use mission_sim::Mission;
use mission_sim::mission::PRESETS;

/// The mission files under `examples/missions/` of the workspace.
fn example_missions() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/missions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn missions_toml_prints_a_file_that_parses_back_to_the_preset() {
    for name in PRESETS {
        let out = rpas(&["missions", "--toml", name]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.starts_with("# Mission file"), "{text}");
        let back = Mission::from_toml(&text).unwrap();
        assert_eq!(back, Mission::preset(name).unwrap(), "{name}:\n{text}");
    }
    assert_bad(
        &["missions", "--toml", "no-such-mission"],
        "no-such-mission",
    );
}

#[test]
fn every_example_mission_parses_and_flies() {
    let files = example_missions();
    assert!(files.len() >= 3, "{files:?}");
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        Mission::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let out = rpas(&["fly", "--mission", f.to_str().unwrap(), "--json"]);
        assert!(
            out.status.success(),
            "{}: {}",
            f.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["success"], true, "{}: {v}", f.display());
    }
    // The copy of a preset is the preset.
    let copy = files.iter().find(|f| f.ends_with("paper-s1.toml")).unwrap();
    let m = Mission::from_toml(&std::fs::read_to_string(copy).unwrap()).unwrap();
    assert_eq!(m, Mission::paper_s1());
}

/// Regression: `--latency 1e308` echoed the value as a 309-digit number;
/// every error message now writes floats compactly.
#[test]
fn error_messages_write_huge_and_tiny_floats_compactly() {
    for (args, needle) in [
        (vec!["fly", "--latency", "1e308"], "got 1e308"),
        (vec!["fly", "--latency", "-1e-300"], "got -1e-300"),
        (vec!["fly", "--rtol", "1e308"], "got 1e308"),
        (vec!["rcp", "--availability", "1e308"], "got 1e308"),
        (vec!["trim", "--vt", "1e308"], "vt_ftps = 1e308"),
        (
            vec![
                "sweep",
                "--runner",
                "synthetic",
                "--eps-max",
                "1e308",
                "--out",
                "unused",
            ],
            "eps-max = 1e308",
        ),
    ] {
        let out = rpas(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(
            err.lines().all(|l| l.len() < 200),
            "{args:?} prints a long line: {err}"
        );
    }
}
