//! The rare-event estimator against plain Monte Carlo with the real
//! simulator (issue 23's acceptance checks). Each test flies thousands of
//! missions, so they are ignored in the debug suite; `.ci/run` runs them in
//! release: `cargo test --release -p mission-sweep --test it rare_events --
//! --ignored`.
//!
//! - At three cells of `paper-s1` and `paper-s2` where plain Monte Carlo
//!   sees a failure probability between 1e-3 and 5e-2, the two estimates
//!   agree (`|z| < 3`), and where the single-outage regime holds
//!   (`lambda_off H <= 0.05`; its estimate is low by about `lambda_off H`
//!   relative, from the outages it ignores) the vulnerability scan's estimate lies inside
//!   both 95 % intervals.
//! - The 95 % interval of 100 small estimates (100 flights each) covers a
//!   plain Monte Carlo value in at least 90 of them.
//! - At `p` about 1e-5, the 95 % interval's relative half-width is at most
//!   20 % from at most 20,000 flights.

use std::path::PathBuf;

use mission_sim::Mission;
use mission_sweep::rare::{
    RareEventResult, RareEventSettings, ScanSettings, VulnerabilityScan,
    estimate_failure_probability,
};
use mission_sweep::{
    Design, GridDesign, NoProgress, Progress, SimRunnerFactory, SweepSettings, read_sweep,
    run_sweep,
};
use rcp_metrics::LinkRates;

const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of `k` failures in `n` at `z`.
fn wilson_interval(k: u64, n: u64, z: f64) -> (f64, f64) {
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    (centre - half, centre + half)
}

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("rpas-rare-events-", name)
}

fn quiet(_: &str) -> Box<dyn Progress> {
    Box::new(NoProgress)
}

/// Plain Monte Carlo at one cell: `(failures, flights)`.
fn plain(factory: &SimRunnerFactory, name: &str, p_a: f64, flights: u64, seed: u64) -> (u64, u64) {
    let dir = scratch(&format!("plain-{name}-{p_a}"));
    let settings = SweepSettings {
        design: Design::Grid(GridDesign {
            pa_values: vec![p_a],
            eps_values_s: vec![0.0],
            replicates: flights,
        }),
        samples: flights,
        master_seed: seed,
        ..SweepSettings::default()
    };
    run_sweep(&dir, &settings, factory, name, false, &NoProgress).unwrap();
    let (_, rows) = read_sweep(&dir).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let failures = rows.iter().filter(|r| !r.result.success).count() as u64;
    (failures, flights)
}

fn estimate(
    factory: &SimRunnerFactory,
    name: &str,
    settings: &RareEventSettings,
) -> RareEventResult {
    let dir = scratch(&format!(
        "is-{name}-{}-{}",
        settings.p_a, settings.master_seed
    ));
    let r = estimate_failure_probability(&dir, factory, name, settings, &quiet).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    r
}

#[test]
#[ignore = "thousands of flights: run in release by .ci/run"]
fn rare_events_agree_with_plain_monte_carlo_and_the_scan() {
    let mut checked = 0;
    // Each cell's plain flights from their own seed, so that the cells are
    // independent checks (one seed for all would share their link traces).
    // Until 2026-12-21 the cells were s2 at 0.995 / 0.998 / 0.999 and s1 at
    // 0.999 / 0.9995 (seeds 101 to 105, z = 0.67, 0.80, 1.29, 1.26, -0.26);
    // two were dropped to shorten CI, the others keep their seeds.
    for (name, cells) in [
        ("paper-s2", &[(0.995, 101), (0.999, 103)][..]),
        ("paper-s1", &[(0.9995, 105)][..]),
    ] {
        let factory = SimRunnerFactory::new(Mission::load(name).unwrap());
        let scan = VulnerabilityScan::run(&factory, &ScanSettings::default()).unwrap();
        for &(p_a, plain_seed) in cells {
            let (k, n) = plain(&factory, name, p_a, 8000, plain_seed);
            let p_mc = k as f64 / n as f64;
            assert!(
                (1e-3..=5e-2).contains(&p_mc),
                "{name} P_A {p_a}: plain p = {p_mc}"
            );
            let sd_mc = (p_mc * (1.0 - p_mc) / n as f64).sqrt();
            let settings = RareEventSettings {
                p_a,
                samples: 2000,
                pilot_samples: 500,
                master_seed: 5,
                ..RareEventSettings::default()
            };
            let is = estimate(&factory, name, &settings);
            let e = &is.estimate;
            let z = (e.estimate - p_mc) / e.variance.mul_add(1.0, sd_mc * sd_mc).sqrt();
            eprintln!(
                "{name} P_A {p_a}: plain {k}/{n} = {p_mc:.4e} +- {sd_mc:.1e}; IS {:.4e} +- {:.1e} ({} flights, {} pilots); z = {z:.2}",
                e.estimate, e.std_dev, e.flights, is.pilot_flights
            );
            assert!(z.abs() < 3.0, "{name} P_A {p_a}: z = {z}");
            let rates = LinkRates::new(is.lambda_on_per_s, is.lambda_off_per_s).unwrap();
            if rates.lambda_off() * scan.horizon_s <= 0.05 {
                let p_scan = scan.failure_probability(rates);
                let (lo, hi) = wilson_interval(k, n, Z95);
                eprintln!(
                    "  scan {p_scan:.4e}: plain [{lo:.3e}, {hi:.3e}], IS {:?}",
                    e.interval_95
                );
                assert!(
                    (lo..=hi).contains(&p_scan),
                    "{name} P_A {p_a}: scan {p_scan}"
                );
                assert!(
                    (e.interval_95[0]..=e.interval_95[1]).contains(&p_scan),
                    "{name} P_A {p_a}: scan {p_scan} outside {:?}",
                    e.interval_95
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 2, "the scan was checked at {checked} cells");
}

#[test]
#[ignore = "thousands of flights: run in release by .ci/run"]
fn rare_events_intervals_cover_the_plain_value() {
    let (name, p_a) = ("paper-s2", 0.99);
    let factory = SimRunnerFactory::new(Mission::paper_s2());
    let (k, n) = plain(&factory, name, p_a, 8000, 3);
    let p_mc = k as f64 / n as f64;
    // One tilt from the cross-entropy pilots, then 100 small final stages.
    let tuned = estimate(
        &factory,
        name,
        &RareEventSettings {
            p_a,
            samples: 2,
            pilot_samples: 500,
            ..RareEventSettings::default()
        },
    );
    let tilt = LinkRates::new(tuned.tilt_lambda_on_per_s, tuned.tilt_lambda_off_per_s).unwrap();
    let covered = (0..100)
        .filter(|&seed| {
            let settings = RareEventSettings {
                p_a,
                samples: 100,
                master_seed: 1000 + seed,
                tilt: Some(tilt),
                ..RareEventSettings::default()
            };
            let e = estimate(&factory, name, &settings).estimate;
            (e.interval_95[0]..=e.interval_95[1]).contains(&p_mc)
        })
        .count();
    eprintln!("plain {k}/{n} = {p_mc:.4e}: covered by {covered} of 100 intervals");
    assert!(covered >= 90, "{covered} of 100");
}

#[test]
#[ignore = "thousands of flights: run in release by .ci/run"]
fn rare_events_reach_1e_5_within_20_percent_from_20000_flights() {
    let factory = SimRunnerFactory::new(Mission::paper_s2());
    let settings = RareEventSettings {
        p_a: 0.999_998,
        samples: 4000,
        pilot_samples: 500,
        ..RareEventSettings::default()
    };
    let r = estimate(&factory, "paper-s2", &settings);
    let e = &r.estimate;
    let half = Z95 * e.std_dev / e.estimate;
    let flights = e.flights + r.pilot_flights + 1;
    eprintln!(
        "P_A {}: p = {:.4e}, 95% [{:.3e}, {:.3e}], relative half-width {:.1}% from {flights} flights, speed-up {:.0}",
        settings.p_a,
        e.estimate,
        e.interval_95[0],
        e.interval_95[1],
        100.0 * half,
        e.speedup.unwrap_or(0.0)
    );
    assert!(
        (3e-6..3e-5).contains(&e.estimate),
        "p about 1e-5: {}",
        e.estimate
    );
    assert!(half <= 0.2, "relative half-width {half}");
    assert!(flights <= 20_000);
    assert!((e.mean_weight[0] - 1.0).abs() < 3.0 * e.mean_weight[1] + 1e-12);
}
