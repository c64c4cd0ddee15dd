//! The region of states where the model's data is valid.

use crate::atmosphere;
use crate::error::{ParameterError, check_range};
use crate::state::{StateVector, idx};

/// Limits of the region where the aerodynamic, engine and atmosphere data are
/// valid. A simulator calls [`Envelope::check`] after each step and ends the
/// run with the reported reason instead of integrating extrapolated data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelope {
    /// Smallest angle of attack, rad. By default, this is -10 deg (the
    /// tables' first breakpoint).
    pub alpha_min_rad: f64,
    /// Largest angle of attack, rad. By default, this is 45 deg (the tables'
    /// last breakpoint).
    pub alpha_max_rad: f64,
    /// Largest sideslip magnitude, rad. By default, this is 30 deg.
    pub beta_max_rad: f64,
    /// Smallest true airspeed, ft/s. By default, this is 0 (the model divides
    /// by `vt`); set a stall or data limit here.
    pub vt_min_ftps: f64,
    /// Largest Mach number. By default, this is 1.0 (the thrust table's last
    /// breakpoint).
    pub mach_max: f64,
    /// Lowest altitude, ft: below it the aircraft has hit the ground. By
    /// default, this is 0.
    pub alt_min_ft: f64,
    /// Highest altitude, ft. By default, this is 50,000 ft (the thrust
    /// table's last breakpoint).
    pub alt_max_ft: f64,
}

impl Default for Envelope {
    fn default() -> Self {
        Self {
            alpha_min_rad: (-10.0_f64).to_radians(),
            alpha_max_rad: 45.0_f64.to_radians(),
            beta_max_rad: 30.0_f64.to_radians(),
            vt_min_ftps: 0.0,
            mach_max: 1.0,
            alt_min_ft: 0.0,
            alt_max_ft: 50_000.0,
        }
    }
}

/// Why a state is outside the [`Envelope`].
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EnvelopeViolation {
    /// A state is NaN or infinite.
    #[error("state {name} is not finite ({value})")]
    NonFinite {
        /// Name of the state (see [`crate::idx::STATE_NAMES`]).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Angle of attack outside `[min, max]`.
    #[error("alpha_rad = {alpha_rad} is outside [{min_rad}, {max_rad}]")]
    Alpha {
        /// The angle of attack, rad.
        alpha_rad: f64,
        /// Lower limit, rad.
        min_rad: f64,
        /// Upper limit, rad.
        max_rad: f64,
    },
    /// Sideslip magnitude above the limit.
    #[error("beta_rad = {beta_rad} is outside [-{max_rad}, {max_rad}]")]
    Beta {
        /// The sideslip, rad.
        beta_rad: f64,
        /// Limit on its magnitude, rad.
        max_rad: f64,
    },
    /// Airspeed at or below the minimum.
    #[error("vt_ftps = {vt_ftps} is not above {min_ftps}")]
    Airspeed {
        /// The true airspeed, ft/s.
        vt_ftps: f64,
        /// The minimum, ft/s.
        min_ftps: f64,
    },
    /// Mach number above the maximum.
    #[error("Mach {mach} is above {max}")]
    Mach {
        /// The Mach number.
        mach: f64,
        /// The maximum.
        max: f64,
    },
    /// Altitude below the ground.
    #[error("alt_ft = {alt_ft} is below the ground at {min_ft}")]
    BelowGround {
        /// The altitude, ft.
        alt_ft: f64,
        /// The ground, ft.
        min_ft: f64,
    },
    /// Altitude above the ceiling of the data.
    #[error("alt_ft = {alt_ft} is above {max_ft}")]
    AboveCeiling {
        /// The altitude, ft.
        alt_ft: f64,
        /// The ceiling, ft.
        max_ft: f64,
    },
}

impl Envelope {
    /// Checks every field: limits finite, each lower limit below its upper
    /// limit, `beta_max_rad` and `mach_max` positive.
    ///
    /// # Errors
    /// The first invalid field.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let ordered = |field, lower: f64, upper: f64| {
            if lower < upper && lower.is_finite() && upper.is_finite() {
                Ok(())
            } else {
                Err(ParameterError::EmptyRange {
                    field,
                    lower,
                    upper,
                })
            }
        };
        ordered("alpha_rad", self.alpha_min_rad, self.alpha_max_rad)?;
        ordered("alt_ft", self.alt_min_ft, self.alt_max_ft)?;
        check_range("beta_max_rad", self.beta_max_rad, 0.0, std::f64::consts::PI)?;
        check_range("vt_min_ftps", self.vt_min_ftps, 0.0, f64::MAX)?;
        check_range("mach_max", self.mach_max, 0.0, f64::MAX)?;
        Ok(())
    }

    /// `Ok(())` when `x` is finite and inside the envelope, otherwise the
    /// first limit it violates, in the order: non-finite states, altitude
    /// (ground, ceiling), airspeed, Mach, alpha, beta.
    ///
    /// # Errors
    /// The violated limit, as a typed value that names the state and the
    /// limit.
    pub fn check(&self, x: &StateVector) -> Result<(), EnvelopeViolation> {
        if let Some((i, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(EnvelopeViolation::NonFinite {
                name: idx::STATE_NAMES[i],
                value,
            });
        }
        let alt_ft = x[idx::ALT];
        if alt_ft < self.alt_min_ft {
            return Err(EnvelopeViolation::BelowGround {
                alt_ft,
                min_ft: self.alt_min_ft,
            });
        }
        if alt_ft > self.alt_max_ft {
            return Err(EnvelopeViolation::AboveCeiling {
                alt_ft,
                max_ft: self.alt_max_ft,
            });
        }
        let vt_ftps = x[idx::VT];
        if vt_ftps <= self.vt_min_ftps {
            return Err(EnvelopeViolation::Airspeed {
                vt_ftps,
                min_ftps: self.vt_min_ftps,
            });
        }
        let mach = atmosphere::mach(vt_ftps, alt_ft);
        if mach > self.mach_max {
            return Err(EnvelopeViolation::Mach {
                mach,
                max: self.mach_max,
            });
        }
        let alpha_rad = x[idx::ALPHA];
        if !(self.alpha_min_rad..=self.alpha_max_rad).contains(&alpha_rad) {
            return Err(EnvelopeViolation::Alpha {
                alpha_rad,
                min_rad: self.alpha_min_rad,
                max_rad: self.alpha_max_rad,
            });
        }
        let beta_rad = x[idx::BETA];
        if beta_rad.abs() > self.beta_max_rad {
            return Err(EnvelopeViolation::Beta {
                beta_rad,
                max_rad: self.beta_max_rad,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level() -> StateVector {
        [
            502.0, 0.0389, 0.0, 0.0, 0.0389, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, 9.0567,
        ]
    }

    #[test]
    fn trim_point_is_inside() {
        assert_eq!(Envelope::default().check(&level()), Ok(()));
        assert_eq!(Envelope::default().validate(), Ok(()));
    }

    #[test]
    fn each_limit_is_reported() {
        let env = Envelope::default();
        let with = |i: usize, v: f64| {
            let mut x = level();
            x[i] = v;
            env.check(&x)
        };
        assert!(matches!(
            with(idx::ALT, -1.0),
            Err(EnvelopeViolation::BelowGround { .. })
        ));
        assert!(matches!(
            with(idx::ALT, 60_000.0),
            Err(EnvelopeViolation::AboveCeiling { .. })
        ));
        assert!(matches!(
            with(idx::VT, 0.0),
            Err(EnvelopeViolation::Airspeed { .. })
        ));
        assert!(matches!(
            with(idx::VT, 1200.0),
            Err(EnvelopeViolation::Mach { .. })
        ));
        assert!(matches!(
            with(idx::ALPHA, 0.9),
            Err(EnvelopeViolation::Alpha { .. })
        ));
        assert!(matches!(
            with(idx::BETA, -0.6),
            Err(EnvelopeViolation::Beta { .. })
        ));
        assert!(matches!(
            with(idx::Q, f64::NAN),
            Err(EnvelopeViolation::NonFinite {
                name: "q_radps",
                ..
            })
        ));
    }

    #[test]
    fn invalid_limits_are_rejected() {
        let env = Envelope {
            alpha_min_rad: 1.0,
            alpha_max_rad: 0.5,
            ..Envelope::default()
        };
        assert!(matches!(
            env.validate(),
            Err(ParameterError::EmptyRange {
                field: "alpha_rad",
                ..
            })
        ));
    }
}
