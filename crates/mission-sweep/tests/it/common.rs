//! Helpers shared by the modules of the integration tests.

/// A fresh, empty path for one test's files: `TMP/{prefix}{pid}-{name}`,
/// removed first if an earlier run left it (each module its own prefix, so
/// that the modules of the one test binary never share a directory).
pub(crate) fn scratch(prefix: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("{prefix}{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
