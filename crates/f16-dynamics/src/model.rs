//! The 13-state nonlinear F-16 (Stevens & Lewis, Appendix A, subroutine F).

use crate::aero::{
    self, AeroInputs, AeroModel, CHORD_FT, SPAN_FT, WING_AREA_FT2, XCG_REF, morelli, stevens,
};
use crate::atmosphere::air_data;
use crate::engine::{commanded_power, power_rate, thrust_with};
use crate::error::ParameterError;
use crate::real::Real;
use crate::state::{ControlVector, NUM_CONTROLS, NUM_STATES, StateTrig, StateVector, idx};

/// Degrees per radian as the model's data statements write it (`RTOD`); the
/// benchmark converts the states' angles with this value, not `180 / pi`.
pub const RTOD: f64 = 57.29578;
/// Gravitational acceleration of the model, ft/s².
pub const G_FTPS2: f64 = 32.17;
/// Distance of the accelerometer ahead of the centre of gravity, ft (the
/// pilot station in the benchmark).
pub const ACCEL_ARM_FT: f64 = 15.0;

/// `1 / g`, s²/ft (the load factors multiply by it instead of dividing).
const RECIP_G: f64 = 1.0 / G_FTPS2;
/// `1 / m`, 1/slug (weight 20,500 lbf; Stevens & Lewis, Table 3.5-1).
const RECIP_MASS: f64 = 1.57e-3;
/// Engine angular momentum, slug ft²/s.
const HE: f64 = 160.0;
// Inertia constants c1..c9 of Stevens & Lewis (eq. 1.5-x), computed from
// Ixx = 9496, Iyy = 55814, Izz = 63100, Ixz = 982 slug ft².
const C1: f64 = -0.770;
const C2: f64 = 0.02755;
const C3: f64 = 1.055e-4;
const C4: f64 = 1.642e-6;
const C5: f64 = 0.9604;
const C6: f64 = 1.759e-2;
const C7: f64 = 1.792e-5;
const C8: f64 = -0.7336;
const C9: f64 = 1.587e-5;

/// Settings of the aircraft model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct F16Settings {
    /// Aerodynamic data. By default, this is [`AeroModel::Stevens`].
    pub aero: AeroModel,
    /// Centre-of-gravity position, fraction of the mean aerodynamic chord,
    /// in `0..=1`. By default, this is 0.35 (the data's reference position).
    pub xcg: f64,
    /// With [`AeroModel::Morelli`], also add the Stevens damping-table terms
    /// (and the centre-of-gravity transfer a second time) on top of the
    /// polynomials' own rate terms, as both AeroBench implementations do.
    /// Ignored with the Stevens tables. By default, this is `true` (the
    /// benchmark's behaviour); `false` uses Morelli's model alone.
    pub morelli_table_damping: bool,
}

impl Default for F16Settings {
    fn default() -> Self {
        Self {
            aero: AeroModel::Stevens,
            xcg: XCG_REF,
            morelli_table_damping: true,
        }
    }
}

impl F16Settings {
    /// The default settings with aerodynamic model `aero`.
    pub fn with_aero(aero: AeroModel) -> Self {
        Self {
            aero,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`ParameterError::OutOfRange`] naming `xcg` when it is outside `0..=1`
    /// or not finite.
    pub fn validate(&self) -> Result<(), ParameterError> {
        if !(0.0..=1.0).contains(&self.xcg) {
            return Err(ParameterError::OutOfRange {
                field: "xcg",
                value: self.xcg,
                min: 0.0,
                max: 1.0,
            });
        }
        Ok(())
    }
}

/// The state derivative and the accelerometer outputs at one state and
/// control (of one run, or of each run of a batch: see [`crate::real`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derivatives<T = f64> {
    /// Time derivative of every state, in the state's units per second.
    pub xdot: [T; NUM_STATES],
    /// Normal load factor `Nz = -az / g - 1`, g: zero in 1 g flight, positive
    /// pulling up.
    pub nz_g: T,
    /// Lateral load factor `Ny = ay / g`, g, positive to the right.
    pub ny_g: T,
    /// Body-axis normal acceleration at the accelerometer, ft/s² (positive
    /// down): the aerodynamic specific force `qbar S C_Z / m` minus
    /// `x_a * qdot`. Thrust and gravity are not included (benchmark
    /// convention).
    pub az_ftps2: T,
    /// Body-axis lateral acceleration at the accelerometer, ft/s² (positive
    /// right): `qbar S C_Y / m + x_a * rdot`.
    pub ay_ftps2: T,
}

impl<T: Real> Derivatives<T> {
    /// Lane `i`'s derivatives (of a batch's; the value itself for one
    /// run).
    #[inline(always)]
    #[must_use]
    pub fn lane(&self, i: usize) -> Derivatives {
        let mut xdot = [0.0; NUM_STATES];
        for (k, xk) in xdot.iter_mut().enumerate() {
            *xk = self.xdot[k].lane(i);
        }
        Derivatives {
            xdot,
            nz_g: self.nz_g.lane(i),
            ny_g: self.ny_g.lane(i),
            az_ftps2: self.az_ftps2.lane(i),
            ay_ftps2: self.ay_ftps2.lane(i),
        }
    }
}

/// The nonlinear F-16 with validated settings.
///
/// [`F16::derivatives`] is the hot path: plain `f64` on fixed-size arrays,
/// no allocation, no error value; the same code evaluates a batch of runs
/// at once over [`crate::real::Lanes`], each lane with the bits of its run
/// alone. It evaluates any finite input, including
/// states outside the data's envelope (the tables extrapolate); use
/// [`crate::Envelope::check`] to find out whether a state is meaningful.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct F16 {
    settings: F16Settings,
}

impl F16 {
    /// A model with the given settings.
    ///
    /// # Errors
    /// The first invalid field, see [`F16Settings::validate`].
    pub fn new(settings: F16Settings) -> Result<Self, ParameterError> {
        settings.validate()?;
        Ok(Self { settings })
    }

    /// The model with default settings and aerodynamic model `aero`.
    pub fn with_aero(aero: AeroModel) -> Self {
        Self {
            settings: F16Settings::with_aero(aero),
        }
    }

    /// The settings of this model.
    pub fn settings(&self) -> &F16Settings {
        &self.settings
    }

    /// The aerodynamic model in use.
    pub fn aero(&self) -> AeroModel {
        self.settings.aero
    }

    /// The state derivative alone (see [`F16::derivatives`]).
    #[inline]
    pub fn state_derivative<T: Real>(
        &self,
        x: &[T; NUM_STATES],
        u: &[T; NUM_CONTROLS],
    ) -> [T; NUM_STATES] {
        self.derivatives(x, u).xdot
    }

    /// State derivative, load factors and accelerations at state `x` and
    /// control `u` (`[throttle, elevator_deg, aileron_deg, rudder_deg]`).
    ///
    /// The force equations are written in body axes (`u`, `v`, `w`) and turned
    /// into wind-axis rates `vt_dot`, `alpha_dot`, `beta_dot`; the moment
    /// equations use the inertia constants `c1..c9` and the engine's angular
    /// momentum (Stevens & Lewis, eqs. 2.5-x); navigation rotates the body
    /// velocity into north-east-up.
    ///
    /// `T` is `f64` for one run, or [`crate::real::Lanes`] for a batch (lane
    /// `i` of every argument and result being run `i`; see
    /// [`crate::real`]).
    #[inline]
    pub fn derivatives<T: Real>(
        &self,
        x: &[T; NUM_STATES],
        u: &[T; NUM_CONTROLS],
    ) -> Derivatives<T> {
        self.eval(x, u, &StateTrig::new(x))
    }

    /// [`F16::derivatives`] with the sines and cosines of `x`'s angles
    /// supplied by the caller, who computed `trig` as [`StateTrig::new`]`(x)`
    /// (for instance to share it with an autopilot evaluated at the same
    /// state); the result is then bit-identical to [`F16::derivatives`].
    /// With a `trig` of another state the result is that of the given
    /// sines and cosines (no check, no panic).
    #[inline]
    pub fn derivatives_with_trig(
        &self,
        x: &StateVector,
        u: &ControlVector,
        trig: &StateTrig,
    ) -> Derivatives {
        self.eval(x, u, trig)
    }

    /// [`F16::derivatives_with_trig`] of a batch of runs, lane `i` of
    /// every argument and of the result being run `i`, with the bits of
    /// [`F16::derivatives_with_trig`] of that run alone.
    ///
    /// Always inlined, so that it compiles to the vector instructions of
    /// the function that calls it: call it inside one
    /// [`pulp::Arch::dispatch`] per batch of work (see [`crate::real`]).
    #[inline(always)]
    pub fn derivatives_lanes<T: Real>(
        &self,
        x: &[T; NUM_STATES],
        u: &[T; NUM_CONTROLS],
        trig: &StateTrig<T>,
    ) -> Derivatives<T> {
        self.eval(x, u, trig)
    }

    /// Engine thrust, lbf, at power level `power` percent, altitude `alt_ft`
    /// and Mach number `mach`, from the thrust tables of the model's
    /// [`AeroModel::table_set`] (see [`crate::engine::thrust_with`]).
    #[inline(always)]
    pub fn thrust_lbf<T: Real>(&self, power: T, alt_ft: T, mach: T) -> T {
        thrust_with(self.settings.aero.table_set(), power, alt_ft, mach)
    }

    /// Total body-axis force and moment coefficients at `inputs`: the static
    /// and control terms of the aerodynamic model, the rate (damping) terms,
    /// and the transfer of the moments from the data's reference position
    /// [`XCG_REF`] to the centre of gravity `xcg` (none at the default
    /// `xcg`). These are the coefficients [`F16::derivatives`] flies.
    ///
    /// With the Stevens tables the rate terms are the damping table's:
    /// `C_X += (cbar q / 2V) CXq`, `C_Y += (b / 2V)(CYr r + CYp p)`,
    /// `C_Z += (cbar q / 2V) CZq`, `C_l += (b / 2V)(Clr r + Clp p)`,
    /// `C_m += (cbar q / 2V) Cmq`, `C_n += (b / 2V)(Cnr r + Cnp p)`.
    #[inline(always)]
    pub fn aero_coefficients<T: Real>(&self, inputs: &AeroInputs<T>) -> aero::Coefficients<T> {
        let AeroInputs {
            vt_ftps: vt,
            alpha_deg,
            beta_deg,
            p_radps: p,
            q_radps: q,
            r_radps: r,
            elevator_deg,
            aileron_deg,
            rudder_deg,
        } = *inputs;
        let xcg = self.settings.xcg;
        let tables = self.settings.aero.table_set();
        let (c, add_table_damping) = match self.settings.aero {
            AeroModel::Stevens | AeroModel::StevensNasa => (
                stevens::coefficients_with(
                    tables,
                    alpha_deg,
                    beta_deg,
                    elevator_deg,
                    aileron_deg,
                    rudder_deg,
                ),
                true,
            ),
            AeroModel::Morelli => {
                // The benchmark hands the polynomials `deg * pi / 180`, with
                // the angles first scaled by RTOD: keep that rounding (a
                // factor `pi / 180` would change the last bits for no
                // measurable gain).
                let to_rad = |deg: T| deg * std::f64::consts::PI / 180.0;
                let c = morelli::coefficients(&morelli::MorelliInputs {
                    alpha_rad: to_rad(alpha_deg),
                    beta_rad: to_rad(beta_deg),
                    elevator_rad: to_rad(elevator_deg),
                    aileron_rad: to_rad(aileron_deg),
                    rudder_rad: to_rad(rudder_deg),
                    p_radps: p,
                    q_radps: q,
                    r_radps: r,
                    vt_ftps: vt,
                    xcg,
                });
                (c, self.settings.morelli_table_damping)
            }
        };
        if !add_table_damping {
            return c;
        }
        let aero::Coefficients {
            mut cx,
            mut cy,
            mut cz,
            mut cl,
            mut cm,
            mut cn,
        } = c;
        let d = stevens::damping_with(tables, alpha_deg);
        let half_over_vt = T::splat(0.5) / vt;
        let b2v = half_over_vt * SPAN_FT;
        let cq = q * CHORD_FT * half_over_vt;
        let dxcg = XCG_REF - xcg;
        cx += cq * d[0];
        cy += b2v * (d[1] * r + d[2] * p);
        cz += cq * d[3];
        cl += b2v * (d[4] * r + d[5] * p);
        cm = cm + cq * d[6] + cz * dxcg;
        cn = cn + b2v * (d[7] * r + d[8] * p) - cy * dxcg * (CHORD_FT / SPAN_FT);
        aero::Coefficients {
            cx,
            cy,
            cz,
            cl,
            cm,
            cn,
        }
    }

    /// The body of [`F16::derivatives`].
    ///
    /// Left in one piece apart from the aerodynamic build-up
    /// ([`F16::aero_coefficients`]): it is the flat arithmetic of Stevens &
    /// Lewis's equations (air data, engine, force, moment and kinematic
    /// equations) read top to bottom against the book; splitting it further
    /// would scatter one derivation over helpers and cost inlining on the
    /// hottest path.
    #[inline(always)]
    fn eval<T: Real>(
        &self,
        x: &[T; NUM_STATES],
        u: &[T; NUM_CONTROLS],
        trig: &StateTrig<T>,
    ) -> Derivatives<T> {
        let vt = x[idx::VT];
        let alpha_deg = x[idx::ALPHA] * RTOD;
        let beta_deg = x[idx::BETA] * RTOD;
        let (p, q, r) = (x[idx::P], x[idx::Q], x[idx::R]);
        let alt = x[idx::ALT];
        let power = x[idx::POWER];
        let [throttle, elevator_deg, aileron_deg, rudder_deg] = *u;

        // `1 / vt` as `2 (0.5 / vt)`: `0.5 / vt` is also the damping terms'
        // factor, one division once inlined.
        let half_over_vt = T::splat(0.5) / vt;
        let recip_vt = half_over_vt * 2.0;

        // Air data and engine.
        let ad = air_data(vt, alt);
        let power_dot = power_rate(power, commanded_power(throttle));
        let thrust_lbf = self.thrust_lbf(power, alt, ad.mach);

        // Aerodynamic coefficients, rate terms and centre-of-gravity
        // transfer included.
        let aero::Coefficients {
            cx,
            cy,
            cz,
            cl,
            cm,
            cn,
        } = self.aero_coefficients(&AeroInputs {
            vt_ftps: vt,
            alpha_deg,
            beta_deg,
            p_radps: p,
            q_radps: q,
            r_radps: r,
            elevator_deg,
            aileron_deg,
            rudder_deg,
        });

        // Body-axis velocity.
        let StateTrig {
            sin_alpha,
            cos_alpha,
            sin_beta,
            cos_beta,
            sin_phi: sph,
            cos_phi: cph,
            sin_theta: sth,
            cos_theta: cth,
            sin_psi: spsi,
            cos_psi: cpsi,
        } = *trig;
        let ub = vt * cos_alpha * cos_beta;
        let vb = vt * sin_beta;
        let wb = vt * sin_alpha * cos_beta;

        // Force equations.
        let qs = ad.qbar_psf * WING_AREA_FT2;
        let qsb = qs * SPAN_FT;
        let rmqs = qs * RECIP_MASS;
        let g_cth = cth * G_FTPS2;
        let ay_aero = rmqs * cy;
        let az_aero = rmqs * cz;
        let udot = r * vb - q * wb - sth * G_FTPS2 + (qs * cx + thrust_lbf) * RECIP_MASS;
        let vdot = p * wb - r * ub + g_cth * sph + ay_aero;
        let wdot = q * ub - p * vb + g_cth * cph + az_aero;
        let uw2 = ub * ub + wb * wb;
        // One division each for 1/vt, 1/(u^2 + w^2) and 1/cos(theta).
        let recip_uw2 = T::splat(1.0) / uw2;
        let vt_dot = (ub * udot + vb * vdot + wb * wdot) * recip_vt;
        let alpha_dot = (ub * wdot - wb * udot) * recip_uw2;
        let beta_dot = (vt * vdot - vb * vt_dot) * cos_beta * recip_uw2;

        // Kinematics.
        let recip_cth = T::splat(1.0) / cth;
        let q_sph = q * sph;
        let q_sph_r_cph = q_sph + r * cph;
        let phi_dot = p + (sth * recip_cth) * q_sph_r_cph;
        let theta_dot = q * cph - r * sph;
        let psi_dot = q_sph_r_cph * recip_cth;

        // Moments.
        let p_dot = (p * C2 + r * C1 + C4 * HE) * q + qsb * (cl * C3 + cn * C4);
        let q_dot = (p * C5 - C7 * HE) * r + (r * r - p * p) * C6 + qs * CHORD_FT * C7 * cm;
        let r_dot = (p * C8 - r * C2 + C9 * HE) * q + qsb * (cl * C4 + cn * C9);

        // Navigation: body velocity rotated into north, east and up.
        let t1 = sph * cpsi;
        let t2 = cph * sth;
        let t3 = sph * spsi;
        let north_dot = ub * (cth * cpsi) + vb * (t1 * sth - cph * spsi) + wb * (t2 * cpsi + t3);
        let east_dot = ub * (cth * spsi) + vb * (t3 * sth + cph * cpsi) + wb * (t2 * spsi - t1);
        let alt_dot = ub * sth - vb * (sph * cth) - wb * (cph * cth);

        let mut xdot = [T::splat(0.0); NUM_STATES];
        xdot[idx::VT] = vt_dot;
        xdot[idx::ALPHA] = alpha_dot;
        xdot[idx::BETA] = beta_dot;
        xdot[idx::PHI] = phi_dot;
        xdot[idx::THETA] = theta_dot;
        xdot[idx::PSI] = psi_dot;
        xdot[idx::P] = p_dot;
        xdot[idx::Q] = q_dot;
        xdot[idx::R] = r_dot;
        xdot[idx::NORTH] = north_dot;
        xdot[idx::EAST] = east_dot;
        xdot[idx::ALT] = alt_dot;
        xdot[idx::POWER] = power_dot;

        // Accelerometer ahead of the centre of gravity.
        let az_ftps2 = az_aero - q_dot * ACCEL_ARM_FT;
        let ay_ftps2 = ay_aero + r_dot * ACCEL_ARM_FT;
        Derivatives {
            xdot,
            nz_g: -az_ftps2 * RECIP_G - 1.0,
            ny_g: ay_ftps2 * RECIP_G,
            az_ftps2,
            ay_ftps2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The benchmark's rounded wings-level trim at 502 ft/s and 1000 ft.
    fn benchmark_trim() -> (StateVector, ControlVector) {
        (
            [
                502.0, 0.0389, 0.0, 0.0, 0.0389, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, 9.0567,
            ],
            [0.1395, -0.7496, 0.0, 0.0],
        )
    }

    #[test]
    fn rounded_benchmark_trim_is_nearly_steady() {
        let (x, u) = benchmark_trim();
        let d = F16::default().derivatives(&x, &u);
        assert!(d.xdot[idx::VT].abs() < 0.05, "vt_dot {}", d.xdot[idx::VT]);
        assert!(
            d.xdot[idx::ALPHA].abs() < 1e-3,
            "alpha_dot {}",
            d.xdot[idx::ALPHA]
        );
        assert!(d.xdot[idx::Q].abs() < 1e-3, "q_dot {}", d.xdot[idx::Q]);
        assert_relative_eq!(d.xdot[idx::BETA], 0.0);
        assert_relative_eq!(d.xdot[idx::P], 0.0);
        assert_relative_eq!(d.xdot[idx::R], 0.0);
        assert!(d.nz_g.abs() < 0.01, "Nz {}", d.nz_g);
        assert_relative_eq!(d.xdot[idx::NORTH], 502.0, max_relative = 1e-6);
        assert!(d.xdot[idx::ALT].abs() < 1e-6);
    }

    #[test]
    fn exact_reference_trim_is_steady() {
        // Issue 4's exact trim (Stevens tables, 502 ft/s, 1000 ft).
        let alpha = 0.038_875_056_0;
        let x = [
            502.0,
            alpha,
            0.0,
            0.0,
            alpha,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1000.0,
            9.056_665_438_6,
        ];
        let u = [0.139_462_048_6, -0.749_578_472_7, 0.0, 0.0];
        let xdot = F16::default().state_derivative(&x, &u);
        for (i, v) in xdot.iter().enumerate() {
            if i != idx::NORTH {
                assert!(v.abs() < 1e-6, "{}: {v}", idx::STATE_NAMES[i]);
            }
        }
    }

    #[test]
    fn morelli_flies_close_to_stevens_at_trim() {
        let (x, u) = benchmark_trim();
        let s = F16::with_aero(AeroModel::Stevens).derivatives(&x, &u);
        let m = F16::with_aero(AeroModel::Morelli).derivatives(&x, &u);
        assert!((s.nz_g - m.nz_g).abs() < 0.2);
    }

    #[test]
    fn xcg_is_validated() {
        let bad = F16Settings {
            xcg: 1.5,
            ..F16Settings::default()
        };
        assert!(matches!(
            F16::new(bad),
            Err(ParameterError::OutOfRange { field: "xcg", .. })
        ));
        let nan = F16Settings {
            xcg: f64::NAN,
            ..F16Settings::default()
        };
        assert!(F16::new(nan).is_err());
        assert!(F16::new(F16Settings::default()).is_ok());
    }

    #[test]
    fn aft_cg_destabilises_pitch() {
        let (x, u) = benchmark_trim();
        let mut up = x;
        up[idx::ALPHA] += 0.02;
        up[idx::THETA] += 0.02;
        let fwd = F16::new(F16Settings {
            xcg: 0.30,
            ..F16Settings::default()
        })
        .map(|m| m.state_derivative(&up, &u)[idx::Q]);
        let aft = F16::new(F16Settings {
            xcg: 0.40,
            ..F16Settings::default()
        })
        .map(|m| m.state_derivative(&up, &u)[idx::Q]);
        assert!(matches!((fwd, aft), (Ok(f), Ok(a)) if a > f));
    }
}
