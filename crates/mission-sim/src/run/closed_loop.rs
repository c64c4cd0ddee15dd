//! The closed loop's right-hand side: the aircraft, the inner loop, the
//! guidance law and the station's command through the link, as a function
//! of `(t, y)` and of the run's discrete state [`Ctx`], which changes only at
//! stops.
//!
//! This file composes the parts below it, which know nothing of it: the
//! state layout (`state.rs`), the link's state and lost-link policies
//! (`link.rs`), the saturation modes and switch search (`saturation.rs`),
//! the continuous station's command (`continuous_station.rs`), the sampled
//! station's held command frame and its [`Onboard`] interface
//! (`sampled_station.rs`), and the history (`history.rs`).
//!
//! The state vector `y` ([`crate::SimState`]) holds the 13 aircraft
//! states, the controller integrators from [`INTEGRATORS`] (on board, or
//! the station's on the on-board clock under remote piloting) and the
//! on-board level-hold fallback's integrators from
//! [`FALLBACK_INTEGRATORS`] (see `state.rs`).

use f16_control::References;
use f16_dynamics::real::Lanes;
use f16_dynamics::{ControlVector, Derivatives, NUM_CONTROLS, NUM_STATES, StateTrig, StateVector};

use super::continuous_station::{ContinuousStation, Delays, PreHistory, StationView, Targets};
use super::history::History;
use super::link::{LinkState, LostLinkHold, PilotCommand};
use super::plant::Plant;
use super::sampled_station::{CommandFrame, Onboard, TELEMETRY, telemetry_frame};
use super::saturation::{
    NO_LAW, SAT_HYSTERESIS, Sat, Switch, SwitchSearch, classify, locate_crossing, past_boundary,
    saturated_law,
};
use super::state::{
    FALLBACK_INTEGRATORS, INTEGRATORS, N_INTEGRATORS, Now, aircraft, fallback_integrators,
    integrators,
};
use crate::integrate::Segment;
use crate::{Autonomy, Guidance, SIM_STATES, SimState};

/// The run's discrete state: everything the right-hand side reads besides
/// `(t, y)` and the history. It changes only at stops.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ctx {
    /// The continuous station's latencies.
    pub(crate) delays: Delays,
    /// The frozen pre-history.
    pub(crate) pre: PreHistory,
    /// The target waypoints, true and as the station sees them.
    pub(crate) targets: Targets,
    /// The link as the on-board side sees it.
    pub(crate) link: LinkState,
    /// What the on-board side keeps while the link is lost.
    pub(crate) hold: LostLinkHold,
    /// Saturation modes of the applied command's channels.
    pub(crate) sat: [Sat; 4],
    /// The sampled station runs: the command frame the on-board receiver
    /// holds (`None`: the continuous station, or on board).
    pub(crate) frame: Option<CommandFrame>,
}

/// The values the right-hand side computes besides the derivative.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Aux {
    /// The applied command.
    pub(crate) u: ControlVector,
    /// The references flown.
    pub(crate) refs: References,
    /// The controller integrators in use (the station's under remote
    /// piloting).
    pub(crate) integrators: [f64; N_INTEGRATORS],
    /// The unsaturated command of the control law that produced `u` (NaN
    /// where no law acts: zero commands, a held command, the pre-history).
    pub(crate) v: ControlVector,
}

/// The control side of the right-hand side (see [`Rhs::control`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Control {
    /// The applied command.
    pub(crate) u: ControlVector,
    /// The references flown.
    pub(crate) refs: References,
    /// The references the integrators run on.
    pub(crate) int_refs: References,
    /// The on-board fallback's references, when it acts.
    pub(crate) fallback: Option<References>,
    /// The unsaturated command of the law that produced `u` ([`NO_LAW`]
    /// where none acts).
    pub(crate) v: ControlVector,
}

/// The station's side of a [`Plan`].
#[derive(Debug, Clone, Copy)]
pub(crate) enum Station {
    /// The sampled station: the command frame the receiver holds.
    Frame,
    /// The continuous station's command and what it reads.
    Continuous(StationView),
}

/// The branch the control side takes at one evaluation and what it reads
/// ([`Rhs::plan`]): the guidance law's references it needs are computed
/// apart ([`Plan::asks`]), for one run or over a batch's lanes, and
/// [`Rhs::control_from`] finishes it.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Plan {
    /// The autopilot on board, towards the current target.
    Onboard {
        /// The current target.
        target: usize,
    },
    /// The station's command arrives. Under remote piloting with a delay,
    /// the station's integrators run on the references towards
    /// `int_target` at the current state (where they are needed).
    Station {
        /// The station's command.
        station: Station,
        /// The integrators' target at the current state.
        int_target: Option<usize>,
    },
    /// Remote autopilot, no command arriving: the on-board hold.
    AutopilotHold,
    /// Remote pilot, no command arriving: the on-board hold, the station's
    /// integrators on the references towards `int_target` at the current
    /// state (where they are needed).
    PilotHold {
        /// The integrators' target at the current state.
        int_target: Option<usize>,
    },
}

impl Plan {
    /// The guidance law's references the plan needs: towards which target
    /// at the current state, and towards which target at which delayed
    /// state (at most one of each).
    #[inline]
    pub(crate) const fn asks(&self) -> (Option<usize>, Option<(usize, &StateVector)>) {
        match self {
            Self::Onboard { target } => (Some(*target), None),
            Self::Station {
                station: Station::Continuous(view),
                int_target,
            } => {
                let (now, delayed) = view.asks();
                // Without a delay the station asks for the current state
                // and the integrators do not (see `Rhs::plan`).
                (if now.is_some() { now } else { *int_target }, delayed)
            }
            Self::Station {
                station: Station::Frame,
                int_target,
            }
            | Self::PilotHold { int_target } => (*int_target, None),
            Self::AutopilotHold => (None, None),
        }
    }
}

/// The guidance law's answers to a [`Plan`] (where it asked; unspecified
/// elsewhere).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Answers {
    /// At the current state.
    pub(crate) now: References,
    /// At the station's delayed state.
    pub(crate) delayed: References,
}

/// The right-hand side with everything it reads.
pub(crate) struct Rhs<'a, G> {
    /// The plant.
    pub(crate) plant: &'a Plant<G>,
    /// The run's discrete state.
    pub(crate) ctx: &'a Ctx,
    /// The dense-output history (the continuous station's delayed reads).
    pub(crate) hist: &'a History,
}

impl<G: Guidance> Rhs<'_, G> {
    /// The LQR inner loop's command with the saturation modes of the
    /// context applied, and the unsaturated command. Inside the limits this
    /// is bit-identical to `LowLevelController::control`.
    #[inline]
    pub(crate) fn law(
        &self,
        x: &StateVector,
        integrators: &[f64; N_INTEGRATORS],
        refs: &References,
    ) -> (ControlVector, ControlVector) {
        saturated_law(self.plant, &self.ctx.sat, x, integrators, refs)
    }

    /// What the station's command at `t` reads: its held frame, or the
    /// continuous station's view.
    #[inline]
    fn station_view(&self, t: f64) -> Station {
        match self.ctx.frame {
            Some(_) => Station::Frame,
            None => Station::Continuous(self.continuous().view(t)),
        }
    }

    /// The continuous station in the current context.
    #[inline]
    fn continuous(&self) -> ContinuousStation<'_, G> {
        let c = self.ctx;
        ContinuousStation {
            plant: self.plant,
            hist: self.hist,
            delays: &c.delays,
            pre: &c.pre,
            targets: &c.targets,
            sat: &c.sat,
        }
    }

    /// The command the station's side would have applied at `t` on a
    /// perfect link: surfaces and throttle (remote piloting) or references
    /// (remote autopilot), with the unsaturated command.
    #[inline]
    pub(crate) fn station(
        &self,
        t: f64,
        y: &SimState,
        x: &StateVector,
        trig: &StateTrig,
    ) -> (ControlVector, References, ControlVector) {
        match &self.ctx.frame {
            Some(f) => (f.u, f.refs, NO_LAW),
            None => self.continuous().command(t, y, x, trig),
        }
    }

    /// The station's command of `station` at `y` from the guidance law's
    /// answers `answers`.
    #[inline]
    fn station_from(
        &self,
        station: &Station,
        y: &SimState,
        x: &StateVector,
        answers: &Answers,
    ) -> (ControlVector, References, ControlVector) {
        match (station, &self.ctx.frame) {
            (Station::Continuous(view), _) => {
                let refs = match view {
                    StationView::Delayed { .. } => answers.delayed,
                    _ => answers.now,
                };
                self.continuous().command_from(view, y, x, refs)
            }
            (Station::Frame, Some(f)) => (f.u, f.refs, NO_LAW),
            (Station::Frame, None) => unreachable!("a frame's plan without a frame"),
        }
    }

    /// The branch of the control side at time `t` and what it reads (see
    /// [`Plan`]); with `need_int_refs` false (a probe of `v` only) the
    /// remote pilot's integrator references are not asked for.
    #[inline]
    pub(crate) fn plan(&self, t: f64, need_int_refs: bool) -> Plan {
        let c = self.ctx;
        match self.plant.settings.autonomy {
            Autonomy::Onboard => Plan::Onboard {
                target: c.targets.now,
            },
            Autonomy::RemoteAutopilot if c.link.ok => Plan::Station {
                station: self.station_view(t),
                int_target: None,
            },
            Autonomy::RemoteAutopilot => Plan::AutopilotHold,
            Autonomy::RemotePilot => {
                let int_target =
                    if (c.delays.d_s <= 0.0 && c.link.ok) || c.frame.is_some() || !need_int_refs {
                        None
                    } else {
                        Some(c.targets.now)
                    };
                if c.link.ok {
                    Plan::Station {
                        station: self.station_view(t),
                        int_target,
                    }
                } else {
                    Plan::PilotHold { int_target }
                }
            }
        }
    }

    /// The guidance law's answers to `plan` for one run at `x` (sines and
    /// cosines `trig`).
    #[inline]
    fn answer(&self, plan: &Plan, x: &StateVector, trig: &StateTrig) -> Answers {
        let g = &self.plant.guidance;
        let (now, delayed) = plan.asks();
        Answers {
            now: now.map_or_else(References::default, |k| g.references_with_trig(k, x, trig)),
            delayed: delayed.map_or_else(References::default, |(k, xs)| g.references(k, xs)),
        }
    }

    /// The control side at `(t, y)` (see [`Control`]). Cheaper than
    /// [`Self::eval`]: no aircraft derivative; with `need_int_refs` false
    /// (a probe of `v` only) the remote pilot's integrator references are
    /// not computed either.
    #[inline]
    pub(crate) fn control(
        &self,
        t: f64,
        y: &SimState,
        x: &StateVector,
        trig: &StateTrig,
        need_int_refs: bool,
    ) -> Control {
        let plan = self.plan(t, need_int_refs);
        let answers = self.answer(&plan, x, trig);
        self.control_from(&plan, y, x, trig, &answers)
    }

    /// The control side of `plan` at `y` (aircraft part `x`, sines and
    /// cosines `trig`) from the guidance law's answers to it.
    #[inline]
    pub(crate) fn control_from(
        &self,
        plan: &Plan,
        y: &SimState,
        x: &StateVector,
        trig: &StateTrig,
        answers: &Answers,
    ) -> Control {
        let i = integrators(y);
        let autopilot = |refs: References| {
            let (u, v) = self.law(x, &i, &refs);
            Control {
                u,
                refs,
                int_refs: refs,
                fallback: None,
                v,
            }
        };
        match plan {
            Plan::Onboard { .. } => autopilot(answers.now),
            Plan::AutopilotHold => autopilot(self.ctx.hold.autopilot_refs(self.plant, x, trig)),
            Plan::Station {
                station,
                int_target,
            } => {
                let (u, refs, v) = self.station_from(station, y, x, answers);
                if self.plant.settings.autonomy == Autonomy::RemoteAutopilot {
                    return autopilot(refs);
                }
                Control {
                    u,
                    refs,
                    int_refs: if int_target.is_some() {
                        answers.now
                    } else {
                        refs
                    },
                    fallback: None,
                    v,
                }
            }
            Plan::PilotHold { int_target } => {
                let now = if int_target.is_some() {
                    answers.now
                } else {
                    References::default()
                };
                self.lost_link_control(y, x, trig, now)
            }
        }
    }

    /// The remote pilot's control side while no command arrives, the
    /// station's integrators running on the references `now`.
    #[inline]
    fn lost_link_control(
        &self,
        y: &SimState,
        x: &StateVector,
        trig: &StateTrig,
        now: References,
    ) -> Control {
        match self.ctx.hold.pilot_command(self.plant, x, trig) {
            PilotCommand::Held(u) => Control {
                u,
                refs: now,
                int_refs: now,
                fallback: None,
                v: NO_LAW,
            },
            PilotCommand::LevelHold(lr) => {
                let fi = fallback_integrators(y);
                let (u, v) = self.law(x, &fi, &lr);
                Control {
                    u,
                    refs: lr,
                    int_refs: now,
                    fallback: Some(lr),
                    v,
                }
            }
        }
    }

    /// The derivative at `(t, y)` into `dy`, and what the loop computed on
    /// the way.
    #[inline]
    pub(crate) fn eval(&self, t: f64, y: &SimState, dy: &mut SimState) -> Aux {
        let x = aircraft(y);
        let trig = StateTrig::new(&x);
        let control = self.control(t, y, &x, &trig, true);
        let d = self
            .plant
            .model
            .derivatives_with_trig(&x, &control.u, &trig);
        let measured = self.plant.llc.measured_ps_nyr(&x, &d);
        self.finish_eval(y, &control, &d, measured, dy)
    }

    /// The derivative into `dy` and what the loop computed, from the
    /// control side `control` at `y`, the aircraft's derivative `d` under
    /// its command and the measured `(ps, Ny + r)` there.
    #[inline]
    fn finish_eval(
        &self,
        y: &SimState,
        control: &Control,
        d: &Derivatives,
        (ps, ny_r): (f64, f64),
        dy: &mut SimState,
    ) -> Aux {
        let i = integrators(y);
        let c = self.ctx;
        let Control {
            u,
            refs: refs_flown,
            int_refs: d_i_refs,
            fallback,
            v,
        } = *control;
        dy[..NUM_STATES].copy_from_slice(&d.xdot);
        let station_frame =
            c.frame.is_some() && self.plant.settings.autonomy == Autonomy::RemotePilot;
        if station_frame {
            // The station's integrators are discrete, in the station.
            dy[INTEGRATORS] = 0.0;
            dy[INTEGRATORS + 1] = 0.0;
            dy[INTEGRATORS + 2] = 0.0;
        } else {
            dy[INTEGRATORS] = d.nz_g - d_i_refs.nz_g;
            dy[INTEGRATORS + 1] = ps - d_i_refs.ps_radps;
            dy[INTEGRATORS + 2] = ny_r - d_i_refs.ny_r;
        }
        let f = FALLBACK_INTEGRATORS;
        if let Some(lr) = fallback {
            dy[f] = d.nz_g - lr.nz_g;
            dy[f + 1] = ps - lr.ps_radps;
            dy[f + 2] = ny_r - lr.ny_r;
        } else {
            dy[f] = 0.0;
            dy[f + 1] = 0.0;
            dy[f + 2] = 0.0;
        }
        let integrators = match &c.frame {
            Some(f) if station_frame => f.e,
            _ => i,
        };
        Aux {
            u,
            refs: refs_flown,
            integrators,
            v,
        }
    }
}

/// The right-hand sides of a batch of runs that fly one plant, lane `i`
/// being run `rhs[i]` at `(t[i], y[i])`, into `dy`, with each run's
/// unsaturated command into `v`: the aircraft's derivative, its sines and
/// cosines and measured outputs over the lanes
/// ([`f16_dynamics::F16::derivatives_lanes`]), and the guidance law's
/// references too ([`Guidance::references_lanes`], at the current and at
/// the station's delayed states); the rest of the control side
/// ([`Rhs::plan`], [`Rhs::control_from`]) run by run.
/// Each lane has the bits of [`Rhs::eval`] of its run alone. An empty lane
/// (`None`) computes the aircraft at its `y` under the first run's command,
/// and its `dy` and `v` are left as they are.
///
/// Always inlined, so that the lanes compile to the vector instructions of
/// the batch's [`pulp::Arch::dispatch`].
///
/// # Panics
/// If every lane is empty.
#[inline(always)]
pub(crate) fn eval_lanes<G: Guidance, const W: usize>(
    rhs: &[Option<Rhs<'_, G>>; W],
    t: &[f64; W],
    y: &[SimState; W],
    dy: &mut [SimState; W],
    v: &mut [ControlVector; W],
) {
    let mut xl = [Lanes([0.0; W]); NUM_STATES];
    for (i, yi) in y.iter().enumerate() {
        for (k, xk) in xl.iter_mut().enumerate() {
            xk.0[i] = yi[k];
        }
    }
    let trig = StateTrig::new(&xl);
    let mut plans: [Option<Plan>; W] = [None; W];
    let mut plant: Option<&Plant<G>> = None;
    for (i, r) in rhs.iter().enumerate() {
        if let Some(r) = r {
            debug_assert!(plant.is_none_or(|p| std::ptr::eq(p, r.plant)), "one plant");
            plant = Some(r.plant);
            plans[i] = Some(r.plan(t[i], true));
        }
    }
    let Some(plant) = plant else {
        panic!("a batch's evaluation with no run");
    };
    let answers = answer_lanes(&plant.guidance, &plans, &xl, &trig);
    let mut controls: [Option<Control>; W] = [None; W];
    for (i, (r, plan)) in rhs.iter().zip(&plans).enumerate() {
        if let (Some(r), Some(plan)) = (r, plan) {
            let x = aircraft(&y[i]);
            controls[i] = Some(r.control_from(plan, &y[i], &x, &trig.lane(i), &answers[i]));
        }
    }
    let Some(first) = controls.iter().flatten().next() else {
        unreachable!("a run's lane without a control side");
    };
    let mut ul = [Lanes([0.0; W]); NUM_CONTROLS];
    for (i, c) in controls.iter().enumerate() {
        let u = c.as_ref().unwrap_or(first).u;
        for (k, uk) in ul.iter_mut().enumerate() {
            uk.0[i] = u[k];
        }
    }
    let d = plant.model.derivatives_lanes(&xl, &ul, &trig);
    let (ps, ny_r) = plant.llc.measured_ps_nyr(&xl, &d);
    for (i, (r, c)) in rhs.iter().zip(&controls).enumerate() {
        if let (Some(r), Some(c)) = (r, c) {
            let measured = (ps.0[i], ny_r.0[i]);
            v[i] = r.finish_eval(&y[i], c, &d.lane(i), measured, &mut dy[i]).v;
        }
    }
}

/// The guidance law's answers to a batch's plans, over the lanes: at the
/// current states `x` (sines and cosines `trig`) and at the station's
/// delayed states, lane `i` being run `plans[i]`'s (the bits of
/// [`Rhs::control`]'s answers for that run alone).
#[inline(always)]
fn answer_lanes<G: Guidance, const W: usize>(
    guidance: &G,
    plans: &[Option<Plan>; W],
    x: &[Lanes<W>; NUM_STATES],
    trig: &StateTrig<Lanes<W>>,
) -> [Answers; W] {
    let mut now = [None; W];
    let mut delayed = [None; W];
    // A lane with no delayed state computes the references at its own.
    let mut xs = *x;
    for (i, plan) in plans.iter().enumerate() {
        let Some(plan) = plan else { continue };
        let (n, d) = plan.asks();
        now[i] = n;
        if let Some((target, s)) = d {
            delayed[i] = Some(target);
            for (k, xk) in xs.iter_mut().enumerate() {
                xk.0[i] = s[k];
            }
        }
    }
    let mut answers = [Answers::default(); W];
    if now.iter().any(Option::is_some) {
        let r = guidance.references_lanes(&now, x, trig);
        for (i, a) in answers.iter_mut().enumerate() {
            a.now = refs_lane(&r, i);
        }
    }
    if delayed.iter().any(Option::is_some) {
        let r = guidance.references_lanes(&delayed, &xs, &StateTrig::new(&xs));
        for (i, a) in answers.iter_mut().enumerate() {
            a.delayed = refs_lane(&r, i);
        }
    }
    answers
}

/// Lane `i` of a batch's references.
#[inline(always)]
fn refs_lane<const W: usize>(r: &References<Lanes<W>>, i: usize) -> References {
    References {
        nz_g: r.nz_g.0[i],
        ps_radps: r.ps_radps.0[i],
        ny_r: r.ny_r.0[i],
        throttle: r.throttle.0[i],
    }
}

/// The closed loop of one run: the plant, the run's discrete state, the
/// dense-output history and the count of right-hand-side evaluations.
pub(crate) struct ClosedLoop<'a, G> {
    /// The plant.
    pub(crate) plant: &'a Plant<G>,
    /// The run's discrete state.
    pub(crate) ctx: Ctx,
    /// The dense-output history.
    pub(crate) hist: History,
    /// Right-hand-side evaluations so far, all included (steps, event
    /// searches and probes, telemetry frames).
    pub(crate) evals: u64,
}

impl<G: Guidance> ClosedLoop<'_, G> {
    /// The right-hand side in the current context.
    #[inline]
    pub(crate) fn rhs(&self) -> Rhs<'_, G> {
        Rhs {
            plant: self.plant,
            ctx: &self.ctx,
            hist: &self.hist,
        }
    }

    /// The right-hand side at `(t, y)` into `f0`, counted.
    pub(crate) fn eval(&mut self, t: f64, y: &SimState, f0: &mut SimState) -> Aux {
        self.evals += 1;
        self.rhs().eval(t, y, f0)
    }

    /// The right-hand side at `(t, y)` into `f0` after setting the
    /// saturation modes from the unsaturated command there (at a stop the
    /// command may jump across a limit).
    pub(crate) fn eval_settled(&mut self, t: f64, y: &SimState, f0: &mut SimState) -> Aux {
        let lim = self.plant.limits();
        let aux = self.eval(t, y, f0);
        let sat: [Sat; 4] = std::array::from_fn(|k| classify(aux.v[k], lim[k]));
        if sat == self.ctx.sat {
            return aux;
        }
        self.ctx.sat = sat;
        self.eval(t, y, f0)
    }

    /// Channel `k` switches to saturation mode `m` at `(t, y)`: the
    /// right-hand side there in the new mode, into `f0`.
    pub(crate) fn switch_mode(
        &mut self,
        (k, m): (usize, Sat),
        t: f64,
        y: &SimState,
        f0: &mut SimState,
    ) -> Aux {
        self.ctx.sat[k] = m;
        self.eval(t, y, f0)
    }

    /// Commands start (`ok`) or stop arriving at `now.t`. On a loss the
    /// on-board side holds what was arriving, the fallback takes the
    /// current altitude and airspeed as targets and, under remote piloting,
    /// its integrators restart at 0 (in `now.y`).
    pub(crate) fn set_link(&mut self, ok: bool, now: &mut Now) {
        if !ok {
            let x = aircraft(&now.y);
            let (u, refs, _) = self.rhs().station(now.t, &now.y, &x, &StateTrig::new(&x));
            self.ctx.hold.hold(&u, refs, &self.plant.limits(), &x);
            if self.plant.settings.autonomy == Autonomy::RemotePilot {
                let f = FALLBACK_INTEGRATORS;
                now.y[f] = 0.0;
                now.y[f + 1] = 0.0;
                now.y[f + 2] = 0.0;
            }
        }
        self.ctx.link.ok = ok;
    }

    /// A saturation switch of the history-only command in `(t0, t1]`: one
    /// probe at `t1`, and the search of [`Self::locate_switch`] only if some
    /// channel is past its boundary there. A switch that enters and leaves
    /// inside the interval is left to the step's own stage check.
    pub(crate) fn predict_switch(&mut self, y0: &SimState, t0: f64, t1: f64) -> Option<Switch> {
        let lim = self.plant.limits();
        let x = aircraft(y0);
        self.evals += 1;
        let v = self.rhs().control(t1, y0, &x, &StateTrig::new(&x), false).v;
        let sat = self.ctx.sat;
        let crossed: [bool; 4] =
            std::array::from_fn(|k| past_boundary(v[k], lim[k], sat[k]) > SAT_HYSTERESIS);
        if !crossed.iter().any(|&c| c) {
            return None;
        }
        // The crossing is seen at t1: one bracket, no scan.
        let search = SwitchSearch {
            t0,
            t1,
            crossed,
            pieces: 1,
        };
        self.locate_switch(None, y0, search)
    }

    /// [`locate_crossing`] of the closed loop's command: on the step's
    /// dense output `seg`, or, without it, with the state held at `y0` (for
    /// a command that depends on the history only: the remote pilot's, up
    /// to `D` ahead). `None` if the dense output shows no crossing (the flag
    /// came from a stage state only).
    pub(crate) fn locate_switch(
        &mut self,
        seg: Option<&Segment<SIM_STATES>>,
        y0: &SimState,
        search: SwitchSearch,
    ) -> Option<Switch> {
        let rhs = self.rhs();
        let mut evals = 0u64;
        let mut yk = *y0;
        // Probes need the command only, not the aircraft's derivative.
        let v_at = |tt: f64| {
            if let Some(seg) = seg {
                seg.eval_into(tt, &mut yk, 0);
            }
            evals += 1;
            let x = aircraft(&yk);
            rhs.control(tt, &yk, &x, &StateTrig::new(&x), false).v
        };
        let found = locate_crossing(v_at, &self.ctx.sat, &self.plant.limits(), search);
        self.evals += evals;
        found
    }
}

impl<G: Guidance> Onboard for ClosedLoop<'_, G> {
    /// The states and the measured `(Nz, ps, Ny + r)` (two evaluations
    /// counted: the loop's and the model's derivative).
    fn telemetry(&mut self, now: &Now) -> [f64; TELEMETRY] {
        let x = aircraft(&now.y);
        let mut dy = [0.0; SIM_STATES];
        let a = self.rhs().eval(now.t, &now.y, &mut dy);
        let d = self.plant.model.derivatives(&x, &a.u);
        let (ps, ny_r) = self.plant.llc.measured_ps_nyr(&x, &d);
        self.evals += 2;
        telemetry_frame(&x, [d.nz_g, ps, ny_r])
    }

    /// The frame becomes the command the on-board receiver holds.
    fn receive(&mut self, frame: CommandFrame) {
        self.ctx.frame = Some(frame);
    }
}
