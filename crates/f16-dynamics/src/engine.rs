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

/// Commanded power, percent, for a throttle setting in 0..1 (TGEAR): two
/// linear segments meeting at throttle 0.77, military power (50 %).
#[inline(always)]
pub fn commanded_power(throttle: f64) -> f64 {
    if throttle <= 0.77 {
        64.94 * throttle
    } else {
        217.38 * throttle - 117.38
    }
}

/// Reciprocal time constant of the engine, 1/s, for a power error `dp`
/// percent (RTAU): 1 up to 25 %, 0.1 from 50 %, linear between.
#[inline(always)]
fn reciprocal_time_constant(dp: f64) -> f64 {
    if dp <= 25.0 {
        1.0
    } else if dp >= 50.0 {
        0.1
    } else {
        1.9 - 0.036 * dp
    }
}

/// Rate of change of the power level, percent/s (PDOT), for the actual power
/// `power` and the commanded power `commanded` (both percent).
///
/// Crossing military power (50 %) the engine first heads for 60 % (lighting
/// the afterburner) or 40 % (leaving it); inside the afterburner range the
/// time constant is 0.2 s.
#[inline(always)]
pub fn power_rate(power: f64, commanded: f64) -> f64 {
    let (target, rate) = match (commanded >= 50.0, power >= 50.0) {
        (true, true) => (commanded, 5.0),
        (true, false) => (60.0, reciprocal_time_constant(60.0 - power)),
        (false, true) => (40.0, 5.0),
        (false, false) => (commanded, reciprocal_time_constant(commanded - power)),
    };
    rate * (target - power)
}

/// Engine thrust, lbf, at power level `power` percent, altitude `alt_ft` and
/// Mach number `mach` (THRUST), from the AeroBench thrust tables: bilinear in
/// altitude (0..50,000 ft, 10,000 ft steps) and Mach (0..1, 0.2 steps),
/// extrapolated outside, then linear in power between idle and military
/// (0..50 %) or military and maximum (50..100 %). Negative altitudes use
/// 0.01 ft, as the benchmark does.
#[inline(always)]
pub fn thrust(power: f64, alt_ft: f64, mach: f64) -> f64 {
    thrust_with(TableSet::AeroBench, power, alt_ft, mach)
}

/// [`thrust`] from the thrust tables of `tables`.
#[inline(always)]
pub fn thrust_with(tables: TableSet, power: f64, alt_ft: f64, mach: f64) -> f64 {
    let data = tables.data();
    let alt_ft = if alt_ft < 0.0 { 0.01 } else { alt_ft };
    let h = 0.0001 * alt_ft;
    // Saturating casts (NaN -> 0), truncating towards zero as `trunc` would
    // (without its library call), clamped to the table's cells.
    #[allow(clippy::cast_possible_truncation)]
    let i = (h as i32).clamp(0, 4);
    let dh = h - f64::from(i);
    let rm = 5.0 * mach;
    #[allow(clippy::cast_possible_truncation)]
    let m = (rm as i32).clamp(0, 4);
    let dm = rm - f64::from(m);
    // Both are in 0..=4 after the clamps.
    #[allow(clippy::cast_sign_loss)]
    let (i, m) = (i as usize, m as usize);
    let cdh = 1.0 - dh;
    let lookup = |table: &[[f64; 6]; 6]| {
        let s = table[m][i] * cdh + table[m][i + 1] * dh;
        let t = table[m + 1][i] * cdh + table[m + 1][i + 1] * dh;
        s + (t - s) * dm
    };
    let military = lookup(data.thrust_mil);
    if power < 50.0 {
        let idle = lookup(data.thrust_idle);
        idle + (military - idle) * power * 0.02
    } else {
        let maximum = lookup(data.thrust_max);
        military + (maximum - military) * (power - 50.0) * 0.02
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
