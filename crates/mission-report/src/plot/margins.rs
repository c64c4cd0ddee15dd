//! The margins figure of `rpas margins` ([`margins_figure`]): the Nyquist
//! plot of each loop's eigenvalue loci with the unit circle, the critical
//! point `-1` and the gain crossovers marked, beside the Bode magnitude and
//! phase with the crossover frequencies and their delay margins.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotError, draw_err, ensure_font};

/// Figure size, pixels.
const SIZE: (u32, u32) = (1500, 900);

/// One loop's frequency response for the figure.
#[derive(Debug, Clone, PartialEq)]
pub struct LociCurve {
    /// The loop's name (`elevator`, `lateral`, ...).
    pub label: String,
    /// The frequencies, rad/s, increasing.
    pub omega_rad_s: Vec<f64>,
    /// The loci `(re, im)`: `loci[i][k]` is locus `i` at `omega_rad_s[k]`.
    pub loci: Vec<Vec<(f64, f64)>>,
    /// The gain crossovers: `(omega_rad_s, phase_margin_deg, delay_s)`.
    pub crossings: Vec<(f64, f64, f64)>,
}

/// Draws the margins figure of `curves` into `path` (`.png` or `.svg`,
/// by extension) and returns the path.
///
/// # Errors
/// [`PlotError::Draw`] naming the file for another extension, no curve or a
/// drawing failure; [`PlotError::Font`].
pub fn margins_figure(
    path: &Path,
    title: &str,
    curves: &[LociCurve],
) -> Result<PathBuf, PlotError> {
    let fail = |message: &str| PlotError::Draw {
        path: path.to_path_buf(),
        message: message.to_string(),
    };
    if curves.iter().all(|c| c.omega_rad_s.is_empty()) {
        return Err(fail("no frequency response to draw"));
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    ensure_font()?;
    match ext.as_deref() {
        Some("png") => {
            let area = BitMapBackend::new(path, SIZE).into_drawing_area();
            draw(&area, title, curves).map_err(draw_err(path))?;
            area.present().map_err(draw_err(path))?;
        }
        Some("svg") => {
            let area = SVGBackend::new(path, SIZE).into_drawing_area();
            draw(&area, title, curves).map_err(draw_err(path))?;
            area.present().map_err(draw_err(path))?;
        }
        _ => return Err(fail("the figure must be a .png or .svg file")),
    }
    Ok(path.to_path_buf())
}

/// The Nyquist plot's real and imaginary ranges.
const NYQUIST_RE: (f64, f64) = (-2.5, 1.5);
const NYQUIST_IM: (f64, f64) = (-2.0, 2.0);

/// The runs of consecutive points of `locus` inside the ranges.
fn runs_inside(locus: &[(f64, f64)], re: (f64, f64), im: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside = |&(x, y): &(f64, f64)| x >= re.0 && x <= re.1 && y >= im.0 && y <= im.1;
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current = Vec::new();
    for p in locus {
        if inside(p) {
            current.push(*p);
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// The colour of curve `k`.
fn colour(k: usize) -> RGBColor {
    const COLOURS: [RGBColor; 5] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
    ];
    COLOURS[k % COLOURS.len()]
}

fn err(x: &dyn std::fmt::Display) -> String {
    x.to_string()
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[LociCurve],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|x| err(&x))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|x| err(&x))?;
    let (left, right) = root.split_horizontally(SIZE.0 / 2);
    nyquist(&left, curves)?;
    let (mag, phase) = right.split_vertically((SIZE.1 - 40) / 2);
    bode_magnitude(&mag, curves)?;
    bode_phase(&phase, curves)
}

/// The Nyquist plane near the critical point.
fn nyquist<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[LociCurve],
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .caption(
            "Nyquist: eigenvalue loci of L(j omega), unit circle, -1",
            ("sans-serif", 17),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(NYQUIST_RE.0..NYQUIST_RE.1, NYQUIST_IM.0..NYQUIST_IM.1)
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .x_desc("Re")
        .y_desc("Im")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|x| err(&x))?;
    let circle: Vec<(f64, f64)> = (0..=360)
        .map(|d| f64::from(d).to_radians())
        .map(|a| (a.cos(), a.sin()))
        .collect();
    chart
        .draw_series(LineSeries::new(circle, BLACK.mix(0.4)))
        .map_err(|x| err(&x))?;
    chart
        .draw_series(std::iter::once(Cross::new(
            (-1.0, 0.0),
            7,
            BLACK.stroke_width(2),
        )))
        .map_err(|x| err(&x))?;
    for (k, c) in curves.iter().enumerate() {
        let col = colour(k);
        for (i, locus) in c.loci.iter().enumerate() {
            // Only the runs of the locus inside the view: the chart would
            // draw points outside it on its border.
            for run in runs_inside(locus, NYQUIST_RE, NYQUIST_IM) {
                chart
                    .draw_series(LineSeries::new(run, col.stroke_width(2)))
                    .map_err(|x| err(&x))?;
            }
            if i == 0 {
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(|x| err(&x))?
                    .label(legend_label(c))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(3))
                    });
            }
        }
        for &(_, pm_deg, _) in &c.crossings {
            // The crossing on the unit circle: at phase pm - 180 deg.
            let a = (pm_deg - 180.0).to_radians();
            chart
                .draw_series(std::iter::once(Circle::new(
                    (a.cos(), a.sin()),
                    5,
                    col.filled(),
                )))
                .map_err(|x| err(&x))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|x| err(&x))?;
    Ok(())
}

/// A curve's legend entry: its name and its critical crossover (the one
/// with the smallest delay margin).
fn legend_label(c: &LociCurve) -> String {
    c.crossings
        .iter()
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .map_or_else(
            || format!("{}: no crossover", c.label),
            |&(w, pm, d)| {
                format!(
                    "{}: {w:.1} rad/s, PM {pm:.0} deg, delay {:.1} ms",
                    c.label,
                    1e3 * d
                )
            },
        )
}

/// The frequency range shown: the crossovers' decade span, widened.
fn omega_range(curves: &[LociCurve]) -> (f64, f64) {
    let ws = curves.iter().flat_map(|c| c.crossings.iter().map(|x| x.0));
    let (lo, hi) = ws.fold((f64::INFINITY, 0.0_f64), |(a, b), w| (a.min(w), b.max(w)));
    if lo.is_finite() && hi > 0.0 {
        (lo / 100.0, hi * 100.0)
    } else {
        (1e-2, 1e3)
    }
}

fn bode_magnitude<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[LociCurve],
) -> Result<(), String> {
    let (w0, w1) = omega_range(curves);
    let mut chart = ChartBuilder::on(area)
        .caption("Bode: |lambda| (dB)", ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d((w0..w1).log_scale(), -60.0..60.0)
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .y_desc("dB")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|x| err(&x))?;
    chart
        .draw_series(LineSeries::new(vec![(w0, 0.0), (w1, 0.0)], BLACK.mix(0.5)))
        .map_err(|x| err(&x))?;
    for (k, c) in curves.iter().enumerate() {
        let col = colour(k);
        for locus in &c.loci {
            let pts = c
                .omega_rad_s
                .iter()
                .zip(locus)
                .filter(|(w, _)| (w0..=w1).contains(*w))
                .map(|(&w, &(re, im))| (w, (20.0 * re.hypot(im).log10()).clamp(-60.0, 60.0)));
            chart
                .draw_series(LineSeries::new(pts, col.stroke_width(2)))
                .map_err(|x| err(&x))?;
        }
        for &(w, _, _) in &c.crossings {
            chart
                .draw_series(std::iter::once(Circle::new((w, 0.0), 4, col.filled())))
                .map_err(|x| err(&x))?;
        }
    }
    Ok(())
}

fn bode_phase<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[LociCurve],
) -> Result<(), String> {
    let (w0, w1) = omega_range(curves);
    let mut chart = ChartBuilder::on(area)
        .caption(
            "Bode: arg lambda (deg), phase margins at the crossovers",
            ("sans-serif", 17),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d((w0..w1).log_scale(), -360.0..180.0)
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .x_desc("omega (rad/s)")
        .y_desc("deg")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|x| err(&x))?;
    chart
        .draw_series(LineSeries::new(
            vec![(w0, -180.0), (w1, -180.0)],
            BLACK.mix(0.5),
        ))
        .map_err(|x| err(&x))?;
    for (k, c) in curves.iter().enumerate() {
        let col = colour(k);
        for locus in &c.loci {
            let pts: Vec<(f64, f64)> = c
                .omega_rad_s
                .iter()
                .zip(locus)
                .filter(|(w, _)| (w0..=w1).contains(*w))
                .map(|(&w, &(re, im))| (w, im.atan2(re).to_degrees()))
                .map(|(w, p)| (w, if p > 90.0 { p - 360.0 } else { p }))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, col.stroke_width(2)))
                .map_err(|x| err(&x))?;
        }
        for &(w, pm, _) in &c.crossings {
            // The phase margin: from -180 deg up to the locus's phase.
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(w, -180.0), (w, pm - 180.0)],
                    col.stroke_width(2),
                )))
                .map_err(|x| err(&x))?;
        }
    }
    Ok(())
}
