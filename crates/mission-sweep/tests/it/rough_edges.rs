//! Regression tests of issue 22, part 3 (rough edges of sweep directories):
//! a resume with nothing left to run is not a session; a sweep directory is
//! locked while a sweep, a resume or a merge writes it, and the error names
//! the holder; merge into an existing sweep suggests nothing merge lacks.
//! The runner is the synthetic test double.

use std::path::{Path, PathBuf};

use mission_sweep::{
    CHUNKS_DIR, LOCK_FILE, Manifest, NoProgress, Shard, SweepError, SweepLock, SweepSettings,
    SyntheticRunnerFactory, chunk_file_name, merge_shards, run_sweep, sweep_status,
};

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-rough-", name)
}

/// 300 samples in chunks of 100.
fn settings() -> SweepSettings {
    SweepSettings {
        samples: 300,
        master_seed: 3,
        chunk_size: 100,
        threads: 1,
        ..SweepSettings::default()
    }
}

fn sweep(dir: &Path, s: &SweepSettings, resume: bool) -> Result<u64, SweepError> {
    run_sweep(
        dir,
        s,
        &SyntheticRunnerFactory::default(),
        "test",
        resume,
        &NoProgress,
    )
    .map(|o| o.samples_run)
}

fn sessions(dir: &Path) -> u32 {
    let from_manifest = Manifest::read(dir).unwrap().timing.sessions;
    let status = sweep_status(&[dir.to_path_buf()]).unwrap();
    assert_eq!(status[0].shards[0].sessions, from_manifest);
    from_manifest
}

#[test]
fn resuming_a_complete_sweep_counts_no_session() {
    let dir = scratch("noop-resume");
    assert_eq!(sweep(&dir, &settings(), false).unwrap(), 300);
    assert_eq!(sessions(&dir), 1);
    for _ in 0..2 {
        assert_eq!(sweep(&dir, &settings(), true).unwrap(), 0);
        assert_eq!(sessions(&dir), 1);
    }
    assert!(Manifest::read(&dir).unwrap().complete);
    // A resume that runs something is still one.
    std::fs::remove_file(dir.join(CHUNKS_DIR).join(chunk_file_name(1))).unwrap();
    assert_eq!(sweep(&dir, &settings(), true).unwrap(), 100);
    assert_eq!(sessions(&dir), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_locked_sweep_directory_is_refused_naming_the_holder_until_released() {
    let dir = scratch("locked");
    let lock = SweepLock::acquire(&dir).unwrap();
    assert_eq!(lock.path(), dir.join(LOCK_FILE));
    let err = sweep(&dir, &settings(), false).unwrap_err();
    assert!(matches!(err, SweepError::Locked { .. }), "{err}");
    let text = err.to_string();
    let holder = format!("pid {} on host ", std::process::id());
    assert!(text.contains(&holder), "{text}");
    assert!(text.contains(" UTC"), "{text}");
    // Nothing was written under the lock.
    assert!(!dir.join("manifest.json").exists());
    drop(lock);
    // Released: the sweep runs, and releases it in turn.
    assert_eq!(sweep(&dir, &settings(), false).unwrap(), 300);
    assert_eq!(sweep(&dir, &settings(), true).unwrap(), 0);
    let again = SweepLock::acquire(&dir).unwrap();
    drop(again);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_merge_into_a_locked_directory_is_refused_and_one_into_a_sweep_suggests_no_resume() {
    let shards: Vec<PathBuf> = (0..2)
        .map(|k| {
            let dir = scratch(&format!("merge-shard-{k}"));
            let s = SweepSettings {
                shard: Shard { index: k, count: 2 },
                ..settings()
            };
            sweep(&dir, &s, false).unwrap();
            dir
        })
        .collect();
    let out = scratch("merge-out");
    let lock = SweepLock::acquire(&out).unwrap();
    let err = merge_shards(&shards, &out).unwrap_err();
    assert!(
        err.to_string()
            .contains(&format!("pid {} on host ", std::process::id())),
        "{err}"
    );
    drop(lock);
    merge_shards(&shards, &out).unwrap();
    let err = merge_shards(&shards, &out).unwrap_err();
    assert!(matches!(err, SweepError::AlreadyExists { .. }), "{err}");
    let text = err.to_string();
    assert!(!text.contains("--resume"), "{text}");
    assert!(text.contains("choose another --out"), "{text}");
    // A sweep's own refusal still suggests its --resume.
    let err = sweep(&shards[0], &settings(), false).unwrap_err();
    assert!(err.to_string().contains("pass --resume"), "{err}");
    for dir in shards.iter().chain([&out]) {
        std::fs::remove_dir_all(dir).unwrap();
    }
}
