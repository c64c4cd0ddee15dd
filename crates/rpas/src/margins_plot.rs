//! `rpas margins --plot`: the frequency responses of the inner loop's
//! loops, drawn by `mission_report::plot::margins_figure`.

use std::path::Path;

use anyhow::{Context, Result};
use f16_control::margins::{FeedbackLoop, Margins, inner_loops};
use mission_report::plot::{LociCurve, margins_figure};

use crate::margins_cmd::Analysis;

/// The curve of one loop on a logarithmic grid of 1e-3..1e4 rad/s.
fn curve(label: &str, lp: &FeedbackLoop, m: &Margins) -> Result<LociCurve> {
    let omega: Vec<f64> = (0..=1400)
        .map(|k| 10f64.powf(-3.0 + f64::from(k) / 200.0))
        .collect();
    let loci = lp.loci_over(&omega).context("frequency response")?;
    let branches = loci.first().map_or(0, Vec::len);
    Ok(LociCurve {
        label: label.to_string(),
        loci: (0..branches)
            .map(|i| loci.iter().map(|l| (l[i].re, l[i].im)).collect())
            .collect(),
        omega_rad_s: omega,
        crossings: m
            .crossings
            .iter()
            .map(|c| (c.omega_rad_s, c.phase_margin_deg, c.delay_s))
            .collect(),
    })
}

/// Draws the Nyquist and Bode plots of the analysis into `path`.
pub(crate) fn draw(path: &str, a: &Analysis) -> Result<()> {
    let (long, lat) = inner_loops(&a.linear, a.alpha_eq_rad, &a.gains)?;
    let m = &a.margins;
    let curves = [
        curve("elevator", &long, &m.elevator)?,
        curve("aileron (rudder closed)", &lat.broken_at(0)?, &m.aileron)?,
        curve("rudder (aileron closed)", &lat.broken_at(1)?, &m.rudder)?,
        curve("lateral (both delayed)", &lat, &m.lateral)?,
    ];
    let title = format!(
        "Inner-loop margins, {} gains at {} ft/s, {} ft ({}): all inputs delayed tolerate {}",
        a.gains_label,
        a.settings.vt_ftps,
        a.settings.alt_ft,
        a.settings.aero,
        m.all.delay_margin_s.map_or_else(
            || "any delay".to_string(),
            |t| format!("{:.1} ms (eps {:.1} ms)", 1e3 * t, 0.5e3 * t)
        )
    );
    margins_figure(Path::new(path), &title, &curves).context("--plot")?;
    Ok(())
}
