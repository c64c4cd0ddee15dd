//! The fitted success surface against known surfaces: Bernoulli outcomes
//! drawn with a fixed seed from a known logistic surface are fitted back
//! within a stated tolerance, with a band whose coverage is plausible;
//! degenerate data give clear errors or a finite fit.

use commlink::{Substream, substream_rng};
use mission_analysis::surface::{
    Observation, SurfaceError, SurfaceSettings, fit_surface, observations,
};
use mission_sweep::{SampleResult, SampleRow, SampleSpec};
use rand::RngExt;

/// The known surface, from 0.1 % to 99.7 % over `[0.5, 1] x [0, 0.1] s`:
/// `logit p = 1 + 14 u - 55 v - 600 v^2 + 40 u v` with `u = P_A - 0.75`,
/// `v = eps - 0.05`; curved in `eps` and with an interaction, so that it is
/// not in the penalty's null space.
fn truth(p_a: f64, eps_s: f64) -> f64 {
    let (u, v) = (p_a - 0.75, eps_s - 0.05);
    let eta = 1.0 + 14.0 * u - 55.0 * v - 600.0 * v * v + 40.0 * u * v;
    1.0 / (1.0 + (-eta).exp())
}

/// `n` runs of the paper's design (`P_A` and `eps` uniform on a 1e-3
/// grid) with outcomes drawn from `p`, seed 2024.
fn sample(n: u64, p: impl Fn(f64, f64) -> f64) -> Vec<SampleRow> {
    let stream = Substream::custom(5).unwrap();
    (0..n)
        .map(|i| {
            let mut rng = substream_rng(2024, i, stream);
            let p_a = f64::from(rng.random_range(500..=1000_u32)) / 1000.0;
            let eps_s = f64::from(rng.random_range(0..=100_u32)) / 1000.0;
            let success = rng.random_bool(p(p_a, eps_s));
            SampleRow {
                spec: SampleSpec {
                    index: i,
                    p_a,
                    eps_s,
                    master_seed: 2024,
                },
                result: SampleResult {
                    success,
                    completion_time_s: success.then_some(90.0),
                    failure_reason: None,
                    end_time_s: 90.0,
                    waypoints_reached: 0,
                    min_altitude_ft: 0.0,
                    link_off_fraction: 0.0,
                },
            }
        })
        .collect()
}

const EXTENT: ((f64, f64), (f64, f64)) = ((0.5, 1.0), (0.0, 0.1));

/// The 21 x 21 check grid over the extent.
fn check_grid() -> impl Iterator<Item = (f64, f64)> {
    (0..=20).flat_map(|i| (0..=20).map(move |j| (0.5 + 0.025 * f64::from(i), 0.005 * f64::from(j))))
}

#[test]
fn recovers_a_known_logistic_surface_with_a_plausible_band() {
    let rows = sample(20_000, truth);
    let s = fit_surface(&observations(&rows), EXTENT, &SurfaceSettings::default()).unwrap();
    let (mut max_err, mut covered, mut total) = (0.0_f64, 0_u32, 0_u32);
    for (p_a, eps) in check_grid() {
        let (fit, want) = (s.at(p_a, eps), truth(p_a, eps));
        assert!(fit.lo <= fit.p && fit.p <= fit.hi, "{fit:?}");
        max_err = max_err.max((fit.p - want).abs());
        covered += u32::from(fit.lo <= want && want <= fit.hi);
        total += 1;
    }
    #[allow(clippy::cast_precision_loss)]
    let coverage = f64::from(covered) / f64::from(total);
    println!(
        "max |p_fit - p| = {max_err:.4}, band coverage {coverage:.3}, edf {:.1}, lambdas ({}, {})",
        s.edf, s.lambda_pa, s.lambda_eps
    );
    // 20 000 runs: the pointwise standard error of p is about 0.01 in the
    // middle and up to 0.03 at the corners; 0.05 leaves room for the
    // smoothing bias at the edges.
    assert!(max_err < 0.05, "max abs error {max_err}");
    // A 95% band averaged over the surface: plausibly between 80 % and 100 %.
    assert!(coverage >= 0.8, "coverage {coverage}");
    assert!(s.edf > 4.0 && s.edf < 40.0, "edf {}", s.edf);
}

#[test]
fn degenerate_data_give_clear_errors() {
    let settings = SurfaceSettings::default();
    let all = sample(500, |_, _| 1.0);
    assert!(matches!(
        fit_surface(&observations(&all), EXTENT, &settings),
        Err(SurfaceError::NoVariation {
            runs: 500,
            successes: 500
        })
    ));
    let few = sample(20, truth);
    let e = fit_surface(&observations(&few), EXTENT, &settings).unwrap_err();
    assert!(
        matches!(e, SurfaceError::TooFewRuns { runs: 20, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("20 runs"), "{e}");
    assert!(matches!(
        fit_surface(&[], EXTENT, &settings),
        Err(SurfaceError::TooFewRuns { runs: 0, .. })
    ));
    let bad = SurfaceSettings {
        lambdas: vec![1e308, -1.0],
        ..SurfaceSettings::default()
    };
    let e = fit_surface(&observations(&few), EXTENT, &bad).unwrap_err();
    assert!(e.to_string().contains("1e308"), "{e}");
    let e = fit_surface(&observations(&few), ((1.0, 0.5), (0.0, 0.1)), &settings).unwrap_err();
    assert!(
        matches!(
            e,
            SurfaceError::OutOfRange {
                field: "pa_range",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn separable_data_give_a_finite_steep_fit() {
    // Success exactly below 50 ms: the logistic maximum likelihood estimate
    // does not exist; the ridge keeps the fit finite and steep.
    let rows = sample(3000, |_, eps| if eps < 0.05 { 1.0 } else { 0.0 });
    let s = fit_surface(&observations(&rows), EXTENT, &SurfaceSettings::default()).unwrap();
    assert!(s.coefficients.iter().all(|c| c.is_finite()));
    for p_a in [0.55, 0.75, 0.95] {
        assert!(s.at(p_a, 0.02).p > 0.95, "{:?}", s.at(p_a, 0.02));
        assert!(s.at(p_a, 0.08).p < 0.05, "{:?}", s.at(p_a, 0.08));
    }
}

#[test]
fn a_grid_design_fits_with_a_basis_the_grid_supports() {
    // Two availabilities and three latencies, 200 runs per cell.
    let mut obs = Vec::new();
    for (p_a, rates) in [(0.8, [0.9, 0.7, 0.2]), (1.0, [0.99, 0.9, 0.5])] {
        for (eps_s, rate) in [0.0, 0.05, 0.1].into_iter().zip(rates) {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let successes = (200.0 * rate) as u64;
            obs.push(Observation {
                p_a,
                eps_s,
                runs: 200,
                successes,
            });
        }
    }
    let s = fit_surface(&obs, ((0.8, 1.0), (0.0, 0.1)), &SurfaceSettings::default()).unwrap();
    assert_eq!(s.basis, (2, 3));
    assert_eq!(s.degree, (1, 2));
    for o in &obs {
        #[allow(clippy::cast_precision_loss)]
        let rate = o.successes as f64 / o.runs as f64;
        let fit = s.at(o.p_a, o.eps_s);
        assert!((fit.p - rate).abs() < 0.06, "{o:?}: {fit:?}");
    }
}

#[test]
fn observations_pool_runs_at_the_same_point() {
    let mut rows = sample(4, truth);
    for r in &mut rows {
        r.spec.p_a = 0.9;
        r.spec.eps_s = 0.01;
    }
    let obs = observations(&rows);
    assert_eq!(obs.len(), 1);
    assert_eq!(obs[0].runs, 4);
    assert_eq!(
        obs[0].successes,
        rows.iter().filter(|r| r.result.success).count() as u64
    );
}
