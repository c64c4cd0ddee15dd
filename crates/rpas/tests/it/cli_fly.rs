//! `rpas fly` and `rpas missions` from the command line.

use std::process::Command;

fn rpas(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rpas"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn fly_json_has_the_outcome_fields() {
    let (code, out, err) = rpas(&[
        "fly",
        "--mission",
        "paper-s1",
        "--availability",
        "0.95",
        "--latency",
        "0.05",
        "--seed",
        "7",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in [
        "success",
        "completion_time_s",
        "failure_reason",
        "waypoint_times_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {out}");
    }
    assert_eq!(v["autonomy"], "remote-pilot");
    assert_eq!(v["lost_link"], "zero-commands");
}

#[test]
fn fly_compat_aerobench_reproduces_the_benchmark_captures() {
    let (code, out, err) = rpas(&[
        "fly",
        "--mission",
        "aerobench-waypoint",
        "--compat",
        "aerobench",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["success"], true);
    let t: Vec<f64> = v["waypoint_times_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (g, w) in t.iter().zip([5.4, 15.133_333, 37.866_667, 63.666_667]) {
        assert!((g - w).abs() < 1e-5, "{t:?}");
    }
}

#[test]
fn fly_writes_a_trajectory_csv_on_the_output_grid() {
    let dir = std::env::temp_dir().join(format!("rpas-fly-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.csv");
    let p = path.to_str().unwrap();
    let (code, _, err) = rpas(&[
        "fly",
        "--mission",
        "paper-s2",
        "--trajectory",
        p,
        "--rate",
        "10",
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    for col in [
        "t_s",
        "vt_ft_s",
        "altitude_ft",
        "power",
        "link_on",
        "target_waypoint",
        "elevator_deg",
    ] {
        assert!(
            header.split(',').any(|c| c == col),
            "{col} missing in {header}"
        );
    }
    let second: f64 = lines
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((second - 0.1).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_flags_exit_2_naming_the_flag() {
    let (code, _, err) = rpas(&["fly", "--availability", "1.5"]);
    assert_eq!(code, 2);
    assert!(err.contains("--availability"), "{err}");
    let (code, _, err) = rpas(&["fly", "--autonomy", "drone"]);
    assert_eq!(code, 2);
    assert!(err.contains("--autonomy"), "{err}");
    let (code, _, err) = rpas(&["fly", "--mission", "/nonexistent/m.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("m.toml"), "{err}");
}

#[test]
fn missions_lists_the_presets() {
    let (code, out, _) = rpas(&["missions", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["aerobench-waypoint", "paper-s1", "paper-s2"]);
}

#[test]
fn fly_with_a_sampled_station_names_it_and_checks_its_flags() {
    let (code, out, err) = rpas(&[
        "fly",
        "--mission",
        "paper-s2",
        "--latency",
        "0.03",
        "--station",
        "sampled",
        "--frame-rate-hz",
        "100",
        "--jitter",
        "normal",
        "--jitter-s",
        "0.005",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let config = v["configuration"].as_str().unwrap();
    assert!(
        config.contains("sampled station at 100 Hz, jitter normal 0.005 s"),
        "{config}"
    );
    assert_eq!(v["success"], true, "{out}");
    for (args, needle) in [
        (
            vec!["--jitter", "uniform", "--jitter-s", "0.01"],
            "--jitter",
        ),
        (vec!["--lost-link-timeout-s", "1"], "--lost-link-timeout-s"),
        (
            vec!["--station", "sampled", "--frame-rate-hz", "0"],
            "--frame-rate-hz",
        ),
        (
            vec!["--station", "sampled", "--jitter-s", "-1"],
            "--jitter-s",
        ),
    ] {
        let mut all = vec!["fly", "--mission", "paper-s2"];
        all.extend(args);
        let (code, _, err) = rpas(&all);
        assert_eq!(code, 2, "{all:?}");
        assert!(err.contains(needle), "{all:?}: {err}");
    }
}
