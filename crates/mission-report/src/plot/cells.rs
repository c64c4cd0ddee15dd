//! The cells of a grid design as a labelled map ([`cell_map`]): one square
//! per `(P_A, eps)` cell coloured by its success rate and labelled with the
//! rate, its Wilson interval and the number of runs.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{PlotError, draw_err, ensure_font};
use mission_analysis::envelope::GridCell;

/// The values of `f` over `cells`, sorted, without repeats.
fn axis(cells: &[GridCell], f: fn(&GridCell) -> f64) -> Vec<f64> {
    let mut v: Vec<f64> = cells.iter().map(f).collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| a.to_bits() == b.to_bits());
    v
}

/// The three lines of a cell's label: rate, Wilson interval, runs.
fn label(c: &GridCell) -> [String; 3] {
    match (c.success_rate, c.wilson_lo, c.wilson_hi) {
        (Some(r), Some(lo), Some(hi)) => [
            format!("{:.0}%", 100.0 * r),
            format!("[{:.0}, {:.0}]", 100.0 * lo, 100.0 * hi),
            format!("n = {}", c.count),
        ],
        _ => ["no runs".into(), String::new(), String::new()],
    }
}

/// Draws the cells of a grid design (as [`mission_analysis::envelope::grid_cells`]
/// orders them) into `stem.png/.svg`: columns are the latencies, rows the
/// availabilities, each cell coloured by its success rate (grey: no runs)
/// and labelled with the rate, its Wilson 95 % interval and its runs.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn cell_map(
    stem: &Path,
    cells: &[GridCell],
    title: &str,
    note: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let eps = axis(cells, |c| c.eps_s);
    let pa = axis(cells, |c| c.p_a);
    let find = |v: &[f64], x: f64| v.iter().position(|a| a.to_bits() == x.to_bits());
    #[allow(clippy::cast_precision_loss, reason = "a grid's size")]
    let (nx, ny) = (eps.len() as f64, pa.len() as f64);
    let size = (900, 650);
    both!(stem, size, |root| {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 20))
            .margin(14)
            .build_cartesian_2d(-1.3..nx, -0.8..ny)
            .map_err(|x| e(&x))?;
        let text = |s: String, at: (f64, f64), px: u32, c: RGBColor| {
            Text::new(
                s,
                at,
                ("sans-serif", px)
                    .into_font()
                    .color(&c)
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            )
        };
        for c in cells {
            let (Some(j), Some(i)) = (find(&eps, c.eps_s), find(&pa, c.p_a)) else {
                continue;
            };
            #[allow(clippy::cast_precision_loss, reason = "a grid's size")]
            let (x, y) = (j as f64, i as f64);
            let fill = c
                .success_rate
                .map_or(RGBColor(225, 225, 225), ViridisRGB::get_color);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x + 0.02, y + 0.02), (x + 0.98, y + 0.98)],
                    fill.filled(),
                )))
                .map_err(|x| e(&x))?;
            let ink = if c.success_rate.is_some_and(|r| r > 0.6) {
                BLACK
            } else {
                WHITE
            };
            let ink = if c.success_rate.is_none() { BLACK } else { ink };
            let lines = label(c);
            for (k, (line, px)) in lines.into_iter().zip([20, 14, 13]).enumerate() {
                #[allow(clippy::cast_precision_loss, reason = "three lines")]
                let dy = 0.72 - 0.22 * k as f64;
                chart
                    .draw_series(std::iter::once(text(line, (x + 0.5, y + dy), px, ink)))
                    .map_err(|x| e(&x))?;
            }
        }
        for (j, v) in eps.iter().enumerate() {
            #[allow(clippy::cast_precision_loss, reason = "a grid's size")]
            let x = j as f64 + 0.5;
            chart
                .draw_series(std::iter::once(text(
                    format!("{:.0} ms", 1e3 * v),
                    (x, -0.3),
                    15,
                    BLACK,
                )))
                .map_err(|x| e(&x))?;
        }
        for (i, v) in pa.iter().enumerate() {
            #[allow(clippy::cast_precision_loss, reason = "a grid's size")]
            let y = i as f64 + 0.5;
            chart
                .draw_series(std::iter::once(text(
                    format!("P_A = {v}"),
                    (-0.65, y),
                    15,
                    BLACK,
                )))
                .map_err(|x| e(&x))?;
        }
        chart
            .draw_series(std::iter::once(text(
                "one-way latency eps".into(),
                (0.5 * nx, -0.65),
                16,
                BLACK,
            )))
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
