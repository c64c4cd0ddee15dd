//! The closed loop's per-evaluation work outside the simulator: the waypoint
//! autopilot's references, the inner loop's control law and measured
//! outputs, and one right-hand side as the mission simulator evaluates it
//! under remote piloting (references at the current and at a delayed state,
//! the control law at the delayed state, one Morelli derivative), with and
//! without the sines and cosines of the current state shared between the
//! autopilot and the model.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use f16_control::{Autopilot, LowLevelController, Waypoint, WaypointAutopilot};
use f16_dynamics::{AeroModel, F16, StateTrig, StateVector};

/// A banked, climbing, turning state (not wings level, so that every branch
/// of the autopilot's `Nz` law does work).
const X_NOW: StateVector = [
    545.0, 0.06, 0.01, 0.5, 0.08, 0.7, 0.1, 0.05, 0.04, 1200.0, 800.0, 3900.0, 12.0,
];
/// The same flight a little earlier (the station's delayed view).
const X_DELAYED: StateVector = [
    544.0, 0.058, 0.012, 0.48, 0.079, 0.69, 0.11, 0.049, 0.041, 1150.0, 770.0, 3898.0, 11.8,
];

fn autopilot() -> Option<WaypointAutopilot> {
    WaypointAutopilot::new(
        vec![
            Waypoint::new(-5000.0, 7500.0, 4000.0),
            Waypoint::new(-15000.0, 7500.0, 3800.0),
        ],
        f16_control::WaypointAutopilotSettings::default(),
    )
    .ok()
}

fn benches(c: &mut Criterion) {
    let Some(ap) = autopilot() else {
        return;
    };
    let llc = LowLevelController::default();
    let model = F16::with_aero(AeroModel::Morelli);
    let integrators = [0.01, -0.02, 0.003];

    let mut group = c.benchmark_group("autopilot");
    group.bench_function("references", |b| {
        b.iter(|| ap.references(black_box(&X_NOW)));
    });
    group.bench_function("unsaturated_control", |b| {
        let refs = ap.references(&X_NOW);
        b.iter(|| llc.unsaturated_control(black_box(&X_NOW), black_box(&integrators), &refs));
    });
    group.bench_function("measured_ps_nyr", |b| {
        let refs = ap.references(&X_NOW);
        let u = llc.control(&X_NOW, &integrators, &refs);
        let d = model.derivatives(&X_NOW, &u);
        b.iter(|| llc.measured_ps_nyr(black_box(&X_NOW), black_box(&d)));
    });
    group.finish();

    let mut group = c.benchmark_group("rhs");
    group.bench_function("remote_pilot_morelli", |b| {
        b.iter(|| {
            let x = black_box(&X_NOW);
            let xs = black_box(&X_DELAYED);
            let now_refs = ap.references(x);
            let refs = ap.references(xs);
            let u = llc.control(xs, black_box(&integrators), &refs);
            let d = model.derivatives(x, &u);
            let (ps, ny_r) = llc.measured_ps_nyr(x, &d);
            (d.xdot, d.nz_g - now_refs.nz_g, ps - now_refs.ps_radps, ny_r)
        });
    });
    group.bench_function("remote_pilot_morelli_shared_trig", |b| {
        b.iter(|| {
            let x = black_box(&X_NOW);
            let xs = black_box(&X_DELAYED);
            let trig = StateTrig::new(x);
            let now_refs = ap.references_with_trig(x, &trig);
            let refs = ap.references(xs);
            let u = llc.control(xs, black_box(&integrators), &refs);
            let d = model.derivatives_with_trig(x, &u, &trig);
            let (ps, ny_r) = llc.measured_ps_nyr(x, &d);
            (d.xdot, d.nz_g - now_refs.nz_g, ps - now_refs.ps_radps, ny_r)
        });
    });
    group.finish();
}

criterion_group!(autopilot_benches, benches);
criterion_main!(autopilot_benches);
