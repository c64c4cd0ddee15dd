//! The maximum tolerable latency against availability
//! ([`latency_limit_plot`]): per level, the fitted surface's curve with its
//! band and the binned estimates with their Wilson bounds.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::{PlotError, draw_err, ensure_font};
use mission_analysis::envelope::LatencyLimitRow;
use mission_analysis::surface::SurfaceLimit;

/// The colour of the `k`-th level.
fn level_colour(k: usize) -> RGBColor {
    const COLOURS: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(23, 190, 207),
    ];
    COLOURS[k % COLOURS.len()]
}

/// The levels of `rows` and `surface`, sorted, without repeats.
fn levels_of(rows: &[LatencyLimitRow], surface: &[SurfaceLimit]) -> Vec<f64> {
    let mut levels: Vec<f64> = rows
        .iter()
        .map(|r| r.level)
        .chain(surface.iter().map(|s| s.level))
        .collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup_by(|a, b| a.to_bits() == b.to_bits());
    levels
}

/// The surface's curve of one level as runs of consecutive points where it
/// is defined: `(P_A, estimate, lower, upper)` (a missing bound is 0).
fn surface_runs(surface: &[SurfaceLimit], level: f64) -> Vec<Vec<(f64, f64, f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64, f64, f64)>> = vec![Vec::new()];
    for s in surface
        .iter()
        .filter(|s| s.level.to_bits() == level.to_bits())
    {
        let (Some(e), Some(run)) = (s.eps_max_s, runs.last_mut()) else {
            runs.push(Vec::new());
            continue;
        };
        run.push((
            s.p_a,
            e,
            s.eps_max_lo_s.unwrap_or(0.0),
            s.eps_max_hi_s.unwrap_or(e),
        ));
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// The availability axis: from a tenth of the range below the lowest
/// availability where some level's estimate (binned or fitted) is reached,
/// to the highest; the whole range if none is.
fn x_range(rows: &[LatencyLimitRow], surface: &[SurfaceLimit]) -> (f64, f64) {
    let all = rows
        .iter()
        .flat_map(|r| [r.pa_lo, r.pa_hi])
        .chain(surface.iter().map(|s| s.p_a));
    let (lo_all, hi) = all.fold((1.0_f64, 0.0_f64), |(a, b), x| (a.min(x), b.max(x)));
    let reached = rows
        .iter()
        .filter(|r| r.eps_max_s.is_some())
        .map(|r| r.pa_lo)
        .chain(
            surface
                .iter()
                .filter(|s| s.eps_max_s.is_some())
                .map(|s| s.p_a),
        );
    let lo = reached.fold(f64::INFINITY, f64::min) - 0.1 * (hi - lo_all);
    let lo = if lo.is_finite() {
        lo.max(lo_all)
    } else {
        lo_all
    };
    if hi > lo {
        let pad = 0.02 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        (lo - 0.01, lo + 0.01)
    }
}

/// The maximum tolerable latency against availability, one colour per
/// level: the fitted surface's estimate (line) with its band (shaded, from
/// the band's lower and upper surfaces), and the binned estimates `rows`
/// (points at the band centres) with their Wilson-based bounds (bars), into
/// `stem.png/.svg`; `eps_max_s` tops the latency axis, and the availability
/// axis starts where some level is first reached.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn latency_limit_plot(
    stem: &Path,
    rows: &[LatencyLimitRow],
    surface: &[SurfaceLimit],
    eps_max_s: f64,
    note: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let levels = levels_of(rows, surface);
    let (pa_lo, pa_hi) = x_range(rows, surface);
    let top_ms = 1e3 * eps_max_s.max(1e-6) * 1.05;
    let size = (900, 620);
    both!(stem, size, |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Maximum tolerable latency: fitted surface (line, 95% band) and bins (Wilson bounds)",
                ("sans-serif", 18),
            )
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(75)
            .build_cartesian_2d(pa_lo..pa_hi, 0.0..top_ms)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("Availability P_A")
            .y_desc("Largest latency eps with success >= level (ms)")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(|x| e(&x))?;
        for (k, &level) in levels.iter().enumerate() {
            let c = level_colour(k);
            for run in surface_runs(surface, level) {
                let band: Vec<(f64, f64)> = run
                    .iter()
                    .map(|q| (q.0, 1e3 * q.3))
                    .chain(run.iter().rev().map(|q| (q.0, 1e3 * q.2)))
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))
                    .map_err(|x| e(&x))?;
                chart
                    .draw_series(LineSeries::new(
                        run.iter().map(|q| (q.0, 1e3 * q.1)),
                        c.stroke_width(2),
                    ))
                    .map_err(|x| e(&x))?;
            }
            let mine = rows.iter().filter(|r| r.level.to_bits() == level.to_bits());
            let bars: Vec<(f64, f64, f64)> = mine
                .clone()
                .filter_map(|r| {
                    let x = 0.5 * (r.pa_lo + r.pa_hi);
                    let hi = r.eps_max_hi_s?;
                    Some((x, 1e3 * r.eps_max_lo_s.unwrap_or(0.0), 1e3 * hi))
                })
                .collect();
            chart
                .draw_series(bars.iter().map(|&(x, lo, hi)| {
                    PathElement::new(vec![(x, lo), (x, hi)], c.stroke_width(2))
                }))
                .map_err(|x| e(&x))?;
            chart
                .draw_series(mine.filter_map(|r| {
                    let x = 0.5 * (r.pa_lo + r.pa_hi);
                    r.eps_max_s
                        .map(|v| Circle::new((x, 1e3 * v), 4, c.filled()))
                }))
                .map_err(|x| e(&x))?
                .label(format!("success >= {:.0}%", 100.0 * level))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|x| e(&x))?;
        if !note.is_empty() {
            root.draw(&Text::new(
                note.to_string(),
                (10, i32::try_from(size.1).unwrap_or(600) - 20),
                ("sans-serif", 15).into_font().color(&RED),
            ))
            .map_err(|x| e(&x))?;
        }
        Ok(())
    })
}
