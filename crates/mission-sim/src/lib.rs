//! Missions and the closed-loop F-16 simulator with the C2 link in the
//! loop: the layer between the aircraft (`f16-dynamics`, `f16-control`),
//! the link (`commlink`) and the Monte Carlo sweeps (`mission-sweep`).
//!
//! # Flying a mission
//! - [`Mission`]: initial state, waypoints, capture range, time limit,
//!   model, gains, airspace; from a TOML file ([`Mission::from_toml`]) or a
//!   preset (`aerobench-waypoint`, `paper-s1`, `paper-s2`).
//! - [`Simulator`]: built once from a mission and [`SimSettings`] (autonomy
//!   split, lost-link policy, arrival rule, station, integrator, capture
//!   check), then flown many times with
//!   [`Simulator::fly`]`(p_a, eps_s, master_seed, sample_index) ->
//!   Result<`[`RunSummary`]`>`: no allocation per run after the first, the
//!   link trace drawn from `commlink::substream_rng(master_seed,
//!   sample_index, Substream::LINK)`, so sample `i` is bit-identical on any
//!   thread. [`Simulator::fly_link`] takes any `commlink::LinkModel` and
//!   separate uplink/downlink latencies; [`Simulator::fly_trace`] a given
//!   trace. Capture times: [`Simulator::waypoint_times_s`].
//! - [`Guidance`]: the seam for a user's guidance law
//!   ([`Simulator::with_guidance`]).
//! - [`integrate`]: the fixed-size RK4 and Dormand-Prince 5(4) steps with
//!   dense output.
//!
//! ```
//! use mission_sim::{Mission, Simulator};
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

mod guidance;
pub mod integrate;
pub mod mission;
mod outcome;
mod run;
mod settings;
mod simulator;
mod trajectory;

pub use guidance::{Guidance, ModalAutopilot, WaypointGuidance};
pub use mission::{Airspace, Mission, MissionError, MissionLink};
pub use outcome::{FailureReason, Outcome, RunSummary};
pub use settings::{
    ArrivalRule, Autonomy, CaptureCheck, Jitter, LostLinkPolicy, SampledStation, SimSettings,
    Station,
};
pub use simulator::{
    BatchRecord, BatchRun, SIM_STATES, SimError, SimState, Simulator, batch_lanes,
};
pub use trajectory::{Recording, RowContents, Trajectory, TrajectoryRow};
