//! Statistical cross-checks of the sampled links against the closed forms of
//! `rcp-metrics`, with fixed seeds.
//!
//! Each tolerance is `Z` standard errors from the central limit theorem:
//! `Z = 4` (two-sided false-alarm probability 6e-5 had the seed been free).
//! For a Bernoulli fraction of `n` independent trials the standard error is
//! `sqrt(p (1 - p) / n)`; for the time average of a stationary two-state
//! CTMC over `T` seconds it is `sqrt(2 P_A (1 - P_A) / (nu T))`, from the
//! autocovariance `P_A (1 - P_A) e^{-nu |s|}` with `nu = lambda_on + lambda_off`.

use commlink::{LinkModel, MarkovLink, StartState, Substream, sample_rng, substream_rng};
use rcp_metrics::{LinkRates, Seconds};

const Z: f64 = 4.0;

fn bernoulli_tol(p: f64, n: usize) -> f64 {
    Z * (p * (1.0 - p) / n as f64).sqrt()
}

#[test]
fn long_trace_availability_matches_steady_state() {
    for (seed, rates) in [
        (1_u64, LinkRates::paper(0.9).unwrap()),
        (2, LinkRates::new(0.5, 0.05).unwrap()),
    ] {
        let link = MarkovLink::new(rates, StartState::Stationary);
        let horizon_s = 2.0e5;
        let trace = link.trace_for_sample(seed, 0, horizon_s).unwrap();
        let p_a = rates.availability().get();
        let nu = rates.cycle_rate();
        let tol = Z * (2.0 * p_a * (1.0 - p_a) / (nu * horizon_s)).sqrt();
        let got = trace.on_fraction();
        assert!((got - p_a).abs() < tol, "P_A {p_a}: got {got}, tol {tol}");
    }
}

#[test]
fn transient_availability_matches_p_a_of_t() {
    let rates = LinkRates::paper(0.7).unwrap();
    let link = MarkovLink::new(rates, StartState::On);
    let t = 1.0;
    let n = 20_000;
    let mut rng = sample_rng(3, 0);
    let on = (0..n)
        .filter(|_| link.sample_trace(t, &mut rng).unwrap().is_on(t))
        .count();
    let expected = rates.availability_at(Seconds::new(t).unwrap()).get();
    let got = on as f64 / n as f64;
    let tol = bernoulli_tol(expected, n);
    assert!((got - expected).abs() < tol, "got {got}, P_A(t) {expected}");
}

#[test]
fn on_starts_stay_on_with_probability_p_c() {
    let rates = LinkRates::paper(0.95).unwrap();
    let link = MarkovLink::new(rates, StartState::On);
    let tau = 2.0;
    let n = 20_000;
    let mut rng = sample_rng(4, 0);
    let stayed = (0..n)
        .filter(|_| {
            link.sample_trace(tau, &mut rng)
                .unwrap()
                .next_switch_after(0.0)
                .is_none()
        })
        .count();
    let expected = rates.continuity(Seconds::new(tau).unwrap()).get();
    let got = stayed as f64 / n as f64;
    assert!(
        (got - expected).abs() < bernoulli_tol(expected, n),
        "got {got}, P_C {expected}"
    );
}

#[test]
fn random_start_times_get_through_with_probability_p_comm() {
    let rates = LinkRates::paper(0.8).unwrap();
    let tau_msg = Seconds::new(448.0 / 2400.0).unwrap();
    let eps = Seconds::new(0.5).unwrap();
    let c = tau_msg.get() + eps.get();
    let expected = rates.communicability(tau_msg, eps).get();
    let n = 20_000;

    // (a) Independent stationary traces: on at 0 and on throughout [0, c].
    let link = MarkovLink::new(rates, StartState::Stationary);
    let mut rng = sample_rng(5, 0);
    let ok = (0..n)
        .filter(|_| {
            link.sample_trace(c, &mut rng)
                .unwrap()
                .is_on_throughout(0.0, c)
        })
        .count();
    let got = ok as f64 / n as f64;
    let tol = bernoulli_tol(expected, n);
    assert!(
        (got - expected).abs() < tol,
        "(a) got {got}, P_comm {expected}"
    );

    // (b) One long trace, uniform random send times in windows 20 s apart
    // (correlation between trials at most e^{-20 nu}, negligible).
    let spacing = 20.0;
    let trace = link.trace_for_sample(5, 1, spacing * n as f64 + c).unwrap();
    let mut times = substream_rng(5, 1, Substream::custom(4).unwrap());
    let mut cursor = trace.cursor();
    let ok = (0..n)
        .filter(|&k| {
            let t = spacing * (k as f64 + rand::RngExt::random::<f64>(&mut times) * 0.5);
            cursor.is_on_throughout(t, t + c)
        })
        .count();
    let got = ok as f64 / n as f64;
    assert!(
        (got - expected).abs() < tol,
        "(b) got {got}, P_comm {expected}"
    );
}
