//! The simulator state vector `y` ([`SimState`]): its layout, named, and
//! the state at the current instant ([`Now`]). A leaf: every other part of
//! the run reads `y` through these names.
//!
//! `y` holds, in order:
//!
//! - the 13 aircraft states (`f16_dynamics::idx`), `0..NUM_STATES`;
//! - [`N_INTEGRATORS`] controller integrators of `(Nz, ps, Ny + r)` from
//!   [`INTEGRATORS`]: the on-board inner loop's or, under remote piloting,
//!   the station's on the on-board clock;
//! - [`N_INTEGRATORS`] integrators of the on-board level-hold fallback from
//!   [`FALLBACK_INTEGRATORS`] (remote piloting, link lost).

use f16_dynamics::{NUM_STATES, StateVector};

use crate::{SIM_STATES, SimState};

/// Integrators in each set, one per tracked output `(Nz, ps, Ny + r)`.
pub(crate) const N_INTEGRATORS: usize = 3;
/// First of the controller integrators in `y`, after the aircraft states.
pub(crate) const INTEGRATORS: usize = NUM_STATES;
/// First of the level-hold fallback's integrators in `y`, after the
/// controller integrators.
pub(crate) const FALLBACK_INTEGRATORS: usize = INTEGRATORS + N_INTEGRATORS;
/// Length of the leading part of `y` made of the aircraft states and the
/// controller integrators: what the continuous station reads delayed from
/// the history, and what the step-size control's error norm weighs (the
/// fallback's integrators are left out of both).
pub(crate) const AIRCRAFT_AND_INTEGRATORS: usize = FALLBACK_INTEGRATORS;

const _: () = assert!(FALLBACK_INTEGRATORS + N_INTEGRATORS == SIM_STATES);

/// The aircraft part of `y`.
#[inline]
pub(crate) fn aircraft(y: &SimState) -> StateVector {
    let mut x = [0.0; NUM_STATES];
    x.copy_from_slice(&y[..NUM_STATES]);
    x
}

/// The controller integrators of `y` (the whole state, or its first
/// [`AIRCRAFT_AND_INTEGRATORS`] components).
#[inline]
pub(crate) fn integrators(y: &[f64]) -> [f64; N_INTEGRATORS] {
    [y[INTEGRATORS], y[INTEGRATORS + 1], y[INTEGRATORS + 2]]
}

/// The level-hold fallback's integrators of `y`.
#[inline]
pub(crate) fn fallback_integrators(y: &SimState) -> [f64; N_INTEGRATORS] {
    [
        y[FALLBACK_INTEGRATORS],
        y[FALLBACK_INTEGRATORS + 1],
        y[FALLBACK_INTEGRATORS + 2],
    ]
}

/// The state at the current instant.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Now {
    /// Time, s.
    pub(crate) t: f64,
    /// The state.
    pub(crate) y: SimState,
    /// The right-hand side at `(t, y)` (the first stage of the next step).
    pub(crate) f0: SimState,
}
