//! Error types of the crate.

use crate::Compact;

/// An invalid parameter of a settings struct or of a request.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParameterError {
    /// A numeric field is outside its allowed closed range (or not finite).
    /// The message writes a bound that stands for an open one as such:
    /// `min = f64::MIN_POSITIVE` as `(0`, `f64::MIN` as `(-inf`, `f64::MAX`
    /// as `inf)`.
    #[error(
        "{field} = {} is outside the allowed range {}",
        Compact(*.value),
        Interval(*.min, *.max)
    )]
    OutOfRange {
        /// Name of the field, with its unit.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// Smallest allowed value.
        min: f64,
        /// Largest allowed value.
        max: f64,
    },
    /// A lower bound is not below its upper bound.
    #[error(
        "{field}: lower bound {} is not below upper bound {}",
        Compact(*.lower),
        Compact(*.upper)
    )]
    EmptyRange {
        /// Name of the bounded quantity, with its unit.
        field: &'static str,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// An aerodynamic model name other than `stevens`, `stevens-nasa` or
    /// `morelli`.
    #[error(
        "unknown aerodynamic model {name:?}: expected \"stevens\", \"stevens-nasa\" or \"morelli\""
    )]
    UnknownAeroModel {
        /// The name given.
        name: String,
    },
}

/// Checks that `value` is finite and within `min..=max`.
pub(crate) fn check_range(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<(), ParameterError> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(ParameterError::OutOfRange {
            field,
            value,
            min,
            max,
        })
    }
}

/// The range `[min, max]` of [`ParameterError::OutOfRange`] as people read
/// it: a lower bound of `f64::MIN_POSITIVE` (the smallest positive normal
/// float, how a check writes `> 0`) is written `(0`, `f64::MIN` or `-inf`
/// is `(-inf` and `f64::MAX` or `inf` is `inf)` (the check also refuses
/// non-finite values); any other bound is closed and written with
/// [`Compact`].
struct Interval(f64, f64);

impl std::fmt::Display for Interval {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Self(min, max) = *self;
        #[allow(clippy::float_cmp, reason = "exact sentinels of open bounds")]
        let (positive, unbounded_below, unbounded_above) = (
            min == f64::MIN_POSITIVE,
            min == f64::MIN || min == f64::NEG_INFINITY,
            max == f64::MAX || max == f64::INFINITY,
        );
        if positive {
            f.write_str("(0, ")?;
        } else if unbounded_below {
            f.write_str("(-inf, ")?;
        } else {
            write!(f, "[{}, ", Compact(min))?;
        }
        if unbounded_above {
            f.write_str("inf)")
        } else {
            write!(f, "{}]", Compact(max))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(min: f64, max: f64) -> String {
        ParameterError::OutOfRange {
            field: "vt_ftps",
            value: -5.0,
            min,
            max,
        }
        .to_string()
    }

    #[test]
    fn open_bounds_are_written_as_open_intervals() {
        assert_eq!(
            message(f64::MIN_POSITIVE, 5000.0),
            "vt_ftps = -5 is outside the allowed range (0, 5000]"
        );
        assert_eq!(
            message(f64::MIN, f64::MAX),
            "vt_ftps = -5 is outside the allowed range (-inf, inf)"
        );
        assert_eq!(
            message(0.0, f64::MAX),
            "vt_ftps = -5 is outside the allowed range [0, inf)"
        );
        assert_eq!(
            message(1e-6, 90.0),
            "vt_ftps = -5 is outside the allowed range [1e-6, 90]"
        );
    }
}
