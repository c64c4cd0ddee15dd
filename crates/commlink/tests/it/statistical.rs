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

#[test]
fn gilbert_elliott_mapping_keeps_the_ctmc_loss_rate() {
    use commlink::{GeParams, GilbertElliott};
    let rates = LinkRates::new(0.6, 0.15).unwrap(); // P_A = 0.8
    let dt = 0.1;
    let ge = GilbertElliott::from_ctmc(rates, dt, StartState::Stationary).unwrap();
    let unavailability = 1.0 - rates.availability().get();
    let p: GeParams = ge.params();
    approx::assert_relative_eq!(
        ge.params().loss_rate().get(),
        unavailability,
        max_relative = 1e-12
    );

    // Empirical loss rate of the GE chain over n packets. The packet states
    // are a Markov chain with second eigenvalue rho = 1 - p - r = e^{-nu dt};
    // the variance of the loss fraction is pi_B pi_G (1 + rho) / (1 - rho) / n.
    let n = 200_000;
    let mut out = Vec::new();
    ge.sample_deliveries_into(n, &mut sample_rng(6, 0), &mut out);
    let lost = out.iter().filter(|d| !**d).count() as f64 / n as f64;
    let rho = 1.0 - p.p.get() - p.r.get();
    let tol =
        Z * (unavailability * (1.0 - unavailability) * (1.0 + rho) / (1.0 - rho) / n as f64).sqrt();
    assert!(
        (lost - unavailability).abs() < tol,
        "GE loss {lost}, tol {tol}"
    );

    // The CTMC it was mapped from, observed at the same send instants, loses
    // the same fraction (same variance formula: it is the same chain).
    let trace = MarkovLink::new(rates, StartState::Stationary)
        .trace_for_sample(6, 1, dt * n as f64)
        .unwrap();
    let mask = trace.mask(dt).unwrap();
    let ctmc_lost = mask.iter().filter(|on| !**on).count() as f64 / mask.len() as f64;
    assert!(
        (ctmc_lost - unavailability).abs() < tol,
        "CTMC loss {ctmc_lost}"
    );
}

#[test]
fn semi_markov_availability_and_stationary_start() {
    use commlink::{DwellLaw, SemiMarkovLink};
    // Heavy-tailed Weibull outages (k = 0.6, mean 2 Gamma(1 + 1/0.6) s) and
    // log-normal on periods (mean 20 s, cv 1).
    let link = SemiMarkovLink::new(
        DwellLaw::log_normal_from_mean(20.0, 1.0).unwrap(),
        DwellLaw::weibull(0.6, 2.0).unwrap(),
    )
    .with_start(StartState::Stationary);
    let p_a = link.availability().get();

    // A stationary start is on with probability P_A at any fixed time if the
    // first dwell has the residual-life law; a full first dwell would bias
    // P(on at t) for small t. Independent traces: Bernoulli tolerance.
    let n = 20_000;
    let mut rng = sample_rng(7, 0);
    let (mut on0, mut on1) = (0, 0);
    for _ in 0..n {
        let t = link.sample_trace(1.0, &mut rng).unwrap();
        on0 += usize::from(t.is_on(0.0));
        on1 += usize::from(t.is_on(1.0));
    }
    let tol = bernoulli_tol(p_a, n);
    for (name, k) in [("t = 0", on0), ("t = 1 s", on1)] {
        let got = k as f64 / n as f64;
        assert!((got - p_a).abs() < tol, "{name}: {got} vs P_A {p_a}");
    }

    // Long-run time average over a batch of independent 2000 s traces. The
    // tolerance uses the spread of the batch means (CLT over 200 batches).
    let batches = 200;
    let fr: Vec<f64> = (0..batches)
        .map(|_| link.sample_trace(2_000.0, &mut rng).unwrap().on_fraction())
        .collect();
    let mean = fr.iter().sum::<f64>() / f64::from(batches);
    let sd = (fr.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / f64::from(batches - 1)).sqrt();
    let tol = Z * sd / f64::from(batches).sqrt();
    assert!(
        (mean - p_a).abs() < tol,
        "time average {mean} vs P_A {p_a}, tol {tol}"
    );
}

#[test]
fn channel_whole_message_rule_delivers_with_probability_p_comm() {
    use commlink::{ChannelSettings, DeliveryRule, LatencyModel, PacketChannel, SendOutcome};
    let rates = LinkRates::paper(0.85).unwrap();
    let tau_msg = 448.0 / 2400.0;
    let eps = 0.3;
    let expected = rates
        .communicability(Seconds::new(tau_msg).unwrap(), Seconds::new(eps).unwrap())
        .get();
    let n = 20_000;
    // Sends 20 s apart on a stationary trace: nearly independent trials.
    let spacing = 20.0;
    let trace = MarkovLink::new(rates, StartState::Stationary)
        .trace_for_sample(8, 0, spacing * n as f64 + 1.0)
        .unwrap();
    let settings = ChannelSettings {
        latency: LatencyModel::constant(eps).unwrap(),
        tau_msg_s: tau_msg,
        delivery: DeliveryRule::OnForWholeMessage,
        ..ChannelSettings::default()
    };
    let mut ch = PacketChannel::<1>::new(settings).unwrap();
    let mut cursor = trace.cursor();
    let mut rng = substream_rng(8, 0, Substream::UPLINK);
    let mut ok = 0_u32;
    for k in 0..n {
        let t = spacing * k as f64 + 3.7;
        if let SendOutcome::Scheduled { .. } = ch.send(t, [0.0], &mut cursor, &mut rng).unwrap() {
            ok += 1;
        }
        ch.poll(t + 1.0);
    }
    let got = f64::from(ok) / n as f64;
    assert!(
        (got - expected).abs() < bernoulli_tol(expected, n),
        "got {got}, P_comm {expected}"
    );
    assert_eq!(ch.stats().delivered, u64::from(ok));
}
