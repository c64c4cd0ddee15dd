//! Numeric data of the Stevens & Lewis F-16 model as NASA publishes it.
//!
//! Every table below is transcribed from the F-16 package of the NASA
//! Engineering and Safety Center's simulation check cases (NASA/TM-2015-218675):
//! the DAVE-ML files `F16_aero.dml` ("Mod P, 2013-10-21") and `F16_prop.dml`
//! (2012-08-07), as kept in the repository `github:nasa/simupy-flight` under
//! `NESC_data/All_models/F16_package/F16_S119_source/`. The aerodynamic file
//! is E. B. Jackson's encoding of Garza & Morelli's adaptation of Stevens &
//! Lewis (NASA TM-2003-212145); the propulsion file encodes Stevens & Lewis,
//! 2nd ed. Layout and axes are those of the AeroBench set in `tables.rs`; the
//! entries that differ from it are listed in the crate's data provenance
//! section (see [`crate::aero::TableSet`]).

use super::tables::StevensData;

/// F16_aero.dml's degrees per radian, `rtd = 180 / 3.14159265`, used in the
/// sideslip factor of `C_Z` (57.29577957855229; `180 / pi` is 1.1e-9 smaller).
#[allow(
    clippy::approx_constant,
    reason = "NASA's file writes pi as 3.14159265 and its check cases use that value"
)]
const RTD: f64 = 180.0 / 3.141_592_65;

/// The NASA table set.
pub(crate) static NASA: StevensData = StevensData {
    cx: &CX,
    cz: &CZ,
    cm: &CM,
    cl: &CL,
    cn: &CN,
    dlda: &DLDA,
    dldr: &DLDR,
    dnda: &DNDA,
    dndr: &DNDR,
    damp: &DAMP,
    cz_beta_deg_per_rad: RTD,
    thrust_idle: &THRUST_IDLE,
    thrust_mil: &THRUST_MIL,
    thrust_max: &THRUST_MAX,
};

/// `CX(alpha, el)`: axial force coefficient. Rows: elevator -24, -12, 0, 12, 24 deg;
/// columns: alpha -10, -5, ..., 45 deg. NASA F16_aero.dml, function "Basic CX" (`CX_table`).
#[rustfmt::skip]
pub(crate) const CX: [[f64; 12]; 5] = [
    [-0.099, -0.081, -0.081, -0.063, -0.025, 0.044, 0.097, 0.113, 0.145, 0.167, 0.174, 0.166],
    [-0.048, -0.038, -0.04, -0.021, 0.016, 0.083, 0.127, 0.137, 0.162, 0.177, 0.179, 0.167],
    [-0.022, -0.02, -0.021, -0.004, 0.032, 0.094, 0.128, 0.13, 0.154, 0.161, 0.155, 0.138],
    [-0.04, -0.038, -0.039, -0.025, 0.006, 0.062, 0.087, 0.085, 0.1, 0.11, 0.104, 0.091],
    [-0.083, -0.073, -0.076, -0.072, -0.046, 0.012, 0.024, 0.025, 0.043, 0.053, 0.047, 0.04],
];

/// `CZ(alpha)` at zero sideslip and elevator: normal force coefficient.
/// Columns: alpha -10, -5, ..., 45 deg. NASA F16_aero.dml, function "Basic CZ" (`CZ0_table`).
#[rustfmt::skip]
pub(crate) const CZ: [f64; 12] = [0.77, 0.241, -0.1, -0.416, -0.731, -1.053, -1.366, -1.646, -1.917, -2.12, -2.248, -2.229];

/// `CM(alpha, el)`: pitching moment coefficient. Rows: elevator -24, -12, 0, 12,
/// 24 deg; columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, function "Basic Cm" (`Cm0_table`).
#[rustfmt::skip]
pub(crate) const CM: [[f64; 12]; 5] = [
    [0.205, 0.168, 0.186, 0.196, 0.213, 0.251, 0.245, 0.238, 0.252, 0.231, 0.198, 0.192],
    [0.081, 0.077, 0.107, 0.11, 0.11, 0.141, 0.127, 0.119, 0.133, 0.108, 0.081, 0.093],
    [-0.046, -0.02, -0.009, -0.005, -0.006, 0.01, 0.006, -0.001, 0.014, 0.0, -0.013, 0.032],
    [-0.174, -0.145, -0.121, -0.127, -0.129, -0.102, -0.097, -0.113, -0.087, -0.084, -0.069, -0.006],
    [-0.259, -0.202, -0.184, -0.193, -0.199, -0.15, -0.16, -0.167, -0.104, -0.076, -0.041, -0.005],
];

/// `CL(alpha, |beta|)`: rolling moment coefficient (odd in beta). Rows: |beta| 0, 5,
/// ..., 30 deg; columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, function "Basic Cl" (`Cl0_table`).
#[rustfmt::skip]
pub(crate) const CL: [[f64; 12]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-0.001, -0.004, -0.008, -0.012, -0.016, -0.022, -0.022, -0.021, -0.015, -0.008, -0.013, -0.015],
    [-0.003, -0.009, -0.017, -0.024, -0.03, -0.041, -0.045, -0.04, -0.016, -0.002, -0.01, -0.019],
    [-0.001, -0.01, -0.02, -0.03, -0.039, -0.054, -0.057, -0.054, -0.023, -0.006, -0.014, -0.027],
    [0.0, -0.01, -0.022, -0.034, -0.047, -0.06, -0.069, -0.067, -0.033, -0.036, -0.035, -0.035],
    [0.007, -0.01, -0.023, -0.034, -0.049, -0.063, -0.081, -0.079, -0.06, -0.058, -0.062, -0.059],
    [0.009, -0.011, -0.023, -0.037, -0.05, -0.068, -0.089, -0.088, -0.091, -0.076, -0.077, -0.076],
];

/// `CN(alpha, |beta|)`: yawing moment coefficient (odd in beta). Rows: |beta| 0, 5,
/// ..., 30 deg; columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, function "Basic Cn" (`Cn0_table`).
#[rustfmt::skip]
pub(crate) const CN: [[f64; 12]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.018, 0.019, 0.018, 0.019, 0.019, 0.018, 0.013, 0.007, 0.004, -0.014, -0.017, -0.033],
    [0.038, 0.042, 0.042, 0.042, 0.043, 0.039, 0.03, 0.017, 0.004, -0.035, -0.047, -0.057],
    [0.056, 0.057, 0.059, 0.058, 0.058, 0.053, 0.032, 0.012, 0.002, -0.046, -0.071, -0.073],
    [0.064, 0.077, 0.076, 0.074, 0.073, 0.057, 0.029, 0.007, 0.012, -0.034, -0.065, -0.041],
    [0.074, 0.086, 0.093, 0.089, 0.08, 0.062, 0.049, 0.022, 0.028, -0.012, -0.002, -0.013],
    [0.079, 0.09, 0.106, 0.106, 0.096, 0.08, 0.068, 0.03, 0.064, 0.015, 0.011, -0.001],
];

/// `DLDA(alpha, beta)`: rolling moment due to aileron. Rows: beta -30, -20, ..., 30 deg;
/// columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, function "dlda" (`dlda_table`).
#[rustfmt::skip]
pub(crate) const DLDA: [[f64; 12]; 7] = [
    [-0.041, -0.052, -0.053, -0.056, -0.05, -0.056, -0.082, -0.059, -0.042, -0.038, -0.027, -0.017],
    [-0.041, -0.053, -0.053, -0.053, -0.05, -0.051, -0.066, -0.043, -0.038, -0.027, -0.023, -0.016],
    [-0.042, -0.053, -0.052, -0.051, -0.049, -0.049, -0.043, -0.035, -0.026, -0.016, -0.018, -0.014],
    [-0.04, -0.052, -0.051, -0.052, -0.048, -0.048, -0.042, -0.037, -0.031, -0.026, -0.017, -0.012],
    [-0.043, -0.049, -0.048, -0.049, -0.043, -0.042, -0.042, -0.036, -0.025, -0.021, -0.016, -0.011],
    [-0.044, -0.048, -0.048, -0.047, -0.042, -0.041, -0.02, -0.028, -0.013, -0.014, -0.011, -0.01],
    [-0.043, -0.049, -0.047, -0.045, -0.042, -0.037, -0.003, -0.013, -0.01, -0.003, -0.007, -0.008],
];

/// `DLDR(alpha, beta)`: rolling moment due to rudder. Rows: beta -30, -20, ..., 30 deg;
/// columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, function "dldr" (`dldr_table`).
#[rustfmt::skip]
pub(crate) const DLDR: [[f64; 12]; 7] = [
    [0.005, 0.017, 0.014, 0.01, -0.005, 0.009, 0.019, 0.005, 0.0, -0.005, -0.011, 0.008],
    [0.007, 0.016, 0.014, 0.014, 0.013, 0.009, 0.012, 0.005, 0.0, 0.004, 0.009, 0.007],
    [0.013, 0.013, 0.011, 0.012, 0.011, 0.009, 0.008, 0.005, 0.0, 0.005, 0.003, 0.005],
    [0.018, 0.015, 0.015, 0.014, 0.014, 0.014, 0.014, 0.015, 0.013, 0.011, 0.006, 0.001],
    [0.015, 0.014, 0.013, 0.013, 0.012, 0.011, 0.011, 0.01, 0.008, 0.008, 0.007, 0.003],
    [0.021, 0.011, 0.01, 0.011, 0.01, 0.009, 0.008, 0.01, 0.006, 0.005, 0.0, 0.001],
    [0.023, 0.01, 0.011, 0.011, 0.011, 0.01, 0.008, 0.01, 0.006, 0.014, 0.02, 0.0],
];

/// `DNDA(alpha, beta)`: yawing moment due to aileron. Rows: beta -30, -20, ..., 30 deg;
/// columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, function "dnda" (`dnda_table`).
#[rustfmt::skip]
pub(crate) const DNDA: [[f64; 12]; 7] = [
    [0.001, -0.027, -0.017, -0.013, -0.012, -0.016, 0.001, 0.017, 0.011, 0.017, 0.008, 0.016],
    [0.002, -0.014, -0.016, -0.016, -0.014, -0.019, -0.021, 0.002, 0.012, 0.016, 0.015, 0.011],
    [-0.006, -0.008, -0.006, -0.006, -0.005, -0.008, -0.005, 0.007, 0.004, 0.007, 0.006, 0.006],
    [-0.011, -0.011, -0.01, -0.009, -0.008, -0.006, 0.0, 0.004, 0.007, 0.01, 0.004, 0.01],
    [-0.015, -0.015, -0.014, -0.012, -0.011, -0.008, -0.002, 0.002, 0.006, 0.012, 0.011, 0.011],
    [-0.024, -0.01, -0.004, -0.002, -0.001, 0.003, 0.014, 0.006, -0.001, 0.004, 0.004, 0.006],
    [-0.022, 0.002, -0.003, -0.005, -0.003, -0.001, -0.009, -0.009, -0.001, 0.003, -0.002, 0.001],
];

/// `DNDR(alpha, beta)`: yawing moment due to rudder. Rows: beta -30, -20, ..., 30 deg;
/// columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, function "dndr" (`dndr_table`).
#[rustfmt::skip]
pub(crate) const DNDR: [[f64; 12]; 7] = [
    [-0.018, -0.052, -0.052, -0.052, -0.054, -0.049, -0.059, -0.051, -0.03, -0.037, -0.026, -0.013],
    [-0.028, -0.051, -0.043, -0.046, -0.045, -0.049, -0.057, -0.052, -0.03, -0.033, -0.03, -0.008],
    [-0.037, -0.041, -0.038, -0.04, -0.04, -0.038, -0.037, -0.03, -0.027, -0.024, -0.019, -0.013],
    [-0.048, -0.045, -0.045, -0.045, -0.044, -0.045, -0.047, -0.048, -0.049, -0.045, -0.033, -0.016],
    [-0.043, -0.044, -0.041, -0.041, -0.04, -0.038, -0.034, -0.035, -0.035, -0.029, -0.022, -0.009],
    [-0.052, -0.034, -0.036, -0.036, -0.035, -0.028, -0.024, -0.023, -0.02, -0.016, -0.01, -0.014],
    [-0.062, -0.034, -0.027, -0.028, -0.027, -0.027, -0.023, -0.023, -0.019, -0.009, -0.025, -0.01],
];

/// Damping derivatives versus alpha. Rows, in order: CXq, CYr, CYp, CZq, Clr, Clp,
/// Cmq, Cnr, Cnp; columns: alpha -10, ..., 45 deg. NASA F16_aero.dml, functions "CXq" to "Cnp" (`CXq_table` to `Cnp_table`).
#[rustfmt::skip]
pub(crate) const DAMP: [[f64; 12]; 9] = [
    [-0.267, -0.11, 0.308, 1.34, 2.08, 2.91, 2.76, 2.05, 1.5, 1.49, 1.83, 1.21],
    [0.882, 0.852, 0.876, 0.958, 0.962, 0.974, 0.819, 0.483, 0.59, 1.21, -0.493, -1.04],
    [-0.108, -0.108, -0.188, 0.11, 0.258, 0.226, 0.344, 0.362, 0.611, 0.529, 0.298, -0.227],
    [-8.8, -25.8, -28.9, -31.4, -31.2, -30.7, -27.7, -28.2, -29.0, -29.8, -38.3, -35.3],
    [-0.126, -0.026, 0.063, 0.113, 0.208, 0.23, 0.319, 0.437, 0.68, 0.1, 0.447, -0.33],
    [-0.36, -0.359, -0.443, -0.42, -0.383, -0.375, -0.329, -0.294, -0.23, -0.21, -0.12, -0.1],
    [-7.21, -5.4, -5.23, -5.26, -6.11, -6.64, -5.69, -6.0, -6.2, -6.4, -6.6, -6.0],
    [-0.38, -0.363, -0.378, -0.386, -0.37, -0.453, -0.55, -0.582, -0.595, -0.637, -1.02, -0.84],
    [0.061, 0.052, 0.052, -0.012, -0.013, -0.024, 0.05, 0.15, 0.13, 0.158, 0.24, 0.15],
];

/// Idle thrust, lbf. Rows: Mach 0, 0.2, ..., 1.0; columns: altitude 0, 10000, ...,
/// 50000 ft. NASA F16_prop.dml, `T_IDLE table`.
#[rustfmt::skip]
pub(crate) const THRUST_IDLE: [[f64; 6]; 6] = [
    [1060.0, 670.0, 880.0, 1140.0, 1500.0, 1860.0],
    [635.0, 425.0, 690.0, 1010.0, 1330.0, 1700.0],
    [60.0, 25.0, 345.0, 755.0, 1130.0, 1525.0],
    [-1020.0, -710.0, -300.0, 350.0, 910.0, 1360.0],
    [-2700.0, -1900.0, -1300.0, -247.0, 600.0, 1100.0],
    [-3600.0, -1400.0, -595.0, -342.0, -200.0, 700.0],
];

/// Military thrust, lbf. Same axes as [`THRUST_IDLE`]. NASA F16_prop.dml, `T_MIL table`.
#[rustfmt::skip]
pub(crate) const THRUST_MIL: [[f64; 6]; 6] = [
    [12680.0, 9150.0, 6200.0, 3950.0, 2450.0, 1400.0],
    [12680.0, 9150.0, 6313.0, 4040.0, 2470.0, 1400.0],
    [12610.0, 9312.0, 6610.0, 4290.0, 2600.0, 1560.0],
    [12640.0, 9839.0, 7090.0, 4660.0, 2840.0, 1660.0],
    [12390.0, 10176.0, 7750.0, 5320.0, 3250.0, 1930.0],
    [11680.0, 9848.0, 8050.0, 6100.0, 3800.0, 2310.0],
];

/// Maximum (afterburner) thrust, lbf. Same axes as [`THRUST_IDLE`]. NASA F16_prop.dml, `T_MAX table`.
#[rustfmt::skip]
pub(crate) const THRUST_MAX: [[f64; 6]; 6] = [
    [20000.0, 15000.0, 10800.0, 7000.0, 4000.0, 2500.0],
    [21420.0, 15700.0, 11225.0, 7323.0, 4435.0, 2600.0],
    [22700.0, 16860.0, 12250.0, 8154.0, 5000.0, 2835.0],
    [24240.0, 18910.0, 13760.0, 9285.0, 5700.0, 3215.3],
    [28070.0, 21075.0, 15975.0, 11115.0, 6860.0, 3950.0],
    [28885.0, 23319.0, 18300.0, 13484.0, 8642.0, 5057.0],
];

#[cfg(test)]
mod tests {
    use super::super::tables::{AEROBENCH, StevensData};
    use super::NASA;

    /// Every `(table, row, column, AeroBench value, NASA value)` where the
    /// two sets differ numerically.
    fn differences(
        a: &StevensData,
        b: &StevensData,
    ) -> Vec<(&'static str, usize, usize, f64, f64)> {
        let mut out = Vec::new();
        let mut compare = |name: &'static str, x: &[&[f64]], y: &[&[f64]]| {
            assert_eq!(x.len(), y.len(), "{name}");
            for (i, (rx, ry)) in x.iter().zip(y).enumerate() {
                assert_eq!(rx.len(), ry.len(), "{name}");
                for (j, (&vx, &vy)) in rx.iter().zip(ry.iter()).enumerate() {
                    // Exact comparison on purpose: any difference at all
                    // (0.0 and -0.0 count as equal).
                    if (vx - vy).abs() > 0.0 {
                        out.push((name, i, j, vx, vy));
                    }
                }
            }
        };
        fn rows<const C: usize>(t: &[[f64; C]]) -> Vec<&[f64]> {
            t.iter().map(|r| &r[..]).collect()
        }
        compare("CX", &rows(a.cx), &rows(b.cx));
        compare("CZ", &[&a.cz[..]], &[&b.cz[..]]);
        compare("CM", &rows(a.cm), &rows(b.cm));
        compare("CL", &rows(a.cl), &rows(b.cl));
        compare("CN", &rows(a.cn), &rows(b.cn));
        compare("DLDA", &rows(a.dlda), &rows(b.dlda));
        compare("DLDR", &rows(a.dldr), &rows(b.dldr));
        compare("DNDA", &rows(a.dnda), &rows(b.dnda));
        compare("DNDR", &rows(a.dndr), &rows(b.dndr));
        compare("DAMP", &rows(a.damp), &rows(b.damp));
        compare("THRUST_IDLE", &rows(a.thrust_idle), &rows(b.thrust_idle));
        compare("THRUST_MIL", &rows(a.thrust_mil), &rows(b.thrust_mil));
        compare("THRUST_MAX", &rows(a.thrust_max), &rows(b.thrust_max));
        out
    }

    #[test]
    fn the_sets_differ_in_the_nine_documented_entries() {
        // (table, row, column): CZ column = alpha index (alpha 5 and 20 deg);
        // DLDR row 2 = beta -10 deg, column 8 = alpha 30 deg; DAMP row 2 =
        // CYp, row 6 = Cmq; thrust rows = Mach 0.6, 0.8, 1.0, columns =
        // altitude 0, 10000, 50000 ft.
        let expected = [
            ("CZ", 0, 3, -0.415, -0.416),
            ("CZ", 0, 6, -1.355, -1.366),
            ("DLDR", 2, 8, -0.002, 0.0),
            ("DAMP", 2, 11, -2.27, -0.227),
            ("DAMP", 6, 1, -0.54, -5.4),
            ("THRUST_IDLE", 3, 1, -170.0, -710.0),
            ("THRUST_MAX", 3, 5, 3215.0, 3215.3),
            ("THRUST_MAX", 4, 0, 26070.0, 28070.0),
            ("THRUST_MAX", 5, 0, 28886.0, 28885.0),
        ];
        assert_eq!(differences(&AEROBENCH, &NASA), expected);
        assert_eq!(differences(&NASA, &NASA), []);
    }

    #[test]
    fn the_sets_differ_in_the_sideslip_constant_of_cz() {
        assert_eq!(AEROBENCH.cz_beta_deg_per_rad.to_bits(), 57.3_f64.to_bits());
        // F16_aero.dml's check cases print `rtd` as 57.29577957855229.
        let rtd = NASA.cz_beta_deg_per_rad;
        assert!((rtd - 57.295_779_578_552_29).abs() < 1e-13, "{rtd}");
        // 180 / 3.14159265, not 180 / pi: 1.1e-9 relative apart.
        let relative = (rtd / (180.0 / std::f64::consts::PI) - 1.0).abs();
        assert!((1.1e-9..1.2e-9).contains(&relative), "{relative:e}");
    }
}
