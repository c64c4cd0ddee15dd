//! State and control vectors: fixed-size arrays for the hot path and named
//! structs for everything else.

use crate::real::Real;

/// Number of aircraft states.
pub const NUM_STATES: usize = 13;
/// Number of controls.
pub const NUM_CONTROLS: usize = 4;

/// The 13 aircraft states in the benchmark's order; see [`idx`] for the
/// positions and [`State`] for names and units.
pub type StateVector = [f64; NUM_STATES];
/// The 4 controls `[throttle, elevator_deg, aileron_deg, rudder_deg]`; see
/// [`Control`].
pub type ControlVector = [f64; NUM_CONTROLS];

/// Positions in [`StateVector`] and [`ControlVector`].
pub mod idx {
    /// True airspeed `vt`, ft/s.
    pub const VT: usize = 0;
    /// Angle of attack `alpha`, rad.
    pub const ALPHA: usize = 1;
    /// Sideslip `beta`, rad.
    pub const BETA: usize = 2;
    /// Roll angle `phi`, rad.
    pub const PHI: usize = 3;
    /// Pitch angle `theta`, rad.
    pub const THETA: usize = 4;
    /// Yaw (heading) angle `psi`, rad.
    pub const PSI: usize = 5;
    /// Body roll rate `p`, rad/s.
    pub const P: usize = 6;
    /// Body pitch rate `q`, rad/s.
    pub const Q: usize = 7;
    /// Body yaw rate `r`, rad/s.
    pub const R: usize = 8;
    /// North position, ft.
    pub const NORTH: usize = 9;
    /// East position, ft.
    pub const EAST: usize = 10;
    /// Altitude, ft.
    pub const ALT: usize = 11;
    /// Engine power level, percent (0..100).
    pub const POWER: usize = 12;

    /// Throttle, 0..1.
    pub const THROTTLE: usize = 0;
    /// Elevator, deg (positive trailing edge down).
    pub const ELEVATOR: usize = 1;
    /// Aileron, deg.
    pub const AILERON: usize = 2;
    /// Rudder, deg.
    pub const RUDDER: usize = 3;

    /// Short names of the states, in order, with units.
    pub const STATE_NAMES: [&str; super::NUM_STATES] = [
        "vt_ftps",
        "alpha_rad",
        "beta_rad",
        "phi_rad",
        "theta_rad",
        "psi_rad",
        "p_radps",
        "q_radps",
        "r_radps",
        "north_ft",
        "east_ft",
        "alt_ft",
        "power",
    ];
    /// Short names of the controls, in order, with units.
    pub const CONTROL_NAMES: [&str; super::NUM_CONTROLS] =
        ["throttle", "elevator_deg", "aileron_deg", "rudder_deg"];
}

/// Sines and cosines of the five angles of a [`StateVector`] (`alpha`,
/// `beta`, `phi`, `theta`, `psi`), computed once so that several functions
/// evaluated at the same state can share them (see
/// [`crate::F16::derivatives_with_trig`]).
///
/// [`StateTrig::new`] is the only meaningful constructor: a function handed a
/// `StateTrig` of another state computes with these values as given.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StateTrig<T = f64> {
    /// `sin(alpha)`.
    pub sin_alpha: T,
    /// `cos(alpha)`.
    pub cos_alpha: T,
    /// `sin(beta)`.
    pub sin_beta: T,
    /// `cos(beta)`.
    pub cos_beta: T,
    /// `sin(phi)`.
    pub sin_phi: T,
    /// `cos(phi)`.
    pub cos_phi: T,
    /// `sin(theta)`.
    pub sin_theta: T,
    /// `cos(theta)`.
    pub cos_theta: T,
    /// `sin(psi)`.
    pub sin_psi: T,
    /// `cos(psi)`.
    pub cos_psi: T,
}

impl<T: Real> StateTrig<T> {
    /// The sines and cosines of state `x`'s angles, by
    /// [`crate::math::sin_cos`] (within 1 ulp of the correctly rounded
    /// values, and the same bits on every machine and lane width).
    #[inline(always)]
    #[must_use]
    pub fn new(x: &[T; NUM_STATES]) -> Self {
        let angles = [
            x[idx::ALPHA],
            x[idx::BETA],
            x[idx::PHI],
            x[idx::THETA],
            x[idx::PSI],
        ];
        // One run: the five angles in one pass of SIMD instructions (the
        // widest the CPU has, chosen at run time); a batch: each angle over
        // the batch's lanes. Either way each value is `math::sin_cos`'s bits.
        let (s, c) = T::sin_cos_each(angles);
        let [sin_alpha, sin_beta, sin_phi, sin_theta, sin_psi] = s;
        let [cos_alpha, cos_beta, cos_phi, cos_theta, cos_psi] = c;
        Self {
            sin_alpha,
            cos_alpha,
            sin_beta,
            cos_beta,
            sin_phi,
            cos_phi,
            sin_theta,
            cos_theta,
            sin_psi,
            cos_psi,
        }
    }

    /// Every lane's sines and cosines, `W` being [`Real::LANES`] (as
    /// [`StateTrig::lane`] of each, moved with [`Real::write_rows`]).
    ///
    /// # Panics
    /// If `W` is not [`Real::LANES`].
    #[inline(always)]
    #[must_use]
    pub fn lanes<const W: usize>(&self) -> [StateTrig; W] {
        let t = self;
        let cols = [
            t.sin_alpha,
            t.cos_alpha,
            t.sin_beta,
            t.cos_beta,
            t.sin_phi,
            t.cos_phi,
            t.sin_theta,
            t.cos_theta,
            t.sin_psi,
            t.cos_psi,
        ];
        let mut rows = [[0.0; 10]; W];
        T::write_rows(&cols, &mut rows.each_mut().map(|r| &mut r[..]));
        rows.map(|[sa, ca, sb, cb, sp, cp, st, ct, sy, cy]| StateTrig {
            sin_alpha: sa,
            cos_alpha: ca,
            sin_beta: sb,
            cos_beta: cb,
            sin_phi: sp,
            cos_phi: cp,
            sin_theta: st,
            cos_theta: ct,
            sin_psi: sy,
            cos_psi: cy,
        })
    }

    /// Lane `i`'s sines and cosines (of a batch's; the value itself for
    /// one run).
    #[inline(always)]
    #[must_use]
    pub fn lane(&self, i: usize) -> StateTrig {
        StateTrig {
            sin_alpha: self.sin_alpha.lane(i),
            cos_alpha: self.cos_alpha.lane(i),
            sin_beta: self.sin_beta.lane(i),
            cos_beta: self.cos_beta.lane(i),
            sin_phi: self.sin_phi.lane(i),
            cos_phi: self.cos_phi.lane(i),
            sin_theta: self.sin_theta.lane(i),
            cos_theta: self.cos_theta.lane(i),
            sin_psi: self.sin_psi.lane(i),
            cos_psi: self.cos_psi.lane(i),
        }
    }
}

/// The aircraft state with named fields (the same values as a
/// [`StateVector`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// True airspeed, ft/s.
    pub vt_ftps: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// Roll angle, rad.
    pub phi_rad: f64,
    /// Pitch angle, rad.
    pub theta_rad: f64,
    /// Yaw (heading) angle, rad; 0 is north, positive towards east.
    pub psi_rad: f64,
    /// Body roll rate, rad/s.
    pub p_radps: f64,
    /// Body pitch rate, rad/s.
    pub q_radps: f64,
    /// Body yaw rate, rad/s.
    pub r_radps: f64,
    /// North position, ft.
    pub north_ft: f64,
    /// East position, ft.
    pub east_ft: f64,
    /// Altitude above the ground (sea level), ft.
    pub alt_ft: f64,
    /// Engine power level, percent: 0..50 idle to military, 50..100 military
    /// to maximum afterburner.
    pub power: f64,
}

impl State {
    /// The state as an array in the benchmark's order.
    pub fn to_array(&self) -> StateVector {
        [
            self.vt_ftps,
            self.alpha_rad,
            self.beta_rad,
            self.phi_rad,
            self.theta_rad,
            self.psi_rad,
            self.p_radps,
            self.q_radps,
            self.r_radps,
            self.north_ft,
            self.east_ft,
            self.alt_ft,
            self.power,
        ]
    }

    /// The state from an array in the benchmark's order.
    pub fn from_array(x: &StateVector) -> Self {
        Self {
            vt_ftps: x[idx::VT],
            alpha_rad: x[idx::ALPHA],
            beta_rad: x[idx::BETA],
            phi_rad: x[idx::PHI],
            theta_rad: x[idx::THETA],
            psi_rad: x[idx::PSI],
            p_radps: x[idx::P],
            q_radps: x[idx::Q],
            r_radps: x[idx::R],
            north_ft: x[idx::NORTH],
            east_ft: x[idx::EAST],
            alt_ft: x[idx::ALT],
            power: x[idx::POWER],
        }
    }
}

impl From<State> for StateVector {
    fn from(s: State) -> Self {
        s.to_array()
    }
}

impl From<StateVector> for State {
    fn from(x: StateVector) -> Self {
        Self::from_array(&x)
    }
}

/// The controls with named fields (the same values as a [`ControlVector`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Control {
    /// Throttle, 0..1 (0.77 is military power).
    pub throttle: f64,
    /// Elevator deflection, deg (positive trailing edge down, pitches down).
    pub elevator_deg: f64,
    /// Aileron deflection, deg.
    pub aileron_deg: f64,
    /// Rudder deflection, deg.
    pub rudder_deg: f64,
}

impl Control {
    /// The controls as an array `[throttle, elevator_deg, aileron_deg, rudder_deg]`.
    pub fn to_array(&self) -> ControlVector {
        [
            self.throttle,
            self.elevator_deg,
            self.aileron_deg,
            self.rudder_deg,
        ]
    }

    /// The controls from an array `[throttle, elevator_deg, aileron_deg, rudder_deg]`.
    pub fn from_array(u: &ControlVector) -> Self {
        Self {
            throttle: u[idx::THROTTLE],
            elevator_deg: u[idx::ELEVATOR],
            aileron_deg: u[idx::AILERON],
            rudder_deg: u[idx::RUDDER],
        }
    }
}

impl From<Control> for ControlVector {
    fn from(c: Control) -> Self {
        c.to_array()
    }
}

impl From<ControlVector> for Control {
    fn from(u: ControlVector) -> Self {
        Self::from_array(&u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_round_trip() {
        // Round trips move values without arithmetic: compare bit patterns.
        let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        let x: StateVector = std::array::from_fn(|i| 0.5 + f64::from(u8::try_from(i).unwrap_or(0)));
        assert_eq!(bits(&State::from_array(&x).to_array()), bits(&x));
        assert_eq!(
            State::from_array(&x).alt_ft.to_bits(),
            x[idx::ALT].to_bits()
        );
        let u = [0.5, -1.0, 2.0, 3.0];
        assert_eq!(bits(&Control::from_array(&u).to_array()), bits(&u));
    }
}
