//! The advisory lock of a sweep directory: one process at a time sweeps,
//! resumes or merges into it.
//!
//! [`SweepLock::acquire`] takes an exclusive advisory lock
//! ([`std::fs::File::try_lock`]) on `DIR/.lock` and writes who holds it
//! (process id, host name, start time) into the file; a second process is
//! refused with [`SweepError::Locked`] naming the holder. The lock is
//! released when the [`SweepLock`] is dropped, and by the operating system
//! when the holder exits or is killed, so a killed sweep leaves no stale
//! lock (the file stays, with its last holder's name, and is reused). On a
//! file system without locks (`flock` unsupported) the directory is used
//! unlocked, as before the lock existed.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::SweepError;

/// The lock file's name inside a sweep directory.
pub const LOCK_FILE: &str = ".lock";

/// Who holds a sweep directory's lock, as its lock file records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LockHolder {
    /// The holder's process id.
    pub pid: u32,
    /// The holder's host name.
    pub host: String,
    /// Unix time (s) at which it took the lock.
    pub started_unix_s: f64,
}

impl LockHolder {
    /// This process, now.
    fn this_process() -> Self {
        Self {
            pid: std::process::id(),
            host: host_name(),
            started_unix_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0.0, |d| d.as_secs_f64()),
        }
    }
}

impl std::fmt::Display for LockHolder {
    /// `pid 1234 on host node17, started 2026-05-01 12:34:56 UTC`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "pid {} on host {}, started {}",
            self.pid,
            self.host,
            utc_text(self.started_unix_s)
        )
    }
}

/// An exclusive advisory lock on a sweep directory, held until dropped.
#[derive(Debug)]
pub struct SweepLock {
    /// The open lock file (closing it releases the lock).
    file: File,
    /// Its path.
    path: PathBuf,
    /// Whether the file system granted the lock (`false` where it has no
    /// locks).
    held: bool,
}

impl SweepLock {
    /// Creates `dir` if needed and locks `dir/.lock` for this process,
    /// recording the holder ([`LockHolder`]) in the file.
    ///
    /// # Errors
    /// [`SweepError::Locked`] naming the holder when another process (or
    /// another [`SweepLock`] of this one) holds the lock;
    /// [`SweepError::Io`] naming the directory or the lock file.
    pub fn acquire(dir: &Path) -> Result<Self, SweepError> {
        std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(SweepError::io(&path))?;
        let held = match file.try_lock() {
            Ok(()) => true,
            Err(TryLockError::WouldBlock) => {
                let holder = std::fs::read_to_string(&path)
                    .ok()
                    .and_then(|text| serde_json::from_str::<LockHolder>(&text).ok());
                return Err(SweepError::Locked {
                    dir: dir.to_path_buf(),
                    lock_file: path,
                    holder,
                });
            }
            // No locks on this file system: go on unlocked.
            Err(TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => false,
            Err(TryLockError::Error(e)) => return Err(SweepError::io(&path)(e)),
        };
        let holder = serde_json::to_string(&LockHolder::this_process()).map_err(|source| {
            SweepError::Json {
                path: path.clone(),
                source,
            }
        })?;
        file.set_len(0).map_err(SweepError::io(&path))?;
        file.rewind().map_err(SweepError::io(&path))?;
        file.write_all(holder.as_bytes())
            .map_err(SweepError::io(&path))?;
        Ok(Self { file, path, held })
    }

    /// The lock file.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the lock is held (`false` on a file system without locks,
    /// where the directory is used unlocked).
    #[must_use]
    pub fn is_held(&self) -> bool {
        self.held
    }
}

impl Drop for SweepLock {
    fn drop(&mut self) {
        if self.held {
            // Closing the file releases the lock as well.
            let _ = self.file.unlock();
        }
    }
}

/// The host name (`/proc/sys/kernel/hostname`, `/etc/hostname`, `HOSTNAME`
/// or `COMPUTERNAME`), `unknown` if none can be read.
fn host_name() -> String {
    let from_file = |p: &str| std::fs::read_to_string(p).ok();
    let from_env = |v: &str| std::env::var(v).ok();
    [
        from_file("/proc/sys/kernel/hostname"),
        from_file("/etc/hostname"),
        from_env("HOSTNAME"),
        from_env("COMPUTERNAME"),
    ]
    .into_iter()
    .flatten()
    .map(|h| h.trim().to_string())
    .find(|h| !h.is_empty())
    .unwrap_or_else(|| "unknown".to_string())
}

/// A Unix time (s) as `YYYY-MM-DD hh:mm:ss UTC`.
fn utc_text(unix_s: f64) -> String {
    #[allow(
        clippy::cast_possible_truncation,
        reason = "whole seconds of a time since 1970, saturating"
    )]
    let secs = unix_s.max(0.0).floor() as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Days since 1970-01-01 to the civil date (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rem / 3_600,
        rem % 3_600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_text_reads_known_dates() {
        assert_eq!(utc_text(0.0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_text(951_782_400.5), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc_text(1_777_638_896.0), "2026-05-01 12:34:56 UTC");
    }

    #[test]
    fn a_second_lock_is_refused_naming_the_holder_until_the_first_is_dropped() {
        let dir = std::env::temp_dir().join(format!("rpas-lock-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let first = SweepLock::acquire(&dir).unwrap();
        assert!(first.is_held());
        let err = SweepLock::acquire(&dir).unwrap_err();
        let SweepError::Locked {
            holder: Some(holder),
            ..
        } = &err
        else {
            panic!("{err}");
        };
        assert_eq!(holder.pid, std::process::id());
        let text = err.to_string();
        assert!(
            text.contains(&format!("pid {} on host ", std::process::id())),
            "{text}"
        );
        drop(first);
        let again = SweepLock::acquire(&dir).unwrap();
        assert!(again.is_held());
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
