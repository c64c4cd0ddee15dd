//! Standard atmosphere and air data (Stevens & Lewis, section 2.x and
//! Appendix A, subroutine ADC).
//!
//! Density follows the troposphere law `rho = rho0 (1 - 0.703e-5 h)^4.14`
//! (used above 35,000 ft as well, as in the book); temperature falls
//! linearly, `T = 519 (1 - 0.703e-5 h)` deg R, and is constant at 390 deg R
//! from 35,000 ft up. Speed of sound `a = sqrt(1.4 * 1716.3 * T)`.

/// Sea-level air density, slug/ft³.
pub const RHO0_SLUGFT3: f64 = 2.377e-3;
/// Altitude of the tropopause in the model, ft.
pub const TROPOPAUSE_FT: f64 = 35_000.0;

use crate::real::{Real, choose};

/// Mach number and dynamic pressure at a flight condition (of one run, or
/// of each run of a batch: see [`crate::real`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirData<T = f64> {
    /// Mach number.
    pub mach: T,
    /// Dynamic pressure `qbar = rho vt² / 2`, lbf/ft².
    pub qbar_psf: T,
}

/// Air data at true airspeed `vt_ftps` and altitude `alt_ft`.
///
/// No checks: a negative altitude extrapolates the atmosphere below sea
/// level; see [`crate::Envelope`] for the region where the data is valid.
#[inline(always)]
pub fn air_data<T: Real>(vt_ftps: T, alt_ft: T) -> AirData<T> {
    let tfac = temperature_factor(alt_ft);
    let rho = crate::math::powf_of(tfac, 4.14) * RHO0_SLUGFT3;
    AirData {
        mach: mach_of(vt_ftps, alt_ft, tfac),
        qbar_psf: rho * 0.5 * vt_ftps * vt_ftps,
    }
}

/// The Mach number alone at true airspeed `vt_ftps` and altitude `alt_ft`,
/// with the bits of [`air_data`]'s, without the density (its `powf` is a
/// table look-up the compiler keeps even where the density is unused).
#[inline(always)]
pub fn mach<T: Real>(vt_ftps: T, alt_ft: T) -> T {
    mach_of(vt_ftps, alt_ft, temperature_factor(alt_ft))
}

/// `1 - 0.703e-5 alt_ft`: the troposphere's temperature ratio.
#[inline(always)]
fn temperature_factor<T: Real>(alt_ft: T) -> T {
    T::splat(1.0) - alt_ft * 0.703e-5
}

/// The Mach number from the temperature ratio `tfac` of `alt_ft`.
#[inline(always)]
fn mach_of<T: Real>(vt_ftps: T, alt_ft: T, tfac: T) -> T {
    let temperature_r = choose!(
        T,
        alt_ft.ge(T::splat(TROPOPAUSE_FT)),
        T::splat(390.0),
        tfac * 519.0,
    );
    let sound_ftps = (temperature_r * (1.4 * 1716.3)).sqrt();
    vt_ftps / sound_ftps
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn sea_level_values() {
        let ad = air_data(1116.0, 0.0);
        // a0 = sqrt(1.4 * 1716.3 * 519) = 1116.4 ft/s
        assert_relative_eq!(ad.mach, 1116.0 / (1.4_f64 * 1716.3 * 519.0).sqrt());
        assert_relative_eq!(ad.qbar_psf, 0.5 * RHO0_SLUGFT3 * 1116.0 * 1116.0);
    }

    #[test]
    fn mach_alone_has_the_bits_of_air_data() {
        for alt_ft in [-2000.0, 0.0, 1000.0, 34_999.9, 35_000.0, 35_000.1, 45_000.0] {
            for vt_ftps in [0.0, 100.0, 502.0, 1116.0, 2500.0, f64::NAN] {
                let (a, b) = (mach(vt_ftps, alt_ft), air_data(vt_ftps, alt_ft).mach);
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
            }
        }
    }

    #[test]
    fn temperature_is_constant_above_the_tropopause() {
        let low = air_data(800.0, 36_000.0);
        let high = air_data(800.0, 45_000.0);
        assert_relative_eq!(low.mach, high.mach);
        assert!(high.qbar_psf < low.qbar_psf);
    }
}
