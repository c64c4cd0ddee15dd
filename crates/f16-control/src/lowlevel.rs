//! The benchmark's low-level controller: LQR state feedback with integral
//! action around an equilibrium, longitudinal and lateral loops decoupled,
//! and the 16-state closed loop (13 aircraft states + 3 integrators).
//!
//! # Control law
//! With the deviation `dx = x - x_eq` (aircraft states only) and the
//! integrator states `(int_e_Nz, int_e_ps, int_e_Nyr)`, the feedback vector
//! is
//!
//! `x_ctrl = (d_alpha, q, int_e_Nz, beta, p, r, int_e_ps, int_e_Nyr)`
//!
//! and the surfaces (deg) are
//!
//! `elevator = u_eq,el - K_long . (d_alpha, q, int_e_Nz)`,
//! `[aileron, rudder] = u_eq,(ail,rud) - K_lat . (beta, p, r, int_e_ps, int_e_Nyr)`;
//!
//! the throttle is the autopilot's throttle reference **plus** the
//! equilibrium throttle (the benchmark's convention: the reference is a
//! change from trim). All four are then saturated ([`ControlLimits`]).
//!
//! # Integrators
//! `d(int_e_Nz)/dt = Nz - Nz_ref`, `d(int_e_ps)/dt = ps - ps_ref`,
//! `d(int_e_Nyr)/dt = (Ny + r) - Ny_r_ref`, evaluated with the saturated
//! controls, where `Nz`, `Ny` are the model's load factors at the
//! accelerometer (g) and, matching the benchmark exactly,
//!
//! `ps = p cos(d_alpha) + r sin(d_alpha)`
//!
//! is computed from the **deviation** angle of attack `d_alpha = alpha -
//! alpha_eq`, not from `alpha` (a quirk of the reference, kept so that the
//! gains fly as designed; see `test_data/README.md`). There is no
//! anti-windup.

use f16_dynamics::math::sin_cos_of;
use f16_dynamics::real::Real;
use f16_dynamics::{ControlVector, Derivatives, F16, NUM_CONTROLS, NUM_STATES, StateVector, idx};

/// Number of controller (integrator) states.
pub const NUM_INTEGRATORS: usize = 3;
/// Number of closed-loop states: 13 aircraft states and 3 integrators.
pub const NUM_CLOSED_LOOP_STATES: usize = f16_dynamics::NUM_STATES + NUM_INTEGRATORS;
/// The closed-loop state `[x (13), int_e_Nz, int_e_ps, int_e_Nyr]`.
pub type ClosedLoopState = [f64; NUM_CLOSED_LOOP_STATES];

/// Positions of the integrator states in a [`ClosedLoopState`].
pub mod cl_idx {
    /// Integral of the normal-load-factor error `Nz - Nz_ref`, g s.
    pub const INT_E_NZ: usize = 13;
    /// Integral of the stability-axis roll-rate error `ps - ps_ref`, rad.
    pub const INT_E_PS: usize = 14;
    /// Integral of the `(Ny + r) - Ny_r_ref` error, (g + rad/s) s.
    pub const INT_E_NYR: usize = 15;
    /// Short names of the integrator states, in order (the aircraft states
    /// are named by [`f16_dynamics::idx::STATE_NAMES`]).
    pub const INTEGRATOR_NAMES: [&str; super::NUM_INTEGRATORS] =
        ["int_e_nz", "int_e_ps", "int_e_nyr"];
}

/// The references the autopilot sends to the inner loop (of one run, or of
/// each run of a batch: see [`f16_dynamics::real`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct References<T = f64> {
    /// Normal load factor command `Nz_ref`, g (0 in 1 g flight).
    pub nz_g: T,
    /// Stability-axis roll-rate command `ps_ref`, rad/s.
    pub ps_radps: T,
    /// Command for `Ny + r`, (g + rad/s); the benchmark always sends 0.
    pub ny_r: T,
    /// Throttle reference, a change from the equilibrium throttle (the
    /// applied throttle is `throttle + u_eq,throttle`, then saturated).
    pub throttle: T,
}

impl<T: Copy> References<T> {
    /// As the array `[Nz_ref, ps_ref, Ny_r_ref, throttle]` (the benchmark's
    /// `u_ref`).
    #[must_use]
    pub const fn to_array(&self) -> [T; 4] {
        [self.nz_g, self.ps_radps, self.ny_r, self.throttle]
    }

    /// From the array `[Nz_ref, ps_ref, Ny_r_ref, throttle]`.
    #[must_use]
    pub const fn from_array(a: [T; 4]) -> Self {
        Self {
            nz_g: a[0],
            ps_radps: a[1],
            ny_r: a[2],
            throttle: a[3],
        }
    }
}

impl<T: Real> References<T> {
    /// The references of a batch's runs: lane `i` is `runs[i]`'s
    /// (`runs.len()` is `T::LANES`).
    #[inline(always)]
    #[must_use]
    pub fn from_lanes(runs: &[References]) -> Self {
        Self {
            nz_g: T::from_fn(|i| runs[i].nz_g),
            ps_radps: T::from_fn(|i| runs[i].ps_radps),
            ny_r: T::from_fn(|i| runs[i].ny_r),
            throttle: T::from_fn(|i| runs[i].throttle),
        }
    }

    /// Lane `i`: one run's references.
    #[inline(always)]
    #[must_use]
    pub fn lane(&self, i: usize) -> References {
        References {
            nz_g: self.nz_g.lane(i),
            ps_radps: self.ps_radps.lane(i),
            ny_r: self.ny_r.lane(i),
            throttle: self.throttle.lane(i),
        }
    }
}

/// The LQR gains of the two decoupled loops. Gains map radians (and rad/s,
/// and the integrator units) to **degrees** of surface, because the design
/// model's `B` is per degree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrGains {
    /// Elevator gains on `(d_alpha, q, int_e_Nz)`, deg per unit.
    pub k_long: [f64; 3],
    /// Aileron (row 0) and rudder (row 1) gains on
    /// `(beta, p, r, int_e_ps, int_e_Nyr)`, deg per unit.
    pub k_lat: [[f64; 5]; 2],
}

impl LqrGains {
    /// The gains the Python benchmark flies (AeroBenchVVPython's
    /// `LowLevelController`, the paper's controller): `K_long` from
    /// `Q = diag(1000, 0, 1500)`, `R = 1`; `K_lat` from an optimizer over
    /// diagonal weights.
    #[must_use]
    pub const fn aerobench() -> Self {
        Self {
            k_long: [
                -156.880_150_672_347_5,
                -31.037_008_068_526_642,
                -38.729_833_462_163_17,
            ],
            k_lat: [
                [37.84483, -25.40956, -6.82876, -332.88343, -17.15997],
                [-23.91233, 5.69968, -21.63431, 64.49490, -88.36203],
            ],
        }
    }

    /// The MATLAB benchmark's manual lateral design
    /// (`Q_lat = diag(0, 0, 0, 1200, 3000)`, `R_lat = I`) with the same
    /// `K_long`.
    #[must_use]
    pub const fn aerobench_matlab() -> Self {
        Self {
            k_long: Self::aerobench().k_long,
            k_lat: [
                [
                    30.511_651_401_370_326,
                    -5.705_408_316_669_58,
                    -9.309_998_785_402_424,
                    -33.979_533_002_845_336,
                    -10.652_621_380_268_876,
                ],
                [
                    -22.657_051_144_080_107,
                    1.319_359_498_013_067_4,
                    -14.204_370_705_884_44,
                    6.737_309_322_611_304_6,
                    -53.726_359_058_926_05,
                ],
            ],
        }
    }
}

/// The equilibrium the controller regulates about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equilibrium {
    /// Equilibrium state (13 aircraft states).
    pub x: StateVector,
    /// Equilibrium control `[throttle, elevator_deg, aileron_deg, rudder_deg]`.
    pub u: ControlVector,
}

impl Equilibrium {
    /// The benchmark's rounded wings-level trim of the Stevens model at
    /// vt 502 ft/s and 1000 ft: `x = [502, 0.0389, 0, 0, 0.0389, 0, 0, 0, 0,
    /// 0, 0, 1000, 9.0567]`, `u = [0.1395, -0.7496, 0, 0]`.
    #[must_use]
    pub const fn aerobench() -> Self {
        Self {
            x: [
                502.0, 0.0389, 0.0, 0.0, 0.0389, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, 9.0567,
            ],
            u: [0.1395, -0.7496, 0.0, 0.0],
        }
    }
}

/// Saturation limits of the actuators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLimits {
    /// Throttle range. By default, this is `[0, 1]`.
    pub throttle: [f64; 2],
    /// Elevator range, deg. By default, this is `[-25, 25]`.
    pub elevator_deg: [f64; 2],
    /// Aileron range, deg. By default, this is `[-21.5, 21.5]`.
    pub aileron_deg: [f64; 2],
    /// Rudder range, deg. By default, this is `[-30, 30]`.
    pub rudder_deg: [f64; 2],
}

impl Default for ControlLimits {
    fn default() -> Self {
        Self {
            throttle: [0.0, 1.0],
            elevator_deg: [-25.0, 25.0],
            aileron_deg: [-21.5, 21.5],
            rudder_deg: [-30.0, 30.0],
        }
    }
}

/// `min(max(v, lo), hi)` written as the benchmark's `max(min(v, hi), lo)`
/// (identical for `lo <= hi`, kept for bit-faithfulness with NaN inputs).
#[inline(always)]
fn clip<T: Real>(v: T, [lo, hi]: [f64; 2]) -> T {
    v.min(T::splat(hi)).max(T::splat(lo))
}

/// The LQR inner loop: gains, equilibrium and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowLevelController {
    /// Feedback gains.
    pub gains: LqrGains,
    /// Equilibrium regulated about.
    pub equilibrium: Equilibrium,
    /// Actuator limits.
    pub limits: ControlLimits,
}

impl Default for LowLevelController {
    /// The benchmark's controller: [`LqrGains::aerobench`],
    /// [`Equilibrium::aerobench`], [`ControlLimits::default`].
    fn default() -> Self {
        Self {
            gains: LqrGains::aerobench(),
            equilibrium: Equilibrium::aerobench(),
            limits: ControlLimits::default(),
        }
    }
}

/// What the controller measured and commanded at one closed-loop state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoopOutput {
    /// Derivative of the 16 closed-loop states.
    pub xdot: ClosedLoopState,
    /// The saturated control applied to the aircraft.
    pub u: ControlVector,
    /// Normal load factor at the accelerometer, g.
    pub nz_g: f64,
    /// The controller's stability-axis roll rate (see the module docs), rad/s.
    pub ps_radps: f64,
    /// `Ny + r`, (g + rad/s).
    pub ny_r: f64,
}

impl LowLevelController {
    /// The control law before saturation: `[throttle_ref + u_eq,throttle,
    /// elevator, aileron, rudder]` for aircraft state `x`, integrator states
    /// `integrators` and references `refs` (see the module docs). Simulators
    /// that locate saturation switches as events use it with their own
    /// saturation modes; [`LowLevelController::control`] clips it.
    ///
    /// `T` is `f64` for one run or [`f16_dynamics::real::Lanes`] for a
    /// batch, each lane with the bits of its run alone.
    #[inline(always)]
    #[must_use]
    pub fn unsaturated_control<T: Real>(
        &self,
        x: &[T; NUM_STATES],
        integrators: &[T; NUM_INTEGRATORS],
        refs: &References<T>,
    ) -> [T; NUM_CONTROLS] {
        let eq = &self.equilibrium;
        let k = &self.gains;
        let d_alpha = x[idx::ALPHA] - eq.x[idx::ALPHA];
        let long = [d_alpha, x[idx::Q] - eq.x[idx::Q], integrators[0]];
        let lat = [
            x[idx::BETA] - eq.x[idx::BETA],
            x[idx::P] - eq.x[idx::P],
            x[idx::R] - eq.x[idx::R],
            integrators[1],
            integrators[2],
        ];
        let dot3 = |g: &[f64; 3], v: &[T; 3]| v[0] * g[0] + v[1] * g[1] + v[2] * g[2];
        let dot5 = |g: &[f64; 5], v: &[T; 5]| {
            v[0] * g[0] + v[1] * g[1] + v[2] * g[2] + v[3] * g[3] + v[4] * g[4]
        };
        [
            refs.throttle + eq.u[0],
            T::splat(eq.u[1]) - dot3(&k.k_long, &long),
            T::splat(eq.u[2]) - dot5(&k.k_lat[0], &lat),
            T::splat(eq.u[3]) - dot5(&k.k_lat[1], &lat),
        ]
    }

    /// The saturated control for aircraft state `x`, integrator states
    /// `integrators` and references `refs`.
    #[inline(always)]
    #[must_use]
    pub fn control<T: Real>(
        &self,
        x: &[T; NUM_STATES],
        integrators: &[T; NUM_INTEGRATORS],
        refs: &References<T>,
    ) -> [T; NUM_CONTROLS] {
        let [throttle, elevator, aileron, rudder] = self.unsaturated_control(x, integrators, refs);
        let lim = &self.limits;
        [
            clip(throttle, lim.throttle),
            clip(elevator, lim.elevator_deg),
            clip(aileron, lim.aileron_deg),
            clip(rudder, lim.rudder_deg),
        ]
    }

    /// The controller's measured outputs `(ps, Ny + r)` at aircraft state `x`
    /// from the model outputs `d` (see the module docs for `ps`).
    #[inline(always)]
    #[must_use]
    pub fn measured_ps_nyr<T: Real>(&self, x: &[T; NUM_STATES], d: &Derivatives<T>) -> (T, T) {
        let d_alpha = x[idx::ALPHA] - self.equilibrium.x[idx::ALPHA];
        let (sin_d_alpha, cos_d_alpha) = sin_cos_of(d_alpha);
        let ps = x[idx::P] * cos_d_alpha + x[idx::R] * sin_d_alpha;
        (ps, d.ny_g + x[idx::R])
    }

    /// The 16-state closed-loop derivative of the aircraft under this
    /// controller with references `refs`: one call of the model, no
    /// allocation.
    #[inline]
    #[must_use]
    pub fn closed_loop(
        &self,
        model: &F16,
        x: &ClosedLoopState,
        refs: &References,
    ) -> ClosedLoopOutput {
        let (xa, xi) = split(x);
        let u = self.control(&xa, &xi, refs);
        let d = model.derivatives(&xa, &u);
        let (ps, ny_r) = self.measured_ps_nyr(&xa, &d);
        let mut xdot = [0.0; NUM_CLOSED_LOOP_STATES];
        xdot[..f16_dynamics::NUM_STATES].copy_from_slice(&d.xdot);
        xdot[cl_idx::INT_E_NZ] = d.nz_g - refs.nz_g;
        xdot[cl_idx::INT_E_PS] = ps - refs.ps_radps;
        xdot[cl_idx::INT_E_NYR] = ny_r - refs.ny_r;
        ClosedLoopOutput {
            xdot,
            u,
            nz_g: d.nz_g,
            ps_radps: ps,
            ny_r,
        }
    }
}

/// Splits a closed-loop state into the aircraft state and the integrators.
#[inline]
#[must_use]
pub fn split(x: &ClosedLoopState) -> (StateVector, [f64; NUM_INTEGRATORS]) {
    let mut xa = [0.0; f16_dynamics::NUM_STATES];
    xa.copy_from_slice(&x[..f16_dynamics::NUM_STATES]);
    (xa, [x[13], x[14], x[15]])
}
