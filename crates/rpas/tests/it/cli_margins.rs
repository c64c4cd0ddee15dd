//! `rpas margins`: the inner loop's stability and delay margins.

use crate::common::{assert_bad, json, rpas};

#[test]
fn margins_json_has_every_loop_with_its_delay_margin() {
    let v = json(&["margins", "--json"]);
    assert_eq!(v["gains"], "flown");
    for name in ["elevator", "aileron", "rudder", "lateral", "all"] {
        let l = &v[name];
        let d = l["delay_margin_s"].as_f64().unwrap();
        let e = l["eps_margin_s"].as_f64().unwrap();
        assert!(d > 0.0 && d < 1.0, "{name}: {d}");
        assert_eq!(
            e.to_bits(),
            (0.5 * d).to_bits(),
            "{name}: eps is half the round trip"
        );
        let pm = l["phase_margin_deg"].as_f64().unwrap();
        assert!((60.0..180.0).contains(&pm), "{name}: LQR phase margin {pm}");
        assert!(l["crossover_rad_s"].as_f64().unwrap() > 0.0);
        assert!(l.get("gain_margin_db").is_some());
    }
    // Every input delayed together tolerates the least.
    let all = v["all"]["delay_margin_s"].as_f64().unwrap();
    for name in ["elevator", "lateral"] {
        assert!(all <= v[name]["delay_margin_s"].as_f64().unwrap());
    }
    // Designed gains from weights: another loop, other margins.
    let w = json(&["margins", "--json", "--q-lat", "0,0,0,1200,3000"]);
    assert_eq!(w["gains"], "designed");
    assert_ne!(
        w["aileron"]["delay_margin_s"],
        v["aileron"]["delay_margin_s"]
    );
}

#[test]
fn margins_plot_and_bad_flags() {
    let dir = std::env::temp_dir().join(format!("rpas-margins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("margins.png");
    let out = rpas(&["margins", "--plot", png.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    assert_bad(&["margins", "--plot", "margins.txt"], "--plot");
    assert_bad(&["margins", "--vt", "nan"], "--vt");
    assert_bad(&["margins", "--r-lat", "1,-1"], "--r-lat");
    std::fs::remove_dir_all(&dir).ok();
}
