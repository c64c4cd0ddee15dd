//! Missions, the closed-loop F-16 simulator with the C2 link in the loop,
//! the Monte Carlo sweep driver, envelopes and figures: the top layer of
//! rpas-c2, on which the `rpas` program is built.
//!
//! (Being written: modules are added as they land.)

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod integrate;
pub mod mission;
pub mod sim;
pub mod envelope;
pub mod plot;
pub mod sweep;
