//! Link switches: everything the link's on/off trace does to the loop, in
//! one place.
//!
//! The trace `X(t)` (from `commlink`) switches at instants `s_k`. Whether a
//! command arrives at `t` ([`LinkState::ok`]):
//!
//! - the paper's rule ([`crate::ArrivalRule::Paper`]): `X(t)` at the
//!   application instant; the uplink view switches at `s_k`;
//! - the packet rule with the continuous station: the telemetry of
//!   `t - D` left while on and the command of `t - eps_up` left while on;
//!   the downlink view switches at `s_k + D`, the uplink view at
//!   `s_k + eps_up` ([`LinkSwitches`]);
//! - the packet rule with the sampled station: each frame's own send
//!   instants decide (the channels of `sampled_station.rs`), and the
//!   on-board side declares the link lost after the lost-link timeout
//!   without a command frame ([`commands_arrive`]);
//! - on board: the link is ignored.
//!
//! When commands stop arriving the on-board side keeps what was arriving
//! ([`LostLinkHold::hold`]) and the level-hold fallback's integrators
//! restart (the closed loop's `set_link`); while they do not arrive, the
//! lost-link policy gives the command ([`LostLinkHold::autopilot_refs`],
//! [`LostLinkHold::pilot_command`], with the fallback law
//! [`level_hold_refs`]).

use commlink::LinkTrace;
use f16_control::autopilot::sin_flight_path_angle;
use f16_control::{References, WaypointAutopilotSettings};
use f16_dynamics::{ControlVector, StateTrig, StateVector, idx};

use super::continuous_station::Delays;
use super::plant::Plant;
use super::stops::{Stop, StopKind};
use crate::{ArrivalRule, LostLinkPolicy};

/// The link as the on-board side sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkState {
    /// Commands arrive.
    pub(crate) ok: bool,
    /// The uplink view of the trace is on.
    pub(crate) up_on: bool,
    /// The downlink view of the trace is on.
    pub(crate) down_on: bool,
}

/// What the on-board side keeps from the instant the link was lost.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LostLinkHold {
    /// The last command that arrived (saturated): `hold-last` under remote
    /// piloting.
    pub(crate) held_u: ControlVector,
    /// The last references that arrived: `hold-last` (and the held throttle
    /// of `zero-commands`) under the remote autopilot.
    pub(crate) held_refs: References,
    /// The altitude (ft) the level-hold fallback holds.
    pub(crate) level_alt_ft: f64,
    /// The airspeed (ft/s) the level-hold fallback holds.
    pub(crate) level_vt_ftps: f64,
}

/// The remote pilot's command while no command arrives.
#[derive(Debug, Clone, Copy)]
pub(crate) enum PilotCommand {
    /// A held command (`zero-commands`: zeros; `hold-last`: the last one
    /// that arrived).
    Held(ControlVector),
    /// The level-hold fallback flies these references on its own
    /// integrators.
    LevelHold(References),
}

impl LostLinkHold {
    /// Commands stop arriving, the station's side having applied `u`
    /// (held saturated to the channels' limits `lim`) and `refs` at the
    /// aircraft state `x`, whose altitude and airspeed the fallback takes
    /// as targets.
    pub(crate) fn hold(
        &mut self,
        u: &ControlVector,
        refs: References,
        lim: &[[f64; 2]; 4],
        x: &StateVector,
    ) {
        self.held_u = std::array::from_fn(|k| u[k].min(lim[k][1]).max(lim[k][0]));
        self.held_refs = refs;
        self.level_alt_ft = x[idx::ALT];
        self.level_vt_ftps = x[idx::VT];
    }

    /// The remote autopilot's references while no command arrives, by the
    /// plant's lost-link policy.
    #[inline]
    pub(crate) fn autopilot_refs<G>(
        &self,
        plant: &Plant<G>,
        x: &StateVector,
        trig: &StateTrig,
    ) -> References {
        match plant.settings.lost_link {
            LostLinkPolicy::ZeroCommands => References {
                throttle: self.held_refs.throttle,
                ..References::default()
            },
            LostLinkPolicy::HoldLast => self.held_refs,
            LostLinkPolicy::LevelHold => self.level_hold(plant, x, trig),
        }
    }

    /// The remote pilot's command while no command arrives, by the plant's
    /// lost-link policy.
    #[inline]
    pub(crate) fn pilot_command<G>(
        &self,
        plant: &Plant<G>,
        x: &StateVector,
        trig: &StateTrig,
    ) -> PilotCommand {
        match plant.settings.lost_link {
            LostLinkPolicy::ZeroCommands => PilotCommand::Held([0.0; 4]),
            LostLinkPolicy::HoldLast => PilotCommand::Held(self.held_u),
            LostLinkPolicy::LevelHold => PilotCommand::LevelHold(self.level_hold(plant, x, trig)),
        }
    }

    /// The fallback's references towards the held altitude and airspeed.
    #[inline]
    fn level_hold<G>(&self, plant: &Plant<G>, x: &StateVector, trig: &StateTrig) -> References {
        level_hold_refs(
            &plant.ap_settings,
            x,
            trig,
            self.level_alt_ft,
            self.level_vt_ftps,
        )
    }
}

/// The on-board fallback law: wings level, hold altitude and airspeed.
fn level_hold_refs(
    s: &WaypointAutopilotSettings,
    x: &StateVector,
    trig: &StateTrig,
    alt_ft: f64,
    vt_ftps: f64,
) -> References {
    let h_dot = x[idx::VT] * sin_flight_path_angle(trig);
    let nz = s.altitude_gain * (alt_ft - x[idx::ALT]) - s.climb_rate_gain * h_dot;
    References {
        nz_g: nz.min(s.nz_limits_g[1]).max(s.nz_limits_g[0]),
        ps_radps: s.roll_gain * (0.0 - x[idx::PHI]) - s.roll_rate_gain * x[idx::P],
        ny_r: 0.0,
        throttle: (s.throttle_gain * (vt_ftps - x[idx::VT])).clamp(0.0, 1.0),
    }
}

/// The trace's switches as the uplink and downlink views see them, in time
/// order (see the module docs).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkSwitches<'a> {
    switches_s: &'a [f64],
    next_up: usize,
    next_down: usize,
    shift_up_s: f64,
    shift_down_s: f64,
}

impl<'a> LinkSwitches<'a> {
    /// The views of `trace` for a run: `remote` (the link matters),
    /// `frames_decide` (the sampled station under the packet rule, whose
    /// channels see the trace instead), with the continuous station's
    /// `delays`.
    pub(crate) fn new(
        trace: &'a LinkTrace,
        arrival: ArrivalRule,
        remote: bool,
        frames_decide: bool,
        delays: &Delays,
    ) -> Self {
        let sw = trace.switches_s();
        let packet = arrival == ArrivalRule::Packet;
        let (mut next_up, mut next_down) = (0, if packet { 0 } else { sw.len() });
        if !remote || frames_decide {
            next_up = sw.len();
            next_down = sw.len();
        }
        Self {
            switches_s: sw,
            next_up,
            next_down,
            shift_up_s: if packet { delays.eps_up_s } else { 0.0 },
            shift_down_s: delays.d_s,
        }
    }

    fn next_up_s(&self) -> f64 {
        self.switches_s
            .get(self.next_up)
            .map_or(f64::INFINITY, |s| s + self.shift_up_s)
    }

    fn next_down_s(&self) -> f64 {
        self.switches_s
            .get(self.next_down)
            .map_or(f64::INFINITY, |s| s + self.shift_down_s)
    }

    /// Applies the switches due by `t` to `state`'s views; whether there
    /// were any.
    pub(crate) fn apply_due(&mut self, t: f64, state: &mut LinkState) -> bool {
        let mut any = false;
        loop {
            if self.next_up_s() <= t {
                state.up_on = !state.up_on;
                self.next_up += 1;
            } else if self.next_down_s() <= t {
                state.down_on = !state.down_on;
                self.next_down += 1;
            } else {
                return any;
            }
            any = true;
        }
    }

    /// `stop`, or the next switch of either view if earlier.
    pub(crate) fn next_stop(&self, stop: Stop) -> Stop {
        stop.or_earlier(self.next_up_s(), StopKind::UplinkSwitch)
            .or_earlier(self.next_down_s(), StopKind::DownlinkSwitch)
    }
}

/// Whether commands arrive at `t`: both views on (or on board); with the
/// sampled station under the packet rule, before `lost_at_s` (the last
/// command frame's arrival plus the lost-link timeout).
pub(crate) fn commands_arrive(
    state: &LinkState,
    remote: bool,
    lost_at_s: Option<f64>,
    t: f64,
) -> bool {
    match lost_at_s {
        Some(lost_at) => t < lost_at,
        None => !remote || (state.up_on && state.down_on),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn delays(eps_up_s: f64, eps_down_s: f64) -> Delays {
        Delays {
            eps_up_s,
            eps_down_s,
            d_s: eps_up_s + eps_down_s,
        }
    }

    fn on() -> LinkState {
        LinkState {
            ok: true,
            up_on: true,
            down_on: true,
        }
    }

    /// `(t, commands arrive)` at the instants `ts` for a trace off on
    /// [1, 2) s with the given rule and delays.
    fn arrivals(arrival: ArrivalRule, d: &Delays, ts: &[f64]) -> Vec<bool> {
        let trace = LinkTrace::from_switches(true, vec![1.0, 2.0], 10.0).unwrap();
        let mut sw = LinkSwitches::new(&trace, arrival, true, false, d);
        let mut state = on();
        ts.iter()
            .map(|&t| {
                sw.apply_due(t, &mut state);
                commands_arrive(&state, true, None, t)
            })
            .collect()
    }

    #[test]
    fn under_the_paper_rule_the_mask_acts_at_application() {
        // The outage [1, 2) s is seen at once, whatever the delays.
        let d = delays(0.1, 0.2);
        let ts = [0.99, 1.0, 1.5, 1.99, 2.0, 2.05, 2.2, 2.3];
        let got = arrivals(ArrivalRule::Paper, &d, &ts);
        assert_eq!(got, [true, false, false, false, true, true, true, true]);
    }

    #[test]
    fn under_the_packet_rule_both_sends_must_be_on() {
        // eps_up = 0.1, D = 0.3: commands stop at 1 + 0.1 (the command's
        // send at t - 0.1 falls in the outage), return when both the
        // command's send (t - 0.1 >= 2) and the telemetry's (t - 0.3 >= 2)
        // are on again: at 2 + D (a hair after 2.3 s: D = 0.1 + 0.2 rounds
        // up).
        let d = delays(0.1, 0.2);
        let ts = [1.05, 1.1, 1.2, 2.0, 2.1, 2.2, 2.29, 2.31, 3.0];
        let got = arrivals(ArrivalRule::Packet, &d, &ts);
        assert_eq!(
            got,
            [true, false, false, false, false, false, false, true, true]
        );
    }

    #[test]
    fn the_next_switch_is_a_stop_of_its_view() {
        let trace = LinkTrace::from_switches(true, vec![1.0, 2.0], 10.0).unwrap();
        let d = delays(0.1, 0.2);
        let mut sw = LinkSwitches::new(&trace, ArrivalRule::Packet, true, false, &d);
        let end = Stop::at(10.0, StopKind::End);
        assert_eq!(sw.next_stop(end), Stop::at(1.1, StopKind::UplinkSwitch));
        let mut state = on();
        assert!(sw.apply_due(1.1, &mut state));
        assert!(!state.up_on && state.down_on);
        let s = sw.next_stop(end);
        assert_eq!(s.kind, StopKind::DownlinkSwitch);
        assert!((s.t_s - 1.3).abs() < 1e-12);
        assert!(!sw.apply_due(1.2, &mut state), "nothing due at 1.2 s");
        // On board, or with frames deciding: the views never switch.
        for (remote, frames) in [(false, false), (true, true)] {
            let sw = LinkSwitches::new(&trace, ArrivalRule::Packet, remote, frames, &d);
            assert_eq!(sw.next_stop(end), end);
        }
    }

    #[test]
    fn the_sampled_station_times_out_instead() {
        let mut state = on();
        state.up_on = false;
        assert!(commands_arrive(&state, true, Some(1.0), 0.99));
        assert!(!commands_arrive(&state, true, Some(1.0), 1.0));
        assert!(commands_arrive(&state, false, None, 0.0), "on board");
        assert!(!commands_arrive(&state, true, None, 0.0));
    }
}
