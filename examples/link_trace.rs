//! One sampled C2 link trace as the paper's simulation uses it: a link with
//! `P_A = 0.95` (`lambda_on + lambda_off = 1/s`) over a 150 s flight, its
//! on-fraction against `P_A`, the on/off mask on a 1 s grid (the paper's
//! square wave), and a command delayed by `2 eps` and masked by `X(t)`:
//! `u(t) = X(t) u(t - 2 eps)`.
//!
//! Run with `cargo run --example link_trace`.

use rpas_c2::link::{DelayLine, DelayLineSettings, LinkModel, MarkovLink};

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let (master_seed, sample_index, horizon_s) = (2024, 0, 150.0);
    let link = MarkovLink::paper(0.95)?;
    let trace = link.trace_for_sample(master_seed, sample_index, horizon_s)?;
    println!(
        "P_A = {}, sample {sample_index}: {} switches, on-fraction {:.4}",
        link.availability(),
        trace.switches_s().len(),
        trace.on_fraction()
    );
    for (start, end, _) in trace.intervals().filter(|iv| !iv.2) {
        println!(
            "  outage {start:8.3} s .. {end:8.3} s ({:.3} s)",
            end - start
        );
    }
    let mask: String = trace
        .mask(1.0)?
        .iter()
        .map(|&on| if on { '#' } else { '_' })
        .collect();
    println!("X(t) on a 1 s grid:\n  {mask}");

    // A ramp command through the delay line, eps = 0.05 s each way.
    let (eps_s, dt_s) = (0.05, 0.01);
    let settings = DelayLineSettings {
        max_delay_s: 2.0 * eps_s,
        min_push_interval_s: dt_s,
        ..DelayLineSettings::default()
    };
    let mut line = DelayLine::<1>::new(settings, [0.0])?;
    let mut cursor = trace.cursor();
    let mut applied_s = 0.0;
    for k in 0..=15_000_u32 {
        let t = f64::from(k) * dt_s;
        line.push(t, [t])?;
        let [u] = line.delayed(t, 2.0 * eps_s)?;
        if cursor.is_on(t) {
            applied_s += dt_s;
            debug_assert!((u - (t - 2.0 * eps_s).max(0.0)).abs() < 1e-9);
        }
    }
    println!("commands applied for {applied_s:.2} s of {horizon_s} s");
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
