//! The figure of one flight ([`flight_figure`]): overhead track with the
//! waypoints and their capture circles, altitude, angle of attack and
//! airspeed, the applied controls (throttle; elevator, aileron and rudder)
//! and the link mask `X(t)` against time.

use std::path::{Path, PathBuf};

use f16_dynamics::idx;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Chart, PlotError, draw_err, ensure_font};
use mission_sim::{Trajectory, TrajectoryRow};

/// Figure size, pixels.
const SIZE: (u32, u32) = (1400, 1500);

/// Line colour of a single-line panel, the track and the link mask
/// (matplotlib's tab10 blue).
const TAB_BLUE: RGBColor = RGBColor(31, 119, 180);
/// Line colour of the elevator (tab10 orange).
const TAB_ORANGE: RGBColor = RGBColor(255, 127, 14);
/// Line colour of the aileron (tab10 green).
const TAB_GREEN: RGBColor = RGBColor(44, 160, 44);
/// Line colour of the rudder and shade of the link's off spans (tab10 red).
const TAB_RED: RGBColor = RGBColor(214, 39, 40);

/// What the figure shows besides the trajectory.
#[derive(Debug, Clone, Copy)]
pub struct FlightFrame<'a> {
    /// The title (mission, configuration, outcome).
    pub title: &'a str,
    /// The waypoints `(east_ft, north_ft, alt_ft)`.
    pub waypoints_ft: &'a [(f64, f64, f64)],
    /// The capture range, ft (radius of the circles drawn).
    pub capture_range_ft: f64,
}

/// Draws the flight `traj` into `path`, a PNG or SVG file chosen by the
/// extension (`.png` or `.svg`, any case), and returns the path.
///
/// # Errors
/// [`PlotError::Draw`] naming the file for another extension, an empty
/// trajectory or a drawing/writing failure; [`PlotError::Font`] if the
/// embedded font is rejected.
pub fn flight_figure(
    path: &Path,
    frame: &FlightFrame<'_>,
    traj: &Trajectory,
) -> Result<PathBuf, PlotError> {
    let fail = |message: &str| PlotError::Draw {
        path: path.to_path_buf(),
        message: message.to_string(),
    };
    if traj.rows.is_empty() {
        return Err(fail("the trajectory has no samples"));
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    ensure_font()?;
    match ext.as_deref() {
        Some("png") => {
            let area = BitMapBackend::new(path, SIZE).into_drawing_area();
            draw(&area, frame, traj).map_err(draw_err(path))?;
            area.present().map_err(draw_err(path))?;
        }
        Some("svg") => {
            let area = SVGBackend::new(path, SIZE).into_drawing_area();
            draw(&area, frame, traj).map_err(draw_err(path))?;
            area.present().map_err(draw_err(path))?;
        }
        _ => return Err(fail("the figure must be a .png or .svg file")),
    }
    Ok(path.to_path_buf())
}

/// The range of the finite values of `it`, padded by 5% on each side
/// (`(0, 1)` if there is none, `±1` around a single value).
fn extent(it: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = it
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-9 {
        (lo - 1.0, hi + 1.0)
    } else {
        let m = 0.05 * (hi - lo);
        (lo - m, hi + m)
    }
}

/// One line of a time panel.
struct Line {
    /// Legend label.
    label: &'static str,
    /// Line colour.
    colour: RGBColor,
    /// Samples `(t_s, value)`.
    points: Vec<(f64, f64)>,
}

/// A drawing error as text.
fn err(x: &dyn std::fmt::Display) -> String {
    x.to_string()
}

/// A panel of lines against time over `0..t_hi`, with a legend when there
/// are several lines.
fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    y_desc: &str,
    t_hi: f64,
    lines: &[Line],
    y_range: Option<(f64, f64)>,
) -> Result<(), String> {
    let (y_lo, y_hi) =
        y_range.unwrap_or_else(|| extent(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1))));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..t_hi, y_lo..y_hi)
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .x_desc("Time (s)")
        .y_desc(y_desc)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|x| err(&x))?;
    for l in lines {
        let c = l.colour;
        chart
            .draw_series(LineSeries::new(
                l.points.iter().copied(),
                c.stroke_width(if lines.len() > 1 { 1 } else { 2 }),
            ))
            .map_err(|x| err(&x))?
            .label(l.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3)));
    }
    if lines.len() > 1 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|x| err(&x))?;
    }
    Ok(())
}

/// The samples `(t_s, g(row))` of the trajectory `rows`.
fn series(rows: &[TrajectoryRow], g: impl Fn(&TrajectoryRow) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.t_s, g(r))).collect()
}

/// The whole figure: title, the six panels in three rows of two, the link
/// mask across the bottom.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    f: &FlightFrame<'_>,
    traj: &Trajectory,
) -> Result<(), String> {
    let rows = &traj.rows;
    let t_hi = rows.last().map_or(1.0, |r| r.t_s).max(1e-3);
    root.fill(&WHITE).map_err(|x| err(&x))?;
    let root = root
        .titled(f.title, ("sans-serif", 22))
        .map_err(|x| err(&x))?;
    let (body, mask_area) = root.split_vertically(SIZE.1 * 4 / 5 - 30);
    let panels = body.split_evenly((3, 2));
    let [overhead, altitude, alpha, airspeed, throttle, surfaces] = panels.as_slice() else {
        return Err("unexpected panel layout".to_string());
    };
    overhead_panel(overhead, f, rows)?;
    altitude_panel(altitude, f, rows, t_hi)?;
    state_panels(alpha, airspeed, rows, t_hi)?;
    control_panels(throttle, surfaces, rows, t_hi)?;
    mask_panel(&mask_area, rows, t_hi)
}

/// The east and north ranges of the overhead track in an area of
/// `(w_px, h_px)` pixels: the track and the waypoints padded by 1.5 capture
/// ranges, the narrower range widened to the plotting area's aspect ratio
/// so that both axes have the same scale and the capture circles stay
/// round.
fn overhead_ranges(
    (w_px, h_px): (u32, u32),
    f: &FlightFrame<'_>,
    rows: &[TrajectoryRow],
) -> ((f64, f64), (f64, f64)) {
    let pad = 1.5 * f.capture_range_ft;
    let (e_lo, e_hi) = extent(
        rows.iter()
            .map(|r| r.x[idx::EAST])
            .chain(f.waypoints_ft.iter().flat_map(|w| [w.0 - pad, w.0 + pad])),
    );
    let (n_lo, n_hi) = extent(
        rows.iter()
            .map(|r| r.x[idx::NORTH])
            .chain(f.waypoints_ft.iter().flat_map(|w| [w.1 - pad, w.1 + pad])),
    );
    let aspect = f64::from(w_px.saturating_sub(75 + 24).max(1))
        / f64::from(h_px.saturating_sub(45 + 24 + 30).max(1));
    let (we, wn) = (e_hi - e_lo, n_hi - n_lo);
    if we / wn < aspect {
        let grow = 0.5 * (wn * aspect - we);
        ((e_lo - grow, e_hi + grow), (n_lo, n_hi))
    } else {
        let grow = 0.5 * (we / aspect - wn);
        ((e_lo, e_hi), (n_lo - grow, n_hi + grow))
    }
}

/// The overhead track (north against east) with the waypoints' capture
/// circles and labels, the start (blue dot) and the end (black dot).
fn overhead_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &FlightFrame<'_>,
    rows: &[TrajectoryRow],
) -> Result<(), String> {
    let ((e_lo, e_hi), (n_lo, n_hi)) = overhead_ranges(area.dim_in_pixel(), f, rows);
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
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|x| err(&x))?;
    capture_circles(&mut top, f)?;
    top.draw_series(LineSeries::new(
        rows.iter().map(|r| (r.x[idx::EAST], r.x[idx::NORTH])),
        BLUE.stroke_width(2),
    ))
    .map_err(|x| err(&x))?;
    if let (Some(a), Some(b)) = (rows.first(), rows.last()) {
        top.draw_series([
            Circle::new((a.x[idx::EAST], a.x[idx::NORTH]), 6, BLUE.filled()),
            Circle::new((b.x[idx::EAST], b.x[idx::NORTH]), 6, BLACK.filled()),
        ])
        .map_err(|x| err(&x))?;
    }
    Ok(())
}

/// Each waypoint's capture circle (48 chords) and its label `WPk` on the
/// overhead chart.
fn capture_circles<DB: DrawingBackend>(
    top: &mut Chart<'_, DB>,
    f: &FlightFrame<'_>,
) -> Result<(), String> {
    for (k, w) in f.waypoints_ft.iter().enumerate() {
        top.draw_series(std::iter::once(PathElement::new(
            (0..=48)
                .map(|j| {
                    let a = f64::from(j) / 48.0 * std::f64::consts::TAU;
                    (
                        w.0 + f.capture_range_ft * a.cos(),
                        w.1 + f.capture_range_ft * a.sin(),
                    )
                })
                .collect::<Vec<_>>(),
            RED.stroke_width(2),
        )))
        .map_err(|x| err(&x))?;
        top.draw_series(std::iter::once(Text::new(
            format!("WP{}", k + 1),
            (w.0 + f.capture_range_ft, w.1 + f.capture_range_ft),
            ("sans-serif", 15).into_font().color(&RED),
        )))
        .map_err(|x| err(&x))?;
    }
    Ok(())
}

/// Altitude against time, with the waypoints' altitudes as thin lines.
fn altitude_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &FlightFrame<'_>,
    rows: &[TrajectoryRow],
    t_hi: f64,
) -> Result<(), String> {
    let (a_lo, a_hi) = extent(
        rows.iter()
            .map(|r| r.x[idx::ALT])
            .chain(f.waypoints_ft.iter().map(|w| w.2)),
    );
    let mut side = ChartBuilder::on(area)
        .caption("Altitude", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..t_hi, a_lo..a_hi)
        .map_err(|x| err(&x))?;
    side.configure_mesh()
        .x_desc("Time (s)")
        .y_desc("Altitude (ft)")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|x| err(&x))?;
    for w in f.waypoints_ft {
        side.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, w.2), (t_hi, w.2)],
            RED.mix(0.4).stroke_width(1),
        )))
        .map_err(|x| err(&x))?;
    }
    side.draw_series(LineSeries::new(
        series(rows, |r| r.x[idx::ALT]),
        BLUE.stroke_width(2),
    ))
    .map_err(|x| err(&x))?;
    Ok(())
}

/// The angle of attack and the true airspeed against time.
fn state_panels<DB: DrawingBackend>(
    alpha: &DrawingArea<DB, Shift>,
    airspeed: &DrawingArea<DB, Shift>,
    rows: &[TrajectoryRow],
    t_hi: f64,
) -> Result<(), String> {
    time_panel(
        alpha,
        "Angle of attack",
        "alpha (deg)",
        t_hi,
        &[Line {
            label: "alpha",
            colour: TAB_BLUE,
            points: series(rows, |r| r.x[idx::ALPHA].to_degrees()),
        }],
        None,
    )?;
    time_panel(
        airspeed,
        "Airspeed",
        "True airspeed (ft/s)",
        t_hi,
        &[Line {
            label: "vt",
            colour: TAB_BLUE,
            points: series(rows, |r| r.x[idx::VT]),
        }],
        None,
    )
}

/// The applied controls against time: the throttle, and the elevator,
/// aileron and rudder together.
fn control_panels<DB: DrawingBackend>(
    throttle: &DrawingArea<DB, Shift>,
    surfaces: &DrawingArea<DB, Shift>,
    rows: &[TrajectoryRow],
    t_hi: f64,
) -> Result<(), String> {
    time_panel(
        throttle,
        "Throttle (applied)",
        "Throttle (fraction, 0..1)",
        t_hi,
        &[Line {
            label: "throttle",
            colour: TAB_BLUE,
            points: series(rows, |r| r.control[idx::THROTTLE]),
        }],
        Some((-0.05, 1.05)),
    )?;
    time_panel(
        surfaces,
        "Control surfaces (applied)",
        "Deflection (deg)",
        t_hi,
        &[
            Line {
                label: "elevator",
                colour: TAB_ORANGE,
                points: series(rows, |r| r.control[idx::ELEVATOR]),
            },
            Line {
                label: "aileron",
                colour: TAB_GREEN,
                points: series(rows, |r| r.control[idx::AILERON]),
            },
            Line {
                label: "rudder",
                colour: TAB_RED,
                points: series(rows, |r| r.control[idx::RUDDER]),
            },
        ],
        None,
    )
}

/// The link mask `X(t)` as a step function (each sample holds until the
/// next), with the spans where the link is off shaded.
fn mask_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rows: &[TrajectoryRow],
    t_hi: f64,
) -> Result<(), String> {
    let mut steps = Vec::with_capacity(2 * rows.len());
    for (k, r) in rows.iter().enumerate() {
        let v = f64::from(u8::from(r.link_on));
        steps.push((r.t_s, v));
        if let Some(next) = rows.get(k + 1) {
            steps.push((next.t_s, v));
        }
    }
    let mut mask = ChartBuilder::on(area)
        .caption(
            "Link mask X(t) (1 = commands arrive, 0 = lost)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..t_hi, -0.15..1.15)
        .map_err(|x| err(&x))?;
    mask.configure_mesh()
        .x_desc("Time (s)")
        .y_desc("X(t)")
        .y_labels(3)
        .y_label_formatter(&|v: &f64| {
            if v.abs() < 1e-9 {
                "0 off".to_string()
            } else if (v - 1.0).abs() < 1e-9 {
                "1 on".to_string()
            } else {
                String::new()
            }
        })
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|x| err(&x))?;
    // Shade the spans where the link is off, then draw the step line.
    mask.draw_series(rows.windows(2).filter(|w| !w[0].link_on).map(|w| {
        Rectangle::new(
            [(w[0].t_s, 0.0), (w[1].t_s, 1.0)],
            TAB_RED.mix(0.2).filled(),
        )
    }))
    .map_err(|x| err(&x))?;
    mask.draw_series(LineSeries::new(steps, TAB_BLUE.stroke_width(2)))
        .map_err(|x| err(&x))?;
    Ok(())
}
