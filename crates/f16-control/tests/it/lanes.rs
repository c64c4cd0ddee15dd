//! The inner loop and the waypoint autopilot over a batch of runs
//! ([`f16_dynamics::real::Lanes`]) give, lane by lane, the bits of each run
//! alone: the unsaturated law, its saturation, the measured outputs and the
//! references.

use f16_control::autopilot::Autopilot;
use f16_control::{
    LowLevelController, References, Waypoint, WaypointAutopilot, WaypointAutopilotSettings,
    WaypointTarget,
};
use f16_dynamics::real::{Lanes, Real};
use f16_dynamics::{AeroModel, F16, NUM_STATES, StateTrig};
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The waypoint law over a batch: each lane its own target (some done)
    /// and state, headings in every quadrant and beyond one turn.
    #[test]
    fn the_waypoint_law_gives_each_runs_bits(
        xs in proptest::collection::vec(proptest::array::uniform13(-1.0f64..1.0), 8),
        targets in proptest::collection::vec(
            (-2e4f64..2e4, -2e4f64..2e4, 0.0f64..8000.0, 0u8..4), 8),
    ) {
        let settings = WaypointAutopilotSettings::default();
        let xs: Vec<[f64; NUM_STATES]> = xs
            .iter()
            .map(|x| {
                let mut x = x.map(|v| v * 2.0);
                x[0] = 550.0 + 100.0 * x[0];
                x[5] *= 6.0; // psi beyond +-2 pi
                x[9] *= 1e4;
                x[10] *= 1e4;
                x[11] = 4000.0 + 2000.0 * x[11];
                if x[4] > 1.5 {
                    x[3] = 0.0; // exactly wings level now and then
                }
                x
            })
            .collect();
        let one: Vec<WaypointTarget> = targets
            .iter()
            .map(|&(e, n, h, d)| WaypointTarget { east_ft: e, north_ft: n, alt_ft: h, done: d == 0 })
            .collect();
        let xl: [Lanes<8>; NUM_STATES] = std::array::from_fn(|k| Lanes::from_fn(|i| xs[i][k]));
        let tl = WaypointTarget::<Lanes<8>>::from_runs(|i| one[i]);
        let many = settings.references(&tl, &xl, &StateTrig::new(&xl));
        for i in 0..8 {
            let want = settings.references(&one[i], &xs[i], &StateTrig::new(&xs[i]));
            let got = References::from_array(many.to_array().map(|v| v.lane(i)));
            prop_assert_eq!(got.to_array().map(key), want.to_array().map(key), "lane {}", i);
        }
    }
}

/// [`WaypointAutopilot`]'s references are the law's at its current target,
/// flying and done.
#[test]
fn the_autopilot_flies_the_law_at_its_target() {
    let waypoints = vec![Waypoint::new(-5000.0, 7500.0, 3800.0)];
    let mut ap = WaypointAutopilot::new(waypoints, WaypointAutopilotSettings::default()).unwrap();
    let x = [
        540.0, 0.05, 0.01, 0.3, 0.04, 1.0, 0.1, 0.02, -0.01, 200.0, -300.0, 3500.0, 30.0,
    ];
    let trig = StateTrig::new(&x);
    for done in [false, true] {
        let target = ap.target();
        assert_eq!(target.done, done);
        let law = ap.settings().references(&target, &x, &trig);
        assert_eq!(
            ap.references(&x).to_array().map(key),
            law.to_array().map(key)
        );
        ap.set_target(1, 10.0);
    }
}

/// [`Autopilot::references_lanes`] of waypoint autopilots in different
/// modes (one lane not needed): the waypoint law in one pass, and lane by
/// lane where one lane's settings differ; either way each needed lane has
/// the bits of its autopilot alone.
#[test]
fn autopilots_in_lanes_give_each_modes_bits() {
    let waypoints = vec![
        Waypoint::new(-5000.0, 7500.0, 3800.0),
        Waypoint::new(2000.0, 9000.0, 4200.0),
    ];
    let settings = WaypointAutopilotSettings::default();
    let mode = |k: usize, s: WaypointAutopilotSettings| {
        let mut ap = WaypointAutopilot::new(waypoints.clone(), s).unwrap();
        ap.set_target(k, 1.0);
        ap
    };
    let xs: [[f64; NUM_STATES]; 4] = std::array::from_fn(|i| {
        let f = i as f64;
        [
            540.0 + 5.0 * f,
            0.05,
            0.01,
            0.3 - 0.2 * f,
            0.04,
            1.0 + 2.0 * f,
            0.1,
            0.02,
            -0.01,
            200.0 * f,
            -300.0,
            3500.0 + 400.0 * f,
            30.0,
        ]
    });
    let xl: [Lanes<4>; NUM_STATES] = std::array::from_fn(|k| Lanes::from_fn(|i| xs[i][k]));
    let trig = StateTrig::new(&xl);
    let slower = WaypointAutopilotSettings {
        airspeed_ftps: 500.0,
        ..settings
    };
    for last in [settings, slower] {
        let aps = [
            mode(0, settings),
            mode(1, settings),
            mode(2, settings),
            mode(2, last),
        ];
        let modes = [Some(&aps[0]), None, Some(&aps[2]), Some(&aps[3])];
        let many = WaypointAutopilot::references_lanes(&modes, &xl, &trig);
        for (i, ap) in modes.iter().enumerate() {
            let Some(ap) = ap else { continue };
            let want = ap.references(&xs[i]);
            let got = many.to_array().map(|v| v.lane(i));
            assert_eq!(got.map(key), want.to_array().map(key), "lane {i}");
        }
    }
}

/// The benchmark's wrap as `rem_euclid`, the reference of
/// [`f16_control::autopilot::wrap_to_pi_of`]'s bits.
fn wrap_by_fmod(a: f64) -> f64 {
    let tau = 2.0 * std::f64::consts::PI;
    let r = a.rem_euclid(tau);
    if r > std::f64::consts::PI { r - tau } else { r }
}

/// Angles of many turns, at and next to multiples of 2 pi (where `fmod`'s
/// remainder is 0 or a few ulps), at the 64-turn boundary of the exact
/// reduction, and zeros, infinities and NaN.
fn angles() -> impl Strategy<Value = f64> {
    let tau = 2.0 * std::f64::consts::PI;
    prop_oneof![
        -1000.0f64..1000.0,
        (-130i32..130, -3i64..=3).prop_map(move |(k, ulps)| {
            let a = f64::from(k) * tau;
            f64::from_bits(a.to_bits().wrapping_add_signed(ulps))
        }),
        (-2i64..=2)
            .prop_map(move |ulps| f64::from_bits((64.0 * tau).to_bits().wrapping_add_signed(ulps))),
        prop::sample::select(vec![
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e300
        ]),
    ]
}

/// Asserts [`f16_control::autopilot::wrap_to_pi_of`] of `a`, alone and side
/// by side, has `fmod`'s bits.
fn check_wrap(a: [f64; 4]) -> Result<(), TestCaseError> {
    use f16_control::autopilot::wrap_to_pi_of;
    let many = wrap_to_pi_of(Lanes(a));
    for (i, &ai) in a.iter().enumerate() {
        let want = key(wrap_by_fmod(ai));
        prop_assert_eq!(key(wrap_to_pi_of(ai)), want, "{} alone", ai);
        prop_assert_eq!(key(many.lane(i)), want, "{} in lane {}", ai, i);
    }
    Ok(())
}

/// Angles within a turn, and at and next to `±2 pi` and `±pi`: where every
/// lane is within one turn the wrap takes a short path.
fn small_angles() -> impl Strategy<Value = f64> {
    let (tau, pi) = (2.0 * std::f64::consts::PI, std::f64::consts::PI);
    prop_oneof![
        -7.0f64..7.0,
        (
            prop::sample::select(vec![tau, -tau, pi, -pi, 0.0, -0.0]),
            -3i64..=3
        )
            .prop_map(|(a, ulps)| f64::from_bits(a.to_bits().wrapping_add_signed(ulps))),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// One angle alone and four side by side: `fmod`'s bits.
    #[test]
    fn the_heading_wrap_has_fmods_bits(a in proptest::array::uniform4(angles())) {
        check_wrap(a)?;
    }

    /// The same within one turn (the short path), and with one lane beyond.
    #[test]
    fn the_heading_wrap_within_a_turn_has_fmods_bits(
        a in proptest::array::uniform4(small_angles()),
        far in angles(),
        lane in 0usize..4,
    ) {
        check_wrap(a)?;
        let mut mixed = a;
        mixed[lane] = far;
        check_wrap(mixed)?;
    }
}
