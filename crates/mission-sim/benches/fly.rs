//! Simulator throughput on one thread (missions/s), with the converged
//! default settings (Dormand-Prince, rtol = atol = 3e-9, exact capture
//! location):
//!
//! - `fly/aerobench-waypoint`: the benchmark's mission on board, perfect
//!   link;
//! - `fly/paper-s1-remote-pilot`: `paper-s1` in the paper's configuration at
//!   `P_A = 0.9`, `eps = 0.05` (sample index cycling through the link
//!   traces);
//! - `fly/paper-s1-remote-autopilot`: the same with the remote autopilot;
//! - `batch/alone` and `batch/lanes`: 64 `paper-s1` samples of the paper's
//!   configuration (`P_A` 0.9, `eps` 0.05 s) flown one at a time
//!   (`Simulator::fly_link`) and side by side (`Simulator::fly_batch`), the
//!   same link traces (elements: samples).

use std::ops::ControlFlow;

use commlink::{LinkTrace, MarkovLink, StartState};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mission_sim::Mission;
use mission_sim::{Autonomy, BatchRun, SimSettings, Simulator};

fn fly(c: &mut Criterion) {
    let mut group = c.benchmark_group("fly");
    group.throughput(Throughput::Elements(1));
    group.sample_size(20);
    let m = Mission::aerobench_waypoint();
    let mut sim = Simulator::new(&m, m.default_settings()).unwrap();
    group.bench_function("aerobench-waypoint", |b| {
        b.iter(|| sim.fly(1.0, 0.0, 1, 0).unwrap());
    });
    let m = Mission::paper_s1();
    for (label, autonomy) in [
        ("paper-s1-remote-pilot", Autonomy::RemotePilot),
        ("paper-s1-remote-autopilot", Autonomy::RemoteAutopilot),
    ] {
        let settings = SimSettings {
            autonomy,
            ..m.default_settings()
        };
        let mut sim = Simulator::new(&m, settings).unwrap();
        let mut i = 0u64;
        group.bench_function(label, |b| {
            b.iter(|| {
                i += 1;
                sim.fly(0.9, 0.05, 1, i % 64).unwrap()
            });
        });
    }
    group.finish();
}

fn batch(c: &mut Criterion) {
    const SAMPLES: u64 = 64;
    let mut group = c.benchmark_group("batch");
    group.throughput(Throughput::Elements(SAMPLES));
    group.sample_size(10);
    let m = Mission::paper_s1();
    let mut sim = Simulator::new(&m, m.default_settings()).unwrap();
    let rates = sim.settings().link_family.with_availability(0.9).unwrap();
    let link = MarkovLink::new(rates, StartState::On);
    group.bench_function("alone", |b| {
        b.iter(|| {
            for i in 0..SAMPLES {
                sim.fly_link(&link, 0.05, 0.05, 1, i, None).unwrap();
            }
        });
    });
    let traces: Vec<LinkTrace> = (0..SAMPLES)
        .map(|i| {
            let mut trace = LinkTrace::default();
            sim.sample_trace(&link, 1, i, &mut trace).unwrap();
            trace
        })
        .collect();
    let runs: Vec<BatchRun<'_>> = traces
        .iter()
        .zip(0..)
        .map(|(trace, i)| BatchRun {
            trace,
            eps_up_s: 0.05,
            eps_down_s: 0.05,
            master_seed: 1,
            sample_index: i,
        })
        .collect();
    group.bench_function("lanes", |b| {
        b.iter(|| {
            sim.fly_batch(&runs, None, |_, _, _| ControlFlow::Continue(()))
                .unwrap();
        });
    });
    group.finish();
}

criterion_group!(benches, fly, batch);
criterion_main!(benches);
