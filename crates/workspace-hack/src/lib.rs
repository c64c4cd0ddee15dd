//! Build-only: this crate has no code. It depends on the workspace's shared
//! dependencies with the union of the features the workspace asks for, so
//! that a command that builds one part of the workspace (`cargo test -p
//! mission-sim`, `maturin build`, `cargo run`) compiles each dependency with
//! the same features as any other, and CI's release builds share their
//! artifacts. See `Cargo.toml` and `docs/ci.md`.
//!
//! Nothing in it is called: its effect is on Cargo's feature resolution,
//! which `.ci/feature-sets` checks. It compiles like any crate:
//!
//! ```
//! extern crate rpas_workspace_hack as _;
//! ```
