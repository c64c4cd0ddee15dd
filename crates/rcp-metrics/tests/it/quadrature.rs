//! The closed-form communicability equals the paper's ratio of integrals
//! evaluated by numerical quadrature:
//!
//! `P_comm = P_A * [int_c^inf (tau - c) f(tau) dtau] / [int_0^inf tau f(tau) dtau]`,
//! `c = tau_msg + eps`, with `f` the density of the on durations.

use approx::assert_relative_eq;
use rcp_metrics::{LinkRates, Probability, Seconds, communicability_normalized};

/// Composite Simpson rule of `g` over `[a, b]` with `n` (even) intervals.
fn simpson(g: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    assert!(n.is_multiple_of(2));
    #[allow(clippy::cast_precision_loss, reason = "n is small")]
    let h = (b - a) / n as f64;
    let mut sum = g(a) + g(b);
    for i in 1..n {
        #[allow(clippy::cast_precision_loss, reason = "i is small")]
        let x = a + h * i as f64;
        sum += if i % 2 == 1 { 4.0 } else { 2.0 } * g(x);
    }
    sum * h / 3.0
}

/// The paper's ratio for an exponential density of rate `mu` (1/s),
/// integrated over 60 mean lengths (the tail beyond is below e^-60).
fn ratio_of_integrals(mu: f64, c: f64) -> f64 {
    let f = |t: f64| mu * (-mu * t).exp();
    let span = 60.0 / mu;
    let num = simpson(|t| (t - c) * f(t), c, c + span, 200_000);
    let den = simpson(|t| t * f(t), 0.0, span, 200_000);
    num / den
}

#[test]
fn normalized_closed_form_equals_the_ratio_of_integrals() {
    // f(tau) = (1 - P_A) exp(-(1 - P_A) tau), the paper's density.
    for &p_a in &[0.0, 0.3, 0.5, 0.9, 0.95, 0.99] {
        for &(tau_msg, eps) in &[(0.0, 0.0), (448.0 / 2400.0, 0.05), (0.5, 1.0), (2.0, 3.0)] {
            let quad = p_a * ratio_of_integrals(1.0 - p_a, tau_msg + eps);
            let closed = communicability_normalized(
                Probability::new(p_a).unwrap(),
                Seconds::new(tau_msg).unwrap(),
                Seconds::new(eps).unwrap(),
            )
            .get();
            assert_relative_eq!(closed, quad, max_relative = 1e-9, epsilon = 1e-12);
        }
    }
}

#[test]
fn general_closed_form_equals_the_ratio_with_the_on_duration_density() {
    // f(tau) = lambda_off exp(-lambda_off tau): on durations T_on ~ Exp(lambda_off).
    for &(lambda_on, lambda_off) in &[(0.2, 0.01), (5.0, 0.5), (1.0, 3.0), (100.0, 1.0)] {
        let link = LinkRates::new(lambda_on, lambda_off).unwrap();
        for &(tau_msg, eps) in &[(0.18667, 0.05), (1.0, 0.3)] {
            let quad = link.availability().get() * ratio_of_integrals(lambda_off, tau_msg + eps);
            let closed = link
                .communicability(Seconds::new(tau_msg).unwrap(), Seconds::new(eps).unwrap())
                .get();
            assert_relative_eq!(closed, quad, max_relative = 1e-9);
        }
    }
}

#[test]
fn transient_availability_solves_its_differential_equation() {
    // dP_A/dt = lambda_on - (lambda_on + lambda_off) P_A, checked by a central
    // difference of the closed form, and P_A(0) = 1.
    let link = LinkRates::new(0.7, 0.4).unwrap();
    let p = |t: f64| link.availability_at(Seconds::new(t).unwrap()).get();
    for &t in &[0.1, 0.5, 1.0, 3.0] {
        let h = 1e-5;
        let dp = (p(t + h) - p(t - h)) / (2.0 * h);
        let rhs = link.lambda_on() - link.cycle_rate() * p(t);
        assert_relative_eq!(dp, rhs, max_relative = 1e-7);
    }
    assert_relative_eq!(p(0.0), 1.0);
}
