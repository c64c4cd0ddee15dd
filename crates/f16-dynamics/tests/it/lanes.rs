//! A batch of runs through [`F16::derivatives_lanes`] gives, lane by lane,
//! the bits of each run alone: for every aerodynamic model, at states in
//! and far outside the data's envelope, and on every instruction set this
//! CPU has.

use f16_dynamics::real::{
    Lanes, Real, WithLanes, widest_lanes, with_four_lanes, with_widest_lanes,
};
use f16_dynamics::{AeroModel, Derivatives, F16, F16Settings, NUM_CONTROLS, NUM_STATES, StateTrig};
use proptest::prelude::*;
use pulp::{Simd, WithSimd};

/// Every output of one evaluation as bits, every NaN as one NaN: a NaN
/// lane must be NaN alone too, but which NaN is not specified (IEEE-754
/// does not say which of two NaN operands an operation returns, and the
/// compiler may swap the operands of `+` and `*`).
fn bits(d: &Derivatives) -> Vec<u64> {
    let key = |x: f64| {
        if x.is_nan() {
            f64::NAN.to_bits()
        } else {
            x.to_bits()
        }
    };
    let mut v: Vec<u64> = d.xdot.iter().map(|&x| key(x)).collect();
    v.extend([d.nz_g, d.ny_g, d.az_ftps2, d.ay_ftps2].map(key));
    v
}

/// Lane `i` of a batch's result as a one-run result.
fn lane<const N: usize>(d: &Derivatives<Lanes<N>>, i: usize) -> Derivatives {
    Derivatives {
        xdot: d.xdot.map(|x| x.lane(i)),
        nz_g: d.nz_g.lane(i),
        ny_g: d.ny_g.lane(i),
        az_ftps2: d.az_ftps2.lane(i),
        ay_ftps2: d.ay_ftps2.lane(i),
    }
}

/// `N` runs' states and controls side by side.
fn batch<const N: usize>(
    xs: &[[f64; NUM_STATES]],
    us: &[[f64; NUM_CONTROLS]],
) -> ([Lanes<N>; NUM_STATES], [Lanes<N>; NUM_CONTROLS]) {
    (
        std::array::from_fn(|k| Lanes(std::array::from_fn(|i| xs[i][k]))),
        std::array::from_fn(|k| Lanes(std::array::from_fn(|i| us[i][k]))),
    )
}

/// The batch evaluation compiled for the instruction set it is given.
struct Eval<'a, const N: usize> {
    model: F16,
    xs: &'a [[f64; NUM_STATES]],
    us: &'a [[f64; NUM_CONTROLS]],
}

impl<const N: usize> WithSimd for Eval<'_, N> {
    type Output = Derivatives<Lanes<N>>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> Self::Output {
        let (x, u) = batch::<N>(self.xs, self.us);
        self.model.derivatives_lanes(&x, &u, &StateTrig::new(&x))
    }
}

/// The batch evaluation in the lanes of [`with_four_lanes`] or
/// [`with_widest_lanes`] (the simulator's batches: AVX or AVX-512
/// instructions where the CPU has them), each lane's result as a one-run
/// result.
struct BatchEval<'a> {
    model: F16,
    xs: &'a [[f64; NUM_STATES]],
    us: &'a [[f64; NUM_CONTROLS]],
}

impl WithLanes for BatchEval<'_> {
    type Output = Vec<Derivatives>;

    #[inline(always)]
    fn with<T: Real, const W: usize>(self) -> Self::Output {
        let x: [T; NUM_STATES] = std::array::from_fn(|k| T::from_fn(|i| self.xs[i][k]));
        let u: [T; NUM_CONTROLS] = std::array::from_fn(|k| T::from_fn(|i| self.us[i][k]));
        let d = self.model.derivatives_lanes(&x, &u, &StateTrig::new(&x));
        (0..W)
            .map(|i| Derivatives {
                xdot: d.xdot.map(|x| x.lane(i)),
                nz_g: d.nz_g.lane(i),
                ny_g: d.ny_g.lane(i),
                az_ftps2: d.az_ftps2.lane(i),
                ay_ftps2: d.ay_ftps2.lane(i),
            })
            .collect()
    }
}

/// Asserts lane `i` of the simulator's batch types is run `i` alone: the
/// four lanes of [`with_four_lanes`] over the first four runs, and the
/// lanes of [`with_widest_lanes`] (eight with AVX-512) over the first
/// [`widest_lanes`] runs, where there are as many.
fn check_batch_types(
    model: &F16,
    xs: &[[f64; NUM_STATES]],
    us: &[[f64; NUM_CONTROLS]],
    what: &str,
) -> Result<(), TestCaseError> {
    let four = with_four_lanes(BatchEval {
        model: *model,
        xs,
        us,
    });
    let widest = (xs.len() >= widest_lanes()).then(|| {
        with_widest_lanes(BatchEval {
            model: *model,
            xs,
            us,
        })
    });
    prop_assert_eq!(four.len(), 4);
    for (name, got) in [("four", Some(four)), ("widest", widest)] {
        for (i, got) in got.iter().flatten().enumerate() {
            let one = model.derivatives(&xs[i], &us[i]);
            prop_assert_eq!(
                bits(got),
                bits(&one),
                "{}: lane {} of the {} batch type",
                what,
                i,
                name
            );
        }
    }
    Ok(())
}

/// Asserts lane `i` of `many` is run `i` alone, for each of the `N` runs.
fn check<const N: usize>(
    model: &F16,
    many: &Derivatives<Lanes<N>>,
    xs: &[[f64; NUM_STATES]],
    us: &[[f64; NUM_CONTROLS]],
    what: &str,
) -> Result<(), TestCaseError> {
    for i in 0..N {
        let one = model.derivatives(&xs[i], &us[i]);
        prop_assert_eq!(
            bits(&lane(many, i)),
            bits(&one),
            "{}: lane {} of {}, state {:?}, control {:?}",
            what,
            i,
            N,
            xs[i],
            us[i]
        );
    }
    Ok(())
}

/// Every model setting the simulator can fly.
fn models() -> Vec<F16> {
    let mut v = Vec::new();
    for aero in AeroModel::ALL {
        for xcg in [0.30, 0.35] {
            for morelli_table_damping in [true, false] {
                let settings = F16Settings {
                    aero,
                    xcg,
                    morelli_table_damping,
                };
                v.extend(F16::new(settings));
            }
        }
    }
    v
}

/// A state anywhere from the trim point to far outside the envelope: the
/// tables' extrapolation, the tropopause, both engine regimes.
fn state() -> impl Strategy<Value = [f64; NUM_STATES]> {
    (
        100.0f64..1500.0,
        -0.6f64..1.2,
        -0.7f64..0.7,
        (-4.0f64..4.0, -1.6f64..1.6, -7.0f64..7.0),
        (-3.0f64..3.0, -3.0f64..3.0, -3.0f64..3.0),
        (-1e5f64..1e5, -1e5f64..1e5, -2000.0f64..60_000.0),
        0.0f64..100.0,
    )
        .prop_map(
            |(vt, alpha, beta, (phi, theta, psi), (p, q, r), (n, e, h), pow)| {
                [vt, alpha, beta, phi, theta, psi, p, q, r, n, e, h, pow]
            },
        )
}

/// A control inside and outside the surfaces' limits.
fn control() -> impl Strategy<Value = [f64; NUM_CONTROLS]> {
    (-0.2f64..1.2, -35.0f64..35.0, -30.0f64..30.0, -40.0f64..40.0)
        .prop_map(|(t, e, a, r)| [t, e, a, r])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn a_batch_gives_each_runs_bits(
        xs in proptest::collection::vec(state(), 8),
        us in proptest::collection::vec(control(), 8),
    ) {
        let arch = pulp::Arch::new();
        for model in models() {
            let many = arch.dispatch(Eval::<8> { model, xs: &xs, us: &us });
            check(&model, &many, &xs, &us, model.aero().name())?;
            let four = arch.dispatch(Eval::<4> { model, xs: &xs[4..], us: &us[4..] });
            check(&model, &four, &xs[4..], &us[4..], model.aero().name())?;
            check_batch_types(&model, &xs, &us, model.aero().name())?;
        }
    }
}

/// States that put neighbouring lanes on different sides of every branch
/// of the model, and non-finite values, which must not leak into the other
/// lanes.
fn edge_cases() -> (Vec<[f64; NUM_STATES]>, Vec<[f64; NUM_CONTROLS]>) {
    let trim = [
        502.0, 0.0389, 0.0, 0.0, 0.0389, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, 9.06,
    ];
    let mut xs = vec![trim; 8];
    xs[1][11] = 35_000.0; // the tropopause itself
    xs[2][11] = -10.0; // below sea level: thrust at 0.01 ft
    xs[3][12] = 50.0; // military power exactly
    xs[4][12] = 75.0; // afterburner
    xs[5][1] = f64::NAN;
    xs[6][0] = f64::INFINITY;
    xs[7][2] = -0.0;
    let mut us = vec![[0.14, -0.75, 0.0, 0.0]; 8];
    us[3][0] = 0.77; // the gearing's knee
    us[4][0] = 0.2; // leaving the afterburner
    us[5][0] = 1.0;
    us[7][1] = f64::NAN;
    (xs, us)
}

#[test]
fn branches_and_non_finite_lanes_stay_in_their_lane() {
    let (xs, us) = edge_cases();
    for model in models() {
        let many = pulp::Arch::new().dispatch(Eval::<8> {
            model,
            xs: &xs,
            us: &us,
        });
        check(&model, &many, &xs, &us, "edge cases").unwrap();
        check_batch_types(&model, &xs, &us, "edge cases").unwrap();
        check_batch_types(&model, &xs[4..], &us[4..], "edge cases").unwrap();
    }
}

/// The machine that flies a batch need not be the one that recorded a
/// run alone: the portable code, AVX2 and AVX-512 give the same bits.
#[test]
fn every_instruction_set_gives_the_same_bits() {
    let (xs, us) = edge_cases();
    let model = F16::with_aero(AeroModel::Morelli);
    let want = pulp::Scalar::new().vectorize(Eval::<8> {
        model,
        xs: &xs,
        us: &us,
    });
    check(&model, &want, &xs, &us, "portable").unwrap();
    let mut tried = 1;
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(v3) = pulp::x86::V3::try_new() {
            let got = Simd::vectorize(
                v3,
                Eval::<8> {
                    model,
                    xs: &xs,
                    us: &us,
                },
            );
            check(&model, &got, &xs, &us, "AVX2").unwrap();
            tried += 1;
        }
        if let Some(v4) = pulp::x86::V4::try_new() {
            let got = Simd::vectorize(
                v4,
                Eval::<8> {
                    model,
                    xs: &xs,
                    us: &us,
                },
            );
            check(&model, &got, &xs, &us, "AVX-512").unwrap();
            tried += 1;
        }
    }
    eprintln!("instruction sets compared: {tried}");
}
