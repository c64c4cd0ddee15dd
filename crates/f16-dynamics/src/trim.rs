//! Steady-flight trim for the four orientations of the benchmark's trimmer.
//!
//! Trim is posed as bounded nonlinear least squares: find the free variables
//! `z` (throttle, elevator, aileron, rudder, alpha, and in a turn also phi and
//! theta) within their bounds that minimise `|r(z)|²`, where `r` stacks the
//! weighted state derivatives that must vanish (the benchmark's cost terms,
//! with the square roots of its weights). The solver is Levenberg-Marquardt:
//! each step minimises the local Gauss-Newton model
//! `|J dz + r|² + mu |D dz|²` subject to `lo - z <= dz <= hi - z`, a small
//! quadratic program solved by `clarabel`, then polished on the active set
//! by a Cholesky solve so the last iterations converge quadratically.
//!
//! The engine sits at its commanded power (`power = tgear(throttle)`), and
//! north, east and heading are zero. The aileron and rudder are free in every
//! condition, so that they balance the engine's gyroscopic moments whenever
//! the body rates are not zero. The sideslip is free too, except in the turn
//! where the bank is free instead and the sideslip is held at zero as in the
//! benchmark: in a pull-up the gyroscopic yawing moment cannot be balanced
//! with zero sideslip and zero side force at once. In the symmetric
//! conditions the solution has zero aileron, rudder and sideslip.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

use crate::engine::commanded_power;
use crate::error::{ParameterError, check_range};
use crate::model::F16;
use crate::state::{Control, ControlVector, NUM_STATES, State, StateVector, idx};

/// The steady flight condition to trim for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrimCondition {
    /// Wings level, zero flight-path angle (benchmark orientation 1):
    /// `theta = alpha`, `p = q = r = 0`.
    WingsLevel,
    /// Wings level with flight-path angle `gamma_rad` (orientation 2):
    /// `theta = alpha + gamma`, `p = q = r = 0`.
    Climb {
        /// Flight-path angle, rad (positive climbing).
        gamma_rad: f64,
    },
    /// Constant-altitude turn at `turn_rate_radps` (orientation 3): bank
    /// free, pitch from the level-flight constraint `tan(theta) =
    /// cos(phi) tan(alpha)` (zero sideslip), body rates `p = -w sin(theta)`,
    /// `q = w cos(theta) sin(phi)`, `r = w cos(theta) cos(phi)`.
    Turn {
        /// Turn (heading) rate `psi_dot`, rad/s (positive to the right).
        turn_rate_radps: f64,
    },
    /// Steady pull-up at pitch rate `pitch_rate_radps` (orientation 4):
    /// `theta = alpha`, `q` given, `p = r = 0`.
    PullUp {
        /// Pitch rate `theta_dot = q`, rad/s.
        pitch_rate_radps: f64,
    },
}

/// Where to trim: airspeed, altitude and condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimTarget {
    /// True airspeed, ft/s (positive).
    pub vt_ftps: f64,
    /// Altitude, ft.
    pub alt_ft: f64,
    /// The steady condition.
    pub condition: TrimCondition,
}

impl TrimTarget {
    /// Wings-level, zero flight-path trim at `vt_ftps` and `alt_ft`.
    pub fn wings_level(vt_ftps: f64, alt_ft: f64) -> Self {
        Self {
            vt_ftps,
            alt_ft,
            condition: TrimCondition::WingsLevel,
        }
    }

    /// Checks the target: `vt_ftps` in `(0, 5000]`, `alt_ft` in
    /// `[-2000, 100000]`, gamma within ±90 deg, rates finite.
    ///
    /// # Errors
    /// The first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        check_range("vt_ftps", self.vt_ftps, f64::MIN_POSITIVE, 5000.0)?;
        check_range("alt_ft", self.alt_ft, -2000.0, 100_000.0)?;
        let half_pi = std::f64::consts::FRAC_PI_2;
        match self.condition {
            TrimCondition::WingsLevel => Ok(()),
            TrimCondition::Climb { gamma_rad } => {
                check_range("gamma_rad", gamma_rad, -half_pi, half_pi)
            }
            TrimCondition::Turn { turn_rate_radps } => {
                check_range("turn_rate_radps", turn_rate_radps, -10.0, 10.0)
            }
            TrimCondition::PullUp { pitch_rate_radps } => {
                check_range("pitch_rate_radps", pitch_rate_radps, -10.0, 10.0)
            }
        }
    }
}

/// Bounds on the free variables and iteration controls of [`trim`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrimSettings {
    /// Throttle bounds. By default, this is `(0.0, 1.0)`.
    pub throttle_range: (f64, f64),
    /// Largest elevator deflection magnitude, deg. By default, this is 25.
    pub elevator_max_deg: f64,
    /// Largest aileron deflection magnitude, deg. By default, this is 21.5.
    pub aileron_max_deg: f64,
    /// Largest rudder deflection magnitude, deg. By default, this is 30.
    pub rudder_max_deg: f64,
    /// Angle-of-attack bounds, rad. By default, this is (-10 deg, 45 deg),
    /// the range of the aerodynamic data.
    pub alpha_range_rad: (f64, f64),
    /// Largest sideslip magnitude, rad (wings level, climb, pull-up). By
    /// default, this is 30 deg.
    pub beta_max_rad: f64,
    /// Largest bank magnitude in a turn, rad. By default, this is 85 deg.
    pub phi_max_rad: f64,
    /// Initial guess `(throttle, elevator_deg, alpha_rad)`. By default, this
    /// is `(0.2, 0.0, 0.0)`, the benchmark's guess. The aileron and rudder
    /// start at 0; in a turn the bank starts at the coordinated-turn bank
    /// `atan(w vt / g)`.
    pub initial_guess: (f64, f64, f64),
    /// Largest number of Levenberg-Marquardt iterations. By default, this is
    /// 100.
    pub max_iterations: usize,
    /// A trim is reported only if the residual norm `|r|` is at most this.
    /// By default, this is 1e-9.
    pub tolerance: f64,
    /// Relative central-difference step for the residual Jacobian:
    /// `h_j = step * max(|z_j|, 1)`. By default, this is 1e-6.
    pub jacobian_step: f64,
}

impl Default for TrimSettings {
    fn default() -> Self {
        Self {
            throttle_range: (0.0, 1.0),
            elevator_max_deg: 25.0,
            aileron_max_deg: 21.5,
            rudder_max_deg: 30.0,
            alpha_range_rad: ((-10.0_f64).to_radians(), 45.0_f64.to_radians()),
            beta_max_rad: 30.0_f64.to_radians(),
            phi_max_rad: 85.0_f64.to_radians(),
            initial_guess: (0.2, 0.0, 0.0),
            max_iterations: 100,
            tolerance: 1e-9,
            jacobian_step: 1e-6,
        }
    }
}

impl TrimSettings {
    /// Checks every field: ranges ordered and finite, magnitudes positive,
    /// the initial guess finite, the tolerance and step positive.
    ///
    /// # Errors
    /// The first invalid field.
    pub fn validate(&self) -> Result<(), ParameterError> {
        let ordered = |field, (lower, upper): (f64, f64)| {
            if lower < upper && lower.is_finite() && upper.is_finite() {
                Ok(())
            } else {
                Err(ParameterError::EmptyRange {
                    field,
                    lower,
                    upper,
                })
            }
        };
        ordered("throttle_range", self.throttle_range)?;
        ordered("alpha_range_rad", self.alpha_range_rad)?;
        check_range("elevator_max_deg", self.elevator_max_deg, 1e-6, 90.0)?;
        check_range("aileron_max_deg", self.aileron_max_deg, 1e-6, 90.0)?;
        check_range("rudder_max_deg", self.rudder_max_deg, 1e-6, 90.0)?;
        check_range("beta_max_rad", self.beta_max_rad, 1e-6, 1.57)?;
        check_range("phi_max_rad", self.phi_max_rad, 1e-6, 1.57)?;
        let (t, e, a) = self.initial_guess;
        check_range("initial_guess.throttle", t, -10.0, 10.0)?;
        check_range("initial_guess.elevator_deg", e, -90.0, 90.0)?;
        check_range("initial_guess.alpha_rad", a, -1.57, 1.57)?;
        check_range("tolerance", self.tolerance, f64::MIN_POSITIVE, 1.0)?;
        check_range("jacobian_step", self.jacobian_step, 1e-12, 1e-2)?;
        if self.max_iterations == 0 {
            return Err(ParameterError::OutOfRange {
                field: "max_iterations",
                value: 0.0,
                min: 1.0,
                max: f64::MAX,
            });
        }
        Ok(())
    }
}

/// Names of the free variables, in the order of the decision vector, for
/// the wings-level, climb and pull-up conditions.
pub const TRIM_VARIABLES: [&str; 6] = [
    "throttle",
    "elevator_deg",
    "aileron_deg",
    "rudder_deg",
    "alpha_rad",
    "beta_rad",
];
/// Names of the free variables, in the order of the decision vector, for
/// the constant-altitude turn (sideslip held at zero, as in the benchmark;
/// the pitch follows from the level-flight constraint).
pub const TURN_TRIM_VARIABLES: [&str; 6] = [
    "throttle",
    "elevator_deg",
    "aileron_deg",
    "rudder_deg",
    "alpha_rad",
    "phi_rad",
];

/// A trimmed flight condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Trim {
    /// The equilibrium state.
    pub state: State,
    /// The equilibrium controls.
    pub control: Control,
    /// Norm of the weighted residual vector at the solution.
    pub residual_norm: f64,
    /// Levenberg-Marquardt iterations taken (Jacobian evaluations).
    pub iterations: usize,
    /// Free variables that ended on a bound (names from [`TRIM_VARIABLES`] or
    /// [`TURN_TRIM_VARIABLES`]).
    pub active_bounds: Vec<&'static str>,
}

impl Trim {
    /// The equilibrium state as an array.
    pub fn x(&self) -> StateVector {
        self.state.to_array()
    }

    /// The equilibrium controls as an array.
    pub fn u(&self) -> ControlVector {
        self.control.to_array()
    }
}

/// Why [`trim`] found no equilibrium.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrimError {
    /// The target or the settings are invalid.
    #[error(transparent)]
    Parameter(#[from] ParameterError),
    /// The residual could not be driven to zero because a free variable is
    /// held at its bound: the condition needs more than that control (or
    /// angle) can give.
    #[error(
        "no trim: {variable} is held at its bound {bound} and the residual norm stays at {residual_norm:e}"
    )]
    BoundActive {
        /// Name of the variable (from [`TRIM_VARIABLES`] or
        /// [`TURN_TRIM_VARIABLES`]); the first one if several are at a bound.
        variable: &'static str,
        /// The bound it sits on.
        bound: f64,
        /// Residual norm at the best point found.
        residual_norm: f64,
        /// All variables at a bound.
        all_active: Vec<&'static str>,
    },
    /// The iteration stalled or ran out of iterations with no bound active.
    #[error("no trim after {iterations} iterations: residual norm {residual_norm:e}")]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// Residual norm at the best point found.
        residual_norm: f64,
    },
    /// A quadratic subproblem failed in `clarabel`.
    #[error("box-constrained QP step failed in iteration {iteration}: {status}")]
    QpFailed {
        /// The iteration.
        iteration: usize,
        /// Clarabel's status or error, as text.
        status: String,
    },
}

/// The trim problem: free variables, bounds and residuals.
struct Problem<'a> {
    model: &'a F16,
    target: TrimTarget,
    names: &'static [&'static str],
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Problem<'_> {
    fn n(&self) -> usize {
        self.lo.len()
    }

    /// State and control for the decision vector `z`.
    fn point(&self, z: &[f64]) -> (StateVector, ControlVector) {
        let u = [z[0], z[1], z[2], z[3]];
        let alpha = z[4];
        let mut x = [0.0; NUM_STATES];
        x[idx::VT] = self.target.vt_ftps;
        x[idx::ALPHA] = alpha;
        x[idx::ALT] = self.target.alt_ft;
        x[idx::POWER] = commanded_power(u[idx::THROTTLE]);
        if !matches!(self.target.condition, TrimCondition::Turn { .. }) {
            x[idx::BETA] = z[5];
        }
        match self.target.condition {
            TrimCondition::WingsLevel => x[idx::THETA] = alpha,
            TrimCondition::Climb { gamma_rad } => x[idx::THETA] = alpha + gamma_rad,
            TrimCondition::PullUp { pitch_rate_radps } => {
                x[idx::THETA] = alpha;
                x[idx::Q] = pitch_rate_radps;
            }
            TrimCondition::Turn { turn_rate_radps: w } => {
                // Zero climb rate with zero sideslip (Stevens & Lewis, the
                // rate-of-climb constraint with gamma = 0).
                let phi = z[5];
                let theta = (phi.cos() * alpha.sin()).atan2(alpha.cos());
                x[idx::PHI] = phi;
                x[idx::THETA] = theta;
                x[idx::P] = -w * theta.sin();
                x[idx::Q] = w * theta.cos() * phi.sin();
                x[idx::R] = w * theta.cos() * phi.cos();
            }
        }
        (x, u)
    }

    /// Weighted residuals: the square roots of the benchmark's cost weights
    /// times the derivatives that must vanish.
    fn residual(&self, z: &[f64]) -> Vec<f64> {
        let (x, u) = self.point(z);
        let d = self.model.state_derivative(&x, &u);
        let s10 = 10.0_f64.sqrt();
        let s500 = 500.0_f64.sqrt();
        let vt = self.target.vt_ftps;
        match self.target.condition {
            TrimCondition::WingsLevel => [idx::VT, idx::ALPHA, idx::BETA, idx::P, idx::Q, idx::R]
                .iter()
                .map(|&i| 10.0 * d[i])
                .collect(),
            TrimCondition::Climb { gamma_rad } => vec![
                s500 * (d[idx::ALT] - vt * gamma_rad.sin()),
                d[idx::VT],
                10.0 * d[idx::ALPHA],
                10.0 * d[idx::BETA],
                s10 * d[idx::P],
                s10 * d[idx::Q],
                s10 * d[idx::R],
            ],
            TrimCondition::Turn { turn_rate_radps } => vec![
                d[idx::VT],
                10.0 * d[idx::ALPHA],
                10.0 * d[idx::BETA],
                10.0 * d[idx::ALT],
                s10 * d[idx::P],
                s10 * d[idx::Q],
                s10 * d[idx::R],
                s500 * (d[idx::PSI] - turn_rate_radps),
            ],
            TrimCondition::PullUp { pitch_rate_radps } => vec![
                s500 * (d[idx::THETA] - pitch_rate_radps),
                d[idx::VT],
                10.0 * d[idx::ALPHA],
                10.0 * d[idx::BETA],
                s10 * d[idx::P],
                s10 * d[idx::Q],
                s10 * d[idx::R],
            ],
        }
    }

    /// Central-difference Jacobian of the residuals.
    fn jacobian(&self, z: &[f64], step: f64) -> DMatrix<f64> {
        let n = self.n();
        let mut columns = Vec::with_capacity(n);
        let mut zp = z.to_vec();
        for j in 0..n {
            let h = step * z[j].abs().max(1.0);
            zp[j] = z[j] + h;
            let plus = self.residual(&zp);
            zp[j] = z[j] - h;
            let minus = self.residual(&zp);
            // Divide by the represented difference, not by 2h.
            let dz = (z[j] + h) - (z[j] - h);
            zp[j] = z[j];
            columns.push(DVector::from_iterator(
                plus.len(),
                plus.iter().zip(&minus).map(|(p, m)| (p - m) / dz),
            ));
        }
        DMatrix::from_columns(&columns)
    }

    /// Names of the variables within a relative 1e-9 of a bound, with the bound.
    fn active(&self, z: &[f64]) -> Vec<(&'static str, f64)> {
        (0..self.n())
            .filter_map(|j| {
                let margin = 1e-9 * (self.hi[j] - self.lo[j]);
                if z[j] <= self.lo[j] + margin {
                    Some((self.names[j], self.lo[j]))
                } else if z[j] >= self.hi[j] - margin {
                    Some((self.names[j], self.hi[j]))
                } else {
                    None
                }
            })
            .collect()
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Minimises `dz' H dz / 2 + g' dz` subject to `lo <= dz <= hi` with
/// clarabel (`P` = upper triangle of `H`, `A = [I; -I]`, `b = [hi; -lo]`,
/// nonnegative cone), then re-solves the free variables exactly on the
/// active set found.
///
/// Near convergence `g` is tiny, so the QP is first scaled: `dz = nu D^-1 y`
/// with `D = sqrt(diag H)` and `nu` the length of the unconstrained Newton
/// step, which makes the scaled Hessian unit-diagonal and the unconstrained
/// solution of unit size.
fn box_qp(
    h: &DMatrix<f64>,
    g: &DVector<f64>,
    lo: &[f64],
    hi: &[f64],
    iteration: usize,
) -> Result<DVector<f64>, TrimError> {
    let n = g.len();
    if g.iter().all(|v| *v == 0.0) {
        return Ok(DVector::zeros(n));
    }
    let d: Vec<f64> = (0..n).map(|j| h[(j, j)].max(1e-300).sqrt()).collect();
    let hs = DMatrix::from_fn(n, n, |i, j| h[(i, j)] / (d[i] * d[j]));
    let gs = DVector::from_fn(n, |i, _| g[i] / d[i]);
    let newton_len = hs
        .clone()
        .cholesky()
        .map(|c| c.solve(&gs).norm())
        .unwrap_or_else(|| gs.norm())
        .max(1e-300);
    let nu = newton_len;
    // Bounds in scaled units; beyond 1e8 Newton-step lengths they are inactive.
    let big = 1e8;
    let y_lo: Vec<f64> = (0..n).map(|j| (lo[j] * d[j] / nu).max(-big)).collect();
    let y_hi: Vec<f64> = (0..n).map(|j| (hi[j] * d[j] / nu).min(big)).collect();

    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..n {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(hs[(i, j)]);
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(n, n, colptr, rowval, nzval);
    let a = CscMatrix::new(
        2 * n,
        n,
        (0..=n).map(|j| 2 * j).collect(),
        (0..n).flat_map(|j| [j, n + j]).collect(),
        (0..n).flat_map(|_| [1.0, -1.0]).collect(),
    );
    let b: Vec<f64> = y_hi
        .iter()
        .copied()
        .chain(y_lo.iter().map(|l| -l))
        .collect();
    let cones = [SupportedConeT::NonnegativeConeT(2 * n)];
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let q: Vec<f64> = gs.iter().map(|v| v / nu).collect();
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| TrimError::QpFailed {
            iteration,
            status: e.to_string(),
        })?;
    solver.solve();
    let status = solver.solution.status;
    let usable = matches!(
        status,
        SolverStatus::Solved | SolverStatus::AlmostSolved | SolverStatus::InsufficientProgress
    ) && solver.solution.x.iter().all(|v| v.is_finite());
    if !usable {
        return Err(TrimError::QpFailed {
            iteration,
            status: format!("{status:?}"),
        });
    }
    let unscaled: Vec<f64> = (0..n).map(|j| solver.solution.x[j] * nu / d[j]).collect();
    let mut dz: Vec<f64> = unscaled
        .iter()
        .zip(lo.iter().zip(hi))
        .map(|(&v, (&l, &u))| v.clamp(l, u))
        .collect();

    // Active-set polish: pin the variables clarabel put on a bound, solve the
    // reduced Newton system for the others, keep it if it stays feasible.
    let at_bound: Vec<bool> = (0..n)
        .map(|j| {
            let margin = 1e-7 * (hi[j] - lo[j]).max(1e-300);
            dz[j] <= lo[j] + margin || dz[j] >= hi[j] - margin
        })
        .collect();
    for j in 0..n {
        if at_bound[j] {
            dz[j] = if dz[j] - lo[j] < hi[j] - dz[j] {
                lo[j]
            } else {
                hi[j]
            };
        }
    }
    let free: Vec<usize> = (0..n).filter(|&j| !at_bound[j]).collect();
    if !free.is_empty() {
        let hf = DMatrix::from_fn(free.len(), free.len(), |a, b| h[(free[a], free[b])]);
        let rhs = DVector::from_fn(free.len(), |a, _| {
            let i = free[a];
            -g[i]
                - (0..n)
                    .filter(|&j| at_bound[j])
                    .map(|j| h[(i, j)] * dz[j])
                    .sum::<f64>()
        });
        if let Some(chol) = hf.cholesky() {
            let sol = chol.solve(&rhs);
            let feasible = free
                .iter()
                .zip(sol.iter())
                .all(|(&j, &v)| v.is_finite() && v >= lo[j] && v <= hi[j]);
            if feasible {
                for (&j, &v) in free.iter().zip(sol.iter()) {
                    dz[j] = v;
                }
            }
        }
    }
    Ok(DVector::from_vec(dz))
}

/// Trims `model` at `target`.
///
/// Returns the equilibrium, the residual norm, the iterations and the
/// variables left on a bound.
///
/// # Errors
/// [`TrimError::Parameter`] for an invalid target or settings;
/// [`TrimError::BoundActive`] when the residual stays above
/// `settings.tolerance` with a variable on its bound (for example throttle
/// at 1 when the speed is too high); [`TrimError::NoConvergence`] when it
/// stays above with no bound active; [`TrimError::QpFailed`] when a QP step
/// fails.
pub fn trim(model: &F16, target: &TrimTarget, settings: &TrimSettings) -> Result<Trim, TrimError> {
    target.validate()?;
    settings.validate()?;
    let (t_lo, t_hi) = settings.throttle_range;
    let (a_lo, a_hi) = settings.alpha_range_rad;
    let mut lo = vec![
        t_lo,
        -settings.elevator_max_deg,
        -settings.aileron_max_deg,
        -settings.rudder_max_deg,
        a_lo,
    ];
    let mut hi = vec![
        t_hi,
        settings.elevator_max_deg,
        settings.aileron_max_deg,
        settings.rudder_max_deg,
        a_hi,
    ];
    let (g_throttle, g_elevator, g_alpha) = settings.initial_guess;
    let mut z = vec![g_throttle, g_elevator, 0.0, 0.0, g_alpha];
    let names: &'static [&'static str] =
        if let TrimCondition::Turn { turn_rate_radps } = target.condition {
            lo.push(-settings.phi_max_rad);
            hi.push(settings.phi_max_rad);
            let bank = (turn_rate_radps * target.vt_ftps / crate::model::G_FTPS2).atan();
            z.push(bank);
            &TURN_TRIM_VARIABLES
        } else {
            lo.push(-settings.beta_max_rad);
            hi.push(settings.beta_max_rad);
            z.push(0.0);
            &TRIM_VARIABLES
        };
    for ((v, &l), &u) in z.iter_mut().zip(&lo).zip(&hi) {
        *v = v.clamp(l, u);
    }
    let problem = Problem {
        model,
        target: *target,
        names,
        lo,
        hi,
    };

    let mut r = problem.residual(&z);
    let mut r_norm = norm(&r);
    let mut iterations = 0;
    let mut mu = 0.0;
    let floor = 1e-300;
    while iterations < settings.max_iterations && r_norm > 1e-3 * settings.tolerance {
        iterations += 1;
        let j = problem.jacobian(&z, settings.jacobian_step);
        let rv = DVector::from_column_slice(&r);
        let jtj = j.transpose() * &j;
        let jtr = j.transpose() * &rv;
        let diag_max = jtj.diagonal().max().max(floor);
        if iterations == 1 {
            mu = 1e-8 * diag_max;
        }
        let step_lo: Vec<f64> = problem.lo.iter().zip(&z).map(|(l, v)| l - v).collect();
        let step_hi: Vec<f64> = problem.hi.iter().zip(&z).map(|(u, v)| u - v).collect();
        let mut accepted = false;
        for _ in 0..40 {
            let mut h = jtj.clone();
            for k in 0..h.nrows() {
                h[(k, k)] += mu * jtj[(k, k)].max(1e-12 * diag_max);
            }
            let dz = box_qp(&h, &jtr, &step_lo, &step_hi, iterations)?;
            let z_new: Vec<f64> = z
                .iter()
                .zip(dz.iter())
                .zip(problem.lo.iter().zip(&problem.hi))
                .map(|((v, d), (l, u))| (v + d).clamp(*l, *u))
                .collect();
            let r_new = problem.residual(&z_new);
            let r_new_norm = norm(&r_new);
            let predicted = norm((&j * &dz + &rv).as_slice());
            let gain = r_norm * r_norm - predicted * predicted;
            let actual = r_norm * r_norm - r_new_norm * r_new_norm;
            if r_new_norm.is_finite() && actual > 0.0 {
                let rho = if gain > 0.0 { actual / gain } else { 1.0 };
                mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                z = z_new;
                r = r_new;
                r_norm = r_new_norm;
                accepted = true;
                break;
            }
            mu = (mu * 4.0).max(1e-12 * diag_max);
        }
        if !accepted {
            break;
        }
    }

    let active = problem.active(&z);
    let converged = r_norm <= settings.tolerance; // false for NaN
    if !converged {
        return Err(match active.first() {
            Some(&(variable, bound)) => TrimError::BoundActive {
                variable,
                bound,
                residual_norm: r_norm,
                all_active: active.iter().map(|a| a.0).collect(),
            },
            None => TrimError::NoConvergence {
                iterations,
                residual_norm: r_norm,
            },
        });
    }
    let (x, u) = problem.point(&z);
    Ok(Trim {
        state: State::from_array(&x),
        control: Control::from_array(&u),
        residual_norm: r_norm,
        iterations,
        active_bounds: active.iter().map(|a| a.0).collect(),
    })
}
