//! The inner-loop design pipeline of the benchmark: trim, linearize, build
//! the augmented longitudinal and lateral systems, solve two LQR problems.
//!
//! # Longitudinal loop
//! States `(alpha, q, int_e_Nz)`, input elevator (deg):
//!
//! `A~ = [A_(alpha,q)  0; C_Nz  0]`, `B~ = [B_(alpha,q),el; D_Nz,el]`,
//!
//! with `C_Nz`, `D_Nz` the `Az` output row (`d(az)/dx / -accel_scale`, see
//! [`f16_dynamics::OutputOptions`]).
//!
//! # Lateral loop
//! States `(beta, p, r, int_e_ps, int_e_Nyr)`, inputs aileron and rudder
//! (deg): `A~ = [A_(beta,p,r)  0; C_ps; C_Nyr  0]`, `B~ = [B; D_ps; D_Nyr]`,
//! with the stability-axis roll rate `ps = p + alpha_eq r` built from the
//! `p` and `r` selector rows (so it carries the selector gain of
//! [`f16_dynamics::OutputOptions::selector_gain`]) and `Ny + r` the `Ay` row plus an exact
//! 1 on `r` — the conventions under which the benchmark's published gains
//! are reproduced.
//!
//! The gains map radians to degrees, since `B` is per degree.

use f16_dynamics::linearize::out;
use f16_dynamics::{
    AeroModel, F16, F16Settings, LinearModel, LinearizeSettings, ParameterError, Trim, TrimError,
    TrimSettings, TrimTarget, idx, linearize, trim,
};
use faer::Mat;

use crate::error::ControlError;
use crate::lowlevel::{Equilibrium, LqrGains};
use crate::riccati::{CareSolution, RiccatiSettings, solve_care};

/// Diagonal LQR weights of the two loops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrWeights {
    /// Diagonal of `Q_long` on `(alpha, q, int_e_Nz)`.
    pub q_long: [f64; 3],
    /// `R_long` on the elevator.
    pub r_long: f64,
    /// Diagonal of `Q_lat` on `(beta, p, r, int_e_ps, int_e_Nyr)`.
    pub q_lat: [f64; 5],
    /// Diagonal of `R_lat` on `(aileron, rudder)`.
    pub r_lat: [f64; 2],
}

impl Default for LqrWeights {
    /// The benchmark's design scripts: `Q_long = diag(1000, 0, 1500)`,
    /// `R_long = 1`, `Q_lat = diag(0, 0, 0, 1200, 3000)`, `R_lat = I`.
    fn default() -> Self {
        Self {
            q_long: [1000.0, 0.0, 1500.0],
            r_long: 1.0,
            q_lat: [0.0, 0.0, 0.0, 1200.0, 3000.0],
            r_lat: [1.0, 1.0],
        }
    }
}

impl LqrWeights {
    /// The diagonal lateral weights behind the gains the Python benchmark
    /// flies ([`LqrGains::aerobench`]), as printed (5-6 digits):
    /// `Q_lat = diag(2.54818e-5, 2.4e-4, 6.16195e-5, 114754.96895,
    /// 8104.68377)`, `R_lat = diag(0.99804, 1.00038)`.
    #[must_use]
    pub fn aerobench_python() -> Self {
        Self {
            q_lat: [2.54818e-5, 2.4e-4, 6.16195e-5, 114_754.968_95, 8_104.683_77],
            r_lat: [0.99804, 1.00038],
            ..Self::default()
        }
    }
}

/// Everything that defines a design.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSettings {
    /// Aerodynamic model of the design. By default, this is
    /// [`AeroModel::Stevens`] (as the benchmark).
    pub aero: AeroModel,
    /// Trim airspeed, ft/s. By default, this is 502.
    pub vt_ftps: f64,
    /// Trim altitude, ft. By default, this is 1000.
    pub alt_ft: f64,
    /// LQR weights. By default, [`LqrWeights::default`].
    pub weights: LqrWeights,
    /// Trim solver settings. By default, [`TrimSettings::default`].
    pub trim: TrimSettings,
    /// Linearization settings, including the output conventions
    /// ([`f16_dynamics::OutputOptions::benchmark`] by default).
    pub linearize: LinearizeSettings,
    /// Riccati solver settings. By default, [`RiccatiSettings::default`].
    pub riccati: RiccatiSettings,
}

impl Default for DesignSettings {
    fn default() -> Self {
        Self {
            aero: AeroModel::Stevens,
            vt_ftps: 502.0,
            alt_ft: 1000.0,
            weights: LqrWeights::default(),
            trim: TrimSettings::default(),
            linearize: LinearizeSettings::default(),
            riccati: RiccatiSettings::default(),
        }
    }
}

/// A designed inner loop.
#[derive(Debug, Clone)]
pub struct Design {
    /// The gains.
    pub gains: LqrGains,
    /// The (exact) trim they regulate about.
    pub equilibrium: Equilibrium,
    /// The trim as found (residual, iterations).
    pub trim: Trim,
    /// The linear model at the trim.
    pub linear: LinearModel,
    /// The longitudinal Riccati solution.
    pub longitudinal: CareSolution,
    /// The lateral Riccati solution.
    pub lateral: CareSolution,
}

/// Why a design failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A weight is negative or not finite, or `R` is not positive.
    #[error("`{field}` must be {allowed}, got {}", f16_dynamics::Compact(*.value))]
    Weight {
        /// The weight, e.g. `q_lat[3]`.
        field: String,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// No trim at the design point (the trim's error is the source, not
    /// repeated in the message: a program printing the chain of causes
    /// shows it once).
    #[error("trim at the design point failed")]
    Trim(#[from] TrimError),
    /// The model or linearization settings are invalid.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// A Riccati solve failed (the solver's error is the source, not
    /// repeated in the message).
    #[error("{loop_name} LQR design failed")]
    Lqr {
        /// `"longitudinal"` or `"lateral"`.
        loop_name: &'static str,
        /// The solver's error.
        source: ControlError,
    },
}

fn check_weights(w: &LqrWeights) -> Result<(), DesignError> {
    let nonneg = |name: String, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(DesignError::Weight {
                field: name,
                value: v,
                allowed: "finite and >= 0",
            })
        }
    };
    let pos = |name: String, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(DesignError::Weight {
                field: name,
                value: v,
                allowed: "finite and > 0",
            })
        }
    };
    for (i, v) in w.q_long.iter().enumerate() {
        nonneg(format!("q_long[{i}]"), *v)?;
    }
    for (i, v) in w.q_lat.iter().enumerate() {
        nonneg(format!("q_lat[{i}]"), *v)?;
    }
    pos("r_long".to_owned(), w.r_long)?;
    for (i, v) in w.r_lat.iter().enumerate() {
        pos(format!("r_lat[{i}]"), *v)?;
    }
    Ok(())
}

fn diag(v: &[f64]) -> Mat<f64> {
    Mat::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 })
}

/// The augmented longitudinal system `(A~, B~)` (3x3, 3x1) of `lin`.
#[must_use]
pub fn longitudinal_system(lin: &LinearModel) -> (Mat<f64>, Mat<f64>) {
    let s = [idx::ALPHA, idx::Q];
    let el = idx::ELEVATOR;
    let a = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0..=1, 0..=1) => lin.a[(s[i], s[j])],
        (2, 0..=1) => lin.c[(out::AZ, s[j])],
        _ => 0.0,
    });
    let b = Mat::from_fn(3, 1, |i, _| {
        if i < 2 {
            lin.b[(s[i], el)]
        } else {
            lin.d[(out::AZ, el)]
        }
    });
    (a, b)
}

/// The augmented lateral system `(A~, B~)` (5x5, 5x2) of `lin` about the
/// trim angle of attack `alpha_eq_rad`.
#[must_use]
pub fn lateral_system(lin: &LinearModel, alpha_eq_rad: f64) -> (Mat<f64>, Mat<f64>) {
    let s = [idx::BETA, idx::P, idx::R];
    let u = [idx::AILERON, idx::RUDDER];
    // Output rows over the 13 states: ps = p + alpha_eq r, Ny + r.
    let ps_row = |k: usize| lin.c[(out::P, k)] + alpha_eq_rad * lin.c[(out::R, k)];
    let nyr_row = |k: usize| lin.c[(out::AY, k)] + if k == idx::R { 1.0 } else { 0.0 };
    let ps_d = |k: usize| lin.d[(out::P, k)] + alpha_eq_rad * lin.d[(out::R, k)];
    let nyr_d = |k: usize| lin.d[(out::AY, k)];
    let a = Mat::from_fn(5, 5, |i, j| match (i, j) {
        (0..=2, 0..=2) => lin.a[(s[i], s[j])],
        (3, 0..=2) => ps_row(s[j]),
        (4, 0..=2) => nyr_row(s[j]),
        _ => 0.0,
    });
    let b = Mat::from_fn(5, 2, |i, j| match i {
        0..=2 => lin.b[(s[i], u[j])],
        3 => ps_d(u[j]),
        _ => nyr_d(u[j]),
    });
    (a, b)
}

/// Runs the pipeline: trim (wings level) at the design point, linearize,
/// and solve both LQR problems.
///
/// # Errors
/// [`DesignError`] naming the failing step or the bad weight.
pub fn design(settings: &DesignSettings) -> Result<Design, DesignError> {
    check_weights(&settings.weights)?;
    let model = F16::new(F16Settings {
        aero: settings.aero,
        ..F16Settings::default()
    })?;
    let target = TrimTarget::wings_level(settings.vt_ftps, settings.alt_ft);
    let trimmed = trim(&model, &target, &settings.trim)?;
    let (x0, u0) = (trimmed.x(), trimmed.u());
    let lin = linearize(&model, &x0, &u0, &settings.linearize)?;
    let w = &settings.weights;

    let (a, b) = longitudinal_system(&lin);
    let longitudinal = solve_care(
        a.as_ref(),
        b.as_ref(),
        diag(&w.q_long).as_ref(),
        diag(&[w.r_long]).as_ref(),
        &settings.riccati,
    )
    .map_err(|source| DesignError::Lqr {
        loop_name: "longitudinal",
        source,
    })?;
    let (a, b) = lateral_system(&lin, x0[idx::ALPHA]);
    let lateral = solve_care(
        a.as_ref(),
        b.as_ref(),
        diag(&w.q_lat).as_ref(),
        diag(&w.r_lat).as_ref(),
        &settings.riccati,
    )
    .map_err(|source| DesignError::Lqr {
        loop_name: "lateral",
        source,
    })?;

    let k = &longitudinal.k;
    let kl = &lateral.k;
    let gains = LqrGains {
        k_long: [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
        k_lat: [
            std::array::from_fn(|j| kl[(0, j)]),
            std::array::from_fn(|j| kl[(1, j)]),
        ],
    };
    Ok(Design {
        gains,
        equilibrium: Equilibrium { x: x0, u: u0 },
        trim: trimmed,
        linear: lin,
        longitudinal,
        lateral,
    })
}
