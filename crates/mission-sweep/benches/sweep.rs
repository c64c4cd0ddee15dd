//! Sweep throughput (samples/s).
//!
//! - `simulator/paper-s1`: the real sweep (the paper's design and
//!   configuration, `paper-s1`, the default converged settings) through the
//!   parallel driver on every core, chunks written to a scratch directory;
//!   criterion's throughput is samples/s. The first 256 samples of seed 0.
//! - `driver-overhead/synthetic`: the parallel driver, the design and the
//!   Parquet chunk writes around the synthetic test double (whose own cost
//!   is a few random draws), i.e. the sweep machinery's cost per sample.
//!
//! Longer measurements (thousands of samples, a projection to the paper's
//! size, where the time goes) are `cargo run --release -p rpas --bin
//! sweep-audit -- throughput` and `-- profile`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mission_sim::Mission;
use mission_sweep::{
    NoProgress, SimRunnerFactory, SweepSettings, SyntheticRunnerFactory, run_sweep,
};

fn simulator(c: &mut Criterion) {
    let samples = 256;
    let mut group = c.benchmark_group("simulator");
    group.throughput(Throughput::Elements(samples));
    group.sample_size(10);
    let factory = SimRunnerFactory::new(Mission::paper_s1());
    let root = std::env::temp_dir().join(format!("rpas-bench-sim-{}", std::process::id()));
    let mut run = 0u64;
    group.bench_function("paper-s1", |b| {
        b.iter(|| {
            run += 1;
            let dir = root.join(run.to_string());
            let settings = SweepSettings {
                samples,
                chunk_size: 32,
                ..SweepSettings::default()
            };
            let out = run_sweep(&dir, &settings, &factory, "paper-s1", false, &NoProgress)
                .expect("sweep");
            std::fs::remove_dir_all(&dir).expect("cleanup");
            out.samples_run
        });
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&root);
}

fn driver_overhead(c: &mut Criterion) {
    let samples = 20_000;
    let mut group = c.benchmark_group("driver-overhead");
    group.throughput(Throughput::Elements(samples));
    group.sample_size(10);
    let root = std::env::temp_dir().join(format!("rpas-bench-sweep-{}", std::process::id()));
    let mut run = 0u64;
    group.bench_function("synthetic", |b| {
        b.iter(|| {
            run += 1;
            let dir = root.join(run.to_string());
            let settings = SweepSettings {
                samples,
                chunk_size: 1024,
                ..SweepSettings::default()
            };
            let out = run_sweep(
                &dir,
                &settings,
                &SyntheticRunnerFactory::default(),
                "bench",
                false,
                &NoProgress,
            )
            .expect("sweep");
            std::fs::remove_dir_all(&dir).expect("cleanup");
            out.samples_run
        });
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&root);
}

criterion_group!(benches, simulator, driver_overhead);
criterion_main!(benches);
