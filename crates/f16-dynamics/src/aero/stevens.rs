//! Table look-up aerodynamics of Stevens & Lewis, Appendix A.
//!
//! Every look-up interpolates linearly between uniformly spaced breakpoints
//! and extrapolates linearly from the outermost cell outside the table (the
//! book's convention): alpha -10..45 deg in 5 deg steps, elevator -24..24 deg
//! in 12 deg steps, |beta| 0..30 deg in 5 deg steps (rolling and yawing
//! moment), beta -30..30 deg in 10 deg steps (control derivatives).
//!
//! [`coefficients`] and [`damping`] read the AeroBench transcription of the
//! tables; [`coefficients_with`] and [`damping_with`] take the
//! [`TableSet`] to read.

use super::TableSet;
use super::tables::StevensData;
use crate::real::Real;

/// A point on a uniformly spaced breakpoint axis: the two bracketing table
/// indices and the distance from the first, in breakpoint units.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cell<T: Real> {
    /// Index of the breakpoint at or below the point (towards zero).
    near: T::Index,
    /// Index of the neighbouring breakpoint on the far side of the point.
    far: T::Index,
    /// `|s - near|` in breakpoint units (above 1 when extrapolating).
    frac: T,
}

/// Sign of `x` as -1, 0 or 1 (0 for a NaN, so that indices stay in range).
#[inline(always)]
fn sign<T: Real>(x: T) -> T {
    let zero = T::splat(0.0);
    T::select(
        x.gt(zero),
        T::splat(1.0),
        T::select(x.lt(zero), T::splat(-1.0), zero),
    )
}

impl<T: Real> Cell<T> {
    /// Locates `s` (a coordinate in breakpoint units, such as `alpha_deg / 5`)
    /// on an axis whose lower cell index, truncated towards zero, is clamped to
    /// `k_min..=k_max`; `offset` is the array index of coordinate 0.
    ///
    /// The caller guarantees `k_min - 1 + offset >= 0` and
    /// `k_max + 1 + offset < len`, so both indices are always in range, even
    /// for a NaN or infinite `s`.
    #[inline(always)]
    fn locate(s: T, k_min: i32, k_max: i32, offset: i32) -> Self {
        // Truncated towards zero (NaN -> 0), then clamped into range.
        let k = s.trunc_clamp(k_min, k_max);
        let d = s - k;
        let l = k + sign(d);
        let offset = f64::from(offset);
        Self {
            near: (k + offset).to_index(),
            far: (l + offset).to_index(),
            frac: d.abs(),
        }
    }

    /// Alpha axis: -10..45 deg in 5 deg steps (12 breakpoints).
    #[inline(always)]
    pub(crate) fn alpha(alpha_deg: T) -> Self {
        Self::locate(alpha_deg * 0.2, -1, 8, 2)
    }

    /// Elevator axis: -24..24 deg in 12 deg steps (5 breakpoints).
    #[inline(always)]
    fn elevator(elevator_deg: T) -> Self {
        Self::locate(elevator_deg / 12.0, -1, 1, 2)
    }

    /// |beta| axis of the rolling and yawing moment: 0..30 deg in 5 deg steps.
    #[inline(always)]
    fn abs_beta(beta_deg: T) -> Self {
        Self::locate(beta_deg.abs() * 0.2, 1, 5, 0)
    }

    /// Beta axis of the control derivatives: -30..30 deg in 10 deg steps.
    #[inline(always)]
    fn beta(beta_deg: T) -> Self {
        Self::locate(beta_deg * 0.1, -2, 2, 3)
    }
}

/// Linear interpolation in a one-dimensional table.
#[inline(always)]
fn interp1<T: Real>(table: &[f64; 12], a: Cell<T>) -> T {
    let t = T::gather(table, a.near);
    t + a.frac * (T::gather(table, a.far) - t)
}

/// Bilinear interpolation in a table whose rows follow the second axis `b`
/// and whose columns follow alpha (`a`).
#[inline(always)]
fn interp2<T: Real, const R: usize>(table: &[[f64; 12]; R], a: Cell<T>, b: Cell<T>) -> T {
    let v = interp_row(table, b.near, a);
    let w = interp_row(table, b.far, a);
    v + (w - v) * b.frac
}

/// Linear interpolation along alpha (`a`) in row `row` of a table.
#[inline(always)]
fn interp_row<T: Real, const R: usize>(table: &[[f64; 12]; R], row: T::Index, a: Cell<T>) -> T {
    let near = T::gather2(table, row, a.near);
    near + a.frac * (T::gather2(table, row, a.far) - near)
}

/// Body-axis force and moment coefficients before the rate (damping) terms
/// (of one run, or of each run of a batch: see [`crate::real`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coefficients<T = f64> {
    /// Axial force coefficient `C_X` (positive forward).
    pub cx: T,
    /// Side force coefficient `C_Y` (positive right).
    pub cy: T,
    /// Normal force coefficient `C_Z` (positive down).
    pub cz: T,
    /// Rolling moment coefficient `C_l`.
    pub cl: T,
    /// Pitching moment coefficient `C_m`.
    pub cm: T,
    /// Yawing moment coefficient `C_n`.
    pub cn: T,
}

/// Static and control coefficients of the Stevens & Lewis tables, as
/// AeroBench transcribes them ([`TableSet::AeroBench`]).
///
/// Angles in degrees, as in the book: `alpha_deg`, `beta_deg` and the three
/// surface deflections. The aileron and rudder enter as `aileron_deg / 20`
/// and `rudder_deg / 30`.
#[inline(always)]
pub fn coefficients<T: Real>(
    alpha_deg: T,
    beta_deg: T,
    elevator_deg: T,
    aileron_deg: T,
    rudder_deg: T,
) -> Coefficients<T> {
    coefficients_of(
        TableSet::AeroBench.data(),
        alpha_deg,
        beta_deg,
        elevator_deg,
        aileron_deg,
        rudder_deg,
    )
}

/// [`coefficients`] from the table set `tables`.
#[inline(always)]
pub fn coefficients_with<T: Real>(
    tables: TableSet,
    alpha_deg: T,
    beta_deg: T,
    elevator_deg: T,
    aileron_deg: T,
    rudder_deg: T,
) -> Coefficients<T> {
    coefficients_of(
        tables.data(),
        alpha_deg,
        beta_deg,
        elevator_deg,
        aileron_deg,
        rudder_deg,
    )
}

/// The body of [`coefficients_with`], on the data itself.
#[inline(always)]
fn coefficients_of<T: Real>(
    t: &StevensData,
    alpha_deg: T,
    beta_deg: T,
    elevator_deg: T,
    aileron_deg: T,
    rudder_deg: T,
) -> Coefficients<T> {
    let a = Cell::alpha(alpha_deg);
    let el = Cell::elevator(elevator_deg);
    let abs_b = Cell::abs_beta(beta_deg);
    let b = Cell::beta(beta_deg);
    let sign_beta = sign(beta_deg);
    let dail = aileron_deg / 20.0;
    let drdr = rudder_deg / 30.0;

    let cx = interp2(t.cx, a, el);
    // Stevens & Lewis, function CY.
    let cy = beta_deg * -0.02 + dail * 0.021 + drdr * 0.086;
    // Stevens & Lewis, function CZ (57.3 deg/rad in the book and AeroBench,
    // 180 / 3.14159265 in NASA's file).
    let beta_ratio = beta_deg / t.cz_beta_deg_per_rad;
    let cz =
        interp1(t.cz, a) * (T::splat(1.0) - beta_ratio * beta_ratio) - elevator_deg / 25.0 * 0.19;
    let cl = interp2(t.cl, a, abs_b) * sign_beta
        + interp2(t.dlda, a, b) * dail
        + interp2(t.dldr, a, b) * drdr;
    let cm = interp2(t.cm, a, el);
    let cn = interp2(t.cn, a, abs_b) * sign_beta
        + interp2(t.dnda, a, b) * dail
        + interp2(t.dndr, a, b) * drdr;
    Coefficients {
        cx,
        cy,
        cz,
        cl,
        cm,
        cn,
    }
}

/// Damping derivatives at `alpha_deg` from the Stevens & Lewis damping table
/// as AeroBench transcribes it, in the order `[CXq, CYr, CYp, CZq, Clr, Clp,
/// Cmq, Cnr, Cnp]` (per radian of the non-dimensional rates `q cbar / 2V`,
/// `p b / 2V`, `r b / 2V`).
#[inline(always)]
pub fn damping<T: Real>(alpha_deg: T) -> [T; 9] {
    damping_with(TableSet::AeroBench, alpha_deg)
}

/// [`damping`] from the table set `tables`.
#[inline(always)]
pub fn damping_with<T: Real>(tables: TableSet, alpha_deg: T) -> [T; 9] {
    let a = Cell::alpha(alpha_deg);
    let rows = &tables.data().damp;
    let mut d = [T::splat(0.0); 9];
    for (value, row) in d.iter_mut().zip(rows.iter()) {
        *value = interp1(row, a);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::tables::{CL, CM, CN, CX, DAMP, DLDA};
    use approx::assert_relative_eq;

    #[test]
    fn tables_are_reproduced_at_breakpoints() {
        for (j, alpha_deg) in (-10..=45).step_by(5).enumerate() {
            let alpha = f64::from(alpha_deg);
            for (i, el) in [-24.0, -12.0, 0.0, 12.0, 24.0].into_iter().enumerate() {
                let c = coefficients(alpha, 0.0, el, 0.0, 0.0);
                assert_relative_eq!(c.cx, CX[i][j], epsilon = 1e-15);
                assert_relative_eq!(c.cm, CM[i][j], epsilon = 1e-15);
            }
            let c = coefficients(alpha, 10.0, 0.0, 0.0, 0.0);
            assert_relative_eq!(c.cl, CL[2][j], epsilon = 1e-15);
            assert_relative_eq!(c.cn, CN[2][j], epsilon = 1e-15);
            let c = coefficients(alpha, -10.0, 0.0, 20.0, 0.0);
            assert_relative_eq!(c.cl, -CL[2][j] + DLDA[2][j], epsilon = 1e-15);
        }
    }

    #[test]
    fn midpoints_interpolate_linearly() {
        let c0 = coefficients(0.0, 0.0, 0.0, 0.0, 0.0);
        let c5 = coefficients(5.0, 0.0, 0.0, 0.0, 0.0);
        let mid = coefficients(2.5, 0.0, 0.0, 0.0, 0.0);
        assert_relative_eq!(mid.cx, 0.5 * (c0.cx + c5.cx), epsilon = 1e-15);
        assert_relative_eq!(mid.cz, 0.5 * (c0.cz + c5.cz), epsilon = 1e-15);
        let d = damping(-7.5);
        for (k, row) in DAMP.iter().enumerate() {
            assert_relative_eq!(d[k], 0.5 * (row[0] + row[1]), epsilon = 1e-15);
        }
    }

    #[test]
    fn lateral_coefficients_are_odd_in_beta_and_zero_at_zero() {
        let c = coefficients(7.0, 0.0, 3.0, 0.0, 0.0);
        assert_relative_eq!(c.cy, 0.0);
        assert_relative_eq!(c.cl, 0.0);
        assert_relative_eq!(c.cn, 0.0);
        let plus = coefficients(12.0, 7.0, 0.0, 0.0, 0.0);
        let minus = coefficients(12.0, -7.0, 0.0, 0.0, 0.0);
        assert_relative_eq!(plus.cl, -minus.cl, epsilon = 1e-15);
        assert_relative_eq!(plus.cn, -minus.cn, epsilon = 1e-15);
    }

    #[test]
    fn non_finite_inputs_do_not_panic() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300] {
            let _ = coefficients(x, x, x, x, x);
            let _ = damping(x);
        }
    }
}
