//! `rpas-c2`: an umbrella over the workspace crates.
//!
//! Each layer is a crate usable on its own; this crate re-exports them under
//! short names so that the top-level examples and cross-crate tests can use
//! the whole stack through one dependency.
//!
//! - [`rcp`]: closed-form Required Communication Performance metrics
//!   (the `rcp-metrics` crate).

pub use rcp_metrics as rcp;
