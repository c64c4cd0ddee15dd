//! One derivative evaluation per aerodynamic model, at a manoeuvring state
//! (nonzero attitudes, rates and surfaces).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use f16_dynamics::{AeroModel, F16};

fn derivatives(c: &mut Criterion) {
    let x = [
        540.0, 0.12, 0.03, 0.4, 0.1, 1.0, 0.2, 0.1, -0.05, 100.0, -200.0, 3500.0, 30.0,
    ];
    let u = [0.5, -2.0, 3.0, -4.0];
    let mut group = c.benchmark_group("derivatives");
    for aero in AeroModel::ALL {
        let model = F16::with_aero(aero);
        group.bench_function(aero.name(), |b| {
            b.iter(|| model.derivatives(black_box(&x), black_box(&u)));
        });
    }
    group.finish();
}

criterion_group!(benches, derivatives);
criterion_main!(benches);
