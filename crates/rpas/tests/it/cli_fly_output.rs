//! End-to-end tests of the outputs of `rpas fly`: the flight figure
//! (`--plot`, PNG and SVG) and the Parquet trajectory (`--trajectory
//! run.parquet`), and the extension checks of both flags.

use crate::common;

use std::fs::File;
use std::path::PathBuf;

use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rpas-fly-out-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fly(extra: &[&str]) {
    let mut args = vec!["fly", "--mission", "aerobench-waypoint", "--rate", "10"];
    args.extend_from_slice(extra);
    let out = common::rpas(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn plot_writes_a_png_and_an_svg() {
    let dir = scratch("plot");
    let png = dir.join("run.png");
    let svg = dir.join("run.svg");
    fly(&["--plot", png.to_str().unwrap()]);
    fly(&["--plot", svg.to_str().unwrap()]);
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.len() > 1000, "PNG is {} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"), "{}", &text[..text.len().min(80)]);
    assert!(text.contains("Link mask"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn parquet_trajectory_has_the_rows_and_columns_of_the_csv() {
    let dir = scratch("parquet");
    let csv = dir.join("run.csv");
    let pq = dir.join("run.parquet");
    fly(&["--trajectory", csv.to_str().unwrap()]);
    fly(&["--trajectory", pq.to_str().unwrap()]);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let csv_rows = lines.count();
    assert!(csv_rows > 100, "{csv_rows} rows");

    let reader = ParquetRecordBatchReaderBuilder::try_new(File::open(&pq).unwrap())
        .unwrap()
        .build()
        .unwrap();
    let mut pq_rows = 0;
    let mut names: Vec<String> = Vec::new();
    for batch in reader {
        let batch = batch.unwrap();
        pq_rows += batch.num_rows();
        names = batch
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
    }
    assert_eq!(pq_rows, csv_rows);
    assert_eq!(names, header);
    // No temporary file is left behind.
    assert!(!dir.join(".run.parquet.tmp").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_extensions_exit_2_naming_the_flag() {
    let dir = scratch("bad");
    let txt = dir.join("run.txt");
    let jpg = dir.join("run.jpg");
    common::assert_bad(
        &[
            "fly",
            "--mission",
            "aerobench-waypoint",
            "--trajectory",
            txt.to_str().unwrap(),
        ],
        "--trajectory",
    );
    common::assert_bad(
        &[
            "fly",
            "--mission",
            "aerobench-waypoint",
            "--plot",
            jpg.to_str().unwrap(),
        ],
        "--plot",
    );
    assert!(!txt.exists() && !jpg.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_unwritable_output_exits_1_and_names_the_file() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rpas"))
        .args([
            "fly",
            "--mission",
            "paper-s2",
            "--trajectory",
            "/nonexistent-dir-rpas/run.csv",
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "a file-system failure is not bad input"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent-dir-rpas/run.csv"), "{err}");
}
