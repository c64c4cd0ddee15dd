//! Failure checks: after each accepted step the state must be inside the
//! model's envelope (ground included), finite and inside the mission's
//! airspace; the first failing instant is located on the step.

use f16_dynamics::{EnvelopeViolation, NUM_STATES, idx};

use super::plant::Plant;
use super::state::INTEGRATORS;
use crate::integrate::Segment;
use crate::{FailureReason, SIM_STATES};

/// Halvings of the failure bisection.
const BISECTIONS: usize = 60;

impl<G> Plant<G> {
    /// Why the state `y` fails, if it does.
    pub(crate) fn check_state(&self, y: &[f64]) -> Option<FailureReason> {
        let mut x = [0.0; NUM_STATES];
        x.copy_from_slice(&y[..NUM_STATES]);
        if let Err(v) = self.envelope.check(&x) {
            return Some(match v {
                EnvelopeViolation::BelowGround { .. } => FailureReason::GroundImpact,
                EnvelopeViolation::NonFinite { .. } => FailureReason::NonFinite,
                other => FailureReason::Envelope(other),
            });
        }
        // Both sets of integrators, the controller's and the fallback's.
        if y[INTEGRATORS..SIM_STATES].iter().any(|v| !v.is_finite()) {
            return Some(FailureReason::NonFinite);
        }
        if let Some(a) = &self.airspace {
            for (bound, value, [lo, hi]) in [
                ("east_ft", x[idx::EAST], a.east_ft),
                ("north_ft", x[idx::NORTH], a.north_ft),
                ("alt_ft", x[idx::ALT], a.alt_ft),
            ] {
                if !(lo..=hi).contains(&value) {
                    return Some(FailureReason::AirspaceExit {
                        bound,
                        value_ft: value,
                    });
                }
            }
        }
        None
    }

    /// The first instant in `(t0, t1]` at which the state fails the checks,
    /// by bisection on the segment, with its reason (`reason`: the failure
    /// seen at `t1`).
    pub(crate) fn locate_failure(
        &self,
        seg: &Segment<SIM_STATES>,
        (t0, t1): (f64, f64),
        reason: FailureReason,
    ) -> (f64, FailureReason) {
        let mut y = [0.0; SIM_STATES];
        let (mut a, mut b, mut why) = (t0, t1, reason);
        for _ in 0..BISECTIONS {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            seg.eval_into(m, &mut y, 0);
            match self.check_state(&y) {
                Some(r) => {
                    b = m;
                    why = r;
                }
                None => a = m,
            }
        }
        (b, why)
    }
}
