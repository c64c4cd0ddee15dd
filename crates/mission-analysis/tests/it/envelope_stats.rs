//! Envelope statistics against hand-computed values: Wilson intervals,
//! histogram counts and moments, communicability, maximum tolerable latency.

use approx::assert_relative_eq;
use mission_analysis::envelope::{
    EnvelopeSettings, Z_95, communicability_table, histogram, max_tolerable_latency, p_comm,
    wilson_interval,
};
use mission_sweep::{SampleResult, SampleRow, SampleSpec};

fn row(index: u64, p_a: f64, eps_s: f64, success: bool, t: f64) -> SampleRow {
    SampleRow {
        spec: SampleSpec {
            index,
            p_a,
            eps_s,
            master_seed: 0,
        },
        result: SampleResult {
            success,
            completion_time_s: success.then_some(t),
            failure_reason: None,
            end_time_s: t,
            waypoints_reached: 0,
            min_altitude_ft: 0.0,
            link_off_fraction: 0.0,
        },
    }
}

#[test]
fn wilson_interval_matches_published_values() {
    // Wilson (1927) / Newcombe (1998) table: 0/10 -> [0, 0.2775],
    // 5/10 -> [0.2366, 0.7634], 81/263 -> [0.2553, 0.3662].
    let (lo, hi) = wilson_interval(0, 10, Z_95).unwrap();
    assert_relative_eq!(lo, 0.0);
    assert_relative_eq!(hi, 0.277_5, epsilon = 1e-4);
    let (lo, hi) = wilson_interval(5, 10, Z_95).unwrap();
    assert_relative_eq!(lo, 0.236_6, epsilon = 1e-4);
    assert_relative_eq!(hi, 0.763_4, epsilon = 1e-4);
    let (lo, hi) = wilson_interval(81, 263, Z_95).unwrap();
    assert_relative_eq!(lo, 0.255_3, epsilon = 1e-4);
    assert_relative_eq!(hi, 0.366_2, epsilon = 1e-4);
    let (lo, hi) = wilson_interval(10, 10, Z_95).unwrap();
    assert_relative_eq!(lo, 0.722_5, epsilon = 1e-4);
    assert_relative_eq!(hi, 1.0);
    assert!(wilson_interval(0, 0, Z_95).is_none());
}

#[test]
fn wilson_interval_contains_the_observed_rate_for_every_count() {
    for n in 1..=400_u64 {
        for s in 0..=n {
            #[allow(clippy::cast_precision_loss)]
            let p = s as f64 / n as f64;
            let (lo, hi) = wilson_interval(s, n, Z_95).unwrap();
            assert!(
                0.0 <= lo && lo <= p && p <= hi && hi <= 1.0,
                "{s}/{n}: [{lo:e}, {hi:e}] does not hold {p}"
            );
        }
    }
}

#[test]
fn histogram_counts_rates_and_times_per_bin() {
    // Bin (P_A 0.5..0.75, eps 0..0.05): 3 runs, 2 successes at 80 and 84 s.
    let rows = vec![
        row(0, 0.5, 0.0, true, 80.0),
        row(1, 0.6, 0.01, true, 84.0),
        row(2, 0.7, 0.049, false, 150.0),
        row(3, 1.0, 0.1, true, 90.0),
        row(4, 0.75, 0.05, false, 20.0),
    ];
    let h = histogram(&rows, (0.5, 1.0), (0.0, 0.1), 2, 2, Z_95);
    let b = h.bin(0, 0).unwrap();
    assert_eq!((b.count, b.successes), (3, 2));
    assert_relative_eq!(b.success_rate.unwrap(), 2.0 / 3.0);
    assert_relative_eq!(b.time_mean_s.unwrap(), 82.0);
    assert_relative_eq!(b.time_std_s.unwrap(), 8.0_f64.sqrt());
    // Edge values go to the bin above; the top edge to the last bin.
    let top = h.bin(1, 1).unwrap();
    assert_eq!((top.count, top.successes), (2, 1));
    assert!(top.time_std_s.is_none());
    assert_eq!(h.bin(0, 1).unwrap().count, 0);
    assert!(h.bin(0, 1).unwrap().success_rate.is_none());
}

#[test]
fn communicability_uses_the_papers_tau_msg_and_intervals() {
    let s = EnvelopeSettings::default();
    assert_relative_eq!(s.tau_msg_s().unwrap(), 448.0 / 2400.0);
    // P_comm = P_A exp(-(1 - P_A)(tau + eps)) with lambda_on + lambda_off = 1.
    let pc = p_comm(0.9, 0.05, 448.0 / 2400.0, rcp_metrics::LinkFamily::paper()).unwrap();
    assert_relative_eq!(
        pc,
        0.9 * (-0.1_f64 * (448.0 / 2400.0 + 0.05)).exp(),
        max_relative = 1e-12
    );
    // A sweep made with a fixed mean outage (1 / lambda_on = 2 s) has
    // lambda_off = lambda_on (1 - P_A) / P_A instead.
    let family = rcp_metrics::LinkFamily::mean_outage(2.0).unwrap();
    let pc2 = p_comm(0.9, 0.05, 448.0 / 2400.0, family).unwrap();
    let lambda_off: f64 = 0.5 * 0.1 / 0.9;
    assert_relative_eq!(
        pc2,
        0.9 * (-lambda_off * (448.0 / 2400.0 + 0.05)).exp(),
        max_relative = 1e-12
    );
    let rows = vec![
        row(0, 1.0, 0.0, true, 80.0),
        row(1, 1.0, 0.01, false, 0.0),
        row(2, 1.0, 0.011, true, 81.0),
    ];
    let t = communicability_table(&rows, &s).unwrap();
    // eps = 0 and 0.01 in (0, 0.01]; 0.011 in (0.01, 0.02]; P_comm = 1.
    assert_eq!(t.len(), 2);
    assert_eq!((t[0].count, t[0].successes), (2, 1));
    assert_relative_eq!(t[0].eps_hi_s, 0.01);
    assert_relative_eq!(t[1].eps_lo_s, 0.01);
    assert_relative_eq!(t[0].p_comm_mean, 1.0);
}

#[test]
fn max_tolerable_latency_stops_at_the_first_bin_below_the_level() {
    // P_A band 0: success 100 % for eps < 0.03, then 50 %, then 100 % again
    // (a latency-blockage-like dip: the limit stops at the dip).
    let mut rows = Vec::new();
    let mut i = 0;
    for j in 0..10 {
        let eps = 0.005 + 0.01 * f64::from(j);
        for k in 0..200 {
            let success = if (3..5).contains(&j) {
                k % 2 == 0
            } else {
                true
            };
            rows.push(row(i, 0.6, eps, success, 80.0));
            i += 1;
        }
    }
    let h = histogram(&rows, (0.5, 1.0), (0.0, 0.1), 2, 10, Z_95);
    let limits = max_tolerable_latency(&h, &[0.95]);
    assert_eq!(limits.len(), 2);
    let l = &limits[0];
    assert_relative_eq!(l.eps_max_s.unwrap(), 0.03, epsilon = 1e-12);
    assert_relative_eq!(l.eps_max_lo_s.unwrap(), 0.03, epsilon = 1e-12);
    assert!(!l.censored);
    // The empty band has no limit.
    assert!(limits[1].eps_max_s.is_none());
}
