//! `rpas margins`: the stability and delay margins of the LQR inner loop at
//! a design point: for the elevator, aileron and rudder loops (each broken
//! alone, the others closed), the lateral inputs delayed together and every
//! input delayed together (see `f16_control::margins`).

use anyhow::{Context, Result, bail};
use clap::Args;
use f16_control::margins::{InnerLoopMargins, MarginSettings, Margins, inner_loop_margins};
use f16_control::{DesignSettings, LqrGains, design};
use f16_dynamics::idx;
use serde_json::{Value, json};

use crate::design_cmd::{PointArgs, WeightArgs};
use crate::output::outln;

/// Flags of `rpas margins`.
#[derive(Debug, Args)]
pub(crate) struct MarginsArgs {
    /// The design point (default: the benchmark's, where the flown gains
    /// were designed: Stevens tables, 502 ft/s, 1000 ft).
    #[command(flatten)]
    point: PointArgs,
    /// LQR weights: with any of them the gains are designed at the point
    /// (as `rpas lqr` does); without, the flown gains (the Python
    /// benchmark's) are analysed.
    #[command(flatten)]
    weights: WeightArgs,
    /// Draw the Nyquist and Bode plots with the margins marked into this
    /// PNG (`.png`) or SVG (`.svg`) file.
    #[arg(long, value_name = "FILE")]
    plot: Option<String>,
}

/// One loop as JSON: the round-trip delay margin (the paper's `2 eps`) and
/// its `eps`, the phase and gain margins, the crossover.
fn loop_json(m: &Margins) -> Value {
    json!({
        "delay_margin_s": m.delay_margin_s,
        "eps_margin_s": m.delay_margin_s.map(|t| 0.5 * t),
        "phase_margin_deg": m.phase_margin_deg,
        "gain_margin_db": m.gain_margin_db,
        "crossover_rad_s": m.crossover_rad_s,
        "crossings": m.crossings.iter().map(|c| json!({
            "omega_rad_s": c.omega_rad_s,
            "phase_margin_deg": c.phase_margin_deg,
            "delay_s": c.delay_s,
        })).collect::<Vec<_>>(),
    })
}

/// The design, the gains analysed and their margins.
pub(crate) struct Analysis {
    pub(crate) settings: DesignSettings,
    pub(crate) gains: LqrGains,
    pub(crate) gains_label: &'static str,
    pub(crate) margins: InnerLoopMargins,
    pub(crate) linear: f16_dynamics::LinearModel,
    pub(crate) alpha_eq_rad: f64,
}

fn analyse(args: &MarginsArgs) -> Result<Analysis> {
    let p = &args.point;
    let settings = DesignSettings {
        aero: p.aero,
        vt_ftps: p.vt,
        alt_ft: p.alt,
        weights: args.weights.weights(),
        ..DesignSettings::default()
    };
    let d = design(&settings).context("LQR design at the design point failed")?;
    let (gains, gains_label) = if args.weights.any_given() {
        (d.gains, "designed")
    } else {
        (LqrGains::aerobench(), "flown")
    };
    let alpha = d.equilibrium.x[idx::ALPHA];
    let margins = inner_loop_margins(&d.linear, alpha, &gains, &MarginSettings::default())
        .context("margin analysis")?;
    Ok(Analysis {
        settings,
        gains,
        gains_label,
        margins,
        linear: d.linear,
        alpha_eq_rad: alpha,
    })
}

/// `rpas margins`.
pub(crate) fn run(args: &MarginsArgs) -> Result<()> {
    // Checked before the analysis (the figure's own check comes after it).
    if let Some(path) = &args.plot {
        let ext = std::path::Path::new(path)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !matches!(ext.as_deref(), Some("png" | "svg")) {
            bail!("--plot: {path}: the figure must be a .png or .svg file");
        }
    }
    let a = analyse(args)?;
    if let Some(path) = &args.plot {
        crate::margins_plot::draw(path, &a)?;
    }
    let p = &args.point;
    if p.json {
        let mut v = json!({
            "aero": p.aero.to_string(),
            "vt_ft_s": p.vt,
            "altitude_ft": p.alt,
            "gains": a.gains_label,
            "k_long": a.gains.k_long,
            "k_lat": a.gains.k_lat,
        });
        for (name, m) in a.margins.named() {
            v[name] = loop_json(m);
        }
        outln!("{}", serde_json::to_string_pretty(&v)?)?;
        return Ok(());
    }
    outln!(
        "Margins of the {} inner-loop gains at {} ft/s, {} ft ({} aerodynamics)",
        a.gains_label,
        p.vt,
        p.alt,
        a.settings.aero
    )?;
    outln!(
        "  {:<9} {:>15} {:>12} {:>14} {:>14} {:>16}",
        "loop",
        "delay margin",
        "eps margin",
        "phase margin",
        "gain margin",
        "crossover"
    )?;
    let opt = |v: Option<f64>, scale: f64, unit: &str| {
        v.map_or_else(|| "inf".to_string(), |x| format!("{:.1} {unit}", scale * x))
    };
    for (name, m) in a.margins.named() {
        outln!(
            "  {:<9} {:>15} {:>12} {:>14} {:>14} {:>16}",
            name,
            opt(m.delay_margin_s, 1e3, "ms"),
            opt(m.delay_margin_s, 0.5e3, "ms"),
            opt(m.phase_margin_deg, 1.0, "deg"),
            opt(m.gain_margin_db, 1.0, "dB"),
            opt(m.crossover_rad_s, 1.0, "rad/s"),
        )?;
    }
    outln!(
        "  (delay margin: the round-trip control delay 2 eps at which the linear closed loop becomes unstable; eps margin: half of it)"
    )?;
    Ok(())
}
