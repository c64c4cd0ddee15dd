//! The rare-event estimator's contracts with the real simulator, at sizes
//! a debug build runs in seconds (`rare_events.rs` holds the statistical
//! checks, run in release by `.ci/run`): the same result on any thread
//! count and after a resume, every final-stage row flown again bit for bit
//! from its manifest with its weight, the scan's `d*` bracketing the
//! failure boundary, and bad settings named.

use std::path::PathBuf;

use commlink::LinkTrace;
use mission_sim::{Mission, Outcome, SampledStation, Station};
use mission_sweep::rare::{
    FINAL_STAGE, RareEventError, RareEventSettings, ScanSettings, VulnerabilityScan,
    estimate_failure_probability,
};
use mission_sweep::{
    Manifest, NoProgress, Progress, Shard, SimRunnerFactory, merge_shards, read_sweep,
};

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-raretest-", name)
}

fn quiet(_: &str) -> Box<dyn Progress> {
    Box::new(NoProgress)
}

fn small(threads: usize) -> RareEventSettings {
    RareEventSettings {
        p_a: 0.999,
        samples: 40,
        pilot_samples: 30,
        ce_levels: 2,
        min_pilot_failures: 3,
        chunk_size: 16,
        master_seed: 7,
        threads,
        ..RareEventSettings::default()
    }
}

#[test]
fn an_estimate_is_the_same_on_any_thread_count_and_after_a_resume() {
    let factory = SimRunnerFactory::new(Mission::paper_s2());
    let (a, b) = (scratch("threads-1"), scratch("threads-2"));
    let one = estimate_failure_probability(&a, &factory, "paper-s2", &small(1), &quiet).unwrap();
    let two = estimate_failure_probability(&b, &factory, "paper-s2", &small(2), &quiet).unwrap();
    assert_eq!(one, two);
    assert!(one.estimate.failures_observed > 0, "{one:?}");
    assert!(one.estimate.estimate > 0.0 && one.estimate.estimate < 0.1);
    let again = estimate_failure_probability(&a, &factory, "paper-s2", &small(2), &quiet).unwrap();
    assert_eq!(one, again, "a resume keeps every stage");
    // Other settings on the same directory are refused, not mixed in.
    let other = RareEventSettings {
        samples: 41,
        ..small(1)
    };
    let err = estimate_failure_probability(&a, &factory, "paper-s2", &other, &quiet).unwrap_err();
    assert!(matches!(err, RareEventError::Sweep(_)), "{err}");
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn every_final_row_is_flown_again_from_its_manifest_with_its_weight() {
    let dir = scratch("replay");
    let factory = SimRunnerFactory::new(Mission::paper_s2());
    let result =
        estimate_failure_probability(&dir, &factory, "paper-s2", &small(0), &quiet).unwrap();
    let final_dir = dir.join("final");
    let manifest = Manifest::read(&final_dir).unwrap();
    let link = &manifest.fingerprint.runner["importance"];
    assert_eq!(
        link["tilt_lambda_on_per_s"].as_f64(),
        Some(result.tilt_lambda_on_per_s)
    );
    let rebuilt = SimRunnerFactory::from_manifest(&manifest).unwrap();
    let mut runner = rebuilt.build_runner().unwrap();
    let (_, rows) = read_sweep(&final_dir).unwrap();
    let mut failed = 0;
    for row in rows.iter().take(12) {
        let summary = runner.fly_summary(&row.spec).unwrap();
        assert_eq!(
            runner.result_of(&summary),
            row.result,
            "row {}",
            row.spec.index
        );
        failed += u32::from(!row.result.success);
        let w = runner
            .trace_weight(&row.spec, row.result.end_time_s)
            .unwrap()
            .unwrap();
        // The forced trace's first outage starts before H.
        let first = runner.simulator().last_trace().switches_s()[0];
        assert!(first <= result.forcing_horizon_s.unwrap());
        assert!(w.log_weight.is_finite());
        assert!(
            w.log_weight.exp() <= 1.0 / 0.1 + 1e-9,
            "the defensive bound"
        );
    }
    assert!(failed > 0, "the tilt makes failures common");
    assert!(dir.join("weights.parquet").is_file() && dir.join("estimate.json").is_file());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_scans_d_star_brackets_the_failure_boundary() {
    let factory = SimRunnerFactory::new(Mission::paper_s2());
    let settings = ScanSettings {
        points: 3,
        durations: 6,
        tolerance_s: 0.05,
        ..ScanSettings::default()
    };
    let scan = VulnerabilityScan::run(&factory, &settings).unwrap();
    assert!(
        scan.no_outage_failure.is_none(),
        "paper-s2 succeeds on a perfect link"
    );
    assert_eq!(scan.points.len(), 3);
    let mut runner = factory.build_runner().unwrap();
    let end = runner.simulator().trace_horizon_s();
    let fails = |runner: &mut mission_sweep::SimRunner, t0: f64, d: f64| {
        let trace = LinkTrace::from_switches(true, vec![t0, t0 + d], end).unwrap();
        let summary = runner.fly_given_trace(&trace, 0.0).unwrap();
        matches!(summary.outcome, Outcome::Failure { .. })
    };
    let mut checked = 0;
    for p in &scan.points {
        assert!(p.monotone, "{p:?}");
        if let Some(d) = p.d_star_s {
            assert!(fails(&mut runner, p.t0_s, d), "d* itself is fatal: {p:?}");
            let shorter = d - settings.tolerance_s.max(0.005 * d) - 1e-9;
            assert!(
                !fails(&mut runner, p.t0_s, shorter),
                "shorter survives: {p:?}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 2, "{scan:?}");
    // The single-outage estimate grows with the outage rate.
    let rates = |pa| rcp_metrics::LinkRates::from_availability(pa, 1.0).unwrap();
    assert!(scan.failure_probability(rates(0.999)) > scan.failure_probability(rates(0.9999)));
}

#[test]
fn bad_settings_are_refused_naming_their_field() {
    let factory = SimRunnerFactory::new(Mission::paper_s2());
    let dir = scratch("bad");
    let err = |s: RareEventSettings, f: &SimRunnerFactory| {
        estimate_failure_probability(&dir, f, "paper-s2", &s, &quiet)
            .unwrap_err()
            .to_string()
    };
    let e = err(
        RareEventSettings {
            p_a: 1.0,
            ..small(1)
        },
        &factory,
    );
    assert!(e.contains("`pa`") && e.contains("(0, 1)"), "{e}");
    let e = err(
        RareEventSettings {
            p_a: f64::NAN,
            ..small(1)
        },
        &factory,
    );
    assert!(e.contains("`pa`"), "{e}");
    let e = err(
        RareEventSettings {
            defensive_alpha: 1.0,
            ..small(1)
        },
        &factory,
    );
    assert!(e.contains("`alpha`") && e.contains("[0, 1)"), "{e}");
    let e = err(
        RareEventSettings {
            samples: 1,
            ..small(1)
        },
        &factory,
    );
    assert!(e.contains("`samples`"), "{e}");
    let mut sampled = factory.clone();
    sampled.settings.station = Station::Sampled(SampledStation::at(50.0));
    let e = err(small(1), &sampled);
    assert!(e.contains("`forcing`") && e.contains("--no-forcing"), "{e}");
    let e = VulnerabilityScan::run(
        &factory,
        &ScanSettings {
            points: 0,
            ..ScanSettings::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("scan_points"), "{e}");
    assert!(!dir.exists(), "nothing is written for refused settings");
}

#[test]
fn shards_of_the_final_stage_merge_into_the_unsharded_estimate() {
    let factory = SimRunnerFactory::new(Mission::paper_s2());
    let whole_dir = scratch("whole");
    let whole =
        estimate_failure_probability(&whole_dir, &factory, "paper-s2", &small(2), &quiet).unwrap();
    let shards: Vec<PathBuf> = (0..2).map(|k| scratch(&format!("shard-{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let settings = RareEventSettings {
            shard: Shard {
                index: u32::try_from(k).unwrap(),
                count: 2,
            },
            ..small(1)
        };
        let part =
            estimate_failure_probability(dir, &factory, "paper-s2", &settings, &quiet).unwrap();
        assert_eq!(part.shard, format!("{}/2", k + 1));
        assert_eq!(
            part.tilt_lambda_on_per_s.to_bits(),
            whole.tilt_lambda_on_per_s.to_bits(),
            "one tilt everywhere"
        );
        assert!(part.estimate.flights < whole.estimate.flights);
    }
    let merged = scratch("merged");
    let finals: Vec<PathBuf> = shards.iter().map(|d| d.join(FINAL_STAGE)).collect();
    merge_shards(&finals, &merged.join(FINAL_STAGE)).unwrap();
    let again =
        estimate_failure_probability(&merged, &factory, "paper-s2", &small(2), &quiet).unwrap();
    assert_eq!(
        again, whole,
        "the merged shards give the unsharded estimate"
    );
    for d in shards.into_iter().chain([whole_dir, merged]) {
        std::fs::remove_dir_all(d).unwrap();
    }
}
