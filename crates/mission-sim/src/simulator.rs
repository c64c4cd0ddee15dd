//! The closed-loop simulator: one waypoint mission of the controlled F-16
//! flown with the C2 link in the loop.
//!
//! Build a [`Simulator`] once from a [`Mission`] and [`SimSettings`], then
//! call [`Simulator::fly`]`(p_a, eps_s, master_seed, sample_index)` as often
//! as needed: after the first run nothing allocates, and all randomness (the
//! link trace) comes from `commlink::substream_rng(master_seed,
//! sample_index, Substream::LINK)`, so sample `i` is bit-identical on any
//! thread and in any order.
//!
//! # Timing model (continuous station)
//! With downlink latency `eps_down`, uplink latency `eps_up` and
//! `D = eps_up + eps_down`, the command applied on board at time `t` is the
//! one the station computed at `t - eps_up` from the telemetry of
//! `sigma = t - D`:
//!
//! - [`Autonomy::RemotePilot`]: `u(t) = LQR(x(sigma), e(t - eps_up),
//!   AP(x(sigma)))` where the station's integrators are
//!   `e(s) = integral_0^s [y(tau - eps_down) - r(tau)] dtau` with the
//!   downlinked measurements `y = (Nz, ps, Ny + r)`. This equals
//!   `E(s - eps_down) - E(-eps_down)` for the on-board-clock integral
//!   `E(t) = integral [y - AP(x)]`, which is what is integrated (states
//!   13..16) and read back from the dense-output history, so the delay costs
//!   no accuracy.
//! - [`Autonomy::RemoteAutopilot`]: the inner loop runs on board on its own
//!   integrators with the references `AP(x(sigma))`.
//! - [`Autonomy::Onboard`]: the benchmark's closed loop; the link is
//!   ignored.
//!
//! Before `t = 0` everything is frozen at the initial state and the
//! station's first command. The link decides per [`ArrivalRule`] whether a
//! command arrives; if not, the [`crate::LostLinkPolicy`] applies. Every change of
//! the right-hand side (a link switch shifted by its delay, a capture, the
//! station's delayed view of a capture at `t_c + D`, the instants `eps_up`
//! and `D` where the frozen pre-history ends, an actuator command reaching
//! or leaving its limit) is an event at which the integrator stops exactly;
//! between events each actuator's saturation mode is frozen. See
//! `docs/simulator.md`; the event loop itself is `src/run/`, one concern a
//! file.

use std::ops::ControlFlow;

use commlink::{LinkModel, LinkTrace, MarkovLink, SampleRng, StartState, Substream, substream_rng};
use f16_control::AutopilotError;

use crate::run::{
    Feed, Finished, Frames, History, Plant, RunBuffers, RunSetup, SampledRun, fly_batch,
};
use crate::{
    ArrivalRule, Autonomy, Guidance, Mission, ModalAutopilot, Recording, RunSummary, SimSettings,
    Station, Trajectory, WaypointGuidance,
};

/// Number of integrated states: 13 aircraft states, 3 controller
/// integrators (on-board inner loop, or the station's integrators on the
/// on-board clock under [`Autonomy::RemotePilot`]) and 3 integrators of the
/// on-board [`crate::LostLinkPolicy::LevelHold`] fallback under remote
/// piloting.
pub const SIM_STATES: usize = 19;

/// The simulator state vector.
pub type SimState = [f64; SIM_STATES];

/// Bad input to the simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A run argument or setting is out of range.
    #[error("`{field}` must be {allowed}, got {}", rcp_metrics::Compact(*.value))]
    Setting {
        /// The argument or setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The link could not be built or sampled.
    #[error(transparent)]
    Link(#[from] commlink::LinkError),
    /// The link rates could not be built from `P_A`.
    #[error(transparent)]
    Rates(#[from] rcp_metrics::RcpError),
    /// The autopilot could not be built.
    #[error(transparent)]
    Autopilot(#[from] AutopilotError),
}

/// The mission simulator. Build once, fly many times.
#[derive(Debug, Clone)]
pub struct Simulator<G = WaypointGuidance> {
    plant: Plant<G>,
    // Buffers reused from run to run.
    trace: LinkTrace,
    buffers: RunBuffers,
    frames: Option<Frames>,
    /// A link that is always on (the sampled station's channels under the
    /// paper's rule, where the mask acts at application instead).
    always_on: LinkTrace,
    /// The buffers of a batch's lanes.
    lane_buffers: Vec<RunBuffers>,
}

/// How many runs [`Simulator::fly_batch`] flies side by side on this CPU:
/// the lanes of one SIMD register, eight where the CPU has AVX-512, else
/// four ([`f16_dynamics::real::widest_lanes`]). The width changes how fast
/// a batch flies, never a run's bits.
#[must_use]
pub fn batch_lanes() -> usize {
    f16_dynamics::real::widest_lanes()
}

/// One run of a batch ([`Simulator::fly_batch`]).
#[derive(Debug, Clone, Copy)]
pub struct BatchRun<'a> {
    /// The run's link trace (see [`Simulator::sample_trace`]).
    pub trace: &'a LinkTrace,
    /// Uplink latency, s.
    pub eps_up_s: f64,
    /// Downlink latency, s.
    pub eps_down_s: f64,
    /// The sweep's master seed and the run's sample index: where a sampled
    /// station draws its latency jitter from, as [`Simulator::fly_link`]
    /// does.
    pub master_seed: u64,
    /// See `master_seed`.
    pub sample_index: u64,
}

/// What a run of a batch leaves besides its summary.
#[derive(Debug, Clone, Copy)]
pub struct BatchRecord<'a> {
    /// The capture times, s, one per captured waypoint.
    pub waypoint_times_s: &'a [f64],
    /// The recorded trajectory, when the batch records.
    pub trajectory: Option<&'a Trajectory>,
}

impl Simulator<WaypointGuidance> {
    /// A simulator of `mission` with the benchmark's waypoint autopilot.
    ///
    /// # Errors
    /// [`SimError::Setting`] for a bad setting; [`SimError::Autopilot`] for
    /// bad waypoints.
    pub fn new(mission: &Mission, settings: SimSettings) -> Result<Self, SimError> {
        let mut ap = mission.autopilot;
        ap.capture_range_ft = mission.capture_range_ft;
        let g = ModalAutopilot::waypoint(&mission.waypoints, ap)?;
        Self::with_guidance(mission, settings, g)
    }
}

impl<G: Guidance> Simulator<G> {
    /// A simulator of `mission` flown by the guidance law `guidance`
    /// (captures are still those of the mission's waypoints).
    ///
    /// # Errors
    /// [`SimError::Setting`] for a bad setting.
    pub fn with_guidance(
        mission: &Mission,
        settings: SimSettings,
        guidance: G,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        let plant = Plant::new(mission, settings, guidance);
        let always_on = LinkTrace::from_switches(true, Vec::new(), plant.horizon_s())?;
        let frames = match settings.station {
            Station::Sampled(st) => Some(Frames::new(&st)?),
            Station::Continuous => None,
        };
        Ok(Self {
            plant,
            trace: LinkTrace::default(),
            buffers: RunBuffers {
                hist: History::with_capacity(4096),
                captures_s: Vec::with_capacity(mission.waypoints.len()),
                trajectory: None,
            },
            frames,
            always_on,
            lane_buffers: Vec::new(),
        })
    }

    /// The settings.
    #[must_use]
    pub const fn settings(&self) -> &SimSettings {
        &self.plant.settings
    }

    /// The capture times (s) of the last run, one per captured waypoint.
    #[must_use]
    pub fn waypoint_times_s(&self) -> &[f64] {
        &self.buffers.captures_s
    }

    /// The horizon (s) of the link traces a run samples: the time limit,
    /// the time flown after the last capture and a second more.
    #[must_use]
    pub fn trace_horizon_s(&self) -> f64 {
        self.plant.horizon_s()
    }

    /// The link trace of the last run.
    #[must_use]
    pub const fn last_trace(&self) -> &LinkTrace {
        &self.trace
    }

    /// Flies the mission with the paper's link: availability `p_a` (rates
    /// from [`SimSettings::link_family`], starting on), one-way latency
    /// `eps_s` both ways (control delay `2 eps`), the link trace of sample
    /// `sample_index` of the sweep seeded `master_seed`.
    ///
    /// # Errors
    /// [`SimError`] naming `p_a` or `eps_s` when out of range.
    pub fn fly(
        &mut self,
        p_a: f64,
        eps_s: f64,
        master_seed: u64,
        sample_index: u64,
    ) -> Result<RunSummary, SimError> {
        check_probability("p_a", p_a)?;
        let rates = self.plant.settings.link_family.with_availability(p_a)?;
        let link = MarkovLink::new(rates, StartState::On);
        self.fly_link(&link, eps_s, eps_s, master_seed, sample_index, None)
    }

    /// Flies the mission over any [`LinkModel`], with uplink and downlink
    /// latencies `eps_up_s`, `eps_down_s` (s), recording the trajectory into
    /// `trajectory` if given.
    ///
    /// # Errors
    /// [`SimError`] naming a latency when out of range, or the link's error.
    pub fn fly_link<L: LinkModel + ?Sized>(
        &mut self,
        link: &L,
        eps_up_s: f64,
        eps_down_s: f64,
        master_seed: u64,
        sample_index: u64,
        trajectory: Option<&mut Trajectory>,
    ) -> Result<RunSummary, SimError> {
        check_latency("eps_up_s", eps_up_s)?;
        check_latency("eps_down_s", eps_down_s)?;
        let mut trace = std::mem::take(&mut self.trace);
        let r = self.sample_trace(link, master_seed, sample_index, &mut trace);
        let rngs = latency_streams(master_seed, sample_index);
        let out = r.and_then(|()| self.run(&trace, eps_up_s, eps_down_s, rngs, trajectory));
        self.trace = trace;
        out
    }

    /// The link trace of sample `sample_index` of the sweep seeded
    /// `master_seed` over `link`, into `trace`: the trace
    /// [`Simulator::fly_link`] flies (the stream `commlink::substream_rng(
    /// master_seed, sample_index, Substream::LINK)` over
    /// [`Simulator::trace_horizon_s`]).
    ///
    /// # Errors
    /// The link's error.
    pub fn sample_trace<L: LinkModel + ?Sized>(
        &self,
        link: &L,
        master_seed: u64,
        sample_index: u64,
        trace: &mut LinkTrace,
    ) -> Result<(), SimError> {
        let mut rng = substream_rng(master_seed, sample_index, Substream::LINK);
        link.sample_trace_into(self.plant.horizon_s(), &mut rng, trace)?;
        Ok(())
    }

    /// Flies `runs` side by side, [`batch_lanes`] at a time: the stages of
    /// their steps are evaluated together, the aircraft model over the
    /// lanes of one set of SIMD instructions (the widest this CPU has),
    /// everything else run by run. Each run's summary and record are bit
    /// for bit those of flying it alone ([`Simulator::fly_trace`] with its
    /// trace and latencies, or [`Simulator::fly_link`] of its sample),
    /// whatever runs share its batch. The runs start longest control delay
    /// (`eps_up_s + eps_down_s`) first, ties in the order given, so that
    /// the long runs are not the last to start; a lane whose run ends
    /// takes the next, so a long run holds no other back. With a sampled
    /// station the runs are flown one at a time, in the order given.
    ///
    /// `done(i, summary, record)` is called as run `runs[i]` ends (not in
    /// order); when it breaks, no further run starts (those flying finish
    /// and are reported). `trajectory` records each run's trajectory as it
    /// says (its rate, and full or states-only rows) into its record.
    ///
    /// # Errors
    /// [`SimError`] naming a latency or `trajectory.rate_hz` out of range,
    /// before any run is flown; a sampled station's error for a run's
    /// latencies (the runs before it have been flown).
    pub fn fly_batch<D>(
        &mut self,
        runs: &[BatchRun<'_>],
        trajectory: Option<Recording>,
        mut done: D,
    ) -> Result<(), SimError>
    where
        D: FnMut(usize, RunSummary, BatchRecord<'_>) -> ControlFlow<()>,
    {
        for run in runs {
            check_latency("eps_up_s", run.eps_up_s)?;
            check_latency("eps_down_s", run.eps_down_s)?;
        }
        if let Some(Recording { rate_hz: rate, .. }) = trajectory
            && !(rate.is_finite() && rate > 0.0)
        {
            return Err(SimError::Setting {
                field: "trajectory.rate_hz",
                value: rate,
                allowed: "finite and > 0 Hz",
            });
        }
        if matches!(self.plant.settings.station, Station::Sampled(_)) {
            return self.fly_one_at_a_time(runs, trajectory, done);
        }
        let mut feed = RunsFeed {
            plant: &self.plant,
            runs,
            order: longest_delay_first(runs),
            next: 0,
            stopped: false,
            trajectory,
            done: &mut done,
        };
        fly_batch::<G, _>(&mut feed, &mut self.lane_buffers);
        Ok(())
    }

    /// [`Simulator::fly_batch`] of a sampled station: each run alone.
    fn fly_one_at_a_time<D>(
        &mut self,
        runs: &[BatchRun<'_>],
        trajectory: Option<Recording>,
        mut done: D,
    ) -> Result<(), SimError>
    where
        D: FnMut(usize, RunSummary, BatchRecord<'_>) -> ControlFlow<()>,
    {
        let mut trajectory = trajectory.map(Trajectory::recording);
        for (i, run) in runs.iter().enumerate() {
            let rngs = latency_streams(run.master_seed, run.sample_index);
            let summary = self.run(
                run.trace,
                run.eps_up_s,
                run.eps_down_s,
                rngs,
                trajectory.as_mut(),
            )?;
            let record = BatchRecord {
                waypoint_times_s: &self.buffers.captures_s,
                trajectory: trajectory.as_ref(),
            };
            if done(i, summary, record).is_break() {
                break;
            }
        }
        Ok(())
    }

    /// Flies the mission over a given link trace (deterministic; a sampled
    /// station's latency jitter is drawn from the streams of sample 0 of
    /// master seed 0).
    ///
    /// # Errors
    /// [`SimError`] naming a latency when out of range.
    pub fn fly_trace(
        &mut self,
        trace: &LinkTrace,
        eps_up_s: f64,
        eps_down_s: f64,
        trajectory: Option<&mut Trajectory>,
    ) -> Result<RunSummary, SimError> {
        check_latency("eps_up_s", eps_up_s)?;
        check_latency("eps_down_s", eps_down_s)?;
        let rngs = latency_streams(0, 0);
        self.run(trace, eps_up_s, eps_down_s, rngs, trajectory)
    }

    fn run(
        &mut self,
        trace: &LinkTrace,
        eps_up_s: f64,
        eps_down_s: f64,
        rngs: [SampleRng; 2],
        mut trajectory: Option<&mut Trajectory>,
    ) -> Result<RunSummary, SimError> {
        let settings = &self.plant.settings;
        let remote = settings.autonomy != Autonomy::Onboard;
        let sampled = match (settings.station, self.frames.take()) {
            (Station::Sampled(st), Some(mut frames)) if remote => {
                if let Err(e) = frames.prepare(&st, eps_up_s, eps_down_s) {
                    self.frames = Some(frames);
                    return Err(e);
                }
                let packet = settings.arrival == ArrivalRule::Packet;
                Some(SampledRun::new(&st, frames, rngs, &self.always_on, packet))
            }
            (_, frames) => {
                self.frames = frames;
                None
            }
        };
        let mut buffers = std::mem::take(&mut self.buffers);
        // The caller's trajectory is filled in place of its rows.
        buffers.trajectory = trajectory
            .as_deref_mut()
            .map(|tr| std::mem::replace(tr, Trajectory::recording(tr.how())));
        let setup = RunSetup {
            plant: &self.plant,
            trace,
            eps_up_s,
            eps_down_s,
            sampled,
            buffers,
        };
        let mut done = setup.fly();
        if let (Some(dst), Some(src)) = (trajectory, done.buffers.trajectory.take()) {
            *dst = src;
        }
        if done.frames.is_some() {
            self.frames = done.frames;
        }
        self.buffers = done.buffers;
        Ok(done.summary)
    }
}

/// The order in which a batch starts `runs`: the longest control delay
/// `D = eps_up_s + eps_down_s` first (ties in the order given). The long
/// runs are mostly the high-latency ones (the aircraft orbits a waypoint
/// until the time limit), and a long run started last keeps the batch
/// going with its lanes emptying. At the batch's end lanes are idle; started
/// longest first, the runs still flying there are short ones. It moves no
/// bit: nothing of a run depends on its mates. `sweep-audit throughput
/// --samples 4096 --threads 2 --chunk-size 512` (eight lanes; a pass counter
/// patched in for the measurement): 1,180,100 passes of stages in the given
/// order, 1,151,027 in this one (-2.5%) for the same 9,117,041 run-passes;
/// lanes in use 96.6% and 99.0% (issue 25, step 10b).
fn longest_delay_first(runs: &[BatchRun<'_>]) -> Vec<usize> {
    let delay_s = |i: usize| runs[i].eps_up_s + runs[i].eps_down_s;
    let mut order: Vec<usize> = (0..runs.len()).collect();
    // Stable: equal delays keep the order given.
    order.sort_by(|&a, &b| delay_s(b).total_cmp(&delay_s(a)));
    order
}

/// The runs of a [`Simulator::fly_batch`] as a batch's feed.
struct RunsFeed<'a, 'd, G, D> {
    plant: &'a Plant<G>,
    runs: &'a [BatchRun<'a>],
    /// The order the runs start in ([`longest_delay_first`]): the batch's
    /// job `k` is run `order[k]`.
    order: Vec<usize>,
    next: usize,
    /// `done` broke: no further run starts.
    stopped: bool,
    trajectory: Option<Recording>,
    done: &'d mut D,
}

impl<'a, G, D> Feed<'a, G> for RunsFeed<'a, '_, G, D>
where
    D: FnMut(usize, RunSummary, BatchRecord<'_>) -> ControlFlow<()>,
{
    fn next(&mut self, mut buffers: RunBuffers) -> Option<RunSetup<'a, G>> {
        if self.stopped {
            return None;
        }
        let run = &self.runs[*self.order.get(self.next)?];
        self.next += 1;
        buffers.trajectory = self.trajectory.map(|how| {
            let mut tr = buffers
                .trajectory
                .take()
                .unwrap_or_else(|| Trajectory::recording(how));
            (tr.rate_hz, tr.contents) = (how.rate_hz, how.contents);
            tr
        });
        Some(RunSetup {
            plant: self.plant,
            trace: run.trace,
            eps_up_s: run.eps_up_s,
            eps_down_s: run.eps_down_s,
            sampled: None,
            buffers,
        })
    }

    fn done(&mut self, job: usize, finished: &Finished) {
        let record = BatchRecord {
            waypoint_times_s: &finished.buffers.captures_s,
            trajectory: finished.buffers.trajectory.as_ref(),
        };
        if (self.done)(self.order[job], finished.summary, record).is_break() {
            self.stopped = true;
        }
    }
}

/// The sampled station's latency streams of a sample: uplink, downlink.
fn latency_streams(master_seed: u64, sample_index: u64) -> [SampleRng; 2] {
    [
        substream_rng(master_seed, sample_index, Substream::UPLINK),
        substream_rng(master_seed, sample_index, Substream::DOWNLINK),
    ]
}

fn check_probability(field: &'static str, v: f64) -> Result<(), SimError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(SimError::Setting {
            field,
            value: v,
            allowed: "in [0, 1]",
        })
    }
}

fn check_latency(field: &'static str, v: f64) -> Result<(), SimError> {
    if (0.0..=10.0).contains(&v) {
        Ok(())
    } else {
        Err(SimError::Setting {
            field,
            value: v,
            allowed: "in [0, 10] s",
        })
    }
}
