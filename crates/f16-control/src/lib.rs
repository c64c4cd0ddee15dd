//! Flight control of the AeroBench F-16 (work in progress): a
//! continuous-time algebraic Riccati solver and LQR design on `faer`.
//!
//! # Example
//! The double integrator `x'' = u` with `Q = I`, `R = 1` has the LQR gain
//! `K = [1, sqrt(3)]`.
//!
//! ```
//! use faer::mat;
//! use f16_control::lqr;
//!
//! let a = mat![[0.0, 1.0], [0.0, 0.0]];
//! let b = mat![[0.0], [1.0]];
//! let q = mat![[1.0, 0.0], [0.0, 1.0]];
//! let r = mat![[1.0]];
//! let sol = lqr(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())?;
//! assert!((sol.k[(0, 0)] - 1.0).abs() < 1e-12);
//! assert!((sol.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod error;
pub mod riccati;

pub use error::{ControlError, Result};
pub use riccati::{CareSolution, RiccatiSettings, lqr, solve_care};
