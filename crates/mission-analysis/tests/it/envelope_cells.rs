//! A grid design analysed per cell, the maximum tolerable latency per grid
//! availability, and the communicability bins widened to what the sweep
//! supports, against hand-computed values.

use mission_analysis::envelope::{
    EnvelopeSettings, Z_95, grid_cells, grid_latency_limits, supported_communicability,
    wilson_interval,
};
use mission_sweep::{GridDesign, SampleResult, SampleRow, SampleSpec};

fn row(index: u64, p_a: f64, eps_s: f64, success: bool) -> SampleRow {
    SampleRow {
        spec: SampleSpec {
            index,
            p_a,
            eps_s,
            master_seed: 0,
        },
        result: SampleResult {
            success,
            completion_time_s: success.then_some(80.0 + eps_s * 100.0),
            failure_reason: None,
            end_time_s: 80.0,
            waypoints_reached: 0,
            min_altitude_ft: 0.0,
            link_off_fraction: 0.0,
        },
    }
}

/// `runs` runs at `(p_a, eps_s)`, the first `successes` successful.
fn cell(rows: &mut Vec<SampleRow>, (p_a, eps_s): (f64, f64), runs: u64, successes: u64) {
    let base = rows.len() as u64;
    rows.extend((0..runs).map(|k| row(base + k, p_a, eps_s, k < successes)));
}

#[test]
fn grid_cells_hold_every_cell_with_its_interval_sorted() {
    let grid = GridDesign {
        pa_values: vec![1.0, 0.9],
        eps_values_s: vec![0.05, 0.0, 0.1],
        replicates: 10,
    };
    let mut rows = Vec::new();
    cell(&mut rows, (1.0, 0.0), 10, 10);
    cell(&mut rows, (1.0, 0.05), 10, 9);
    cell(&mut rows, (1.0, 0.1), 10, 4);
    cell(&mut rows, (0.9, 0.0), 10, 8);
    cell(&mut rows, (0.9, 0.05), 10, 5);
    // (0.9, 0.1) not flown yet; a row off the grid is left out.
    rows.push(row(99, 0.95, 0.0, true));
    let cells = grid_cells(&rows, &grid, Z_95);
    let keys: Vec<(f64, f64, u64)> = cells.iter().map(|c| (c.p_a, c.eps_s, c.count)).collect();
    assert_eq!(
        keys,
        [
            (0.9, 0.0, 10),
            (0.9, 0.05, 10),
            (0.9, 0.1, 0),
            (1.0, 0.0, 10),
            (1.0, 0.05, 10),
            (1.0, 0.1, 10),
        ]
    );
    let c = &cells[4];
    assert_eq!(c.successes, 9);
    let (lo, hi) = wilson_interval(9, 10, Z_95).unwrap();
    assert!((c.wilson_lo.unwrap() - lo).abs() < 1e-15 && (c.wilson_hi.unwrap() - hi).abs() < 1e-15);
    assert!((c.time_mean_s.unwrap() - 85.0).abs() < 1e-12);
    assert!(cells[2].success_rate.is_none());

    let limits = grid_latency_limits(&cells, &[0.5, 0.8]);
    assert_eq!(limits.len(), 4);
    // P_A = 0.9: 80% at 0 s, 50% at 50 ms, nothing at 100 ms (no runs).
    let l = &limits[0];
    assert_eq!(
        (l.pa_lo, l.level, l.eps_max_s, l.censored),
        (0.9, 0.5, Some(0.05), false)
    );
    assert_eq!(limits[1].eps_max_s, Some(0.0));
    // P_A = 1: 100%, 90%, 40%: 80% holds to 50 ms, 50% too.
    assert_eq!(limits[2].eps_max_s, Some(0.05));
    assert_eq!(limits[3].eps_max_s, Some(0.05));
    // Wilson: even 10/10 has a lower end of 0.72 < 0.8, so ten runs cannot
    // show 80% conservatively; the optimistic bound goes as far as 9/10
    // (upper end 0.98) and stops at 4/10 (upper end 0.69).
    assert_eq!(limits[3].eps_max_lo_s, None);
    assert_eq!(limits[3].eps_max_hi_s, Some(0.05));
}

#[test]
fn communicability_bins_widen_until_points_hold_the_minimum_count() {
    let rows: Vec<SampleRow> = (0..400_u32)
        .map(|i| {
            let p_a = 0.5 + 0.5 * f64::from(i % 100) / 99.0;
            let eps_s = 0.01 * f64::from(i % 7);
            row(u64::from(i), p_a, eps_s, i % 3 != 0)
        })
        .collect();
    let settings = EnvelopeSettings::default();
    let (width, table) = supported_communicability(&rows, &settings).unwrap();
    assert!(width > settings.comm_bin_width, "{width}");
    assert!(rows.len() as f64 / table.len() as f64 >= 20.0 || width >= 0.25);
    // With no minimum the paper's width stays.
    let loose = EnvelopeSettings {
        min_bin_count: 0,
        ..EnvelopeSettings::default()
    };
    let (width, _) = supported_communicability(&rows, &loose).unwrap();
    assert!((width - 0.02).abs() < 1e-15);
}
