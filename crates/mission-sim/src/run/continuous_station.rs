//! The continuous station (the paper's): the station's controller is a
//! continuous function of the delayed measurements, with constant
//! latencies `eps_up`, `eps_down` and `D = eps_up + eps_down`.
//!
//! The command applied on board at `t` is the one the station computed at
//! `t - eps_up` from the telemetry of `sigma = t - D`, read from the run's
//! dense-output history. Under remote piloting the station's integrators
//! `e(s) = E(s - eps_down) - E(-eps_down)` are those of the on-board clock
//! `E(t) = integral [y - AP(x)]`, integrated in `y` and read back delayed.
//! Before `t = 0` everything is frozen at the initial state and the
//! station's first command.
//!
//! Its stops ([`DelayedView`]): the station's view of each capture at
//! `t_c + D`, and the ends of the frozen pre-history at `eps_up` (the first
//! command computed from the state arrives) and `D` (the first telemetry of
//! a moving aircraft).

use f16_control::References;
use f16_dynamics::{ControlVector, NUM_STATES, StateTrig, StateVector};

use super::history::History;
use super::plant::Plant;
use super::saturation::{NO_LAW, Sat, saturated_law};
use super::state::{AIRCRAFT_AND_INTEGRATORS, N_INTEGRATORS, integrators};
use super::stops::{Stop, StopKind};
use crate::{Autonomy, Guidance, SimState};

/// The continuous station's latencies (all 0 with the sampled station,
/// whose delays live in its channels, and on board).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Delays {
    /// Uplink latency `eps_up`, s.
    pub(crate) eps_up_s: f64,
    /// Downlink latency `eps_down`, s.
    pub(crate) eps_down_s: f64,
    /// The control delay `D = eps_up + eps_down`, s.
    pub(crate) d_s: f64,
}

/// Before `t = 0` everything is frozen at the initial state and the
/// station's first command.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PreHistory {
    /// The station's command at `t = 0`.
    pub(crate) c0: ControlVector,
    /// The references at `t = 0`.
    pub(crate) ref0: References,
    /// The station's integrators before 0: `E(s) = s * dy0`.
    pub(crate) dy0: [f64; N_INTEGRATORS],
}

/// The target waypoint: of the true state, and as the station sees it at
/// `t - D`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Targets {
    /// The target of the true state (the captures so far).
    pub(crate) now: usize,
    /// The target the station flies to, seeing the captures `D` late.
    pub(crate) delayed: usize,
}

/// What the continuous station reads at one evaluation of the right-hand
/// side: the plant, the delayed state in the history, and the run's
/// delays, pre-history, targets and saturation modes.
pub(crate) struct ContinuousStation<'a, G> {
    /// The plant (guidance, inner loop, initial state).
    pub(crate) plant: &'a Plant<G>,
    /// The dense-output history the delayed telemetry is read from.
    pub(crate) hist: &'a History,
    /// The latencies.
    pub(crate) delays: &'a Delays,
    /// The frozen pre-history.
    pub(crate) pre: &'a PreHistory,
    /// The targets.
    pub(crate) targets: &'a Targets,
    /// The saturation modes of the applied command's channels.
    pub(crate) sat: &'a [Sat; 4],
}

/// What the continuous station's command at one instant reads besides its
/// law ([`ContinuousStation::view`]).
#[derive(Debug, Clone, Copy)]
pub(crate) enum StationView {
    /// No delay: the law at the current state, towards the current target.
    Undelayed {
        /// The current target.
        target: usize,
    },
    /// Remote piloting before the station's first command arrives
    /// (`t < eps_up`): its command at 0.
    First,
    /// The telemetry of `sigma = t - D` (the initial state before 0),
    /// towards the target the station sees then.
    Delayed {
        /// The station's target.
        target: usize,
        /// The aircraft state at `sigma`.
        xs: StateVector,
        /// The integrators at `sigma`.
        es: [f64; N_INTEGRATORS],
    },
}

impl StationView {
    /// The guidance law's references the command needs: towards which
    /// target at the current state, or at which delayed state.
    #[inline]
    pub(crate) const fn asks(&self) -> (Option<usize>, Option<(usize, &StateVector)>) {
        match self {
            Self::Undelayed { target } => (Some(*target), None),
            Self::First => (None, None),
            Self::Delayed { target, xs, .. } => (None, Some((*target, xs))),
        }
    }
}

impl<G: Guidance> ContinuousStation<'_, G> {
    /// What the command at `t` reads: the delayed telemetry from the
    /// history, or that none is needed.
    #[inline(always)]
    pub(crate) fn view(&self, t: f64) -> StationView {
        let Delays { eps_up_s, d_s, .. } = *self.delays;
        if d_s <= 0.0 {
            return StationView::Undelayed {
                target: self.targets.now,
            };
        }
        let remote_pilot = self.plant.settings.autonomy == Autonomy::RemotePilot;
        if remote_pilot && t - eps_up_s < 0.0 {
            return StationView::First;
        }
        let sigma = t - d_s;
        let (xs, es) = if sigma < 0.0 {
            let dy0 = self.pre.dy0;
            (
                self.plant.x0,
                [sigma * dy0[0], sigma * dy0[1], sigma * dy0[2]],
            )
        } else {
            let mut buf = [0.0; AIRCRAFT_AND_INTEGRATORS];
            self.hist.read(sigma, &mut buf);
            let mut xs = [0.0; NUM_STATES];
            xs.copy_from_slice(&buf[..NUM_STATES]);
            (xs, integrators(&buf))
        };
        StationView::Delayed {
            target: self.targets.delayed,
            xs,
            es,
        }
    }

    /// The continuous station's command at `(t, y)` (aircraft part `x`,
    /// its trigonometry `trig`) with the references it flew and the
    /// unsaturated command.
    #[inline]
    pub(crate) fn command(
        &self,
        t: f64,
        y: &SimState,
        x: &StateVector,
        trig: &StateTrig,
    ) -> (ControlVector, References, ControlVector) {
        let view = self.view(t);
        let guidance = &self.plant.guidance;
        let refs = match view.asks() {
            (Some(target), _) => guidance.references_with_trig(target, x, trig),
            (None, Some((target, xs))) => guidance.references(target, xs),
            (None, None) => References::default(),
        };
        self.command_from(&view, y, x, refs)
    }

    /// The command of `view` at `y` (aircraft part `x`), `refs` being the
    /// guidance law's references it asks for ([`StationView::asks`]), with
    /// the references flown and the unsaturated command.
    #[inline(always)]
    pub(crate) fn command_from(
        &self,
        view: &StationView,
        y: &SimState,
        x: &StateVector,
        refs: References,
    ) -> (ControlVector, References, ControlVector) {
        let plant = self.plant;
        let pre = self.pre;
        match view {
            StationView::Undelayed { .. } => {
                let i = integrators(y);
                let (u, v) = saturated_law(plant, self.sat, x, &i, &refs);
                (u, refs, v)
            }
            StationView::First => (pre.c0, pre.ref0, NO_LAW),
            StationView::Delayed { xs, es, .. } => {
                if plant.settings.autonomy != Autonomy::RemotePilot {
                    return ([0.0; 4], refs, NO_LAW);
                }
                // e(s) = E(sigma) - E(-eps_down), E(s) = s dy0 before 0.
                let off = -self.delays.eps_down_s;
                let dy0 = pre.dy0;
                let e = [
                    es[0] - off * dy0[0],
                    es[1] - off * dy0[1],
                    es[2] - off * dy0[2],
                ];
                let (u, v) = saturated_law(plant, self.sat, xs, &e, &refs);
                (u, refs, v)
            }
        }
    }
}

/// The continuous station's own stops (see the module docs).
#[derive(Debug, Clone, Copy)]
pub(crate) struct DelayedView {
    /// The next capture the station has not seen yet.
    next_capture: usize,
    /// `[eps_up, D]`, s (0: none).
    boundaries_s: [f64; 2],
    d_s: f64,
}

impl DelayedView {
    /// The view of a run with these delays.
    pub(crate) const fn new(delays: &Delays) -> Self {
        Self {
            next_capture: 0,
            boundaries_s: [delays.eps_up_s, delays.d_s],
            d_s: delays.d_s,
        }
    }

    fn next_capture_s(&self, captures_s: &[f64]) -> f64 {
        captures_s
            .get(self.next_capture)
            .map_or(f64::INFINITY, |c| c + self.d_s)
    }

    /// Advances the station's target over the captures it sees by `t`;
    /// whether there were any.
    pub(crate) fn apply_due(&mut self, t: f64, captures_s: &[f64], targets: &mut Targets) -> bool {
        let mut any = false;
        while self.next_capture_s(captures_s) <= t {
            targets.delayed += 1;
            self.next_capture += 1;
            any = true;
        }
        any
    }

    /// Whether `t` is the end of a part of the frozen pre-history.
    pub(crate) fn at_boundary(&self, t: f64) -> bool {
        #[allow(clippy::float_cmp, reason = "t lands exactly on the boundary")]
        self.boundaries_s.iter().any(|&e| e > 0.0 && e == t)
    }

    /// `stop`, or this view's next stop after `t` if earlier.
    pub(crate) fn next_stop(&self, stop: Stop, t: f64, captures_s: &[f64]) -> Stop {
        let mut stop = stop.or_earlier(self.next_capture_s(captures_s), StopKind::StationCapture);
        for &e in &self.boundaries_s {
            if e > t {
                stop = stop.or_earlier(e, StopKind::DelayBoundary);
            }
        }
        stop
    }

    /// A capture now: without a delay the station sees it at once.
    pub(crate) fn on_capture(&mut self, targets: &mut Targets) {
        if self.d_s <= 0.0 {
            targets.delayed = targets.now;
            self.next_capture += 1;
        }
    }
}
