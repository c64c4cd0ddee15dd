//! The closed loop's right-hand side: the aircraft, the inner loop, the
//! guidance law and the station's command through the link, as a function
//! of `(t, y)` and of the run's discrete state [`Ctx`], which changes only at
//! stops.
//!
//! This file composes the parts below it, which know nothing of it: the
//! control side (`control.rs`), the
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
use f16_dynamics::real::Real;
use f16_dynamics::{ControlVector, NUM_CONTROLS, NUM_STATES, StateTrig};

use super::continuous_station::{Delays, PreHistory, Targets};
use super::control::{Control, PassPlans, Plan, UNREAD_TRIG, answer_lanes};
use super::history::History;
use super::link::{LinkState, LostLinkHold};
use super::plant::Plant;
use super::sampled_station::{CommandFrame, Onboard, TELEMETRY, telemetry_frame};
use super::saturation::{
    SAT_HYSTERESIS, Sat, Switch, SwitchSearch, classify, locate_crossing, past_boundary,
};
use super::state::{FALLBACK_INTEGRATORS, INTEGRATORS, N_INTEGRATORS, Now, aircraft, integrators};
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
    /// The derivative at `(t, y)` into `dy`, and what the loop computed on
    /// the way.
    #[inline]
    pub(crate) fn eval(&self, t: f64, y: &SimState, dy: &mut SimState) -> Aux {
        let x = aircraft(y);
        let trig = StateTrig::new(&x);
        let control = self.control(t, y, &x, Some(&trig), true);
        let d = self
            .plant
            .model
            .derivatives_with_trig(&x, &control.u, &trig);
        let measured = self.plant.llc.measured_ps_nyr(&x, &d);
        dy[..NUM_STATES].copy_from_slice(&d.xdot);
        self.finish_eval(y, &control, d.nz_g, measured, dy)
    }

    /// The rest of the derivative into `dy`, whose aircraft part holds the
    /// aircraft's derivative already, and what the loop computed, from the
    /// control side `control` at `y` and the aircraft's `Nz` (g) and
    /// measured `(ps, Ny + r)` under its command.
    #[inline]
    fn finish_eval(
        &self,
        y: &SimState,
        control: &Control,
        nz_g: f64,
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
        let station_frame =
            c.frame.is_some() && self.plant.settings.autonomy == Autonomy::RemotePilot;
        if station_frame {
            // The station's integrators are discrete, in the station.
            dy[INTEGRATORS] = 0.0;
            dy[INTEGRATORS + 1] = 0.0;
            dy[INTEGRATORS + 2] = 0.0;
        } else {
            dy[INTEGRATORS] = nz_g - d_i_refs.nz_g;
            dy[INTEGRATORS + 1] = ps - d_i_refs.ps_radps;
            dy[INTEGRATORS + 2] = ny_r - d_i_refs.ny_r;
        }
        let f = FALLBACK_INTEGRATORS;
        if let Some(lr) = fallback {
            dy[f] = nz_g - lr.nz_g;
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
/// ([`Rhs::plan`], [`Rhs::control_from`]) run by run. The plans and the
/// answers at the delayed states are `pass`'s, made anew unless the stage
/// is at the time of the one before ([`PassPlans`]).
/// Each lane has the bits of [`Rhs::eval`] of its run alone. An empty lane
/// (`None`) computes the aircraft at its `y` under the first run's command;
/// its `dy` is scratch (the aircraft part written, the rest left) and its
/// `v` is left as it is. The states and commands move into the lanes and
/// the derivatives out of them by [`Real::columns`] and
/// [`Real::write_rows`] (transposes in registers).
///
/// Always inlined, so that the lanes compile to the vector instructions of
/// the batch's [`pulp::Arch::dispatch`].
///
/// # Panics
/// If every lane is empty.
#[inline(always)]
pub(crate) fn eval_lanes<G: Guidance, T: Real, const W: usize>(
    rhs: &[Option<Rhs<'_, G>>; W],
    t: &[f64; W],
    y: &[SimState; W],
    dy: &mut [SimState; W],
    v: &mut [ControlVector; W],
    pass: &mut PassPlans<W>,
) {
    let rows: [&[f64]; W] = std::array::from_fn(|i| &y[i][..]);
    let xl: [T; NUM_STATES] = T::columns(&rows);
    let trig = StateTrig::new(&xl);
    let mut plant: Option<&Plant<G>> = None;
    for r in rhs.iter().flatten() {
        debug_assert!(plant.is_none_or(|p| std::ptr::eq(p, r.plant)), "one plant");
        plant = Some(r.plant);
    }
    let Some(plant) = plant else {
        panic!("a batch's evaluation with no run");
    };
    let kept = pass.make(rhs, t);
    let kept_delayed = kept.then(|| pass.kept_delayed());
    let answers = answer_lanes(
        &plant.guidance,
        &pass.plans,
        (&xl, &rows),
        &trig,
        kept_delayed,
    );
    if !kept {
        pass.keep_delayed(&answers);
    }
    let plans = &pass.plans;
    // Each run's own sines and cosines, only where a hold reads them (the
    // other plans take the guidance law's answers).
    let trigs: [StateTrig; W] = if plans.iter().flatten().any(Plan::holds_read_trig) {
        trig.lanes()
    } else {
        [UNREAD_TRIG; W]
    };
    // Every lane's control side, stored in place (`Rhs::control_into`; an
    // empty lane's is all zeros, its derivative scratch).
    let mut controls: [Control; W] = [Control::default(); W];
    for (i, (r, plan)) in rhs.iter().zip(plans).enumerate() {
        if let (Some(r), Some(plan)) = (r, plan) {
            let x = aircraft(&y[i]);
            r.control_into(plan, (&y[i], &x, &trigs[i]), &answers[i], &mut controls[i]);
        }
    }
    let u_rows: [&[f64]; W] = std::array::from_fn(|i| &controls[i].u[..]);
    let ul: [T; NUM_CONTROLS] = T::columns(&u_rows);
    let d = plant.model.derivatives_lanes(&xl, &ul, &trig);
    let (ps, ny_r) = plant.llc.measured_ps_nyr(&xl, &d);
    // Every lane's aircraft derivative into its `dy` at once (an empty
    // lane's `dy` is scratch).
    T::write_rows(&d.xdot, &mut dy.each_mut().map(|r| &mut r[..]));
    for (i, (r, c)) in rhs.iter().zip(&controls).enumerate() {
        if let Some(r) = r {
            let measured = (ps.lane(i), ny_r.lane(i));
            v[i] = r
                .finish_eval(&y[i], c, d.nz_g.lane(i), measured, &mut dy[i])
                .v;
        }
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
        let v = self.rhs().control(t1, y0, &x, None, false).v;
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
            rhs.control(tt, &yk, &x, None, false).v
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
