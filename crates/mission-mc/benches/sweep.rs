//! Sweep throughput (samples/s).
//!
//! `driver-overhead/synthetic`: the parallel driver, the design and the
//! Parquet chunk writes around the synthetic test double (whose own cost is
//! a few random draws), i.e. the sweep machinery's cost per sample. The
//! simulator's sweep throughput (seconds per sample, far above this
//! overhead) is measured in release by `cargo run --release -p mission-mc
//! --bin sweep-audit -- throughput --threads 2` (and `profile` for where the
//! time goes).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mission_mc::sweep::{NoProgress, SweepSettings, SyntheticRunnerFactory, run_sweep};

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

criterion_group!(benches, driver_overhead);
criterion_main!(benches);
