//! The latency-scan figure of the report ([`latency_scan_plot`]):
//! completion time and outcome against the one-way latency `eps` for each
//! configuration, the linear margins marked, and the fraction of the flight
//! with the aileron at a limit.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotError, draw_err, ensure_font};

/// Figure size, pixels.
const SIZE: (u32, u32) = (1200, 900);

/// One configuration's scan: `(eps_s, completion_time_s, failure reason,
/// aileron-at-limit fraction)` per latency.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanSeries {
    /// The configuration (e.g. `remote-pilot`).
    pub label: String,
    /// The latencies flown and what happened.
    pub points: Vec<(f64, Option<f64>, Option<&'static str>, f64)>,
}

/// A vertical line at a latency.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanMarker {
    /// What it marks.
    pub label: String,
    /// Where, s.
    pub eps_s: f64,
    /// Drawn dashed (else solid).
    pub dashed: bool,
}

/// Draws the scan into `stem.png` and `stem.svg`.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn latency_scan_plot(
    stem: &Path,
    series: &[ScanSeries],
    markers: &[ScanMarker],
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let area = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw(&area, series, markers).map_err(draw_err(&png))?;
        area.present().map_err(draw_err(&png))?;
    }
    {
        let area = SVGBackend::new(&svg, SIZE).into_drawing_area();
        draw(&area, series, markers).map_err(draw_err(&svg))?;
        area.present().map_err(draw_err(&svg))?;
    }
    Ok(vec![png, svg])
}

fn err(x: &dyn std::fmt::Display) -> String {
    x.to_string()
}

/// The colour of series `k`.
fn colour(k: usize) -> RGBColor {
    [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
    ][k % 3]
}

/// The colour of a failure reason's cross.
fn reason_colour(reason: &str) -> RGBColor {
    match reason {
        "time-limit" => RGBColor(255, 127, 14),
        "envelope" => RGBColor(148, 103, 189),
        "ground-impact" => RGBColor(140, 86, 75),
        _ => RGBColor(127, 127, 127),
    }
}

/// The latency range (s) and the completion-time range (s) drawn.
fn ranges(series: &[ScanSeries]) -> ((f64, f64), (f64, f64)) {
    let eps_hi = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold(0.0_f64, f64::max)
        .max(1e-3);
    let times = series
        .iter()
        .flat_map(|s| s.points.iter().filter_map(|p| p.1));
    let (lo, hi) = times.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
        (a.min(t), b.max(t))
    });
    let t = if lo.is_finite() {
        let pad = (0.1 * (hi - lo)).max(0.5);
        (lo - 2.0 * pad, hi + pad)
    } else {
        (0.0, 1.0)
    };
    ((0.0, eps_hi * 1.02), t)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[ScanSeries],
    markers: &[ScanMarker],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|x| err(&x))?;
    let (top, bottom) = root.split_vertically(SIZE.1 * 2 / 3);
    let ((e0, e1), (t0, t1)) = ranges(series);
    let mut chart = ChartBuilder::on(&top)
        .caption(
            "P_A = 1 latency scan: completion time, failures and linear margins",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(1e3 * e0..1e3 * e1, t0..t1)
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .y_desc("completion time (s)")
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|x| err(&x))?;
    let fail_y = |k: usize| {
        #[allow(clippy::cast_precision_loss, reason = "a few series")]
        let row = k as f64;
        t0 + (0.04 + 0.06 * row) * (t1 - t0)
    };
    // The first series is drawn last, on top of the others where they
    // coincide (the remote pilot's dots over the remote autopilot's).
    for (k, s) in series.iter().enumerate().rev() {
        let col = colour(k);
        chart
            .draw_series(
                s.points
                    .iter()
                    .filter_map(|p| p.1.map(|t| Circle::new((1e3 * p.0, t), 3, col.filled()))),
            )
            .map_err(|x| err(&x))?;
        let y = fail_y(k);
        chart
            .draw_series(s.points.iter().filter_map(|p| {
                p.2.map(|r| Cross::new((1e3 * p.0, y), 4, reason_colour(r).stroke_width(2)))
            }))
            .map_err(|x| err(&x))?;
    }
    for (k, m) in markers.iter().enumerate() {
        let c = [RGBColor(0, 0, 0), RGBColor(90, 90, 90)][k % 2];
        let x = 1e3 * m.eps_s;
        let style = c.stroke_width(2);
        if m.dashed {
            let n = 24;
            let segs = (0..n).step_by(2).map(move |i| {
                let f = |j: i32| t0 + (t1 - t0) * f64::from(j) / f64::from(n);
                PathElement::new(vec![(x, f(i)), (x, f(i + 1))], style)
            });
            chart.draw_series(segs).map_err(|x| err(&x))?;
        } else {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, t0), (x, t1)],
                    style,
                )))
                .map_err(|x| err(&x))?;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{} = {:.1} ms", m.label, x),
                (
                    x + 0.4,
                    t1 - (t1 - t0) * (0.04 + 0.05 * f64::from(u8::try_from(k).unwrap_or(0))),
                ),
                ("sans-serif", 12).into_font().color(&c),
            )))
            .map_err(|x| err(&x))?;
    }
    saturation_panel(&bottom, series, (e0, e1), markers)
}

fn saturation_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[ScanSeries],
    (e0, e1): (f64, f64),
    markers: &[ScanMarker],
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(1e3 * e0..1e3 * e1, 0.0..100.0)
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .x_desc("one-way latency eps (ms)")
        .y_desc("aileron at a limit (% of flight)")
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|x| err(&x))?;
    for (k, s) in series.iter().enumerate() {
        let col = colour(k);
        chart
            .draw_series(LineSeries::new(
                s.points.iter().map(|p| (1e3 * p.0, 100.0 * p.3)),
                col.stroke_width(2),
            ))
            .map_err(|x| err(&x))?
            .label(format!(
                "{}: completion time (dots, above), aileron at a limit (line)",
                s.label
            ))
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, col.filled()));
    }
    // The failure reasons of the crosses above (one row per configuration,
    // in the order of the series).
    let mut reasons: Vec<&str> = series
        .iter()
        .flat_map(|s| s.points.iter().filter_map(|p| p.2))
        .collect();
    reasons.sort_unstable();
    reasons.dedup();
    for r in reasons {
        let c = reason_colour(r);
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(|x| err(&x))?
            .label(format!(
                "failed: {r} (crosses above, one row per configuration)"
            ))
            .legend(move |(x, y)| Cross::new((x + 9, y), 4, c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|x| err(&x))?;
    for m in markers {
        let x = 1e3 * m.eps_s;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x, 0.0), (x, 100.0)],
                BLACK.mix(0.5),
            )))
            .map_err(|x| err(&x))?;
    }
    Ok(())
}
