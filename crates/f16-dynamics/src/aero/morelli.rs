//! Polynomial aerodynamics of Morelli (1998).
//!
//! E. A. Morelli, "Global Nonlinear Parametric Modeling with Application to
//! F-16 Aerodynamics", Proceedings of the 1998 American Control Conference,
//! pp. 997-1001: global multivariate polynomial fits of the F-16 wind-tunnel
//! data, valid for alpha -10..45 deg and beta -30..30 deg. All angles here are
//! in radians and the rates enter non-dimensionally (`p b / 2V`, `q cbar / 2V`,
//! `r b / 2V`). The coefficient values are those of the paper's tables, named
//! there `a0..s9`; each array below lists one group in order.

use super::stevens::Coefficients;
use crate::real::Real;

// Morelli (1998), CX0(alpha, de): a0..a6.
const A: [f64; 7] = [
    -1.943367e-2,
    2.136104e-1,
    -2.903457e-1,
    -3.348641e-3,
    -2.060504e-1,
    6.988016e-1,
    -9.035381e-1,
];
// Morelli (1998), CXq(alpha): b0..b4.
const B: [f64; 5] = [4.833383e-1, 8.644627, 1.131098e1, -7.422961e1, 6.075776e1];
// Morelli (1998), CY0(beta, da, dr): c0..c2.
const C: [f64; 3] = [-1.145916, 6.016057e-2, 1.642479e-1];
// Morelli (1998), CYp(alpha): d0..d3.
const D: [f64; 4] = [-1.006733e-1, 8.679799e-1, 4.260586, -6.923267];
// Morelli (1998), CYr(alpha): e0..e3.
const E: [f64; 4] = [8.071648e-1, 1.189633e-1, 4.177702, -9.162236];
// Morelli (1998), CZ0(alpha, beta, de): f0..f5.
const F: [f64; 6] = [
    -1.378278e-1,
    -4.211369,
    4.775187,
    -1.026225e1,
    8.399763,
    -4.354000e-1,
];
// Morelli (1998), CZq(alpha): g0..g4.
const G: [f64; 5] = [
    -3.054956e1,
    -4.132305e1,
    3.292788e2,
    -6.848038e2,
    4.080244e2,
];
// Morelli (1998), Cl0(alpha, beta): h0..h7.
const H: [f64; 8] = [
    -1.05853e-1,
    -5.776677e-1,
    -1.672435e-2,
    1.357256e-1,
    2.172952e-1,
    3.464156,
    -2.835451,
    -1.098104,
];
// Morelli (1998), Clp(alpha): i0..i3.
const I: [f64; 4] = [-4.126806e-1, -1.189974e-1, 1.247721, -7.391132e-1];
// Morelli (1998), Clr(alpha): j0..j4.
const J: [f64; 5] = [6.250437e-2, 6.067723e-1, -1.101964, 9.100087, -1.192672e1];
// Morelli (1998), Clda(alpha, beta): k0..k6.
const K: [f64; 7] = [
    -1.463144e-1,
    -4.07391e-2,
    3.253159e-2,
    4.851209e-1,
    2.978850e-1,
    -3.746393e-1,
    -3.213068e-1,
];
// Morelli (1998), Cldr(alpha, beta): l0..l6.
const L: [f64; 7] = [
    2.635729e-2,
    -2.192910e-2,
    -3.152901e-3,
    -5.817803e-2,
    4.516159e-1,
    -4.928702e-1,
    -1.579864e-2,
];
// Morelli (1998), Cm0(alpha, de): m0..m7.
const M: [f64; 8] = [
    -2.029370e-2,
    4.660702e-2,
    -6.012308e-1,
    -8.062977e-2,
    8.320429e-2,
    5.018538e-1,
    6.378864e-1,
    4.226356e-1,
];
// Morelli (1998), Cmq(alpha): n0..n5.
const N: [f64; 6] = [
    -5.19153,
    -3.554716,
    -3.598636e1,
    2.247355e2,
    -4.120991e2,
    2.411750e2,
];
// Morelli (1998), Cn0(alpha, beta): o0..o6.
const O: [f64; 7] = [
    2.993363e-1,
    6.594004e-2,
    -2.003125e-1,
    -6.233977e-2,
    -2.107885,
    2.141420,
    8.476901e-1,
];
// Morelli (1998), Cnp(alpha): p0..p4.
const P: [f64; 5] = [2.677652e-2, -3.298246e-1, 1.926178e-1, 4.013325, -4.404302];
// Morelli (1998), Cnr(alpha): q0..q2.
const Q: [f64; 3] = [-3.698756e-1, -1.167551e-1, -7.641297e-1];
// Morelli (1998), Cnda(alpha, beta): r0..r9.
const R: [f64; 10] = [
    -3.348717e-2,
    4.276655e-2,
    6.573646e-3,
    3.535831e-1,
    -1.373308,
    1.237582,
    2.302543e-1,
    -2.512876e-1,
    1.588105e-1,
    -5.199526e-1,
];
// Morelli (1998), Cndr(alpha, beta): s0..s5.
const S: [f64; 6] = [
    -8.115894e-2,
    -1.156580e-2,
    2.514167e-2,
    2.038748e-1,
    -3.337476e-1,
    1.004297e-1,
];

/// Geometry and flight condition the Morelli model needs besides the angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorelliInputs<T = f64> {
    /// Angle of attack, rad.
    pub alpha_rad: T,
    /// Sideslip, rad.
    pub beta_rad: T,
    /// Elevator, rad.
    pub elevator_rad: T,
    /// Aileron, rad.
    pub aileron_rad: T,
    /// Rudder, rad.
    pub rudder_rad: T,
    /// Body roll rate, rad/s.
    pub p_radps: T,
    /// Body pitch rate, rad/s.
    pub q_radps: T,
    /// Body yaw rate, rad/s.
    pub r_radps: T,
    /// True airspeed, ft/s.
    pub vt_ftps: T,
    /// Centre of gravity, fraction of the mean aerodynamic chord.
    pub xcg: f64,
}

/// `c[0] + c[1] x + c[2] x^2 + ...`, summed from the constant up, the
/// powers `x, x^2, ...` given (Morelli's one-variable polynomials).
#[inline(always)]
fn series<T: Real>(c: &[f64], powers: &[T; 5]) -> T {
    let mut sum = powers[0] * c[1] + c[0];
    for (k, &ck) in c.iter().enumerate().skip(2) {
        sum += powers[k - 1] * ck;
    }
    sum
}

/// Total force and moment coefficients of the Morelli model, including its
/// own rate derivatives and the centre-of-gravity transfer of `C_m` and `C_n`
/// from the reference `xcg = 0.35` (of one run, or of each run of a batch:
/// see [`crate::real`]).
#[inline(always)]
pub fn coefficients<T: Real>(input: &MorelliInputs<T>) -> Coefficients<T> {
    let MorelliInputs {
        alpha_rad: al,
        beta_rad: be,
        elevator_rad: de,
        aileron_rad: da,
        rudder_rad: dr,
        ..
    } = *input;
    // One division for the three non-dimensional rates.
    let half_over_v = T::splat(0.5) / input.vt_ftps;
    let phat = input.p_radps * super::SPAN_FT * half_over_v;
    let qhat = input.q_radps * super::CHORD_FT * half_over_v;
    let rhat = input.r_radps * super::SPAN_FT * half_over_v;

    let al2 = al * al;
    let al3 = al2 * al;
    let al4 = al3 * al;
    let al5 = al4 * al;
    let alpha = [al, al2, al3, al4, al5];
    let be2 = be * be;
    let be3 = be2 * be;
    let de2 = de * de;
    let de3 = de2 * de;

    let cx0 = al * A[1] + A[0] + de2 * A[2] + de * A[3] + al * A[4] * de + al2 * A[5] + al3 * A[6];
    let cxq = series(&B, &alpha);
    let cy0 = be * C[0] + da * C[1] + dr * C[2];
    let cyp = series(&D, &alpha);
    let cyr = series(&E, &alpha);
    let cz0 = series(&F[..5], &alpha) * (T::splat(1.0) - be2) + de * F[5];
    let czq = series(&G, &alpha);
    let cl0 = be * H[0]
        + al * H[1] * be
        + al2 * H[2] * be
        + be2 * H[3]
        + al * H[4] * be2
        + al3 * H[5] * be
        + al4 * H[6] * be
        + al2 * H[7] * be2;
    let clp = series(&I, &alpha);
    let clr = series(&J, &alpha);
    let clda =
        al * K[1] + K[0] + be * K[2] + al2 * K[3] + al * K[4] * be + al2 * K[5] * be + al3 * K[6];
    let cldr = al * L[1]
        + L[0]
        + be * L[2]
        + al * L[3] * be
        + al2 * L[4] * be
        + al3 * L[5] * be
        + be2 * L[6];
    let cm0 = al * M[1]
        + M[0]
        + de * M[2]
        + al * M[3] * de
        + de2 * M[4]
        + al2 * M[5] * de
        + de3 * M[6]
        + al * M[7] * de2;
    let cmq = series(&N, &alpha);
    let cn0 = be * O[0]
        + al * O[1] * be
        + be2 * O[2]
        + al * O[3] * be2
        + al2 * O[4] * be
        + al2 * O[5] * be2
        + al3 * O[6] * be;
    let cnp = series(&P, &alpha);
    let cnr = series(&Q, &alpha);
    let cnda = al * R[1]
        + R[0]
        + be * R[2]
        + al * R[3] * be
        + al2 * R[4] * be
        + al3 * R[5] * be
        + al2 * R[6]
        + al3 * R[7]
        + be3 * R[8]
        + al * R[9] * be3;
    let cndr = al * S[1] + S[0] + be * S[2] + al * S[3] * be + al2 * S[4] * be + al2 * S[5];

    let dxcg = super::XCG_REF - input.xcg;
    let cx = cx0 + cxq * qhat;
    let cy = cy0 + cyp * phat + cyr * rhat;
    let cz = cz0 + czq * qhat;
    let cl = cl0 + clp * phat + clr * rhat + clda * da + cldr * dr;
    let cm = cm0 + cmq * qhat + cz * dxcg;
    let cn = cn0 + cnp * phat + cnr * rhat + cnda * da + cndr * dr
        - cy * dxcg * (super::CHORD_FT / super::SPAN_FT);
    Coefficients {
        cx,
        cy,
        cz,
        cl,
        cm,
        cn,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn level(alpha_rad: f64, elevator_rad: f64) -> MorelliInputs {
        MorelliInputs {
            alpha_rad,
            beta_rad: 0.0,
            elevator_rad,
            aileron_rad: 0.0,
            rudder_rad: 0.0,
            p_radps: 0.0,
            q_radps: 0.0,
            r_radps: 0.0,
            vt_ftps: 500.0,
            xcg: super::super::XCG_REF,
        }
    }

    #[test]
    fn zero_angles_give_the_constant_terms() {
        let c = coefficients(&level(0.0, 0.0));
        assert_relative_eq!(c.cx, A[0]);
        assert_relative_eq!(c.cz, F[0]);
        assert_relative_eq!(c.cm, M[0]);
        assert_relative_eq!(c.cy, 0.0);
        assert_relative_eq!(c.cl, 0.0);
        assert_relative_eq!(c.cn, 0.0);
    }

    #[test]
    fn lift_grows_with_alpha_and_elevator_pitches_down() {
        let c0 = coefficients(&level(0.0, 0.0));
        let c1 = coefficients(&level(0.1, 0.0));
        assert!(c1.cz < c0.cz, "C_Z becomes more negative with alpha");
        let ce = coefficients(&level(0.0, 0.1));
        assert!(ce.cm < c0.cm, "trailing edge down elevator pitches down");
    }
}
