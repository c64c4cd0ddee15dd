//! The cluster workflow end to end, with Slurm's job-array variables set by
//! hand (`.ci/slurm` runs the same on a real Slurm): `rpas sweep --shard
//! slurm` takes its shard from them, arrays from 0 and from 1 alike; a
//! killed task run again resumes its shard without `--resume` and still
//! refuses another sweep or shard; `rpas status` reports done/total and the
//! incomplete shards; `rpas compare` checks rows bit for bit. The runner is
//! the synthetic test double.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::{assert_bad, json, rpas};
use mission_sweep::{CHUNKS_DIR, Manifest, read_sweep_partial};

const SLURM_VARS: [&str; 5] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_STEP",
];

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-cluster-", name)
}

/// `rpas sweep` of the synthetic runner, 3,000 samples in chunks of 50,
/// seed `seed`, into `out`, with `extra` flags.
fn sweep_args(seed: &str, out: &Path, extra: &[&str]) -> Vec<String> {
    let base = [
        "sweep",
        "--runner",
        "synthetic",
        "--samples",
        "3000",
        "--chunk-size",
        "50",
        "--seed",
        seed,
        "--out",
        out.to_str().unwrap(),
    ];
    base.iter().chain(extra).map(ToString::to_string).collect()
}

/// `rpas args` as task `id` of the job array `min..=max` (every other
/// Slurm variable of the caller removed).
fn array_task(args: &[String], id: u32, min: u32, max: u32) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rpas"));
    cmd.args(args);
    for var in SLURM_VARS {
        cmd.env_remove(var);
    }
    cmd.env("SLURM_ARRAY_TASK_ID", id.to_string())
        .env("SLURM_ARRAY_TASK_MIN", min.to_string())
        .env("SLURM_ARRAY_TASK_MAX", max.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", (max - min + 1).to_string())
        .env("SLURM_ARRAY_TASK_STEP", "1");
    cmd
}

fn run_ok(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn chunk_count(dir: &Path) -> usize {
    std::fs::read_dir(dir.join(CHUNKS_DIR)).map_or(0, |d| {
        d.filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".parquet"))
        })
        .count()
    })
}

#[test]
fn array_tasks_from_zero_or_one_shard_themselves_and_merge_to_the_full_sweep() {
    let reference = scratch("ref");
    run_ok(Command::new(env!("CARGO_BIN_EXE_rpas")).args(sweep_args(
        "11",
        &reference,
        &["--quiet"],
    )));
    for (name, min) in [("from0", 0), ("from1", 1)] {
        let root = scratch(name);
        for id in min..min + 3 {
            let out_dir = root.join(format!("shard-{id}"));
            let args = sweep_args("11", &out_dir, &["--shard", "slurm"]);
            let out = run_ok(&mut array_task(&args, id, min, min + 2));
            let stderr = String::from_utf8_lossy(&out.stderr);
            let k = id - min + 1;
            assert!(
                stderr.contains(&format!("shard {k}/3 from the Slurm job array")),
                "{stderr}"
            );
            assert_eq!(
                Manifest::read(&out_dir).unwrap().shard.to_string(),
                format!("{k}/3")
            );
        }
        let merged = root.join("merged");
        let mut merge: Vec<String> = vec!["merge".into()];
        merge.extend(
            (min..min + 3).map(|id| root.join(format!("shard-{id}")).display().to_string()),
        );
        merge.extend(["--out".into(), merged.display().to_string()]);
        run_ok(Command::new(env!("CARGO_BIN_EXE_rpas")).args(&merge));
        let out = rpas(&[
            "compare",
            merged.to_str().unwrap(),
            reference.to_str().unwrap(),
        ]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{stdout}");
        assert!(
            stdout.contains("identical: 3000 rows, every column bit for bit"),
            "{stdout}"
        );
        assert!(stdout.contains("same sweep settings"), "{stdout}");
    }
}

#[test]
fn a_killed_array_task_run_again_resumes_its_shard_without_resume() {
    // Shard 2/2 of the reference sweep, uninterrupted.
    let reference = scratch("task-ref");
    let args = sweep_args("12", &reference, &["--shard", "2/2", "--quiet"]);
    run_ok(Command::new(env!("CARGO_BIN_EXE_rpas")).args(&args));

    // Task 2 of --array=1-2, killed mid-run (1,500 samples at 1 ms on 2
    // threads: about 0.75 s), then started again as Slurm would requeue it.
    let dir = scratch("task");
    let slow = sweep_args(
        "12",
        &dir,
        &[
            "--shard",
            "slurm",
            "--threads",
            "2",
            "--synthetic-sleep-us",
            "1000",
        ],
    );
    let mut child = array_task(&slow, 2, 1, 2)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while chunk_count(&dir) < 3 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = chunk_count(&dir);
    assert!(
        (3..30).contains(&kept),
        "killed mid-run ({kept} of 30 chunks)"
    );

    let again = sweep_args("12", &dir, &["--shard", "slurm"]);
    let out = run_ok(&mut array_task(&again, 2, 1, 2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(&format!("{kept} kept; complete")),
        "{stderr}"
    );
    let manifest = Manifest::read(&dir).unwrap();
    assert_eq!(manifest.timing.sessions, 2);
    assert!(manifest.complete);
    let (_, rows, missing) = read_sweep_partial(&dir).unwrap();
    let (_, expected, _) = read_sweep_partial(&reference).unwrap();
    assert_eq!(rows.len(), 1_500);
    assert_eq!(rows, expected);
    assert_eq!(missing.len(), 30, "shard 1/2's chunks only");

    // Once more: nothing left to run.
    let out = run_ok(&mut array_task(&again, 2, 1, 2));
    assert!(String::from_utf8_lossy(&out.stderr).contains(": 0 samples run"));

    // Another sweep or another shard in the same directory is refused, the
    // differing field named.
    let other_seed = sweep_args("13", &dir, &["--shard", "slurm"]);
    let out = array_task(&other_seed, 2, 1, 2).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("master_seed differs"));
    let out = array_task(&again, 1, 1, 2).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("shard differs (found 2/2, expected 1/2)"),
        "{stderr}"
    );
}

#[test]
fn shard_slurm_outside_a_contiguous_array_names_the_variable() {
    let dir = scratch("no-array");
    let args = sweep_args("1", &dir, &["--shard", "slurm"]);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rpas"));
    cmd.args(&args);
    for var in SLURM_VARS {
        cmd.env_remove(var);
    }
    let out = cmd.output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("shard = slurm: SLURM_ARRAY_TASK_ID is not set"),
        "{stderr}"
    );
    // --array=0-6:2
    let out = array_task(&args, 2, 0, 3)
        .env("SLURM_ARRAY_TASK_MAX", "6")
        .env("SLURM_ARRAY_TASK_STEP", "2")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("SLURM_ARRAY_TASK_STEP = 2"), "{stderr}");
    assert!(stderr.contains("contiguous"), "{stderr}");
    assert!(!dir.exists(), "nothing written");
    assert_bad(
        &[
            "sweep",
            "--runner",
            "synthetic",
            "--shard",
            "slurm/4",
            "--out",
            dir.to_str().unwrap(),
        ],
        "K/M with integers 1 <= K <= M (or slurm)",
    );
}

#[test]
fn status_reports_done_total_rate_and_the_incomplete_shards() {
    let root = scratch("status");
    // Shards 1/3 and 2/3 of 60 chunks (20 each); shard 2 loses 5 chunks;
    // shard 3 never started.
    for k in 1..=2 {
        let shard = format!("{k}/3");
        let dir = root.join(format!("shard-{k}"));
        run_ok(Command::new(env!("CARGO_BIN_EXE_rpas")).args(sweep_args(
            "14",
            &dir,
            &["--shard", &shard, "--quiet"],
        )));
    }
    let chunks = root.join("shard-2").join(CHUNKS_DIR);
    let mut names: Vec<_> = std::fs::read_dir(&chunks)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    names.sort();
    for path in names.iter().rev().take(5) {
        std::fs::remove_file(path).unwrap();
    }
    let v = json(&["status", root.to_str().unwrap(), "--json"]);
    let sweeps = v["sweeps"].as_array().unwrap();
    assert_eq!(sweeps.len(), 1);
    let s = &sweeps[0];
    assert_eq!(s["samples"], 3000);
    assert_eq!(s["shard_count"], 3);
    assert_eq!(s["samples_done"], 1000 + 750);
    assert_eq!(s["complete"], false);
    assert_eq!(s["incomplete"], serde_json::json!(["2/3", "3/3"]));
    assert_eq!(s["missing"], serde_json::json!(["3/3"]));
    assert!(s["eta_s"].is_null(), "no ETA with a shard not started");
    let shards = s["shards"].as_array().unwrap();
    assert_eq!(shards[0]["shard"], "1/3");
    assert_eq!(shards[0]["complete"], true);
    assert_eq!(shards[1]["samples_done"], 750);
    assert_eq!(shards[1]["samples_total"], 1000);
    assert_eq!(shards[1]["chunks_done"], 15);
    assert!(shards[1]["samples_per_s"].as_f64().unwrap() > 0.0);
    assert!(shards[1]["eta_s"].as_f64().unwrap() > 0.0);

    let out = rpas(&["status", root.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("1750/3000 samples (58.3 %)"), "{text}");
    assert!(text.contains("incomplete: 2/3, 3/3"), "{text}");
    assert!(
        text.contains("(no directory: not started, or not given)"),
        "{text}"
    );

    // A directory without a sweep is bad input; one that does not exist a
    // failure of the file system.
    let empty = scratch("status-empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_bad(&["status", empty.to_str().unwrap()], "holds no sweep");
    let out = rpas(&["status", scratch("status-none").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn compare_exits_3_and_names_the_first_differing_row() {
    let a = scratch("cmp-a");
    let b = scratch("cmp-b");
    for (seed, dir) in [("15", &a), ("16", &b)] {
        run_ok(Command::new(env!("CARGO_BIN_EXE_rpas")).args(sweep_args(seed, dir, &["--quiet"])));
    }
    let out = rpas(&["compare", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("differ: row 0 "), "{stdout}");
    assert!(
        stdout.contains("settings differ: master_seed = 15 (left) vs 16 (right)"),
        "{stdout}"
    );
    // An incomplete sweep cannot be compared: bad input naming the chunk.
    let shard = scratch("cmp-shard");
    run_ok(Command::new(env!("CARGO_BIN_EXE_rpas")).args(sweep_args(
        "15",
        &shard,
        &["--shard", "1/2", "--quiet"],
    )));
    assert_bad(
        &["compare", a.to_str().unwrap(), shard.to_str().unwrap()],
        "chunk 1 is missing",
    );
}
