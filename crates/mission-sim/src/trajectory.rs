//! Recorded trajectories: [`Trajectory`] on the output grid `t = k /
//! rate_hz`, filled during a run by the event loop's sink.

use f16_dynamics::{ControlVector, StateVector};

use crate::integrate::Segment;
use crate::run::ClosedLoop;
use crate::{Guidance, SIM_STATES, SimState};

/// One sample of a recorded trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    /// Time, s.
    pub t_s: f64,
    /// The 13 aircraft states.
    pub x: StateVector,
    /// The controller integrators in use (station's under remote piloting).
    pub integrators: [f64; 3],
    /// The references the inner loop flew `[Nz_ref, ps_ref, Ny_r_ref,
    /// throttle]`.
    pub references: [f64; 4],
    /// The applied control `[throttle, elevator_deg, aileron_deg,
    /// rudder_deg]`.
    pub control: ControlVector,
    /// Whether commands arrived (the application mask).
    pub link_on: bool,
    /// The target waypoint index (true state).
    pub target: usize,
}

/// A trajectory on the output grid `t = k / rate_hz`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The output rate, Hz.
    pub rate_hz: f64,
    /// The samples.
    pub rows: Vec<TrajectoryRow>,
}

impl Trajectory {
    /// An empty trajectory at `rate_hz` (Hz).
    #[must_use]
    pub fn new(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            rows: Vec::new(),
        }
    }
}

/// Where a run's trajectory goes: the rows at the grid instants
/// `k / rate_hz` read from each accepted step's dense output (so they are
/// exact, whatever the step size), with the command and references the
/// right-hand side computes there. Recording evaluates the right-hand side
/// outside the step and changes nothing of the run (its evaluations are not
/// counted).
pub(crate) struct TrajectorySink {
    trajectory: Trajectory,
    /// The index `k` of the next grid instant.
    next_k: f64,
}

impl TrajectorySink {
    /// A sink into `trajectory` (cleared), starting with `first` at `t = 0`.
    pub(crate) fn start(mut trajectory: Trajectory, first: TrajectoryRow) -> Self {
        trajectory.rows.clear();
        trajectory.rows.push(first);
        Self {
            trajectory,
            next_k: 1.0,
        }
    }

    /// The trajectory recorded.
    pub(crate) fn into_trajectory(self) -> Trajectory {
        self.trajectory
    }

    /// Records the grid instants in the accepted step `seg`, which ends at
    /// `t1_s`.
    pub(crate) fn record<G: Guidance>(
        &mut self,
        lp: &mut ClosedLoop<'_, G>,
        seg: &Segment<SIM_STATES>,
        t1_s: f64,
    ) {
        let rate = self.trajectory.rate_hz;
        loop {
            let tk = self.next_k / rate;
            if tk > t1_s {
                break;
            }
            let mut yk: SimState = [0.0; SIM_STATES];
            seg.eval_into(tk, &mut yk, 0);
            let mut dk = [0.0; SIM_STATES];
            // The history already covers [.., t]: reads within this step use
            // the tentative segment.
            lp.hist.tentative = Some(*seg);
            let a = lp.rhs().eval(tk, &yk, &mut dk);
            lp.hist.tentative = None;
            self.trajectory.rows.push(TrajectoryRow {
                t_s: tk,
                x: crate::run::aircraft(&yk),
                integrators: a.integrators,
                references: a.refs.to_array(),
                control: a.u,
                link_on: lp.ctx.link.ok,
                target: lp.ctx.targets.now,
            });
            self.next_k += 1.0;
        }
    }
}
