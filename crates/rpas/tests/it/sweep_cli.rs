//! `rpas sweep` end to end: a sweep killed mid-run and resumed gives the
//! same rows as an uninterrupted one; shards merged with `rpas merge` too;
//! bad flags exit with code 2 and name the flag. The runner is the
//! synthetic test double.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use mission_sweep::{CHUNKS_DIR, SampleRow, read_sweep};

fn rpas(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpas"))
        .args(args)
        .output()
        .expect("rpas runs")
}

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-cli-", name)
}

fn key(rows: &[SampleRow]) -> Vec<(u64, u64, u64, bool, Option<u64>)> {
    rows.iter()
        .map(|r| {
            (
                r.spec.index,
                r.spec.p_a.to_bits(),
                r.spec.eps_s.to_bits(),
                r.result.success,
                r.result.completion_time_s.map(f64::to_bits),
            )
        })
        .collect()
}

fn chunk_count(dir: &Path) -> usize {
    std::fs::read_dir(dir.join(CHUNKS_DIR))
        .map(|d| {
            d.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".parquet"))
            })
            .count()
        })
        .unwrap_or(0)
}

const COMMON: [&str; 8] = [
    "sweep",
    "--runner",
    "synthetic",
    "--samples",
    "3000",
    "--chunk-size",
    "50",
    "--seed",
];

#[test]
fn a_killed_sweep_resumes_to_the_same_rows() {
    let reference = scratch("kill-ref");
    let out = rpas(
        &[
            &COMMON[..],
            &["9", "--quiet", "--out", reference.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let dir = scratch("kill");
    let dir_s = dir.to_str().unwrap();
    // 3000 samples at 1 ms each on 2 threads: about 1.5 s, killed early.
    let mut child = Command::new(env!("CARGO_BIN_EXE_rpas"))
        .args(
            [
                &COMMON[..],
                &[
                    "9",
                    "--threads",
                    "2",
                    "--synthetic-sleep-us",
                    "1000",
                    "--out",
                    dir_s,
                ],
            ]
            .concat(),
        )
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while chunk_count(&dir) < 4 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = chunk_count(&dir);
    assert!(
        (4..60).contains(&kept),
        "the sweep was killed mid-run ({kept} of 60 chunks)"
    );
    // The killed sweep is incomplete and says so.
    assert!(read_sweep(&dir).is_err());

    let out = rpas(
        &[
            &COMMON[..],
            &["9", "--threads", "1", "--resume", "--out", dir_s],
        ]
        .concat(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("{kept} kept")), "{stderr}");
    let (manifest, rows) = read_sweep(&dir).unwrap();
    assert!(manifest.complete);
    assert_eq!(rows.len(), 3000);
    assert_eq!(key(&rows), key(&read_sweep(&reference).unwrap().1));
}

#[test]
fn shards_and_merge_on_the_command_line() {
    let reference = scratch("merge-ref");
    let out = rpas(
        &[
            &COMMON[..],
            &["3", "--quiet", "--out", reference.to_str().unwrap()],
        ]
        .concat(),
    );
    assert!(out.status.success());
    let shards: Vec<PathBuf> = (1..=2)
        .map(|k| scratch(&format!("merge-shard{k}")))
        .collect();
    for (k, dir) in shards.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        let out = rpas(
            &[
                &COMMON[..],
                &[
                    "3",
                    "--quiet",
                    "--shard",
                    &shard,
                    "--out",
                    dir.to_str().unwrap(),
                ],
            ]
            .concat(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let merged = scratch("merged");
    let out = rpas(&[
        "merge",
        shards[1].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        key(&read_sweep(&merged).unwrap().1),
        key(&read_sweep(&reference).unwrap().1)
    );
    // Merging one shard alone names the missing one.
    let out = rpas(&[
        "merge",
        shards[0].to_str().unwrap(),
        "--out",
        scratch("merged-bad").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("shard 2/2 is missing"));
}

#[test]
fn bad_flags_exit_2_and_name_the_flag() {
    let dir = scratch("bad");
    let d = dir.to_str().unwrap();
    for (flags, name) in [
        (vec!["--pa-min", "1.5"], "pa-min"),
        (vec!["--eps-step", "0"], "eps-step"),
        (vec!["--chunk-size", "0"], "chunk-size"),
        (vec!["--shard", "3/2"], "shard"),
        (vec!["--samples", "0"], "samples"),
        (vec!["--design", "grid", "--replicates", "0"], "replicates"),
    ] {
        let out = rpas(&[&["sweep", "--runner", "synthetic", "--out", d][..], &flags].concat());
        assert_eq!(out.status.code(), Some(2), "{flags:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(name), "{flags:?}: {stderr}");
    }
}

#[test]
fn report_writes_an_index_with_every_figure_and_the_test_double_warning() {
    let dir = scratch("report");
    let out = rpas(&[
        "report",
        "--runner",
        "synthetic",
        "--samples",
        "600",
        "--resolutions",
        "10",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("SYNTHETIC TEST DOUBLE"));
    assert!(html.contains("remote-pilot") && html.contains("remote-autopilot"));
    for fig in [
        "envelope-remote-pilot/success-10x10.png",
        "envelope-remote-autopilot/time-10x10.png",
        "envelope-remote-pilot/communicability.png",
        "envelope-remote-pilot/max-latency.png",
        "difference-10x10.png",
    ] {
        assert!(html.contains(fig), "{fig}");
        assert!(dir.join(fig).exists(), "{fig}");
    }
    // The default runner is the simulator: a tiny report (2 samples per
    // split, the trajectory figures, a latency scan at 0, 50 and 100 ms, a
    // failure-probability section at one availability from 40 flights)
    // carries no test-double warning. (The default rare section, 1,300
    // flights at each of four availabilities, ran 456 s in this debug
    // build.)
    let sim_dir = scratch("report-sim");
    let out = rpas(&[
        "report",
        "--samples",
        "2",
        "--resolutions",
        "10",
        "--latency-scan-step-s",
        "0.05",
        "--rare-pa",
        "0.99",
        "--rare-samples",
        "24",
        "--rare-pilot-samples",
        "16",
        "--quiet",
        "--out",
        sim_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(sim_dir.join("index.html")).unwrap();
    assert!(!html.contains("TEST DOUBLE"));
    for fig in [
        "blockage-strip.png",
        "trajectories-remote-pilot.png",
        "trajectories-remote-autopilot.png",
        "latency-scan.png",
        "latency-flight-0ms.png",
    ] {
        assert!(html.contains(fig), "{fig}");
        assert!(sim_dir.join(fig).exists(), "{fig}");
    }
    assert!(html.contains("Why latency breaks the mission"));
    assert!(html.contains("Linear margins of the flown gains"));
    assert!(html.contains("Failure probability at high availability"));
    for split in ["remote-pilot", "remote-autopilot"] {
        let estimate = sim_dir.join(format!("rare-{split}/pa-0.99/estimate.json"));
        assert!(estimate.exists(), "{}", estimate.display());
        assert!(
            sim_dir
                .join(format!("rare-{split}/vulnerability.png"))
                .exists()
        );
    }
}
