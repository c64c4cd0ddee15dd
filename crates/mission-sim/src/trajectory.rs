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
    /// What each row holds.
    pub contents: RowContents,
    /// The samples.
    pub rows: Vec<TrajectoryRow>,
}

/// What the rows of a [`Trajectory`] hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RowContents {
    /// Everything: the states from the dense output and what the right-hand
    /// side computes there (an evaluation per row, outside the run).
    #[default]
    Full,
    /// The time, the aircraft states, the link mask and the target only;
    /// `integrators`, `references` and `control` are NaN. No evaluation of
    /// the right-hand side: the states are the dense output's, the same
    /// bits as in a full row (a sweep's minimum altitude needs no more).
    StatesOnly,
}

/// How a run's trajectory is recorded: the output rate and what the rows
/// hold ([`Simulator::fly_batch`](crate::Simulator::fly_batch)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recording {
    /// The output rate, Hz.
    pub rate_hz: f64,
    /// What each row holds.
    pub contents: RowContents,
}

impl Recording {
    /// Full rows at `rate_hz` (Hz).
    #[must_use]
    pub const fn full(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            contents: RowContents::Full,
        }
    }

    /// States-only rows at `rate_hz` (Hz) ([`RowContents::StatesOnly`]).
    #[must_use]
    pub const fn states_only(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            contents: RowContents::StatesOnly,
        }
    }
}

impl Trajectory {
    /// An empty trajectory of full rows at `rate_hz` (Hz).
    #[must_use]
    pub fn new(rate_hz: f64) -> Self {
        Self::recording(Recording::full(rate_hz))
    }

    /// An empty trajectory recorded as `recording` says.
    #[must_use]
    pub fn recording(recording: Recording) -> Self {
        Self {
            rate_hz: recording.rate_hz,
            contents: recording.contents,
            rows: Vec::new(),
        }
    }

    /// How this trajectory is recorded.
    #[must_use]
    pub const fn how(&self) -> Recording {
        Recording {
            rate_hz: self.rate_hz,
            contents: self.contents,
        }
    }
}

/// Where a run's trajectory goes: the rows at the grid instants
/// `k / rate_hz` read from each accepted step's dense output (so they are
/// exact, whatever the step size), with the command and references the
/// right-hand side computes there (full rows, [`RowContents::Full`]). Recording evaluates the right-hand side
/// outside the step and changes nothing of the run (its evaluations are not
/// counted).
pub(crate) struct TrajectorySink {
    trajectory: Trajectory,
    /// The index `k` of the next grid instant.
    next_k: f64,
}

impl TrajectorySink {
    /// A sink into `trajectory` (cleared), starting with `first` at `t = 0`
    /// (of which a states-only trajectory keeps what it records).
    pub(crate) fn start(mut trajectory: Trajectory, mut first: TrajectoryRow) -> Self {
        if trajectory.contents == RowContents::StatesOnly {
            first.integrators = [f64::NAN; 3];
            first.references = [f64::NAN; 4];
            first.control = [f64::NAN; 4];
        }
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
            let mut row = TrajectoryRow {
                t_s: tk,
                x: crate::run::aircraft(&yk),
                integrators: [f64::NAN; 3],
                references: [f64::NAN; 4],
                control: [f64::NAN; 4],
                link_on: lp.ctx.link.ok,
                target: lp.ctx.targets.now,
            };
            if self.trajectory.contents == RowContents::Full {
                let mut dk = [0.0; SIM_STATES];
                // The history already covers [.., t]: reads within this
                // step use the tentative segment.
                lp.hist.tentative = Some(*seg);
                let a = lp.rhs().eval(tk, &yk, &mut dk);
                lp.hist.tentative = None;
                row.integrators = a.integrators;
                row.references = a.refs.to_array();
                row.control = a.u;
            }
            self.trajectory.rows.push(row);
            self.next_k += 1.0;
        }
    }
}
