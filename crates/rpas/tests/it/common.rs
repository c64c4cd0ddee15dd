//! Helpers shared by the end-to-end tests of the `rpas` binary.

use std::process::{Command, Output};

/// Runs `rpas` with `args`.
pub(crate) fn rpas(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rpas"))
        .args(args)
        .output()
        .expect("the rpas binary runs")
}

/// Runs `rpas` with `args`, asserts success and parses stdout as one JSON
/// object.
pub(crate) fn json(args: &[&str]) -> serde_json::Value {
    let out = rpas(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// Asserts that `rpas args` exits with code 2 and that stderr mentions
/// `needle` (the flag or field at fault).
pub(crate) fn assert_bad(args: &[&str], needle: &str) {
    let out = rpas(args);
    assert_eq!(out.status.code(), Some(2), "args {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "stderr for {args:?} lacks {needle:?}: {err}"
    );
}

/// A fresh, empty path for one test's files: `TMP/{prefix}{pid}-{name}`,
/// removed first if an earlier run left it (each module its own prefix, so
/// that the modules of the one test binary never share a directory).
pub(crate) fn scratch(prefix: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("{prefix}{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
