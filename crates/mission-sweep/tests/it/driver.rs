//! The sweep driver's reproducibility contract: rows are bit-identical for
//! any thread count, any shard split and after a resume; merge refuses
//! shards of another sweep, missing or duplicated shards; chunks are written
//! atomically. The runner is the synthetic test double.

use std::path::{Path, PathBuf};

use mission_sweep::{
    CHUNKS_DIR, Design, GridDesign, NoProgress, SampleRow, Shard, SweepError, SweepSettings,
    SyntheticRunnerFactory, chunk_file_name, merge_shards, read_sweep, read_sweep_partial,
    run_sweep,
};

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-test-", name)
}

fn settings(threads: usize) -> SweepSettings {
    SweepSettings {
        samples: 2_345,
        master_seed: 42,
        chunk_size: 100,
        threads,
        ..SweepSettings::default()
    }
}

fn bits(rows: &[SampleRow]) -> Vec<(u64, u64, u64, bool, Option<u64>, u64)> {
    rows.iter()
        .map(|r| {
            (
                r.spec.index,
                r.spec.p_a.to_bits(),
                r.spec.eps_s.to_bits(),
                r.result.success,
                r.result.completion_time_s.map(f64::to_bits),
                r.result.link_off_fraction.to_bits(),
            )
        })
        .collect()
}

fn sweep(dir: &Path, s: &SweepSettings) -> Vec<SampleRow> {
    run_sweep(
        dir,
        s,
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap();
    read_sweep(dir).unwrap().1
}

#[test]
fn rows_are_bit_identical_for_any_thread_count() {
    let one = sweep(&scratch("t1"), &settings(1));
    let two = sweep(&scratch("t2"), &settings(2));
    let three = sweep(&scratch("t3"), &settings(3));
    assert_eq!(one.len(), 2_345);
    assert!(
        one.iter()
            .enumerate()
            .all(|(i, r)| r.spec.index == i as u64)
    );
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(bits(&one), bits(&three));
    // The outcomes are not all equal: the comparison could fail.
    let successes = one.iter().filter(|r| r.result.success).count();
    assert!(successes > 100 && successes < 2_300, "{successes}");
    // A different seed gives different rows.
    let other = sweep(
        &scratch("t4"),
        &SweepSettings {
            master_seed: 43,
            ..settings(2)
        },
    );
    assert_ne!(bits(&one), bits(&other));
}

#[test]
fn shards_merge_into_the_full_sweep() {
    let full = sweep(&scratch("full"), &settings(2));
    let dirs: Vec<PathBuf> = (0..3).map(|k| scratch(&format!("shard{k}"))).collect();
    for (k, dir) in dirs.iter().enumerate() {
        let s = SweepSettings {
            shard: Shard {
                index: u32::try_from(k).unwrap(),
                count: 3,
            },
            ..settings(1)
        };
        let out = run_sweep(
            dir,
            &s,
            &SyntheticRunnerFactory::default(),
            "test",
            false,
            &NoProgress,
        )
        .unwrap();
        assert!(out.complete);
        // A shard alone is not a complete sweep.
        assert!(matches!(
            read_sweep(dir),
            Err(SweepError::MissingChunk { .. })
        ));
    }
    // Missing shard.
    let err = merge_shards(&dirs[..2], &scratch("merged-missing")).unwrap_err();
    assert!(
        matches!(err, SweepError::MissingShard { shard: 3, count: 3 }),
        "{err}"
    );
    // Duplicated shard.
    let dup = vec![dirs[0].clone(), dirs[1].clone(), dirs[1].clone()];
    let err = merge_shards(&dup, &scratch("merged-dup")).unwrap_err();
    assert!(
        matches!(err, SweepError::DuplicateShard { shard: 2, .. }),
        "{err}"
    );
    // Shard of another sweep.
    let foreign = scratch("foreign");
    let s = SweepSettings {
        master_seed: 7,
        shard: Shard { index: 2, count: 3 },
        ..settings(1)
    };
    run_sweep(
        &foreign,
        &s,
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap();
    let mixed = vec![dirs[0].clone(), dirs[1].clone(), foreign];
    let err = merge_shards(&mixed, &scratch("merged-foreign")).unwrap_err();
    match err {
        SweepError::Mismatch { field, .. } => assert_eq!(field, "master_seed"),
        e => panic!("unexpected {e}"),
    }
    // The right shards, in any order.
    let merged_dir = scratch("merged");
    let order = vec![dirs[2].clone(), dirs[0].clone(), dirs[1].clone()];
    let m = merge_shards(&order, &merged_dir).unwrap();
    assert!(m.complete);
    assert_eq!(bits(&read_sweep(&merged_dir).unwrap().1), bits(&full));
}

#[test]
fn resume_runs_only_the_missing_chunks_and_gives_the_same_rows() {
    let reference = sweep(&scratch("ref"), &settings(2));
    let dir = scratch("resume");
    let s = settings(2);
    run_sweep(
        &dir,
        &s,
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap();
    // Simulate an interruption: chunks 3 and 17 never finished, and one
    // was caught mid-write (a temporary file).
    let chunks = dir.join(CHUNKS_DIR);
    std::fs::remove_file(chunks.join(chunk_file_name(3))).unwrap();
    std::fs::remove_file(chunks.join(chunk_file_name(17))).unwrap();
    std::fs::write(
        chunks.join(format!(".{}.tmp", chunk_file_name(17))),
        b"partial",
    )
    .unwrap();
    let (_, _, missing) = read_sweep_partial(&dir).unwrap();
    assert_eq!(missing, vec![3, 17]);
    // Without --resume the directory is refused.
    let err = run_sweep(
        &dir,
        &s,
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap_err();
    assert!(matches!(err, SweepError::AlreadyExists { .. }), "{err}");
    let out = run_sweep(
        &dir,
        &settings(3),
        &SyntheticRunnerFactory::default(),
        "test",
        true,
        &NoProgress,
    )
    .unwrap();
    assert_eq!(out.chunks_written, 2);
    assert_eq!(out.chunks_found, 22);
    assert_eq!(out.samples_run, 200);
    assert!(out.complete);
    let (manifest, rows) = read_sweep(&dir).unwrap();
    assert_eq!(bits(&rows), bits(&reference));
    assert_eq!(manifest.timing.sessions, 2);
    // The stale temporary file is gone.
    assert!(
        !chunks
            .join(format!(".{}.tmp", chunk_file_name(17)))
            .exists()
    );
}

#[test]
fn resume_with_other_settings_names_the_setting() {
    let dir = scratch("mismatch");
    run_sweep(
        &dir,
        &settings(1),
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap();
    let other = SweepSettings {
        chunk_size: 50,
        ..settings(1)
    };
    match run_sweep(
        &dir,
        &other,
        &SyntheticRunnerFactory::default(),
        "test",
        true,
        &NoProgress,
    ) {
        Err(SweepError::Mismatch {
            field,
            found,
            expected,
            ..
        }) => {
            assert_eq!(field, "chunk_size");
            assert_eq!((found.as_str(), expected.as_str()), ("100", "50"));
        }
        r => panic!("unexpected {r:?}"),
    }
    let runner = SyntheticRunnerFactory {
        eps_half_s: 0.05,
        ..SyntheticRunnerFactory::default()
    };
    match run_sweep(&dir, &settings(1), &runner, "test", true, &NoProgress) {
        Err(SweepError::Mismatch { field, .. }) => assert_eq!(field, "runner.eps_half_s"),
        r => panic!("unexpected {r:?}"),
    }
}

#[test]
fn a_chunk_file_from_another_sweep_is_refused() {
    let a = scratch("chunk-a");
    let b = scratch("chunk-b");
    run_sweep(
        &a,
        &settings(1),
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap();
    let s = SweepSettings {
        master_seed: 1,
        ..settings(1)
    };
    run_sweep(
        &b,
        &s,
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap();
    let name = chunk_file_name(5);
    std::fs::copy(
        b.join(CHUNKS_DIR).join(&name),
        a.join(CHUNKS_DIR).join(&name),
    )
    .unwrap();
    assert!(matches!(read_sweep(&a), Err(SweepError::BadChunk { .. })));
    let err = run_sweep(
        &a,
        &settings(1),
        &SyntheticRunnerFactory::default(),
        "test",
        true,
        &NoProgress,
    )
    .unwrap_err();
    assert!(matches!(err, SweepError::BadChunk { .. }), "{err}");
}

#[test]
fn chunk_writes_leave_no_temporary_files_and_cover_every_sample() {
    let dir = scratch("atomic");
    sweep(&dir, &settings(2));
    let names: Vec<String> = std::fs::read_dir(dir.join(CHUNKS_DIR))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 24);
    assert!(
        names
            .iter()
            .all(|n| n.starts_with("chunk-") && n.ends_with(".parquet")),
        "{names:?}"
    );
    assert!(!dir.join(".manifest.json.tmp").exists());
}

#[test]
fn grid_design_covers_every_cell_replicates_times() {
    let design = Design::Grid(GridDesign {
        pa_values: vec![0.5, 0.7, 0.9, 1.0],
        eps_values_s: vec![0.0, 0.05, 0.1],
        replicates: 10,
    });
    let s = SweepSettings {
        design,
        samples: 120,
        chunk_size: 16,
        ..SweepSettings::default()
    };
    let rows = sweep(&scratch("grid"), &s);
    for pa in [0.5, 0.7, 0.9, 1.0] {
        for eps in [0.0, 0.05, 0.1] {
            let n = rows
                .iter()
                .filter(|r| {
                    r.spec.p_a.to_bits() == f64::to_bits(pa)
                        && r.spec.eps_s.to_bits() == f64::to_bits(eps)
                })
                .count();
            assert_eq!(n, 10, "cell ({pa}, {eps})");
        }
    }
    // The sample count must match the grid.
    let bad = SweepSettings { samples: 100, ..s };
    assert!(matches!(
        bad.validate(),
        Err(SweepError::OutOfRange {
            field: "samples",
            ..
        })
    ));
}

/// Asks the sweep to stop once `after` samples have run.
struct StopAfter {
    after: u64,
    seen: std::sync::atomic::AtomicU64,
}

impl mission_sweep::Progress for StopAfter {
    fn advance(&self, samples: u64) {
        self.seen
            .fetch_add(samples, std::sync::atomic::Ordering::SeqCst);
    }
    fn cancelled(&self) -> bool {
        self.seen.load(std::sync::atomic::Ordering::SeqCst) >= self.after
    }
}

#[test]
fn an_interrupted_sweep_keeps_its_chunks_and_a_resume_completes_it() {
    let s = settings(2);
    let whole = sweep(&scratch("whole-for-interrupt"), &s);
    let dir = scratch("interrupted");
    let stop = StopAfter {
        after: 450,
        seen: std::sync::atomic::AtomicU64::new(0),
    };
    let factory = SyntheticRunnerFactory::default();
    let e = run_sweep(&dir, &s, &factory, "test", false, &stop).unwrap_err();
    assert!(matches!(e, SweepError::Interrupted), "{e}");
    let (manifest, rows, missing) = read_sweep_partial(&dir).unwrap();
    assert!(!manifest.complete);
    assert!(!missing.is_empty() && rows.len() < whole.len());
    assert_eq!(rows.len() % 100, 0, "only whole chunks are kept");
    let out = run_sweep(&dir, &s, &factory, "test", true, &NoProgress).unwrap();
    assert!(out.complete);
    assert_eq!(bits(&read_sweep(&dir).unwrap().1), bits(&whole));
}
