//! Property tests of the closed-form metrics and their invariants.

use approx::assert_relative_eq;
use proptest::prelude::*;
use rcp_metrics::{
    LatencyLimit, LinkFamily, LinkRates, Probability, Seconds, communicability_normalized,
};

fn secs(v: f64) -> Seconds {
    Seconds::new(v).expect("test durations are valid")
}

/// A link with rates spanning several decades, at least one positive.
fn any_link() -> impl Strategy<Value = LinkRates> {
    (1e-4_f64..1e2, 0.0_f64..1.0).prop_map(|(nu, p_a)| {
        LinkRates::from_availability(p_a, nu).expect("strategy gives valid rates")
    })
}

proptest! {
    #[test]
    fn communicability_is_bounded_by_availability(
        link in any_link(), tau in 0.0_f64..10.0, eps in 0.0_f64..10.0,
    ) {
        let p_comm = link.communicability(secs(tau), secs(eps)).get();
        let p_a = link.availability().get();
        prop_assert!(0.0 <= p_comm);
        prop_assert!(p_comm <= p_a);
        prop_assert!(p_a <= 1.0);
    }

    #[test]
    fn communicability_does_not_increase_with_latency_or_message_time(
        link in any_link(), tau in 0.0_f64..5.0, eps in 0.0_f64..5.0,
        d in 0.0_f64..5.0,
    ) {
        let base = link.communicability(secs(tau), secs(eps)).get();
        prop_assert!(link.communicability(secs(tau), secs(eps + d)).get() <= base);
        prop_assert!(link.communicability(secs(tau + d), secs(eps)).get() <= base);
    }

    #[test]
    #[allow(clippy::float_cmp, reason = "P_C(0) = exp(0) is exactly 1")]
    fn continuity_starts_at_one_and_decays(link in any_link(), tau in 0.0_f64..10.0, d in 0.0_f64..10.0) {
        prop_assert_eq!(link.continuity(Seconds::ZERO).get(), 1.0);
        prop_assert!(link.continuity(secs(tau + d)).get() <= link.continuity(secs(tau)).get());
    }

    #[test]
    #[allow(clippy::float_cmp, reason = "P_A(0) is computed as 1 - x * 0, exactly 1")]
    fn transient_availability_starts_on_and_relaxes_to_the_steady_state(
        link in any_link(), t in 0.0_f64..100.0,
    ) {
        prop_assert_eq!(link.availability_at(Seconds::ZERO).get(), 1.0);
        let p_ss = link.availability().get();
        let p_t = link.availability_at(secs(t)).get();
        prop_assert!(p_t <= 1.0 && p_t >= p_ss - 1e-15);
        // After 40 time constants the transient term is below e^-40 ~ 4e-18.
        let late = link.availability_at(secs(40.0 / link.cycle_rate())).get();
        prop_assert!((late - p_ss).abs() <= 1e-15);
    }

    #[test]
    fn normalized_form_agrees_with_the_rates_when_cycle_rate_is_one(
        p_a in 0.0_f64..=1.0, tau in 0.0_f64..5.0, eps in 0.0_f64..5.0,
    ) {
        let link = LinkRates::from_availability(p_a, 1.0).unwrap();
        let general = link.communicability(secs(tau), secs(eps)).get();
        let paper = communicability_normalized(Probability::new(p_a).unwrap(), secs(tau), secs(eps)).get();
        assert_relative_eq!(general, paper, max_relative = 1e-14, epsilon = 1e-300);
        // lambda_on * exp(-lambda_off (tau + eps)), the paper's last form.
        let by_rates = link.lambda_on() * (-link.lambda_off() * (tau + eps)).exp();
        assert_relative_eq!(general, by_rates, max_relative = 1e-14, epsilon = 1e-300);
    }

    #[test]
    fn max_latency_round_trips(
        nu in 1e-3_f64..5.0, p_a in 0.01_f64..0.999_999, tau in 0.0_f64..2.0, eps in 0.0_f64..2.0,
    ) {
        // lambda_off (tau + eps) <= 20, so P_comm >= 0.01 e^-20 ~ 2e-11.
        let link = LinkRates::from_availability(p_a, nu).unwrap();
        let req = link.communicability(secs(tau), secs(eps));
        match link.max_latency_for(req, secs(tau)) {
            Some(LatencyLimit::AtMost(e)) => {
                assert_relative_eq!(e.get(), eps, max_relative = 1e-8, epsilon = 1e-9);
                prop_assert!(link.communicability(secs(tau), e).get() >= req.get() * (1.0 - 1e-12));
            }
            other => prop_assert!(false, "expected a finite limit, got {:?}", other),
        }
    }

    #[test]
    fn max_latency_is_none_exactly_when_unattainable(
        link in any_link(), tau in 0.0_f64..2.0, req in 0.0_f64..=1.0,
    ) {
        let req = Probability::new(req).unwrap();
        let at_zero = link.communicability(secs(tau), Seconds::ZERO).get();
        let limit = link.max_latency_for(req, secs(tau));
        if at_zero < req.get() * (1.0 - 1e-12) {
            prop_assert!(limit.is_none());
        } else if at_zero > req.get() * (1.0 + 1e-12) {
            prop_assert!(limit.is_some());
        }
    }

    #[test]
    fn min_availability_round_trips(
        p_a in 0.01_f64..1.0, tau in 0.0_f64..2.0, eps in 0.0_f64..2.0,
        outage in 0.01_f64..10.0, use_outage in any::<bool>(),
    ) {
        let family = if use_outage {
            LinkFamily::mean_outage(outage).unwrap()
        } else {
            LinkFamily::paper()
        };
        let req = family.with_availability(p_a).unwrap().communicability(secs(tau), secs(eps));
        prop_assume!(req.get() > 1e-9);
        let found = family.min_availability_for(req, secs(tau), secs(eps)).get();
        assert_relative_eq!(found, p_a, max_relative = 1e-9);
    }

    #[test]
    fn probabilities_outside_the_unit_interval_are_rejected(v in prop_oneof![
        -1e9_f64..-1e-12, 1.0 + 1e-12..1e9, Just(f64::NAN), Just(f64::INFINITY),
    ]) {
        let e = Probability::new_named("availability", v).unwrap_err();
        prop_assert!(e.to_string().contains("`availability`"));
        prop_assert!(e.to_string().contains("[0, 1]"));
    }
}
