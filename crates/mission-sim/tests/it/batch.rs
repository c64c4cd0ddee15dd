//! Runs flown side by side (`Simulator::fly_batch`) are bit for bit the
//! runs flown alone, whatever their mates: summaries, capture times and
//! recorded trajectories, over the autonomy splits, lost-link policies,
//! both integrators and latencies with and without corrector passes.

use std::ops::ControlFlow;

use commlink::{LinkTrace, MarkovLink, StartState};
use f16_control::References;
use f16_dynamics::StateVector;
use mission_sim::integrate::Method;
use mission_sim::{
    Autonomy, BatchRun, Guidance, LostLinkPolicy, Mission, ModalAutopilot, Recording, RowContents,
    RunSummary, SimSettings, Simulator, Trajectory, WaypointGuidance, batch_lanes,
};

/// A run's result in a form compared bit for bit (`{:?}` of an `f64`
/// round-trips exactly).
type Flown = (String, Vec<u64>, String);

const SEED: u64 = 7;
const RATE_HZ: f64 = 4.0;

/// The samples: availabilities and latencies from a perfect link to long
/// outages, from no delay to steps longer than the control delay (the
/// corrector pass) and beyond; more samples than lanes, so lanes refill.
fn samples() -> Vec<(u64, f64, f64)> {
    let p_a = [1.0, 0.97, 0.9, 0.75, 0.5];
    let eps_s = [0.0, 0.02, 0.1, 0.35, 0.8];
    (0..2 * batch_lanes() as u64 + 3)
        .map(|i| {
            let k = usize::try_from(i).unwrap();
            (i, p_a[k % p_a.len()], eps_s[(k / 2) % eps_s.len()])
        })
        .collect()
}

fn flown(summary: &RunSummary, captures: &[f64], trajectory: &Trajectory) -> Flown {
    (
        format!("{summary:?}"),
        captures.iter().map(|c| c.to_bits()).collect(),
        format!("{:?}", trajectory.rows),
    )
}

fn link<G: Guidance>(sim: &Simulator<G>, p_a: f64) -> MarkovLink {
    MarkovLink::new(
        sim.settings().link_family.with_availability(p_a).unwrap(),
        StartState::On,
    )
}

fn alone<G: Guidance>(
    sim: &mut Simulator<G>,
    samples: &[(u64, f64, f64)],
) -> (Vec<Flown>, Vec<RunSummary>) {
    samples
        .iter()
        .map(|&(i, p_a, eps)| {
            let mut tr = Trajectory::new(RATE_HZ);
            let l = link(sim, p_a);
            let s = sim.fly_link(&l, eps, eps, SEED, i, Some(&mut tr)).unwrap();
            (flown(&s, sim.waypoint_times_s(), &tr), s)
        })
        .unzip()
}

/// The samples flown in one `fly_batch`, recorded as `recording` says: each
/// run's summary, capture times and trajectory, in the samples' order.
fn fly_batched<G: Guidance>(
    sim: &mut Simulator<G>,
    samples: &[(u64, f64, f64)],
    recording: Recording,
) -> Vec<(RunSummary, Vec<f64>, Trajectory)> {
    let traces: Vec<LinkTrace> = samples
        .iter()
        .map(|&(i, p_a, _)| {
            let mut trace = LinkTrace::default();
            sim.sample_trace(&link(sim, p_a), SEED, i, &mut trace)
                .unwrap();
            trace
        })
        .collect();
    let runs: Vec<BatchRun<'_>> = samples
        .iter()
        .zip(&traces)
        .map(|(&(i, _, eps), trace)| BatchRun {
            trace,
            eps_up_s: eps,
            eps_down_s: eps,
            master_seed: SEED,
            sample_index: i,
        })
        .collect();
    let mut out = vec![None; runs.len()];
    sim.fly_batch(&runs, Some(recording), |i, summary, record| {
        let tr = record.trajectory.expect("recorded");
        assert!(out[i].is_none(), "run {i} ended twice");
        out[i] = Some((summary, record.waypoint_times_s.to_vec(), tr.clone()));
        ControlFlow::Continue(())
    })
    .unwrap();
    out.into_iter()
        .enumerate()
        .map(|(i, f)| f.unwrap_or_else(|| panic!("run {i} never ended")))
        .collect()
}

fn batch<G: Guidance>(sim: &mut Simulator<G>, samples: &[(u64, f64, f64)]) -> Vec<Flown> {
    fly_batched(sim, samples, Recording::full(RATE_HZ))
        .iter()
        .map(|(summary, captures, tr)| flown(summary, captures, tr))
        .collect()
}

/// Alone, in a batch, in a batch of the other order and in a batch of
/// other mates (every other sample): the same bits. Returns the runs'
/// summaries flown alone.
fn check(mission: &Mission, settings: SimSettings) -> Vec<RunSummary> {
    check_with(&mut Simulator::new(mission, settings).unwrap())
}

/// [`check`] of a simulator with any guidance law.
fn check_with<G: Guidance>(sim: &mut Simulator<G>) -> Vec<RunSummary> {
    let settings = *sim.settings();
    let all = samples();
    let (want, summaries) = alone(sim, &all);
    let got = batch(sim, &all);
    for (k, (w, g)) in want.iter().zip(&got).enumerate() {
        assert_eq!(w, g, "sample {k} of {settings:?}");
    }
    let reversed: Vec<_> = all.iter().rev().copied().collect();
    let got = batch(sim, &reversed);
    for (k, g) in got.iter().enumerate() {
        assert_eq!(&want[all.len() - 1 - k], g, "reversed {k}");
    }
    let odd: Vec<_> = all.iter().skip(1).step_by(2).copied().collect();
    let got = batch(sim, &odd);
    for (k, g) in got.iter().enumerate() {
        assert_eq!(&want[1 + 2 * k], g, "every other {k}");
    }
    // Some runs of the set fail and some succeed, so lanes leave at
    // different times.
    let successes = summaries.iter().filter(|s| s.outcome.is_success()).count();
    assert!(successes > 0, "{settings:?}: no run succeeded");
    summaries
}

#[test]
fn a_batch_flies_the_paper_configuration_bit_for_bit() {
    let mission = Mission::paper_s1();
    let summaries = check(&mission, mission.default_settings());
    // The set has failures (lanes leave early), steps longer than the
    // control delay (corrector passes), rejected steps and steps redone to
    // end on an event.
    assert!(summaries.iter().any(|s| !s.outcome.is_success()));
    assert!(summaries.iter().any(|s| s.corrector_passes > 0));
    assert!(summaries.iter().any(|s| s.steps_rejected > 0));
    assert!(summaries.iter().any(|s| s.steps_redone > 0));
}

#[test]
fn a_batch_flies_every_split_and_policy_bit_for_bit() {
    let mission = Mission::paper_s2();
    let base = mission.default_settings();
    for (autonomy, lost_link) in [
        (Autonomy::RemotePilot, LostLinkPolicy::LevelHold),
        (Autonomy::RemotePilot, LostLinkPolicy::HoldLast),
        (Autonomy::RemoteAutopilot, LostLinkPolicy::ZeroCommands),
        (Autonomy::Onboard, LostLinkPolicy::ZeroCommands),
    ] {
        let settings = SimSettings {
            autonomy,
            lost_link,
            ..base
        };
        check(&mission, settings);
    }
}

/// A guidance law of the user's own, with `references` only: the waypoint
/// law behind it, so its runs are the benchmark's; in a batch its
/// references come from `Guidance::references_lanes`'s default, lane by
/// lane.
struct OwnGuidance(WaypointGuidance);

impl Guidance for OwnGuidance {
    fn references(&self, target: usize, x: &StateVector) -> References {
        self.0.references(target, x)
    }
}

#[test]
fn a_batch_of_a_guidance_law_without_lanes_is_bit_for_bit() {
    let mission = Mission::paper_s1();
    let settings = mission.default_settings();
    let mut ap = mission.autopilot;
    ap.capture_range_ft = mission.capture_range_ft;
    let law = ModalAutopilot::waypoint(&mission.waypoints, ap).unwrap();
    let mut own = Simulator::with_guidance(&mission, settings, OwnGuidance(law)).unwrap();
    let summaries = check_with(&mut own);
    let mut benchmark = Simulator::new(&mission, settings).unwrap();
    let (_, want) = alone(&mut benchmark, &samples());
    for (k, (got, want)) in summaries.iter().zip(&want).enumerate() {
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "sample {k}");
    }
}

#[test]
fn a_batch_of_rk4_runs_is_bit_for_bit() {
    let mission = Mission::paper_s1();
    let settings = SimSettings {
        method: Method::Rk4 { h_s: 0.01 },
        ..mission.default_settings()
    };
    check(&mission, settings);
}

#[test]
fn a_bad_latency_is_refused_before_any_run() {
    let mission = Mission::paper_s1();
    let mut sim = Simulator::new(&mission, mission.default_settings()).unwrap();
    let trace = LinkTrace::from_switches(true, vec![], 200.0).unwrap();
    let run = |eps: f64| BatchRun {
        trace: &trace,
        eps_up_s: eps,
        eps_down_s: 0.1,
        master_seed: 0,
        sample_index: 0,
    };
    let mut flown = 0;
    let err = sim
        .fly_batch(&[run(0.1), run(f64::NAN)], None, |_, _, _| {
            flown += 1;
            ControlFlow::Continue(())
        })
        .unwrap_err();
    assert!(err.to_string().contains("eps_up_s"), "{err}");
    assert_eq!(flown, 0);
}

/// The runs that end when a batch of `3 * batch_lanes()` runs (uplink
/// latency `eps_up_s(i)` for run `i`) is told to stop as the first ends.
fn ended_after_a_stop(eps_up_s: impl Fn(u64) -> f64) -> Vec<usize> {
    let mission = Mission::paper_s1();
    let mut sim = Simulator::new(&mission, mission.default_settings()).unwrap();
    let trace = LinkTrace::from_switches(true, vec![], 200.0).unwrap();
    let runs: Vec<BatchRun<'_>> = (0..3 * batch_lanes() as u64)
        .map(|i| BatchRun {
            trace: &trace,
            eps_up_s: eps_up_s(i),
            eps_down_s: 0.0,
            master_seed: 0,
            sample_index: i,
        })
        .collect();
    let mut ended = Vec::new();
    sim.fly_batch(&runs, None, |i, _, _| {
        ended.push(i);
        ControlFlow::Break(())
    })
    .unwrap();
    // The runs in the lanes when the first ended finish; no other starts.
    assert!(
        !ended.is_empty() && ended.len() <= batch_lanes(),
        "{ended:?}"
    );
    ended
}

#[test]
fn a_batch_told_to_stop_starts_no_further_run() {
    // The first to start are the longest control delays: the last given.
    let ended = ended_after_a_stop(|i| 0.01 * f64::from(u32::try_from(i).unwrap()));
    let n = 3 * batch_lanes();
    assert!(ended.iter().all(|&i| i >= n - batch_lanes()), "{ended:?}");
}

#[test]
fn a_batch_starts_runs_of_equal_delays_in_the_order_given() {
    let ended = ended_after_a_stop(|_| 0.05);
    assert!(ended.iter().all(|&i| i < batch_lanes()), "{ended:?}");
}

/// States-only rows (`RowContents::StatesOnly`, a sweep's minimum altitude)
/// hold the bits of the full rows' time, states, link mask and target, with
/// NaN for the rest, and the runs are unchanged.
#[test]
fn a_batch_recording_states_only_has_the_full_rows_states() {
    let mission = Mission::paper_s1();
    let mut sim = Simulator::new(&mission, mission.default_settings()).unwrap();
    let all = samples();
    let (full, summaries) = alone(&mut sim, &all);
    let got = fly_batched(&mut sim, &all, Recording::states_only(RATE_HZ));
    for (k, ((i, _, eps), (summary, _, states))) in all.iter().zip(got).enumerate() {
        assert_eq!(states.contents, RowContents::StatesOnly);
        let rows = states.rows;
        assert_eq!(
            format!("{summary:?}"),
            format!("{:?}", summaries[k]),
            "run {k}"
        );
        // The full rows of the same run alone.
        let mut tr = Trajectory::new(RATE_HZ);
        let l = link(&sim, all[k].1);
        sim.fly_link(&l, *eps, *eps, SEED, *i, Some(&mut tr))
            .unwrap();
        assert_eq!(format!("{:?}", tr.rows), full[k].2, "run {k}");
        assert_eq!(rows.len(), tr.rows.len(), "run {k}");
        assert!(rows.len() > 1, "run {k}");
        for (s, f) in rows.iter().zip(&tr.rows) {
            assert_eq!(s.t_s.to_bits(), f.t_s.to_bits());
            assert_eq!(s.x.map(f64::to_bits), f.x.map(f64::to_bits));
            assert_eq!((s.link_on, s.target), (f.link_on, f.target));
            assert!(s.integrators.iter().all(|v| v.is_nan()));
            assert!(s.references.iter().chain(&s.control).all(|v| v.is_nan()));
            assert!(f.control.iter().all(|v| v.is_finite()));
        }
    }
}
