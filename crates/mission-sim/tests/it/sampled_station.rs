//! The sampled station: frames at a frame rate through `commlink` packet
//! channels, held on board; latency jitter; the packet rule's lost-link
//! timeout. As the frame rate grows it converges to the continuous station.

#![allow(
    clippy::float_cmp,
    reason = "reproducibility is compared bit for bit on purpose"
)]

use commlink::{LinkTrace, OvertakingRule};
use mission_sim::Mission;
use mission_sim::{
    ArrivalRule, Autonomy, Jitter, LostLinkPolicy, Outcome, RunSummary, SampledStation, SimError,
    SimSettings, Simulator, Station, Trajectory,
};

fn perfect() -> LinkTrace {
    LinkTrace::from_switches(true, vec![], 200.0).unwrap()
}

fn completion(s: &RunSummary) -> f64 {
    match s.outcome {
        Outcome::Success { completion_time_s } => completion_time_s,
        Outcome::Failure { reason, time_s } => panic!("failed at {time_s} s: {reason:?}"),
    }
}

fn fly_at(mission: &Mission, autonomy: Autonomy, station: Station, eps: f64) -> f64 {
    let settings = SimSettings {
        autonomy,
        station,
        ..SimSettings::default()
    };
    let mut sim = Simulator::new(mission, settings).unwrap();
    completion(&sim.fly_trace(&perfect(), eps, eps, None).unwrap())
}

#[test]
fn sampled_station_converges_to_the_continuous_one_as_the_frame_rate_grows() {
    let mission = Mission::paper_s2();
    for autonomy in [Autonomy::RemotePilot, Autonomy::RemoteAutopilot] {
        for eps in [0.0, 0.03] {
            let cont = fly_at(&mission, autonomy, Station::Continuous, eps);
            let gaps: Vec<f64> = [50.0, 200.0, 1000.0]
                .iter()
                .map(|&f| {
                    (fly_at(
                        &mission,
                        autonomy,
                        Station::Sampled(SampledStation::at(f)),
                        eps,
                    ) - cont)
                        .abs()
                })
                .collect();
            println!(
                "{autonomy:?} eps {eps}: |t_sampled - t_continuous| at 50/200/1000 Hz = {gaps:?} s"
            );
            // A zero-order hold of frames is a delay of about half a frame:
            // the gap shrinks with the frame period and is small at 1 kHz.
            assert!(gaps[2] < gaps[0], "{autonomy:?} {eps}: {gaps:?}");
            assert!(gaps[2] < 2e-3, "{autonomy:?} {eps}: {gaps:?}");
        }
    }
}

#[test]
fn jitter_is_reproducible_per_sample_and_differs_between_samples() {
    let mission = Mission::paper_s2();
    let station = Station::Sampled(SampledStation {
        jitter: Jitter::Uniform { half_width_s: 0.01 },
        ..SampledStation::at(50.0)
    });
    let settings = SimSettings {
        autonomy: Autonomy::RemoteAutopilot,
        station,
        ..SimSettings::default()
    };
    let mut sim = Simulator::new(&mission, settings).unwrap();
    let a = sim.fly(1.0, 0.03, 11, 4).unwrap();
    let b = sim.fly(1.0, 0.03, 11, 5).unwrap();
    let a2 = sim.fly(1.0, 0.03, 11, 4).unwrap();
    assert_eq!(a, a2, "same (seed, index): bit-identical");
    assert_ne!(
        completion(&a),
        completion(&b),
        "other latency draws give another flight"
    );
    // Jitter of +-10 ms around 30 ms moves completion by little.
    assert!((completion(&a) - completion(&b)).abs() < 0.05);
    // Without jitter the latency stream is not used: samples agree.
    let mut plain = Simulator::new(
        &mission,
        SimSettings {
            station: Station::Sampled(SampledStation::at(50.0)),
            ..settings
        },
    )
    .unwrap();
    let c = plain.fly(1.0, 0.03, 11, 4).unwrap();
    let d = plain.fly(1.0, 0.03, 11, 5).unwrap();
    assert_eq!(c.outcome, d.outcome);
}

#[test]
fn overtaking_rules_change_what_the_receiver_holds() {
    // +-25 ms of jitter at 100 Hz: frames overtake each other.
    let mission = Mission::paper_s2();
    let run = |overtaking| {
        let settings = SimSettings {
            autonomy: Autonomy::RemoteAutopilot,
            station: Station::Sampled(SampledStation {
                jitter: Jitter::Uniform {
                    half_width_s: 0.025,
                },
                overtaking,
                ..SampledStation::at(100.0)
            }),
            ..SimSettings::default()
        };
        let mut sim = Simulator::new(&mission, settings).unwrap();
        completion(&sim.fly(1.0, 0.03, 3, 0).unwrap())
    };
    let stale = run(OvertakingRule::DropStale);
    let fifo = run(OvertakingRule::Fifo);
    let ooo = run(OvertakingRule::DeliverOutOfOrder);
    println!("drop-stale {stale} fifo {fifo} out-of-order {ooo}");
    assert_ne!(stale, fifo);
    assert_ne!(stale, ooo);
}

#[test]
fn packet_rule_declares_the_link_lost_after_the_timeout() {
    // Outage 5..6 s; 50 Hz frames, 30 ms each way: the last frame through
    // both ways is sent down at 4.96 s (its command goes up at 4.99 s) and
    // arrives on board at 5.02 s; with the default timeout (1.5 frame
    // periods = 30 ms) the link is lost from 5.05 s
    // until the first frame sent at 6 s arrives at 6.06 s.
    let mission = Mission::paper_s2();
    let trace = LinkTrace::from_switches(true, vec![5.0, 6.0], 200.0).unwrap();
    let settings = SimSettings {
        autonomy: Autonomy::RemoteAutopilot,
        lost_link: LostLinkPolicy::HoldLast,
        arrival: ArrivalRule::Packet,
        station: Station::Sampled(SampledStation::at(50.0)),
        ..SimSettings::default()
    };
    let mut sim = Simulator::new(&mission, settings).unwrap();
    let mut traj = Trajectory::new(100.0);
    let s = sim.fly_trace(&trace, 0.03, 0.03, Some(&mut traj)).unwrap();
    assert!(s.outcome.is_success(), "{s:?}");
    let on_at = |t: f64| {
        traj.rows
            .iter()
            .find(|r| (r.t_s - t).abs() < 1e-9)
            .map(|r| r.link_on)
            .unwrap()
    };
    assert!(on_at(5.04), "the command of 4.96 s still held");
    assert!(!on_at(5.06), "timeout passed");
    assert!(!on_at(6.05));
    assert!(on_at(6.07), "first frame after the outage arrived");
    // Held commands: the references do not change while the link is lost.
    let refs: Vec<[f64; 4]> = traj
        .rows
        .iter()
        .filter(|r| r.t_s > 5.06 && r.t_s < 6.05)
        .map(|r| r.references)
        .collect();
    assert!(refs.windows(2).all(|w| w[0] == w[1]));
    // Under the paper's rule the mask acts at application instead, from
    // exactly 5 s.
    let mut paper = Simulator::new(
        &mission,
        SimSettings {
            arrival: ArrivalRule::Paper,
            ..settings
        },
    )
    .unwrap();
    let mut tp = Trajectory::new(100.0);
    paper.fly_trace(&trace, 0.03, 0.03, Some(&mut tp)).unwrap();
    let row = |t: f64| tp.rows.iter().find(|r| (r.t_s - t).abs() < 1e-9).unwrap();
    assert!(row(4.99).link_on);
    assert!(!row(5.01).link_on);
    assert!(row(6.01).link_on);
}

#[test]
fn held_commands_are_piecewise_constant_between_frames() {
    // Remote piloting at 20 Hz: surfaces change only at frame arrivals.
    let mission = Mission::paper_s2();
    let settings = SimSettings {
        station: Station::Sampled(SampledStation::at(20.0)),
        ..SimSettings::default()
    };
    let mut sim = Simulator::new(&mission, settings).unwrap();
    let mut traj = Trajectory::new(200.0);
    sim.fly_trace(&perfect(), 0.01, 0.01, Some(&mut traj))
        .unwrap();
    let changes = traj
        .rows
        .windows(2)
        .filter(|w| w[0].control != w[1].control)
        .count();
    let duration = traj.rows.last().unwrap().t_s;
    // One frame each 50 ms: at most one change per frame.
    assert!(changes as f64 <= duration * 20.0 + 1.0, "{changes}");
    assert!(changes as f64 >= duration * 10.0, "{changes}");
}

#[test]
fn bad_sampled_settings_are_errors_naming_the_field() {
    let mission = Mission::paper_s2();
    let with = |st: SampledStation| {
        Simulator::new(
            &mission,
            SimSettings {
                station: Station::Sampled(st),
                ..SimSettings::default()
            },
        )
        .err()
    };
    for (st, field) in [
        (SampledStation::at(0.0), "frame_rate_hz"),
        (SampledStation::at(f64::NAN), "frame_rate_hz"),
        (
            SampledStation {
                jitter: Jitter::TruncatedNormal { sd_s: -1.0 },
                ..SampledStation::at(50.0)
            },
            "jitter_s",
        ),
        (
            SampledStation {
                lost_link_timeout_s: Some(0.0),
                ..SampledStation::at(50.0)
            },
            "lost_link_timeout_s",
        ),
    ] {
        match with(st) {
            Some(SimError::Setting { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{st:?}: {other:?}"),
        }
    }
    // Latencies beyond what the frame buffers hold are refused, by name.
    let mut sim = Simulator::new(
        &mission,
        SimSettings {
            station: Station::Sampled(SampledStation::at(100.0)),
            ..SimSettings::default()
        },
    )
    .unwrap();
    match sim.fly(1.0, 5.0, 0, 0) {
        Err(SimError::Setting { field, .. }) => assert_eq!(field, "eps_up_s"),
        other => panic!("{other:?}"),
    }
}
