//! The event loop of one run: the closed loop integrated from stop to stop.
//!
//! A run ([`Run`]) is a short state machine:
//!
//! 1. apply every change due at the current instant `t` (link switches,
//!    the continuous station's delayed view, the sampled station's frames,
//!    commands starting or stopping to arrive) and re-evaluate the
//!    right-hand side if anything changed;
//! 2. end the run if it is over (completion, the time limit, the step
//!    limit);
//! 3. find the next stop ([`stops`]);
//! 4. step towards it ([`stepper`]): a saturation switch found ahead is
//!    applied or becomes the stop; a step the error estimate rejects is
//!    retried smaller; a saturation switch or a capture found inside the
//!    step makes it redone to end exactly there; otherwise the step is
//!    accepted, recorded, checked for failures, and the switch or capture
//!    at its end applied.
//!
//! The parts, one concern a file, in layers: a file uses only files of the
//! layers above it (and, where said, of its own), never one below, and
//! only `closed_loop.rs` has methods on the closed loop's types
//! (`ClosedLoop`, `Rhs`).
//!
//! 1. Leaves: the state vector's layout, named, and the state at an
//!    instant (`state.rs`); what the simulator fixes for its life
//!    (`plant.rs`); the stops (`stops.rs`).
//! 2. Parts on the plant and the state: the history of dense outputs
//!    (`history.rs`); saturation modes, the saturated law and the switch
//!    search (`saturation.rs`); captures and failure checks on the plant
//!    (`capture.rs`, `checks.rs`: `impl Plant` blocks that `plant.rs`
//!    does not use).
//! 3. The stations and the link, each with its own state types: the
//!    continuous station's command, delays, pre-history, targets and
//!    delayed stops (`continuous_station.rs`); the sampled station, which
//!    drives the on-board side through its `Onboard` trait
//!    (`sampled_station.rs`); link switches, the lost-link hold and the
//!    lost-link policies (`link.rs`, which reads the continuous station's
//!    `Delays`).
//! 4. The closed loop (`closed_loop.rs`): the run's discrete state `Ctx`,
//!    the right-hand side `Rhs` and `ClosedLoop`, composed of the above
//!    (and implementing `Onboard`).
//! 5. The stepper and its step-size control (`stepper.rs`).
//! 6. The run: this file and `step.rs` (one try at a step, the rest of
//!    `Run`'s methods); `batch.rs`, runs flown side by side, the stages of
//!    their steps evaluated together (`docs/simulator.md`, "Batches").
//!
//! Trajectory recording is the sink of `crate::trajectory`.

mod batch;
mod capture;
mod checks;
mod closed_loop;
mod continuous_station;
mod control;
mod history;
mod link;
mod plant;
mod sampled_station;
mod saturation;
mod state;
mod step;
mod stepper;
mod stops;

use commlink::LinkTrace;
use f16_dynamics::{ControlVector, NUM_STATES, idx};

pub(crate) use batch::{Feed, fly_batch};
pub(crate) use closed_loop::ClosedLoop;
pub(crate) use history::History;
pub(crate) use plant::Plant;
pub(crate) use sampled_station::{Frames, SampledRun};
pub(crate) use state::aircraft;

use crate::trajectory::TrajectorySink;
use crate::{
    Autonomy, FailureReason, Guidance, Outcome, RunSummary, SIM_STATES, Trajectory, TrajectoryRow,
};
use capture::CaptureTracker;
use closed_loop::Ctx;
use continuous_station::{DelayedView, Delays, PreHistory, Targets};
use link::{LinkState, LinkSwitches, LostLinkHold, commands_arrive};
use sampled_station::CommandFrame;
use saturation::{NO_LAW, Sat, Switch};
use state::Now;
use stepper::{Stepper, Trial};
use stops::{Stop, StopKind};

/// Most saturation-mode changes at one instant without a step in between:
/// a guard against chattering between modes.
const MAX_SWITCHES_AT_INSTANT: u32 = 8;

/// Everything a run is started with: the plant, the link trace and
/// latencies, the sampled station (if it runs), and the buffers it fills.
pub(crate) struct RunSetup<'a, G> {
    pub(crate) plant: &'a Plant<G>,
    pub(crate) trace: &'a LinkTrace,
    pub(crate) eps_up_s: f64,
    pub(crate) eps_down_s: f64,
    pub(crate) sampled: Option<SampledRun<'a>>,
    pub(crate) buffers: RunBuffers,
}

impl<G: Guidance> RunSetup<'_, G> {
    /// Flies the run to its end.
    pub(crate) fn fly(self) -> Finished {
        Run::start(self).fly()
    }
}

/// The buffers a run fills, reused from run to run: moved into the run by
/// its [`RunSetup`] and handed back when it ends ([`Finished`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct RunBuffers {
    /// The dense-output history.
    pub(crate) hist: History,
    /// The capture times, s (the simulator's `waypoint_times_s`).
    pub(crate) captures_s: Vec<f64>,
    /// The trajectory, when the run records one (cleared at the start).
    pub(crate) trajectory: Option<Trajectory>,
}

/// A run that ended: its summary, its buffers and the sampled station's
/// frame channels (if it ran).
pub(crate) struct Finished {
    pub(crate) summary: RunSummary,
    pub(crate) buffers: RunBuffers,
    pub(crate) frames: Option<Frames>,
}

/// What the saturation switches of a run keep between steps.
#[derive(Debug, Clone, Copy)]
struct SwitchTracker {
    /// A located switch ahead: the next stop of its kind.
    pending: Option<Switch>,
    /// Mode changes at the current instant without a step.
    at_instant: u32,
    /// The unsaturated command at `t` and its rate over the last step
    /// (1/s; NaN: unknown), to skip the probe where no limit is near.
    v_now: ControlVector,
    v_rate: ControlVector,
    /// The applied command reads the history only (remote pilot,
    /// continuous station, link on): switches can be found ahead.
    history_command: bool,
}

/// How a run ends: the outcome and the time it ended at (s).
#[derive(Debug, Clone, Copy)]
struct End {
    outcome: Outcome,
    t_end_s: f64,
}

impl End {
    const fn failure(reason: FailureReason, time_s: f64, t_end_s: f64) -> Self {
        Self {
            outcome: Outcome::Failure { reason, time_s },
            t_end_s,
        }
    }
}

/// What became of a try at a step.
#[derive(Debug, Clone, Copy)]
enum Progress {
    /// Accepted: the run goes on from its end.
    Accepted,
    /// No step taken: rejected by the error estimate (retried smaller), a
    /// change applied at `t`, or a stop found inside (redone to end there).
    Retry,
    /// The run ended.
    Ended(End),
}

/// The per-run state (see the module docs).
struct Run<'a, G> {
    lp: ClosedLoop<'a, G>,
    now: Now,
    stepper: Stepper,
    trace: &'a LinkTrace,
    links: LinkSwitches<'a>,
    view: DelayedView,
    sampled: Option<SampledRun<'a>>,
    /// The capture times so far (the simulator's `waypoint_times_s`).
    captures_s: Vec<f64>,
    capture: CaptureTracker,
    switches: SwitchTracker,
    sink: Option<TrajectorySink>,
    /// The link matters (not on board).
    remote: bool,
    /// The flown time during which commands arrived, s.
    on_time_s: f64,
    /// Steps redone to end on an event found inside them.
    redone: u64,
    /// Evaluations spent locating saturation switches.
    search_evals: u64,
}

impl<'a, G: Guidance> Run<'a, G> {
    /// The run at `t = 0`: the station's pre-history, the context, the
    /// first evaluation of the right-hand side.
    fn start(s: RunSetup<'a, G>) -> Self {
        let plant = s.plant;
        let remote = plant.settings.autonomy != Autonomy::Onboard;
        // The continuous station's delay machinery (history, delayed
        // stops); the sampled station's delays live in its channels.
        let delays = if remote && s.sampled.is_none() {
            Delays {
                eps_up_s: s.eps_up_s,
                eps_down_s: s.eps_down_s,
                d_s: s.eps_up_s + s.eps_down_s,
            }
        } else {
            Delays {
                eps_up_s: 0.0,
                eps_down_s: 0.0,
                d_s: 0.0,
            }
        };
        let RunBuffers {
            mut hist,
            mut captures_s,
            trajectory,
        } = s.buffers;
        captures_s.clear();
        hist.clear();
        let pre = pre_history(plant);
        let init_on = s.trace.initial_on();
        let ctx = Ctx {
            delays,
            pre,
            targets: Targets::default(),
            link: LinkState {
                ok: !remote || init_on,
                up_on: init_on,
                down_on: init_on,
            },
            hold: LostLinkHold {
                held_u: pre.c0,
                held_refs: pre.ref0,
                level_alt_ft: plant.x0[idx::ALT],
                level_vt_ftps: plant.x0[idx::VT],
            },
            sat: [Sat::Free; 4],
            frame: s.sampled.as_ref().map(|sm| CommandFrame {
                u: pre.c0,
                refs: pre.ref0,
                e: [0.0; 3],
                arrival_s: sm.first_arrival_s(),
            }),
        };
        let frames_decide = s.sampled.as_ref().is_some_and(SampledRun::frames_decide);
        let links = LinkSwitches::new(
            s.trace,
            plant.settings.arrival,
            remote,
            frames_decide,
            &delays,
        );
        let mut lp = ClosedLoop {
            plant,
            ctx,
            hist,
            evals: 0,
        };
        let mut now = Now {
            t: 0.0,
            y: [0.0; SIM_STATES],
            f0: [0.0; SIM_STATES],
        };
        now.y[..NUM_STATES].copy_from_slice(&plant.x0);
        let aux = lp.eval_settled(0.0, &now.y, &mut now.f0);
        let sink = trajectory.map(|tr| {
            let first = TrajectoryRow {
                t_s: 0.0,
                x: plant.x0,
                integrators: aux.integrators,
                references: aux.refs.to_array(),
                control: aux.u,
                link_on: lp.ctx.link.ok,
                target: 0,
            };
            TrajectorySink::start(tr, first)
        });
        Self {
            now,
            stepper: Stepper::new(plant.settings.method),
            trace: s.trace,
            links,
            view: DelayedView::new(&delays),
            sampled: s.sampled,
            captures_s,
            capture: CaptureTracker::default(),
            switches: SwitchTracker {
                pending: None,
                at_instant: 0,
                v_now: NO_LAW,
                v_rate: NO_LAW,
                history_command: plant.settings.autonomy == Autonomy::RemotePilot
                    && delays.d_s > 0.0,
            },
            sink,
            remote,
            on_time_s: 0.0,
            redone: 0,
            search_evals: 0,
            lp,
        }
    }

    /// The state machine (see the module docs).
    fn fly(mut self) -> Finished {
        loop {
            let trial = match self.next_trial() {
                Ok(trial) => trial,
                Err(end) => return self.finish(end),
            };
            let mut attempt = self.stepper.attempt(&mut self.lp, &self.now, &trial);
            if let Progress::Ended(end) = self.conclude(&trial, &mut attempt) {
                return self.finish(end);
            }
        }
    }

    /// The state machine up to the next step to compute: the changes at
    /// `t` applied, the end of the run (`Err`) or the next stop found, and
    /// the trial step towards it planned.
    fn next_trial(&mut self) -> Result<Trial, End> {
        loop {
            self.apply_changes_at_now();
            if let Some(end) = self.end_of_run() {
                return Err(end);
            }
            let stop = self.next_stop();
            if let Some(trial) = self.plan(stop) {
                return Ok(trial);
            }
        }
    }

    /// Applies every change due at `t`; re-evaluates the right-hand side
    /// (settling the saturation modes) if anything changed.
    fn apply_changes_at_now(&mut self) {
        let t = self.now.t;
        let mut changed = self.links.apply_due(t, &mut self.lp.ctx.link);
        changed |= self
            .view
            .apply_due(t, &self.captures_s, &mut self.lp.ctx.targets);
        if let Some(sm) = self.sampled.as_mut() {
            changed |= sm.events(self.lp.plant, &mut self.lp, self.trace, &self.now);
        }
        let lost_at = match (&self.sampled, &self.lp.ctx.frame) {
            (Some(sm), Some(frame)) => sm.lost_at_s(frame),
            _ => None,
        };
        let ok = commands_arrive(&self.lp.ctx.link, self.remote, lost_at, t);
        if ok != self.lp.ctx.link.ok {
            self.lp.set_link(ok, &mut self.now);
            changed = true;
        }
        if changed {
            // The right-hand side changed: a located switch is stale.
            self.switches.pending = None;
        }
        if self.view.at_boundary(t) {
            changed = true;
        }
        if changed {
            let aux = self.lp.eval_settled(t, &self.now.y, &mut self.now.f0);
            self.switches.v_now = aux.v;
        }
    }

    /// The end of the run at `t`, if it is over.
    fn end_of_run(&self) -> Option<End> {
        let t = self.now.t;
        let plant = self.lp.plant;
        if let Some(tc) = self.capture.completed_at_s {
            if t >= tc + plant.settings.fly_after_completion_s {
                return Some(End {
                    outcome: Outcome::Success {
                        completion_time_s: tc,
                    },
                    t_end_s: t,
                });
            }
        } else if t >= plant.time_limit_s {
            return Some(End::failure(
                FailureReason::TimeLimit,
                plant.time_limit_s,
                t,
            ));
        }
        if self.stepper.steps() >= plant.settings.max_steps {
            return Some(End::failure(FailureReason::StepLimit, t, t));
        }
        None
    }

    /// The earliest instant after `t` at which the right-hand side changes.
    fn next_stop(&self) -> Stop {
        let plant = self.lp.plant;
        let end = self
            .capture
            .completed_at_s
            .map_or(plant.time_limit_s, |tc| {
                tc + plant.settings.fly_after_completion_s
            });
        let mut stop = self.links.next_stop(Stop::at(end, StopKind::End));
        stop = self.view.next_stop(stop, self.now.t, &self.captures_s);
        if let (Some(sm), Some(frame)) = (&self.sampled, &self.lp.ctx.frame) {
            stop = sm.next_stop(stop, self.now.t, frame);
        }
        stop.or_earlier_opt(self.capture.pending_s, StopKind::Capture)
            .or_earlier_opt(
                self.switches.pending.map(|s| s.t_s),
                StopKind::SaturationSwitch,
            )
    }

    /// The run ended with `end`: its summary, and its buffers handed back.
    fn finish(self, end: End) -> Finished {
        Finished {
            summary: self.summary(end),
            frames: self.sampled.map(SampledRun::into_frames),
            buffers: RunBuffers {
                hist: self.lp.hist,
                captures_s: self.captures_s,
                trajectory: self.sink.map(TrajectorySink::into_trajectory),
            },
        }
    }

    /// The run's summary.
    fn summary(&self, end: End) -> RunSummary {
        RunSummary {
            outcome: end.outcome,
            waypoints_captured: self.lp.ctx.targets.now,
            closest_miss_ft: self.capture.closest_miss_ft,
            min_capture_closing_speed_ftps: self.capture.min_closing_ftps,
            link_on_fraction: if end.t_end_s > 0.0 {
                self.on_time_s / end.t_end_s
            } else {
                1.0
            },
            steps_accepted: self.stepper.accepted,
            steps_rejected: self.stepper.rejected,
            rhs_evaluations: self.lp.evals,
            steps_redone: self.redone,
            corrector_passes: self.stepper.corrector_passes,
            event_search_evaluations: self.search_evals,
        }
    }
}

/// The station's first command and the measured error rates at the initial
/// state (the frozen pre-history).
fn pre_history<G: Guidance>(plant: &Plant<G>) -> PreHistory {
    let x0 = &plant.x0;
    let ref0 = plant.guidance.references(0, x0);
    let c0 = plant.llc.control(x0, &[0.0; 3], &ref0);
    let d0 = plant.model.derivatives(x0, &c0);
    let (ps0, nyr0) = plant.llc.measured_ps_nyr(x0, &d0);
    PreHistory {
        c0,
        ref0,
        dy0: [d0.nz_g - ref0.nz_g, ps0 - ref0.ps_radps, nyr0 - ref0.ny_r],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Mission, ModalAutopilot, SimSettings, WaypointGuidance};

    fn plant(mission: &Mission) -> Plant<WaypointGuidance> {
        let mut ap = mission.autopilot;
        ap.capture_range_ft = mission.capture_range_ft;
        let g = ModalAutopilot::waypoint(&mission.waypoints, ap).unwrap();
        Plant::new(mission, SimSettings::default(), g)
    }

    #[test]
    fn coincident_stops_are_all_applied_at_their_instant() {
        // The remote pilot with eps = 0.25 s each way: the pre-history ends
        // at D = 0.5 s, exactly when the link goes off (the paper's rule:
        // the mask acts at application). Both stops fall on 0.5 s.
        let mission = Mission::paper_s2();
        let plant = plant(&mission);
        let trace = LinkTrace::from_switches(true, vec![0.5, 3.0], 200.0).unwrap();
        let mut run = Run::start(RunSetup {
            plant: &plant,
            trace: &trace,
            eps_up_s: 0.25,
            eps_down_s: 0.25,
            sampled: None,
            buffers: RunBuffers::default(),
        });
        let mut kinds = Vec::new();
        while run.now.t < 0.5 {
            run.apply_changes_at_now();
            let stop = run.next_stop();
            if stop.kind != StopKind::SaturationSwitch {
                kinds.push((stop.t_s, stop.kind));
            }
            assert!(matches!(
                run.step_towards(stop),
                Progress::Accepted | Progress::Retry
            ));
        }
        assert_eq!(
            run.now.t.to_bits(),
            0.5f64.to_bits(),
            "the step landed on the stop"
        );
        // The stop at 0.5 s was chosen as the link switch (proposed first).
        assert!(
            kinds.contains(&(0.25, StopKind::DelayBoundary)),
            "{kinds:?}"
        );
        assert_eq!(kinds.last(), Some(&(0.5, StopKind::UplinkSwitch)));
        assert!(run.lp.ctx.link.ok, "not applied before the instant");
        let evals = run.lp.evals;
        run.apply_changes_at_now();
        // Both are applied at the instant: the link is off, the right-hand
        // side re-evaluated, and neither is a stop any more.
        assert!(!run.lp.ctx.link.ok);
        assert!(run.lp.evals > evals);
        let next = run.next_stop();
        assert!(next.t_s > 0.5, "{next:?}");
        assert_ne!(next.kind, StopKind::DelayBoundary);
    }
}
