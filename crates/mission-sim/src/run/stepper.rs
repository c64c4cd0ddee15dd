//! The stepper: one step of the integrator towards the next stop, with
//! step-size control.
//!
//! A step is planned as a [`Trial`] (clipped to land on the stop), computed
//! as an [`Attempt`] (a second, corrector pass when the step is longer than
//! the control delay and so reads its own interpolant), then rejected or
//! accepted on its error estimate. Dormand-Prince sizes the next step with
//! a PI controller ([`pi_factor`]; Gustafsson's, as in Hairer's DOPRI5 with
//! `beta = 0.04`), with no growth right after a rejection; RK4's step is
//! fixed.

use f16_dynamics::ControlVector;

use super::closed_loop::ClosedLoop;
use super::saturation::{Sat, StageWatch};
use super::state::{AIRCRAFT_AND_INTEGRATORS, Now};
use crate::integrate::{ErrorNorm, Method, Stages, Step};
use crate::{Guidance, SIM_STATES, SimState};

/// Safety factor of the step-size proposals.
const SAFETY: f64 = 0.9;
/// The PI controller's exponent of the current error: `1/5 - 0.75 beta`.
const ALPHA: f64 = 0.17;
/// The PI controller's exponent of the previous accepted error.
const BETA: f64 = 0.04;
/// The exponent of a rejected step's error: `1/5` (fifth order).
const REJECT_EXPONENT: f64 = 0.2;
/// Smallest factor of a proposal.
const FAC_MIN: f64 = 0.2;
/// Largest factor of a proposal (1 right after a rejection).
const FAC_MAX: f64 = 5.0;
/// Floor of an accepted step's error in the controller.
const ERR_MIN: f64 = 1e-10;
/// Floor of the remembered previous error (and its value at the start).
const ERR_OLD_MIN: f64 = 1e-4;
/// Dormand-Prince's first step, s (at most `h_max_s`).
const FIRST_STEP_S: f64 = 0.01;
/// A step size below this (s) ends the run: the step size collapsed.
pub(crate) const H_MIN_S: f64 = 1e-10;

/// The PI controller's factor for the next step after an accepted one with
/// error `err`, the previous accepted error being `err_old`; at most 1 right
/// after a rejection.
fn pi_factor(err: f64, err_old: f64, just_rejected: bool) -> f64 {
    let fac_max = if just_rejected { 1.0 } else { FAC_MAX };
    (SAFETY * err.powf(-ALPHA) * err_old.powf(BETA)).clamp(FAC_MIN, fac_max)
}

/// The factor for the retry of a rejected step with error `err` (never
/// growth; the smallest for a non-finite error).
fn reject_factor(err: f64) -> f64 {
    if err.is_finite() {
        (SAFETY * err.powf(-REJECT_EXPONENT)).clamp(FAC_MIN, 1.0)
    } else {
        FAC_MIN
    }
}

/// A planned step from `t0_s` to `t1_s` of length `h_s`; `lands`: `t1_s` is
/// the stop itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Trial {
    pub(crate) t0_s: f64,
    pub(crate) t1_s: f64,
    pub(crate) h_s: f64,
    pub(crate) lands: bool,
}

/// A computed step, with what its stages saw of the command.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Attempt {
    pub(crate) step: Step<SIM_STATES>,
    pub(crate) watch: StageWatch,
}

/// A pass of the method's stages, with what they see of the command.
#[derive(Debug, Clone)]
struct Pass {
    stages: Stages<SIM_STATES>,
    watch: StageWatch,
    /// The saturation modes and limits the stages are watched against.
    sat: [Sat; 4],
    lim: [[f64; 2]; 4],
    /// This pass is the corrector (the second).
    corrector: bool,
}

impl Pass {
    /// A new first pass of the same run's method over `h` from `now`, in
    /// place of this one (as [`Stepper::pass`] builds it).
    #[inline(always)]
    fn restart<G: Guidance>(&mut self, lp: &ClosedLoop<'_, G>, now: &Now, h: f64) {
        self.stages.restart(now.t, &now.y, &now.f0, h);
        self.watch = StageWatch::default();
        self.sat = lp.ctx.sat;
        self.lim = lp.plant.limits();
        self.corrector = false;
    }
}

/// A trial step being computed, one right-hand-side evaluation at a time:
/// [`Computing::point`] says where the next stage evaluates,
/// [`Computing::take`] takes its derivative and unsaturated command, and
/// at the end of a pass [`Computing::end_pass`] gives the step, or starts
/// the second, corrector pass of a step longer than the control delay `D`
/// (its later stages read the delayed state inside the step itself) that
/// reads the first pass's interpolant. [`Stepper::attempt`] is this loop
/// for one run; the batch takes the stages of many runs together.
#[derive(Debug, Clone)]
pub(crate) struct Computing {
    /// The step's length, s.
    h_s: f64,
    overlap: bool,
    pass: Pass,
    /// Right-hand-side evaluations taken so far.
    evals: u64,
}

impl Computing {
    /// The time (s) and state of the next stage's evaluation, `None` at the
    /// end of a pass.
    #[inline(always)]
    pub(crate) fn point(&mut self) -> Option<(f64, SimState)> {
        self.pass.stages.point()
    }

    /// Takes the derivative `dy` and the unsaturated command `v` at the
    /// last point.
    #[inline(always)]
    pub(crate) fn take(&mut self, dy: &SimState, v: &ControlVector) {
        self.evals += 1;
        self.pass.watch.observe(v, &self.pass.sat, &self.pass.lim);
        self.pass.stages.take(dy);
    }

    /// The pass ended: the computed step, or `None` when the corrector pass
    /// starts (its stages are then to be taken).
    #[inline(always)]
    pub(crate) fn end_pass<G: Guidance>(
        &mut self,
        stepper: &mut Stepper,
        lp: &mut ClosedLoop<'_, G>,
        now: &Now,
    ) -> Option<Attempt> {
        let attempt = Attempt {
            step: self.pass.stages.finish(),
            watch: self.pass.watch,
        };
        if self.overlap && !self.pass.corrector {
            stepper.corrector_passes += 1;
            lp.hist.tentative = Some(attempt.step.segment);
            self.pass.restart(lp, now, self.h_s);
            self.pass.corrector = true;
            return None;
        }
        lp.hist.tentative = None;
        lp.evals += self.evals;
        Some(attempt)
    }
}

/// The step size collapsed below [`H_MIN_S`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct StepCollapsed;

/// The integrator, its step size and controller state, and the step counts.
#[derive(Debug, Clone)]
pub(crate) struct Stepper {
    method: Method,
    /// The size proposed for the next step, s.
    h_s: f64,
    /// The previous accepted error (PI memory).
    err_old: f64,
    just_rejected: bool,
    pub(crate) accepted: u64,
    pub(crate) rejected: u64,
    pub(crate) corrector_passes: u64,
}

impl Stepper {
    /// A stepper for `method` at the start of a run.
    pub(crate) fn new(method: Method) -> Self {
        let h_s = match method {
            Method::Rk4 { h_s } => h_s,
            Method::Dopri5 { h_max_s, .. } => h_max_s.min(FIRST_STEP_S),
        };
        Self {
            method,
            h_s,
            err_old: ERR_OLD_MIN,
            just_rejected: false,
            accepted: 0,
            rejected: 0,
            corrector_passes: 0,
        }
    }

    /// Steps accepted and rejected.
    pub(crate) const fn steps(&self) -> u64 {
        self.accepted + self.rejected
    }

    /// The next step from `t_s` towards the stop at `stop_s`: the proposed
    /// size, or the rest of the way if that reaches the stop.
    pub(crate) fn trial(&self, t_s: f64, stop_s: f64) -> Trial {
        let remaining = stop_s - t_s;
        let lands = self.h_s >= remaining;
        let h_s = if lands { remaining } else { self.h_s };
        Trial {
            t0_s: t_s,
            t1_s: if lands { stop_s } else { t_s + h_s },
            h_s,
            lands,
        }
    }

    /// Computes the trial step from `now` (see [`Computing`]).
    pub(crate) fn attempt<G: Guidance>(
        &mut self,
        lp: &mut ClosedLoop<'_, G>,
        now: &Now,
        trial: &Trial,
    ) -> Attempt {
        let mut computing = self.start_attempt(lp, now, *trial);
        let mut dy = [0.0; SIM_STATES];
        loop {
            while let Some((t, y)) = computing.point() {
                let aux = lp.rhs().eval(t, &y, &mut dy);
                computing.take(&dy, &aux.v);
            }
            if let Some(attempt) = computing.end_pass(self, lp, now) {
                return attempt;
            }
        }
    }

    /// [`Stepper::start_attempt`] of the same run's next trial step,
    /// written in place of `computing` (the step just computed): the same
    /// values, without building a [`Computing`] and copying it.
    #[inline(always)]
    pub(crate) fn restart_attempt<G: Guidance>(
        lp: &ClosedLoop<'_, G>,
        now: &Now,
        trial: Trial,
        computing: &mut Computing,
    ) {
        let d_s = lp.ctx.delays.d_s;
        computing.h_s = trial.h_s;
        computing.overlap = d_s > 0.0 && trial.t1_s - d_s > now.t;
        computing.pass.restart(lp, now, trial.h_s);
        computing.evals = 0;
    }

    /// The trial step from `now`, to be computed one stage at a time.
    #[inline(always)]
    pub(crate) fn start_attempt<G: Guidance>(
        &self,
        lp: &ClosedLoop<'_, G>,
        now: &Now,
        trial: Trial,
    ) -> Computing {
        let d_s = lp.ctx.delays.d_s;
        Computing {
            h_s: trial.h_s,
            overlap: d_s > 0.0 && trial.t1_s - d_s > now.t,
            pass: self.pass(lp, now, trial.h_s),
            evals: 0,
        }
    }

    /// One pass of the method over `h` from `now`, its stages to be taken.
    #[inline(always)]
    fn pass<G: Guidance>(&self, lp: &ClosedLoop<'_, G>, now: &Now, h: f64) -> Pass {
        let stages = match self.method {
            Method::Dopri5 { rtol, atol, .. } => {
                let norm = ErrorNorm {
                    rtol,
                    atol,
                    components: AIRCRAFT_AND_INTEGRATORS,
                };
                Stages::dopri5(now.t, &now.y, &now.f0, h, norm)
            }
            Method::Rk4 { .. } => Stages::rk4(now.t, &now.y, &now.f0, h),
        };
        Pass {
            stages,
            watch: StageWatch::default(),
            sat: lp.ctx.sat,
            lim: lp.plant.limits(),
            corrector: false,
        }
    }

    /// Whether the error estimate `err` rejects a step (Dormand-Prince: a
    /// norm above 1 or NaN; RK4 accepts every step).
    pub(crate) fn rejects(&self, err: f64) -> bool {
        matches!(self.method, Method::Dopri5 { .. }) && (err.is_nan() || err > 1.0)
    }

    /// Rejects the trial step of error `err` and shrinks the step size.
    ///
    /// # Errors
    /// [`StepCollapsed`] when the new size is below [`H_MIN_S`].
    pub(crate) fn reject(&mut self, trial: &Trial, err: f64) -> Result<(), StepCollapsed> {
        self.rejected += 1;
        self.just_rejected = true;
        self.h_s = trial.h_s * reject_factor(err);
        if self.h_s < H_MIN_S {
            Err(StepCollapsed)
        } else {
            Ok(())
        }
    }

    /// Accepts the trial step of error `err` and proposes the next size (a
    /// step clipped to land on a stop keeps the proposal it was clipped
    /// from).
    pub(crate) fn accept(&mut self, trial: &Trial, err: f64) {
        self.accepted += 1;
        let Method::Dopri5 { h_max_s, .. } = self.method else {
            return;
        };
        let err = err.max(ERR_MIN);
        // A step clipped to land keeps its proposal: the factor (two `powf`)
        // is computed only where it is used.
        let h_s = if trial.lands && trial.h_s < self.h_s {
            self.h_s
        } else {
            trial.h_s * pi_factor(err, self.err_old, self.just_rejected)
        };
        self.err_old = err.max(ERR_OLD_MIN);
        self.just_rejected = false;
        self.h_s = h_s.min(h_max_s);
    }

    /// The size proposed for the next step, s.
    #[cfg(test)]
    pub(crate) const fn proposed_s(&self) -> f64 {
        self.h_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dopri() -> Stepper {
        Stepper::new(Method::Dopri5 {
            rtol: 1e-6,
            atol: 1e-6,
            h_max_s: 0.5,
        })
    }

    #[test]
    fn a_trial_lands_on_a_stop_it_would_reach() {
        let s = dopri();
        assert!((s.proposed_s() - FIRST_STEP_S).abs() < 1e-15);
        let far = s.trial(1.0, 2.0);
        assert!(!far.lands);
        assert!((far.t1_s - 1.01).abs() < 1e-12);
        let near = s.trial(1.0, 1.004);
        assert!(near.lands);
        assert_eq!(
            near.t1_s.to_bits(),
            1.004f64.to_bits(),
            "exactly on the stop"
        );
    }

    #[test]
    fn after_a_rejection_the_step_does_not_grow() {
        let mut s = dopri();
        let t = s.trial(0.0, 10.0);
        // A step at 4 times the tolerance is rejected and shrunk.
        assert!(s.rejects(4.0));
        s.reject(&t, 4.0).unwrap();
        let h1 = s.proposed_s();
        assert!(h1 < t.h_s && h1 >= FAC_MIN * t.h_s, "{h1}");
        // The retry is accepted with a tiny error: it would grow fivefold,
        // but right after a rejection it may not grow at all.
        let t1 = s.trial(0.0, 10.0);
        s.accept(&t1, 1e-8);
        assert!(s.proposed_s() <= t1.h_s, "{} > {}", s.proposed_s(), t1.h_s);
        // The next accepted step may grow again.
        let t2 = s.trial(t1.t1_s, 10.0);
        s.accept(&t2, 1e-8);
        assert!(s.proposed_s() > t2.h_s);
        assert!(s.proposed_s() <= FAC_MAX * t2.h_s);
        assert_eq!((s.accepted, s.rejected), (2, 1));
    }

    #[test]
    fn a_non_finite_error_shrinks_most_and_a_collapse_is_reported() {
        let mut s = dopri();
        assert!(s.rejects(f64::NAN));
        let mut t = s.trial(0.0, 10.0);
        let mut collapsed = false;
        for _ in 0..40 {
            if s.reject(&t, f64::INFINITY).is_err() {
                collapsed = true;
                break;
            }
            assert!((s.proposed_s() - FAC_MIN * t.h_s).abs() <= 1e-18);
            t = s.trial(0.0, 10.0);
        }
        assert!(collapsed, "0.01 s * 0.2^k falls below 1e-10 s");
    }

    #[test]
    fn a_step_clipped_to_a_stop_keeps_its_proposal_and_rk4_never_rejects() {
        let mut s = dopri();
        let t = s.trial(0.0, 0.001);
        assert!(t.lands);
        s.accept(&t, 0.5);
        assert!((s.proposed_s() - FIRST_STEP_S).abs() < 1e-15);
        let mut r = Stepper::new(Method::Rk4 { h_s: 0.01 });
        assert!(!r.rejects(1e9));
        let t = r.trial(0.0, 1.0);
        r.accept(&t, 0.0);
        assert!((r.proposed_s() - 0.01).abs() < 1e-15);
    }

    #[test]
    fn the_pi_factor_is_bounded() {
        assert!((pi_factor(1e-30, 1e-4, false) - FAC_MAX).abs() < 1e-15);
        assert!((pi_factor(1e-30, 1e-4, true) - 1.0).abs() < 1e-15);
        assert!((pi_factor(1e30, 1.0, false) - FAC_MIN).abs() < 1e-15);
        // At err = 1 with err_old = 1: the safety factor.
        assert!((pi_factor(1.0, 1.0, false) - SAFETY).abs() < 1e-15);
    }
}
