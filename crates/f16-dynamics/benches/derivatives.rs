//! One derivative evaluation per aerodynamic model, at a manoeuvring state
//! (nonzero attitudes, rates and surfaces); and the time per run of one
//! evaluation of a batch of runs at lane width 1, 4 and 8
//! (`cargo bench -p f16-dynamics --bench derivatives -- lanes`), and of
//! the model's parts (`-- parts`: where a batch's time goes).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use f16_dynamics::real::{
    Lanes, Real, WithLanes, widest_lanes, with_four_lanes, with_widest_lanes,
};
use f16_dynamics::{AeroInputs, AeroModel, F16, NUM_CONTROLS, NUM_STATES, RTOD, StateTrig};
use pulp::{Simd, WithSimd};

/// The manoeuvring state of the `derivatives` group.
const X: [f64; NUM_STATES] = [
    540.0, 0.12, 0.03, 0.4, 0.1, 1.0, 0.2, 0.1, -0.05, 100.0, -200.0, 3500.0, 30.0,
];
/// Its control.
const U: [f64; NUM_CONTROLS] = [0.5, -2.0, 3.0, -4.0];

fn derivatives(c: &mut Criterion) {
    let mut group = c.benchmark_group("derivatives");
    for aero in AeroModel::ALL {
        let model = F16::with_aero(aero);
        group.bench_function(aero.name(), |b| {
            b.iter(|| model.derivatives(black_box(&X), black_box(&U)));
        });
    }
    group.finish();
}

/// Eight runs' states: the manoeuvring state with each run's own airspeed,
/// attitude, altitude and power (both engine regimes, both sides of
/// several table cells), so that lanes differ as a sweep's do.
fn runs() -> [([f64; NUM_STATES], [f64; NUM_CONTROLS]); 8] {
    std::array::from_fn(|i| {
        let f = i as f64;
        let mut x = X;
        x[0] += 20.0 * f;
        x[1] += 0.013 * f;
        x[3] -= 0.1 * f;
        x[5] += 0.7 * f;
        x[11] += 900.0 * f;
        x[12] = 10.0 + 11.0 * f;
        let mut u = U;
        u[0] = 0.3 + 0.08 * f;
        u[1] -= 0.5 * f;
        (x, u)
    })
}

/// The states and controls of [`runs`] in `N` lanes (lane `i` is run
/// `i mod 8`).
fn batch<const N: usize>() -> ([Lanes<N>; NUM_STATES], [Lanes<N>; NUM_CONTROLS]) {
    let runs = runs();
    (
        std::array::from_fn(|k| Lanes(std::array::from_fn(|i| runs[i % 8].0[k]))),
        std::array::from_fn(|k| Lanes(std::array::from_fn(|i| runs[i % 8].1[k]))),
    )
}

/// `evals` run-evaluations as batches of `N` lanes (rounded up to whole
/// batches), compiled for the instruction set it is dispatched to, and the
/// time they took.
struct Batches<const N: usize> {
    model: F16,
    evals: u64,
}

impl<const N: usize> WithSimd for Batches<N> {
    type Output = Duration;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> Duration {
        let (x, u) = batch::<N>();
        let start = Instant::now();
        for _ in 0..self.evals.div_ceil(N as u64) {
            let x = black_box(&x);
            let d = self.model.derivatives_lanes(x, &u, &StateTrig::new(x));
            black_box(&d);
        }
        start.elapsed()
    }
}

/// `evals` run-evaluations as batches of the type [`with_four_lanes`] or
/// [`with_widest_lanes`] chooses (the simulator's batches), and the time
/// they took.
struct TypeBatches {
    model: F16,
    evals: u64,
}

impl WithLanes for TypeBatches {
    type Output = Duration;

    #[inline(always)]
    fn with<T: Real, const W: usize>(self) -> Duration {
        let runs = runs();
        let x: [T; NUM_STATES] = std::array::from_fn(|k| T::from_fn(|i| runs[i].0[k]));
        let u: [T; NUM_CONTROLS] = std::array::from_fn(|k| T::from_fn(|i| runs[i].1[k]));
        let start = Instant::now();
        for _ in 0..self.evals.div_ceil(W as u64) {
            let x = black_box(&x);
            let d = self.model.derivatives_lanes(x, &u, &StateTrig::new(x));
            black_box(&d);
        }
        start.elapsed()
    }
}

/// Time per run of one right-hand-side evaluation (the model and the
/// sines and cosines of its state) at width 1 (one run alone), 4 and 8
/// (`Lanes`, vector instructions left to the compiler), 4 in the type the
/// simulator's batches use without AVX-512 (`width-4-batch`: AVX
/// instructions where the CPU has AVX2) and, where the CPU has AVX-512, 8
/// in the type they use there (`width-8-batch`); one dispatch per
/// measurement, none per evaluation.
fn lanes(c: &mut Criterion) {
    let arch = pulp::Arch::new();
    let mut group = c.benchmark_group("lanes");
    for aero in [AeroModel::Morelli, AeroModel::Stevens] {
        let model = F16::with_aero(aero);
        let runs = runs();
        group.bench_function(format!("{}/width-1", aero.name()), |b| {
            let mut k = 0;
            b.iter(|| {
                k = (k + 1) % 8;
                let (x, u) = black_box(&runs[k]);
                model.derivatives_with_trig(x, u, &StateTrig::new(x))
            });
        });
        group.bench_function(format!("{}/width-4", aero.name()), |b| {
            b.iter_custom(|evals| arch.dispatch(Batches::<4> { model, evals }));
        });
        group.bench_function(format!("{}/width-8", aero.name()), |b| {
            b.iter_custom(|evals| arch.dispatch(Batches::<8> { model, evals }));
        });
        group.bench_function(format!("{}/width-4-batch", aero.name()), |b| {
            b.iter_custom(|evals| with_four_lanes(TypeBatches { model, evals }));
        });
        if widest_lanes() == 8 {
            group.bench_function(format!("{}/width-8-batch", aero.name()), |b| {
                b.iter_custom(|evals| with_widest_lanes(TypeBatches { model, evals }));
            });
        }
    }
    group.finish();
}

/// The parts of the right-hand side that [`parts`] times.
#[derive(Clone, Copy, Debug)]
enum Piece {
    /// [`f16_dynamics::atmosphere::air_data`] (with its `powf`).
    AirData,
    /// [`f16_dynamics::engine::thrust`]: three bilinear table look-ups.
    Thrust,
    /// The sines and cosines of the five angles ([`StateTrig::new`]).
    Trig,
    /// [`F16::aero_coefficients`] of the Morelli model with the Stevens
    /// damping table (the sweep's aerodynamics).
    Aero,
    /// `powf` alone, as the air data calls it.
    Powf,
}

/// `evals` run-evaluations of one [`Piece`] as batches of `N` lanes.
struct Parts<const N: usize> {
    piece: Piece,
    evals: u64,
}

impl<const N: usize> WithSimd for Parts<N> {
    type Output = Duration;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> Duration {
        let (x, u) = batch::<N>();
        let model = F16::with_aero(AeroModel::Morelli);
        let start = Instant::now();
        for _ in 0..self.evals.div_ceil(N as u64) {
            let x = black_box(&x);
            match self.piece {
                Piece::AirData => {
                    black_box(f16_dynamics::atmosphere::air_data(x[0], x[11]));
                }
                Piece::Thrust => {
                    black_box(f16_dynamics::engine::thrust(x[12], x[11], x[0] * 0.001));
                }
                Piece::Trig => {
                    black_box(StateTrig::new(x));
                }
                Piece::Aero => {
                    black_box(model.aero_coefficients(&AeroInputs {
                        vt_ftps: x[0],
                        alpha_deg: x[1] * RTOD,
                        beta_deg: x[2] * RTOD,
                        p_radps: x[6],
                        q_radps: x[7],
                        r_radps: x[8],
                        elevator_deg: u[1],
                        aileron_deg: u[2],
                        rudder_deg: u[3],
                    }));
                }
                Piece::Powf => {
                    black_box(x[0].powf(4.14));
                }
            }
        }
        start.elapsed()
    }
}

/// Time per run of each part at width 1 and 8 (`Lanes<1>` is the lane
/// code at one lane, not the `f64` path).
fn parts(c: &mut Criterion) {
    let arch = pulp::Arch::new();
    let mut group = c.benchmark_group("parts");
    for piece in [
        Piece::AirData,
        Piece::Thrust,
        Piece::Trig,
        Piece::Aero,
        Piece::Powf,
    ] {
        group.bench_function(format!("{piece:?}/width-1"), |b| {
            b.iter_custom(|evals| arch.dispatch(Parts::<1> { piece, evals }));
        });
        group.bench_function(format!("{piece:?}/width-8"), |b| {
            b.iter_custom(|evals| arch.dispatch(Parts::<8> { piece, evals }));
        });
    }
    group.finish();
}

criterion_group!(benches, derivatives, lanes, parts);
criterion_main!(benches);
