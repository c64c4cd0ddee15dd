//! Four lanes in one AVX register: [`Avx4`], the [`Real`] that
//! [`super::with_four_lanes`] hands a batch where the CPU has AVX2.
//!
//! [`super::Lanes`]`<4>` leaves vector instructions to the compiler, which
//! gives up on long stretches of arithmetic (the Morelli polynomials were
//! computed one lane at a time, `vmulsd` by `vmulsd`, in the batch's
//! assembly: `docs/performance.md`, issue 25 step 5). Here each operation
//! is the instruction itself, through `pulp`'s safe wrappers of the AVX and
//! AVX2 intrinsics: `+ - * /` are `vaddpd`..`vdivpd`, comparisons
//! `vcmppd`, selects `vblendvpd`. Each is the IEEE-754 operation of `f64`
//! on each lane, so the bits are those of one run at a time (the tests
//! below check every operation against `f64` on edge values).
//!
//! **Why the one `unsafe`.** The wrappers need a [`V3`] token, the proof
//! that this CPU has AVX2. [`Avx4`] is private to this crate and handed
//! out only by [`super::with_four_lanes`], after [`V3::try_new`] found the
//! features (and this crate's tests check for them before they use it), so
//! every value of it exists on such a CPU and [`simd`] may make the token
//! without checking again: a check per constant would cost more than the
//! lanes save.

use std::fmt;
use std::ops::{
    Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign,
};

use pulp::x86::V3;
use std::arch::x86_64::{__m256d, _CMP_GE_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_UNORD_Q};

use super::Real;

/// The AVX2 token of a CPU known to have AVX2 (see the module docs).
#[inline(always)]
pub(super) fn simd() -> V3 {
    // SAFETY: only called by the operations of `Avx4` and `Avx4Mask` (and
    // of `super::avx512::Avx8`, which exists only where AVX-512, and so
    // AVX2, was found), whose values exist only where `V3::try_new`
    // succeeded (module docs).
    #[allow(unsafe_code)]
    unsafe {
        V3::new_unchecked()
    }
}

/// Elements `c..c + 4` of `row`.
#[inline(always)]
pub(super) fn quad(row: &[f64], c: usize) -> [f64; 4] {
    row[c..c + 4]
        .try_into()
        .unwrap_or_else(|_| unreachable!("four elements"))
}

/// `q` into elements `c..c + 4` of `row`.
#[inline(always)]
pub(super) fn store4(row: &mut [f64], c: usize, q: __m256d) {
    row[c..c + 4].copy_from_slice(&pulp::cast::<_, [f64; 4]>(q));
}

/// The 4 x 4 transpose of `rows` in registers: element `k` of the result
/// holds element `k` of each row, row `i` in lane `i` (`vunpcklpd` and
/// `vunpckhpd`, then `vperm2f128`). Its own inverse.
#[inline(always)]
pub(super) fn transpose4([a, b, e, d]: [__m256d; 4]) -> [__m256d; 4] {
    let avx = simd().avx;
    // [a0 b0 a2 b2], [a1 b1 a3 b3], [e0 d0 e2 d2], [e1 d1 e3 d3].
    let (ab_even, ab_odd) = (avx._mm256_unpacklo_pd(a, b), avx._mm256_unpackhi_pd(a, b));
    let (ed_even, ed_odd) = (avx._mm256_unpacklo_pd(e, d), avx._mm256_unpackhi_pd(e, d));
    [
        avx._mm256_permute2f128_pd::<0x20>(ab_even, ed_even),
        avx._mm256_permute2f128_pd::<0x20>(ab_odd, ed_odd),
        avx._mm256_permute2f128_pd::<0x31>(ab_even, ed_even),
        avx._mm256_permute2f128_pd::<0x31>(ab_odd, ed_odd),
    ]
}

/// Four runs' values in one 256-bit register: lane `i` is run `i`'s value.
#[derive(Clone, Copy)]
pub(crate) struct Avx4(__m256d);

/// The outcome of comparing [`Avx4`] values: every bit of a lane set where
/// it holds, none where it does not.
#[derive(Clone, Copy)]
pub(crate) struct Avx4Mask(__m256d);

impl Avx4 {
    /// The four lanes as an array.
    #[inline(always)]
    fn array(self) -> [f64; 4] {
        pulp::cast(self.0)
    }

    /// The value of lanes `v`.
    #[inline(always)]
    fn of(v: [f64; 4]) -> Self {
        Self(pulp::cast(v))
    }

    /// The raw bits of the lanes, for the integer instructions.
    #[inline(always)]
    fn bits(self) -> std::arch::x86_64::__m256i {
        simd().avx._mm256_castpd_si256(self.0)
    }

    /// `m`, the instruction's result (`vminpd(other, self)` or
    /// `vmaxpd(other, self)`, which gives `self` where either is NaN), in
    /// each lane except where `self` is NaN: there `other`. This is how the
    /// compiler lowers `f64::min` and `f64::max` on x86-64, so the bits
    /// (signed zeros included) are those of `f64`.
    #[inline(always)]
    fn unless_nan(self, other: Self, m: __m256d) -> Self {
        let s = simd();
        let nan = s.avx._mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0);
        Self(s.avx._mm256_blendv_pd(m, other.0, nan))
    }
}

impl fmt::Debug for Avx4 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("Avx4").field(&self.array()).finish()
    }
}

impl fmt::Debug for Avx4Mask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let holds = simd().avx._mm256_movemask_pd(self.0);
        f.debug_tuple("Avx4Mask")
            .field(&[0, 1, 2, 3].map(|i| holds >> i & 1 == 1))
            .finish()
    }
}

/// A binary operator as its instruction, and its `f64` and assigning forms.
macro_rules! avx_op {
    ($trait:ident, $method:ident, $assign:ident, $assign_method:ident, $op:tt, $intr:ident) => {
        impl $trait for Avx4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(simd().avx.$intr(self.0, o.0))
            }
        }
        impl $trait<f64> for Avx4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f64) -> Self {
                self $op Self::splat(o)
            }
        }
        impl $assign for Avx4 {
            #[inline(always)]
            fn $assign_method(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}

avx_op!(Add, add, AddAssign, add_assign, +, _mm256_add_pd);
avx_op!(Sub, sub, SubAssign, sub_assign, -, _mm256_sub_pd);
avx_op!(Mul, mul, MulAssign, mul_assign, *, _mm256_mul_pd);
avx_op!(Div, div, DivAssign, div_assign, /, _mm256_div_pd);

impl Neg for Avx4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // `-x` flips the sign bit, as `f64`'s negation does.
        Self(simd().avx._mm256_xor_pd(self.0, Self::splat(-0.0).0))
    }
}

/// A bitwise operator on masks as its instruction.
macro_rules! avx_mask_op {
    ($trait:ident, $method:ident, $intr:ident) => {
        impl $trait for Avx4Mask {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(simd().avx.$intr(self.0, o.0))
            }
        }
    };
}

avx_mask_op!(BitAnd, bitand, _mm256_and_pd);
avx_mask_op!(BitOr, bitor, _mm256_or_pd);
avx_mask_op!(BitXor, bitxor, _mm256_xor_pd);

impl Not for Avx4Mask {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let s = simd();
        let ones = s.avx._mm256_castsi256_pd(s.avx._mm256_set1_epi64x(-1));
        Self(s.avx._mm256_xor_pd(self.0, ones))
    }
}

impl Real for Avx4 {
    type Mask = Avx4Mask;
    type Index = [usize; 4];
    const LANES: usize = 4;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self(simd().avx._mm256_set1_pd(v))
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.array()[i]
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Self::of([f(0), f(1), f(2), f(3)])
    }
    /// Four columns at a time: four loads and the 4 x 4 transpose in
    /// registers (`vunpcklpd`/`vunpckhpd`, `vperm2f128`); the rest by
    /// [`Real::from_fn`].
    #[inline(always)]
    fn columns<const N: usize>(rows: &[&[f64]]) -> [Self; N] {
        let [r0, r1, r2, r3] = rows else {
            panic!("one row per lane: {} rows", rows.len());
        };
        let load = |r: &[f64], c: usize| -> __m256d { pulp::cast(quad(r, c)) };
        let mut out = [Self::splat(0.0); N];
        let mut c = 0;
        while c + 4 <= N {
            let t = transpose4([load(r0, c), load(r1, c), load(r2, c), load(r3, c)]);
            for (o, t) in out[c..c + 4].iter_mut().zip(t) {
                *o = Self(t);
            }
            c += 4;
        }
        for (k, o) in out.iter_mut().enumerate().skip(c) {
            *o = Self::of([r0[k], r1[k], r2[k], r3[k]]);
        }
        out
    }
    /// Four columns at a time, transposed in registers as in
    /// [`Real::columns`] (the 4 x 4 transpose is its own inverse) and
    /// stored into the four rows; the rest lane by lane.
    #[inline(always)]
    fn write_rows<const N: usize>(cols: &[Self; N], rows: &mut [&mut [f64]]) {
        let [r0, r1, r2, r3] = rows else {
            panic!("one row per lane: {} rows", rows.len());
        };
        let mut c = 0;
        while c + 4 <= N {
            let [q0, q1, q2, q3] =
                transpose4([cols[c].0, cols[c + 1].0, cols[c + 2].0, cols[c + 3].0]);
            store4(r0, c, q0);
            store4(r1, c, q1);
            store4(r2, c, q2);
            store4(r3, c, q3);
            c += 4;
        }
        for (k, col) in cols.iter().enumerate().skip(c) {
            let v = col.array();
            (r0[k], r1[k], r2[k], r3[k]) = (v[0], v[1], v[2], v[3]);
        }
    }
    #[inline(always)]
    fn mask_from_fn(mut f: impl FnMut(usize) -> bool) -> Avx4Mask {
        let full = |h: bool| u64::from(h).wrapping_neg();
        let bits: [u64; 4] = [full(f(0)), full(f(1)), full(f(2)), full(f(3))];
        Avx4Mask(pulp::cast(bits))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Avx4Mask {
        Avx4Mask(simd().avx._mm256_cmp_pd::<_CMP_LT_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn le(self, other: Self) -> Avx4Mask {
        Avx4Mask(simd().avx._mm256_cmp_pd::<_CMP_LE_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Avx4Mask {
        Avx4Mask(simd().avx._mm256_cmp_pd::<_CMP_GT_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn ge(self, other: Self) -> Avx4Mask {
        Avx4Mask(simd().avx._mm256_cmp_pd::<_CMP_GE_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn select(mask: Avx4Mask, a: Self, b: Self) -> Self {
        // A mask's lanes are all ones or all zeros; the blend reads the
        // sign bit.
        Self(simd().avx._mm256_blendv_pd(b.0, a.0, mask.0))
    }
    #[inline(always)]
    fn all(mask: Avx4Mask) -> bool {
        simd().avx._mm256_movemask_pd(mask.0) == 0b1111
    }
    #[inline(always)]
    fn any(mask: Avx4Mask) -> bool {
        simd().avx._mm256_movemask_pd(mask.0) != 0
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        self.unless_nan(other, simd().avx._mm256_min_pd(other.0, self.0))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        self.unless_nan(other, simd().avx._mm256_max_pd(other.0, self.0))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let s = simd();
        let magnitude = s
            .avx
            ._mm256_castsi256_pd(s.avx._mm256_set1_epi64x(i64::MAX));
        Self(s.avx._mm256_and_pd(self.0, magnitude))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(simd().avx._mm256_sqrt_pd(self.0))
    }
    #[inline(always)]
    fn flip_sign(self, mask: Avx4Mask) -> Self {
        let s = simd();
        let sign = s.avx._mm256_and_pd(mask.0, Self::splat(-0.0).0);
        Self(s.avx._mm256_xor_pd(self.0, sign))
    }
    #[inline(always)]
    fn has_bits(self, bits: u64) -> Avx4Mask {
        let s = simd();
        let want = s
            .avx
            ._mm256_set1_epi64x(i64::from_ne_bytes(bits.to_ne_bytes()));
        let have = s.avx2._mm256_and_si256(self.bits(), want);
        Avx4Mask(
            s.avx
                ._mm256_castsi256_pd(s.avx2._mm256_cmpeq_epi64(have, want)),
        )
    }
    #[inline(always)]
    fn is_sign_negative(self) -> Avx4Mask {
        let s = simd();
        let zero = s.avx._mm256_setzero_si256();
        Avx4Mask(
            s.avx
                ._mm256_castsi256_pd(s.avx2._mm256_cmpgt_epi64(zero, self.bits())),
        )
    }
    #[inline(always)]
    fn is_finite(self) -> Avx4Mask {
        // `|x| < inf` is false for infinities and (ordered compare) NaN.
        self.abs().lt(Self::splat(f64::INFINITY))
    }
    #[inline(always)]
    fn trunc_clamp(self, lo: i32, hi: i32) -> Self {
        // Clamping first and truncating then is the same for integer
        // bounds; NaN (0 for `as i32`) is taken to 0 before, so that the
        // clamp's `vmaxpd`/`vminpd` meet no NaN and the conversion no value
        // out of range.
        debug_assert!(lo <= hi, "an empty clamp");
        let s = simd();
        let nan = s.avx._mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0);
        let x = s.avx._mm256_blendv_pd(self.0, Self::splat(0.0).0, nan);
        let x = s.avx._mm256_max_pd(x, Self::splat(f64::from(lo)).0);
        let x = s.avx._mm256_min_pd(x, Self::splat(f64::from(hi)).0);
        Self(s.avx._mm256_cvtepi32_pd(s.avx._mm256_cvttpd_epi32(x)))
    }
    #[inline(always)]
    fn to_index(self) -> [usize; 4] {
        // `as usize` saturates below at 0 (NaN too); the caller's values
        // are small non-negative integers, exact in `i32`.
        let s = simd();
        let x = s.avx._mm256_max_pd(self.0, Self::splat(0.0).0);
        let k: [i32; 4] = pulp::cast(s.avx._mm256_cvttpd_epi32(x));
        // (Indexed, not `map`: a closure may be left out of line.)
        let index = |k: i32| usize::try_from(k).unwrap_or(usize::MAX);
        [index(k[0]), index(k[1]), index(k[2]), index(k[3])]
    }
    #[inline(always)]
    fn gather(table: &[f64], i: [usize; 4]) -> Self {
        Self::of([table[i[0]], table[i[1]], table[i[2]], table[i[3]]])
    }
    #[inline(always)]
    fn gather2<const C: usize>(table: &[[f64; C]], row: [usize; 4], col: [usize; 4]) -> Self {
        let at = |k: usize| table[row[k]][col[k]];
        Self::of([at(0), at(1), at(2), at(3)])
    }
}

/// Whether this CPU has what [`Avx4`] needs (AVX2).
#[cfg(test)]
pub(crate) fn available() -> bool {
    V3::try_new().is_some()
}

/// The checks of a lane type against `f64`, written once for [`Avx4`] and
/// `super::avx512::Avx8`.
#[cfg(test)]
pub(super) mod checks {
    use super::Real;

    /// Edge values: zeros of both signs, infinities, NaN, subnormals,
    /// integers and halves around the table bounds, large values.
    const EDGES: [f64; 16] = [
        0.0,
        -0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE / 2.0,
        -1.5,
        -0.5,
        0.5,
        1.0,
        2.999_999,
        3.0,
        7.9,
        -7.9,
        1e300,
        -3e9,
    ];

    /// An operation's name, its `f64` form and its lanes' form.
    type Op<T> = (&'static str, fn(f64, f64) -> f64, fn(T, T) -> T);

    /// The bits of each lane.
    fn bits<T: Real>(v: T) -> Vec<u64> {
        (0..T::LANES).map(|i| v.lane(i).to_bits()).collect()
    }

    /// Whether two results agree: the same bits, or both NaN.
    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Whether `m` holds in lane `i`.
    fn holds<T: Real>(m: T::Mask, i: usize) -> bool {
        T::select(m, T::splat(1.0), T::splat(0.0)).lane(i).to_bits() == 1f64.to_bits()
    }

    /// Every operation of `T` against `f64`'s on `EDGES` × `EDGES`: lane
    /// `i` of the first operand takes every edge value in turn, the second
    /// operand's lanes a mix of it and other edges.
    pub(crate) fn every_operation_has_the_bits_of_f64<T: Real>() {
        let n = T::LANES;
        for chunk in 0..16 / n {
            let a: Vec<f64> = (0..n).map(|i| EDGES[chunk * n + i]).collect();
            for &b0 in &EDGES {
                let b: Vec<f64> = (0..n)
                    .map(|i| match i % 4 {
                        0 => b0,
                        1 => -b0,
                        2 => EDGES[(chunk + 3 + i) % 16],
                        _ => b0 * 0.5,
                    })
                    .collect();
                let (va, vb) = (T::from_fn(|i| a[i]), T::from_fn(|i| b[i]));
                let ops: [Op<T>; 9] = [
                    ("add", |x, y| x + y, |x, y| x + y),
                    ("sub", |x, y| x - y, |x, y| x - y),
                    ("mul", |x, y| x * y, |x, y| x * y),
                    ("div", |x, y| x / y, |x, y| x / y),
                    ("min", f64::min, Real::min),
                    ("max", f64::max, Real::max),
                    ("neg", |x, _| -x, |x, _| -x),
                    ("sqrt abs", |x, _| x.abs().sqrt(), |x, _| x.abs().sqrt()),
                    (
                        "select",
                        |x, y| {
                            Real::select(
                                x.lt(y) | y.is_sign_negative(),
                                x,
                                y.flip_sign(!x.is_finite()),
                            )
                        },
                        |x, y| {
                            Real::select(
                                x.lt(y) | y.is_sign_negative(),
                                x,
                                y.flip_sign(!x.is_finite()),
                            )
                        },
                    ),
                ];
                for (name, one, many) in ops {
                    let got = many(va, vb);
                    for i in 0..n {
                        let want = one(a[i], b[i]);
                        assert!(
                            same(got.lane(i), want),
                            "{name}({}, {}): {} against {want}",
                            a[i],
                            b[i],
                            got.lane(i)
                        );
                    }
                }
                for i in 0..n {
                    let masks = [
                        (va.le(vb), a[i] <= b[i]),
                        (va.ge(vb), a[i] >= b[i]),
                        (va.gt(vb), a[i] > b[i]),
                        (
                            va.has_bits(1) ^ vb.has_bits(2),
                            a[i].has_bits(1) ^ b[i].has_bits(2),
                        ),
                    ];
                    for (k, (m, want)) in masks.into_iter().enumerate() {
                        assert_eq!(holds::<T>(m, i), want, "mask {k} at {} {}", a[i], b[i]);
                    }
                }
            }
            for (lo, hi) in [(-3, 3), (0, 10), (1, 1), (-12, -2)] {
                let got = T::from_fn(|i| a[i]).trunc_clamp(lo, hi);
                let k = (got + 12.0).to_index();
                let k = T::gather(&(0..23).map(f64::from).collect::<Vec<_>>(), k);
                for (i, &ai) in a.iter().enumerate() {
                    let want = ai.trunc_clamp(lo, hi);
                    assert_eq!(got.lane(i).to_bits(), want.to_bits(), "{ai}");
                    let want_k = (want + 12.0).to_index() as f64;
                    assert_eq!(k.lane(i).to_bits(), want_k.to_bits(), "{ai}");
                }
            }
        }
    }

    /// `columns` and `write_rows` against `from_fn` and `lane`, for widths
    /// below, at and past multiples of four.
    pub(crate) fn columns_are_the_rows_transposed<T: Real>() {
        let rows: Vec<Vec<f64>> = (0..T::LANES)
            .map(|i| (0..19).map(|k| (100 * i + k) as f64 + 0.25).collect())
            .collect();
        let rows: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
        fn check<T: Real, const N: usize>(rows: &[&[f64]]) {
            let got: [T; N] = T::columns(rows);
            for (k, g) in got.iter().enumerate() {
                let want = T::from_fn(|i| rows[i][k]);
                assert_eq!(bits(*g), bits(want), "N {N}, k {k}");
            }
        }
        check::<T, 0>(&rows);
        check::<T, 3>(&rows);
        check::<T, 4>(&rows);
        check::<T, 13>(&rows);
        check::<T, 19>(&rows);
        // Back: the rows again, the elements past `N` untouched.
        fn back<T: Real, const N: usize>(rows: &[&[f64]]) {
            let cols: [T; N] = T::columns(rows);
            let mut out = vec![[-1.0; 19]; T::LANES];
            let mut refs: Vec<&mut [f64]> = out.iter_mut().map(|r| &mut r[..]).collect();
            T::write_rows(&cols, &mut refs);
            for (i, r) in out.iter().enumerate() {
                for (k, v) in r.iter().enumerate() {
                    let want = if k < N { rows[i][k] } else { -1.0 };
                    assert_eq!(v.to_bits(), want.to_bits(), "N {N}, row {i}, k {k}");
                }
            }
        }
        back::<T, 3>(&rows);
        back::<T, 10>(&rows);
        back::<T, 13>(&rows);
        back::<T, 19>(&rows);
    }

    /// Mask reductions, and the table reads lane by lane.
    pub(crate) fn masks_reduce_and_tables_are_read_lane_by_lane<T: Real>() {
        let m = T::mask_from_fn(|i| i != 2);
        assert!(T::any(m) && !T::all(m));
        assert!(T::all(!m | m) && !T::any(m & !m));
        for i in 0..T::LANES {
            assert_eq!(holds::<T>(m, i), i != 2, "lane {i}");
        }
        let index = |f: fn(usize) -> usize| T::from_fn(|i| f(i) as f64).to_index();
        let t = [[1.0, 2.0], [3.0, 4.0]];
        let got = T::gather2(&t, index(|i| (i + 1) % 2), index(|i| (i / 2) % 2));
        let want = T::from_fn(|i| t[(i + 1) % 2][(i / 2) % 2]);
        assert_eq!(bits(got), bits(want));
        let got = T::gather(&[5.0, 6.0], index(|i| usize::from(i != 2)));
        assert_eq!(
            bits(got),
            bits(T::from_fn(|i| if i == 2 { 5.0 } else { 6.0 }))
        );
        let sq = T::from_fn(|i| i as f64).powf(2.0);
        assert_eq!(bits(sq), bits(T::from_fn(|i| (i * i) as f64)));
    }
}

/// The tests of a lane type `$t`, run where `$available()` finds what it
/// needs: [`checks`]' three checks, written once for `Avx4` and `Avx8`.
#[cfg(test)]
macro_rules! lane_type_tests {
    ($t:ty, $available:path) => {
        #[test]
        fn every_operation_has_the_bits_of_f64() {
            if $available() {
                $crate::real::avx::checks::every_operation_has_the_bits_of_f64::<$t>();
            }
        }

        #[test]
        fn columns_are_the_rows_transposed() {
            if $available() {
                $crate::real::avx::checks::columns_are_the_rows_transposed::<$t>();
            }
        }

        #[test]
        fn masks_reduce_and_tables_are_read_lane_by_lane() {
            if $available() {
                $crate::real::avx::checks::masks_reduce_and_tables_are_read_lane_by_lane::<$t>();
            }
        }
    };
}
#[cfg(test)]
pub(super) use lane_type_tests;

#[cfg(test)]
mod tests {
    super::lane_type_tests!(super::Avx4, super::available);
}
