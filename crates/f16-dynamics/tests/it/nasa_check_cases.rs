//! NASA's static check cases of the F-16 model (NASA/TM-2015-218675, the
//! NESC F-16 package's `F16_aero.dml` and `F16_prop.dml`): 16 aerodynamic
//! shots (total body-axis coefficients, tolerance 1e-6) and 9 propulsion
//! shots (thrust), run through the model's own coefficient build-up and
//! engine (see `test_data/README.md`, "NASA check cases").
//!
//! The NASA table set passes all 25. The AeroBench set misses exactly where
//! its table entries differ from NASA's: `C_Z` in every aerodynamic shot (the
//! CZ entries at alpha 5 and 20 deg) and the sea-level Mach 1 maximum thrust
//! (28886 against 28885 lbf).

use std::path::PathBuf;

use f16_dynamics::aero::AeroInputs;
use f16_dynamics::engine::{commanded_power, power_rate};
use f16_dynamics::{AeroModel, F16};

/// The coefficient columns, in file order.
const COEFFICIENTS: [&str; 6] = ["cx", "cy", "cz", "cl", "cm", "cn"];
/// Index of `C_Z` in [`COEFFICIENTS`].
const CZ: usize = 2;

/// One row of a shot file: the numeric columns and the shot's name (the
/// last column, which may contain commas).
struct Shot {
    values: Vec<f64>,
    name: String,
}

fn load(file: &str, numeric_columns: usize) -> Vec<Shot> {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "test_data", file]
        .iter()
        .collect();
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    assert_eq!(header.len(), numeric_columns + 1, "{file}: {header:?}");
    assert_eq!(header.last(), Some(&"shot"));
    lines
        .map(|line| {
            let fields: Vec<&str> = line.splitn(numeric_columns + 1, ',').collect();
            assert_eq!(fields.len(), numeric_columns + 1, "{file}: {line}");
            let values = fields[..numeric_columns]
                .iter()
                .map(|f| {
                    f.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("{file}: bad number {f:?}: {e}"))
                })
                .collect();
            Shot {
                values,
                name: fields[numeric_columns].to_owned(),
            }
        })
        .collect()
}

/// The 16 aerodynamic shots: 9 inputs, 6 coefficients, the tolerance.
fn aero_shots() -> Vec<Shot> {
    let shots = load("nasa_aero_shots.csv", 16);
    assert_eq!(shots.len(), 16);
    shots
}

/// The 9 propulsion shots: power lever, altitude, Mach, thrust, tolerance.
fn prop_shots() -> Vec<Shot> {
    let shots = load("nasa_prop_shots.csv", 5);
    assert_eq!(shots.len(), 9);
    shots
}

/// The model's coefficients at a shot's inputs (NASA's units are the
/// model's: ft/s, deg, rad/s, deg; moments about the 0.35 cbar reference,
/// which is the model's default centre of gravity).
fn coefficients(model: &F16, v: &[f64]) -> [f64; 6] {
    let c = model.aero_coefficients(&AeroInputs {
        vt_ftps: v[0],
        alpha_deg: v[1],
        beta_deg: v[2],
        p_radps: v[3],
        q_radps: v[4],
        r_radps: v[5],
        elevator_deg: v[6],
        aileron_deg: v[7],
        rudder_deg: v[8],
    });
    [c.cx, c.cy, c.cz, c.cl, c.cm, c.cn]
}

/// `|model - NASA|` of every coefficient of every shot.
fn aero_errors(aero: AeroModel) -> Vec<[f64; 6]> {
    let model = F16::with_aero(aero);
    aero_shots()
        .iter()
        .map(|s| {
            let got = coefficients(&model, &s.values);
            std::array::from_fn(|k| (got[k] - s.values[9 + k]).abs())
        })
        .collect()
}

/// Prints the largest error of each shot and returns the (shot, coefficient)
/// pairs outside NASA's tolerance.
fn report_aero(aero: AeroModel) -> Vec<(String, &'static str)> {
    let shots = aero_shots();
    let errors = aero_errors(aero);
    let mut misses = Vec::new();
    for (s, e) in shots.iter().zip(&errors) {
        let (k, worst) = e
            .iter()
            .copied()
            .enumerate()
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        println!(
            "{aero}: {:<20} max error {worst:.3e} ({})",
            s.name, COEFFICIENTS[k]
        );
        for (k, &err) in e.iter().enumerate() {
            if err > s.values[15] {
                misses.push((s.name.clone(), COEFFICIENTS[k]));
            }
        }
    }
    misses
}

#[test]
fn nasa_tables_pass_every_aerodynamic_shot() {
    let misses = report_aero(AeroModel::StevensNasa);
    assert!(misses.is_empty(), "outside 1e-6: {misses:?}");
}

#[test]
fn aerobench_tables_miss_only_cz_by_the_cz_table_differences() {
    let misses = report_aero(AeroModel::Stevens);
    let shots = aero_shots();
    let expected: Vec<(String, &str)> = shots.iter().map(|s| (s.name.clone(), "cz")).collect();
    assert_eq!(misses, expected);
    // The two CZ entries that differ, interpolated in alpha (AeroBench minus
    // NASA: +0.001 at 5 deg, +0.011 at 20 deg), times the sideslip factor,
    // account for each miss to NASA's tolerance.
    let hat = |x: f64| (1.0 - x.abs()).max(0.0);
    for (s, e) in shots.iter().zip(aero_errors(AeroModel::Stevens)) {
        let (alpha, beta) = (s.values[1], s.values[2]);
        let delta = 0.001 * hat((alpha - 5.0) / 5.0) + 0.011 * hat((alpha - 20.0) / 5.0);
        let predicted = delta * (1.0 - (beta / 57.3).powi(2));
        assert!(
            (e[CZ] - predicted).abs() < s.values[15],
            "{}: cz error {:e}, predicted {predicted:e}",
            s.name,
            e[CZ]
        );
    }
}

/// The throttle whose geared command is the power lever angle `pla`
/// (the inverse of TGEAR's two segments).
fn throttle_for(pla: f64) -> f64 {
    if pla <= 64.94 * 0.77 {
        pla / 64.94
    } else {
        (pla + 117.38) / 217.38
    }
}

/// Prints each propulsion shot's error and returns the shots outside NASA's
/// tolerance.
fn report_prop(aero: AeroModel) -> Vec<String> {
    let model = F16::with_aero(aero);
    let mut misses = Vec::new();
    for s in prop_shots() {
        let [pla, alt_ft, mach, want, tol] = s.values[..] else {
            panic!("{}: {} columns", s.name, s.values.len());
        };
        // NASA's power lever angle is the engine's steady power level: the
        // power state at which the lag is at rest under the throttle that
        // commands it.
        let throttle = throttle_for(pla);
        assert!((0.0..=1.0).contains(&throttle), "{}", s.name);
        let commanded = commanded_power(throttle);
        assert!((commanded - pla).abs() < 1e-12, "{}: {commanded}", s.name);
        let rate = power_rate(pla, commanded);
        assert!(rate.abs() < 1e-12, "{}: power rate {rate}", s.name);
        let err = (model.thrust_lbf(pla, alt_ft, mach) - want).abs();
        println!("{aero}: {:<45} thrust error {err:.3e} lbf", s.name);
        if err > tol {
            misses.push(s.name);
        }
    }
    misses
}

#[test]
fn nasa_tables_pass_every_propulsion_shot() {
    let misses = report_prop(AeroModel::StevensNasa);
    assert!(misses.is_empty(), "outside tolerance: {misses:?}");
}

#[test]
fn aerobench_tables_miss_only_the_sea_level_mach_one_maximum_thrust() {
    assert_eq!(
        report_prop(AeroModel::Stevens),
        ["lower RIGHT corner of envelope, max power"]
    );
    // The miss is the table entry itself: 28886 (AeroBench) against 28885.
    let thrust = F16::with_aero(AeroModel::Stevens).thrust_lbf(100.0, 0.0, 1.0);
    assert!((thrust - 28886.0).abs() < 1e-9, "{thrust}");
}

#[test]
fn morelli_flies_the_aerobench_engine() {
    let morelli = F16::with_aero(AeroModel::Morelli).thrust_lbf(100.0, 0.0, 1.0);
    let stevens = F16::with_aero(AeroModel::Stevens).thrust_lbf(100.0, 0.0, 1.0);
    assert_eq!(morelli.to_bits(), stevens.to_bits());
}
