//! Numbers written for people: [`Compact`], the way every error message of
//! the workspace prints a float.

use std::fmt;

/// A float written compactly: the shortest text that reads back as the same
/// `f64`, in scientific notation outside `1e-4 <= |x| < 1e9`.
///
/// Rust's `{}` on an `f64` never switches to an exponent, so `1e308` prints
/// as a 309-digit number and `1e-300` as 300 zeros; messages echo what a
/// user typed, and `{}` would bury the point. `Compact` prints `1e308`,
/// `2.5e-7`, `0.05` and `1500` instead (NaN and infinities as `NaN`, `inf`
/// and `-inf`).
///
/// ```
/// use rcp_metrics::Compact;
/// assert_eq!(Compact(1e308).to_string(), "1e308");
/// assert_eq!(Compact(-2.5e-7).to_string(), "-2.5e-7");
/// assert_eq!(Compact(0.05).to_string(), "0.05");
/// assert_eq!(Compact(1500.0).to_string(), "1500");
/// assert_eq!(Compact(f64::NAN).to_string(), "NaN");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compact(pub f64);

impl fmt::Display for Compact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let plain = x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs());
        if plain {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Compact;

    #[test]
    fn compact_round_trips_and_stays_short() {
        for x in [
            0.0,
            -0.0,
            1e308,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            0.1 + 0.2,
            123_456_789.0,
            1e9,
            9.999e-5,
            1e-4,
            -42.5,
        ] {
            let text = Compact(x).to_string();
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{text}"
            );
            assert!(text.len() <= 24, "{text}");
        }
        assert_eq!(Compact(f64::INFINITY).to_string(), "inf");
        assert_eq!(Compact(f64::NEG_INFINITY).to_string(), "-inf");
        assert_eq!(Compact(1e9).to_string(), "1e9");
        assert_eq!(Compact(123_456_789.0).to_string(), "123456789");
    }
}
