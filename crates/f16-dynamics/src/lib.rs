//! The nonlinear F-16 of Stevens & Lewis (*Aircraft Control and Simulation*,
//! Appendix A) as flown by the AeroBench benchmark: derivatives, air data,
//! engine, envelope check, trim and linearization.
//!
//! - [`F16`] evaluates the 13-state model ([`F16::derivatives`], the hot
//!   path: fixed-size `f64` arrays, no allocation, no `Result`), configured
//!   by [`F16Settings`]: the aerodynamic data ([`AeroModel::Stevens`] tables,
//!   the same tables in NASA's transcription [`AeroModel::StevensNasa`], or
//!   [`AeroModel::Morelli`] polynomials) and the centre of gravity `xcg`.
//!   [`F16::aero_coefficients`] and [`F16::thrust_lbf`] give the model's
//!   total coefficients and thrust on their own.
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
//! # Data provenance
//!
//! The Stevens & Lewis data exists in two transcriptions ([`TableSet`]):
//!
//! - **AeroBench** (`aero/tables.rs`, the default, what the benchmark and the
//!   paper flew): the numbers of AeroBenchVVPython
//!   (`code/aerobench/lowlevel/*.py`) and of the MATLAB AeroBenchVV, which
//!   agree with each other on every entry below.
//! - **NASA** (`aero/nasa_tables.rs`, [`AeroModel::StevensNasa`]): the
//!   NESC F-16 check-case package of NASA/TM-2015-218675, `F16_aero.dml`
//!   (mod P, 2013-10-21; E. B. Jackson's DAVE-ML encoding of Garza & Morelli,
//!   NASA TM-2003-212145) and `F16_prop.dml` (2012-08-07), as kept in
//!   `github:nasa/simupy-flight`, `NESC_data/All_models/F16_package/`.
//!
//! Compared entry by entry (852 entries; the unit test
//! `the_sets_differ_in_the_nine_documented_entries` pins the list), the sets
//! differ in nine entries:
//!
//! | table | entry | AeroBench | NASA | NASA - AeroBench |
//! |---|---|---|---|---|
//! | `CZ` | alpha 5 deg | -0.415 | -0.416 | -0.001 |
//! | `CZ` | alpha 20 deg | -1.355 | -1.366 | -0.011 |
//! | `DLDR` | beta -10, alpha 30 deg | -0.002 | 0.000 | +0.002 |
//! | damping `CYp` | alpha 45 deg | -2.27 | -0.227 | +2.043 |
//! | damping `Cmq` | alpha -5 deg | -0.540 | -5.40 | -4.86 |
//! | idle thrust | Mach 0.6, 10,000 ft | -170 lbf | -710 lbf | -540 lbf |
//! | max thrust | Mach 0.6, 50,000 ft | 3215 lbf | 3215.3 lbf | +0.3 lbf |
//! | max thrust | Mach 0.8, sea level | 26070 lbf | 28070 lbf | +2000 lbf |
//! | max thrust | Mach 1.0, sea level | 28886 lbf | 28885 lbf | -1 lbf |
//!
//! (`DLDR` at beta -30, alpha 30 deg is `-0.000` in AeroBench and `.000` in
//! NASA's file: the same number.) One constant differs as well: the sideslip
//! factor of `C_Z`, `1 - (beta_deg / k)^2`, has `k = 57.3` in AeroBench (as
//! in the book's function CZ) and `k = 180 / 3.14159265` in NASA's file,
//! which moves `C_Z` by about 1e-7 at 2.3 deg of sideslip. Which value the
//! printed book has was not checked here. Where the two disagree by a
//! misplaced digit, NASA's value is mostly the smooth one: `Cmq` -7.21,
//! **-5.40**, -5.23 against AeroBench's -0.540; `CYp` 0.529, 0.298,
//! **-0.227**; idle thrust at Mach 0.6 -1020, **-710**, -300 lbf across
//! altitude. Not so for the sea-level maximum thrust over Mach 0..1: 20000,
//! 21420, 22700, 24240, then AeroBench's 26070 continues the rise more
//! evenly than NASA's 28070 before 28885/28886.
//!
//! NASA's 16 aerodynamic static check cases sit at alpha 5 deg (one at 16.2
//! deg), so they see only the two `CZ` entries; of the 9 propulsion cases
//! only the sea-level Mach 1 maximum thrust sees a differing entry. The
//! AeroBench set misses exactly those (`C_Z` by 1.0e-3 in 15 shots and
//! 2.6e-3 in the skewed one, thrust by 1 lbf); the NASA set passes all 25
//! (`tests/it/nasa_check_cases.rs`, `test_data/README.md`).
//!
//! Both sets keep the book's look-up rules, which differ from the DAVE-ML
//! files outside the tables: the model extrapolates linearly beyond the
//! breakpoints (alpha -10..45 deg, elevator +-24 deg, beta +-30 deg, Mach
//! 0..1, altitude 0..50,000 ft) where the files clamp
//! (`extrapolate="neither"`). NASA's moments are about the 0.35 cbar
//! reference, the model's default `xcg`.
//!
//! Licence: neither DAVE-ML file carries a licence line of its own; the only
//! rights statement inside `F16_aero.dml` is the embedded comment
//! "[f16_aero.m] Copyright (C) 2000 Eugene A. Morelli" of the MATLAB source it
//! encodes. The repository holding them is released under the NASA Open
//! Source Agreement 1.3 ("Copyright (c) 2021 United States Government as
//! represented by the Administrator of the National Aeronautics and Space
//! Administration. All Rights Reserved."). Only numbers (tables and check
//! values) are transcribed here, with their source named.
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
pub mod math;
mod model;
pub mod real;
mod state;
mod trim;

/// The linear-algebra crate of [`LinearModel`]'s matrices, re-exported so
/// users need not pin a matching version.
pub use nalgebra;

pub use aero::{AeroInputs, AeroModel, TableSet};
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
