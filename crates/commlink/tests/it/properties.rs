//! Property tests: invariants of sampled traces and cursor queries.

use commlink::{LinkModel, MarkovLink, StartState, sample_rng};
use proptest::prelude::*;
use rcp_metrics::LinkRates;

fn start_state() -> impl Strategy<Value = StartState> {
    prop_oneof![
        Just(StartState::On),
        Just(StartState::Off),
        Just(StartState::Stationary)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Traces are sorted, alternate states and cover `[0, horizon]`.
    #[test]
    fn traces_are_sorted_alternating_and_cover_the_horizon(
        p_a in 0.0..=1.0_f64,
        cycle in 0.01..20.0_f64,
        horizon in 0.0..300.0_f64,
        start in start_state(),
        seed in any::<u64>(),
        index in any::<u64>(),
    ) {
        let rates = LinkRates::from_availability(p_a, cycle).unwrap();
        let link = MarkovLink::new(rates, start);
        let trace = link.trace_for_sample(seed, index, horizon).unwrap();
        let s = trace.switches_s();
        prop_assert!(s.windows(2).all(|w| w[0] < w[1]));
        prop_assert!(s.iter().all(|&t| t > 0.0 && t <= horizon));
        let ivs: Vec<_> = trace.intervals().collect();
        prop_assert!(!ivs.is_empty());
        // Exact comparisons (bit patterns): the interval ends are the stored
        // switching times themselves, with no arithmetic in between.
        prop_assert_eq!(ivs[0].0.to_bits(), 0.0_f64.to_bits());
        prop_assert_eq!(ivs[ivs.len() - 1].1.to_bits(), horizon.to_bits());
        for w in ivs.windows(2) {
            prop_assert_eq!(w[0].1.to_bits(), w[1].0.to_bits());
            prop_assert_ne!(w[0].2, w[1].2);
        }
        prop_assert_eq!(ivs[0].2, trace.initial_on());
        match start {
            StartState::On => prop_assert!(trace.initial_on()),
            StartState::Off => prop_assert!(!trace.initial_on()),
            StartState::Stationary => {}
        }
        let on = trace.on_time_s();
        prop_assert!((0.0..=horizon * (1.0 + 1e-12)).contains(&on));
    }

    /// A cursor fed increasing times agrees with the binary search, and so
    /// does `next_switch_after`.
    #[test]
    fn cursor_agrees_with_binary_search(
        p_a in 0.05..0.95_f64,
        seed in any::<u64>(),
        mut times in proptest::collection::vec(-1.0..160.0_f64, 1..200),
    ) {
        let trace = MarkovLink::paper(p_a).unwrap()
            .sample_trace(150.0, &mut sample_rng(seed, 0)).unwrap();
        times.sort_by(f64::total_cmp);
        let mut c = trace.cursor();
        for &t in &times {
            prop_assert_eq!(c.is_on(t), trace.is_on(t));
            prop_assert_eq!(c.next_switch_after(t), trace.next_switch_after(t));
            if let Some(s) = trace.next_switch_after(t) {
                prop_assert!(s > t);
                prop_assert_ne!(trace.is_on(s), trace.is_on(t.max(0.0)));
            }
        }
        // Random (unsorted) order through the same cursor stays correct.
        for &t in times.iter().rev() {
            prop_assert_eq!(c.is_on(t), trace.is_on(t));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// A delay line returns the pushed value at exact delays: pushed at
    /// `t_k`, read `d` later with `d` up to `max_delay_s`, for both
    /// interpolations and any (increasing, irregular) push times.
    #[test]
    fn delay_line_returns_pushed_values_at_exact_delays(
        t0 in -100.0..100.0_f64,
        steps in proptest::collection::vec(0.01..0.05_f64, 2..300),
        max_delay in 0.0..0.5_f64,
        linear in any::<bool>(),
        frac in 0.0..=1.0_f64,
    ) {
        use commlink::{DelayLine, DelayLineSettings, Interpolation};
        let settings = DelayLineSettings {
            max_delay_s: max_delay,
            min_push_interval_s: 0.01,
            interpolation: if linear { Interpolation::Linear } else { Interpolation::ZeroOrderHold },
        };
        let mut line = DelayLine::<2>::new(settings, [0.0, 0.0]).unwrap();
        let mut t = t0;
        let mut pushed = Vec::new();
        for (k, dt) in steps.iter().enumerate() {
            t += dt;
            let v = [k as f64, -(k as f64)];
            line.push(t, v).unwrap();
            pushed.push((t, v));
            // Every earlier sample within max_delay of now reads back exactly.
            let d = frac * max_delay;
            let now = t;
            // The last sample at or before now - d is what ZOH must return.
            if let Some(&(tk, vk)) = pushed.iter().rev().find(|(tk, _)| *tk <= now - d) {
                let exact = line.delayed(tk + d, d).unwrap();
                // Exact (bit patterns): the read snaps onto the pushed time
                // despite rounding in (tk + d) - d, then returns the sample.
                prop_assert_eq!(exact.map(f64::to_bits), vk.map(f64::to_bits));
            }
        }
    }
}
