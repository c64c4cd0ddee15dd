//! The crate's error type.

use crate::Compact;

/// An input to an RCP formula was outside its allowed range.
///
/// Every variant names the offending field (as the caller knows it, e.g.
/// `"availability"` or `"latency_s"`) and, where it applies, the allowed range,
/// so that a message shown to a user says what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RcpError {
    /// A number was NaN, infinite where a finite value is needed, or outside
    /// its allowed range.
    #[error("`{field}` must be {allowed}, got {}", Compact(*.value))]
    OutOfRange {
        /// The name of the offending field.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range, in words or interval notation (e.g. `"in [0, 1]"`).
        allowed: &'static str,
    },
    /// Two fields that are each valid contradict each other.
    #[error(
        "`{field}` ({}) must be {relation} `{other}` ({})",
        Compact(*.value),
        Compact(*.other_value)
    )]
    Inconsistent {
        /// The name of the first field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The relation that should hold, e.g. `"at most"`.
        relation: &'static str,
        /// The name of the second field.
        other: &'static str,
        /// Its value.
        other_value: f64,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, RcpError>;
