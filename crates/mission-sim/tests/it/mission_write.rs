//! Missions written as mission files parse back to the same mission: every
//! preset, and a mission with an airspace, the other gains and a banked,
//! rolling start; what a file cannot say is an error.

use f16_control::LqrGains;
use mission_sim::mission::{Airspace, PRESETS};
use mission_sim::{Autonomy, Mission, MissionError};

#[test]
fn every_preset_round_trips_through_its_mission_file() {
    for name in PRESETS {
        let m = Mission::preset(name).unwrap();
        let text = m.to_toml().unwrap();
        let back = Mission::from_toml(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(back, m, "{name}:\n{text}");
    }
}

#[test]
fn a_custom_mission_round_trips() {
    let mut m = Mission::paper_s2();
    m.name = "custom \"quoted\" name".into();
    m.description = "line one\nline two".into();
    m.airspace = Some(Airspace {
        east_ft: [-12000.0, 4000.0],
        north_ft: [-1000.0, 21000.0],
        alt_ft: [1000.0, 10000.0],
    });
    m.controller.gains = LqrGains::aerobench_matlab();
    m.autonomy = Autonomy::RemoteAutopilot;
    m.capture_range_ft = 123.456;
    // A banked, sideslipping, rolling start away from the origin.
    m.initial_state[2] = 0.01;
    m.initial_state[3] = -0.3;
    m.initial_state[4] = 0.05;
    m.initial_state[6] = 0.2;
    m.initial_state[9] = -500.0;
    m.initial_state[10] = 250.5;
    let text = m.to_toml().unwrap();
    assert_eq!(Mission::from_toml(&text).unwrap(), m, "{text}");
}

#[test]
fn what_a_file_cannot_say_is_an_error() {
    let mut m = Mission::paper_s1();
    m.controller.limits.throttle = [0.0, 0.5];
    let e = m.to_toml().unwrap_err();
    assert!(
        matches!(
            e,
            MissionError::NotRepresentable {
                what: "controller",
                ..
            }
        ),
        "{e}"
    );
    let mut m = Mission::paper_s1();
    m.autopilot.airspeed_ftps = 600.0;
    assert!(matches!(
        m.to_toml(),
        Err(MissionError::NotRepresentable {
            what: "autopilot",
            ..
        })
    ));
}
