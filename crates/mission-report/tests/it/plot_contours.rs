//! Marching squares on fields with known contours, and figure files.

use approx::assert_relative_eq;
use mission_analysis::envelope::{Z_95, histogram};
use mission_report::plot::{Field, MapKind, heatmap, marching_squares};
use mission_sweep::{SampleResult, SampleRow, SampleSpec};

fn grid(n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

#[test]
fn contours_of_a_plane_lie_exactly_on_the_level_line() {
    let xs = grid(11, 0.0, 0.1);
    let ys = grid(9, 0.5, 1.0);
    let f = |x: f64, y: f64| 300.0 * x + 80.0 * y;
    let z: Vec<f64> = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| f(x, y)))
        .collect();
    for level in [50.0, 70.0, 90.0] {
        let segs = marching_squares(&xs, &ys, &z, level);
        assert!(!segs.is_empty(), "level {level}");
        for s in &segs {
            for &(x, y) in s {
                assert_relative_eq!(f(x, y), level, epsilon = 1e-9);
            }
        }
    }
    // A level outside the field's range gives nothing.
    assert!(marching_squares(&xs, &ys, &z, 500.0).is_empty());
}

#[test]
fn contour_of_a_peak_is_a_closed_loop_around_it() {
    let xs = grid(21, -1.0, 1.0);
    let ys = grid(21, -1.0, 1.0);
    let z: Vec<f64> = ys
        .iter()
        .flat_map(|&y| xs.iter().map(move |&x| 1.0 - (x * x + y * y)))
        .collect();
    // Radius sqrt(0.3): no grid point lies exactly on the level.
    let segs = marching_squares(&xs, &ys, &z, 0.7);
    assert!(segs.len() >= 16);
    // Every end point is shared by exactly two segments: a closed loop.
    #[allow(clippy::cast_possible_truncation)]
    let key = |p: (f64, f64)| ((p.0 * 1e9).round() as i64, (p.1 * 1e9).round() as i64);
    let mut ends = std::collections::HashMap::new();
    for s in &segs {
        for &p in s {
            *ends.entry(key(p)).or_insert(0) += 1;
            let r = (p.0 * p.0 + p.1 * p.1).sqrt();
            assert!((r - 0.3_f64.sqrt()).abs() < 0.01, "r = {r}");
        }
    }
    assert!(ends.values().all(|&n| n == 2), "{ends:?}");
}

#[test]
fn nan_cells_are_skipped() {
    let xs = grid(3, 0.0, 1.0);
    let ys = grid(2, 0.0, 1.0);
    let z = [0.0, 1.0, f64::NAN, 0.0, 1.0, 2.0];
    let segs = marching_squares(&xs, &ys, &z, 0.5);
    assert_eq!(segs.len(), 1);
    // Halfway between x = 0 (z = 0) and x = 0.5 (z = 1).
    assert_relative_eq!(segs[0][0].0, 0.25);
}

#[test]
fn heatmap_writes_a_png_and_an_svg_with_embedded_text() {
    let rows: Vec<SampleRow> = (0..400u32)
        .map(|i| {
            let p_a = 0.5 + 0.5 * f64::from(i % 20) / 19.0;
            let eps_s = 0.1 * f64::from(i / 20) / 19.0;
            SampleRow {
                spec: SampleSpec {
                    index: u64::from(i),
                    p_a,
                    eps_s,
                    master_seed: 0,
                },
                result: SampleResult {
                    success: p_a > 0.6 + 3.0 * eps_s,
                    completion_time_s: Some(80.0),
                    failure_reason: None,
                    end_time_s: 80.0,
                    waypoints_reached: 4,
                    min_altitude_ft: 3800.0,
                    link_off_fraction: 0.0,
                },
            }
        })
        .collect();
    let h = histogram(&rows, (0.5, 1.0), (0.0, 0.1), 10, 10, Z_95);
    let dir = std::env::temp_dir().join(format!("rpas-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let files = heatmap(
        &dir.join("s"),
        &Field::success_percent(&h),
        MapKind::SuccessPercent,
        "Test",
        "",
    )
    .unwrap();
    assert_eq!(files.len(), 2);
    let png = std::fs::read(&files[0]).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(&files[1]).unwrap();
    assert!(svg.contains("One-way latency eps (s)") && svg.contains("Availability P_A"));
    assert!(svg.contains("50%"), "contour labels in percent");
}
