//! Numerical linearization: `A, B, C, D` of `xdot = A dx + B du`,
//! `y = C dx + D du` at any state and control.
//!
//! The Jacobians are central differences with one Richardson extrapolation
//! (`(4 D(h/2) - D(h)) / 3`, error of order `h^4`), with the step
//! `h_j = relative_step * max(|z_j|, 1)` for each state or control `z_j` and
//! the represented difference `(z + h) - (z - h)` as divisor. Near a table
//! breakpoint (alpha multiples of 5 deg, elevator multiples of 12 deg, ...)
//! the model is only piecewise smooth and the result is a mixture of the
//! one-sided slopes.
//!
//! Matrices are nalgebra fixed-size `SMatrix` values: the sizes are fixed by
//! the model (13 states, 4 controls, 10 outputs), so they live on the stack
//! and their shapes are checked at compile time.

use nalgebra::SMatrix;

use crate::error::{ParameterError, check_range};
use crate::model::{ACCEL_ARM_FT, Derivatives, F16, G_FTPS2};
use crate::state::{ControlVector, NUM_CONTROLS, NUM_STATES, StateVector, idx};

/// Number of outputs of the benchmark's output vector.
pub const NUM_OUTPUTS: usize = 10;

/// Names of the outputs, in the order of the rows of `C` and `D`: the
/// benchmark's `y = [Az, q, alpha, theta, vt, Ay, p, r, beta, phi]`.
pub const OUTPUT_NAMES: [&str; NUM_OUTPUTS] = [
    "az_g",
    "q_radps",
    "alpha_rad",
    "theta_rad",
    "vt_ftps",
    "ay_g",
    "p_radps",
    "r_radps",
    "beta_rad",
    "phi_rad",
];

/// Positions in the output vector.
pub mod out {
    /// Normal acceleration, g, positive up (`-az / accel_scale`).
    pub const AZ: usize = 0;
    /// Pitch rate.
    pub const Q: usize = 1;
    /// Angle of attack.
    pub const ALPHA: usize = 2;
    /// Pitch angle.
    pub const THETA: usize = 3;
    /// True airspeed, ft/s.
    pub const VT: usize = 4;
    /// Lateral acceleration, g, positive right (`ay / accel_scale`).
    pub const AY: usize = 5;
    /// Roll rate.
    pub const P: usize = 6;
    /// Yaw rate.
    pub const R: usize = 7;
    /// Sideslip.
    pub const BETA: usize = 8;
    /// Roll angle.
    pub const PHI: usize = 9;
}

/// Conventions of the output matrices `C` and `D`.
///
/// The defaults reproduce the benchmark's `jacobFun` + `getLinF16`, on which
/// its LQR gains were designed: the `Az` row is `d(az)/dx / -32.2` and the
/// `Ay` row `d(ay)/dx / 32.2` (32.2, not the model's 32.17), with `ay`
/// including the accelerometer's 15 ft lever arm; the angle and rate
/// selector rows carry `57.3 * pi / 180 = 1.0000737` (57.3 deg/rad converted
/// back with `pi / 180`), not 1; the `vt` row is exactly 1.
/// [`OutputOptions::exact`] gives the physically exact alternative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputOptions {
    /// Divisor turning the accelerations (ft/s²) into the `Az`, `Ay` outputs
    /// (g). By default, this is 32.2 (the benchmark's value).
    pub accel_scale_ftps2: f64,
    /// Entry of the selector rows `q, alpha, theta, p, r, beta, phi`. By
    /// default, this is `57.3 * pi / 180` (the benchmark's value).
    pub selector_gain: f64,
    /// Whether `Ay` is measured at the accelerometer, 15 ft ahead of the
    /// centre of gravity (adds `15 * rdot`). By default, this is `true`, as
    /// in the benchmark's model function; `Az` always includes the arm.
    pub ay_lever_arm: bool,
}

impl Default for OutputOptions {
    fn default() -> Self {
        Self::benchmark()
    }
}

impl OutputOptions {
    /// The benchmark's conventions (the default).
    pub fn benchmark() -> Self {
        Self {
            accel_scale_ftps2: 32.2,
            selector_gain: 57.3 * std::f64::consts::PI / 180.0,
            ay_lever_arm: true,
        }
    }

    /// Physically exact conventions: the model's g = 32.17 ft/s² and unit
    /// selector rows.
    pub fn exact() -> Self {
        Self {
            accel_scale_ftps2: G_FTPS2,
            selector_gain: 1.0,
            ay_lever_arm: true,
        }
    }
}

/// Settings of [`linearize`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearizeSettings {
    /// Relative finite-difference step (see the module docs), in
    /// `[1e-10, 1e-2]`. By default, this is 1e-4.
    pub relative_step: f64,
    /// Output conventions. By default, this is
    /// [`OutputOptions::benchmark`].
    pub outputs: OutputOptions,
}

impl Default for LinearizeSettings {
    fn default() -> Self {
        Self {
            relative_step: 1e-4,
            outputs: OutputOptions::benchmark(),
        }
    }
}

impl LinearizeSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field out of range: `relative_step` outside
    /// `[1e-10, 1e-2]`, `outputs.accel_scale_ftps2` outside `[1, 100]`,
    /// `outputs.selector_gain` outside `[1e-6, 1e6]`.
    pub fn validate(&self) -> Result<(), ParameterError> {
        check_range("relative_step", self.relative_step, 1e-10, 1e-2)?;
        check_range(
            "outputs.accel_scale_ftps2",
            self.outputs.accel_scale_ftps2,
            1.0,
            100.0,
        )?;
        check_range(
            "outputs.selector_gain",
            self.outputs.selector_gain,
            1e-6,
            1e6,
        )
    }
}

/// A linear model at an operating point.
///
/// Units: states and controls as in [`crate::State`] and [`crate::Control`]
/// (so the surface columns of `B` and `D` are per degree, as in the
/// benchmark); outputs as in [`OUTPUT_NAMES`] and [`OutputOptions`].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    /// The state the model is linearized at.
    pub x0: StateVector,
    /// The control the model is linearized at.
    pub u0: ControlVector,
    /// `d xdot / d x`, 13×13.
    pub a: SMatrix<f64, NUM_STATES, NUM_STATES>,
    /// `d xdot / d u`, 13×4.
    pub b: SMatrix<f64, NUM_STATES, NUM_CONTROLS>,
    /// `d y / d x`, 10×13.
    pub c: SMatrix<f64, NUM_OUTPUTS, NUM_STATES>,
    /// `d y / d u`, 10×4.
    pub d: SMatrix<f64, NUM_OUTPUTS, NUM_CONTROLS>,
    /// Jacobian of the model's accelerometer outputs
    /// `[nz_g, ny_g, az_ftps2, ay_ftps2]` (see [`Derivatives`]) with respect
    /// to the state, 4×13, independent of [`OutputOptions`].
    pub c_accel: SMatrix<f64, 4, NUM_STATES>,
    /// The same with respect to the controls, 4×4.
    pub d_accel: SMatrix<f64, 4, NUM_CONTROLS>,
}

/// The model's outputs that need differentiating: 13 derivatives, then
/// `nz_g, ny_g, az_ftps2, ay_ftps2`, then `ay` without the lever arm.
const NUM_F: usize = NUM_STATES + 5;

fn outputs(d: &Derivatives) -> [f64; NUM_F] {
    let mut f = [0.0; NUM_F];
    f[..NUM_STATES].copy_from_slice(&d.xdot);
    f[NUM_STATES] = d.nz_g;
    f[NUM_STATES + 1] = d.ny_g;
    f[NUM_STATES + 2] = d.az_ftps2;
    f[NUM_STATES + 3] = d.ay_ftps2;
    f[NUM_STATES + 4] = d.ay_ftps2 - ACCEL_ARM_FT * d.xdot[idx::R];
    f
}

/// Central difference of `f` along one variable `z` (with the others fixed
/// by the closure) at step `h`.
fn central(eval: &impl Fn(f64) -> [f64; NUM_F], z: f64, h: f64) -> [f64; NUM_F] {
    let (zp, zm) = (z + h, z - h);
    let (fp, fm) = (eval(zp), eval(zm));
    let dz = zp - zm;
    std::array::from_fn(|i| (fp[i] - fm[i]) / dz)
}

/// Richardson-extrapolated central difference.
fn derivative(eval: &impl Fn(f64) -> [f64; NUM_F], z: f64, rel: f64) -> [f64; NUM_F] {
    let h = rel * z.abs().max(1.0);
    let coarse = central(eval, z, h);
    let fine = central(eval, z, 0.5 * h);
    std::array::from_fn(|i| (4.0 * fine[i] - coarse[i]) / 3.0)
}

/// Central-difference Jacobians of the state derivative with respect to the
/// states and the controls at one step, without extrapolation: the
/// reference against which [`linearize`] is checked.
/// `relative_step` as in [`LinearizeSettings`].
pub fn central_difference_jacobians(
    model: &F16,
    x: &StateVector,
    u: &ControlVector,
    relative_step: f64,
) -> (
    SMatrix<f64, NUM_STATES, NUM_STATES>,
    SMatrix<f64, NUM_STATES, NUM_CONTROLS>,
) {
    let mut a = SMatrix::<f64, NUM_STATES, NUM_STATES>::zeros();
    let mut b = SMatrix::<f64, NUM_STATES, NUM_CONTROLS>::zeros();
    for j in 0..NUM_STATES {
        let eval = |v: f64| {
            let mut xp = *x;
            xp[j] = v;
            outputs(&model.derivatives(&xp, u))
        };
        let col = central(&eval, x[j], relative_step * x[j].abs().max(1.0));
        for (i, v) in col.iter().take(NUM_STATES).enumerate() {
            a[(i, j)] = *v;
        }
    }
    for j in 0..NUM_CONTROLS {
        let eval = |v: f64| {
            let mut up = *u;
            up[j] = v;
            outputs(&model.derivatives(x, &up))
        };
        let col = central(&eval, u[j], relative_step * u[j].abs().max(1.0));
        for (i, v) in col.iter().take(NUM_STATES).enumerate() {
            b[(i, j)] = *v;
        }
    }
    (a, b)
}

/// Linearizes `model` at state `x` and control `u`.
///
/// # Errors
/// [`ParameterError::OutOfRange`] for invalid settings or a non-finite entry
/// of `x` or `u` (named by its state or control name).
pub fn linearize(
    model: &F16,
    x: &StateVector,
    u: &ControlVector,
    settings: &LinearizeSettings,
) -> Result<LinearModel, ParameterError> {
    settings.validate()?;
    for (i, v) in x.iter().enumerate() {
        check_range(idx::STATE_NAMES[i], *v, f64::MIN, f64::MAX)?;
    }
    for (i, v) in u.iter().enumerate() {
        check_range(idx::CONTROL_NAMES[i], *v, f64::MIN, f64::MAX)?;
    }
    let rel = settings.relative_step;
    let opts = settings.outputs;
    let mut lin = LinearModel {
        x0: *x,
        u0: *u,
        a: SMatrix::zeros(),
        b: SMatrix::zeros(),
        c: SMatrix::zeros(),
        d: SMatrix::zeros(),
        c_accel: SMatrix::zeros(),
        d_accel: SMatrix::zeros(),
    };
    // Row of the (lever-arm-aware) ay among the differentiated outputs.
    let ay_row = if opts.ay_lever_arm {
        NUM_STATES + 3
    } else {
        NUM_STATES + 4
    };
    for j in 0..NUM_STATES {
        let eval = |v: f64| {
            let mut xp = *x;
            xp[j] = v;
            outputs(&model.derivatives(&xp, u))
        };
        let col = derivative(&eval, x[j], rel);
        for (i, v) in col.iter().take(NUM_STATES).enumerate() {
            lin.a[(i, j)] = *v;
        }
        for k in 0..4 {
            lin.c_accel[(k, j)] = col[NUM_STATES + k];
        }
        lin.c[(out::AZ, j)] = col[NUM_STATES + 2] / -opts.accel_scale_ftps2;
        lin.c[(out::AY, j)] = col[ay_row] / opts.accel_scale_ftps2;
    }
    for j in 0..NUM_CONTROLS {
        let eval = |v: f64| {
            let mut up = *u;
            up[j] = v;
            outputs(&model.derivatives(x, &up))
        };
        let col = derivative(&eval, u[j], rel);
        for (i, v) in col.iter().take(NUM_STATES).enumerate() {
            lin.b[(i, j)] = *v;
        }
        for k in 0..4 {
            lin.d_accel[(k, j)] = col[NUM_STATES + k];
        }
        lin.d[(out::AZ, j)] = col[NUM_STATES + 2] / -opts.accel_scale_ftps2;
        lin.d[(out::AY, j)] = col[ay_row] / opts.accel_scale_ftps2;
    }
    for (row, state) in [
        (out::Q, idx::Q),
        (out::ALPHA, idx::ALPHA),
        (out::THETA, idx::THETA),
        (out::P, idx::P),
        (out::R, idx::R),
        (out::BETA, idx::BETA),
        (out::PHI, idx::PHI),
    ] {
        lin.c[(row, state)] = opts.selector_gain;
    }
    lin.c[(out::VT, idx::VT)] = 1.0;
    Ok(lin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn conventions_follow_the_options() {
        let x = [
            502.0, 0.0389, 0.0, 0.0, 0.0389, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, 9.0567,
        ];
        let u = [0.1395, -0.7496, 0.0, 0.0];
        let model = F16::default();
        let bench = linearize(&model, &x, &u, &LinearizeSettings::default());
        let exact = linearize(
            &model,
            &x,
            &u,
            &LinearizeSettings {
                outputs: OutputOptions::exact(),
                ..LinearizeSettings::default()
            },
        );
        let (Ok(bench), Ok(exact)) = (bench, exact) else {
            panic!("linearization failed");
        };
        assert_relative_eq!(bench.c[(out::Q, idx::Q)], 1.000_073_6, max_relative = 1e-7);
        assert_relative_eq!(exact.c[(out::Q, idx::Q)], 1.0);
        assert_relative_eq!(bench.c[(out::VT, idx::VT)], 1.0);
        for j in 0..NUM_STATES {
            assert_relative_eq!(
                bench.c[(out::AZ, j)] * -32.2,
                bench.c_accel[(2, j)],
                max_relative = 1e-12,
                epsilon = 1e-14
            );
            assert_relative_eq!(
                exact.c[(out::AZ, j)] * G_FTPS2,
                bench.c[(out::AZ, j)] * 32.2,
                max_relative = 1e-12,
                epsilon = 1e-14
            );
        }
        assert!(
            linearize(
                &model,
                &[f64::NAN; NUM_STATES],
                &u,
                &LinearizeSettings::default()
            )
            .is_err()
        );
    }
}
