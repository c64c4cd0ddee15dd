//! The delay margins of the benchmark's inner loop at its design point,
//! checked in the time domain: the linear closed loop with a pure delay
//! just below the margin decays, just above it grows.

use f16_control::margins::{
    FeedbackLoop, MarginSettings, inner_loop_margins, inner_loops, simulate_delayed,
};
use f16_control::{DesignSettings, LqrGains, design};
use f16_dynamics::idx;

/// Growth of `|x|` of the delayed closed loop over its last fifth against
/// its second fifth, from a unit initial state, over 40 periods of the
/// critical crossing.
fn growth(lp: &FeedbackLoop, tau_s: f64, omega_rad_s: f64) -> f64 {
    let x0 = vec![1.0; lp.states()];
    let t_end = 40.0 * 2.0 * std::f64::consts::PI / omega_rad_s;
    let x = simulate_delayed(lp, tau_s, &x0, t_end, 100).unwrap();
    let n = x.len();
    let late = x[n * 4 / 5..].iter().copied().fold(0.0, f64::max);
    let early = x[n / 5..n * 2 / 5].iter().copied().fold(0.0, f64::max);
    late / early
}

#[test]
fn the_flown_gains_have_the_delay_margins_the_linear_closed_loop_shows() {
    let d = design(&DesignSettings::default()).unwrap();
    let alpha = d.equilibrium.x[idx::ALPHA];
    let gains = LqrGains::aerobench();
    let m = inner_loop_margins(&d.linear, alpha, &gains, &MarginSettings::default()).unwrap();
    for (name, lm) in m.named() {
        println!(
            "{name}: delay margin {:?} s at {:?} rad/s, phase margin {:?} deg, gain margin {:?} dB",
            lm.delay_margin_s, lm.crossover_rad_s, lm.phase_margin_deg, lm.gain_margin_db
        );
        // Full-state LQR loops: at least 60 deg of phase margin.
        assert!(lm.phase_margin_deg.unwrap() > 60.0 - 1e-6, "{name}");
    }
    let (long, lat) = inner_loops(&d.linear, alpha, &gains).unwrap();
    let cases = [
        ("elevator", long.clone(), &m.elevator),
        ("aileron", lat.broken_at(0).unwrap(), &m.aileron),
        ("rudder", lat.broken_at(1).unwrap(), &m.rudder),
        ("lateral", lat, &m.lateral),
    ];
    for (name, lp, lm) in cases {
        let (tau, w) = (lm.delay_margin_s.unwrap(), lm.crossover_rad_s.unwrap());
        let below = growth(&lp, 0.9 * tau, w);
        let above = growth(&lp, 1.1 * tau, w);
        println!("{name}: growth at 0.9 tau* {below:.3e}, at 1.1 tau* {above:.3e}");
        assert!(below < 1.0, "{name} grows below its margin: {below}");
        assert!(above > 1.0, "{name} decays above its margin: {above}");
    }
    // Every input delayed together: the smaller of the two blocks'.
    let all = m.all.delay_margin_s.unwrap();
    let smallest = m
        .elevator
        .delay_margin_s
        .unwrap()
        .min(m.lateral.delay_margin_s.unwrap());
    assert!((all - smallest).abs() < 1e-15);
}
