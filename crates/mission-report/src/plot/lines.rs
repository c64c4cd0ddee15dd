//! The communicability plots ([`communicability_plot`]): success rate and
//! completion time against `P_comm`, one line per latency interval, each
//! with its 95 % band.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use super::{PlotError, draw_err, ensure_font};
use mission_analysis::envelope::{CommRow, Z_95};

/// Fewest runs for a point of the communicability plots.
const MIN_POINT_RUNS: u64 = 5;

/// One panel of the communicability plots.
struct Panel<'a> {
    /// The table.
    rows: &'a [CommRow],
    /// The latency intervals `(lo, hi)` (s), one line each.
    intervals: &'a [(f64, f64)],
    /// Success (true) or completion time (false).
    success: bool,
    /// The `P_comm` axis.
    x: (f64, f64),
    /// The value axis.
    y: (f64, f64),
    /// The panel's caption.
    caption: String,
}

/// A point of `r` on the success panel: `(P_comm, rate %, Wilson lo %, hi %)`.
fn success_point(r: &CommRow) -> Option<(f64, f64, f64, f64)> {
    Some((
        r.p_comm_mean,
        100.0 * r.success_rate,
        100.0 * r.wilson_lo,
        100.0 * r.wilson_hi,
    ))
}

/// A point of `r` on the time panel: `(P_comm, mean, mean -/+ z sd / sqrt(k))`
/// over the `k` successful runs, if there are at least [`MIN_POINT_RUNS`].
fn time_point(r: &CommRow) -> Option<(f64, f64, f64, f64)> {
    if r.successes < MIN_POINT_RUNS {
        return None;
    }
    let mean = r.time_mean_s?;
    #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
    let half = r
        .time_std_s
        .map_or(0.0, |sd| Z_95 * sd / (r.successes as f64).sqrt());
    Some((r.p_comm_mean, mean, mean - half, mean + half))
}

/// One panel: per interval, the band as a translucent polygon, the line and
/// its points; the legend on the success panel.
fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel<'_>) -> Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(&p.caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(p.x.0..p.x.1, p.y.0..p.y.1)
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("Communicability P_comm")
        .y_desc(if p.success {
            "Mission success rate (%)"
        } else {
            "Mean completion time (s)"
        })
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|x| e(&x))?;
    let n = p.intervals.len().max(2);
    for (k, (lo, hi)) in p.intervals.iter().enumerate() {
        #[allow(clippy::cast_precision_loss, reason = "a few intervals")]
        let c = ViridisRGB::get_color(0.9 * k as f64 / (n - 1) as f64);
        let pts: Vec<(f64, f64, f64, f64)> = p
            .rows
            .iter()
            .filter(|r| r.eps_lo_s.to_bits() == lo.to_bits() && r.count >= MIN_POINT_RUNS)
            .filter_map(if p.success { success_point } else { time_point })
            .collect();
        let band: Vec<(f64, f64)> = pts
            .iter()
            .map(|q| (q.0, q.3.min(p.y.1)))
            .chain(pts.iter().rev().map(|q| (q.0, q.2.max(p.y.0))))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, c.mix(0.15).filled())))
            .map_err(|x| e(&x))?;
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|q| (q.0, q.1)),
                c.stroke_width(2),
            ))
            .map_err(|x| e(&x))?
            .label(format!("eps in ({lo:.2}, {hi:.2}] s"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3)));
        chart
            .draw_series(pts.iter().map(|q| Circle::new((q.0, q.1), 3, c.filled())))
            .map_err(|x| e(&x))?;
    }
    if p.success {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|x| e(&x))?;
    }
    Ok(())
}

/// The range of the time panel: the bands of every drawn point, padded.
fn time_range(rows: &[CommRow]) -> (f64, f64) {
    let (lo, hi) = rows
        .iter()
        .filter(|r| r.count >= MIN_POINT_RUNS)
        .filter_map(time_point)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
            (a.min(q.2), b.max(q.3))
        });
    if lo.is_finite() && hi > lo {
        (lo - 1.0, hi + 1.0)
    } else {
        (0.0, 200.0)
    }
}

/// The communicability plots: success rate (%) with its Wilson 95 % band
/// and mean completion time (s) with its normal 95 % band
/// (`mean -/+ 1.96 sd / sqrt(k)` over the `k` successful runs) against
/// `P_comm`, one line per latency interval (points of at least 5 runs, 5
/// successful ones for the times),
/// into `stem.png/.svg`.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn communicability_plot(
    stem: &Path,
    rows: &[CommRow],
    tau_msg_s: f64,
    note: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut intervals: Vec<(f64, f64)> = rows.iter().map(|r| (r.eps_lo_s, r.eps_hi_s)).collect();
    intervals.dedup_by(|a, b| a.0.to_bits() == b.0.to_bits());
    let pc_lo = rows
        .iter()
        .map(|r| r.p_comm_lo)
        .fold(1.0_f64, f64::min)
        .max(0.0);
    let size = (1000, 900);
    let panels = [
        Panel {
            rows,
            intervals: &intervals,
            success: true,
            x: (pc_lo, 1.0),
            y: (0.0, 100.0),
            caption: format!(
                "Mission success vs communicability (tau_msg = {tau_msg_s:.4} s), Wilson 95% bands"
            ),
        },
        Panel {
            rows,
            intervals: &intervals,
            success: false,
            x: (pc_lo, 1.0),
            y: time_range(rows),
            caption: "Completion time of successful runs vs communicability, 95% bands".into(),
        },
    ];
    both!(stem, size, |root| {
        root.fill(&WHITE).map_err(|x| x.to_string())?;
        let (top, bottom) = root.split_vertically(size.1 / 2);
        panel(&top, &panels[0])?;
        panel(&bottom, &panels[1])?;
        if !note.is_empty() {
            root.draw(&Text::new(
                note.to_string(),
                (10, i32::try_from(size.1).unwrap_or(600) - 20),
                ("sans-serif", 15).into_font().color(&RED),
            ))
            .map_err(|x| x.to_string())?;
        }
        Ok(())
    })
}
