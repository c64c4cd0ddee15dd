//! Closed-form **Required Communication Performance (RCP)** metrics of a
//! command-and-control (C2) link modelled as a two-state (on/off)
//! continuous-time Markov chain, after the paper's section "Required
//! Communication Performance".
//!
//! Symbols and units follow the paper:
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `lambda_on` | off -> on rate; outages last `T_off ~ Exp(lambda_on)` | 1/s |
//! | `lambda_off` | on -> off rate; on periods last `T_on ~ Exp(lambda_off)` | 1/s |
//! | `P_A` | steady-state availability `lambda_on / (lambda_on + lambda_off)` | - |
//! | `P_A(t)` | availability at `t` starting on: `(1 - P_A) e^{-(lambda_on + lambda_off) t} + P_A` | - |
//! | `P_C(tau)` | continuity `e^{-lambda_off tau}` | - |
//! | `tau_msg` | transaction time `S_bits / R_bitrate` | s |
//! | `eps` | one-way latency (the control delay is `2 eps`) | s |
//! | `P_comm` | communicability `P_A e^{-lambda_off (tau_msg + eps)}` | - |
//!
//! The paper fixes `lambda_on + lambda_off = 1` per second, so that
//! `lambda_on = P_A` and `P_comm = P_A e^{-(1 - P_A)(tau_msg + eps)}`
//! ([`communicability_normalized`]).
//!
//! Main items:
//! - validated inputs [`Probability`], [`Seconds`], [`Rate`], [`Bitrate`];
//!   every constructor returns an [`RcpError`] naming the field and the
//!   allowed range;
//! - [`LinkRates`], the Markov link, with [`LinkRates::availability`],
//!   [`LinkRates::availability_at`], [`LinkRates::continuity`],
//!   [`LinkRates::communicability`] and the designer's inverse
//!   [`LinkRates::max_latency_for`]; [`LinkFamily::min_availability_for`]
//!   answers the other inverse;
//! - [`transaction_time`] and [`BitratePreset`] (VHF ACARS, AeroMACS, VDL
//!   Mode 2, each with its source);
//! - [`MeasuredMetrics`]: the empirical availability, continuity,
//!   communicability and outage statistics of a measured or sampled link
//!   record (any link, not only the Markov chain);
//! - [`RcpSpec`] (ICAO RCP 240/D built in, user-defined ones as data) and
//!   [`RcpSpec::check`], which returns a [`ComplianceReport`];
//! - [`Compact`], how every error message of the workspace writes a float
//!   (`1e308`, not 309 digits), and [`Named`], the one name table of each
//!   settings enum of the workspace.
//!
//! # Example
//! The paper's ACARS case: seven doubles per message over 2.4 kbit/s at
//! `P_A = 0.95` and `eps = 0.05 s`.
//!
//! ```
//! use rcp_metrics::{
//!     BitratePreset, LinkRates, Probability, Seconds, message_bits_for_doubles, transaction_time,
//! };
//!
//! let link = LinkRates::paper(0.95)?; // lambda_on = 0.95 /s, lambda_off = 0.05 /s
//! let bits = message_bits_for_doubles(7) as f64; // 448 bits
//! let tau_msg = transaction_time(bits, BitratePreset::VhfAcars.bitrate())?; // 0.18667 s
//! let eps = Seconds::new(0.05)?;
//!
//! let p_comm = link.communicability(tau_msg, eps);
//! assert!((p_comm.get() - 0.95 * (-0.05 * (tau_msg.get() + 0.05_f64)).exp()).abs() < 1e-15);
//!
//! // The largest one-way latency that keeps P_comm >= 0.94:
//! let limit = link.max_latency_for(Probability::new(0.94)?, tau_msg);
//! println!("P_comm = {p_comm:.6}, eps_max = {:?}", limit.map(|l| l.as_secs()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

mod display;
mod error;
mod link;
mod measured;
mod names;
pub mod spec;
mod transaction;
mod units;

pub use display::Compact;
pub use error::{RcpError, Result};
pub use link::{LatencyLimit, LinkFamily, LinkRates, communicability_normalized};
pub use measured::MeasuredMetrics;
pub use names::Named;
pub use spec::{Bound, ComplianceReport, Criterion, LinkPerformance, RcpSpec, Status};
pub use transaction::{
    BITS_PER_DOUBLE, Bitrate, BitratePreset, message_bits_for_doubles, transaction_time,
};
pub use units::{Probability, Rate, Seconds};
