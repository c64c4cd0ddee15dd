//! Mission files: a good file parses to the preset it describes; bad files
//! give clear errors naming the TOML key.

#![allow(
    clippy::float_cmp,
    reason = "parsed values are compared exactly on purpose"
)]

use mission_sim::{Mission, MissionError};

const GOOD: &str = r#"
name = "s2-copy"
time_limit_s = 150.0
aero = "morelli"
autonomy = "remote-autopilot"
lost_link = "hold-last"

[initial]
vt_ftps = 540.0
alpha_deg = 2.1215
alt_ft = 3800.0
heading_rad = 0.39269908169872414
power = 9.0

[[waypoints]]
east_ft = 2000.0
north_ft = 6000.0
alt_ft = 4000.0

[[waypoints]]
east_ft = 1000.0
north_ft = 13000.0
alt_ft = 4100.0

[[waypoints]]
east_ft = -1000.0
north_ft = 20000.0
alt_ft = 4100.0

[airspace]
east_ft = [-12000.0, 4000.0]
north_ft = [-1000.0, 25000.0]
alt_ft = [1000.0, 10000.0]
"#;

fn err(text: &str) -> String {
    Mission::from_toml(text).unwrap_err().to_string()
}

#[test]
fn a_good_file_matches_the_preset() {
    let m = Mission::from_toml(GOOD).unwrap();
    let p = Mission::paper_s2();
    assert_eq!(m.name, "s2-copy");
    assert_eq!(m.waypoints, p.waypoints);
    assert_eq!(m.initial_state, p.initial_state);
    assert_eq!(m.time_limit_s, 150.0);
    assert_eq!(m.capture_range_ft, 250.0);
    assert_eq!(m.autonomy.name(), "remote-autopilot");
    assert_eq!(m.lost_link.name(), "hold-last");
    assert!(m.airspace.is_some());
}

#[test]
fn unknown_keys_are_errors_naming_the_key() {
    let e = err(&GOOD.replace("power = 9.0", "power = 9.0\nflaps = 1.0"));
    assert!(e.contains("flaps"), "{e}");
    let e = err(&GOOD.replace("time_limit_s = 150.0", "time_limit_s = 150.0\nspeed = 3"));
    assert!(e.contains("speed"), "{e}");
}

#[test]
fn out_of_range_values_name_the_key_and_the_range() {
    let e = err(&GOOD.replace("vt_ftps = 540.0", "vt_ftps = -5.0"));
    assert!(
        e.contains("initial.vt_ftps") && e.contains("[300, 2500]"),
        "{e}"
    );
    let e = err(&GOOD.replace("north_ft = 13000.0", "north_ft = 1e9"));
    assert!(e.contains("waypoints[1].north_ft"), "{e}");
    let e = err(&GOOD.replace("time_limit_s = 150.0", "time_limit_s = 0.0"));
    assert!(e.contains("time_limit_s"), "{e}");
    let e = err(&GOOD.replace(
        "east_ft = [-12000.0, 4000.0]",
        "east_ft = [4000.0, -12000.0]",
    ));
    assert!(e.contains("airspace.east_ft"), "{e}");
}

#[test]
fn bad_names_and_missing_keys_are_errors() {
    let e = err(&GOOD.replace("aero = \"morelli\"", "aero = \"xfoil\""));
    assert!(e.contains("aero") && e.contains("morelli, stevens"), "{e}");
    let e = err(&GOOD.replace("lost_link = \"hold-last\"", "lost_link = \"pray\""));
    assert!(e.contains("lost_link"), "{e}");
    let e = err(&GOOD.replace("time_limit_s = 150.0", ""));
    assert!(e.contains("time_limit_s"), "{e}");
    let e = err(&GOOD.replace("power = 9.0", "power = \"high\""));
    assert!(e.contains("power"), "{e}");
    let e = err(
        "time_limit_s = 10.0\nwaypoints = []\n[initial]\nvt_ftps = 540.0\nalpha_deg = 2.0\nalt_ft = 3800.0\npower = 9.0\n",
    );
    assert!(e.contains("waypoints"), "{e}");
    assert!(matches!(
        Mission::preset("nope"),
        Err(MissionError::UnknownPreset(_))
    ));
}

#[test]
fn every_aero_model_name_is_accepted() {
    use f16_dynamics::AeroModel;
    for model in AeroModel::ALL {
        let text = GOOD.replace("aero = \"morelli\"", &format!("aero = \"{model}\""));
        assert_eq!(Mission::from_toml(&text).unwrap().aero, model, "{model}");
    }
    let e = err(&GOOD.replace("aero = \"morelli\"", "aero = \"stevens-aerobench\""));
    assert!(e.contains("morelli, stevens, stevens-nasa"), "{e}");
}

#[test]
fn a_link_table_is_the_missions_link_and_its_errors_name_it() {
    let with = |link: &str| format!("{GOOD}\n[link]\n{link}");
    let m = Mission::from_toml(&with("family = \"semi-markov\"\non = { law = \"weibull\", shape = 0.8 }\noff = { law = \"exponential\", mean_s = 2.0 }\n")).unwrap();
    let link = m.link.as_ref().unwrap();
    assert_eq!(link.spec.family(), "semi-markov");
    // Its identity (the `Debug` text the sweep digests) names the link;
    // without a link there is no `link` field at all.
    assert!(format!("{m:?}").contains("SemiMarkov"));
    let plain = Mission::from_toml(GOOD).unwrap();
    assert!(!format!("{plain:?}").contains(", link:"));
    assert!(format!("{m:?}").contains(", link:"));
    // Written back and parsed again, the same mission.
    assert_eq!(Mission::from_toml(&m.to_toml().unwrap()).unwrap(), m);
    for (bad, names) in [
        ("family = \"satellite\"\n", "satellite"),
        ("family = \"markov\"\ncolour = 1\n", "colour"),
        (
            "family = \"replay\"\nformat = \"packets\"\npath = \"x.csv\"\n",
            "timeout_s",
        ),
        (
            "family = \"semi-markov\"\non = { law = \"gamma\" }\noff = { law = \"exponential\", mean_s = 1.0 }\n",
            "gamma",
        ),
    ] {
        let e = err(&with(bad));
        assert!(e.contains("link") && e.contains(names), "{bad}: {e}");
    }
}
