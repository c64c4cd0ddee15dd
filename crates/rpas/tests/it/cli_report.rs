//! `rpas report` and `rpas envelope` as a reviewer reads them: the
//! resolutions the sample count supports, the levels the data reaches, the
//! fitted surface, and a grid design analysed per cell. The runner is the
//! synthetic test double.

use std::path::PathBuf;

use crate::common::{assert_bad, rpas};

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-cli-report-", name)
}

fn ok(args: &[&str]) {
    let out = rpas(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_report_draws_only_supported_maps_with_the_surface_and_short_tables() {
    let dir = scratch("uniform");
    let d = dir.to_str().unwrap();
    ok(&[
        "report",
        "--runner",
        "synthetic",
        "--samples",
        "2500",
        "--quiet",
        "--out",
        d,
    ]);
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("How to read this report"));
    // 2500 runs: 10x10 bins expect 25 runs each, 25x25 only 4.
    assert!(
        html.contains("drawn 10x10 (25 runs per bin); not drawn 25x25 (4.0)"),
        "{html}"
    );
    assert!(!dir.join("envelope-remote-pilot/success-25x25.png").exists());
    for fig in [
        "envelope-remote-pilot/success-10x10.png",
        "envelope-remote-pilot/success-width-10x10.png",
        "envelope-remote-pilot/surface.png",
        "envelope-remote-pilot/surface-width.png",
        "envelope-remote-pilot/max-latency.png",
        "envelope-remote-autopilot/surface.png",
    ] {
        assert!(html.contains(fig), "{fig}");
        assert!(dir.join(fig).exists(), "{fig}");
    }
    assert!(dir.join("envelope-remote-pilot/surface.csv").exists());
    assert!(
        dir.join("envelope-remote-pilot/max-latency-surface.csv")
            .exists()
    );
    assert!(html.contains("Fitted surface: 2500 runs"));
    assert!(html.contains("success &ge; 50%") && html.contains("success &ge; 95%"));
    // The old table said "< first bin" forty times.
    assert!(!html.contains("first bin</td>"));
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("envelope-remote-pilot/envelope.json")).unwrap(),
    )
    .unwrap();
    assert!(json["surface"]["edf"].as_f64().unwrap() > 2.0);
    assert_eq!(json["resolutions_skipped"][0]["bins"], 25);
}

#[test]
fn a_grid_design_is_analysed_per_cell() {
    let dir = scratch("grid");
    let d = dir.to_str().unwrap();
    ok(&[
        "report",
        "--runner",
        "synthetic",
        "--design",
        "grid",
        "--pa-values",
        "0.8,0.9,1",
        "--eps-values",
        "0,0.04,0.08",
        "--replicates",
        "40",
        "--samples",
        "360",
        "--quiet",
        "--out",
        d,
    ]);
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("a grid design of 9 cells"), "{html}");
    assert!(html.contains("envelope-remote-pilot/cells.png"));
    assert!(dir.join("envelope-remote-pilot/cells.png").exists());
    assert!(dir.join("envelope-remote-pilot/cells.csv").exists());
    assert!(!dir.join("envelope-remote-pilot/success-10x10.png").exists());
    // One table row per cell, with its runs.
    for pa in ["0.8", "0.9", "1"] {
        for eps in ["0", "40", "80"] {
            let row = format!("<tr><td>{pa}</td><td>{eps}</td><td>40</td>");
            assert_eq!(html.matches(&row).count(), 2, "{row}");
        }
    }
    assert!(html.contains("compared cell by cell"));
    let cells = std::fs::read_to_string(dir.join("envelope-remote-pilot/cells.csv")).unwrap();
    assert_eq!(cells.lines().count(), 1 + 9);
}

#[test]
fn a_sweep_too_small_for_a_surface_says_why() {
    let dir = scratch("tiny");
    let sweep = dir.join("sweep");
    let s = sweep.to_str().unwrap();
    ok(&[
        "sweep",
        "--runner",
        "synthetic",
        "--samples",
        "30",
        "--out",
        s,
    ]);
    ok(&["envelope", s]);
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(sweep.join("envelope/envelope.json")).unwrap(),
    )
    .unwrap();
    assert!(json["surface"].is_null());
    let why = json["surface_error"].as_str().unwrap();
    assert!(why.contains("30 runs, at least 50"), "{why}");
    assert_bad(&["envelope", s, "--surface-basis", "0"], "surface.basis_pa");
    assert_bad(&["envelope", s, "--levels", "1.5"], "levels");
}
