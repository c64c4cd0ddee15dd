//! A bounded delay line for continuous signals sampled by a simulator.

use crate::error::{LinkError, Result, positive, seconds};

/// The largest capacity (samples) a [`DelayLine`] accepts, `2^24`.
pub const MAX_DELAY_LINE_CAPACITY: usize = 1 << 24;

/// How a [`DelayLine`] reads between two pushed samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Zero-order hold: the last sample at or before the read time (what a
    /// receiver of discrete commands applies). The default.
    #[default]
    ZeroOrderHold,
    /// Linear interpolation between the samples around the read time.
    Linear,
}

/// The settings of a [`DelayLine`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayLineSettings {
    /// The largest delay that will be read (s), e.g. `2 eps` or the maximum
    /// of a jittered control delay. By default 1 s.
    pub max_delay_s: f64,
    /// The smallest interval between two pushes (s), e.g. the simulator's
    /// step. By default 0.01 s.
    pub min_push_interval_s: f64,
    /// How to read between samples. By default zero-order hold.
    pub interpolation: Interpolation,
}

impl Default for DelayLineSettings {
    fn default() -> Self {
        Self {
            max_delay_s: 1.0,
            min_push_interval_s: 0.01,
            interpolation: Interpolation::ZeroOrderHold,
        }
    }
}

impl DelayLineSettings {
    /// The number of samples a delay line with these settings keeps:
    /// `ceil(max_delay_s / min_push_interval_s) + 2` (the samples spanning the
    /// maximum delay, plus the one before it and the newest).
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `max_delay_s` unless it is finite and
    /// `>= 0`; [`LinkError::OutOfRange`] naming `min_push_interval_s` unless
    /// it is finite and `> 0` and the capacity is at most
    /// [`MAX_DELAY_LINE_CAPACITY`].
    pub fn capacity(&self) -> Result<usize> {
        let max_delay = seconds("max_delay_s", self.max_delay_s)?;
        let dt = positive(
            "min_push_interval_s",
            self.min_push_interval_s,
            "finite and in (0, inf) s",
        )?;
        let spans = (max_delay / dt).ceil();
        if spans > (MAX_DELAY_LINE_CAPACITY - 2) as f64 {
            return Err(LinkError::OutOfRange {
                field: "min_push_interval_s",
                value: dt,
                allowed: "at least max_delay_s / (2^24 - 2)",
            });
        }
        #[expect(
            clippy::cast_possible_truncation,
            reason = "spans is finite, >= 0 and below 2^24, checked above"
        )]
        Ok(spans as usize + 2)
    }
}

/// A delay line of `N`-vectors: push `(t_s, value)` at increasing times,
/// read the signal at any earlier time `t_s - delay_s`.
///
/// Memory is a ring of [`DelayLineSettings::capacity`] samples allocated by
/// [`DelayLine::new`]; [`DelayLine::push`] and [`DelayLine::value_at`]
/// allocate nothing. Before the first push the signal is `initial`; after the
/// newest sample it is held (no extrapolation).
///
/// A read time within `1e-12 max(1, |t_s|)` s of a pushed sample time reads
/// that sample exactly, so `delayed(t_k + d, d)` returns the value pushed at
/// `t_k` despite rounding in `t_k + d - d`.
#[derive(Debug, Clone)]
pub struct DelayLine<const N: usize> {
    times_s: Vec<f64>,
    values: Vec<[f64; N]>,
    /// Index of the oldest sample in the ring.
    head: usize,
    len: usize,
    initial: [f64; N],
    /// Whether a sample has been overwritten (then reads older than the
    /// oldest retained sample are errors, not `initial`).
    wrapped: bool,
    interpolation: Interpolation,
    max_delay_s: f64,
}

impl<const N: usize> DelayLine<N> {
    /// An empty delay line reading `initial` until the first push.
    ///
    /// # Errors
    /// As [`DelayLineSettings::capacity`].
    pub fn new(settings: DelayLineSettings, initial: [f64; N]) -> Result<Self> {
        let capacity = settings.capacity()?;
        Ok(Self {
            times_s: vec![0.0; capacity],
            values: vec![initial; capacity],
            head: 0,
            len: 0,
            initial,
            wrapped: false,
            interpolation: settings.interpolation,
            max_delay_s: settings.max_delay_s,
        })
    }

    /// The number of samples kept.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.times_s.len()
    }

    /// The number of samples held now.
    #[must_use]
    pub const fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing has been pushed since construction or [`Self::clear`].
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Forgets every sample (keeps the allocation).
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
        self.wrapped = false;
    }

    #[inline]
    fn slot(&self, i: usize) -> usize {
        let j = self.head + i;
        if j >= self.times_s.len() {
            j - self.times_s.len()
        } else {
            j
        }
    }

    /// The time of the `i`-th oldest held sample.
    #[inline]
    fn time(&self, i: usize) -> f64 {
        self.times_s[self.slot(i)]
    }

    /// The newest pushed time (s), if any.
    #[must_use]
    pub fn last_time_s(&self) -> Option<f64> {
        (self.len > 0).then(|| self.time(self.len - 1))
    }

    /// Appends the sample `value` at time `t_s` (s), overwriting the oldest
    /// sample when full. Allocates nothing.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `t_s` unless it is finite;
    /// [`LinkError::NotIncreasing`] naming `t_s` unless it is later than the
    /// previous push.
    pub fn push(&mut self, t_s: f64, value: [f64; N]) -> Result<()> {
        if !t_s.is_finite() {
            return Err(LinkError::OutOfRange {
                field: "t_s",
                value: t_s,
                allowed: "finite",
            });
        }
        if let Some(previous) = self.last_time_s()
            && t_s <= previous
        {
            return Err(LinkError::NotIncreasing {
                field: "t_s",
                value: t_s,
                previous,
            });
        }
        let cap = self.times_s.len();
        let slot = if self.len < cap {
            self.len += 1;
            self.slot(self.len - 1)
        } else {
            let s = self.head;
            self.head = self.slot(1);
            self.wrapped = true;
            s
        };
        self.times_s[slot] = t_s;
        self.values[slot] = value;
        Ok(())
    }

    /// The signal at time `t_s` (s). Allocates nothing; `O(log capacity)`.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `t_s` if it is NaN;
    /// [`LinkError::TooOld`] if `t_s` is older than the oldest sample still
    /// held after older ones were overwritten.
    pub fn value_at(&self, t_s: f64) -> Result<[f64; N]> {
        if t_s.is_nan() {
            return Err(LinkError::OutOfRange {
                field: "t_s",
                value: t_s,
                allowed: "not NaN",
            });
        }
        if self.len == 0 {
            return Ok(self.initial);
        }
        let tol = 1e-12 * t_s.abs().max(1.0);
        // Number of held samples with time <= t_s + tol.
        let (mut lo, mut hi) = (0, self.len);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.time(mid) <= t_s + tol {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        let count = lo;
        if count == 0 {
            return if self.wrapped {
                Err(LinkError::TooOld {
                    t_s,
                    oldest_s: self.time(0),
                })
            } else {
                Ok(self.initial)
            };
        }
        let i = count - 1;
        let (t0, v0) = (self.time(i), self.values[self.slot(i)]);
        if self.interpolation == Interpolation::ZeroOrderHold
            || i + 1 == self.len
            || t_s <= t0 + tol
        {
            // ZOH, the newest sample (held), or a time snapped onto t0.
            return Ok(v0);
        }
        let (t1, v1) = (self.time(i + 1), self.values[self.slot(i + 1)]);
        let w = (t_s - t0) / (t1 - t0);
        let mut out = v0;
        for (o, (a, b)) in out.iter_mut().zip(v0.iter().zip(v1.iter())) {
            *o = w.mul_add(b - a, *a);
        }
        Ok(out)
    }

    /// The signal delayed by `delay_s` at time `now_s`: `value_at(now_s -
    /// delay_s)`, e.g. `u(t - 2 eps)`.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `delay_s` unless it is finite and `>= 0`;
    /// [`LinkError::OutOfRange`] naming `delay_s` if it exceeds the
    /// configured `max_delay_s`; otherwise as [`DelayLine::value_at`].
    pub fn delayed(&self, now_s: f64, delay_s: f64) -> Result<[f64; N]> {
        let delay_s = seconds("delay_s", delay_s)?;
        if delay_s > self.max_delay_s {
            return Err(LinkError::OutOfRange {
                field: "delay_s",
                value: delay_s,
                allowed: "at most the delay line's max_delay_s",
            });
        }
        self.value_at(now_s - delay_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn line(interpolation: Interpolation) -> DelayLine<1> {
        DelayLine::new(
            DelayLineSettings {
                max_delay_s: 0.1,
                min_push_interval_s: 0.01,
                interpolation,
            },
            [-1.0],
        )
        .unwrap()
    }

    #[test]
    fn zoh_and_linear_reads() {
        for interp in [Interpolation::ZeroOrderHold, Interpolation::Linear] {
            let mut d = line(interp);
            assert_relative_eq!(d.value_at(5.0).unwrap()[0], -1.0);
            for k in 0..100 {
                let t = f64::from(k) * 0.01;
                d.push(t, [f64::from(k)]).unwrap();
            }
            assert!(d.capacity() >= 12);
            let v = d.delayed(0.99, 0.1).unwrap()[0];
            assert_relative_eq!(v, 89.0, epsilon = 1e-9);
            let mid = d.value_at(0.955).unwrap()[0];
            match interp {
                Interpolation::ZeroOrderHold => assert_relative_eq!(mid, 95.0),
                Interpolation::Linear => assert_relative_eq!(mid, 95.5, epsilon = 1e-9),
            }
            // Held after the newest sample.
            assert_relative_eq!(d.value_at(2.0).unwrap()[0], 99.0);
            // Overwritten history is an error, not a silent wrong value.
            assert!(matches!(d.value_at(0.5), Err(LinkError::TooOld { .. })));
        }
    }

    #[test]
    fn bad_input_is_rejected() {
        let mut d = line(Interpolation::Linear);
        d.push(1.0, [0.0]).unwrap();
        assert!(matches!(
            d.push(1.0, [0.0]),
            Err(LinkError::NotIncreasing { field: "t_s", .. })
        ));
        assert!(d.push(f64::NAN, [0.0]).is_err());
        assert!(d.value_at(f64::NAN).is_err());
        assert!(d.delayed(1.0, -0.1).is_err());
        assert!(d.delayed(1.0, 0.2).is_err());
        let e = DelayLine::<1>::new(
            DelayLineSettings {
                min_push_interval_s: 0.0,
                ..DelayLineSettings::default()
            },
            [0.0],
        )
        .unwrap_err();
        assert!(e.to_string().contains("min_push_interval_s"), "{e}");
        // Zero delay is legal and reads the newest value.
        assert_relative_eq!(d.delayed(1.0, 0.0).unwrap()[0], 0.0);
    }
}
