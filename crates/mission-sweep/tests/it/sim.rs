//! The sweep's reproducibility contract with the real runner (the
//! closed-loop simulator, `SimRunnerFactory`): rows are bit-identical for
//! any thread count, any shard split and after a resume, and each row is
//! exactly what `Simulator::fly` gives for `(P_A, eps, S, i)`.
//!
//! To keep debug runs short the mission is `paper-s1` cut to its first
//! waypoint with a 20 s time limit, and the sweep has 36 samples; the
//! contract does not depend on the mission's length (the same code path
//! flies the full mission, see `benches/sweep_sim.rs` and the audit in
//! `src/bin/sweep_audit.rs` for release-mode runs at scale).

use std::path::{Path, PathBuf};

use mission_sim::Mission;
use mission_sim::{Autonomy, Simulator};
use mission_sweep::{
    CHUNKS_DIR, LatencySplit, NoProgress, RunnerFactory, SampleRow, Shard, SimRunnerFactory,
    SweepSettings, chunk_file_name, merge_shards, read_sweep, run_sweep,
};

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-simtest-", name)
}

fn short_mission() -> Mission {
    let mut m = Mission::paper_s1();
    m.waypoints.truncate(1);
    m.time_limit_s = 20.0;
    m.name = "paper-s1-first-waypoint".into();
    m
}

fn factory() -> SimRunnerFactory {
    SimRunnerFactory::new(short_mission())
}

fn settings(threads: usize) -> SweepSettings {
    SweepSettings {
        samples: 36,
        master_seed: 2024,
        chunk_size: 5,
        threads,
        ..SweepSettings::default()
    }
}

type Key = (
    u64,
    u64,
    u64,
    bool,
    Option<u64>,
    u64,
    u32,
    u64,
    Option<String>,
);

fn bits(rows: &[SampleRow]) -> Vec<Key> {
    rows.iter()
        .map(|r| {
            (
                r.spec.index,
                r.spec.p_a.to_bits(),
                r.spec.eps_s.to_bits(),
                r.result.success,
                r.result.completion_time_s.map(f64::to_bits),
                r.result.end_time_s.to_bits(),
                r.result.waypoints_reached,
                r.result.min_altitude_ft.to_bits(),
                r.result.failure_reason.map(|f| f.as_str().to_owned()),
            )
        })
        .collect()
}

fn sweep(dir: &Path, s: &SweepSettings, f: &SimRunnerFactory) -> Vec<SampleRow> {
    run_sweep(dir, s, f, "test", false, &NoProgress).unwrap();
    read_sweep(dir).unwrap().1
}

#[test]
fn simulator_rows_are_bit_identical_for_any_thread_count_shard_split_and_resume() {
    let f = factory();
    let one = sweep(&scratch("t1"), &settings(1), &f);
    let two = sweep(&scratch("t2"), &settings(2), &f);
    assert_eq!(one.len(), 36);
    assert_eq!(bits(&one), bits(&two));
    // Both outcomes occur, so the comparison could fail.
    let successes = one.iter().filter(|r| r.result.success).count();
    assert!(successes > 0 && successes < 36, "{successes} of 36");

    // Shards 1/3, 2/3, 3/3 merged (in another order) equal the full sweep.
    let dirs: Vec<PathBuf> = (0..3).map(|k| scratch(&format!("shard{k}"))).collect();
    for (k, dir) in dirs.iter().enumerate() {
        let s = SweepSettings {
            shard: Shard {
                index: u32::try_from(k).unwrap(),
                count: 3,
            },
            ..settings(2)
        };
        run_sweep(dir, &s, &f, "test", false, &NoProgress).unwrap();
    }
    let merged = scratch("merged");
    merge_shards(
        &[dirs[1].clone(), dirs[2].clone(), dirs[0].clone()],
        &merged,
    )
    .unwrap();
    assert_eq!(bits(&read_sweep(&merged).unwrap().1), bits(&one));

    // Resume after losing two chunks, on another thread count.
    let dir = scratch("resume");
    run_sweep(&dir, &settings(1), &f, "test", false, &NoProgress).unwrap();
    let chunks = dir.join(CHUNKS_DIR);
    std::fs::remove_file(chunks.join(chunk_file_name(0))).unwrap();
    std::fs::remove_file(chunks.join(chunk_file_name(4))).unwrap();
    let out = run_sweep(&dir, &settings(2), &f, "test", true, &NoProgress).unwrap();
    assert_eq!(out.samples_run, 10);
    assert!(out.complete);
    assert_eq!(bits(&read_sweep(&dir).unwrap().1), bits(&one));

    // A resume with other simulator settings is refused.
    let mut g = f.clone();
    g.settings.autonomy = Autonomy::RemoteAutopilot;
    assert!(run_sweep(&dir, &settings(2), &g, "test", true, &NoProgress).is_err());
}

#[test]
fn each_row_is_what_simulator_fly_gives_for_the_sample() {
    let f = factory();
    let rows = sweep(&scratch("fly"), &settings(2), &f);
    let mut sim = Simulator::new(&f.mission, f.settings).unwrap();
    for r in rows.iter().take(12) {
        let s = sim
            .fly(r.spec.p_a, r.spec.eps_s, r.spec.master_seed, r.spec.index)
            .unwrap();
        assert_eq!(s.outcome.is_success(), r.result.success);
        assert_eq!(
            s.outcome.completion_time_s().map(f64::to_bits),
            r.result.completion_time_s.map(f64::to_bits)
        );
        assert_eq!(
            s.waypoints_captured as u64,
            u64::from(r.result.waypoints_reached)
        );
        let off = r.result.link_off_fraction;
        assert!((0.0..=1.0).contains(&off), "{off}");
        assert!(r.result.min_altitude_ft.is_finite());
    }
}

#[test]
fn manifest_records_the_simulator_settings() {
    let mut f = factory();
    f.latency = LatencySplit::RoundTrip;
    let s = SweepSettings {
        samples: 2,
        ..settings(1)
    };
    let dir = scratch("manifest");
    run_sweep(&dir, &s, &f, "test", false, &NoProgress).unwrap();
    let (m, _) = read_sweep(&dir).unwrap();
    let r = &m.fingerprint.runner;
    assert_eq!(r, &f.describe());
    assert_eq!(r["runner"], "simulator");
    assert_eq!(r["test_double"], false);
    assert_eq!(r["latency_model"], "round-trip");
    assert_eq!(r["autonomy"], "remote-pilot");
    assert_eq!(r["lost_link"], "zero-commands");
    assert_eq!(r["arrival"], "paper");
    assert_eq!(r["station"], "continuous");
    assert_eq!(r["cycle_rate_per_s"], 1.0);
    assert_eq!(r["method"]["integrator"], "dopri5");
}

#[test]
fn a_sampled_station_with_jitter_is_recorded_and_bit_identical_across_threads() {
    use mission_sim::{Jitter, SampledStation, Station};
    let mut f = factory();
    f.settings.autonomy = Autonomy::RemoteAutopilot;
    f.settings.station = Station::Sampled(SampledStation {
        jitter: Jitter::Uniform { half_width_s: 0.01 },
        ..SampledStation::at(50.0)
    });
    let s = SweepSettings {
        samples: 4,
        ..settings(1)
    };
    let one = sweep(&scratch("sampled-1"), &s, &f);
    let two = sweep(
        &scratch("sampled-2"),
        &SweepSettings {
            samples: 4,
            ..settings(2)
        },
        &f,
    );
    assert_eq!(bits(&one), bits(&two));
    let r = f.describe();
    assert_eq!(r["station"]["station"], "sampled");
    assert_eq!(r["station"]["frame_rate_hz"], 50.0);
    assert_eq!(r["station"]["jitter"], "uniform");
    assert_eq!(r["station"]["jitter_s"], 0.01);
    assert_eq!(r["station"]["overtaking"], "drop-stale");
}

#[test]
fn a_runners_batch_gives_each_sample_the_row_it_gives_alone() {
    use mission_sweep::rare::ImportanceLink;
    use mission_sweep::{SampleRunner, SampleSpec};
    let nominal = factory();
    let tilted = SimRunnerFactory {
        importance: Some(ImportanceLink {
            tilt: rcp_metrics::LinkRates::new(0.5, 0.2).unwrap(),
            forcing_horizon_s: Some(10.0),
            defensive_alpha: 0.1,
        }),
        ..factory()
    };
    for f in [nominal, tilted] {
        let specs: Vec<SampleSpec> = (0..27)
            .map(|index| SampleSpec {
                index,
                p_a: [0.6, 0.9, 0.99][usize::try_from(index).unwrap() % 3],
                eps_s: 0.03 * f64::from(u32::try_from(index).unwrap() % 7),
                master_seed: 99,
            })
            .collect();
        let mut runner = f.build_runner().unwrap();
        let alone: Vec<_> = specs.iter().map(|s| runner.run(s).unwrap()).collect();
        let mut batch = Vec::new();
        let mut ended = 0;
        runner
            .run_batch(&specs, &mut batch, &mut || {
                ended += 1;
                std::ops::ControlFlow::Continue(())
            })
            .unwrap();
        assert_eq!(ended, specs.len());
        let rows = |results: &[mission_sweep::SampleResult]| {
            let rows: Vec<SampleRow> = specs
                .iter()
                .zip(results)
                .map(|(&spec, &result)| SampleRow { spec, result })
                .collect();
            bits(&rows)
        };
        assert_eq!(rows(&alone), rows(&batch));
        let off: Vec<u64> = alone
            .iter()
            .map(|r| r.link_off_fraction.to_bits())
            .collect();
        let off_b: Vec<u64> = batch
            .iter()
            .map(|r| r.link_off_fraction.to_bits())
            .collect();
        assert_eq!(off, off_b);
        let successes = alone.iter().filter(|r| r.success).count();
        assert!(successes > 0 && successes < specs.len(), "{successes}");
    }
}
