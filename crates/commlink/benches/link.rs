//! Benchmarks: sampling a 150 s Markov trace and monotone `is_on` queries.

use std::hint::black_box;

use commlink::{LinkModel, LinkTrace, MarkovLink, sample_rng};
use criterion::{Criterion, criterion_group, criterion_main};

fn sampling(c: &mut Criterion) {
    let mut group = c.benchmark_group("sample_trace_150s");
    for p_a in [0.5, 0.95] {
        let link = MarkovLink::paper(p_a).unwrap();
        let mut rng = sample_rng(1, 0);
        let mut trace = LinkTrace::default();
        // Mean switches per trace, to turn the time per trace into a time
        // per switch in the report.
        let n = 2_000;
        let switches: usize = (0..n)
            .map(|_| {
                link.sample_trace_into(150.0, &mut rng, &mut trace).unwrap();
                trace.switches_s().len()
            })
            .sum();
        println!(
            "P_A = {p_a}: {:.2} switches per 150 s trace",
            switches as f64 / f64::from(n)
        );
        group.bench_function(format!("P_A={p_a}"), |b| {
            b.iter(|| {
                link.sample_trace_into(black_box(150.0), &mut rng, &mut trace)
                    .unwrap();
                black_box(trace.switches_s().len())
            });
        });
    }
    // A long trace, for the cost per switch without the per-trace overhead.
    let link = MarkovLink::paper(0.5).unwrap();
    let mut rng = sample_rng(2, 0);
    let mut trace = LinkTrace::default();
    group.bench_function("P_A=0.5_horizon_20000s_(~10000_switches)", |b| {
        b.iter(|| {
            link.sample_trace_into(black_box(20_000.0), &mut rng, &mut trace)
                .unwrap();
            black_box(trace.switches_s().len())
        });
    });
    group.finish();
}

fn queries(c: &mut Criterion) {
    let link = MarkovLink::paper(0.5).unwrap();
    let trace = link.sample_trace(150.0, &mut sample_rng(3, 0)).unwrap();
    let n = 1_000_000_u32;
    let dt = 150.0 / f64::from(n);
    c.bench_function("is_on_monotone_1e6_queries_150s", |b| {
        b.iter(|| {
            let mut cursor = trace.cursor();
            let mut on = 0_u32;
            for k in 0..n {
                on += u32::from(cursor.is_on(black_box(f64::from(k) * dt)));
            }
            black_box(on)
        });
    });
    c.bench_function("is_on_binary_search_1e6_queries_150s", |b| {
        b.iter(|| {
            let mut on = 0_u32;
            for k in 0..n {
                on += u32::from(trace.is_on(black_box(f64::from(k) * dt)));
            }
            black_box(on)
        });
    });
}

criterion_group!(benches, sampling, queries);
criterion_main!(benches);
