//! Engine: throttle gearing, power-lag dynamics and thrust (Stevens & Lewis,
//! Appendix A, functions TGEAR, PDOT, RTAU and THRUST).
//!
//! The engine state is the power level `P3` in percent: 0..50 spans idle to
//! military power, 50..100 military to maximum afterburner. In steady state
//! the power level equals the commanded power, so `P3` is what NASA's
//! `F16_prop.dml` calls the power lever angle (0..100, 50 = MIL).
//!
//! [`thrust`] reads the AeroBench transcription of the thrust tables,
//! [`thrust_with`] the [`TableSet`] given.

use crate::aero::TableSet;
use crate::real::{Real, choose};

/// Commanded power, percent, for a throttle setting in 0..1 (TGEAR): two
/// linear segments meeting at throttle 0.77, military power (50 %).
#[inline(always)]
pub fn commanded_power<T: Real>(throttle: T) -> T {
    choose!(
        T,
        throttle.le(T::splat(0.77)),
        throttle * 64.94,
        throttle * 217.38 - 117.38,
    )
}

/// Reciprocal time constant of the engine, 1/s, for a power error `dp`
/// percent (RTAU): 1 up to 25 %, 0.1 from 50 %, linear between.
#[inline(always)]
fn reciprocal_time_constant<T: Real>(dp: T) -> T {
    choose!(
        T,
        dp.le(T::splat(25.0)),
        T::splat(1.0),
        choose!(
            T,
            dp.ge(T::splat(50.0)),
            T::splat(0.1),
            T::splat(1.9) - dp * 0.036,
        ),
    )
}

/// Rate of change of the power level, percent/s (PDOT), for the actual power
/// `power` and the commanded power `commanded` (both percent).
///
/// Crossing military power (50 %) the engine first heads for 60 % (lighting
/// the afterburner) or 40 % (leaving it); inside the afterburner range the
/// time constant is 0.2 s.
#[inline(always)]
pub fn power_rate<T: Real>(power: T, commanded: T) -> T {
    // (commanded, power) at or above military: (yes, yes) heads for the
    // command at rate 5; (yes, no) for 60 % at rtau(60 - power); (no, yes)
    // for 40 % at rate 5; (no, no) for the command at rtau(command - power).
    let (afterburner_cmd, afterburner) = (commanded.ge(T::splat(50.0)), power.ge(T::splat(50.0)));
    let target = T::select(
        afterburner_cmd,
        T::select(afterburner, commanded, T::splat(60.0)),
        T::select(afterburner, T::splat(40.0), commanded),
    );
    let rate = choose!(
        T,
        afterburner,
        T::splat(5.0),
        reciprocal_time_constant(T::select(afterburner_cmd, T::splat(60.0), commanded) - power),
    );
    rate * (target - power)
}

/// Engine thrust, lbf, at power level `power` percent, altitude `alt_ft` and
/// Mach number `mach` (THRUST), from the AeroBench thrust tables: bilinear in
/// altitude (0..50,000 ft, 10,000 ft steps) and Mach (0..1, 0.2 steps),
/// extrapolated outside, then linear in power between idle and military
/// (0..50 %) or military and maximum (50..100 %). Negative altitudes use
/// 0.01 ft, as the benchmark does.
#[inline(always)]
pub fn thrust<T: Real>(power: T, alt_ft: T, mach: T) -> T {
    thrust_with(TableSet::AeroBench, power, alt_ft, mach)
}

/// [`thrust`] from the thrust tables of `tables`.
#[inline(always)]
pub fn thrust_with<T: Real>(tables: TableSet, power: T, alt_ft: T, mach: T) -> T {
    let data = tables.data();
    let alt_ft = T::select(alt_ft.lt(T::splat(0.0)), T::splat(0.01), alt_ft);
    let h = alt_ft * 0.0001;
    // Truncated towards zero (NaN -> 0) and clamped to the table's cells.
    let i = h.trunc_clamp(0, 4);
    let dh = h - i;
    let rm = mach * 5.0;
    let m = rm.trunc_clamp(0, 4);
    let dm = rm - m;
    // Both are in 0..=4 after the clamps.
    let (i0, i1) = (i.to_index(), (i + 1.0).to_index());
    let (m0, m1) = (m.to_index(), (m + 1.0).to_index());
    let cell = ThrustCell {
        m: (m0, m1),
        i: (i0, i1),
        dm,
        dh,
        cdh: T::splat(1.0) - dh,
    };
    let military = cell.lookup(data.thrust_mil);
    choose!(
        T,
        power.lt(T::splat(50.0)),
        {
            let idle = cell.lookup(data.thrust_idle);
            idle + (military - idle) * power * 0.02
        },
        {
            let maximum = cell.lookup(data.thrust_max);
            military + (maximum - military) * (power - 50.0) * 0.02
        },
    )
}

/// The cell of the thrust tables a flight condition lies in.
#[derive(Clone, Copy)]
struct ThrustCell<T: Real> {
    /// Mach rows below and above.
    m: (T::Index, T::Index),
    /// Altitude columns below and above.
    i: (T::Index, T::Index),
    /// Distance above the lower Mach row, in rows.
    dm: T,
    /// Distance above the lower altitude column, in columns.
    dh: T,
    /// `1 - dh`.
    cdh: T,
}

impl<T: Real> ThrustCell<T> {
    /// Bilinear interpolation in one thrust table.
    #[inline(always)]
    fn lookup(&self, table: &[[f64; 6]; 6]) -> T {
        let ((m0, m1), (i0, i1)) = (self.m, self.i);
        let s = T::gather2(table, m0, i0) * self.cdh + T::gather2(table, m0, i1) * self.dh;
        let t = T::gather2(table, m1, i0) * self.cdh + T::gather2(table, m1, i1) * self.dh;
        s + (t - s) * self.dm
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::tables::{THRUST_IDLE, THRUST_MAX, THRUST_MIL};
    use approx::assert_relative_eq;

    #[test]
    fn gearing_is_continuous_at_military() {
        // The book's two segments meet within 0.002 % of power.
        assert_relative_eq!(commanded_power(0.77), 50.0, epsilon = 1e-2);
        assert_relative_eq!(commanded_power(0.77 + 1e-12), 50.0, epsilon = 1e-2);
        assert_relative_eq!(commanded_power(1.0), 100.0);
        assert_relative_eq!(commanded_power(0.0), 0.0);
    }

    #[test]
    fn power_settles_on_the_command() {
        assert_relative_eq!(power_rate(20.0, 20.0), 0.0);
        assert_relative_eq!(power_rate(70.0, 70.0), 0.0);
        assert_relative_eq!(power_rate(10.0, 20.0), 10.0);
        // Lighting the afterburner from 30 %: head for 60 % with rtau(30).
        assert_relative_eq!(power_rate(30.0, 80.0), (1.9 - 0.036 * 30.0) * 30.0);
        assert_relative_eq!(power_rate(70.0, 20.0), 5.0 * (40.0 - 70.0));
    }

    #[test]
    fn thrust_reproduces_table_entries() {
        assert_relative_eq!(thrust(0.0, 0.0, 0.0), THRUST_IDLE[0][0], epsilon = 1e-9);
        assert_relative_eq!(
            thrust(50.0, 10_000.0, 0.4),
            THRUST_MIL[2][1],
            epsilon = 1e-9
        );
        assert_relative_eq!(
            thrust(100.0, 20_000.0, 0.6),
            THRUST_MAX[3][2],
            epsilon = 1e-9
        );
        let mid = thrust(25.0, 0.0, 0.0);
        assert_relative_eq!(
            mid,
            0.5 * (THRUST_IDLE[0][0] + THRUST_MIL[0][0]),
            epsilon = 1e-9
        );
    }
}
