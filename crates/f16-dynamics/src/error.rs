//! Error types of the crate.

use crate::Compact;

/// An invalid parameter of a settings struct or of a request.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParameterError {
    /// A numeric field is outside its allowed closed range (or not finite).
    #[error(
        "{field} = {} is outside the allowed range [{}, {}]",
        Compact(*.value),
        Compact(*.min),
        Compact(*.max)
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
