//! The seam for guidance laws: [`Guidance`], and any `f16_control::Autopilot`
//! as one through [`ModalAutopilot`].

use f16_control::{Autopilot, AutopilotError, References, Waypoint, WaypointAutopilot};
use f16_dynamics::real::Real;
use f16_dynamics::{NUM_STATES, StateTrig, StateVector};

/// A guidance law indexed by mode: the seam for user autopilots.
///
/// The simulator keeps the mode (the target waypoint index, `0..=n` with `n`
/// meaning all captured) itself, because it locates captures exactly and
/// must evaluate the law in the mode the station was in at a delayed
/// instant; `references` must be a pure function of `(target, x)`.
pub trait Guidance {
    /// The references for aircraft state `x` while flying to waypoint
    /// `target` (`target == n_waypoints` after the last capture).
    fn references(&self, target: usize, x: &StateVector) -> References;

    /// [`Guidance::references`] with the sines and cosines of `x`'s angles
    /// already computed as [`StateTrig::new`]`(x)` (the simulator shares
    /// them with the aircraft's derivative at the same state); must return
    /// what `references` returns. The default ignores `trig`.
    fn references_with_trig(&self, target: usize, x: &StateVector, trig: &StateTrig) -> References {
        let _ = trig;
        self.references(target, x)
    }

    /// [`Guidance::references_with_trig`] of a batch's runs: lane `i` of
    /// `x` (sines and cosines `trig`) flying to `targets[i]`. Lane `i` of
    /// the result must be, bit for bit, what `references_with_trig` returns
    /// for that lane alone; a `None` lane is not needed and its value is
    /// unspecified. The default calls `references_with_trig` lane by lane.
    #[inline(always)]
    fn references_lanes<T: Real, const W: usize>(
        &self,
        targets: &[Option<usize>; W],
        x: &[T; NUM_STATES],
        trig: &StateTrig<T>,
    ) -> References<T>
    where
        Self: Sized,
    {
        let runs: [References; W] = std::array::from_fn(|i| {
            targets[i].map_or_else(References::default, |target| {
                let xi: StateVector = std::array::from_fn(|k| x[k].lane(i));
                self.references_with_trig(target, &xi, &trig.lane(i))
            })
        });
        References::from_lanes(&runs)
    }
}

/// Any [`Autopilot`] as a [`Guidance`]: one copy of the autopilot per mode,
/// built once by a closure.
#[derive(Debug, Clone)]
pub struct ModalAutopilot<A> {
    modes: Vec<A>,
}

impl<A: Autopilot> ModalAutopilot<A> {
    /// `n_modes` copies, `make(k)` being the autopilot in mode `k` (flying to
    /// waypoint `k`; `k = n_modes - 1` is "done").
    pub fn new(n_modes: usize, make: impl FnMut(usize) -> A) -> Self {
        Self {
            modes: (0..n_modes.max(1)).map(make).collect(),
        }
    }
}

impl ModalAutopilot<WaypointAutopilot> {
    /// The benchmark's waypoint autopilot over `waypoints`, one copy per
    /// target index `0..=n`.
    ///
    /// # Errors
    /// As [`WaypointAutopilot::new`].
    pub fn waypoint(
        waypoints: &[Waypoint],
        settings: f16_control::WaypointAutopilotSettings,
    ) -> Result<Self, AutopilotError> {
        let base = WaypointAutopilot::new(waypoints.to_vec(), settings)?;
        Ok(Self::new(waypoints.len() + 1, |k| {
            let mut a = base.clone();
            a.set_target(k, 0.0);
            a
        }))
    }
}

impl<A: Autopilot> Guidance for ModalAutopilot<A> {
    #[inline]
    fn references(&self, target: usize, x: &StateVector) -> References {
        let k = target.min(self.modes.len() - 1);
        self.modes[k].references(x)
    }

    #[inline]
    fn references_with_trig(&self, target: usize, x: &StateVector, trig: &StateTrig) -> References {
        let k = target.min(self.modes.len() - 1);
        self.modes[k].references_with_trig(x, trig)
    }

    /// The modes' [`Autopilot::references_lanes`].
    #[inline(always)]
    fn references_lanes<T: Real, const W: usize>(
        &self,
        targets: &[Option<usize>; W],
        x: &[T; NUM_STATES],
        trig: &StateTrig<T>,
    ) -> References<T> {
        let last = self.modes.len() - 1;
        let mut modes = [None; W];
        for (m, t) in modes.iter_mut().zip(targets) {
            *m = t.map(|t| &self.modes[t.min(last)]);
        }
        A::references_lanes(&modes, x, trig)
    }
}

/// The benchmark's waypoint autopilot as a [`Guidance`].
pub type WaypointGuidance = ModalAutopilot<WaypointAutopilot>;
