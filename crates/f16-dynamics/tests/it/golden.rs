//! Golden-data regression tests: derivatives, load factors and accelerations
//! against the reference implementation's model function at 331 states and
//! controls per aerodynamic model (see `test_data/README.md`).

use std::path::PathBuf;

use approx::relative_eq;
use f16_dynamics::{AeroModel, F16, NUM_CONTROLS, NUM_STATES};

/// Relative tolerance, and absolute tolerance near zero.
const TOL: f64 = 1e-10;
/// Number of output columns: 13 derivatives, nz_g, ny_g, az_ftps2, ay_ftps2.
const NUM_OUTPUTS: usize = NUM_STATES + 4;

struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn load(name: &str) -> Table {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "test_data", name]
        .iter()
        .collect();
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|f| {
                    f.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("bad number {f:?} in {name}: {e}"))
                })
                .collect::<Vec<f64>>()
        })
        .collect();
    Table { header, rows }
}

/// Largest error of the model against one golden file, scaled as the
/// tolerance is: `|got - want| / max(|want|, 1)`.
fn check(aero: AeroModel) -> f64 {
    let table = load(&format!("derivatives_{}.csv", aero.name()));
    assert_eq!(table.header.len(), NUM_STATES + NUM_CONTROLS + NUM_OUTPUTS);
    assert_eq!(table.header[0], "vt_ftps");
    assert_eq!(table.header[NUM_STATES + NUM_CONTROLS], "d_vt");
    assert_eq!(table.header.last().map(String::as_str), Some("ay_ftps2"));
    assert!(table.rows.len() >= 300, "{} rows", table.rows.len());
    let model = F16::with_aero(aero);
    let mut worst = 0.0_f64;
    let mut failures = Vec::new();
    for (row_index, row) in table.rows.iter().enumerate() {
        assert_eq!(row.len(), table.header.len(), "row {}", row_index + 1);
        let x: [f64; NUM_STATES] = std::array::from_fn(|i| row[i]);
        let u: [f64; NUM_CONTROLS] = std::array::from_fn(|i| row[NUM_STATES + i]);
        let d = model.derivatives(&x, &u);
        let mut got = [0.0; NUM_OUTPUTS];
        got[..NUM_STATES].copy_from_slice(&d.xdot);
        got[NUM_STATES..].copy_from_slice(&[d.nz_g, d.ny_g, d.az_ftps2, d.ay_ftps2]);
        let want = &row[NUM_STATES + NUM_CONTROLS..];
        for (k, (&g, &w)) in got.iter().zip(want).enumerate() {
            worst = worst.max((g - w).abs() / w.abs().max(1.0));
            if !relative_eq!(g, w, epsilon = TOL, max_relative = TOL) {
                failures.push(format!(
                    "row {} {}: got {g:e}, want {w:e}",
                    row_index + 1,
                    table.header[NUM_STATES + NUM_CONTROLS + k]
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{aero}: {} mismatches, first: {:#?}",
        failures.len(),
        &failures[..failures.len().min(20)]
    );
    println!(
        "{aero}: {} rows, max scaled error {worst:e}",
        table.rows.len()
    );
    worst
}

#[test]
fn stevens_derivatives_match_the_reference() {
    assert!(check(AeroModel::Stevens) <= TOL);
}

#[test]
fn morelli_derivatives_match_the_reference() {
    assert!(check(AeroModel::Morelli) <= TOL);
}
