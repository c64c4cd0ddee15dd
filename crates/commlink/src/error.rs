//! The crate's error type.

use rcp_metrics::{Compact, Probability, RcpError, Seconds};

/// An input to a link model, a trace, a delay line or a channel was invalid.
///
/// Every variant names the offending field as the caller knows it (e.g.
/// `"horizon_s"` or `"latency_s"`) and, where it applies, the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinkError {
    /// A validated value from `rcp-metrics` ([`Probability`], [`Seconds`],
    /// [`rcp_metrics::Rate`], [`rcp_metrics::LinkRates`]) was out of range;
    /// the inner error names the field.
    #[error(transparent)]
    Rcp(#[from] RcpError),
    /// A number was NaN, infinite where a finite value is needed, or outside
    /// its allowed range.
    #[error("`{field}` must be {allowed}, got {}", Compact(*.value))]
    OutOfRange {
        /// The name of the offending field.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range, in words or interval notation.
        allowed: &'static str,
    },
    /// A time that must increase from call to call (a push into a delay line,
    /// a switching time of a trace, a send time) did not.
    #[error(
        "`{field}` must be greater than the previous value {}, got {}",
        Compact(*.previous),
        Compact(*.value)
    )]
    NotIncreasing {
        /// The name of the offending field.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The previous value, which `value` must exceed.
        previous: f64,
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
    /// A delay line was read at a time older than its oldest retained sample
    /// (the sample was overwritten): raise `max_delay_s` or lower the push
    /// rate.
    #[error(
        "`t_s` = {} s is older than the oldest retained sample ({} s); raise `max_delay_s` or push less often",
        Compact(*.t_s),
        Compact(*.oldest_s)
    )]
    TooOld {
        /// The requested time (s).
        t_s: f64,
        /// The oldest time still held (s).
        oldest_s: f64,
    },
    /// A link log cannot be read: which log, where in it and which field.
    #[error("{log}, {at}: `{field}` {reason}")]
    Log {
        /// The log's name (its file).
        log: String,
        /// Where: `line 12` or `byte 4096`.
        at: String,
        /// The field at fault.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A measured link's record is shorter than a flight.
    #[error(
        "{log} is {} s long, shorter than the flight's {} s horizon; allow wrapping (`wrap = true`) or fly a shorter mission",
        Compact(*.duration_s),
        Compact(*.horizon_s)
    )]
    LogTooShort {
        /// The log's name.
        log: String,
        /// The record's length (s).
        duration_s: f64,
        /// The flight's trace horizon (s).
        horizon_s: f64,
    },
    /// A bounded buffer is full: more messages in flight than `max_in_flight`.
    #[error("`max_in_flight` = {capacity} messages are already in flight")]
    InFlightFull {
        /// The capacity that was exceeded.
        capacity: usize,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, LinkError>;

/// A finite, non-negative duration in seconds, naming `field` otherwise.
pub(crate) fn seconds(field: &'static str, value: f64) -> Result<f64> {
    Ok(Seconds::new_named(field, value)?.get())
}

/// A probability in `[0, 1]`, naming `field` otherwise.
pub(crate) fn probability(field: &'static str, value: f64) -> Result<Probability> {
    Ok(Probability::new_named(field, value)?)
}

/// A finite, strictly positive number, naming `field` otherwise.
pub(crate) fn positive(field: &'static str, value: f64, allowed: &'static str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(LinkError::OutOfRange {
            field,
            value,
            allowed,
        })
    }
}

/// A probability computed by a formula that is mathematically in `[0, 1]`
/// but may leave it by a rounding error (never for user input).
pub(crate) fn saturating_probability(value: f64) -> Probability {
    let v = if value.is_nan() {
        0.0
    } else {
        value.clamp(0.0, 1.0)
    };
    // In [0, 1] by construction, so `new` cannot fail; fall back to zero
    // rather than panic.
    Probability::new(v).unwrap_or(Probability::ZERO)
}
