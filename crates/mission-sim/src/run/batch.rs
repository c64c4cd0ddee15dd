//! Runs flown side by side: the stages of their steps evaluated together.
//!
//! A batch holds up to `W` runs, one a lane. Each run is still the state
//! machine of the module docs, taken to the point where it needs a step
//! computed ([`Run::next_trial`]); then the stages of every lane's step are
//! taken together, stage by stage: every lane's stage point, one
//! [`eval_lanes`] (the aircraft over the lanes, the control side run by
//! run), every lane's derivative taken. A method's passes all have the same
//! number of stages, so the lanes stay in step. At the end of a pass each
//! run goes on alone: its corrector pass starts (it joins the next round),
//! or its step is concluded ([`Run::conclude`]: rejected, redone or
//! accepted). A run that ends leaves its lane, which takes the next run of
//! the feed, so that a long run holds no other back.
//!
//! Nothing of a run depends on its lane or its mates: the evaluations are
//! bit for bit those of the run alone, and everything else is the run's own.

use f16_dynamics::real::{Real, WithLanes, with_widest_lanes};

use super::closed_loop::{Rhs, eval_lanes};
use super::control::PassPlans;
use super::saturation::NO_LAW;
use super::stepper::{Computing, Stepper, Trial};
use super::{End, Finished, Progress, Run, RunBuffers, RunSetup};
use crate::{Guidance, SIM_STATES, SimState};

/// Fewer runs than this in a batch's lanes evaluate one at a time. With
/// `Avx4` and the stage arithmetic in its registers, two runs in the lanes
/// already cost less than two alone: callgrind of `sweep-audit throughput
/// --samples 100 --threads 1 --chunk-size 1024` (issue 25, after step 7),
/// 1: 5,095,610,782 instructions, 2: 5,083,275,348, 3: 5,156,264,326
/// (`docs/performance.md`). Not measured for `Avx8`'s eight lanes (valgrind
/// cannot run AVX-512 code; a sampling profile could compare 2 against 3).
const MIN_FULL_LANES: usize = 2;

/// Where a batch's runs come from and where they go.
pub(crate) trait Feed<'a, G> {
    /// The next run, over the buffers a finished run handed back; `None`
    /// when there is none (and then none later: the batch asks no more).
    fn next(&mut self, buffers: RunBuffers) -> Option<RunSetup<'a, G>>;

    /// Run `job` (numbered from 0 in the order [`Feed::next`] gave them)
    /// ended.
    fn done(&mut self, job: usize, finished: &Finished);
}

/// A run in a lane: its step being computed.
struct Lane<'a, G> {
    job: usize,
    run: Run<'a, G>,
    trial: Trial,
    computing: Computing,
}

/// Flies the feed's runs side by side until it has none, as many at a time
/// as the widest lanes of this CPU hold, with the lanes' arithmetic
/// compiled for its instructions (chosen once, here:
/// [`with_widest_lanes`]; eight runs with AVX-512, else four). The runs'
/// buffers come from `spare` and go back to it. The runs fly the
/// continuous station (a sampled station's frame channels are not handed
/// on from run to run).
pub(crate) fn fly_batch<'a, G: Guidance + 'a, F: Feed<'a, G>>(
    feed: &mut F,
    spare: &mut Vec<RunBuffers>,
) {
    with_widest_lanes(Batch::<'_, 'a, G, F> {
        feed,
        spare,
        _runs: std::marker::PhantomData,
    });
}

/// [`fly_batch`] as an operation for [`with_widest_lanes`].
struct Batch<'f, 'a, G, F> {
    feed: &'f mut F,
    spare: &'f mut Vec<RunBuffers>,
    _runs: std::marker::PhantomData<fn() -> Run<'a, G>>,
}

impl<'a, G: Guidance + 'a, F: Feed<'a, G>> WithLanes for Batch<'_, 'a, G, F> {
    type Output = ();

    #[inline(always)]
    fn with<T: Real, const W: usize>(self) -> Self::Output {
        let Self { feed, spare, .. } = self;
        let mut lanes: [Option<Lane<'a, G>>; W] = std::array::from_fn(|_| None);
        let mut jobs = 0;
        // The feed has had none to give: it is not asked again.
        let mut drained = false;
        // Fill every lane, then take rounds of stages until all are empty.
        for slot in &mut lanes {
            *slot = start_next(feed, spare, &mut jobs);
        }
        while lanes.iter().any(Option::is_some) {
            take_pass::<G, T, W>(&mut lanes);
            for slot in &mut lanes {
                if let Some(end) = slot.as_mut().and_then(end_pass) {
                    let lane = slot.take().unwrap_or_else(|| unreachable!());
                    let finished = lane.run.finish(end);
                    feed.done(lane.job, &finished);
                    spare.push(finished.buffers);
                }
                if slot.is_none() && !drained {
                    *slot = start_next(feed, spare, &mut jobs);
                    drained = slot.is_none();
                }
            }
        }
    }
}

/// The feed's next run in a lane, taken to its first step (runs that end
/// before one are done at once).
fn start_next<'a, G: Guidance, F: Feed<'a, G>>(
    feed: &mut F,
    spare: &mut Vec<RunBuffers>,
    jobs: &mut usize,
) -> Option<Lane<'a, G>> {
    loop {
        let buffers = spare.pop().unwrap_or_default();
        let setup = feed.next(buffers)?;
        let job = *jobs;
        *jobs += 1;
        let mut run = Run::start(setup);
        match run.next_trial() {
            Ok(trial) => {
                let computing = run.stepper.start_attempt(&run.lp, &run.now, trial);
                return Some(Lane {
                    job,
                    run,
                    trial,
                    computing,
                });
            }
            Err(end) => {
                let end = run.finish(end);
                feed.done(job, &end);
                spare.push(end.buffers);
            }
        }
    }
}

/// Takes one pass of stages of every lane together. Below
/// [`MIN_FULL_LANES`] runs (the batch's end) each run evaluates alone:
/// the lanes would cost more than they save.
#[inline(always)]
fn take_pass<G: Guidance, T: Real, const W: usize>(lanes: &mut [Option<Lane<'_, G>>; W]) {
    let mut t = [0.0; W];
    let mut y: [SimState; W] = [[0.0; SIM_STATES]; W];
    let mut dy: [SimState; W] = [[0.0; SIM_STATES]; W];
    let mut v = [NO_LAW; W];
    // The plans of one stage, kept for the next at the same time.
    let mut pass = PassPlans::new();
    loop {
        let mut first = None;
        let mut full = 0;
        for (i, slot) in lanes.iter_mut().enumerate() {
            if let Some((ti, yi)) = slot.as_mut().and_then(|lane| lane.computing.point()) {
                (t[i], y[i]) = (ti, yi);
                first.get_or_insert(i);
                full += 1;
            }
        }
        // Every pass of the method has the same stages: all lanes end
        // their pass together.
        let Some(first) = first else { return };
        if full < MIN_FULL_LANES.min(W) {
            for (i, lane) in lanes.iter_mut().enumerate() {
                if let Some(lane) = lane.as_mut() {
                    let aux = lane.run.lp.rhs().eval(t[i], &y[i], &mut dy[i]);
                    lane.computing.take(&dy[i], &aux.v);
                }
            }
            continue;
        }
        let rhs: [Option<Rhs<'_, G>>; W] =
            std::array::from_fn(|i| lanes[i].as_ref().map(|lane| lane.run.lp.rhs()));
        for (i, slot) in lanes.iter().enumerate() {
            if slot.is_none() {
                (t[i], y[i]) = (t[first], y[first]);
            }
        }
        eval_lanes::<G, T, W>(&rhs, &t, &y, &mut dy, &mut v, &mut pass);
        for (i, slot) in lanes.iter_mut().enumerate() {
            if let Some(lane) = slot.as_mut() {
                lane.computing.take(&dy[i], &v[i]);
            }
        }
    }
}

/// The end of a lane's pass: its corrector pass starts, or its step is
/// concluded and the run taken to its next step; `Some` when the run ended.
/// Always inlined, with the step's end ([`Computing::end_pass`]: the error
/// norm and dense output), so that they compile to the batch's instruction
/// set; the per-step logic ([`Run::conclude`], [`Run::next_trial`]) stays
/// out of line.
#[inline(always)]
fn end_pass<G: Guidance>(lane: &mut Lane<'_, G>) -> Option<End> {
    let run = &mut lane.run;
    let mut attempt = lane
        .computing
        .end_pass(&mut run.stepper, &mut run.lp, &run.now)?;
    if let Progress::Ended(end) = run.conclude(&lane.trial, &mut attempt) {
        return Some(end);
    }
    match run.next_trial() {
        Ok(trial) => {
            lane.trial = trial;
            Stepper::restart_attempt(&run.lp, &run.now, trial, &mut lane.computing);
            None
        }
        Err(end) => Some(end),
    }
}
