//! The control side of the right-hand side: what the aircraft is
//! commanded at `(t, y)`, in three parts, so that a batch can compute the
//! middle one over its lanes.
//!
//! 1. [`Rhs::plan`]: the branch a run takes (the autopilot on board, the
//!    station's command, a lost-link hold) and what it reads, the station's
//!    delayed telemetry from the run's history included
//!    ([`ContinuousStation::view`]).
//! 2. The guidance law's references the plan asks for ([`Plan::asks`]: at
//!    the current state, at the station's delayed state): for one run
//!    ([`Rhs::control`]), or over a batch's lanes ([`answer_lanes`],
//!    [`Guidance::references_lanes`]).
//! 3. [`Rhs::control_from`]: the inner loop's law, the saturation modes and
//!    the holds, run by run.
//!
//! One run alone and a run in a batch go through the same parts, with the
//! same bits.

use f16_control::References;
use f16_dynamics::real::Real;
use f16_dynamics::{ControlVector, NUM_STATES, StateTrig, StateVector};

use super::closed_loop::Rhs;
use super::continuous_station::{ContinuousStation, StationView};
use super::link::PilotCommand;
use super::saturation::{NO_LAW, saturated_law};
use super::state::{N_INTEGRATORS, fallback_integrators, integrators};
use crate::{Autonomy, Guidance, SimState};

/// The control side of the right-hand side (see [`Rhs::control`]).
#[derive(Debug, Clone, Copy, Default)]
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

/// The sines and cosines handed to a plan that reads none
/// ([`Plan::reads_trig`], [`Plan::holds_read_trig`]): NaN, so that a read
/// would show in every result.
pub(crate) const UNREAD_TRIG: StateTrig = StateTrig {
    sin_alpha: f64::NAN,
    cos_alpha: f64::NAN,
    sin_beta: f64::NAN,
    cos_beta: f64::NAN,
    sin_phi: f64::NAN,
    cos_phi: f64::NAN,
    sin_theta: f64::NAN,
    cos_theta: f64::NAN,
    sin_psi: f64::NAN,
    cos_psi: f64::NAN,
};

impl Plan {
    /// Whether the control side of the plan reads the sines and cosines of
    /// the current state: every plan but the station's command without the
    /// guidance law at the current state (its law reads the delayed state,
    /// or a held frame, and its integrators no references).
    #[inline]
    pub(crate) const fn reads_trig(&self) -> bool {
        match self {
            Self::Station { .. } => self.asks().0.is_some(),
            Self::Onboard { .. } | Self::AutopilotHold | Self::PilotHold { .. } => true,
        }
    }

    /// Whether [`Rhs::control_into`] itself reads the run's sines and
    /// cosines (the guidance law's answers aside): only the holds do, the
    /// on-board autopilot's and the remote pilot's lost-link hold.
    #[inline]
    pub(crate) const fn holds_read_trig(&self) -> bool {
        matches!(self, Self::AutopilotHold | Self::PilotHold { .. })
    }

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

impl<G: Guidance> Rhs<'_, G> {
    /// The LQR inner loop's command with the saturation modes of the
    /// context applied, and the unsaturated command. Inside the limits this
    /// is bit-identical to `LowLevelController::control`.
    #[inline]
    fn law(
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
    #[inline(always)]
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
    /// remote pilot's integrator references are not asked for. Always
    /// inlined (as are [`Self::control_from`] and what it calls), so that a
    /// batch's evaluation ([`super::closed_loop::eval_lanes`]) compiles the
    /// history read and the inner loop's law run by run for its own
    /// instruction set: callgrind of `sweep-audit throughput --samples 100
    /// --threads 1 --chunk-size 1024`, 5,083,274,308 instructions before,
    /// 5,014,454,743 after (issue 25, step 8).
    #[inline(always)]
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
    /// not computed either. `trig`: the sines and cosines of `x` where the
    /// caller has them; otherwise they are computed here if the plan reads
    /// them (a probe of the station's command from the delayed state reads
    /// none).
    #[inline]
    pub(crate) fn control(
        &self,
        t: f64,
        y: &SimState,
        x: &StateVector,
        trig: Option<&StateTrig>,
        need_int_refs: bool,
    ) -> Control {
        let plan = self.plan(t, need_int_refs);
        let computed;
        let trig = match trig {
            Some(trig) => trig,
            None if plan.reads_trig() => {
                computed = StateTrig::new(x);
                &computed
            }
            None => &UNREAD_TRIG,
        };
        let answers = self.answer(&plan, x, trig);
        self.control_from(&plan, y, x, trig, &answers)
    }

    /// The control side of `plan` at `y` (aircraft part `x`, sines and
    /// cosines `trig`) from the guidance law's answers to it.
    #[inline(always)]
    pub(crate) fn control_from(
        &self,
        plan: &Plan,
        y: &SimState,
        x: &StateVector,
        trig: &StateTrig,
        answers: &Answers,
    ) -> Control {
        let mut out = Control::default();
        self.control_into(plan, (y, x, trig), answers, &mut out);
        out
    }

    /// [`Self::control_from`] into `out`, each branch storing its fields
    /// there: a `Control` returned from the branches is built aside and
    /// copied, and in a batch that copy stalled on store forwarding (4% of
    /// a sweep's time: perf, issue 25 step 9). `(y, x, trig)`: the state,
    /// its aircraft part and their sines and cosines.
    #[inline(always)]
    pub(crate) fn control_into(
        &self,
        plan: &Plan,
        (y, x, trig): (&SimState, &StateVector, &StateTrig),
        answers: &Answers,
        out: &mut Control,
    ) {
        let i = integrators(y);
        match plan {
            Plan::Onboard { .. } => *out = self.autopilot_control(x, &i, answers.now),
            Plan::AutopilotHold => {
                let refs = self.ctx.hold.autopilot_refs(self.plant, x, trig);
                *out = self.autopilot_control(x, &i, refs);
            }
            Plan::Station {
                station,
                int_target,
            } => {
                let (u, refs, v) = self.station_from(station, y, x, answers);
                *out = if self.plant.settings.autonomy == Autonomy::RemoteAutopilot {
                    self.autopilot_control(x, &i, refs)
                } else {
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
                };
            }
            Plan::PilotHold { int_target } => {
                let now = if int_target.is_some() {
                    answers.now
                } else {
                    References::default()
                };
                *out = self.lost_link_control(y, x, trig, now);
            }
        }
    }

    /// The on-board autopilot's control side: the inner loop's law on
    /// `refs`, which its integrators track too. A method, not a closure: a
    /// closure called at three places is left out of line, outside the
    /// batch's instructions, and its result is then copied back.
    #[inline(always)]
    fn autopilot_control(
        &self,
        x: &StateVector,
        i: &[f64; N_INTEGRATORS],
        refs: References,
    ) -> Control {
        let (u, v) = self.law(x, i, &refs);
        Control {
            u,
            refs,
            int_refs: refs,
            fallback: None,
            v,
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
}

/// A batch's plans and the guidance law's answers at the station's delayed
/// states, kept from one evaluation to the next within one pass of stages
/// ([`super::closed_loop::eval_lanes`]).
///
/// A plan ([`Rhs::plan`]) is a function of `t` and of what stays fixed
/// within a pass (the run's discrete state, its history and the pass's
/// tentative step), and so are its answers at the delayed state. A stage at
/// the time of the one before it (Dormand-Prince's last two, both at
/// `t + h`; RK4's pairs) takes them again instead of reading the history
/// and computing the law at the delayed state a second time. Made anew for
/// every pass: the corrector pass reads another tentative step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PassPlans<const W: usize> {
    /// The times the plans are of (meaningless before the first).
    t: [f64; W],
    /// The plans, lane by lane (`None`: an empty lane).
    pub(crate) plans: [Option<Plan>; W],
    /// The answers at the delayed states.
    delayed: [References; W],
    /// Whether the plans are of the times `t`.
    made: bool,
}

impl<const W: usize> PassPlans<W> {
    /// None made yet.
    pub(crate) fn new() -> Self {
        Self {
            t: [f64::NAN; W],
            plans: [None; W],
            delayed: [References::default(); W],
            made: false,
        }
    }

    /// The plans of the batch `rhs` at the times `t`: those kept where
    /// every lane holds a run as it did and at the time (to the bit) they
    /// were made for, else made now. `true` when they are the kept ones,
    /// whose answers at the delayed states are kept too
    /// ([`Self::kept_delayed`]).
    #[inline(always)]
    pub(crate) fn make<G: Guidance>(
        &mut self,
        rhs: &[Option<Rhs<'_, G>>; W],
        t: &[f64; W],
    ) -> bool {
        // A lane kept only if it holds a run now and then, at the same time
        // to the bit, or is empty both times.
        let same_t = |i: usize| match (&rhs[i], &self.plans[i]) {
            (Some(_), Some(_)) => t[i].to_bits() == self.t[i].to_bits(),
            (None, None) => true,
            _ => false,
        };
        if self.made && (0..W).all(same_t) {
            return true;
        }
        for ((plan, r), &ti) in self.plans.iter_mut().zip(rhs).zip(t) {
            *plan = r.as_ref().map(|r| r.plan(ti, true));
        }
        self.t = *t;
        self.made = true;
        false
    }

    /// The answers at the delayed states kept with the plans.
    pub(crate) const fn kept_delayed(&self) -> &[References; W] {
        &self.delayed
    }

    /// Keeps the answers at the delayed states of the plans.
    pub(crate) fn keep_delayed(&mut self, answers: &[Answers; W]) {
        for (d, a) in self.delayed.iter_mut().zip(answers) {
            *d = a.delayed;
        }
    }
}

/// The guidance law's answers to a batch's plans, over the lanes: at the
/// current states `x` (the lanes of the rows `own`; sines and cosines
/// `trig`) and at the station's delayed states, lane `i` being run
/// `plans[i]`'s (the bits of [`Rhs::control`]'s answers for that run
/// alone). The answers at the delayed states are `kept_delayed` where given
/// (the plans' own, kept: [`PassPlans`]).
#[inline(always)]
pub(crate) fn answer_lanes<G: Guidance, T: Real, const W: usize>(
    guidance: &G,
    plans: &[Option<Plan>; W],
    (x, own): (&[T; NUM_STATES], &[&[f64]; W]),
    trig: &StateTrig<T>,
    kept_delayed: Option<&[References; W]>,
) -> [Answers; W] {
    let mut now = [None; W];
    let mut delayed = [None; W];
    let mut states: [Option<&StateVector>; W] = [None; W];
    for (i, plan) in plans.iter().enumerate() {
        let Some(plan) = plan else { continue };
        let (n, d) = plan.asks();
        now[i] = n;
        if let Some((target, s)) = d {
            delayed[i] = Some(target);
            states[i] = Some(s);
        }
    }
    let mut answers = [Answers::default(); W];
    if now.iter().any(Option::is_some) {
        let r = guidance.references_lanes(&now, x, trig);
        for (i, a) in answers.iter_mut().enumerate() {
            a.now = r.lane(i);
        }
    }
    if let Some(kept) = kept_delayed {
        for (a, d) in answers.iter_mut().zip(kept) {
            a.delayed = *d;
        }
    } else if delayed.iter().any(Option::is_some) {
        // A lane with no delayed state computes the references at its own.
        let rows: [&[f64]; W] = std::array::from_fn(|i| states[i].map_or(own[i], |s| &s[..]));
        let xs: [T; NUM_STATES] = T::columns(&rows);
        let r = guidance.references_lanes(&delayed, &xs, &StateTrig::new(&xs));
        for (i, a) in answers.iter_mut().enumerate() {
            a.delayed = r.lane(i);
        }
    }
    answers
}
