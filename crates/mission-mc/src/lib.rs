//! Missions, the closed-loop F-16 simulator with the C2 link in the loop,
//! the Monte Carlo sweep driver, envelopes and figures: the top layer of
//! rpas-c2, on which the `rpas` program is built.
//!
//! # Flying a mission
//! - [`mission::Mission`]: initial state, waypoints, capture range, time
//!   limit, model, gains, airspace; from a TOML file
//!   ([`mission::Mission::from_toml`]) or a preset (`aerobench-waypoint`,
//!   `paper-s1`, `paper-s2`).
//! - [`sim::Simulator`]: built once from a mission and [`sim::SimSettings`]
//!   (autonomy split, lost-link policy, arrival rule, integrator, capture
//!   check), then flown many times with
//!   [`sim::Simulator::fly`]`(p_a, eps_s, master_seed, sample_index) ->
//!   Result<`[`sim::RunSummary`]`>`: no allocation per run after the first,
//!   the link trace drawn from `commlink::substream_rng(master_seed,
//!   sample_index, Substream::LINK)`, so sample `i` is bit-identical on any
//!   thread. [`sim::Simulator::fly_link`] takes any `commlink::LinkModel` and
//!   separate uplink/downlink latencies; [`sim::Simulator::fly_trace`] a
//!   given trace. Capture times: [`sim::Simulator::waypoint_times_s`].
//! - [`integrate`]: the fixed-size RK4 and Dormand-Prince 5(4) steps with
//!   dense output.
//!
//! ```
//! use mission_mc::mission::Mission;
//! use mission_mc::sim::Simulator;
//!
//! let mission = Mission::paper_s2();
//! let mut sim = Simulator::new(&mission, mission.default_settings())?;
//! let run = sim.fly(1.0, 0.0, 2024, 0)?; // P_A = 1, eps = 0, seed, sample
//! assert!(run.outcome.is_success());
//! assert_eq!(sim.waypoint_times_s().len(), 3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

pub mod envelope;
pub mod integrate;
pub mod mission;
pub mod plot;
pub mod sim;
pub mod sweep;
