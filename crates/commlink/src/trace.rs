//! A sampled on/off trace over `[0, horizon_s]` and cursors to query it.

use crate::error::{LinkError, Result, seconds};

/// The largest number of grid points [`LinkTrace::mask_into`] produces
/// (`2^32`), so that a mistyped `dt_s` cannot exhaust memory.
pub const MAX_MASK_LEN: usize = 1 << 32;

/// One sampled realisation of the link state `X(t)` on `[0, horizon_s]`,
/// stored as its switching times.
///
/// Invariants (checked by [`LinkTrace::from_switches`], kept by every
/// sampler): the switching times are finite, strictly increasing and in
/// `(0, horizon_s]`; the state alternates at each of them, starting from
/// [`LinkTrace::initial_on`].
///
/// The state is right-continuous: at a switching time `s` the trace already
/// has the new state. Before `t = 0` (and for a NaN time) it reports the
/// initial state; after `horizon_s` the state at the horizon is held (the
/// trace knows nothing beyond it, so sample it over the whole simulation).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkTrace {
    initial_on: bool,
    switches_s: Vec<f64>,
    horizon_s: f64,
}

impl LinkTrace {
    /// A trace from its initial state, switching times (s) and horizon (s).
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `horizon_s` if the horizon is not a finite
    /// duration `>= 0`; [`LinkError::OutOfRange`] naming `switches_s` for a
    /// switching time outside `(0, horizon_s]`; [`LinkError::NotIncreasing`]
    /// naming `switches_s` if the times are not strictly increasing.
    pub fn from_switches(initial_on: bool, switches_s: Vec<f64>, horizon_s: f64) -> Result<Self> {
        let horizon_s = seconds("horizon_s", horizon_s)?;
        let mut previous = 0.0;
        for &s in &switches_s {
            if !(s > 0.0 && s <= horizon_s) {
                return Err(LinkError::OutOfRange {
                    field: "switches_s",
                    value: s,
                    allowed: "in (0, horizon_s]",
                });
            }
            if s <= previous {
                return Err(LinkError::NotIncreasing {
                    field: "switches_s",
                    value: s,
                    previous,
                });
            }
            previous = s;
        }
        Ok(Self {
            initial_on,
            switches_s,
            horizon_s,
        })
    }

    /// Empties the trace for refilling by a sampler, keeping its allocation.
    pub(crate) fn reset(&mut self, initial_on: bool, horizon_s: f64) {
        self.initial_on = initial_on;
        self.horizon_s = horizon_s;
        self.switches_s.clear();
    }

    /// Appends a switching time; the caller keeps the invariants.
    #[inline]
    pub(crate) fn push_switch(&mut self, t_s: f64) {
        self.switches_s.push(t_s);
    }

    /// Removes the last switching time (merging a zero-length interval).
    #[inline]
    pub(crate) fn pop_switch(&mut self) -> Option<f64> {
        self.switches_s.pop()
    }

    /// Flips the initial state (a zero-length first interval).
    pub(crate) fn flip_initial(&mut self) {
        self.initial_on = !self.initial_on;
    }

    /// The state at `t = 0`.
    #[must_use]
    pub const fn initial_on(&self) -> bool {
        self.initial_on
    }

    /// The switching times (s), strictly increasing, in `(0, horizon_s]`.
    #[must_use]
    pub fn switches_s(&self) -> &[f64] {
        &self.switches_s
    }

    /// The end of the sampled interval `[0, horizon_s]` (s).
    #[must_use]
    pub const fn horizon_s(&self) -> f64 {
        self.horizon_s
    }

    /// The state after `count` switches.
    #[inline]
    const fn state_after(&self, count: usize) -> bool {
        self.initial_on ^ (count % 2 == 1)
    }

    /// The number of switching times `<= t_s`.
    #[inline]
    fn count_until(&self, t_s: f64) -> usize {
        self.switches_s.partition_point(|&s| s <= t_s)
    }

    /// `X(t_s)`: whether the link is on at `t_s` (s), by binary search,
    /// `O(log n)`. For increasing query times use a [`TraceCursor`].
    #[must_use]
    pub fn is_on(&self, t_s: f64) -> bool {
        self.state_after(self.count_until(t_s))
    }

    /// The first switching time strictly after `t_s` (s), or `None` if the
    /// state does not change again before the horizon. A simulator stops its
    /// integrator there.
    #[must_use]
    pub fn next_switch_after(&self, t_s: f64) -> Option<f64> {
        self.switches_s.get(self.count_until(t_s)).copied()
    }

    /// Whether the link is on for the whole interval `[start_s, end_s]`: on at
    /// `start_s` and no switch in `(start_s, end_s]`. An interval reaching
    /// past the horizon counts the held final state.
    #[must_use]
    pub fn is_on_throughout(&self, start_s: f64, end_s: f64) -> bool {
        let k = self.count_until(start_s);
        self.state_after(k) && self.switches_s.get(k).is_none_or(|&s| s > end_s)
    }

    /// A cursor for queries at non-decreasing times, `O(1)` amortized each.
    #[must_use]
    pub fn cursor(&self) -> TraceCursor<'_> {
        TraceCursor {
            trace: self,
            count: 0,
            last_t_s: f64::NEG_INFINITY,
        }
    }

    /// A cursor already positioned at `t_s` (s) by binary search, for
    /// queries at times `>= t_s` that start late in a long trace.
    #[must_use]
    pub fn cursor_at(&self, t_s: f64) -> TraceCursor<'_> {
        if t_s.is_nan() {
            return self.cursor();
        }
        TraceCursor {
            trace: self,
            count: self.count_until(t_s),
            last_t_s: t_s,
        }
    }

    /// The intervals `(start_s, end_s, on)` covering `[0, horizon_s]` in
    /// order (zero-length only for a zero horizon).
    pub fn intervals(&self) -> impl Iterator<Item = (f64, f64, bool)> + '_ {
        let n = self.switches_s.len();
        (0..=n).filter_map(move |i| {
            let start = if i == 0 { 0.0 } else { self.switches_s[i - 1] };
            let end = if i == n {
                self.horizon_s
            } else {
                self.switches_s[i]
            };
            (i == 0 || start < end || i < n).then_some((start, end, self.state_after(i)))
        })
    }

    /// Total time on in `[0, horizon_s]` (s).
    #[must_use]
    pub fn on_time_s(&self) -> f64 {
        self.intervals()
            .filter(|iv| iv.2)
            .map(|(a, b, _)| b - a)
            .sum()
    }

    /// The fraction of `[0, horizon_s]` the link is on; for a zero horizon,
    /// 1 or 0 from the initial state.
    #[must_use]
    pub fn on_fraction(&self) -> f64 {
        if self.horizon_s > 0.0 {
            self.on_time_s() / self.horizon_s
        } else if self.initial_on {
            1.0
        } else {
            0.0
        }
    }

    /// The on/off mask `X(k dt_s)` on the uniform grid `t_k = k dt_s`,
    /// `k = 0, ..., floor(horizon_s / dt_s)` (the paper's square wave), written
    /// into `out` (cleared first; its allocation is reused).
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `dt_s` unless it is finite and `> 0`
    /// and the grid has at most [`MAX_MASK_LEN`] points.
    pub fn mask_into(&self, dt_s: f64, out: &mut Vec<bool>) -> Result<()> {
        let points = self.horizon_s / dt_s;
        if !(dt_s.is_finite() && dt_s > 0.0 && points < MAX_MASK_LEN as f64) {
            return Err(LinkError::OutOfRange {
                field: "dt_s",
                value: dt_s,
                allowed: "finite, > 0 and at least horizon_s / 2^32",
            });
        }
        #[expect(
            clippy::cast_possible_truncation,
            reason = "points is finite, >= 0 and below 2^32, checked above"
        )]
        let n = points.floor() as usize + 1;
        out.clear();
        out.reserve(n);
        let mut cursor = self.cursor();
        // t_k = k * dt (not an accumulated sum), so the grid does not drift.
        out.extend((0..n).map(|k| cursor.is_on(k as f64 * dt_s)));
        Ok(())
    }

    /// [`LinkTrace::mask_into`] into a new vector.
    ///
    /// # Errors
    /// As [`LinkTrace::mask_into`].
    pub fn mask(&self, dt_s: f64) -> Result<Vec<bool>> {
        let mut out = Vec::new();
        self.mask_into(dt_s, &mut out)?;
        Ok(out)
    }
}

/// A read position in a [`LinkTrace`] for queries at non-decreasing times.
///
/// Each query advances past the switches since the previous one, so `m`
/// monotone queries over a trace of `n` switches cost `O(m + n)` in all; a
/// query earlier than the previous one falls back to a binary search
/// (correct, `O(log n)`). Queries allocate nothing.
#[derive(Debug, Clone)]
pub struct TraceCursor<'a> {
    trace: &'a LinkTrace,
    /// Number of switching times `<= last_t_s`.
    count: usize,
    last_t_s: f64,
}

impl TraceCursor<'_> {
    #[inline]
    fn seek(&mut self, t_s: f64) -> usize {
        let s = &self.trace.switches_s;
        if t_s >= self.last_t_s {
            while self.count < s.len() && s[self.count] <= t_s {
                self.count += 1;
            }
        } else {
            // Backwards (or NaN): correct but not amortized.
            self.count = self.trace.count_until(t_s);
        }
        // A NaN time never satisfies `t_s >= last`, so it cannot poison the
        // cursor: keep the last valid time.
        if !t_s.is_nan() {
            self.last_t_s = t_s;
        }
        self.count
    }

    /// `X(t_s)`, as [`LinkTrace::is_on`].
    #[inline]
    pub fn is_on(&mut self, t_s: f64) -> bool {
        let k = self.seek(t_s);
        self.trace.state_after(k)
    }

    /// As [`LinkTrace::next_switch_after`].
    #[inline]
    pub fn next_switch_after(&mut self, t_s: f64) -> Option<f64> {
        let k = self.seek(t_s);
        self.trace.switches_s.get(k).copied()
    }

    /// As [`LinkTrace::is_on_throughout`]; advances the cursor to `start_s`
    /// only.
    #[inline]
    pub fn is_on_throughout(&mut self, start_s: f64, end_s: f64) -> bool {
        let k = self.seek(start_s);
        self.trace.state_after(k) && self.trace.switches_s.get(k).is_none_or(|&s| s > end_s)
    }

    /// The trace this cursor reads.
    #[must_use]
    pub const fn trace(&self) -> &LinkTrace {
        self.trace
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn square() -> LinkTrace {
        LinkTrace::from_switches(true, vec![1.0, 3.0, 3.5], 5.0).unwrap()
    }

    #[test]
    fn a_positioned_cursor_agrees_with_the_trace() {
        let tr = square();
        for start in [0.0, 0.5, 1.0, 3.2, 4.9] {
            let mut c = tr.cursor_at(start);
            for k in 0..40 {
                let t = start + f64::from(k) * 0.13;
                assert_eq!(c.is_on(t), tr.is_on(t), "start {start} t {t}");
            }
        }
    }

    #[test]
    fn queries_are_right_continuous() {
        let t = square();
        let expect = [
            (-1.0, true),
            (0.0, true),
            (0.999, true),
            (1.0, false),
            (2.9, false),
            (3.0, true),
            (3.5, false),
            (5.0, false),
            (9.0, false),
        ];
        let mut c = t.cursor();
        for &(time, on) in &expect {
            assert_eq!(t.is_on(time), on, "t = {time}");
            assert_eq!(c.is_on(time), on, "cursor t = {time}");
        }
        // Backwards query through the cursor still answers correctly.
        assert!(c.is_on(0.5));
        assert_eq!(t.next_switch_after(1.0), Some(3.0));
        assert_eq!(t.next_switch_after(0.0), Some(1.0));
        assert_eq!(t.next_switch_after(3.5), None);
        assert!(t.is_on_throughout(0.0, 0.99));
        assert!(!t.is_on_throughout(0.0, 1.0));
        assert!(t.is_on_throughout(3.0, 3.4));
        assert!(!t.is_on_throughout(2.0, 2.1));
    }

    #[test]
    fn on_time_and_mask() {
        let t = square();
        assert_relative_eq!(t.on_time_s(), 1.5);
        assert_relative_eq!(t.on_fraction(), 0.3);
        let m = t.mask(0.5).unwrap();
        assert_eq!(m.len(), 11);
        assert_eq!(
            m,
            [
                true, true, false, false, false, false, true, false, false, false, false
            ]
        );
        assert!(t.mask(0.0).is_err());
        assert!(t.mask(f64::NAN).is_err());
        assert!(t.mask(1e-300).is_err());
    }

    #[test]
    fn bad_switches_are_rejected() {
        assert!(matches!(
            LinkTrace::from_switches(true, vec![2.0, 1.0], 5.0),
            Err(LinkError::NotIncreasing {
                field: "switches_s",
                ..
            })
        ));
        assert!(matches!(
            LinkTrace::from_switches(true, vec![6.0], 5.0),
            Err(LinkError::OutOfRange {
                field: "switches_s",
                ..
            })
        ));
        assert!(matches!(
            LinkTrace::from_switches(true, vec![], f64::INFINITY),
            Err(LinkError::Rcp(_))
        ));
        let e = LinkTrace::from_switches(true, vec![], -1.0).unwrap_err();
        assert!(e.to_string().contains("horizon_s"), "{e}");
    }

    #[test]
    fn zero_horizon_trace() {
        let t = LinkTrace::from_switches(false, vec![], 0.0).unwrap();
        assert_eq!(t.intervals().count(), 1);
        assert_relative_eq!(t.on_fraction(), 0.0);
        assert_eq!(t.mask(0.1).unwrap(), [false]);
    }
}
