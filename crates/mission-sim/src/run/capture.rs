//! Waypoint captures: the first instant the slant range to the target drops
//! below the capture range, located exactly on a step's dense output (or
//! checked on a grid, as the benchmark does), and what a run keeps of them.

use f16_control::Waypoint;
use f16_dynamics::idx;

use crate::integrate::Segment;
use crate::{CaptureCheck, SIM_STATES};

use super::plant::Plant;

/// Largest step of the exact capture root search, s (its tolerance).
const ROOT_TOL_S: f64 = 1e-12;
/// Equal parts of a step scanned for a capture before the bisection.
const SCAN_PIECES: u32 = 4;

impl<G> Plant<G> {
    /// The slant range (ft) from the position in `y` (the aircraft states)
    /// to waypoint `target` (`inf` past the last).
    pub(crate) fn slant_ft(&self, target: usize, y: &[f64]) -> f64 {
        self.waypoints.get(target).map_or(f64::INFINITY, |w| {
            slant_to(w, [y[idx::NORTH], y[idx::EAST], y[idx::ALT]])
        })
    }

    /// The slant range to `target` at `t` on the segment.
    pub(crate) fn slant_at(&self, seg: &Segment<SIM_STATES>, target: usize, t: f64) -> f64 {
        let [g] = self.slant_at_each(seg, target, &[t]);
        g
    }

    /// [`Self::slant_at`] at each of the times `ts`, side by side: the
    /// same bits, the square roots of the times in vector instructions
    /// rather than one after another.
    fn slant_at_each<const M: usize>(
        &self,
        seg: &Segment<SIM_STATES>,
        target: usize,
        ts: &[f64; M],
    ) -> [f64; M] {
        let Some(w) = self.waypoints.get(target) else {
            return [f64::INFINITY; M];
        };
        let mut g = [0.0; M];
        for (g, &t) in g.iter_mut().zip(ts) {
            let p = |i: usize| seg.component(i, t);
            *g = slant_to(w, [p(idx::NORTH), p(idx::EAST), p(idx::ALT)]);
        }
        g
    }

    /// The first capture of `target` in `(t0, t1]` on the segment, and the
    /// closest approach seen.
    pub(crate) fn find_capture(
        &self,
        seg: &Segment<SIM_STATES>,
        target: usize,
        t0: f64,
        t1: f64,
    ) -> (Option<f64>, f64) {
        match self.settings.capture {
            CaptureCheck::Grid { rate_hz } => self.capture_on_grid(seg, target, (t0, t1), rate_hz),
            CaptureCheck::Exact => self.capture_exact(seg, target, (t0, t1)),
        }
    }

    /// The first grid instant `k / rate_hz` in `(t0, t1]` inside the range.
    fn capture_on_grid(
        &self,
        seg: &Segment<SIM_STATES>,
        target: usize,
        (t0, t1): (f64, f64),
        rate_hz: f64,
    ) -> (Option<f64>, f64) {
        let r = self.capture_range_ft;
        let mut closest = f64::INFINITY;
        let mut k = (t0 * rate_hz).floor();
        loop {
            let tk = k / rate_hz;
            if tk > t1 {
                break;
            }
            if tk > t0 {
                let g = self.slant_at(seg, target, tk);
                closest = closest.min(g);
                if g < r {
                    return (Some(tk), closest);
                }
            }
            k += 1.0;
        }
        (None, closest)
    }

    /// The first instant in `(t0, t1]` below the range: a scan of
    /// [`SCAN_PIECES`] parts, then bisection to [`ROOT_TOL_S`].
    fn capture_exact(
        &self,
        seg: &Segment<SIM_STATES>,
        target: usize,
        (t0, t1): (f64, f64),
    ) -> (Option<f64>, f64) {
        let r = self.capture_range_ft;
        let mut closest = f64::INFINITY;
        let mut prev = t0;
        // The pieces' ends, the last `t1` itself; their ranges all at once
        // (those past a capture unused).
        let mut ts = [t1; SCAN_PIECES as usize];
        for (q, t) in (1..SCAN_PIECES).zip(&mut ts) {
            *t = t0 + (t1 - t0) * f64::from(q) / f64::from(SCAN_PIECES);
        }
        let gs = self.slant_at_each(seg, target, &ts);
        for (&tq, &g) in ts.iter().zip(&gs) {
            closest = closest.min(g);
            if g < r {
                // Bisection for the first instant below the range.
                let (mut a, mut b) = (prev, tq);
                while b - a > ROOT_TOL_S {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    if self.slant_at(seg, target, m) < r {
                        b = m;
                    } else {
                        a = m;
                    }
                }
                return (Some(b), closest);
            }
            prev = tq;
        }
        (None, closest)
    }
}

/// The slant range (ft) from `[north, east, alt]` (ft) to waypoint `w`.
#[inline(always)]
fn slant_to(w: &Waypoint, [north_ft, east_ft, alt_ft]: [f64; 3]) -> f64 {
    let de = w.east_ft - east_ft;
    let dn = w.north_ft - north_ft;
    let dh = w.alt_ft - alt_ft;
    let hr = (de * de + dn * dn).sqrt();
    (hr * hr + dh * dh).sqrt()
}

/// What a run keeps of its captures (the capture times themselves are the
/// simulator's `waypoint_times_s`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct CaptureTracker {
    /// When the last waypoint was captured.
    pub(crate) completed_at_s: Option<f64>,
    /// A capture located inside a step, the step being redone to end there.
    pub(crate) pending_s: Option<f64>,
    /// The closest approach (ft) to the first waypoint not captured.
    pub(crate) closest_miss_ft: f64,
    /// The smallest closing speed (ft/s) at a capture.
    pub(crate) min_closing_ftps: f64,
}

impl Default for CaptureTracker {
    fn default() -> Self {
        Self {
            completed_at_s: None,
            pending_s: None,
            closest_miss_ft: f64::INFINITY,
            min_closing_ftps: f64::INFINITY,
        }
    }
}

/// What the capture check found in an accepted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CaptureFound {
    /// No capture.
    None,
    /// A capture inside the step at this instant: redo the step to end
    /// there.
    Inside(f64),
    /// A capture at the step's end.
    AtEnd,
}

impl CaptureTracker {
    /// The capture check of the step `seg` on `(t0, t1]` towards `target`
    /// (`landed`: the step ends on the pending capture, which is then at
    /// its end).
    pub(crate) fn check<G>(
        &mut self,
        plant: &Plant<G>,
        seg: &Segment<SIM_STATES>,
        (t0, t1): (f64, f64),
        target: usize,
        landed: bool,
    ) -> CaptureFound {
        if self.completed_at_s.is_some() || landed {
            return CaptureFound::None;
        }
        let (tc, closest) = plant.find_capture(seg, target, t0, t1);
        self.closest_miss_ft = self.closest_miss_ft.min(closest);
        match tc {
            Some(tc) if tc < t1 => CaptureFound::Inside(tc),
            Some(_) => CaptureFound::AtEnd,
            None => CaptureFound::None,
        }
    }

    /// Whether the step from `t_stop`'s trial ends on the pending capture.
    #[allow(
        clippy::float_cmp,
        reason = "the stop is the capture time itself when it is the stop"
    )]
    pub(crate) fn lands_on_pending(&self, lands: bool, t_stop: f64) -> bool {
        self.pending_s.is_some_and(|cs| lands && cs == t_stop)
    }

    /// A capture of `target` at `t`, the end of the step `seg`: the closing
    /// speed by a central difference on the segment; the closest approach
    /// starts over for the next waypoint.
    pub(crate) fn on_capture<G>(
        &mut self,
        plant: &Plant<G>,
        seg: &Segment<SIM_STATES>,
        target: usize,
        t: f64,
    ) {
        self.pending_s = None;
        let dt = 1e-4 * seg.h_s.max(1e-3);
        let rate_ftps = (plant.slant_at(seg, target, t - dt) - plant.slant_at(seg, target, t)) / dt;
        self.min_closing_ftps = self.min_closing_ftps.min(rate_ftps);
        self.closest_miss_ft = f64::INFINITY;
    }
}

#[cfg(test)]
mod tests {
    use f16_dynamics::{NUM_STATES, StateVector};
    use rand::RngExt;

    use super::*;
    use crate::{Mission, ModalAutopilot, SimSettings};

    /// The four ranges side by side have the bits of the waypoint's own
    /// `slant_range_ft` at the dense output's state, one at a time, over
    /// random segments, times and targets (the last past the waypoints).
    #[test]
    fn slant_ranges_side_by_side_have_the_bits_of_one_at_a_time() {
        let mission = Mission::paper_s1();
        let mut ap = mission.autopilot;
        ap.capture_range_ft = mission.capture_range_ft;
        let g = ModalAutopilot::waypoint(&mission.waypoints, ap).unwrap();
        let plant = Plant::new(&mission, SimSettings::default(), g);
        let mut rng = commlink::substream_rng(25, 0, commlink::Substream::custom(10).unwrap());
        for case in 0..2000 {
            let (t0_s, h_s) = (rng.random_range(0.0..100.0), rng.random_range(0.0..0.5));
            let mut seg = Segment::constant(t0_s, h_s, &[0.0; SIM_STATES]);
            for row in &mut seg.r {
                for v in &mut row[idx::NORTH..=idx::ALT] {
                    *v = rng.random_range(-3.0e4..3.0e4);
                }
            }
            let ts: [f64; 4] = std::array::from_fn(|_| t0_s + rng.random_range(0.0..=1.0) * h_s);
            let target = case % (plant.waypoints.len() + 1);
            let side_by_side = plant.slant_at_each(&seg, target, &ts);
            for (&t, g) in ts.iter().zip(side_by_side) {
                let one = plant.waypoints.get(target).map_or(f64::INFINITY, |w| {
                    let mut y = [0.0; SIM_STATES];
                    seg.eval_into(t, &mut y, 0);
                    let x: StateVector = y[..NUM_STATES].try_into().unwrap();
                    w.slant_range_ft(&x)
                });
                assert_eq!(g.to_bits(), one.to_bits(), "case {case}, t = {t}");
                assert_eq!(plant.slant_at(&seg, target, t).to_bits(), one.to_bits());
            }
        }
    }
}
