//! Validated physical values: probabilities, durations, rates and bitrates.
//!
//! Each type can only hold a valid value; its constructors return
//! [`RcpError::OutOfRange`] naming the field otherwise. The `*_named`
//! constructors let a caller put its own field name (e.g. a CLI flag or a
//! configuration key) into the error.

use crate::error::{RcpError, Result};

/// A probability in `[0, 1]` (never NaN).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Probability(pub(crate) f64);

impl Probability {
    /// Probability zero.
    pub const ZERO: Self = Self(0.0);
    /// Probability one.
    pub const ONE: Self = Self(1.0);

    /// A probability from `value`, which must lie in `[0, 1]`.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] with field `"probability"` if `value` is NaN or
    /// outside `[0, 1]`.
    pub fn new(value: f64) -> Result<Self> {
        Self::new_named("probability", value)
    }

    /// Like [`Probability::new`], naming the field `field` in the error.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] if `value` is NaN or outside `[0, 1]`.
    pub fn new_named(field: &'static str, value: f64) -> Result<Self> {
        if (0.0..=1.0).contains(&value) {
            Ok(Self(value))
        } else {
            Err(RcpError::OutOfRange {
                field,
                value,
                allowed: "a probability in [0, 1]",
            })
        }
    }

    /// Clamps a computed value into `[0, 1]` (NaN becomes 0).
    ///
    /// For results of formulas that are mathematically in `[0, 1]` but may
    /// leave it by a rounding error; never use it on user input.
    pub(crate) fn saturating(value: f64) -> Self {
        if value.is_nan() {
            Self(0.0)
        } else {
            Self(value.clamp(0.0, 1.0))
        }
    }

    /// The value in `[0, 1]`.
    #[must_use]
    pub const fn get(self) -> f64 {
        self.0
    }

    /// The complement `1 - p`.
    #[must_use]
    pub fn complement(self) -> Self {
        Self(1.0 - self.0)
    }
}

impl std::fmt::Display for Probability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(&self.0, f)
    }
}

impl TryFrom<f64> for Probability {
    type Error = RcpError;
    fn try_from(value: f64) -> Result<Self> {
        Self::new(value)
    }
}

impl From<Probability> for f64 {
    fn from(p: Probability) -> f64 {
        p.0
    }
}

/// A non-negative, finite duration in seconds (s).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Seconds(pub(crate) f64);

impl Seconds {
    /// Zero seconds.
    pub const ZERO: Self = Self(0.0);

    /// A duration of `value` seconds, which must be finite and `>= 0`.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] with field `"duration_s"` otherwise.
    pub fn new(value: f64) -> Result<Self> {
        Self::new_named("duration_s", value)
    }

    /// Like [`Seconds::new`], naming the field `field` in the error.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] if `value` is NaN, infinite or negative.
    pub fn new_named(field: &'static str, value: f64) -> Result<Self> {
        if value.is_finite() && value >= 0.0 {
            Ok(Self(value))
        } else {
            Err(RcpError::OutOfRange {
                field,
                value,
                allowed: "a finite duration in [0, inf) s",
            })
        }
    }

    /// The duration in seconds.
    #[must_use]
    pub const fn get(self) -> f64 {
        self.0
    }
}

impl std::fmt::Display for Seconds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} s", self.0)
    }
}

impl TryFrom<f64> for Seconds {
    type Error = RcpError;
    fn try_from(value: f64) -> Result<Self> {
        Self::new(value)
    }
}

/// A strictly positive, finite rate in events per second (1/s).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Rate(pub(crate) f64);

impl Rate {
    /// A rate of `value` per second, which must be finite and `> 0`.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] with field `"rate_per_s"` otherwise.
    pub fn new(value: f64) -> Result<Self> {
        Self::new_named("rate_per_s", value)
    }

    /// Like [`Rate::new`], naming the field `field` in the error.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] if `value` is NaN, infinite, zero or negative.
    pub fn new_named(field: &'static str, value: f64) -> Result<Self> {
        if value.is_finite() && value > 0.0 {
            Ok(Self(value))
        } else {
            Err(RcpError::OutOfRange {
                field,
                value,
                allowed: "a finite rate in (0, inf) 1/s",
            })
        }
    }

    /// The rate in 1/s.
    #[must_use]
    pub const fn get(self) -> f64 {
        self.0
    }
}

impl TryFrom<f64> for Rate {
    type Error = RcpError;
    fn try_from(value: f64) -> Result<Self> {
        Self::new(value)
    }
}

/// Checks that `value` is finite and `>= 0`, naming `field` otherwise.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(RcpError::OutOfRange {
            field,
            value,
            allowed: "finite and in [0, inf)",
        })
    }
}
