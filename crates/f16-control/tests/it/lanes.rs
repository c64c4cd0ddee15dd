//! The inner loop over a batch of runs ([`f16_dynamics::real::Lanes`])
//! gives, lane by lane, the bits of each run alone: the unsaturated law,
//! its saturation and the measured outputs.

use f16_control::{LowLevelController, References};
use f16_dynamics::real::{Lanes, Real};
use f16_dynamics::{AeroModel, F16, NUM_STATES};
use proptest::prelude::*;

/// Bits of a value, every NaN as one NaN (which NaN is not specified).
fn key(x: f64) -> u64 {
    if x.is_nan() {
        f64::NAN.to_bits()
    } else {
        x.to_bits()
    }
}

/// Lane `i` of each of `v`.
fn lane<const K: usize>(v: &[Lanes<8>; K], i: usize) -> [f64; K] {
    std::array::from_fn(|k| v[k].lane(i))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn a_batch_gives_each_runs_bits(
        xs in proptest::collection::vec(proptest::array::uniform13(-3.0f64..3.0), 8),
        ints in proptest::collection::vec(proptest::array::uniform3(-2.0f64..2.0), 8),
        refs in proptest::collection::vec(proptest::array::uniform4(-8.0f64..8.0), 8),
        scale in prop_oneof![Just(1.0), Just(40.0)],
    ) {
        let llc = LowLevelController::default();
        let model = F16::with_aero(AeroModel::Morelli);
        // Airspeed, altitude and power where the model is meaningful; the
        // rest scaled to reach every saturation.
        let xs: Vec<[f64; NUM_STATES]> = xs
            .iter()
            .map(|x| {
                let mut x = x.map(|v| v * scale);
                x[0] = 500.0 + 10.0 * x[0];
                x[11] = 3000.0 + 100.0 * x[11];
                x[12] += 50.0;
                x
            })
            .collect();
        let xl: [Lanes<8>; NUM_STATES] = std::array::from_fn(|k| Lanes::from_fn(|i| xs[i][k]));
        let il: [Lanes<8>; 3] = std::array::from_fn(|k| Lanes::from_fn(|i| ints[i][k]));
        let rl = References::from_array(std::array::from_fn(|k| Lanes::from_fn(|i| refs[i][k])));
        let un = llc.unsaturated_control(&xl, &il, &rl);
        let sat = llc.control(&xl, &il, &rl);
        let d = model.derivatives(&xl, &sat);
        let (ps, nyr) = llc.measured_ps_nyr(&xl, &d);
        for i in 0..8 {
            let r = References::from_array(refs[i]);
            let want_un = llc.unsaturated_control(&xs[i], &ints[i], &r);
            let want_sat = llc.control(&xs[i], &ints[i], &r);
            prop_assert_eq!(lane(&un, i).map(key), want_un.map(key));
            prop_assert_eq!(lane(&sat, i).map(key), want_sat.map(key));
            let d1 = model.derivatives(&xs[i], &want_sat);
            let (ps1, nyr1) = llc.measured_ps_nyr(&xs[i], &d1);
            prop_assert_eq!((key(ps.lane(i)), key(nyr.lane(i))), (key(ps1), key(nyr1)));
        }
    }
}
