//! One model for one run or many: the number type the hot path is written
//! over.
//!
//! [`Real`] is implemented by `f64` (one run) and by [`Lanes`]`<N>` (`N`
//! runs side by side, lane `i` being run `i`). The model, the engine, the
//! atmosphere and the table look-ups are written once over `T: Real`, and
//! read as the scalar arithmetic they are: `+ - * /` between values and with
//! `f64` constants, comparisons giving a [`Real::Mask`], and
//! [`Real::select`] (or the lazy [`Real::choose`]) where the scalar code had
//! an `if`.
//!
//! **The same bits at every width.** Every operation of [`Lanes`] is the
//! IEEE-754 operation of `f64` lane by lane (`+ - * /`, `sqrt`, comparisons,
//! selects and sign-bit masks; no fused multiply-add, no reassociation), and
//! what has no such instruction (`powf`, the index of a table cell) is the
//! scalar function applied to each lane. So lane `i` of a result is, bit for
//! bit, what `f64` computes for run `i` alone: a run's numbers do not depend
//! on which runs share its batch, its lane, or the CPU's instruction set.
//! (A NaN stays a NaN in its own lane; which NaN, its sign and payload, is
//! not specified, as IEEE-754 leaves it open and the compiler may swap the
//! operands of `+` and `*`.)
//!
//! **SIMD.** A [`Lanes`] value is an array of `N` doubles and each operation
//! is a loop over them, left to the compiler to turn into vector
//! instructions (it does, for the instructions the calling function was
//! compiled for: inside a [`pulp::Arch::dispatch`], but it gives up on
//! long stretches of arithmetic and computes them lane by lane). For four
//! lanes, [`with_four_lanes`] hands an operation written over `T: Real` a
//! type whose operations are the AVX instructions themselves where the CPU
//! has AVX2 (and [`Lanes`]`<4>` elsewhere); [`with_widest_lanes`] hands it
//! eight lanes in one AVX-512 register where the CPU has AVX-512, else
//! those four: the simulator's batches run through it, once per worker.
//! Keep the code such an operation calls
//! `#[inline(always)]`, as the model is, and without closures on the hot
//! path (a closure may be left out of line, and out of line it is not
//! compiled for the chosen instructions).
//!
//! ```
//! use f16_dynamics::real::{Lanes, Real};
//!
//! /// Written once: `x^2 - 1` if `x > 0`, else `0`.
//! fn f<T: Real>(x: T) -> T {
//!     T::select(x.gt(T::splat(0.0)), x * x - 1.0, T::splat(0.0))
//! }
//!
//! let many = f(Lanes([3.0, -2.0, 0.5, 1.0]));
//! for (i, x) in [3.0, -2.0, 0.5, 1.0].into_iter().enumerate() {
//!     assert_eq!(many.lane(i).to_bits(), f(x).to_bits());
//! }
//! ```

use std::fmt::Debug;

#[cfg(target_arch = "x86_64")]
mod avx;
#[cfg(target_arch = "x86_64")]
mod avx512;
mod dispatch;

pub use dispatch::{WithLanes, widest_lanes, with_four_lanes, with_widest_lanes};
use std::ops::{
    Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign,
};

/// `[f(0), f(1), ..]` of `N` lanes as a plain indexed loop: unlike
/// `std::array::from_fn` or `map` (closures the compiler may leave out of
/// line, compiled then without the caller's vector instructions), the loop
/// is always part of the function it is written in.
macro_rules! each {
    ($n:expr, $zero:expr, |$i:ident| $e:expr) => {{
        let mut out = [$zero; $n];
        for $i in 0..$n {
            out[$i] = $e;
        }
        out
    }};
}

/// [`Real::choose`] without closures, for this crate's hot path:
/// `choose!(T, mask, then, otherwise)` computes `then` only if `mask` holds
/// in some lane and `otherwise` only if it fails in some lane (for `f64`,
/// an `if`), then selects. Closures may be left out of line, and out of
/// line they are not compiled for the batch's vector instructions; the
/// expressions here are always part of the function they are written in.
macro_rules! choose {
    ($t:ty, $mask:expr, $then:expr, $other:expr $(,)?) => {{
        let mask = $mask;
        let zero = <$t as $crate::real::Real>::splat(0.0);
        let a = if <$t as $crate::real::Real>::any(mask) {
            $then
        } else {
            zero
        };
        let b = if <$t as $crate::real::Real>::all(mask) {
            zero
        } else {
            $other
        };
        <$t as $crate::real::Real>::select(mask, a, b)
    }};
}
pub(crate) use choose;

mod lanes;
pub use lanes::{LaneMask, Lanes};

/// A number of the hot path: one `f64`, or `N` of them in [`Lanes`].
///
/// See the [module documentation](self) for the guarantee every
/// implementation keeps: lane by lane, the bits of `f64`.
pub trait Real:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The outcome of a comparison, lane by lane (`bool` for `f64`).
    type Mask: Copy
        + Debug
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + BitXor<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// An index into a table, lane by lane (`usize` for `f64`).
    type Index: Copy + Debug;

    /// How many runs a value holds.
    const LANES: usize;

    /// `v` in every lane.
    fn splat(v: f64) -> Self;
    /// Lane `i` (`i < LANES`; the value itself for `f64`).
    fn lane(self, i: usize) -> f64;
    /// The value whose lane `i` is `f(i)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// The first `N` values of each of the lanes' rows as lanes, a
    /// transpose: element `k` holds `rows[i][k]` in lane `i` (a batch's
    /// states as lanes). The same values as [`Real::from_fn`] per element;
    /// a lane type may move them with fewer instructions.
    ///
    /// # Panics
    /// If `rows` does not hold [`Real::LANES`] rows or one is shorter than
    /// `N`.
    #[inline(always)]
    fn columns<const N: usize>(rows: &[&[f64]]) -> [Self; N] {
        assert_eq!(rows.len(), Self::LANES, "one row per lane");
        let mut out = [Self::splat(0.0); N];
        for (k, o) in out.iter_mut().enumerate() {
            *o = Self::from_fn(|i| rows[i][k]);
        }
        out
    }
    /// The inverse of [`Real::columns`]: lane `i` of `cols[k]` into
    /// `rows[i][k]`, for `k < N`.
    ///
    /// # Panics
    /// If `rows` does not hold [`Real::LANES`] rows or one is shorter than
    /// `N`.
    #[inline(always)]
    fn write_rows<const N: usize>(cols: &[Self; N], rows: &mut [&mut [f64]]) {
        assert_eq!(rows.len(), Self::LANES, "one row per lane");
        for (i, row) in rows.iter_mut().enumerate() {
            for (r, c) in row[..N].iter_mut().zip(cols) {
                *r = c.lane(i);
            }
        }
    }
    /// `f` applied to each lane: for what has no vector instruction.
    #[inline(always)]
    fn map(self, mut f: impl FnMut(f64) -> f64) -> Self {
        Self::from_fn(|i| f(self.lane(i)))
    }

    /// The mask holding in lane `i` where `f(i)`.
    fn mask_from_fn(f: impl FnMut(usize) -> bool) -> Self::Mask;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `a` where `mask` holds, else `b`.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether `mask` holds in every lane.
    fn all(mask: Self::Mask) -> bool;
    /// Whether `mask` holds in some lane.
    fn any(mask: Self::Mask) -> bool;

    /// [`Real::select`] of two computed values, computing only the one
    /// needed when every lane agrees (always, for `f64`): an `if` in the
    /// scalar code, with the same bits.
    #[inline(always)]
    fn choose(mask: Self::Mask, then: impl FnOnce() -> Self, other: impl FnOnce() -> Self) -> Self {
        // Each branch is called at one place, so that the compiler inlines
        // it; a branch not computed leaves zeros the select does not take.
        let zero = Self::splat(0.0);
        let a = if Self::any(mask) { then() } else { zero };
        let b = if Self::all(mask) { zero } else { other() };
        Self::select(mask, a, b)
    }

    /// [`f64::min`] lane by lane (the other operand where one is NaN).
    fn min(self, other: Self) -> Self;
    /// [`f64::max`] lane by lane (the other operand where one is NaN).
    fn max(self, other: Self) -> Self;
    /// `|self|` (the sign bit cleared).
    fn abs(self) -> Self;
    /// The correctly rounded square root.
    fn sqrt(self) -> Self;
    /// `self` with its sign flipped where `mask` holds.
    fn flip_sign(self, mask: Self::Mask) -> Self;
    /// Whether the raw IEEE-754 representation has every bit of `bits` set.
    fn has_bits(self, bits: u64) -> Self::Mask;
    /// Whether the sign bit is set (negative numbers, `-0.0`, negative NaN).
    fn is_sign_negative(self) -> Self::Mask;
    /// Whether the value is neither infinite nor NaN.
    fn is_finite(self) -> Self::Mask;
    /// [`f64::powf`] lane by lane.
    #[inline(always)]
    fn powf(self, e: f64) -> Self {
        self.map(|v| v.powf(e))
    }

    /// `(sin x, cos x)` of each of `x` by [`crate::math::sin_cos_of`]: with
    /// `f64`, the `K` values through one pass of the widest SIMD
    /// instructions the CPU has ([`crate::math::sin_cos_lanes`]); either
    /// way the bits of [`crate::math::sin_cos`] for each value.
    #[inline(always)]
    fn sin_cos_each<const K: usize>(x: [Self; K]) -> ([Self; K], [Self; K]) {
        let mut s = [Self::splat(0.0); K];
        let mut c = s;
        for k in 0..K {
            (s[k], c[k]) = crate::math::sin_cos_of(x[k]);
        }
        (s, c)
    }

    /// `f64::from((self as i32).clamp(lo, hi))`: truncation towards zero,
    /// saturating (NaN gives 0), then clamped: the lower cell of a table
    /// axis, as an exact integer.
    fn trunc_clamp(self, lo: i32, hi: i32) -> Self;
    /// `self as usize` of a value that is a non-negative integer (a
    /// [`Real::trunc_clamp`] plus an offset).
    fn to_index(self) -> Self::Index;
    /// `table[i]`, lane by lane.
    fn gather(table: &[f64], i: Self::Index) -> Self;
    /// `table[row][col]`, lane by lane.
    fn gather2<const C: usize>(table: &[[f64; C]], row: Self::Index, col: Self::Index) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    type Index = usize;
    const LANES: usize = 1;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn mask_from_fn(mut f: impl FnMut(usize) -> bool) -> bool {
        f(0)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask { a } else { b }
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn choose(mask: bool, then: impl FnOnce() -> Self, other: impl FnOnce() -> Self) -> Self {
        if mask { then() } else { other() }
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn flip_sign(self, mask: bool) -> Self {
        f64::from_bits(self.to_bits() ^ (u64::from(mask) << 63))
    }
    #[inline(always)]
    fn has_bits(self, bits: u64) -> bool {
        self.to_bits() & bits == bits
    }
    #[inline(always)]
    fn is_sign_negative(self) -> bool {
        f64::is_sign_negative(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn powf(self, e: f64) -> Self {
        f64::powf(self, e)
    }
    #[inline(always)]
    fn sin_cos_each<const K: usize>(x: [Self; K]) -> ([Self; K], [Self; K]) {
        crate::math::sin_cos_lanes(&x)
    }
    #[inline(always)]
    fn trunc_clamp(self, lo: i32, hi: i32) -> Self {
        // `as` truncates towards zero (as `trunc` would, without its library
        // call on baseline x86-64) and saturates (NaN -> 0).
        #[allow(clippy::cast_possible_truncation)]
        let k = (self as i32).clamp(lo, hi);
        f64::from(k)
    }
    #[inline(always)]
    fn to_index(self) -> usize {
        // A small non-negative integer by the caller's guarantee.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let i = self as usize;
        i
    }
    #[inline(always)]
    fn gather(table: &[f64], i: usize) -> Self {
        table[i]
    }
    #[inline(always)]
    fn gather2<const C: usize>(table: &[[f64; C]], row: usize, col: usize) -> Self {
        table[row][col]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Some arithmetic with every kind of operation, written once.
    fn mixed<T: Real>(a: T, b: T) -> T {
        let c = (a * b - 1.5) / (b.abs() + 0.25);
        let d = T::select(a.lt(b) | c.ge(T::splat(0.0)), c.sqrt(), -c);
        let e = T::choose(a.le(T::splat(0.0)), || d * 2.0, || d + a.powf(1.7));
        let e = e.min(T::splat(40.0)).max(b);
        e.flip_sign(b.is_sign_negative() ^ a.gt(T::splat(3.0))) + a.trunc_clamp(-2, 5)
    }

    proptest! {
        #[test]
        fn lanes_give_the_bits_of_one_at_a_time(
            a in proptest::array::uniform8(-10.0f64..10.0),
            b in proptest::array::uniform8(-10.0f64..10.0),
        ) {
            let many = mixed(Lanes(a), Lanes(b));
            for i in 0..8 {
                let one = mixed(a[i], b[i]);
                prop_assert!(
                    many.0[i].to_bits() == one.to_bits() || (many.0[i].is_nan() && one.is_nan()),
                    "lane {i}: {} against {one}", many.0[i]
                );
            }
        }
    }

    /// The bits of each lane.
    fn bits<const N: usize>(x: Lanes<N>) -> [u64; N] {
        x.0.map(f64::to_bits)
    }

    #[test]
    fn masks_and_indices_follow_the_scalar_rules() {
        let x = Lanes([f64::NAN, -0.0, 7.9, -7.9, 1e300, f64::NEG_INFINITY]);
        assert_eq!(
            bits(x.trunc_clamp(-3, 3)),
            [0.0, 0.0, 3.0, -3.0, 3.0, -3.0].map(f64::to_bits)
        );
        assert_eq!((x.trunc_clamp(-3, 3) + 3.0).to_index(), [3, 3, 6, 0, 6, 0]);
        assert_eq!(
            x.is_sign_negative().holds(),
            [false, true, false, true, false, true]
        );
        assert_eq!(
            x.is_finite().holds(),
            [false, true, true, true, true, false]
        );
        assert_eq!(x.abs().0[1].to_bits(), 0.0f64.to_bits());
        let t = [[1.0, 2.0], [3.0, 4.0]];
        assert_eq!(
            bits(Lanes::<2>::gather2(&t, [1, 0], [0, 1])),
            [3.0, 2.0].map(f64::to_bits)
        );
        assert_eq!(
            bits(Lanes::<3>::gather(&[5.0, 6.0], [1, 1, 0])),
            [6.0, 6.0, 5.0].map(f64::to_bits)
        );
        assert!(Lanes::<2>::all(LaneMask::new([true, true])));
        assert!(!Lanes::<2>::any(LaneMask::new([false, false])));
        assert!(Lanes::<2>::any(LaneMask::new([false, true])));
        assert!(!Lanes::<2>::all(LaneMask::new([false, true])));
    }
}
