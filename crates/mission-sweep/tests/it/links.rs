//! The user's own link through the sweep (issue 24): a link file given as
//! the `link` option is flown by every sample, recorded in the manifest and
//! read back by the replay; a replayed switch log is flown exactly; a
//! semi-Markov link has the stated availability; the rare-event estimator
//! refuses what it cannot tilt.

use std::path::{Path, PathBuf};

use mission_sim::Mission;
use mission_sweep::options::{OptionValue, SimOptions};
use mission_sweep::rare::{RareEventError, RareEventSettings, estimate_failure_probability};
use mission_sweep::{
    Design, GridDesign, Manifest, NoProgress, Progress, RunnerFactory, SampleSpec, SimRunner,
    SimRunnerFactory, SweepSettings, read_sweep, run_sweep,
};

fn scratch(name: &str) -> PathBuf {
    let dir = crate::common::scratch("rpas-links-", name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(s: &str) -> OptionValue {
    OptionValue::Text(s.into())
}

/// The factory of preset `mission` with `options` and the link file
/// `link` (written into `dir`).
fn factory(
    dir: &Path,
    mission: &str,
    link: &str,
    options: &[(&str, OptionValue)],
) -> SimRunnerFactory {
    let file = dir.join("link.toml");
    std::fs::write(&file, link).unwrap();
    let mut o = SimOptions::default();
    o.set("link", text(file.to_str().unwrap())).unwrap();
    for (name, value) in options {
        o.set(name, value.clone()).unwrap();
    }
    o.factory(Mission::load(mission).unwrap()).unwrap()
}

/// Sample `index` of seed 9 at `p_a` (a replay ignores it) and eps 0.
fn sample(index: u64, p_a: f64) -> SampleSpec {
    SampleSpec {
        index,
        p_a,
        eps_s: 0.0,
        master_seed: 9,
    }
}

/// Flies `sample` and returns the link trace's initial state and switches.
fn flown(runner: &mut SimRunner, sample: &SampleSpec) -> (bool, Vec<f64>) {
    runner.fly_summary(sample).unwrap();
    let trace = runner.simulator().last_trace();
    (trace.initial_on(), trace.switches_s().to_vec())
}

#[test]
fn a_replayed_switch_log_is_flown_switch_for_switch() {
    let dir = scratch("replay");
    std::fs::write(
        dir.join("field.csv"),
        "t_s,state\n0,on\n5,off\n5.4,on\n20,off\n20.3,on\n400,end\n",
    )
    .unwrap();
    let f = factory(
        &dir,
        "paper-s2",
        "family = \"replay\"\nformat = \"switches\"\npath = \"field.csv\"\n",
        &[],
    );
    let mut runner = f.build_runner().unwrap();
    for index in 0..3 {
        let (on, switches) = flown(&mut runner, &sample(index, 0.5));
        assert!(on);
        assert_eq!(switches, [5.0, 5.4, 20.0, 20.3]);
    }
    let d = f.describe();
    assert_eq!(d["link"]["spec"]["family"], "replay");
    let log = &d["link"]["measured"]["logs"][0];
    assert_eq!(log["outages"], 2);
    assert_eq!(log["duration_s"], 400.0);
    assert_eq!(log["initial_on"], true);
    assert_eq!(log["switches_s"], serde_json::json!([5.0, 5.4, 20.0, 20.3]));
}

/// `paper-s2` as a mission file in `dir` with `link` as its `[link]`
/// table.
fn mission_with_link(dir: &Path, link: &str) -> PathBuf {
    let toml = Mission::paper_s2().to_toml().unwrap();
    let path = dir.join("mission.toml");
    std::fs::write(&path, format!("{toml}\n[link]\n{link}")).unwrap();
    path
}

#[test]
fn a_mission_files_link_is_flown_unless_a_link_file_is_given() {
    let dir = scratch("mission-link");
    std::fs::write(
        dir.join("field.csv"),
        "t_s,state\n0,on\n7,off\n7.5,on\n400,end\n",
    )
    .unwrap();
    let path = mission_with_link(
        &dir,
        "family = \"replay\"\nformat = \"switches\"\npath = \"field.csv\"\n",
    );
    let mission = Mission::load(path.to_str().unwrap()).unwrap();
    assert_eq!(mission.link.as_ref().unwrap().dir, dir);
    // Written back, the mission keeps its link.
    let again = Mission::from_toml(&mission.to_toml().unwrap()).unwrap();
    assert_eq!(
        again.link.unwrap().spec,
        mission.link.as_ref().unwrap().spec
    );
    let f = SimOptions::default().factory(mission.clone()).unwrap();
    let mut runner = f.build_runner().unwrap();
    let half = sample(0, 0.5);
    assert_eq!(flown(&mut runner, &half).1, [7.0, 7.5]);
    let d = f.describe();
    assert_eq!(d["link"]["file"], serde_json::Value::Null);
    assert_eq!(d["link"]["spec"]["family"], "replay");
    assert!(d["link"]["digest"].is_string());
    // The mission's identity covers its link: not the preset's digest.
    let preset = SimRunnerFactory::new(Mission::paper_s2()).describe();
    assert_ne!(d["mission_digest"], preset["mission_digest"]);
    // A link file flies instead.
    let other = factory(&dir, path.to_str().unwrap(), "family = \"markov\"\n", &[]);
    let mut runner = other.build_runner().unwrap();
    assert!(flown(&mut runner, &sample(0, 1.0)).1.is_empty());
    // Built without the options, the replay is refused, not flown as Markov.
    let unloaded = SimRunnerFactory::new(mission);
    let e = unloaded
        .build_runner()
        .unwrap()
        .fly_summary(&half)
        .unwrap_err();
    assert!(e.to_string().contains("path"), "{e}");
    // A missing log is named with the mission's table.
    std::fs::remove_file(dir.join("field.csv")).unwrap();
    let mission = Mission::load(path.to_str().unwrap()).unwrap();
    let e = SimOptions::default()
        .factory(mission)
        .unwrap_err()
        .to_string();
    assert!(e.contains("[link]") && e.contains("field.csv"), "{e}");
}

#[test]
fn a_replay_of_several_logs_flies_each_of_them() {
    let dir = scratch("several-logs");
    std::fs::write(dir.join("a.csv"), "t_s,state\n0,on\n5,off\n6,on\n400,end\n").unwrap();
    std::fs::write(
        dir.join("b.csv"),
        "t_s,state\n0,on\n30,off\n30.2,on\n400,end\n",
    )
    .unwrap();
    let f = factory(
        &dir,
        "paper-s2",
        "family = \"replay\"\nformat = \"switches\"\npaths = [\"a.csv\", \"b.csv\"]\n",
        &[],
    );
    let mut runner = f.build_runner().unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for index in 0..24 {
        let (_, switches) = flown(&mut runner, &sample(index, 0.5));
        assert!(
            switches == [5.0, 6.0] || switches == [30.0, 30.2],
            "{switches:?}"
        );
        seen.insert(format!("{switches:?}"));
    }
    assert_eq!(seen.len(), 2, "both logs flown: {seen:?}");
    let d = f.describe();
    let measured = &d["link"]["measured"];
    assert_eq!(measured["logs"].as_array().unwrap().len(), 2);
    let mean = (399.0 / 400.0 + 399.8 / 400.0) / 2.0;
    assert!((measured["availability"].as_f64().unwrap() - mean).abs() < 1e-12);
    // `path` and `paths` together are refused by name.
    let file = dir.join("both.toml");
    std::fs::write(
        &file,
        "family = \"replay\"\nformat = \"switches\"\npath = \"a.csv\"\npaths = [\"b.csv\"]\n",
    )
    .unwrap();
    let mut o = SimOptions::default();
    o.set("link", text(file.to_str().unwrap())).unwrap();
    let e = o.factory(Mission::paper_s2()).unwrap_err().to_string();
    assert!(e.contains("path") && e.contains("not both"), "{e}");
}

#[test]
fn a_semi_markov_link_is_on_the_stated_fraction_of_the_time() {
    let dir = scratch("semi");
    // On board, every flight is the same, so each row's on-fraction is a
    // draw of the link alone; stationary, so its mean is P_A exactly.
    let f = factory(
        &dir,
        "paper-s2",
        "family = \"semi-markov\"\nstart = \"stationary\"\n\
         on = { law = \"weibull\", shape = 0.7 }\n\
         off = { law = \"lognormal\", mean_s = 0.4, cv = 1.2 }\n",
        &[("autonomy", text("onboard"))],
    );
    let settings = SweepSettings {
        design: Design::Grid(GridDesign {
            pa_values: vec![0.9],
            eps_values_s: vec![0.0],
            replicates: 240,
        }),
        samples: 240,
        master_seed: 31,
        chunk_size: 60,
        threads: 2,
        ..SweepSettings::default()
    };
    let out = dir.join("sweep");
    run_sweep(&out, &settings, &f, "paper-s2", false, &NoProgress).unwrap();
    let rows = read_sweep(&out).unwrap().1;
    let on: Vec<f64> = rows
        .iter()
        .map(|r| 1.0 - r.result.link_off_fraction)
        .collect();
    let n = on.len() as f64;
    let mean = on.iter().sum::<f64>() / n;
    let sd = (on.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let se = sd / n.sqrt();
    assert!(sd > 0.0, "the link must vary");
    eprintln!("semi-Markov on-fraction {mean:.4} +- {se:.4} (stated 0.9, {n} flights)");
    assert!(
        (mean - 0.9).abs() < 4.0 * se,
        "on-fraction {mean} +- {se}, stated 0.9"
    );
    // The manifest records the link, and the replay reads it back.
    let manifest = Manifest::read(&out).unwrap();
    assert_eq!(
        manifest.fingerprint.runner["link"]["spec"]["family"],
        "semi-markov"
    );
    let rebuilt = SimRunnerFactory::from_manifest(&manifest).unwrap();
    assert_eq!(rebuilt.link, f.link);
    // A changed link file is refused.
    let file = dir.join("link.toml");
    let changed = std::fs::read_to_string(&file)
        .unwrap()
        .replace("0.7", "0.8");
    std::fs::write(&file, changed).unwrap();
    let e = SimRunnerFactory::from_manifest(&manifest).unwrap_err();
    assert!(e.to_string().contains("runner.link"), "{e}");
}

#[test]
fn bad_link_files_and_untiltable_links_are_refused_by_name() {
    let dir = scratch("bad");
    let err = |link: &str| {
        let file = dir.join("bad.toml");
        std::fs::write(&file, link).unwrap();
        let mut o = SimOptions::default();
        o.set("link", text(file.to_str().unwrap())).unwrap();
        o.factory(Mission::paper_s2()).unwrap_err().to_string()
    };
    assert!(err("family = \"satellite\"\n").contains("unknown variant `satellite`"));
    assert!(
        err("family = \"semi-markov\"\non = { law = \"exponential\", mean_s = 2.0 }\noff = { law = \"exponential\", mean_s = 1.0 }\n")
            .contains("`on.mean_s`")
    );
    assert!(
        err("family = \"replay\"\nformat = \"switches\"\npath = \"nope.csv\"\n")
            .contains("cannot read")
    );
    std::fs::write(dir.join("short.csv"), "t_s,state\n0,on\n3,off\n2,on\n").unwrap();
    assert!(
        err("family = \"replay\"\nformat = \"switches\"\npath = \"short.csv\"\n")
            .contains("line 4: `t_s` must increase")
    );
    assert!(
        err("family = \"gilbert-elliott\"\nloss_good = 0.0\nloss_bad = 1.0\n")
            .contains("--station sampled")
    );
    let mut o = SimOptions::default();
    o.set("link", text("/nonexistent/link.toml")).unwrap();
    assert!(
        o.factory(Mission::paper_s2())
            .unwrap_err()
            .to_string()
            .starts_with("link: cannot read /nonexistent/link.toml")
    );

    // A log shorter than the flight: refused when flown, unless it wraps.
    std::fs::write(
        dir.join("brief.csv"),
        "t_s,state\n0,on\n3,off\n4,on\n10,end\n",
    )
    .unwrap();
    let f = factory(
        &dir,
        "paper-s2",
        "family = \"replay\"\nformat = \"switches\"\npath = \"brief.csv\"\n",
        &[],
    );
    let sample = SampleSpec {
        index: 0,
        p_a: 1.0,
        eps_s: 0.0,
        master_seed: 1,
    };
    let e = f.build_runner().unwrap().fly_summary(&sample).unwrap_err();
    assert!(e.to_string().contains("shorter than the flight"), "{e}");

    // The importance sampler tilts only the Markov chain.
    let f = factory(
        &dir,
        "paper-s2",
        "family = \"semi-markov\"\non = { law = \"exponential\" }\noff = { law = \"exponential\", mean_s = 1.0 }\n",
        &[],
    );
    let progress = |_: &str| -> Box<dyn Progress> { Box::new(NoProgress) };
    let e = estimate_failure_probability(
        &dir.join("rare"),
        &f,
        "paper-s2",
        &RareEventSettings::default(),
        &progress,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            RareEventError::Untiltable {
                family: "semi-markov"
            }
        ),
        "{e}"
    );
}

#[test]
fn the_example_link_files_load_and_fly() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/links");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&examples)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 2, "{files:?}");
    for file in files {
        let mut o = SimOptions::default();
        o.set("link", text(file.to_str().unwrap())).unwrap();
        let f = o.factory(Mission::paper_s2()).unwrap();
        assert!(!f.link.is_paper_default());
        let sample = SampleSpec {
            index: 1,
            p_a: 0.99,
            eps_s: 0.0,
            master_seed: 3,
        };
        let mut runner = f.build_runner().unwrap();
        runner.fly_summary(&sample).unwrap();
        assert!(
            runner.simulator().last_trace().horizon_s() > 37.0,
            "{file:?}"
        );
    }
}

#[test]
fn link_start_sets_the_start_state_and_is_read_back_from_the_manifest() {
    let dir = scratch("start");
    let mut o = SimOptions::default();
    o.set("link_start", text("stationary")).unwrap();
    let f = o.factory(Mission::paper_s2()).unwrap();
    assert_eq!(
        f.link.spec,
        commlink::LinkSpec::Markov {
            start: commlink::StartState::Stationary
        }
    );
    let settings = SweepSettings {
        samples: 2,
        master_seed: 4,
        chunk_size: 2,
        threads: 1,
        ..SweepSettings::default()
    };
    run_sweep(&dir, &settings, &f, "paper-s2", false, &NoProgress).unwrap();
    let manifest = Manifest::read(&dir).unwrap();
    assert_eq!(
        manifest.fingerprint.runner["link"]["spec"]["start"],
        "stationary"
    );
    let rebuilt = SimRunnerFactory::from_manifest(&manifest).unwrap();
    assert_eq!(rebuilt.link, f.link);
    // A replayed log starts as recorded.
    std::fs::write(dir.join("log.csv"), "t_s,state\n0,on\n200,end\n").unwrap();
    std::fs::write(
        dir.join("replay.toml"),
        "family = \"replay\"\nformat = \"switches\"\npath = \"log.csv\"\n",
    )
    .unwrap();
    o.set("link", text(dir.join("replay.toml").to_str().unwrap()))
        .unwrap();
    let e = o.factory(Mission::paper_s2()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "link_start: a replayed log starts as it was recorded"
    );
}

#[test]
fn a_gilbert_elliott_link_loses_frames_of_the_sampled_station() {
    let dir = scratch("ge");
    let f = factory(
        &dir,
        "paper-s2",
        "family = \"gilbert-elliott\"\nloss_good = 0.02\nloss_bad = 1.0\n",
        &[
            ("station", text("sampled")),
            ("frame_rate_hz", OptionValue::Number(20.0)),
        ],
    );
    let mut runner = f.build_runner().unwrap();
    let sample = SampleSpec {
        index: 0,
        p_a: 0.9,
        eps_s: 0.02,
        master_seed: 8,
    };
    runner.fly_summary(&sample).unwrap();
    let trace = runner.simulator().last_trace();
    // Frames lost in the good state too: many short outages, each a whole
    // number of 50 ms frame periods.
    assert!(
        trace.switches_s().len() > 20,
        "{}",
        trace.switches_s().len()
    );
    for s in trace.switches_s() {
        let k = s * 20.0;
        assert!((k - k.round()).abs() < 1e-6, "{s}");
    }
    assert_eq!(f.describe()["link"]["spec"]["family"], "gilbert-elliott");
}

#[test]
fn a_packet_logs_latency_is_recorded_beside_its_outages() {
    let dir = scratch("packets");
    // 20 Hz for 300 s, 0.05 s one way, packets 100 to 119 lost (a 1 s gap).
    let mut log = String::from("seq,send_s,recv_s\n");
    for k in 0..6000_u32 {
        let t = f64::from(k) * 0.05;
        if (100..120).contains(&k) {
            log.push_str(&format!("{k},{t},\n"));
        } else {
            log.push_str(&format!("{k},{t},{}\n", t + 0.05));
        }
    }
    std::fs::write(dir.join("packets.csv"), log).unwrap();
    let f = factory(
        &dir,
        "paper-s2",
        "family = \"replay\"\nformat = \"packets\"\npath = \"packets.csv\"\ntimeout_s = 0.2\nwrap = true\n",
        &[],
    );
    let d = f.describe();
    let log = &d["link"]["measured"]["logs"][0];
    assert_eq!(log["outages"], 1);
    assert_eq!(log["latency"]["sent"], 6000);
    assert_eq!(log["latency"]["received"], 5980);
    assert!((log["latency"]["median_s"].as_f64().unwrap() - 0.05).abs() < 1e-9);
}
