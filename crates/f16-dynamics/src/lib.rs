//! The nonlinear F-16 of Stevens & Lewis (*Aircraft Control and Simulation*,
//! Appendix A) as flown by the AeroBench benchmark: derivatives, air data,
//! engine, envelope check, trim and linearization.
//!
//! - [`F16`] evaluates the 13-state model ([`F16::derivatives`], the hot
//!   path: fixed-size `f64` arrays, no allocation, no `Result`), configured
//!   by [`F16Settings`]: the aerodynamic data ([`AeroModel::Stevens`] tables
//!   or [`AeroModel::Morelli`] polynomials) and the centre of gravity `xcg`.
//! - [`State`] and [`Control`] name the entries of [`StateVector`] and
//!   [`ControlVector`]; [`idx`] gives their positions; [`StateTrig`] holds
//!   the sines and cosines of a state's angles for callers that evaluate
//!   several functions at one state ([`F16::derivatives_with_trig`]).
//! - [`Envelope`] reports, as an [`EnvelopeViolation`], when a state leaves
//!   the region where the data is valid.
//! - [`trim()`] finds steady flight ([`TrimTarget`], [`TrimCondition`]) by
//!   bounded Levenberg-Marquardt with `clarabel` QP steps ([`TrimSettings`]).
//! - [`linearize()`] gives the numerical `A, B, C, D` ([`LinearModel`]) with
//!   the benchmark's output vector and documented conventions
//!   ([`OutputOptions`]).
//! - [`atmosphere`], [`engine`] and [`aero`] expose the model's parts.
//!
//! # Example
//! ```
//! use f16_dynamics::{AeroModel, F16, F16Settings, idx};
//!
//! let f16 = F16::new(F16Settings { aero: AeroModel::Stevens, ..F16Settings::default() })?;
//! // The benchmark's rounded wings-level trim at 502 ft/s and 1000 ft.
//! let x = [502.0, 0.0389, 0.0, 0.0, 0.0389, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, 9.0567];
//! let u = [0.1395, -0.7496, 0.0, 0.0];
//! let d = f16.derivatives(&x, &u);
//! assert!(d.xdot[idx::VT].abs() < 0.05);
//! assert!(d.nz_g.abs() < 0.01);
//! f16_dynamics::Envelope::default().check(&x)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod aero;
pub mod atmosphere;
mod display;
pub mod engine;
mod envelope;
mod error;
pub mod linearize;
mod model;
mod state;
mod trim;

/// The linear-algebra crate of [`LinearModel`]'s matrices, re-exported so
/// users need not pin a matching version.
pub use nalgebra;

pub use aero::AeroModel;
pub use display::Compact;
pub use envelope::{Envelope, EnvelopeViolation};
pub use error::ParameterError;
pub use linearize::{LinearModel, LinearizeSettings, OutputOptions, linearize};
pub use model::{ACCEL_ARM_FT, Derivatives, F16, F16Settings, G_FTPS2, RTOD};
pub use state::{
    Control, ControlVector, NUM_CONTROLS, NUM_STATES, State, StateTrig, StateVector, idx,
};
pub use trim::{
    TRIM_VARIABLES, TURN_TRIM_VARIABLES, Trim, TrimCondition, TrimError, TrimSettings, TrimTarget,
    trim,
};
