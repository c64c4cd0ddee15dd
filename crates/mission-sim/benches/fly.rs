//! Simulator throughput on one thread (missions/s), with the converged
//! default settings (Dormand-Prince, rtol = atol = 3e-9, exact capture
//! location):
//!
//! - `fly/aerobench-waypoint`: the benchmark's mission on board, perfect
//!   link;
//! - `fly/paper-s1-remote-pilot`: `paper-s1` in the paper's configuration at
//!   `P_A = 0.9`, `eps = 0.05` (sample index cycling through the link
//!   traces);
//! - `fly/paper-s1-remote-autopilot`: the same with the remote autopilot.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mission_sim::Mission;
use mission_sim::{Autonomy, SimSettings, Simulator};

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

criterion_group!(benches, fly);
criterion_main!(benches);
