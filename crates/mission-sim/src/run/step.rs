//! One try at a step of the run: planned towards the next stop, computed,
//! then rejected, redone to end on an event found inside it, or accepted
//! with what happens at its end.

use super::capture::CaptureFound;
use super::saturation::{Sat, StageWatch, Switch, SwitchSearch, may_reach_limit};
use super::state::Now;
use super::stepper::{Attempt, StepCollapsed, Trial};
use super::stops::Stop;
use super::{End, MAX_SWITCHES_AT_INSTANT, Progress, Run};
use crate::integrate::Segment;
use crate::{FailureReason, Guidance, SIM_STATES};

/// What an accepted step ends on.
#[derive(Debug, Clone, Copy)]
struct AtEnd {
    /// The step landed on the pending saturation switch.
    lands_on_switch: bool,
    /// A saturation switch found at the step's end.
    switch: Option<(usize, Sat)>,
    /// A capture at the step's end.
    capture: bool,
}

/// Either a redo or an accepted step and what it ends on.
#[derive(Debug, Clone, Copy)]
enum Review {
    Redo,
    Accept(AtEnd),
}

impl<G: Guidance> Run<'_, G> {
    /// One try at a step towards `stop`.
    #[cfg(test)]
    pub(super) fn step_towards(&mut self, stop: Stop) -> Progress {
        let Some(trial) = self.plan(stop) else {
            return Progress::Retry;
        };
        let mut attempt = self.stepper.attempt(&mut self.lp, &self.now, &trial);
        self.conclude(&trial, &mut attempt)
    }

    /// The trial step towards `stop`, or `None` when a saturation switch
    /// found ahead applied now or became the stop (plan again).
    pub(super) fn plan(&mut self, stop: Stop) -> Option<Trial> {
        let trial = self.stepper.trial(self.now.t, stop.t_s);
        (!self.switch_ahead(&trial)).then_some(trial)
    }

    /// The computed trial step: rejected (retried smaller), redone to end
    /// on an event found inside it, or accepted. Its dense output is made
    /// to end exactly on `t1` (in place: no copy of the segment).
    pub(super) fn conclude(&mut self, trial: &Trial, attempt: &mut Attempt) -> Progress {
        let err = attempt.step.err;
        if self.stepper.rejects(err) {
            return match self.stepper.reject(trial, err) {
                Ok(()) => Progress::Retry,
                Err(StepCollapsed) => {
                    let t = self.now.t;
                    Progress::Ended(End::failure(FailureReason::NonFinite, t, t))
                }
            };
        }
        attempt.step.segment.h_s = trial.t1_s - trial.t0_s;
        match self.review(trial, &attempt.watch, &attempt.step.segment) {
            Review::Redo => Progress::Retry,
            Review::Accept(at_end) => self.accept(trial, attempt, at_end),
        }
    }

    /// The remote pilot's history-only command, continuous station: a
    /// saturation switch in the trial step is found before the step. It
    /// applies now or becomes the pending stop (`true`: plan again), or
    /// there is none (`false`: step on).
    fn switch_ahead(&mut self, trial: &Trial) -> bool {
        let (t, t1) = (self.now.t, trial.t1_s);
        let d = self.lp.ctx.delays;
        let sw = &self.switches;
        let probe = sw.history_command
            && self.lp.ctx.link.ok
            && sw.pending.is_none()
            && sw.at_instant < MAX_SWITCHES_AT_INSTANT
            && t1 <= t + d.d_s
            && t1 - d.eps_up_s >= 0.0
            && may_reach_limit(
                &sw.v_now,
                &sw.v_rate,
                &self.lp.ctx.sat,
                &self.lp.plant.limits(),
                t1 - t,
            );
        if !probe {
            return false;
        }
        let before = self.lp.evals;
        let found = self.lp.predict_switch(&self.now.y, t, t1);
        self.search_evals += self.lp.evals - before;
        match found {
            Some(s) if s.t_s <= t => {
                self.switch_now(s);
                true
            }
            Some(s) if s.t_s < t1 => {
                self.switches.pending = Some(s);
                true
            }
            _ => false,
        }
    }

    /// A saturation switch already due at `t`: the mode changes now.
    fn switch_now(&mut self, s: Switch) {
        self.lp
            .switch_mode(s.change(), self.now.t, &self.now.y, &mut self.now.f0);
        self.switches.at_instant += 1;
    }

    /// The events inside a step whose error was accepted: a saturation
    /// switch (located on the dense output `seg`), then a capture. Either
    /// inside the step makes it redone to end there.
    fn review(&mut self, trial: &Trial, watch: &StageWatch, seg: &Segment<SIM_STATES>) -> Review {
        let (t, t1) = (trial.t0_s, trial.t1_s);
        #[allow(
            clippy::float_cmp,
            reason = "the stop is the switch time itself when it is the stop"
        )]
        let lands_on_switch = self
            .switches
            .pending
            .is_some_and(|s| trial.lands && s.t_s == t1);
        let mut switch = None;
        if !lands_on_switch && self.switches.at_instant < MAX_SWITCHES_AT_INSTANT && watch.any() {
            self.lp.hist.tentative = Some(*seg);
            let before = self.lp.evals;
            let search = SwitchSearch {
                t0: t,
                t1,
                crossed: watch.crossed,
                pieces: 4,
            };
            let found = self.lp.locate_switch(Some(seg), &self.now.y, search);
            self.search_evals += self.lp.evals - before;
            self.lp.hist.tentative = None;
            match found {
                Some(s) if s.t_s <= t => {
                    // Already past the boundary at t: switch now.
                    self.switch_now(s);
                    return Review::Redo;
                }
                Some(s) if s.t_s < t1 => {
                    // Redo the step to stop exactly at the switch.
                    self.redone += 1;
                    self.switches.pending = Some(s);
                    return Review::Redo;
                }
                Some(s) => switch = Some(s.change()),
                None => {}
            }
        }
        let landed = self.capture.lands_on_pending(trial.lands, t1);
        let target = self.lp.ctx.targets.now;
        match self
            .capture
            .check(self.lp.plant, seg, (t, t1), target, landed)
        {
            CaptureFound::Inside(tc) => {
                // Redo the step to stop exactly at the capture.
                self.redone += 1;
                self.capture.pending_s = Some(tc);
                Review::Redo
            }
            found => Review::Accept(AtEnd {
                lands_on_switch,
                switch,
                capture: landed || found == CaptureFound::AtEnd,
            }),
        }
    }

    /// Accepts the step: records it, moves to its end, checks for failures
    /// and applies the switch and capture at its end.
    fn accept(&mut self, trial: &Trial, attempt: &Attempt, at_end: AtEnd) -> Progress {
        let (t0, t1) = (trial.t0_s, trial.t1_s);
        let seg = &attempt.step.segment;
        self.stepper.accept(trial, attempt.step.err);
        if self.lp.ctx.link.ok {
            self.on_time_s += t1 - t0;
        }
        if let Some(sink) = self.sink.as_mut() {
            sink.record(&mut self.lp, seg, t1);
        }
        let d_s = self.lp.ctx.delays.d_s;
        if d_s > 0.0 {
            self.lp.hist.push(seg, t1 - d_s - 1e-9);
        }
        let v_end = attempt.watch.last_v;
        let v_now = self.switches.v_now;
        self.switches.v_rate = std::array::from_fn(|k| (v_end[k] - v_now[k]) / (t1 - t0));
        self.switches.v_now = v_end;
        self.now = Now {
            t: t1,
            y: attempt.step.y1,
            f0: attempt.step.f1,
        };
        self.switches.at_instant = 0;
        // The step's own end state, the bits of `now.y`: a read of `now.y`
        // right after the copy into it waited on the copy's stores (a
        // sampling profile on AVX-512 put 1.7% of the time on that load).
        if let Some(reason) = self.lp.plant.check_state(&attempt.step.y1) {
            let (tf, why) = self.lp.plant.locate_failure(seg, (t0, t1), reason);
            return Progress::Ended(End::failure(why, tf, tf));
        }
        if at_end.lands_on_switch || at_end.switch.is_some() {
            let change = if at_end.lands_on_switch {
                self.switches.pending.take().map(|s| s.change())
            } else {
                at_end.switch
            }
            .unwrap_or((0, self.lp.ctx.sat[0]));
            self.lp
                .switch_mode(change, t1, &self.now.y, &mut self.now.f0);
        }
        if at_end.capture {
            self.on_capture(seg);
        }
        Progress::Accepted
    }

    /// A capture at `t`, the end of the step `seg`.
    fn on_capture(&mut self, seg: &Segment<SIM_STATES>) {
        let t = self.now.t;
        let plant = self.lp.plant;
        self.capture
            .on_capture(plant, seg, self.lp.ctx.targets.now, t);
        self.captures_s.push(t);
        let targets = &mut self.lp.ctx.targets;
        targets.now += 1;
        self.view.on_capture(targets);
        if targets.now == plant.waypoints.len() {
            self.capture.completed_at_s = Some(t);
        }
        self.lp.eval_settled(t, &self.now.y, &mut self.now.f0);
    }
}
