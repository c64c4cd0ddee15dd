//! Regression tests of issue 22, part 3 (rough edges of the program): a
//! closed pipe ends a command quietly; one message is printed once; `rpas
//! merge` suggests nothing it lacks; a no-op resume is no session; a sweep
//! directory in use is refused naming its holder; `rpas report` checks its
//! flags before it sweeps; an open bound is written as one. The runner is
//! the synthetic test double.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use crate::common::rpas;
use mission_sweep::SweepLock;

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-rough-cli-", name)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn ok(args: &[&str]) -> Output {
    let out = rpas(args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    out
}

/// A small synthetic sweep (4 chunks) into `dir`, with `extra` flags.
fn sweep_args<'a>(dir: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        "--runner",
        "synthetic",
        "--samples",
        "200",
        "--chunk-size",
        "50",
        "--threads",
        "1",
        "--out",
        dir,
    ];
    args.extend_from_slice(extra);
    args
}

/// Runs `rpas args` with stdout (`stdout_closed`) and/or stderr writing
/// into a pipe whose reader is already gone, as `rpas ... | head -1` does
/// once `head` has exited. Returns the output (stderr captured unless it
/// is the closed one).
fn with_closed_pipe(args: &[&str], stdout_closed: bool) -> Output {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rpas"));
    cmd.args(args);
    if stdout_closed {
        cmd.stdout(writer).stderr(Stdio::piped());
    } else {
        cmd.stdout(Stdio::null()).stderr(writer);
    }
    cmd.output().expect("the rpas binary runs")
}

#[test]
fn a_closed_pipe_ends_every_printing_command_quietly() {
    let dir = scratch("pipe");
    let d = dir.to_str().unwrap();
    // The sweep's summary goes to stderr: a closed one does not undo it.
    let out = with_closed_pipe(&sweep_args(d, &[]), false);
    assert_eq!(out.status.code(), Some(0), "sweep, stderr closed");
    assert!(dir.join("manifest.json").is_file());
    let stdout_commands: [&[&str]; 8] = [
        &["missions"],
        &["missions", "--json"],
        &["missions", "--toml", "paper-s1"],
        &["lqr", "--json"],
        &["trim"],
        &["rcp", "--availability", "0.9", "--latency", "0.1"],
        &["status", d],
        &["compare", d, d],
    ];
    for args in stdout_commands {
        let out = with_closed_pipe(args, true);
        let err = stderr(&out);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?} printed {err:?}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
    // `rpas envelope` reports on stderr.
    let out = with_closed_pipe(&["envelope", d, "--no-figures"], false);
    assert_eq!(out.status.code(), Some(0), "envelope, stderr closed");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_undetectable_lqr_design_says_so_once() {
    let out = rpas(&["lqr", "--q-long", "0,0,0"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.matches("is not detectable").count(), 1, "{err}");
    assert!(
        err.starts_with(
            "error: LQR design failed: longitudinal LQR design failed: (A, Q) is not detectable"
        ),
        "{err}"
    );
}

#[test]
fn merge_into_an_existing_sweep_suggests_only_what_merge_accepts() {
    let shard = scratch("merge-shard");
    let merged = scratch("merge-out");
    let (s, m) = (shard.to_str().unwrap(), merged.to_str().unwrap());
    ok(&sweep_args(s, &["--quiet"]));
    ok(&["merge", "--out", m, s]);
    let out = rpas(&["merge", "--out", m, s]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("already holds a sweep"), "{err}");
    assert!(!err.contains("--resume"), "{err}");
    assert!(
        err.contains("choose another --out, or remove the directory first"),
        "{err}"
    );
    for dir in [&shard, &merged] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// The sessions of the sweep in `dir`, as `rpas status --json` reports them.
fn sessions(dir: &Path) -> u64 {
    let v = crate::common::json(&["status", "--json", dir.to_str().unwrap()]);
    v["sweeps"][0]["shards"][0]["sessions"].as_u64().unwrap()
}

#[test]
fn resuming_a_complete_sweep_is_not_a_session() {
    let dir = scratch("sessions");
    let d = dir.to_str().unwrap();
    ok(&sweep_args(d, &["--quiet"]));
    assert_eq!(sessions(&dir), 1);
    for _ in 0..2 {
        let out = ok(&sweep_args(d, &["--resume"]));
        assert!(stderr(&out).contains(": 0 samples run"), "{}", stderr(&out));
        assert_eq!(sessions(&dir), 1);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sweep_directory_in_use_is_refused_naming_its_holder() {
    let dir = scratch("locked");
    let d = dir.to_str().unwrap();
    let lock = SweepLock::acquire(&dir).unwrap();
    let out = rpas(&sweep_args(d, &["--quiet"]));
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains(&format!(
            "is in use by another process: pid {} on host ",
            std::process::id()
        )),
        "{err}"
    );
    assert!(err.contains(" UTC"), "{err}");
    assert!(!dir.join("manifest.json").exists());
    drop(lock);
    // Released by the test, then by each sweep as it ends.
    ok(&sweep_args(d, &["--quiet"]));
    ok(&sweep_args(d, &["--quiet", "--resume"]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn report_checks_every_flag_before_it_sweeps() {
    let dir = scratch("report-flags");
    let d = dir.to_str().unwrap();
    let base = [
        "report",
        "--runner",
        "synthetic",
        "--samples",
        "200",
        "--quiet",
        "--out",
        d,
    ];
    for (flag, value, needle) in [
        ("--levels", "1.5", "levels = [1.5] is out of range"),
        ("--resolutions", "0", "resolutions = [0] is out of range"),
        (
            "--latency-scan-max-s",
            "20",
            "--latency-scan-max-s must be in (0, 10]",
        ),
        (
            "--latency-scan-step-s",
            "5",
            "--latency-scan-step-s must be in [1e-4, 1]",
        ),
    ] {
        let mut args = base.to_vec();
        args.extend([flag, value]);
        let out = rpas(&args);
        assert_eq!(out.status.code(), Some(2), "{flag}");
        let err = stderr(&out);
        assert!(err.contains(needle), "{flag}: {err}");
        assert!(
            !dir.exists(),
            "{flag}: {d} was written before the flag was refused"
        );
    }
    // `rpas envelope` checks its flags before it reads the sweep.
    let out = rpas(&["envelope", d, "--levels", "1.5"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("levels = [1.5]"), "{}", stderr(&out));
    // `rpas fly` checks its outputs before it reads a sweep or flies.
    let out = rpas(&["fly", "--from-sweep", d, "--plot", "flight.jpg"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--plot must name a .png or .svg file"));
}

#[test]
fn an_open_lower_bound_is_written_as_open() {
    let out = rpas(&["margins", "--vt", "-5"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("vt_ftps = -5 is outside the allowed range (0, 5000]"),
        "{err}"
    );
    assert!(!err.contains("e-308"), "{err}");
    // Once, too.
    assert_eq!(err.matches("vt_ftps").count(), 1, "{err}");
}
