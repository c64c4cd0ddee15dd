//! `rpas trim` and `rpas lqr`: steady-flight trim of the F-16 and the
//! benchmark's LQR inner-loop design at a chosen point and weights.

use anyhow::{Context, Result};
use clap::Args;
use f16_control::{DesignSettings, LqrWeights, design};
use f16_dynamics::{AeroModel, F16, F16Settings, TrimCondition, TrimSettings, TrimTarget, trim};
use serde_json::json;

use crate::output::outln;

fn parse_aero(s: &str) -> std::result::Result<AeroModel, String> {
    s.parse::<AeroModel>()
        .map_err(|_| format!("expected `stevens`, `stevens-nasa` or `morelli`, got `{s}`"))
}

fn parse_finite(s: &str) -> std::result::Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("not a number: {e}"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("must be finite, got {}", rcp_metrics::Compact(v)))
    }
}

fn parse_diag<const N: usize>(s: &str) -> std::result::Result<[f64; N], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .map_err(|e| format!("`{t}` is not a number: {e}"))
        })
        .collect::<std::result::Result<_, _>>()?;
    let arr: [f64; N] = v
        .try_into()
        .map_err(|v: Vec<f64>| format!("expected {N} comma-separated values, got {}", v.len()))?;
    if let Some(bad) = arr.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(format!(
            "every weight must be finite and >= 0, got {}",
            rcp_metrics::Compact(*bad)
        ));
    }
    Ok(arr)
}

/// Where to trim: the flags shared by `rpas trim` and `rpas lqr`.
#[derive(Debug, Args)]
pub(crate) struct PointArgs {
    /// True airspeed, ft/s.
    #[arg(long, value_name = "FT_S", default_value_t = 502.0, value_parser = parse_finite, allow_hyphen_values = true)]
    pub(crate) vt: f64,
    /// Altitude, ft.
    #[arg(long, value_name = "FT", default_value_t = 1000.0, value_parser = parse_finite, allow_hyphen_values = true)]
    pub(crate) alt: f64,
    /// Aerodynamic model: stevens (tables, AeroBench's transcription),
    /// stevens-nasa (the tables as NASA's NESC check cases publish them) or
    /// morelli (polynomials).
    #[arg(long, value_name = "MODEL", default_value = "stevens", value_parser = parse_aero)]
    pub(crate) aero: AeroModel,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Flags of `rpas trim`.
#[derive(Debug, Args)]
pub(crate) struct TrimArgs {
    #[command(flatten)]
    point: PointArgs,
    /// Steady climb at this flight-path angle, deg (default: level flight).
    #[arg(long, value_name = "DEG", value_parser = parse_finite, allow_hyphen_values = true,
          conflicts_with_all = ["turn_rate_deg_s", "pull_up_rate_deg_s"])]
    gamma_deg: Option<f64>,
    /// Coordinated level turn at this turn rate, deg/s.
    #[arg(long, value_name = "DEG_S", value_parser = parse_finite, allow_hyphen_values = true,
          conflicts_with = "pull_up_rate_deg_s")]
    turn_rate_deg_s: Option<f64>,
    /// Steady pull-up at this pitch rate, deg/s.
    #[arg(long, value_name = "DEG_S", value_parser = parse_finite, allow_hyphen_values = true)]
    pull_up_rate_deg_s: Option<f64>,
}

pub(crate) fn run_trim(args: &TrimArgs) -> Result<()> {
    let p = &args.point;
    let model = F16::new(F16Settings {
        aero: p.aero,
        ..F16Settings::default()
    })?;
    let condition = match (
        args.gamma_deg,
        args.turn_rate_deg_s,
        args.pull_up_rate_deg_s,
    ) {
        (Some(g), _, _) => TrimCondition::Climb {
            gamma_rad: g.to_radians(),
        },
        (_, Some(w), _) => TrimCondition::Turn {
            turn_rate_radps: w.to_radians(),
        },
        (_, _, Some(q)) => TrimCondition::PullUp {
            pitch_rate_radps: q.to_radians(),
        },
        _ => TrimCondition::WingsLevel,
    };
    let target = TrimTarget {
        vt_ftps: p.vt,
        alt_ft: p.alt,
        condition,
    };
    let t = trim(&model, &target, &TrimSettings::default()).context("trim failed")?;
    let (s, c) = (&t.state, &t.control);
    if p.json {
        let v = json!({
            "aero": p.aero.to_string(),
            "aero_data": p.aero.description(),
            "vt_ft_s": s.vt_ftps,
            "altitude_ft": s.alt_ft,
            "alpha_rad": s.alpha_rad,
            "beta_rad": s.beta_rad,
            "phi_rad": s.phi_rad,
            "theta_rad": s.theta_rad,
            "p_rad_s": s.p_radps,
            "q_rad_s": s.q_radps,
            "r_rad_s": s.r_radps,
            "power": s.power,
            "throttle": c.throttle,
            "elevator_deg": c.elevator_deg,
            "aileron_deg": c.aileron_deg,
            "rudder_deg": c.rudder_deg,
            "residual": t.residual_norm,
            "iterations": t.iterations,
            "active_bounds": t.active_bounds,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        outln!(
            "Trim of the F-16 ({} aerodynamics) at {} ft/s, {} ft, {:?}",
            p.aero,
            p.vt,
            p.alt,
            condition
        )?;
        outln!("  data        {}", p.aero.description())?;
        outln!(
            "  alpha       {:>16.10} rad ({:.6} deg)",
            s.alpha_rad,
            s.alpha_rad.to_degrees()
        )?;
        outln!("  beta        {:>16.10} rad", s.beta_rad)?;
        outln!("  phi         {:>16.10} rad", s.phi_rad)?;
        outln!("  theta       {:>16.10} rad", s.theta_rad)?;
        outln!("  throttle    {:>16.10}", c.throttle)?;
        outln!("  elevator    {:>16.10} deg", c.elevator_deg)?;
        outln!("  aileron     {:>16.10} deg", c.aileron_deg)?;
        outln!("  rudder      {:>16.10} deg", c.rudder_deg)?;
        outln!("  power       {:>16.10} %", s.power)?;
        outln!(
            "  residual    {:>16.3e} after {} iterations",
            t.residual_norm,
            t.iterations
        )?;
    }
    Ok(())
}

/// The LQR weight flags of `rpas lqr` and `rpas margins`.
#[derive(Debug, Args)]
pub(crate) struct WeightArgs {
    /// Diagonal of Q_long on (alpha, q, int_e_Nz), comma separated
    /// (default 1000,0,1500).
    #[arg(long, value_name = "Q1,Q2,Q3", value_parser = parse_diag::<3>)]
    q_long: Option<[f64; 3]>,
    /// R_long on the elevator (default 1).
    #[arg(long, value_name = "R", value_parser = parse_diag::<1>)]
    r_long: Option<[f64; 1]>,
    /// Diagonal of Q_lat on (beta, p, r, int_e_ps, int_e_Nyr), comma
    /// separated (default 0,0,0,1200,3000).
    #[arg(long, value_name = "Q1,..,Q5", value_parser = parse_diag::<5>)]
    q_lat: Option<[f64; 5]>,
    /// Diagonal of R_lat on (aileron, rudder), comma separated (default
    /// 1,1).
    #[arg(long, value_name = "R1,R2", value_parser = parse_diag::<2>)]
    r_lat: Option<[f64; 2]>,
}

impl WeightArgs {
    /// The weights, the benchmark's design script's where not given.
    pub(crate) fn weights(&self) -> LqrWeights {
        let d = LqrWeights::default();
        LqrWeights {
            q_long: self.q_long.unwrap_or(d.q_long),
            r_long: self.r_long.map_or(d.r_long, |r| r[0]),
            q_lat: self.q_lat.unwrap_or(d.q_lat),
            r_lat: self.r_lat.unwrap_or(d.r_lat),
        }
    }

    /// Whether any weight was given.
    pub(crate) fn any_given(&self) -> bool {
        self.q_long.is_some()
            || self.r_long.is_some()
            || self.q_lat.is_some()
            || self.r_lat.is_some()
    }
}

/// Flags of `rpas lqr`.
#[derive(Debug, Args)]
pub(crate) struct LqrArgs {
    #[command(flatten)]
    point: PointArgs,
    #[command(flatten)]
    weights: WeightArgs,
}

pub(crate) fn run_lqr(args: &LqrArgs) -> Result<()> {
    let p = &args.point;
    let settings = DesignSettings {
        aero: p.aero,
        vt_ftps: p.vt,
        alt_ft: p.alt,
        weights: args.weights.weights(),
        ..DesignSettings::default()
    };
    let w = settings.weights;
    let d = design(&settings).context("LQR design failed")?;
    let poles = |s: &f16_control::CareSolution| -> Vec<[f64; 2]> {
        s.closed_loop_eigenvalues
            .iter()
            .map(|l| [l.re, l.im])
            .collect()
    };
    if p.json {
        let v = json!({
            "aero": p.aero.to_string(),
            "aero_data": p.aero.description(),
            "vt_ft_s": p.vt,
            "altitude_ft": p.alt,
            "k_long": [d.gains.k_long],
            "k_lat": d.gains.k_lat,
            "q_long": w.q_long,
            "r_long": [w.r_long],
            "q_lat": w.q_lat,
            "r_lat": w.r_lat,
            "trim": {
                "alpha_rad": d.trim.state.alpha_rad,
                "throttle": d.trim.control.throttle,
                "elevator_deg": d.trim.control.elevator_deg,
                "power": d.trim.state.power,
                "residual": d.trim.residual_norm,
            },
            "closed_loop_poles_long": poles(&d.longitudinal),
            "closed_loop_poles_lat": poles(&d.lateral),
            "riccati_relative_residual_long": d.longitudinal.relative_residual,
            "riccati_relative_residual_lat": d.lateral.relative_residual,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        outln!(
            "LQR inner loop designed at {} ft/s, {} ft ({} aerodynamics)",
            p.vt,
            p.alt,
            p.aero
        )?;
        outln!("  data: {}", p.aero.description())?;
        outln!("  K_long (elevator deg per alpha rad, q rad/s, int_e_Nz g s):")?;
        outln!("    {:?}", d.gains.k_long)?;
        outln!("  K_lat (aileron, rudder deg per beta, p, r, int_e_ps, int_e_Nyr):")?;
        for row in &d.gains.k_lat {
            outln!("    {row:?}")?;
        }
        outln!(
            "  Riccati relative residuals {:.1e} (long), {:.1e} (lat)",
            d.longitudinal.relative_residual,
            d.lateral.relative_residual
        )?;
    }
    Ok(())
}
