//! Options by name against the factory they build, and their errors.

use mission_sim::integrate::Method;
use mission_sim::{CaptureCheck, LostLinkPolicy};

use super::*;

fn text(s: &str) -> OptionValue {
    OptionValue::Text(s.into())
}

#[test]
fn options_by_name_configure_the_factory() {
    let mut o = SimOptions::default();
    o.set("lost_link", text("hold-last")).unwrap();
    o.set("integrator", text("rk4")).unwrap();
    o.set("rk4_step", OptionValue::Number(0.005)).unwrap();
    o.set("capture", text("grid")).unwrap();
    o.set("latency_model", text("round-trip")).unwrap();
    o.set("max_steps", OptionValue::Integer(1000)).unwrap();
    let f = o.factory(Mission::paper_s2()).unwrap();
    assert_eq!(f.settings.lost_link, LostLinkPolicy::HoldLast);
    assert_eq!(f.settings.method, Method::Rk4 { h_s: 0.005 });
    assert_eq!(f.settings.capture, CaptureCheck::Grid { rate_hz: 30.0 });
    assert_eq!(f.latency, LatencySplit::RoundTrip);
    assert_eq!(f.settings.max_steps, 1000);
    assert_eq!(
        o.given(),
        [
            "lost_link",
            "latency_model",
            "integrator",
            "rk4_step",
            "capture",
            "max_steps"
        ]
    );
    // Nothing given: the mission's configuration.
    let d = SimOptions::default().factory(Mission::paper_s2()).unwrap();
    assert_eq!(d, SimRunnerFactory::new(Mission::paper_s2()));
}

#[test]
fn bad_options_name_themselves_in_either_style() {
    let mut o = SimOptions::default();
    let e = o.set("autonomy", text("drone")).unwrap_err();
    assert_eq!(
        e.render(Style::Keyword),
        "autonomy must be one of remote-pilot, remote-autopilot, onboard, got \"drone\""
    );
    let e = o.set("colour", OptionValue::Number(1.0)).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("colour is not a simulator option")
    );
    assert!(o.set("rtol", text("tight")).is_err());
    o.set("rtol", OptionValue::Number(0.5)).unwrap();
    let e = o.factory(Mission::paper_s2()).unwrap_err();
    assert_eq!(
        e.render(Style::Flag),
        "--rtol must be in [1e-14, 0.1], got 0.5"
    );
    assert_eq!(
        e.render(Style::Keyword),
        "rtol must be in [1e-14, 0.1], got 0.5"
    );
    let mut o = SimOptions::default();
    o.set("integrator", text("rk4")).unwrap();
    o.set("atol", OptionValue::Number(1e-6)).unwrap();
    let e = o.factory(Mission::paper_s2()).unwrap_err();
    assert_eq!(e.render(Style::Flag), "--atol needs --integrator dopri5");
    assert_eq!(e.render(Style::Keyword), "atol needs integrator=\"dopri5\"");
    let mut o = SimOptions::default();
    o.set("jitter_s", OptionValue::Number(0.01)).unwrap();
    let e = o.factory(Mission::paper_s2()).unwrap_err();
    assert_eq!(e.render(Style::Flag), "--jitter-s needs --station sampled");
}

#[test]
fn each_link_family_option_excludes_the_others() {
    let mut o = SimOptions::default();
    o.set("outage_rate_per_s", OptionValue::Number(4.0))
        .unwrap();
    let f = o.factory(Mission::paper_s2()).unwrap();
    assert_eq!(f.mean_outage_s(), Some(0.25));
    o.set("cycle_rate", OptionValue::Integer(2)).unwrap();
    let e = o.factory(Mission::paper_s2()).unwrap_err();
    assert_eq!(
        e.render(Style::Flag),
        "--cycle-rate cannot be combined with --outage-rate-per-s"
    );
    let mut o = SimOptions::default();
    o.set("mean_outage_s", OptionValue::Number(-1.0)).unwrap();
    let e = o.factory(Mission::paper_s2()).unwrap_err();
    assert_eq!(
        e.render(Style::Keyword),
        "mean_outage_s must be finite and > 0 s, got -1"
    );
}

#[test]
fn every_name_option_lists_the_names_of_its_one_table() {
    for def in OPTIONS {
        if let OptionKind::Name(names) = def.kind {
            let names = names();
            assert!(!names.is_empty(), "{}", def.name);
            for n in &names {
                let mut o = SimOptions::default();
                o.set(def.name, OptionValue::Text((*n).into())).unwrap();
                assert_eq!(o.given(), [def.name]);
            }
            let e = SimOptions::default()
                .set(def.name, OptionValue::Text("nope".into()))
                .unwrap_err();
            assert!(e.to_string().contains(&names.join(", ")), "{e}");
        }
    }
    assert_eq!(SimOptions::names().len(), OPTIONS.len());
}

#[test]
fn the_mission_files_configuration_keys_are_options_with_the_same_names() {
    // A mission file's `autonomy`, `lost_link` and `arrival` are the
    // options of those names (the mission's default, which the options
    // override), read through the same name tables.
    let preset = Mission::paper_s2().to_toml().unwrap();
    for key in ["autonomy", "lost_link", "arrival"] {
        assert!(SimOptions::names().contains(&key), "{key}");
        let line = preset
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap();
        let file = preset.replace(line, &format!("{key} = \"bogus\""));
        let Err(mission_sim::MissionError::UnknownName { allowed, .. }) = Mission::from_toml(&file)
        else {
            panic!("{key}: a bad name is not refused");
        };
        let option = SimOptions::default()
            .set(key, text("bogus"))
            .unwrap_err()
            .to_string();
        assert!(
            option.contains(&allowed),
            "{key}: {option} against {allowed}"
        );
    }
}
