//! A link designer's latency budget: for the paper's 448-bit control message,
//! the largest one-way latency `eps` that keeps the communicability
//! `P_comm = P_A exp(-lambda_off (tau_msg + eps))` at or above a requirement,
//! for several availabilities and data links.
//!
//! Run with `cargo run --example rcp_budget`.

use rpas_c2::rcp::{
    BitratePreset, LatencyLimit, LinkRates, Probability, message_bits_for_doubles, transaction_time,
};

fn run() -> Result<(), Box<dyn std::error::Error>> {
    #[allow(clippy::cast_precision_loss, reason = "448 is exact in f64")]
    let bits = message_bits_for_doubles(7) as f64;
    let required = Probability::new(0.9)?;
    println!(
        "largest one-way latency eps (s) with P_comm >= {required} (paper's link, lambda_on + lambda_off = 1/s)"
    );
    print!("{:>8}", "P_A");
    for preset in BitratePreset::ALL {
        print!("{:>12}", preset.name());
    }
    println!();
    for p_a in [0.90, 0.92, 0.95, 0.98, 0.99, 0.999] {
        let link = LinkRates::paper(p_a)?;
        print!("{p_a:>8.3}");
        for preset in BitratePreset::ALL {
            let tau_msg = transaction_time(bits, preset.bitrate())?;
            let cell = match link.max_latency_for(required, tau_msg) {
                None => "-".to_owned(),
                Some(LatencyLimit::Unlimited) => "unlimited".to_owned(),
                Some(LatencyLimit::AtMost(eps)) => format!("{:.3}", eps.get()),
            };
            print!("{cell:>12}");
        }
        println!();
    }
    println!("('-': unattainable even at zero latency)");
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
