//! Trajectory figures: overhead track (east, north) and altitude against
//! time for a few runs, with the waypoints, their capture circles and each
//! run's outcome marked at its end (filled circle: success, cross:
//! failure).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use super::{Chart, PlotError, draw_err, ensure_font};

/// One run to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Legend label (e.g. `P_A = 1, eps = 0.064 s: success 75.8 s`).
    pub label: String,
    /// Whether the mission was completed.
    pub success: bool,
    /// Samples `(t_s, east_ft, north_ft, altitude_ft)`.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// The smallest and largest of `it` (infinite if it is empty).
fn extent(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    })
}

/// Draws `tracks` over the waypoints `(east_ft, north_ft, alt_ft)` into
/// `stem.png` and `stem.svg`: overhead on the left, altitude against time
/// on the right.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn track_figure(
    stem: &Path,
    title: &str,
    waypoints_ft: &[(f64, f64, f64)],
    capture_range_ft: f64,
    tracks: &[Track],
    note: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let size = (1400u32, 700u32);
    let pts = || tracks.iter().flat_map(|t| t.points.iter());
    let pad = 1.5 * capture_range_ft;
    let (e_lo, e_hi) = extent(pts().map(|p| p.1).chain(waypoints_ft.iter().map(|w| w.0)));
    let (n_lo, n_hi) = extent(pts().map(|p| p.2).chain(waypoints_ft.iter().map(|w| w.1)));
    let (a_lo, a_hi) = extent(pts().map(|p| p.3).chain(waypoints_ft.iter().map(|w| w.2)));
    let (_, t_hi) = extent(pts().map(|p| p.0));
    let (e_lo, e_hi) = (e_lo - pad, e_hi + pad);
    let (n_lo, n_hi) = (n_lo - pad, n_hi + pad);
    let (a_lo, a_hi) = (a_lo - 100.0, a_hi + 100.0);
    let t_hi = if t_hi.is_finite() { t_hi + 1.0 } else { 10.0 };
    let frame = Frame {
        title,
        size,
        x: (e_lo, e_hi),
        y: (n_lo, n_hi),
        alt: (a_lo, a_hi),
        t_hi,
        pad,
        waypoints_ft,
        capture_range_ft,
        tracks,
        note,
    };
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let area = BitMapBackend::new(&png, size).into_drawing_area();
        draw(&area, &frame).map_err(draw_err(&png))?;
        area.present().map_err(draw_err(&png))?;
    }
    {
        let area = SVGBackend::new(&svg, size).into_drawing_area();
        draw(&area, &frame).map_err(draw_err(&svg))?;
        area.present().map_err(draw_err(&svg))?;
    }
    Ok(vec![png, svg])
}

/// The corner of the overhead plot for the legend: the one whose box (the
/// legend's size, estimated as 45% of the width and 4% of the height per
/// run) covers no waypoint label and the fewest track points; ties go to
/// the upper left.
fn legend_corner(
    (x_lo, x_hi): (f64, f64),
    (y_lo, y_hi): (f64, f64),
    waypoints_ft: &[(f64, f64, f64)],
    tracks: &[Track],
) -> SeriesLabelPosition {
    #[allow(clippy::cast_precision_loss, reason = "a handful of runs")]
    let rows = tracks.len() as f64;
    let (w, h) = (
        0.45 * (x_hi - x_lo),
        (0.04 * rows + 0.03).min(0.9) * (y_hi - y_lo),
    );
    let corners = [
        (
            SeriesLabelPosition::UpperLeft,
            (x_lo, x_lo + w),
            (y_hi - h, y_hi),
        ),
        (
            SeriesLabelPosition::UpperRight,
            (x_hi - w, x_hi),
            (y_hi - h, y_hi),
        ),
        (
            SeriesLabelPosition::LowerLeft,
            (x_lo, x_lo + w),
            (y_lo, y_lo + h),
        ),
        (
            SeriesLabelPosition::LowerRight,
            (x_hi - w, x_hi),
            (y_lo, y_lo + h),
        ),
    ];
    let inside = |(a, b): (f64, f64), (c, d): (f64, f64), x: f64, y: f64| {
        (a..=b).contains(&x) && (c..=d).contains(&y)
    };
    let cost = |xs: (f64, f64), ys: (f64, f64)| {
        let wps = waypoints_ft
            .iter()
            .filter(|p| inside(xs, ys, p.0, p.1))
            .count();
        let pts = tracks
            .iter()
            .flat_map(|t| t.points.iter())
            .filter(|p| inside(xs, ys, p.1, p.2))
            .count();
        (wps, pts)
    };
    let mut best = (SeriesLabelPosition::UpperLeft, (usize::MAX, usize::MAX));
    for (pos, xs, ys) in corners {
        let c = cost(xs, ys);
        if c < best.1 {
            best = (pos, c);
        }
    }
    best.0
}

/// What [`draw`] needs besides the drawing area.
struct Frame<'a> {
    /// The figure's title.
    title: &'a str,
    /// Figure size, pixels.
    size: (u32, u32),
    /// East range of the overhead track, ft.
    x: (f64, f64),
    /// North range of the overhead track, ft.
    y: (f64, f64),
    /// Altitude range, ft.
    alt: (f64, f64),
    /// End of the time axis, s.
    t_hi: f64,
    /// Offset of the waypoint labels east of the waypoints, ft.
    pad: f64,
    /// The waypoints `(east_ft, north_ft, alt_ft)`.
    waypoints_ft: &'a [(f64, f64, f64)],
    /// The capture range, ft (radius of the circles drawn).
    capture_range_ft: f64,
    /// The runs.
    tracks: &'a [Track],
    /// A note printed in red above the key to the end markers when not
    /// empty.
    note: &'a str,
}

/// A drawing error as text.
fn err(x: &dyn std::fmt::Display) -> String {
    x.to_string()
}

/// The colour of run `k` of `n` runs: viridis from 0 to 0.85.
#[allow(clippy::cast_precision_loss, reason = "a handful of runs")]
fn track_colour(k: usize, n: usize) -> RGBColor {
    let n = n.max(2);
    ViridisRGB::get_color(0.85 * k as f64 / (n - 1) as f64)
}

/// The whole figure: title, overhead track on the left, altitude against
/// time on the right, the legend and the notes.
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &Frame<'_>) -> Result<(), String> {
    root.fill(&WHITE).map_err(|x| err(&x))?;
    let root = root
        .titled(f.title, ("sans-serif", 22))
        .map_err(|x| err(&x))?;
    let (left, right) = root.split_horizontally(f.size.0 / 2);
    let mut top = overhead_chart(&left, f)?;
    let mut side = altitude_chart(&right, f)?;
    draw_waypoints(&mut top, &mut side, f)?;
    draw_tracks(&mut top, &mut side, f)?;
    let corner = legend_corner(f.x, f.y, f.waypoints_ft, f.tracks);
    top.configure_series_labels()
        .position(corner)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|x| err(&x))?;
    draw_notes(&right, f)
}

/// The overhead chart (north against east) with its axes drawn.
fn overhead_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    f: &Frame<'_>,
) -> Result<Chart<'a, DB>, String> {
    let ((e_lo, e_hi), (n_lo, n_hi)) = (f.x, f.y);
    let mut top = ChartBuilder::on(area)
        .caption("Overhead track", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(e_lo..e_hi, n_lo..n_hi)
        .map_err(|x| err(&x))?;
    top.configure_mesh()
        .x_desc("East (ft)")
        .y_desc("North (ft)")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|x| err(&x))?;
    Ok(top)
}

/// The altitude chart (altitude against time) with its axes drawn.
fn altitude_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    f: &Frame<'_>,
) -> Result<Chart<'a, DB>, String> {
    let (a_lo, a_hi) = f.alt;
    let mut side = ChartBuilder::on(area)
        .caption("Altitude", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..f.t_hi, a_lo..a_hi)
        .map_err(|x| err(&x))?;
    side.configure_mesh()
        .x_desc("Time (s)")
        .y_desc("Altitude (ft)")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|x| err(&x))?;
    Ok(side)
}

/// Each waypoint: its capture circle (48 chords) and label `WPk` overhead,
/// its altitude as a thin line on the altitude chart.
fn draw_waypoints<DB: DrawingBackend>(
    top: &mut Chart<'_, DB>,
    side: &mut Chart<'_, DB>,
    f: &Frame<'_>,
) -> Result<(), String> {
    let (capture_range_ft, pad, t_hi) = (f.capture_range_ft, f.pad, f.t_hi);
    for (k, w) in f.waypoints_ft.iter().enumerate() {
        top.draw_series(std::iter::once(PathElement::new(
            (0..=48)
                .map(|j| {
                    let a = f64::from(j) / 48.0 * std::f64::consts::TAU;
                    (
                        w.0 + capture_range_ft * a.cos(),
                        w.1 + capture_range_ft * a.sin(),
                    )
                })
                .collect::<Vec<_>>(),
            RED.stroke_width(2),
        )))
        .map_err(|x| err(&x))?;
        top.draw_series(std::iter::once(Text::new(
            format!("WP{}", k + 1),
            (w.0 + pad, w.1),
            ("sans-serif", 15).into_font().color(&RED),
        )))
        .map_err(|x| err(&x))?;
        side.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, w.2), (t_hi, w.2)],
            RED.mix(0.35).stroke_width(1),
        )))
        .map_err(|x| err(&x))?;
    }
    Ok(())
}

/// Each run on both charts (labelled on the overhead one for the legend),
/// its outcome marked at its end: a filled circle for a success, a cross
/// for a failure.
fn draw_tracks<DB: DrawingBackend>(
    top: &mut Chart<'_, DB>,
    side: &mut Chart<'_, DB>,
    f: &Frame<'_>,
) -> Result<(), String> {
    for (k, t) in f.tracks.iter().enumerate() {
        let c = track_colour(k, f.tracks.len());
        top.draw_series(LineSeries::new(
            t.points.iter().map(|p| (p.1, p.2)),
            c.stroke_width(2),
        ))
        .map_err(|x| err(&x))?
        .label(t.label.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3)));
        side.draw_series(LineSeries::new(
            t.points.iter().map(|p| (p.0, p.3)),
            c.stroke_width(2),
        ))
        .map_err(|x| err(&x))?;
        if let Some(&(tt, east, north, alt)) = t.points.last() {
            if t.success {
                top.draw_series(std::iter::once(Circle::new((east, north), 7, c.filled())))
                    .map_err(|x| err(&x))?;
                side.draw_series(std::iter::once(Circle::new((tt, alt), 7, c.filled())))
                    .map_err(|x| err(&x))?;
            } else {
                top.draw_series(std::iter::once(Cross::new(
                    (east, north),
                    9,
                    c.stroke_width(3),
                )))
                .map_err(|x| err(&x))?;
                side.draw_series(std::iter::once(Cross::new((tt, alt), 9, c.stroke_width(3))))
                    .map_err(|x| err(&x))?;
            }
        }
    }
    Ok(())
}

/// The key to the end markers and, when not empty, the note, at the bottom
/// of the altitude side.
fn draw_notes<DB: DrawingBackend>(
    right: &DrawingArea<DB, Shift>,
    f: &Frame<'_>,
) -> Result<(), String> {
    right
        .draw(&Text::new(
            "end of run: filled circle = success, cross = failure",
            (90, i32::try_from(f.size.1).unwrap_or(700) - 115),
            ("sans-serif", 14),
        ))
        .map_err(|x| err(&x))?;
    if !f.note.is_empty() {
        right
            .draw(&Text::new(
                f.note.to_string(),
                (90, i32::try_from(f.size.1).unwrap_or(700) - 135),
                ("sans-serif", 14).into_font().color(&RED),
            ))
            .map_err(|x| err(&x))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_avoids_waypoints_and_tracks() {
        let track = |pts: Vec<(f64, f64)>| Track {
            label: String::new(),
            success: true,
            points: pts.into_iter().map(|(e, n)| (0.0, e, n, 4000.0)).collect(),
        };
        // A waypoint in the upper left: not there.
        let c = legend_corner((0.0, 10.0), (0.0, 10.0), &[(1.0, 9.9, 0.0)], &[]);
        assert!(!matches!(c, SeriesLabelPosition::UpperLeft));
        // A track along the top edge and the left edge: the lower right.
        let along: Vec<(f64, f64)> = (0..=100)
            .map(|k| (0.1 * f64::from(k), 9.9))
            .chain((0..=100).map(|k| (0.1, 0.1 * f64::from(k))))
            .collect();
        let c = legend_corner((0.0, 10.0), (0.0, 10.0), &[], &[track(along)]);
        assert!(matches!(c, SeriesLabelPosition::LowerRight), "{c:?}");
        // Nothing in the way: the upper left.
        let c = legend_corner((0.0, 10.0), (0.0, 10.0), &[], &[]);
        assert!(matches!(c, SeriesLabelPosition::UpperLeft));
    }
}
