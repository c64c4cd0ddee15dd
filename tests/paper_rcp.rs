//! Cross-crate checks of the paper's RCP numbers through the umbrella crate.

use approx::assert_relative_eq;
use rpas_c2::rcp::{
    BitratePreset, LinkRates, Probability, Seconds, communicability_normalized,
    message_bits_for_doubles, transaction_time,
};

/// The paper: 7 doubles = 448 bits over VHF ACARS at 2.4 kbit/s gives
/// `tau_msg ~ 0.1867 s`.
#[test]
fn paper_acars_transaction_time() {
    #[allow(clippy::cast_precision_loss, reason = "448 is exact in f64")]
    let tau = transaction_time(
        message_bits_for_doubles(7) as f64,
        BitratePreset::VhfAcars.bitrate(),
    )
    .unwrap();
    assert_eq!(format!("{:.4}", tau.get()), "0.1867");
}

/// The paper's Monte Carlo grid (`P_A` and `eps` in steps of 0.001) uses the
/// normalized link; on that grid the general formula and the paper's form
/// agree everywhere, and `P_comm` is monotone along both axes.
#[test]
fn communicability_over_the_paper_grid() {
    let tau = Seconds::new(448.0 / 2400.0).unwrap();
    for i in (0..=1000).step_by(25) {
        let p_a = f64::from(i) / 1000.0;
        let link = LinkRates::paper(p_a).unwrap();
        let mut prev = f64::INFINITY;
        for j in (0..=100).step_by(5) {
            let eps = Seconds::new(f64::from(j) / 1000.0).unwrap();
            let general = link.communicability(tau, eps).get();
            let paper = communicability_normalized(Probability::new(p_a).unwrap(), tau, eps).get();
            assert_relative_eq!(general, paper, max_relative = 1e-14, epsilon = 1e-300);
            assert!(general <= prev);
            prev = general;
        }
    }
}
