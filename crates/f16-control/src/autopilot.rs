//! High-level autopilots: the [`Autopilot`] trait and the benchmark's
//! [`WaypointAutopilot`].
//!
//! An autopilot turns the aircraft state into the inner loop's
//! [`References`] `[Nz_ref, ps_ref, Ny_r_ref, throttle]`. It may keep a
//! discrete mode (e.g. the waypoint it is flying to) that changes only at
//! discrete instants chosen by the simulator ([`Autopilot::advance`]); between
//! them [`Autopilot::references`] is a pure function of the state, so a
//! simulator can call it inside integrator stages and on delayed states.

use std::f64::consts::PI;
use std::sync::Arc;

use f16_dynamics::math::atan2_of;
use f16_dynamics::real::Real;
use f16_dynamics::{NUM_STATES, StateTrig, StateVector, idx};

pub use crate::angle::{wrap_to_pi, wrap_to_pi_of};
use crate::lowlevel::References;

/// A high-level controller producing inner-loop references.
///
/// Implement it to fly your own guidance law; a simulator may run it on the
/// aircraft (no delay) or on the remote pilot station (on delayed states).
pub trait Autopilot {
    /// The references for aircraft state `x` in the current mode. Must not
    /// change the mode; called many times per step.
    fn references(&self, x: &StateVector) -> References;

    /// [`Autopilot::references`] with the sines and cosines of `x`'s angles
    /// already computed by the caller as [`StateTrig::new`]`(x)` (a simulator
    /// shares them with [`f16_dynamics::F16::derivatives_with_trig`] at the
    /// same state). Implementations that override it must return what
    /// [`Autopilot::references`] returns for such a `trig`. The default
    /// ignores `trig` and calls [`Autopilot::references`].
    fn references_with_trig(&self, x: &StateVector, trig: &StateTrig) -> References {
        let _ = trig;
        self.references(x)
    }

    /// [`Autopilot::references_with_trig`] of a batch's runs: lane `i` of
    /// `x` (sines and cosines `trig`) flown by `modes[i]`, autopilots of
    /// one kind each in its own mode. Lane `i` of the result must be, bit
    /// for bit, what `modes[i]` returns for that lane alone; a `None` lane
    /// is not needed and its value is unspecified. The default calls
    /// [`Autopilot::references_with_trig`] lane by lane; an autopilot
    /// written over [`Real`] (as [`WaypointAutopilotSettings::references`])
    /// computes every lane in one pass of vector instructions.
    #[inline(always)]
    fn references_lanes<T: Real, const W: usize>(
        modes: &[Option<&Self>; W],
        x: &[T; NUM_STATES],
        trig: &StateTrig<T>,
    ) -> References<T>
    where
        Self: Sized,
    {
        lane_by_lane(modes, x, trig)
    }

    /// Updates the discrete mode at time `t_s` (s) from state `x`; returns
    /// `true` if the mode changed (a discontinuity of the references).
    fn advance(&mut self, t_s: f64, x: &StateVector) -> bool;

    /// Whether the autopilot's task is over at time `t_s` (s).
    fn is_finished(&self, t_s: f64) -> bool;

    /// Returns to the initial mode.
    fn reset(&mut self);
}

/// [`Autopilot::references_lanes`] lane by lane: `modes[i]`'s
/// [`Autopilot::references_with_trig`] at lane `i` (0 in a `None` lane).
#[inline(always)]
fn lane_by_lane<A: Autopilot, T: Real, const W: usize>(
    modes: &[Option<&A>; W],
    x: &[T; NUM_STATES],
    trig: &StateTrig<T>,
) -> References<T> {
    let runs: [References; W] = std::array::from_fn(|i| {
        modes[i].map_or_else(References::default, |mode| {
            let xi: StateVector = std::array::from_fn(|k| x[k].lane(i));
            mode.references_with_trig(&xi, &trig.lane(i))
        })
    });
    References::from_lanes(&runs)
}

/// A waypoint: east, north and altitude in ft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// East position, ft.
    pub east_ft: f64,
    /// North position, ft.
    pub north_ft: f64,
    /// Altitude, ft.
    pub alt_ft: f64,
}

impl Waypoint {
    /// A waypoint at `(east_ft, north_ft, alt_ft)`.
    #[must_use]
    pub const fn new(east_ft: f64, north_ft: f64, alt_ft: f64) -> Self {
        Self {
            east_ft,
            north_ft,
            alt_ft,
        }
    }

    /// Slant range (ft) from aircraft state `x`:
    /// `sqrt(hr^2 + dh^2)` with the horizontal range `hr = sqrt(de^2 + dn^2)`.
    #[must_use]
    pub fn slant_range_ft(&self, x: &StateVector) -> f64 {
        let de = self.east_ft - x[idx::EAST];
        let dn = self.north_ft - x[idx::NORTH];
        let dh = self.alt_ft - x[idx::ALT];
        let hr = (de * de + dn * dn).sqrt();
        (hr * hr + dh * dh).sqrt()
    }
}

/// Gains and limits of [`WaypointAutopilot`], defaults from the benchmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaypointAutopilotSettings {
    /// Airspeed held, ft/s. By default, this is 550.
    pub airspeed_ftps: f64,
    /// Proportional throttle gain, per ft/s of airspeed error; the throttle
    /// reference is clipped to `[0, 1]`. By default, this is 0.25.
    pub throttle_gain: f64,
    /// Altitude gain, g per ft of altitude error. By default, this is 0.005.
    pub altitude_gain: f64,
    /// Climb-rate gain, g per ft/s of `h_dot = vt sin(gamma)` (computed as
    /// [`sin_flight_path_angle`], without the angle itself). By default,
    /// this is 0.02.
    pub climb_rate_gain: f64,
    /// Heading gain, rad of bank per rad of heading error. By default, this
    /// is 5.
    pub heading_gain: f64,
    /// Yaw-rate damping of the bank command, rad per rad/s. By default, this
    /// is 0.5.
    pub yaw_rate_gain: f64,
    /// Largest bank command, deg. By default, this is 65.
    pub max_bank_deg: f64,
    /// Bank-angle gain of the roll-rate command, 1/s. By default, this is
    /// 0.75.
    pub roll_gain: f64,
    /// Roll-rate damping of the roll-rate command. By default, this is 0.5.
    pub roll_rate_gain: f64,
    /// Range of the `Nz_ref` command, g. By default, this is `[-1, 4]`.
    pub nz_limits_g: [f64; 2],
    /// At or above the target altitude and banked at least this much (deg),
    /// no negative g is commanded (`Nz_ref >= 0`). By default, this is 15.
    pub no_negative_g_bank_deg: f64,
    /// A waypoint is captured within this slant range, ft (strictly less).
    /// By default, this is 250.
    pub capture_range_ft: f64,
    /// The task ends this long after the last capture, s (strictly more).
    /// By default, this is 5.
    pub finish_delay_s: f64,
}

impl Default for WaypointAutopilotSettings {
    fn default() -> Self {
        Self {
            airspeed_ftps: 550.0,
            throttle_gain: 0.25,
            altitude_gain: 0.005,
            climb_rate_gain: 0.02,
            heading_gain: 5.0,
            yaw_rate_gain: 0.5,
            max_bank_deg: 65.0,
            roll_gain: 0.75,
            roll_rate_gain: 0.5,
            nz_limits_g: [-1.0, 4.0],
            no_negative_g_bank_deg: 15.0,
            capture_range_ft: 250.0,
            finish_delay_s: 5.0,
        }
    }
}

/// Degrees to radians as `deg * (pi / 180)`.
#[inline]
fn deg2rad(deg: f64) -> f64 {
    deg * (PI / 180.0)
}

/// Flight-path angle `gamma` (rad) of aircraft state `x`:
/// `asin((cos a sin th - sin a cos th cos ph) cos b - cos th sin ph sin b)`.
#[inline]
#[must_use]
pub fn flight_path_angle(x: &StateVector) -> f64 {
    flight_path_angle_with_trig(&StateTrig::new(x))
}

/// [`flight_path_angle`] from the sines and cosines of the state's angles
/// (`trig` = [`StateTrig::new`]`(x)`; bit-identical to
/// [`flight_path_angle`] then).
#[inline]
#[must_use]
pub fn flight_path_angle_with_trig(trig: &StateTrig) -> f64 {
    sin_flight_path_angle_arg(trig).asin()
}

/// `sin(gamma)` of [`flight_path_angle`] without the `asin` and `sin`: the
/// `asin`'s argument where it lies in `[-1, 1]` (`sin(asin(z)) = z`, to
/// within rounding; this is the exact value), NaN elsewhere (as
/// `flight_path_angle(x).sin()` is). `trig` = [`StateTrig::new`]`(x)`.
#[inline(always)]
#[must_use]
pub fn sin_flight_path_angle<T: Real>(trig: &StateTrig<T>) -> T {
    let z = sin_flight_path_angle_arg(trig);
    T::select(z.abs().le(T::splat(1.0)), z, T::splat(f64::NAN))
}

/// The argument of the `asin` of [`flight_path_angle`].
#[inline(always)]
fn sin_flight_path_angle_arg<T: Real>(t: &StateTrig<T>) -> T {
    (t.cos_alpha * t.sin_theta - t.sin_alpha * t.cos_theta * t.cos_phi) * t.cos_beta
        - t.cos_theta * t.sin_phi * t.sin_beta
}

/// The benchmark's waypoint follower: airspeed hold by throttle, altitude
/// hold by `Nz_ref` with a level-turn term, heading by a bank command turned
/// into a stability roll-rate command; after the last waypoint, wings level
/// at the last altitude, finished [`WaypointAutopilotSettings::finish_delay_s`]
/// later.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointAutopilot {
    /// Shared by the clones (a modal guidance law's copies), so that a
    /// batch finds them equal by address.
    settings: Arc<WaypointAutopilotSettings>,
    waypoints: Vec<Waypoint>,
    target: usize,
    done_time_s: Option<f64>,
}

impl WaypointAutopilot {
    /// An autopilot flying `waypoints` in order with `settings`.
    ///
    /// # Errors
    /// [`AutopilotError`] for an empty list or a non-finite coordinate.
    pub fn new(
        waypoints: Vec<Waypoint>,
        settings: WaypointAutopilotSettings,
    ) -> Result<Self, AutopilotError> {
        if waypoints.is_empty() {
            return Err(AutopilotError::NoWaypoints);
        }
        for (i, w) in waypoints.iter().enumerate() {
            for (field, v) in [
                ("east_ft", w.east_ft),
                ("north_ft", w.north_ft),
                ("alt_ft", w.alt_ft),
            ] {
                if !v.is_finite() {
                    return Err(AutopilotError::NonFiniteWaypoint {
                        index: i,
                        field,
                        value: v,
                    });
                }
            }
        }
        Ok(Self {
            settings: Arc::new(settings),
            waypoints,
            target: 0,
            done_time_s: None,
        })
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &WaypointAutopilotSettings {
        &self.settings
    }

    /// The waypoints.
    #[must_use]
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.waypoints
    }

    /// The index of the waypoint being flown to; equal to the number of
    /// waypoints once all are captured.
    #[must_use]
    pub fn target_index(&self) -> usize {
        self.target
    }

    /// Sets the target waypoint (e.g. when a simulator locates captures
    /// itself); `index >= len` means done, with the done time `t_s`.
    pub fn set_target(&mut self, index: usize, t_s: f64) {
        self.target = index.min(self.waypoints.len());
        self.done_time_s = (self.target == self.waypoints.len()).then_some(t_s);
    }

    /// When the last waypoint was captured, s.
    #[must_use]
    pub fn done_time_s(&self) -> Option<f64> {
        self.done_time_s
    }

    /// The waypoint this autopilot flies to now, or that its task is done.
    #[inline(always)]
    #[must_use]
    pub fn target(&self) -> WaypointTarget {
        // `waypoints` is never empty (see `new`).
        let last_alt_ft = self.waypoints.last().map_or(0.0, |w| w.alt_ft);
        match self.waypoints.get(self.target) {
            Some(w) => WaypointTarget {
                east_ft: w.east_ft,
                north_ft: w.north_ft,
                alt_ft: w.alt_ft,
                done: false,
            },
            None => WaypointTarget {
                east_ft: 0.0,
                north_ft: 0.0,
                alt_ft: last_alt_ft,
                done: true,
            },
        }
    }

    /// The heading command (rad) to waypoint `w`:
    /// `psi_cmd = wrap(pi/2 - atan2(d_north, d_east))`.
    #[must_use]
    pub fn heading_command_rad(w: &Waypoint, x: &StateVector) -> f64 {
        heading_command_rad_of(w.east_ft, w.north_ft, x)
    }

    /// The bank command (rad) that tracks heading `psi_cmd`.
    #[must_use]
    pub fn bank_command_rad(&self, x: &StateVector, psi_cmd: f64) -> f64 {
        self.settings.bank_command_rad(x, psi_cmd)
    }
}

/// What [`WaypointAutopilotSettings::references`] flies to: a waypoint, or
/// (where `done` holds) wings level at the last waypoint's altitude
/// `alt_ft` (of one run, or of each run of a batch: see
/// [`f16_dynamics::real`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaypointTarget<T: Real = f64> {
    /// East position of the waypoint, ft (unused where `done`).
    pub east_ft: T,
    /// North position of the waypoint, ft (unused where `done`).
    pub north_ft: T,
    /// Altitude of the waypoint, or the last one's where `done`, ft.
    pub alt_ft: T,
    /// Where the task is done.
    pub done: T::Mask,
}

impl<T: Real> WaypointTarget<T> {
    /// The targets of a batch's runs, lane `i` from `runs(i)`.
    #[inline(always)]
    pub fn from_runs(runs: impl Fn(usize) -> WaypointTarget) -> Self {
        Self {
            east_ft: T::from_fn(|i| runs(i).east_ft),
            north_ft: T::from_fn(|i| runs(i).north_ft),
            alt_ft: T::from_fn(|i| runs(i).alt_ft),
            done: T::mask_from_fn(|i| runs(i).done),
        }
    }
}

/// [`WaypointAutopilot::heading_command_rad`] to the waypoint at
/// `(east_ft, north_ft)`, lane by lane.
#[inline(always)]
fn heading_command_rad_of<T: Real>(east_ft: T, north_ft: T, x: &[T; NUM_STATES]) -> T {
    let de = east_ft - x[idx::EAST];
    let dn = north_ft - x[idx::NORTH];
    wrap_to_pi_of(T::splat(PI / 2.0) - atan2_of(dn, de))
}

/// `v.clamp(lo, hi)` lane by lane ([`f64::clamp`]: NaN stays NaN).
#[inline(always)]
fn clamp<T: Real>(v: T, lo: f64, hi: f64) -> T {
    let v = T::select(v.lt(T::splat(lo)), T::splat(lo), v);
    T::select(v.gt(T::splat(hi)), T::splat(hi), v)
}

/// The benchmark's waypoint law, written once for one run or a batch
/// (`T` as in [`f16_dynamics::real`]): [`WaypointAutopilot`] flies it for
/// its current [`WaypointAutopilot::target`].
impl WaypointAutopilotSettings {
    /// The throttle reference: airspeed error times the gain, in `[0, 1]`.
    #[inline(always)]
    fn throttle<T: Real>(&self, x: &[T; NUM_STATES]) -> T {
        clamp(
            (T::splat(self.airspeed_ftps) - x[idx::VT]) * self.throttle_gain,
            0.0,
            1.0,
        )
    }

    /// `Nz` command of the altitude loop (before the turn term).
    #[inline(always)]
    fn nz_altitude<T: Real>(&self, x: &[T; NUM_STATES], trig: &StateTrig<T>, alt_cmd_ft: T) -> T {
        let h_dot = x[idx::VT] * sin_flight_path_angle(trig);
        (alt_cmd_ft - x[idx::ALT]) * self.altitude_gain - h_dot * self.climb_rate_gain
    }

    /// `Nz` within its limits.
    #[inline(always)]
    fn clip_nz<T: Real>(&self, nz: T) -> T {
        let [lo, hi] = self.nz_limits_g;
        nz.min(T::splat(hi)).max(T::splat(lo))
    }

    /// The bank command (rad) that tracks heading `psi_cmd`.
    #[inline(always)]
    fn bank_command_rad<T: Real>(&self, x: &[T; NUM_STATES], psi_cmd: T) -> T {
        let max = deg2rad(self.max_bank_deg);
        let phi = wrap_to_pi_of(psi_cmd - wrap_to_pi_of(x[idx::PSI])) * self.heading_gain
            - x[idx::R] * self.yaw_rate_gain;
        phi.min(T::splat(max)).max(T::splat(-max))
    }

    /// The roll-rate command (rad/s) that tracks bank `phi_cmd`.
    #[inline(always)]
    fn roll_rate_command<T: Real>(&self, x: &[T; NUM_STATES], phi_cmd: T) -> T {
        (phi_cmd - x[idx::PHI]) * self.roll_gain - x[idx::P] * self.roll_rate_gain
    }

    /// The references once the last waypoint is reached: wings level,
    /// holding its altitude, at `throttle`. A method, not a closure: a
    /// closure called twice is left out of line, and out of line it is not
    /// compiled for a batch's vector instructions (each lane operation
    /// becomes a call).
    #[inline(always)]
    fn done_references<T: Real>(
        &self,
        target: &WaypointTarget<T>,
        x: &[T; NUM_STATES],
        trig: &StateTrig<T>,
        throttle: T,
    ) -> References<T> {
        References {
            nz_g: self.clip_nz(self.nz_altitude(x, trig, target.alt_ft)),
            ps_radps: self.roll_rate_command(x, T::splat(0.0)),
            ny_r: T::splat(0.0),
            throttle,
        }
    }

    /// The inner-loop references towards `target` at state `x`, whose
    /// sines and cosines are `trig` (= [`StateTrig::new`]`(x)`).
    #[inline(always)]
    #[must_use]
    pub fn references<T: Real>(
        &self,
        target: &WaypointTarget<T>,
        x: &[T; NUM_STATES],
        trig: &StateTrig<T>,
    ) -> References<T> {
        let zero = T::splat(0.0);
        let throttle = self.throttle(x);
        if T::all(target.done) {
            return self.done_references(target, x, trig, throttle);
        }
        let psi_cmd = heading_command_rad_of(target.east_ft, target.north_ft, x);
        let phi_cmd = self.bank_command_rad(x, psi_cmd);
        let phi = x[idx::PHI];
        let nz_alt = self.nz_altitude(x, trig, target.alt_ft);
        // Level-turn load factor 1/cos(phi) - 1 (exactly 0 wings level).
        let nz_roll = T::select(phi.abs().le(zero), zero, T::splat(1.0) / trig.cos_phi - 1.0);
        let climbing = (target.alt_ft - x[idx::ALT]).gt(zero);
        let sum = nz_alt + nz_roll;
        // At or above the target in a bank: no negative g.
        let nz = T::select(
            climbing | phi.abs().lt(T::splat(deg2rad(self.no_negative_g_bank_deg))),
            sum,
            sum.max(zero),
        );
        let flying = References {
            nz_g: self.clip_nz(nz),
            ps_radps: self.roll_rate_command(x, phi_cmd),
            ny_r: zero,
            throttle,
        };
        if !T::any(target.done) {
            return flying;
        }
        let d = self.done_references(target, x, trig, throttle);
        References {
            nz_g: T::select(target.done, d.nz_g, flying.nz_g),
            ps_radps: T::select(target.done, d.ps_radps, flying.ps_radps),
            ny_r: zero,
            throttle,
        }
    }
}

impl WaypointAutopilot {
    /// The body of [`Autopilot::references`].
    #[inline(always)]
    fn references_impl(&self, x: &StateVector, trig: &StateTrig) -> References {
        self.settings.references(&self.target(), x, trig)
    }
}

impl Autopilot for WaypointAutopilot {
    fn references(&self, x: &StateVector) -> References {
        self.references_impl(x, &StateTrig::new(x))
    }

    /// As [`Autopilot::references`] (bit-identical for `trig` =
    /// [`StateTrig::new`]`(x)`), without computing the sines and cosines.
    fn references_with_trig(&self, x: &StateVector, trig: &StateTrig) -> References {
        self.references_impl(x, trig)
    }

    /// Every lane in one pass of [`WaypointAutopilotSettings::references`]
    /// where the lanes' settings agree (lane by lane otherwise).
    #[inline(always)]
    fn references_lanes<T: Real, const W: usize>(
        modes: &[Option<&Self>; W],
        x: &[T; NUM_STATES],
        trig: &StateTrig<T>,
    ) -> References<T> {
        let Some(first) = modes.iter().flatten().next() else {
            return References::from_lanes(&[References::default(); W]);
        };
        let same =
            |m: &&Self| Arc::ptr_eq(&m.settings, &first.settings) || m.settings == first.settings;
        if !modes.iter().flatten().all(same) {
            return lane_by_lane(modes, x, trig);
        }
        // A lane not needed flies the first lane's target.
        // A plain loop: `array::from_fn`'s closure was left out of line
        // (1.6% of a sweep's samples: perf, issue 25 step 9).
        let mut targets = [first.target(); W];
        for (t, m) in targets.iter_mut().zip(modes) {
            if let Some(m) = m {
                *t = m.target();
            }
        }
        let target = WaypointTarget::from_runs(|i| targets[i]);
        first.settings.references(&target, x, trig)
    }

    fn advance(&mut self, t_s: f64, x: &StateVector) -> bool {
        let Some(w) = self.waypoints.get(self.target) else {
            return false;
        };
        if w.slant_range_ft(x) < self.settings.capture_range_ft {
            self.target += 1;
            if self.target == self.waypoints.len() {
                self.done_time_s = Some(t_s);
            }
            true
        } else {
            false
        }
    }

    fn is_finished(&self, t_s: f64) -> bool {
        self.done_time_s
            .is_some_and(|d| t_s > d + self.settings.finish_delay_s)
    }

    fn reset(&mut self) {
        self.target = 0;
        self.done_time_s = None;
    }
}

/// Bad autopilot configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AutopilotError {
    /// The waypoint list is empty.
    #[error("`waypoints` must hold at least one waypoint")]
    NoWaypoints,
    /// A waypoint coordinate is NaN or infinite.
    #[error(
        "waypoint {index}: `{field}` must be finite, got {}",
        f16_dynamics::Compact(*.value)
    )]
    NonFiniteWaypoint {
        /// Position in the list.
        index: usize,
        /// `east_ft`, `north_ft` or `alt_ft`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}
