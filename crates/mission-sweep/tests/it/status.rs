//! A sweep's progress read from its files (`sweep_status`: samples done per
//! shard, the incomplete and missing shards, the rate from the file times,
//! the ETA) and the row-for-row comparison of two sweeps
//! (`compare_sweeps`). The runner is the synthetic test double.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use approx::assert_relative_eq;
use mission_sweep::{
    CHUNKS_DIR, MANIFEST_FILE, NoProgress, Shard, SweepError, SweepSettings,
    SyntheticRunnerFactory, chunk_file_name, compare_sweeps, merge_shards, run_sweep, sweep_status,
};

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-status-", name)
}

/// 1,000 samples in chunks of 100 (10 chunks); shard `k` of `m` (0-based).
fn settings(seed: u64, k: u32, m: u32) -> SweepSettings {
    SweepSettings {
        samples: 1_000,
        master_seed: seed,
        chunk_size: 100,
        threads: 1,
        shard: Shard { index: k, count: m },
        ..SweepSettings::default()
    }
}

fn sweep(dir: &Path, s: &SweepSettings) {
    run_sweep(
        dir,
        s,
        &SyntheticRunnerFactory::default(),
        "test",
        false,
        &NoProgress,
    )
    .unwrap();
}

fn set_mtime(path: &Path, t: SystemTime) {
    File::options()
        .write(true)
        .open(path)
        .unwrap()
        .set_modified(t)
        .unwrap();
}

#[test]
fn status_lists_shards_done_incomplete_and_missing() {
    let root = scratch("array");
    // Shards 1/3 (chunks 0, 3, 6, 9: 400 samples) and 2/3 (chunks 1, 4, 7:
    // 300 samples) run; 3/3 never started. Chunk 4 of shard 2 is lost.
    for k in 0..2 {
        sweep(&root.join(format!("shard-{}", k + 1)), &settings(5, k, 3));
    }
    std::fs::remove_file(
        root.join("shard-2")
            .join(CHUNKS_DIR)
            .join(chunk_file_name(4)),
    )
    .unwrap();

    let groups = sweep_status(std::slice::from_ref(&root)).unwrap();
    assert_eq!(groups.len(), 1);
    let g = &groups[0];
    assert_eq!((g.samples, g.shard_count), (1_000, 3));
    assert_eq!(g.shards.len(), 2);
    let (one, two) = (&g.shards[0], &g.shards[1]);
    assert_eq!(one.shard, Shard { index: 0, count: 3 });
    assert_eq!((one.samples_done, one.samples_total), (400, 400));
    assert_eq!((one.chunks_done, one.chunks_total), (4, 4));
    assert!(one.complete());
    assert_eq!(one.eta_s(), Some(0.0));
    assert_eq!((two.samples_done, two.samples_total), (200, 300));
    assert!(!two.complete());
    assert_eq!(g.samples_done(), 600);
    assert!(!g.complete());
    assert_eq!(
        g.incomplete(),
        vec![Shard { index: 1, count: 3 }, Shard { index: 2, count: 3 }]
    );
    assert_eq!(g.missing, vec![Shard { index: 2, count: 3 }]);
    // With a shard missing (not started) there is no ETA.
    assert_eq!(g.eta_s(), None);
    // Shard 2's session closed: its rate is the manifest's, and its ETA the
    // 100 samples left at that rate.
    let rate = two.samples_per_s.unwrap();
    assert!(rate > 0.0);
    assert_relative_eq!(two.eta_s().unwrap(), 100.0 / rate, max_relative = 1e-12);
    assert_eq!(g.samples_per_s(), Some(rate));

    // Directories can also be given one by one.
    let dirs = [root.join("shard-2"), root.join("shard-1")];
    let same = sweep_status(&dirs).unwrap();
    assert_eq!(same[0].shards, g.shards);
}

#[test]
fn a_running_sessions_rate_comes_from_the_file_times() {
    let dir = scratch("running");
    sweep(&dir, &settings(5, 0, 1));
    // As if the session opened at t0 (the manifest's write) and wrote the
    // chunks 0..=3 by t0 + 20 s: 400 samples in 20 s; chunks 4..10 missing.
    let t0 = SystemTime::UNIX_EPOCH + Duration::from_secs(1_800_000_000);
    set_mtime(&dir.join(MANIFEST_FILE), t0);
    for c in 0..10u64 {
        let path = dir.join(CHUNKS_DIR).join(chunk_file_name(c));
        if c < 4 {
            set_mtime(&path, t0 + Duration::from_secs(5 * (c + 1)));
        } else {
            std::fs::remove_file(path).unwrap();
        }
    }
    let g = &sweep_status(std::slice::from_ref(&dir)).unwrap()[0];
    let s = &g.shards[0];
    assert_eq!((s.samples_done, s.samples_total), (400, 1_000));
    assert_relative_eq!(s.samples_per_s.unwrap(), 20.0, max_relative = 1e-12);
    assert_relative_eq!(s.eta_s().unwrap(), 30.0, max_relative = 1e-12);
    assert_relative_eq!(g.eta_s().unwrap(), 30.0, max_relative = 1e-12);
    assert_relative_eq!(s.last_write_unix_s, 1_800_000_020.0, max_relative = 1e-15);
    assert!(g.missing.is_empty());
    assert_eq!(g.incomplete(), vec![Shard::default()]);
}

#[test]
fn a_merged_sweep_beside_its_shards_is_its_own_group() {
    let root = scratch("merged");
    let shards: Vec<PathBuf> = (0..2)
        .map(|k| {
            let d = root.join(format!("shard-{k}"));
            sweep(&d, &settings(6, k, 2));
            d
        })
        .collect();
    merge_shards(&shards, &root.join("merged")).unwrap();
    let groups = sweep_status(std::slice::from_ref(&root)).unwrap();
    assert_eq!(groups.len(), 2);
    let counts: Vec<u32> = groups.iter().map(|g| g.shard_count).collect();
    assert_eq!(counts, vec![1, 2]);
    assert!(
        groups
            .iter()
            .all(|g| g.complete() && g.samples_done() == 1_000)
    );
    assert_eq!(groups[0].sweep_id, groups[1].sweep_id);
}

#[test]
fn status_refuses_an_empty_directory_and_a_duplicated_shard() {
    let empty = scratch("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let err = sweep_status(std::slice::from_ref(&empty)).unwrap_err();
    assert!(matches!(err, SweepError::NoSweep { .. }), "{err}");
    assert!(err.to_string().contains("holds no sweep"), "{err}");

    let a = scratch("dup-a");
    let b = scratch("dup-b");
    sweep(&a, &settings(7, 1, 2));
    sweep(&b, &settings(7, 1, 2));
    let err = sweep_status(&[a, b]).unwrap_err();
    assert!(
        matches!(
            err,
            SweepError::DuplicateShard {
                shard: 2,
                count: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn compare_finds_equal_rows_and_names_the_first_difference() {
    let one = scratch("cmp-one");
    let two = scratch("cmp-two");
    let chunked = scratch("cmp-chunked");
    let other_seed = scratch("cmp-seed");
    sweep(&one, &settings(8, 0, 1));
    sweep(
        &two,
        &SweepSettings {
            threads: 2,
            ..settings(8, 0, 1)
        },
    );
    sweep(
        &chunked,
        &SweepSettings {
            chunk_size: 64,
            ..settings(8, 0, 1)
        },
    );
    sweep(&other_seed, &settings(9, 0, 1));

    let same = compare_sweeps(&one, &two).unwrap();
    assert!(same.identical());
    assert_eq!(same.rows_compared, 1_000);
    assert_eq!(same.fingerprint_difference, None);

    // Other chunks, same rows; the fingerprint names the chunk size.
    let rechunked = compare_sweeps(&one, &chunked).unwrap();
    assert!(rechunked.identical());
    let (field, left, right) = rechunked.fingerprint_difference.unwrap();
    assert_eq!(
        (field.as_str(), left.as_str(), right.as_str()),
        ("chunk_size", "100", "64")
    );

    // Another seed: row 0's first column drawn from the seed differs.
    let differ = compare_sweeps(&one, &other_seed).unwrap();
    assert!(!differ.identical());
    let d = differ.first_difference.unwrap();
    assert_eq!(d.row, 0);
    assert!(["p_a", "eps_s"].contains(&d.field), "{d:?}");
    assert_ne!(d.left, d.right);
    assert_eq!(differ.fingerprint_difference.unwrap().0, "master_seed");

    // A shard alone is not a complete sweep.
    let shard = scratch("cmp-shard");
    sweep(&shard, &settings(8, 0, 2));
    assert!(matches!(
        compare_sweeps(&one, &shard),
        Err(SweepError::MissingChunk { .. })
    ));
}
