//! Reproducibility: a trace depends on `(master_seed, sample_index)` only.

use commlink::{LinkModel, LinkTrace, MarkovLink, StartState};
use rcp_metrics::LinkRates;

fn link() -> MarkovLink {
    MarkovLink::new(LinkRates::paper(0.9).unwrap(), StartState::Stationary)
}

fn bits(t: &LinkTrace) -> (bool, Vec<u64>) {
    (
        t.initial_on(),
        t.switches_s().iter().map(|s| s.to_bits()).collect(),
    )
}

#[test]
fn same_seed_and_index_give_the_same_trace() {
    let a = link().trace_for_sample(42, 7, 150.0).unwrap();
    let b = link().trace_for_sample(42, 7, 150.0).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert!(!a.switches_s().is_empty());
    let c = link().trace_for_sample(42, 8, 150.0).unwrap();
    let d = link().trace_for_sample(43, 7, 150.0).unwrap();
    assert_ne!(bits(&a), bits(&c));
    assert_ne!(bits(&a), bits(&d));
}

#[test]
fn order_and_thread_do_not_matter() {
    let n = 32_u64;
    let forward: Vec<_> = (0..n)
        .map(|i| bits(&link().trace_for_sample(9, i, 150.0).unwrap()))
        .collect();
    let mut backward: Vec<_> = (0..n)
        .rev()
        .map(|i| bits(&link().trace_for_sample(9, i, 150.0).unwrap()))
        .collect();
    backward.reverse();
    assert_eq!(forward, backward);

    // Four threads, interleaved indices.
    let threaded: Vec<(u64, (bool, Vec<u64>))> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..4_u64)
            .map(|w| {
                s.spawn(move || {
                    (w..n)
                        .step_by(4)
                        .map(|i| (i, bits(&link().trace_for_sample(9, i, 150.0).unwrap())))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    for (i, b) in threaded {
        assert_eq!(b, forward[usize::try_from(i).unwrap()], "sample {i}");
    }
}

#[test]
fn a_longer_horizon_extends_the_same_trace() {
    // The horizon only cuts the stream of dwell times: the switches of a
    // 100 s trace are the first switches of a 150 s trace of the same sample.
    let short = link().trace_for_sample(5, 3, 100.0).unwrap();
    let long = link().trace_for_sample(5, 3, 150.0).unwrap();
    assert_eq!(short.initial_on(), long.initial_on());
    assert_eq!(
        short.switches_s(),
        &long.switches_s()[..short.switches_s().len()]
    );
}

/// Pins the stream: the first switches of one sample. A change here changes
/// every Monte Carlo result of the project and is a breaking change (of the
/// seeding scheme in `seed.rs` or of the samplers in `sampling.rs`). The
/// tolerance allows for last-bit differences of the platform's `ln`.
#[test]
fn golden_first_switches() {
    let link = MarkovLink::paper(0.9).unwrap();
    let trace = link.trace_for_sample(2024, 0, 150.0).unwrap();
    let got: Vec<f64> = trace.switches_s().iter().take(4).copied().collect();
    let golden: [f64; 4] = [
        1.827_446_320_600_949_2,
        6.320_862_032_920_733,
        17.895_464_492_472_41,
        20.544_870_006_972_832,
    ];
    assert_eq!(got.len(), golden.len());
    for (g, e) in got.iter().zip(golden) {
        approx::assert_relative_eq!(*g, e, max_relative = 1e-12);
    }
}
