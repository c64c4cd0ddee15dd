//! The real runner of a sweep: the closed-loop F-16 simulator of
//! [`mission_sim`].
//!
//! [`SimRunnerFactory`] holds a [`Mission`], its [`SimSettings`] and the
//! sweep's [`LatencySplit`]; [`RunnerFactory::build`] makes one
//! [`Simulator`] per worker thread, and [`SampleRunner::run`] flies sample
//! `i` with availability `P_A`, latency `eps`, the link trace of
//! `commlink::substream_rng(S, i, Substream::LINK)` and nothing else, so a
//! sample's row depends only on `(S, i)` and the factory's settings.
//!
//! Fields of [`SampleResult`] the simulator's [`RunSummary`] does not carry
//! are derived here:
//! - the fraction of time the link was off comes from the run's link trace
//!   over `[0, end_time_s]` (the true link state `X(t)`, whatever the
//!   autonomy split does with it);
//! - the minimum altitude is the minimum over a trajectory recorded on the
//!   grid `t = k / min_altitude_rate_hz` (the simulator's dense output, so
//!   the samples are exact; only the minimum between grid points is
//!   missed), and over the end state of a ground impact (altitude at or
//!   below the envelope's floor). Recording does not change the outcome.

use std::ops::ControlFlow;

use commlink::{LinkModel, LinkTrace, MarkovLink, StartState, Substream, substream_rng};
use rcp_metrics::{LinkFamily, Named};
use serde_json::json;

use crate::LinkChoice;
use crate::rare::{ImportanceLink, TraceWeight};
use crate::sample::run_each;
use crate::{FailureKind, RunnerError, RunnerFactory, SampleResult, SampleRunner, SampleSpec};
use mission_sim::integrate::Method;
use mission_sim::{
    BatchRun, CaptureCheck, Mission, Outcome, Recording, RunSummary, SimError, SimSettings,
    Simulator, Station, Trajectory,
};

/// How the sweep's one-way latency `eps` maps to the uplink and downlink
/// latencies of a run: `eps_up = up_factor * eps`, `eps_down = down_factor
/// * eps`.
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LatencySplit {
    /// `eps` each way (the paper: control delay `2 eps`). The default.
    #[default]
    Symmetric,
    /// `eps` is the round trip, split evenly: `eps / 2` each way.
    RoundTrip,
    /// All of `eps` on the uplink, none on the downlink.
    UplinkOnly,
    /// All of `eps` on the downlink, none on the uplink.
    DownlinkOnly,
}

impl LatencySplit {
    /// Every model.
    pub const ALL: [Self; 4] = [
        Self::Symmetric,
        Self::RoundTrip,
        Self::UplinkOnly,
        Self::DownlinkOnly,
    ];

    /// The name used in flags and manifests.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Symmetric => "symmetric",
            Self::RoundTrip => "round-trip",
            Self::UplinkOnly => "uplink-only",
            Self::DownlinkOnly => "downlink-only",
        }
    }

    /// `(eps_up_s, eps_down_s)` for the sweep's one-way latency `eps_s`.
    #[must_use]
    pub fn split_s(self, eps_s: f64) -> (f64, f64) {
        match self {
            Self::Symmetric => (eps_s, eps_s),
            Self::RoundTrip => (0.5 * eps_s, 0.5 * eps_s),
            Self::UplinkOnly => (eps_s, 0.0),
            Self::DownlinkOnly => (0.0, eps_s),
        }
    }
}

impl Named for LatencySplit {
    const ALL: &'static [Self] = &Self::ALL;

    fn name(self) -> &'static str {
        self.name()
    }
}

/// Builds [`SimRunner`]s: the mission, the simulator settings and the
/// latency model of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRunnerFactory {
    /// The mission flown by every sample.
    pub mission: Mission,
    /// The simulator's settings. By default, [`Mission::default_settings`]
    /// (for `paper-s1` and `paper-s2`: remote pilot, zero commands, the
    /// paper's arrival rule).
    pub settings: SimSettings,
    /// How `eps` splits into uplink and downlink latency. By default,
    /// [`LatencySplit::Symmetric`].
    pub latency: LatencySplit,
    /// Rate (Hz) of the grid on which the minimum altitude is read. By
    /// default, this is 10 Hz.
    pub min_altitude_rate_hz: f64,
    /// The importance-sampled link flown instead of the nominal Markov
    /// link (see [`crate::rare`]). By default `None`: the nominal link.
    pub importance: Option<ImportanceLink>,
    /// The link flown. By default the paper's Markov chain starting on.
    pub link: LinkChoice,
}

impl SimRunnerFactory {
    /// The factory of `mission` in its default configuration.
    #[must_use]
    pub fn new(mission: Mission) -> Self {
        let settings = mission.default_settings();
        Self {
            link: LinkChoice::unloaded(&mission),
            mission,
            settings,
            latency: LatencySplit::Symmetric,
            min_altitude_rate_hz: 10.0,
            importance: None,
        }
    }

    /// The link family's cycle rate `lambda_on + lambda_off` (1/s), if the
    /// family fixes it (see [`LinkFamily::CycleRate`]).
    #[must_use]
    pub fn cycle_rate_per_s(&self) -> Option<f64> {
        match self.settings.link_family {
            LinkFamily::CycleRate(nu) => Some(nu.get()),
            _ => None,
        }
    }

    /// The mean outage duration `1 / lambda_on` (s), if the family fixes it
    /// (see [`LinkFamily::OutageRate`]).
    #[must_use]
    pub fn mean_outage_s(&self) -> Option<f64> {
        match self.settings.link_family {
            LinkFamily::OutageRate(lambda_on) => Some(1.0 / lambda_on.get()),
            _ => None,
        }
    }

    /// Builds one runner, with the simulator's error type
    /// ([`RunnerFactory::build`] returns the same error boxed).
    ///
    /// # Errors
    /// [`SimError::Setting`] naming `min_altitude_rate_hz` or a simulator
    /// setting out of range; [`SimError::Autopilot`] for bad waypoints.
    pub fn build_runner(&self) -> Result<SimRunner, SimError> {
        if !(self.min_altitude_rate_hz.is_finite()
            && self.min_altitude_rate_hz > 0.0
            && self.min_altitude_rate_hz <= 1000.0)
        {
            return Err(SimError::Setting {
                field: "min_altitude_rate_hz",
                value: self.min_altitude_rate_hz,
                allowed: "in (0, 1000] Hz",
            });
        }
        let sim = Simulator::new(&self.mission, self.settings)?;
        Ok(SimRunner {
            sim,
            latency: self.latency,
            link_family: self.settings.link_family,
            alt_floor_ft: self.mission.envelope.alt_min_ft,
            trajectory: Trajectory::new(self.min_altitude_rate_hz),
            importance: self.importance,
            link: self.link.clone(),
            scratch: LinkTrace::default(),
            traces: Vec::new(),
        })
    }
}

/// A short stable digest (64-bit FNV-1a, hex) of the mission's full
/// definition, so that a resume or merge with an edited mission file is
/// refused even when its name is unchanged.
fn mission_digest(mission: &Mission) -> String {
    fnv1a_hex(format!("{mission:?}").as_bytes())
}

/// The 64-bit FNV-1a hash of `bytes`, as 16 hex digits.
pub(crate) fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn method_json(method: Method) -> serde_json::Value {
    match method {
        Method::Rk4 { h_s } => json!({ "integrator": "rk4", "h_s": h_s }),
        Method::Dopri5 {
            rtol,
            atol,
            h_max_s,
        } => json!({ "integrator": "dopri5", "rtol": rtol, "atol": atol, "h_max_s": h_max_s }),
    }
}

impl RunnerFactory for SimRunnerFactory {
    type Runner = SimRunner;

    fn build(&self) -> Result<SimRunner, RunnerError> {
        Ok(self.build_runner()?)
    }

    fn describe(&self) -> serde_json::Value {
        let s = &self.settings;
        let m = &self.mission;
        let capture = match s.capture {
            CaptureCheck::Exact => json!({ "capture": "exact" }),
            CaptureCheck::Grid { rate_hz } => json!({ "capture": "grid", "rate_hz": rate_hz }),
        };
        let mut description = json!({
            "runner": "simulator",
            "test_double": false,
            "mission": m.name,
            "mission_digest": mission_digest(m),
            "waypoints_ft": m.waypoints.iter()
                .map(|w| [w.east_ft, w.north_ft, w.alt_ft]).collect::<Vec<_>>(),
            "capture_range_ft": m.capture_range_ft,
            "time_limit_s": m.time_limit_s,
            "autonomy": s.autonomy.name(),
            "lost_link": s.lost_link.name(),
            "arrival": s.arrival.name(),
            "station": station_json(s.station),
            "latency_model": self.latency.name(),
            "cycle_rate_per_s": self.cycle_rate_per_s(),
            "mean_outage_s": self.mean_outage_s(),
            "link_start": "on",
            "method": method_json(s.method),
            "capture_check": capture,
            "fly_after_completion_s": s.fly_after_completion_s,
            "max_steps": s.max_steps,
            "min_altitude_rate_hz": self.min_altitude_rate_hz,
        });
        // A mean-outage family also records its exact rate lambda_on (its
        // mean outage 1 / lambda_on does not always round-trip to the same
        // rate), so that a row can be flown again bit for bit.
        if let (LinkFamily::OutageRate(lambda_on), Some(map)) =
            (s.link_family, description.as_object_mut())
        {
            map.insert("outage_rate_per_s".into(), json!(lambda_on.get()));
        }
        // Only an importance-sampled sweep records its link's tilt, so the
        // descriptions (and sweep IDs) of every other sweep are unchanged.
        if let (Some(link), Some(map)) = (self.importance, description.as_object_mut()) {
            map.insert("importance".into(), link.describe());
        }
        // Likewise only a sweep of another link than the paper's records it.
        if let (false, Some(map)) = (self.link.is_paper_default(), description.as_object_mut()) {
            map.insert("link".into(), self.link.describe());
        }
        description
    }
}

/// One worker's simulator (see the module docs).
#[derive(Debug, Clone)]
pub struct SimRunner {
    sim: Simulator,
    latency: LatencySplit,
    link_family: LinkFamily,
    alt_floor_ft: f64,
    trajectory: Trajectory,
    importance: Option<ImportanceLink>,
    link: LinkChoice,
    /// A trace buffer for [`SimRunner::trace_weight`].
    scratch: LinkTrace,
    /// The link traces of a batch's samples.
    traces: Vec<LinkTrace>,
}

impl SimRunner {
    /// Flies `sample` and returns the simulator's own summary (capture
    /// times are in [`SimRunner::simulator`]), recording the minimum-altitude
    /// trajectory.
    ///
    /// # Errors
    /// [`SimError`] naming `p_a` or a latency when out of range.
    pub fn fly_summary(&mut self, sample: &SampleSpec) -> Result<RunSummary, SimError> {
        let split = self.latency.split_s(sample.eps_s);
        let trajectory = Some(&mut self.trajectory);
        fly(
            &mut self.sim,
            &self.link,
            self.importance,
            sample,
            split,
            trajectory,
        )
    }

    /// Flies `sample` as [`SimRunner::fly_summary`] does (its link trace,
    /// availability and link family) with the uplink and downlink latencies
    /// `(eps_up_s, eps_down_s)` (s) instead of the split of `sample.eps_s`,
    /// recording into `trajectory` (any rate) instead of the minimum-altitude
    /// grid. With the split's latencies the summary is bit-identical to
    /// `fly_summary`'s: recording changes nothing of a run.
    ///
    /// # Errors
    /// [`SimError`] naming `p_a` or a latency when out of range.
    pub fn fly_recorded(
        &mut self,
        sample: &SampleSpec,
        latencies_s: (f64, f64),
        trajectory: Option<&mut Trajectory>,
    ) -> Result<RunSummary, SimError> {
        fly(
            &mut self.sim,
            &self.link,
            self.importance,
            sample,
            latencies_s,
            trajectory,
        )
    }

    /// Flies the given link `trace` (deterministic) at the sweep latency
    /// `eps_s` (split as the sweep splits it), recording the
    /// minimum-altitude grid: the flight of a chosen outage.
    ///
    /// # Errors
    /// [`SimError`] naming a latency when out of range.
    pub fn fly_given_trace(
        &mut self,
        trace: &LinkTrace,
        eps_s: f64,
    ) -> Result<RunSummary, SimError> {
        let (eps_up_s, eps_down_s) = self.latency.split_s(eps_s);
        self.sim
            .fly_trace(trace, eps_up_s, eps_down_s, Some(&mut self.trajectory))
    }

    /// The importance weight of `sample`'s link trace for a flight that
    /// ended at `end_time_s` (the trace is drawn again from the sample's
    /// stream, exactly as the flight drew it); `None` for a runner of the
    /// nominal link, whose weights are all 1.
    ///
    /// # Errors
    /// [`SimError`] naming `p_a` or the link setting out of range.
    pub fn trace_weight(
        &mut self,
        sample: &SampleSpec,
        end_time_s: f64,
    ) -> Result<Option<TraceWeight>, SimError> {
        let Some(link) = self.importance else {
            return Ok(None);
        };
        let sampler = link.sampler(self.link_family.with_availability(sample.p_a)?)?;
        let mut rng = substream_rng(sample.master_seed, sample.index, Substream::LINK);
        let horizon_s = self.sim.trace_horizon_s();
        sampler.sample_into(horizon_s, &mut rng, &mut self.scratch)?;
        Ok(Some(TraceWeight::of(&sampler, &self.scratch, end_time_s)?))
    }

    /// The last run's trajectory on the grid `t = k / min_altitude_rate_hz`
    /// (the aircraft state from the dense output).
    #[must_use]
    pub const fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The simulator, with the last run's capture times and link trace.
    #[must_use]
    pub const fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// The [`SampleResult`] of the last run, whose summary is `summary`.
    #[must_use]
    pub fn result_of(&self, summary: &RunSummary) -> SampleResult {
        result_from(
            summary,
            &self.trajectory,
            self.sim.last_trace(),
            self.alt_floor_ft,
        )
    }
}

/// The [`SampleResult`] of a run with summary `summary`, its
/// minimum-altitude trajectory and its link trace (see the module docs),
/// the envelope's floor being `alt_floor_ft`.
fn result_from(
    summary: &RunSummary,
    trajectory: &Trajectory,
    trace: &LinkTrace,
    alt_floor_ft: f64,
) -> SampleResult {
    let (success, completion_time_s, failure_reason, end_time_s) = match summary.outcome {
        Outcome::Success { completion_time_s } => {
            (true, Some(completion_time_s), None, completion_time_s)
        }
        Outcome::Failure { reason, time_s } => (false, None, Some(map_reason(reason)), time_s),
    };
    let mut min_alt_ft = trajectory
        .rows
        .iter()
        .filter(|r| r.t_s <= end_time_s)
        .map(|r| r.x[f16_dynamics::idx::ALT])
        .fold(f64::INFINITY, f64::min);
    if failure_reason == Some(FailureKind::GroundImpact) {
        min_alt_ft = min_alt_ft.min(alt_floor_ft);
    }
    let off_s: f64 = trace
        .intervals()
        .filter(|iv| !iv.2)
        .map(|(a, b, _)| (b.min(end_time_s) - a).max(0.0))
        .sum();
    let link_off_fraction = if end_time_s > 0.0 {
        (off_s / end_time_s).clamp(0.0, 1.0)
    } else if trace.initial_on() {
        0.0
    } else {
        1.0
    };
    SampleResult {
        success,
        completion_time_s,
        failure_reason,
        end_time_s,
        waypoints_reached: u32::try_from(summary.waypoints_captured).unwrap_or(u32::MAX),
        min_altitude_ft: min_alt_ft,
        link_off_fraction,
    }
}

/// Flies `sample` on `sim` over the nominal Markov link of its `P_A` (or
/// the importance-sampled link around it) with the latencies
/// `(eps_up_s, eps_down_s)`.
fn fly(
    sim: &mut Simulator,
    link: &LinkChoice,
    importance: Option<ImportanceLink>,
    sample: &SampleSpec,
    (eps_up_s, eps_down_s): (f64, f64),
    trajectory: Option<&mut Trajectory>,
) -> Result<RunSummary, SimError> {
    let (seed, index) = (sample.master_seed, sample.index);
    let settings = *sim.settings();
    with_link(&settings, link, importance, sample.p_a, |l| {
        sim.fly_link(l, eps_up_s, eps_down_s, seed, index, trajectory)
    })
}

/// `f` of the link a sample flies at availability `p_a`: the paper's
/// Markov chain, the user's link or the importance-sampled one.
fn with_link<R>(
    settings: &SimSettings,
    link: &LinkChoice,
    importance: Option<ImportanceLink>,
    p_a: f64,
    f: impl FnOnce(&dyn LinkModel) -> Result<R, SimError>,
) -> Result<R, SimError> {
    let rates = settings.link_family.with_availability(p_a)?;
    match importance {
        None if link.is_paper_default() => f(&MarkovLink::new(rates, StartState::On)),
        None => f(&link.model(p_a, settings)?),
        Some(importance) => f(&importance.sampler(rates)?),
    }
}

pub(crate) fn map_reason(reason: mission_sim::FailureReason) -> FailureKind {
    match reason {
        mission_sim::FailureReason::TimeLimit => FailureKind::TimeLimit,
        mission_sim::FailureReason::GroundImpact => FailureKind::GroundImpact,
        mission_sim::FailureReason::Envelope(_) => FailureKind::EnvelopeExceeded,
        mission_sim::FailureReason::AirspaceExit { .. } => FailureKind::AirspaceExit,
        mission_sim::FailureReason::NonFinite => FailureKind::NonFiniteState,
        _ => FailureKind::Other,
    }
}

impl SampleRunner for SimRunner {
    fn run(&mut self, sample: &SampleSpec) -> Result<SampleResult, RunnerError> {
        let summary = self.fly_summary(sample)?;
        Ok(self.result_of(&summary))
    }

    /// The samples flown side by side ([`Simulator::fly_batch`]), each
    /// with the bits of [`SampleRunner::run`]. A sample whose link or
    /// latencies are refused sends the whole batch one at a time, so that
    /// the error names its sample.
    fn run_batch(
        &mut self,
        samples: &[SampleSpec],
        out: &mut Vec<SampleResult>,
        ended: &mut dyn FnMut() -> ControlFlow<()>,
    ) -> Result<(), (usize, RunnerError)> {
        if self.traces.len() < samples.len() {
            self.traces.resize_with(samples.len(), LinkTrace::default);
        }
        let settings = *self.sim.settings();
        for (sample, trace) in samples.iter().zip(&mut self.traces) {
            let sim = &self.sim;
            let (seed, index) = (sample.master_seed, sample.index);
            let sampled = with_link(&settings, &self.link, self.importance, sample.p_a, |l| {
                sim.sample_trace(l, seed, index, trace)
            });
            if sampled.is_err() {
                return run_each(self, samples, out, ended);
            }
        }
        let runs: Vec<BatchRun<'_>> = samples
            .iter()
            .zip(&self.traces)
            .map(|(sample, trace)| {
                let (eps_up_s, eps_down_s) = self.latency.split_s(sample.eps_s);
                BatchRun {
                    trace,
                    eps_up_s,
                    eps_down_s,
                    master_seed: sample.master_seed,
                    sample_index: sample.index,
                }
            })
            .collect();
        let mut results = vec![None; samples.len()];
        let floor_ft = self.alt_floor_ft;
        let rate_hz = self.trajectory.rate_hz;
        let empty = Trajectory::new(rate_hz);
        let flown = self.sim.fly_batch(
            &runs,
            Some(Recording::states_only(rate_hz)),
            |i, summary, record| {
                let trajectory = record.trajectory.unwrap_or(&empty);
                results[i] = Some(result_from(&summary, trajectory, runs[i].trace, floor_ft));
                ended()
            },
        );
        if flown.is_err() {
            return run_each(self, samples, out, ended);
        }
        // All of them, or (stopped early) those before the first not flown
        // (the batch starts them longest delay first, not in index order).
        out.extend(results.into_iter().map_while(|r| r));
        Ok(())
    }
}

/// The station as manifest JSON.
fn station_json(station: Station) -> serde_json::Value {
    match station {
        Station::Continuous => json!("continuous"),
        Station::Sampled(st) => json!({
            "station": "sampled",
            "frame_rate_hz": st.frame_rate_hz,
            "jitter": st.jitter.name(),
            "jitter_s": st.jitter.width_s(),
            "overtaking": st.overtaking.name(),
            "lost_link_timeout_s": st.lost_link_timeout_s,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latency_model_names_round_trip() {
        for m in LatencySplit::ALL {
            assert_eq!(LatencySplit::from_name(m.name()), Some(m));
        }
        assert_eq!(LatencySplit::from_name("nope"), None);
        assert_eq!(LatencySplit::RoundTrip.split_s(0.1), (0.05, 0.05));
    }

    #[test]
    fn describe_names_the_settings_and_is_not_a_test_double() {
        let f = SimRunnerFactory::new(Mission::paper_s1());
        let d = f.describe();
        assert_eq!(d["test_double"], false);
        assert_eq!(d["autonomy"], "remote-pilot");
        assert_eq!(d["lost_link"], "zero-commands");
        assert_eq!(d["cycle_rate_per_s"], 1.0);
        let mut g = f.clone();
        g.mission.waypoints[0].alt_ft += 1.0;
        assert_ne!(d["mission_digest"], g.describe()["mission_digest"]);
    }
}
