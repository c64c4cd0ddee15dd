//! The dense-output history of a run: the accepted steps' interpolants,
//! from which the continuous station reads the delayed state `x(t - D)`
//! and integrators, so the delay costs no accuracy.

use super::state::AIRCRAFT_AND_INTEGRATORS;
use crate::SIM_STATES;
use crate::integrate::Segment;

/// How many of the oldest segments a read scans before it searches them
/// all.
const FRONT_SCAN: usize = 4;

/// Forgotten segments at the front of the buffer before it is compacted
/// (and at least as many as are held): each segment is then moved at most
/// once more.
const COMPACT_AFTER: usize = 64;

/// The accepted steps' segments in time order, and the step being computed.
///
/// The segments held are `segs[first..]`, one contiguous slice (cheaper to
/// read than a ring buffer's two): forgetting one moves `first` on, and the
/// forgotten ones are dropped from the front once they are many.
#[derive(Debug, Clone, Default)]
pub(crate) struct History {
    segs: Vec<Segment<SIM_STATES>>,
    /// The oldest segment held.
    first: usize,
    /// The step being computed, read by its own corrector pass (a step
    /// longer than the delay reads its own interpolant), by the event
    /// searches inside it and by the trajectory sink.
    pub(crate) tentative: Option<Segment<SIM_STATES>>,
}

impl History {
    /// An empty history with room for `n` segments.
    pub(crate) fn with_capacity(n: usize) -> Self {
        Self {
            segs: Vec::with_capacity(n),
            first: 0,
            tentative: None,
        }
    }

    /// Forgets everything (a new run).
    pub(crate) fn clear(&mut self) {
        self.segs.clear();
        self.first = 0;
        self.tentative = None;
    }

    /// The segments held, oldest first.
    #[inline(always)]
    fn held(&self) -> &[Segment<SIM_STATES>] {
        &self.segs[self.first..]
    }

    /// The aircraft states and the controller integrators (the first
    /// [`AIRCRAFT_AND_INTEGRATORS`] components of the state) at `t_s` into
    /// `out`: from the tentative step beyond the last accepted one, else
    /// from the segment holding `t_s` (the first one before the start of
    /// the history). NaN when there is nothing.
    #[inline(always)]
    pub(crate) fn read(&self, t_s: f64, out: &mut [f64; AIRCRAFT_AND_INTEGRATORS]) {
        let held = self.held();
        let seg = match (held.last(), &self.tentative) {
            (Some(last), Some(tent)) if t_s > last.t1_s() => tent,
            (None, Some(tent)) => tent,
            (Some(last), _) if t_s >= last.t0_s => last,
            (Some(_), _) => {
                // The first segment starting after `t_s`: the segments
                // kept end after the earliest delayed instant still read,
                // so a step's reads fall in the first few (a binary search
                // of them all costs more).
                let k = held[..held.len().min(FRONT_SCAN)]
                    .iter()
                    .position(|s| s.t0_s > t_s)
                    .unwrap_or_else(|| held.partition_point(|s| s.t0_s <= t_s));
                &held[k.saturating_sub(1)]
            }
            (None, None) => {
                *out = [f64::NAN; AIRCRAFT_AND_INTEGRATORS];
                return;
            }
        };
        seg.eval_into(t_s, out, 0);
    }

    /// Appends an accepted step and forgets the segments that end before
    /// `keep_from_s`, always keeping one.
    pub(crate) fn push(&mut self, seg: &Segment<SIM_STATES>, keep_from_s: f64) {
        self.segs.push(*seg);
        let held = &self.segs[self.first..];
        let forget = held[..held.len() - 1]
            .iter()
            .take_while(|s| s.t1_s() < keep_from_s)
            .count();
        self.first += forget;
        if self.first >= COMPACT_AFTER.max(self.segs.len() - self.first) {
            self.segs.drain(..self.first);
            self.first = 0;
        }
    }

    /// Number of segments held.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.held().len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A segment on `[t0, t0 + h]` whose first component is the line
    /// `a + b t` (exact in the segment's polynomial form).
    fn line(t0: f64, h: f64, a: f64, b: f64) -> Segment<SIM_STATES> {
        let mut r = [[0.0; SIM_STATES]; 5];
        r[0][0] = a + b * t0;
        r[1][0] = b * h;
        Segment {
            t0_s: t0,
            h_s: h,
            r,
        }
    }

    #[test]
    fn reads_across_segment_boundaries_come_from_the_segment_holding_the_instant() {
        // Three steps of different lines: reads must pick the right one,
        // including exactly at the boundaries.
        let mut h = History::with_capacity(4);
        h.push(&line(0.0, 1.0, 0.0, 1.0), f64::NEG_INFINITY);
        h.push(&line(1.0, 0.5, 10.0, 2.0), f64::NEG_INFINITY);
        h.push(&line(1.5, 2.0, 100.0, 3.0), f64::NEG_INFINITY);
        let mut out = [0.0; AIRCRAFT_AND_INTEGRATORS];
        for (t, want) in [
            (0.25, 0.25),
            (1.0, 12.0),
            (1.25, 12.5),
            (1.5, 104.5),
            (3.0, 109.0),
            (3.5, 110.5),
        ] {
            h.read(t, &mut out);
            assert!((out[0] - want).abs() < 1e-12, "t {t}: {} vs {want}", out[0]);
        }
        // Before the start: extrapolated from the first segment.
        h.read(-0.5, &mut out);
        assert!((out[0] + 0.5).abs() < 1e-12);
    }

    #[test]
    fn reads_beyond_the_oldest_segments_find_the_one_holding_the_instant() {
        // More segments than a read scans from the front: every instant
        // reads the segment holding it (line k has intercept 100 k).
        let mut h = History::with_capacity(16);
        let n = 3 * FRONT_SCAN;
        for k in 0..n {
            let t0 = 0.5 * f64::from(u32::try_from(k).unwrap());
            h.push(&line(t0, 0.5, 100.0 * t0, 0.0), f64::NEG_INFINITY);
        }
        let mut out = [0.0; AIRCRAFT_AND_INTEGRATORS];
        for j in 0..4 * n {
            let t = 0.125 * f64::from(u32::try_from(j).unwrap());
            h.read(t, &mut out);
            let want = 100.0 * (0.5 * (t / 0.5).floor());
            assert!((out[0] - want).abs() < 1e-9, "t {t}: {} vs {want}", out[0]);
        }
    }

    #[test]
    fn the_tentative_step_serves_reads_beyond_the_last_accepted_one() {
        let mut h = History::with_capacity(4);
        let mut out = [0.0; AIRCRAFT_AND_INTEGRATORS];
        h.read(0.5, &mut out);
        assert!(out[0].is_nan(), "nothing recorded yet");
        h.tentative = Some(line(0.0, 1.0, 5.0, 1.0));
        h.read(0.5, &mut out);
        assert!((out[0] - 5.5).abs() < 1e-12);
        h.push(&line(0.0, 1.0, 0.0, 1.0), f64::NEG_INFINITY);
        h.tentative = Some(line(1.0, 1.0, 50.0, 0.0));
        h.read(1.0, &mut out);
        assert!((out[0] - 1.0).abs() < 1e-12, "the end of the accepted step");
        h.read(1.5, &mut out);
        assert!(
            (out[0] - 50.0).abs() < 1e-12,
            "beyond it: the tentative step"
        );
    }

    #[test]
    fn pushing_forgets_segments_older_than_the_delay_but_keeps_one() {
        let mut h = History::with_capacity(4);
        for k in 0..10 {
            let t0 = f64::from(k);
            h.push(&line(t0, 1.0, 0.0, 1.0), t0 + 1.0 - 2.5);
        }
        // The last push kept what ends at or after 9 - 1.5 = 7.5: [7, 8],
        // [8, 9] and [9, 10].
        assert_eq!(h.len(), 3);
        h.push(&line(10.0, 1.0, 0.0, 1.0), f64::INFINITY);
        assert_eq!(h.len(), 1, "one segment always stays");
    }

    #[test]
    fn a_long_run_forgets_and_compacts_without_losing_a_held_segment() {
        // Many more segments than the buffer keeps forgotten ones: after
        // every push the held ones are those ending at or after the window
        // and every instant among them reads its own segment.
        let mut h = History::with_capacity(8);
        let mut out = [0.0; AIRCRAFT_AND_INTEGRATORS];
        for k in 0..5 * u32::try_from(COMPACT_AFTER).unwrap() {
            let t0 = 0.25 * f64::from(k);
            h.push(&line(t0, 0.25, 100.0 * t0, 0.0), t0 + 0.25 - 2.0);
            // Kept: those ending at or after t0 - 1.75, the last nine.
            let held = h.len();
            assert!(
                held == usize::try_from(k + 1).unwrap().min(9),
                "k {k}: {held}"
            );
            assert!(h.first < COMPACT_AFTER.max(held) || h.first == 0);
            for j in 0..held {
                let t = t0 - 0.25 * f64::from(u32::try_from(j).unwrap()) + 0.1;
                h.read(t, &mut out);
                let want = 100.0 * (t0 - 0.25 * f64::from(u32::try_from(j).unwrap()));
                assert!((out[0] - want).abs() < 1e-9, "k {k}, t {t}: {}", out[0]);
            }
        }
    }
}
