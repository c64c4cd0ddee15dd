//! Regression tests of issue 22, part 3: errors that translate another
//! error keep it as their source (`std::error::Error::source` returns it,
//! and it downcasts to its type), with the same message as before.

use std::error::Error as _;

use mission_sim::{Mission, SimError};
use mission_sweep::SimRunnerFactory;
use mission_sweep::flight::{FlightError, FlightRequest, fly};
use mission_sweep::options::SimOptions;

/// A factory whose runner cannot be built (`min_altitude_rate_hz = 0`).
fn unbuildable() -> SimRunnerFactory {
    SimRunnerFactory {
        min_altitude_rate_hz: 0.0,
        ..SimRunnerFactory::new(Mission::paper_s2())
    }
}

#[test]
fn a_flight_error_keeps_the_simulators_error_as_its_source() {
    let request = FlightRequest::new(unbuildable(), 1.0, 0.0, 0, 0).unwrap();
    let err = fly(&request, None).unwrap_err();
    assert!(matches!(err, FlightError::Runner { .. }), "{err}");
    let source = err.source().expect("a source");
    let sim = source.downcast_ref::<SimError>().expect("a SimError");
    assert!(
        matches!(
            sim,
            SimError::Setting {
                field: "min_altitude_rate_hz",
                ..
            }
        ),
        "{sim}"
    );
    // The message is the simulator's, as before.
    assert_eq!(
        err.to_string(),
        "`min_altitude_rate_hz` must be in (0, 1000] Hz, got 0"
    );
}

#[test]
fn an_option_error_keeps_the_simulators_error_as_its_source() {
    let mut options = SimOptions::default();
    options
        .set("rtol", mission_sweep::options::OptionValue::Number(0.5))
        .unwrap();
    let err = options.factory(Mission::paper_s2()).unwrap_err();
    assert_eq!(err.to_string(), "rtol must be in [1e-14, 0.1], got 0.5");
    let sim = err
        .source()
        .and_then(|s| s.downcast_ref::<SimError>())
        .expect("a SimError source");
    assert!(matches!(sim, SimError::Setting { .. }), "{sim}");
}
