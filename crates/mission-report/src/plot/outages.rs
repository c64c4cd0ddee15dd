//! The outage-length figure of a replayed link ([`outage_figure`]): the
//! measured survival function `P(T_off > d)` of its outages against the
//! exponential law of the same mean, the paper's Markov link's outage law.

use std::path::{Path, PathBuf};

use mission_analysis::envelope::MeasuredSummary;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotError, draw_err, ensure_font};

/// Figure size, pixels.
const SIZE: (u32, u32) = (1000, 620);

/// Draws the outage lengths of `m` into `stem.png` and `stem.svg`: the
/// empirical `P(T_off > d)` as steps with a point per outage (log-log),
/// and `exp(-d / mean)`, dashed. `title` names the sweep.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn outage_figure(
    stem: &Path,
    m: &MeasuredSummary,
    title: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    both!(stem, SIZE, |root| {
        draw(root, m, title)?;
        Ok(())
    })
}

fn err(x: &dyn std::fmt::Display) -> String {
    x.to_string()
}

/// `(d_k, P(T_off > d_k))` just below each sorted outage `d_k`: `(n - k) /
/// n` of the outages are at least `d_k` long.
fn survival(sorted: &[f64]) -> Vec<(f64, f64)> {
    let n = sorted.len() as f64;
    sorted
        .iter()
        .enumerate()
        .map(|(k, &d)| (d, (n - k as f64) / n))
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    m: &MeasuredSummary,
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|x| err(&x))?;
    let d = &m.outage_durations_s;
    let positive: Vec<f64> = d.iter().copied().filter(|&x| x > 0.0).collect();
    let (lo, hi) = match (positive.first(), positive.last()) {
        (Some(&a), Some(&b)) => ((a / 2.0).max(1e-4), (b * 2.0).max(a * 10.0)),
        _ => (0.01, 10.0),
    };
    let n = positive.len().max(1) as f64;
    let y_lo = (0.5 / n).min(0.1);
    let caption = format!(
        "{title}: outage lengths of the measured link ({} outages, {} log{})",
        m.outages,
        m.logs,
        if m.logs == 1 { "" } else { "s" }
    );
    // Probabilities on a log10 axis with labels in plain numbers.
    let lg = f64::log10;
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 19))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((lo..hi).log_scale(), lg(y_lo)..lg(1.2))
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .x_desc("outage length d (s)")
        .y_desc("P(outage > d)")
        .y_label_formatter(&|v| format!("{:.3}", 10f64.powf(*v)))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|x| err(&x))?;
    let blue = RGBColor(31, 119, 180);
    let points: Vec<(f64, f64)> = survival(&positive)
        .into_iter()
        .map(|(x, y)| (x, lg(y)))
        .collect();
    let mut steps = Vec::with_capacity(2 * points.len());
    for (k, &(x, y)) in points.iter().enumerate() {
        if k > 0 {
            steps.push((x, points[k - 1].1));
        }
        steps.push((x, y));
    }
    chart
        .draw_series(LineSeries::new(steps, blue.stroke_width(2)))
        .map_err(|x| err(&x))?
        .label(format!(
            "measured: mean {:.3} s, median {:.3} s, 95 % {:.3} s, longest {:.3} s",
            m.mean_outage_s, m.median_outage_s, m.p95_outage_s, m.max_outage_s
        ))
        .legend(move |(x, y)| Circle::new((x + 9, y), 4, blue.filled()));
    chart
        .draw_series(points.iter().map(|&p| Circle::new(p, 3, blue.filled())))
        .map_err(|x| err(&x))?;
    if m.mean_outage_s > 0.0 {
        let red = RGBColor(214, 39, 40);
        let k = 200;
        let curve: Vec<(f64, f64)> = (0..=k)
            .map(|j| lo * (hi / lo).powf(f64::from(j) / f64::from(k)))
            .map(|x| (x, (-x / m.mean_outage_s).exp()))
            .filter(|&(_, y)| y >= y_lo)
            .map(|(x, y)| (x, lg(y)))
            .collect();
        chart
            .draw_series(DashedLineSeries::new(curve, 6, 4, red.stroke_width(2)))
            .map_err(|x| err(&x))?
            .label("exponential of the same mean (the Markov link's outage law)")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], red));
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

#[cfg(test)]
mod tests {
    use super::survival;

    #[test]
    fn the_survival_steps_down_by_one_outage_at_each() {
        assert_eq!(
            survival(&[0.5, 1.0, 2.0, 4.0]),
            vec![(0.5, 1.0), (1.0, 0.75), (2.0, 0.5), (4.0, 0.25)]
        );
    }
}
