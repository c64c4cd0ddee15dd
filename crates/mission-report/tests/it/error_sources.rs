//! Regression tests of issue 22, part 3: the report's errors that translate
//! another error keep it as their source (`std::error::Error::source` returns it,
//! and it downcasts to its type), with the same message as before.

use std::error::Error as _;

use mission_report::{ReportError, fly_tracks};
use mission_sim::{Mission, SimError};
use mission_sweep::SimRunnerFactory;

/// A factory whose runner cannot be built (`min_altitude_rate_hz = 0`).
fn unbuildable() -> SimRunnerFactory {
    SimRunnerFactory {
        min_altitude_rate_hz: 0.0,
        ..SimRunnerFactory::new(Mission::paper_s2())
    }
}

#[test]
fn a_report_error_keeps_its_cause_as_its_source_and_its_text() {
    let err = fly_tracks(&unbuildable(), &[(1.0, 0.0)], 0).unwrap_err();
    assert!(matches!(err, ReportError::Fly { .. }), "{err}");
    let sim = err
        .source()
        .and_then(|s| s.downcast_ref::<SimError>())
        .expect("a SimError source");
    assert!(matches!(sim, SimError::Setting { .. }), "{sim}");
    // The program prints the chain: the same text as before.
    let mut chain = err.to_string();
    let mut cause = err.source();
    while let Some(c) = cause {
        chain.push_str(&format!(": {c}"));
        cause = c.source();
    }
    assert_eq!(
        chain,
        "flying an example trajectory: `min_altitude_rate_hz` must be in (0, 1000] Hz, got 0"
    );
}
