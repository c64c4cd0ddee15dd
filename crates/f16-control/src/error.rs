//! The crate's error type.

/// What went wrong in a control design.
///
/// Variants name the offending matrix or field, so that a message shown to a
/// user says what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A matrix has the wrong shape.
    #[error("matrix `{matrix}` must be {expected_rows}x{expected_cols}, got {rows}x{cols}")]
    Dimension {
        /// The matrix (`"A"`, `"B"`, `"Q"`, `"R"`, ...).
        matrix: &'static str,
        /// Required number of rows.
        expected_rows: usize,
        /// Required number of columns.
        expected_cols: usize,
        /// Actual number of rows.
        rows: usize,
        /// Actual number of columns.
        cols: usize,
    },
    /// A matrix has a NaN or infinite entry.
    #[error("matrix `{matrix}` has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// The matrix.
        matrix: &'static str,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
    },
    /// A weight matrix is not symmetric.
    #[error("matrix `{matrix}` must be symmetric (relative asymmetry {asymmetry:e})")]
    NotSymmetric {
        /// The matrix.
        matrix: &'static str,
        /// `||M - M^T||_F / ||M||_F`.
        asymmetry: f64,
    },
    /// A weight matrix lacks the required definiteness (`R` must be positive
    /// definite, `Q` positive semidefinite).
    #[error("matrix `{matrix}` must be {required} (smallest eigenvalue {min_eigenvalue:e})")]
    Definiteness {
        /// The matrix.
        matrix: &'static str,
        /// `"positive definite"` or `"positive semidefinite"`.
        required: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// `(A, B)` is not stabilizable: an eigenvalue of `A` in the closed right
    /// half-plane is uncontrollable.
    #[error("(A, B) is not stabilizable: the mode {re} + {im}i of A cannot be moved by the inputs")]
    NotStabilizable {
        /// Real part of the offending eigenvalue.
        re: f64,
        /// Imaginary part of the offending eigenvalue.
        im: f64,
    },
    /// `(A, Q)` is not detectable: an eigenvalue of `A` in the closed right
    /// half-plane is not seen by the state weight.
    #[error("(A, Q) is not detectable: the mode {re} + {im}i of A has no weight in Q")]
    NotDetectable {
        /// Real part of the offending eigenvalue.
        re: f64,
        /// Imaginary part of the offending eigenvalue.
        im: f64,
    },
    /// The solver did not reach a solution passing its checks.
    #[error("Riccati solve did not converge: {reason}")]
    NoConvergence {
        /// What failed (iteration count, residual, stability).
        reason: String,
    },
    /// A linear-algebra kernel failed (e.g. an eigenvalue iteration).
    #[error("linear algebra failure in {step}")]
    LinearAlgebra {
        /// The step that failed.
        step: &'static str,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, ControlError>;
