//! Flight control of the AeroBench F-16 as flown by the paper.
//!
//! - [`riccati`]: a checked continuous-time algebraic Riccati solver on
//!   `faer` and [`lqr`] design (`K = R^{-1} B^T P`).
//! - [`lowlevel`]: the LQR inner loop with integral action
//!   ([`LowLevelController`], gains [`LqrGains`], [`Equilibrium`],
//!   [`ControlLimits`]) and the 16-state closed-loop derivative
//!   ([`LowLevelController::closed_loop`]).
//! - [`autopilot`]: the [`Autopilot`] trait and the benchmark's
//!   [`WaypointAutopilot`].
//! - [`design`](mod@design): the benchmark's gain design pipeline (trim, linearize,
//!   augmented systems, LQR) at any design point and weights
//!   ([`DesignSettings`], [`design()`]).
//! - [`margins`]: stability margins and the delay margin of a state-feedback
//!   loop broken at the plant input, and of the inner loop's five loops
//!   ([`margins::inner_loop_margins`]).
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

mod angle;
pub mod autopilot;
pub mod design;
mod error;
pub mod lowlevel;
pub mod margins;
pub mod riccati;

pub use autopilot::{
    Autopilot, AutopilotError, Waypoint, WaypointAutopilot, WaypointAutopilotSettings,
    WaypointTarget,
};
pub use design::{Design, DesignError, DesignSettings, LqrWeights, design};
pub use error::{ControlError, Result};
pub use lowlevel::{
    ClosedLoopOutput, ClosedLoopState, ControlLimits, Equilibrium, LowLevelController, LqrGains,
    NUM_CLOSED_LOOP_STATES, References,
};
pub use riccati::{CareSolution, RiccatiSettings, lqr, solve_care};
