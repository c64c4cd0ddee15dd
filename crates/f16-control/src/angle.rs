//! Heading angles: the benchmark's wrap to `(-pi, pi]`, for one run or
//! each lane of a batch, with `fmod`'s bits.

use std::f64::consts::PI;

use f16_dynamics::real::Real;

/// Wraps an angle to `(-pi, pi]` (floored modulo, as the benchmark).
#[inline]
#[must_use]
pub fn wrap_to_pi(a: f64) -> f64 {
    wrap_to_pi_of(a)
}

/// [`wrap_to_pi`] of each lane (of one run, or of each run of a batch:
/// see [`f16_dynamics::real`]).
#[inline(always)]
#[must_use]
pub fn wrap_to_pi_of<T: Real>(a: T) -> T {
    const TAU: f64 = 2.0 * PI;
    let r = rem_euclid_tau(a);
    T::select(r.gt(T::splat(PI)), r - TAU, r)
}

/// Below this many turns, [`rem_euclid_tau`] reduces without `fmod`.
const EXACT_TURNS: f64 = 64.0;

/// `a.rem_euclid(2 pi)` of each lane, the same bits. Below
/// [`EXACT_TURNS`] turns the remainder of `|a|` is `fmod`'s long division
/// written out: `2 pi 2^k` is subtracted for `k = 5, .., 0` wherever it
/// fits, and each subtraction is exact (Sterbenz's lemma: `s <= r < 2 s`),
/// so the result is the exact remainder `fmod` returns; then `a`'s sign
/// (`a` itself within one turn, `-0.0` included), and `+ 2 pi` where
/// negative, as `rem_euclid`. Written with selects only, so a batch's lanes
/// compute it in vector instructions (an `fmod` call per lane costs more
/// than the rest of the guidance law); lanes beyond, infinite or NaN call
/// `rem_euclid`.
#[inline(always)]
fn rem_euclid_tau<T: Real>(a: T) -> T {
    const TAU: f64 = 2.0 * PI;
    let zero = T::splat(0.0);
    let m = a.abs();
    if T::all(m.lt(T::splat(TAU))) {
        // Within one turn everywhere (the usual case): `a`, `+ 2 pi` where
        // negative, the value of the selects below without the long
        // division they would discard (a chain of six dependent selects,
        // 9% of a sweep's time: perf, issue 25 step 9).
        return T::select(a.lt(zero), a + TAU, a);
    }
    let mut r = m;
    let mut s = EXACT_TURNS / 2.0 * TAU;
    while s >= TAU {
        r = T::select(r.ge(T::splat(s)), r - s, r);
        s /= 2.0;
    }
    let f = T::select(m.lt(T::splat(TAU)), a, T::select(a.lt(zero), -r, r));
    let e = T::select(f.lt(zero), f + TAU, f);
    let near = m.lt(T::splat(EXACT_TURNS * TAU));
    if T::all(near) {
        e
    } else {
        T::select(near, e, a.map(|v| v.rem_euclid(TAU)))
    }
}
