//! Eight lanes in one AVX-512 register: [`Avx8`], the [`Real`] that
//! [`super::with_widest_lanes`] hands a batch where the CPU has AVX-512.
//!
//! The same design as [`super::avx::Avx4`], twice as wide: each operation
//! is the instruction itself, through `pulp`'s safe wrappers of the
//! AVX-512F and AVX-512DQ intrinsics, and each is the IEEE-754 operation of
//! `f64` on each lane (`vaddpd`..`vdivpd` and `vsqrtpd` on `zmm`
//! registers, comparisons `vcmppd` into a mask register, selects
//! `vblendmpd`), so that the bits are those of one run at a time. The tests
//! check every operation against `f64` on edge values, as `Avx4`'s do.
//!
//! **Why the one `unsafe`.** The wrappers need a [`V4`] token, the proof
//! that this CPU has AVX-512 (F, BW, CD, DQ and VL). [`Avx8`] is private to
//! this crate and handed out only by [`super::with_widest_lanes`], after
//! [`V4::try_new`] found the features (and this crate's tests check for
//! them before they use it), so every value of it exists on such a CPU and
//! [`simd`] may make the token without checking again.

use std::fmt;
use std::ops::{
    Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign,
};

use pulp::x86::V4;
use std::arch::x86_64::{
    __m256d, __m512d, __m512i, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_UNORD_Q,
};

use super::Real;
use super::avx::{quad, store4, transpose4};

/// The AVX-512 token of a CPU known to have AVX-512 (see the module docs).
#[inline(always)]
fn simd() -> V4 {
    // SAFETY: only called by the operations of `Avx8` and `Avx8Mask`,
    // whose values exist only where `V4::try_new` succeeded (module docs).
    #[allow(unsafe_code)]
    unsafe {
        V4::new_unchecked()
    }
}

/// Eight runs' values in one 512-bit register: lane `i` is run `i`'s value.
#[derive(Clone, Copy)]
pub(crate) struct Avx8(__m512d);

/// The outcome of comparing [`Avx8`] values: bit `i` set where it holds in
/// lane `i` (an AVX-512 mask register).
#[derive(Clone, Copy)]
pub(crate) struct Avx8Mask(u8);

impl Avx8 {
    /// The eight lanes as an array.
    #[inline(always)]
    fn array(self) -> [f64; 8] {
        pulp::cast(self.0)
    }

    /// The value of lanes `v`.
    #[inline(always)]
    fn of(v: [f64; 8]) -> Self {
        Self(pulp::cast(v))
    }

    /// The raw bits of the lanes, for the integer instructions.
    #[inline(always)]
    fn bits(self) -> __m512i {
        simd().avx512f._mm512_castpd_si512(self.0)
    }

    /// Lanes 0 to 3 and 4 to 7 as two 256-bit registers.
    #[inline(always)]
    fn halves(self) -> [__m256d; 2] {
        let f = simd().avx512f;
        [
            f._mm512_castpd512_pd256(self.0),
            f._mm512_extractf64x4_pd::<1>(self.0),
        ]
    }

    /// The value whose lanes 0 to 3 are `lo`'s and 4 to 7 are `hi`'s.
    #[inline(always)]
    fn joined(lo: __m256d, hi: __m256d) -> Self {
        let f = simd().avx512f;
        Self(f._mm512_insertf64x4::<1>(f._mm512_castpd256_pd512(lo), hi))
    }

    /// `m`, the instruction's result (`vminpd(other, self)` or
    /// `vmaxpd(other, self)`, which gives `self` where either is NaN), in
    /// each lane except where `self` is NaN: there `other`, as `f64::min`
    /// and `f64::max` (see `Avx4`).
    #[inline(always)]
    fn unless_nan(self, other: Self, m: __m512d) -> Self {
        let f = simd().avx512f;
        let nan = f._mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0);
        Self(f._mm512_mask_blend_pd(nan, m, other.0))
    }
}

impl fmt::Debug for Avx8 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("Avx8").field(&self.array()).finish()
    }
}

impl fmt::Debug for Avx8Mask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let holds: [bool; 8] = std::array::from_fn(|i| self.0 >> i & 1 == 1);
        f.debug_tuple("Avx8Mask").field(&holds).finish()
    }
}

/// A binary operator as its instruction, and its `f64` and assigning forms.
macro_rules! avx512_op {
    ($trait:ident, $method:ident, $assign:ident, $assign_method:ident, $op:tt, $intr:ident) => {
        impl $trait for Avx8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(simd().avx512f.$intr(self.0, o.0))
            }
        }
        impl $trait<f64> for Avx8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f64) -> Self {
                self $op Self::splat(o)
            }
        }
        impl $assign for Avx8 {
            #[inline(always)]
            fn $assign_method(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}

avx512_op!(Add, add, AddAssign, add_assign, +, _mm512_add_pd);
avx512_op!(Sub, sub, SubAssign, sub_assign, -, _mm512_sub_pd);
avx512_op!(Mul, mul, MulAssign, mul_assign, *, _mm512_mul_pd);
avx512_op!(Div, div, DivAssign, div_assign, /, _mm512_div_pd);

impl Neg for Avx8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // `-x` flips the sign bit, as `f64`'s negation does.
        Self(simd().avx512dq._mm512_xor_pd(self.0, Self::splat(-0.0).0))
    }
}

/// A bitwise operator on masks as the operator on their bits.
macro_rules! avx512_mask_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for Avx8Mask {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(self.0 $op o.0)
            }
        }
    };
}

avx512_mask_op!(BitAnd, bitand, &);
avx512_mask_op!(BitOr, bitor, |);
avx512_mask_op!(BitXor, bitxor, ^);

impl Not for Avx8Mask {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self(!self.0)
    }
}

impl Real for Avx8 {
    type Mask = Avx8Mask;
    type Index = [usize; 8];
    const LANES: usize = 8;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self(simd().avx512f._mm512_set1_pd(v))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.array()[i]
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Self::of([f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7)])
    }
    /// Four columns at a time: two 4 x 4 transposes in 256-bit registers
    /// (rows 0 to 3 and 4 to 7, as `Avx4`'s), joined into `zmm` registers;
    /// the rest by [`Real::from_fn`].
    #[inline(always)]
    fn columns<const N: usize>(rows: &[&[f64]]) -> [Self; N] {
        let [r0, r1, r2, r3, r4, r5, r6, r7] = rows else {
            panic!("one row per lane: {} rows", rows.len());
        };
        let load = |r: &[f64], c: usize| -> __m256d { pulp::cast(quad(r, c)) };
        let mut out = [Self::splat(0.0); N];
        let mut c = 0;
        while c + 4 <= N {
            let lo = transpose4([load(r0, c), load(r1, c), load(r2, c), load(r3, c)]);
            let hi = transpose4([load(r4, c), load(r5, c), load(r6, c), load(r7, c)]);
            for (k, o) in out[c..c + 4].iter_mut().enumerate() {
                *o = Self::joined(lo[k], hi[k]);
            }
            c += 4;
        }
        for (k, o) in out.iter_mut().enumerate().skip(c) {
            *o = Self::of([r0[k], r1[k], r2[k], r3[k], r4[k], r5[k], r6[k], r7[k]]);
        }
        out
    }
    /// Four columns at a time: each split into its two 256-bit halves,
    /// transposed as in [`Real::columns`] and stored into the eight rows;
    /// the rest lane by lane.
    #[inline(always)]
    fn write_rows<const N: usize>(cols: &[Self; N], rows: &mut [&mut [f64]]) {
        let [r0, r1, r2, r3, r4, r5, r6, r7] = rows else {
            panic!("one row per lane: {} rows", rows.len());
        };
        let mut c = 0;
        while c + 4 <= N {
            let (a, b) = (cols[c].halves(), cols[c + 1].halves());
            let (e, d) = (cols[c + 2].halves(), cols[c + 3].halves());
            let [q0, q1, q2, q3] = transpose4([a[0], b[0], e[0], d[0]]);
            let [q4, q5, q6, q7] = transpose4([a[1], b[1], e[1], d[1]]);
            // Eight plain stores (an iterator chain over the rows here cost
            // 6% of a sweep's time: perf, issue 25 step 9).
            store4(r0, c, q0);
            store4(r1, c, q1);
            store4(r2, c, q2);
            store4(r3, c, q3);
            store4(r4, c, q4);
            store4(r5, c, q5);
            store4(r6, c, q6);
            store4(r7, c, q7);
            c += 4;
        }
        for (k, col) in cols.iter().enumerate().skip(c) {
            let v = col.array();
            (r0[k], r1[k], r2[k], r3[k]) = (v[0], v[1], v[2], v[3]);
            (r4[k], r5[k], r6[k], r7[k]) = (v[4], v[5], v[6], v[7]);
        }
    }
    #[inline(always)]
    fn mask_from_fn(mut f: impl FnMut(usize) -> bool) -> Avx8Mask {
        let mut bits = 0u8;
        for i in 0..8 {
            bits |= u8::from(f(i)) << i;
        }
        Avx8Mask(bits)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Avx8Mask {
        Avx8Mask(
            simd()
                .avx512f
                ._mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, other.0),
        )
    }
    #[inline(always)]
    fn le(self, other: Self) -> Avx8Mask {
        Avx8Mask(
            simd()
                .avx512f
                ._mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, other.0),
        )
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Avx8Mask {
        Avx8Mask(
            simd()
                .avx512f
                ._mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, other.0),
        )
    }
    #[inline(always)]
    fn ge(self, other: Self) -> Avx8Mask {
        Avx8Mask(
            simd()
                .avx512f
                ._mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, other.0),
        )
    }
    #[inline(always)]
    fn select(mask: Avx8Mask, a: Self, b: Self) -> Self {
        // The blend takes its second operand where the mask bit is set.
        Self(simd().avx512f._mm512_mask_blend_pd(mask.0, b.0, a.0))
    }
    #[inline(always)]
    fn all(mask: Avx8Mask) -> bool {
        mask.0 == u8::MAX
    }
    #[inline(always)]
    fn any(mask: Avx8Mask) -> bool {
        mask.0 != 0
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        self.unless_nan(other, simd().avx512f._mm512_min_pd(other.0, self.0))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        self.unless_nan(other, simd().avx512f._mm512_max_pd(other.0, self.0))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let s = simd();
        let magnitude = s
            .avx512f
            ._mm512_castsi512_pd(s.avx512f._mm512_set1_epi64(i64::MAX));
        Self(s.avx512dq._mm512_and_pd(self.0, magnitude))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(simd().avx512f._mm512_sqrt_pd(self.0))
    }
    #[inline(always)]
    fn flip_sign(self, mask: Avx8Mask) -> Self {
        let f = simd().avx512f;
        let sign = Self::splat(-0.0).bits();
        Self(f._mm512_castsi512_pd(f._mm512_mask_xor_epi64(self.bits(), mask.0, self.bits(), sign)))
    }
    #[inline(always)]
    fn has_bits(self, bits: u64) -> Avx8Mask {
        let f = simd().avx512f;
        let want = f._mm512_set1_epi64(i64::from_ne_bytes(bits.to_ne_bytes()));
        let have = f._mm512_and_si512(self.bits(), want);
        Avx8Mask(f._mm512_cmpeq_epi64_mask(have, want))
    }
    #[inline(always)]
    fn is_sign_negative(self) -> Avx8Mask {
        let f = simd().avx512f;
        Avx8Mask(f._mm512_cmplt_epi64_mask(self.bits(), f._mm512_setzero_si512()))
    }
    #[inline(always)]
    fn is_finite(self) -> Avx8Mask {
        // `|x| < inf` is false for infinities and (ordered compare) NaN.
        self.abs().lt(Self::splat(f64::INFINITY))
    }
    #[inline(always)]
    fn trunc_clamp(self, lo: i32, hi: i32) -> Self {
        // As `Avx4`'s: NaN to 0 first, then the clamp and the conversion.
        debug_assert!(lo <= hi, "an empty clamp");
        let f = simd().avx512f;
        let nan = f._mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0);
        let x = f._mm512_mask_blend_pd(nan, self.0, Self::splat(0.0).0);
        let x = f._mm512_max_pd(x, Self::splat(f64::from(lo)).0);
        let x = f._mm512_min_pd(x, Self::splat(f64::from(hi)).0);
        Self(f._mm512_cvtepi32_pd(f._mm512_cvttpd_epi32(x)))
    }
    #[inline(always)]
    fn to_index(self) -> [usize; 8] {
        // As `Avx4`'s: small non-negative integers, exact in `i32`.
        let f = simd().avx512f;
        let x = f._mm512_max_pd(self.0, Self::splat(0.0).0);
        let k: [i32; 8] = pulp::cast(f._mm512_cvttpd_epi32(x));
        let index = |k: i32| usize::try_from(k).unwrap_or(usize::MAX);
        [
            index(k[0]),
            index(k[1]),
            index(k[2]),
            index(k[3]),
            index(k[4]),
            index(k[5]),
            index(k[6]),
            index(k[7]),
        ]
    }
    #[inline(always)]
    fn gather(table: &[f64], i: [usize; 8]) -> Self {
        Self::of([
            table[i[0]],
            table[i[1]],
            table[i[2]],
            table[i[3]],
            table[i[4]],
            table[i[5]],
            table[i[6]],
            table[i[7]],
        ])
    }
    #[inline(always)]
    fn gather2<const C: usize>(table: &[[f64; C]], row: [usize; 8], col: [usize; 8]) -> Self {
        let at = |k: usize| table[row[k]][col[k]];
        Self::of([at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7)])
    }
}

/// Whether this CPU has what [`Avx8`] needs (AVX-512 F, BW, CD, DQ, VL).
#[cfg(test)]
pub(crate) fn available() -> bool {
    V4::try_new().is_some()
}

#[cfg(test)]
mod tests {
    super::super::avx::lane_type_tests!(super::Avx8, super::available);
}
