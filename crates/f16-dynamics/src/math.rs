//! Elementary functions for the hot path: `sin`/`cos` and `atan2` written
//! as straight-line polynomial code, without the platform's `libm`.
//!
//! The simulator spends about a third of its instructions in the `libm`
//! calls of [`crate::StateTrig::new`] (five `sin_cos` per right-hand-side
//! evaluation, ten with the remote pilot's delayed state), the heading
//! command's `atan2` and the density's `powf`. These kernels replace
//! them:
//!
//! - [`sin_cos`]: argument reduction by `pi/2` in three parts (Cody and
//!   Waite; the first two parts have 33 significant bits, so `k * part` is
//!   exact for `|k| < 2^20`), then the minimax polynomials of `sin` and
//!   `cos` on `[-pi/4, pi/4]` of Sun's fdlibm (`k_sin.c`, `k_cos.c`;
//!   coefficients transcribed, their source cited at each). The quadrant is
//!   applied by swapping and negating, no table.
//! - [`atan2`]: the octant reduction to `t = min/max` in `[0, 1]`, a second
//!   reduction `t -> (t - 1)/(t + 1)` above 0.66, then Cephes' rational
//!   approximation of `atan` on `[-0.21, 0.66]` (Moshier,
//!   *Methods and Programs for Mathematical Functions*, 1989; `atan.c`).
//! - [`powf`]: `x^y` for `x` in `[0.5, 2)` and `|y| <= 8`, through a
//!   double-double `log x` and `exp` after fdlibm's `e_log.c` and `e_exp.c`
//!   (see the `pow` submodule's source).
//!
//! **Accuracy** (tested against the standard library over random and
//! adversarial arguments, `tests` below): [`sin_cos`] within 1 ulp of the
//! correctly rounded result for `|x| <= 2^19 pi/2` (about 8.2e5 rad;
//! larger or non-finite arguments go to [`f64::sin_cos`]); [`atan2`] within
//! 2 ulp for finite arguments, and exactly the standard library's result
//! for zeros, infinities and NaN (which it forwards there); [`powf`] within
//! 2 ulp of [`f64::powf`] in its range, 1 ulp for the density's exponent
//! (outside it, `f64::powf` itself).
//!
//! **Determinism.** Every kernel uses only `+ - * /` and comparisons of
//! IEEE-754 doubles, no fused multiply-add and no platform call on its main
//! path: the same argument gives the same bits on every machine, build and
//! lane width, which is what makes a sweep row reproducible everywhere.
//!
//! ```
//! use f16_dynamics::math::{atan2, sin_cos};
//!
//! let (s, c) = sin_cos(0.5);
//! assert!((s - 0.5f64.sin()).abs() <= f64::EPSILON * 0.5);
//! assert!((c - 0.5f64.cos()).abs() <= f64::EPSILON);
//! assert!((atan2(1.0, -1.0) - 3.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-15);
//! ```

use pulp::{Arch, Simd, WithSimd};

mod pow;

pub use pow::{powf, powf_of};

use crate::real::{Lanes, Real, choose};

/// `2 / pi`.
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// First 33 bits of `pi/2` (fdlibm `e_rem_pio2.c`, `pio2_1`).
const PIO2_1: f64 = 1.570_796_326_734_125_6;
/// Next 33 bits of `pi/2` (`pio2_2`).
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
/// The rest of `pi/2` after `PIO2_1 + PIO2_2` (`pio2_2t`).
const PIO2_2T: f64 = 2.022_266_248_795_950_6e-21;
/// Largest `|x|` reduced here: `k = round(x 2/pi)` stays below `2^19`, so
/// `k * PIO2_1` and `k * PIO2_2` are exact.
const REDUCE_LIMIT: f64 = 823_549.6;
/// `1.5 * 2^52`: adding and subtracting it rounds a double below `2^51` to
/// the nearest integer (ties to even) without a branch.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

// fdlibm `k_sin.c` (Sun Microsystems, 1993): sin(x) ~ x + S1 x^3 + ... +
// S6 x^13 on [-pi/4, pi/4], |error| < 2^-58.
const S1: f64 = -1.666_666_666_666_663_2e-1;
const S2: f64 = 8.333_333_333_322_49e-3;
const S3: f64 = -1.984_126_982_985_795e-4;
const S4: f64 = 2.755_731_370_707_006_8e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;

// fdlibm `k_cos.c`: cos(x) ~ 1 - x^2/2 + C1 x^4 + ... + C6 x^14 on
// [-pi/4, pi/4], |error| < 2^-58.
const C1: f64 = 4.166_666_666_666_66e-2;
const C2: f64 = -1.388_888_888_887_411e-3;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

/// `(sin x, cos x)` of each lane of `x`, `|x| <= REDUCE_LIMIT`: only
/// IEEE-754 `+ - * /`, sign-bit masks and selects, so every lane width gives
/// the same bits ([`crate::real`]).
#[inline(always)]
fn reduced_sin_cos<T: Real>(x: T) -> (T, T) {
    let one = T::splat(1.0);
    // `big`'s low mantissa bits hold k = round(x 2/pi) in two's complement.
    let big = x * FRAC_2_PI + ROUND_MAGIC;
    let kf = big - ROUND_MAGIC;
    // `x - k PIO2_1` and `k PIO2_2` are exact; `r + y` is the reduced
    // argument to about 2^-100 relative.
    let hi = x - kf * PIO2_1;
    let mid = kf * PIO2_2;
    let r = hi - mid;
    let y = hi - r - mid - kf * PIO2_2T;

    // fdlibm's kernels on [-pi/4, pi/4]: sin(r) + y cos(r), with
    // cos(r) ~ 1 - z/2 for the tail; `1 - z/2` rounded, plus what that
    // rounding lost, plus the polynomial and the tail's `-r y` (keeps the
    // error below 1 ulp up to pi/4).
    let z = r * r;
    let w = z * z;
    let ps = z * (z * (z * (z * S6 + S5) + S4) + S3) + S2;
    let v = z * r;
    let half_z = z * 0.5;
    let tail_s = v * (z * ps + S1) + y * (one - half_z);
    let sin = r + tail_s;
    let pc = z * (z * (z * C3 + C2) + C1) + w * w * (z * (z * C6 + C5) + C4);
    let one_minus = one - half_z;
    let lost = one - one_minus - half_z;
    let cos = one_minus + (lost + (z * pc - r * y));

    // Quadrant k mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s),
    // as selects and sign flips (a heading's quadrant is not predictable).
    // Bit 1 of `k + 1` is bit 1 of `k` flipped when bit 0 is set.
    let odd = big.has_bits(1);
    let sin_neg = big.has_bits(2);
    let cos_neg = sin_neg ^ odd;
    let s = T::select(odd, cos, sin);
    let c = T::select(odd, sin, cos);
    (s.flip_sign(sin_neg), c.flip_sign(cos_neg))
}

/// Whether [`sin_cos`] reduces `x` itself (false for NaN and infinities).
#[inline(always)]
fn is_reduced(x: f64) -> bool {
    x.abs() <= REDUCE_LIMIT
}

/// `(sin x, cos x)`, within 1 ulp, for any `x` (see the module docs for
/// the range reduced here and what goes to [`f64::sin_cos`]).
#[inline(always)]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !is_reduced(x) {
        return x.sin_cos();
    }
    reduced_sin_cos(x)
}

/// [`sin_cos`] of each lane of `x`: one pass of lane-wide instructions
/// while every lane is in the reduced range, each lane [`sin_cos`] alone
/// otherwise (rare: a NaN or an angle beyond 8e5 rad).
#[inline(always)]
#[must_use]
pub fn sin_cos_of<T: Real>(x: T) -> (T, T) {
    if T::all(x.abs().le(T::splat(REDUCE_LIMIT))) {
        return reduced_sin_cos(x);
    }
    (
        T::from_fn(|i| sin_cos(x.lane(i)).0),
        T::from_fn(|i| sin_cos(x.lane(i)).1),
    )
}

/// [`sin_cos`] of every element of `x`, lane by lane the same bits as
/// [`sin_cos`] (so a value computes the same alone or in a batch).
///
/// The lanes go through the widest SIMD instructions this CPU has, chosen
/// at run time ([`pulp::Arch`]: 8 lanes with AVX-512, 4 with AVX2, else one
/// at a time); arguments outside the reduced range are then redone one at
/// a time by [`f64::sin_cos`].
#[inline]
#[must_use]
pub fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    Arch::new().dispatch(SinCosLanes { x })
}

/// [`sin_cos_lanes`] as an operation for [`Arch::dispatch`]: the lanes'
/// arithmetic compiled for the instruction set `with_simd` is called with.
struct SinCosLanes<'a, const N: usize> {
    x: &'a [f64; N],
}

impl<const N: usize> WithSimd for SinCosLanes<'_, N> {
    type Output = ([f64; N], [f64; N]);

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> Self::Output {
        // Eight lanes at a time (one AVX-512 register, two AVX2 ones), the
        // last chunk padded with zeros (harmless arguments).
        let mut s = [0.0; N];
        let mut c = [0.0; N];
        for (k, chunk) in self.x.chunks(8).enumerate() {
            let mut lanes = Lanes([0.0; 8]);
            lanes.0[..chunk.len()].copy_from_slice(chunk);
            let (sv, cv) = sin_cos_of(lanes);
            let at = 8 * k;
            s[at..at + chunk.len()].copy_from_slice(&sv.0[..chunk.len()]);
            c[at..at + chunk.len()].copy_from_slice(&cv.0[..chunk.len()]);
        }
        (s, c)
    }
}

// Cephes `atan.c` (S. L. Moshier): atan(x) = x + x z P(z)/Q(z), z = x^2,
// for |x| <= 0.66; relative error 1.8e-16 (IEEE, 1e6 trials).
const P0: f64 = -8.750_608_600_031_904e-1;
const P1: f64 = -1.615_753_718_733_365_2e1;
const P2: f64 = -7.500_855_792_314_705e1;
const P3: f64 = -1.228_866_684_490_136_1e2;
const P4: f64 = -6.485_021_904_942_025e1;
const Q0: f64 = 2.485_846_490_142_306_2e1;
const Q1: f64 = 1.650_270_098_316_988_5e2;
const Q2: f64 = 4.328_810_604_912_902_7e2;
const Q3: f64 = 4.853_903_996_359_137e2;
const Q4: f64 = 1.945_506_571_482_614e2;
/// Above this ratio `t` is mapped to `(t - 1)/(t + 1)` (Cephes' split).
const REDUCE_ABOVE: f64 = 0.66;
/// `pi/4` rounded, and the part of `pi/4` it misses.
const PIO4_HI: f64 = std::f64::consts::FRAC_PI_4;
const PIO4_LO: f64 = 3.061_616_997_868_383e-17;
/// `pi/2` rounded, and the part of `pi/2` it misses.
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;
/// `pi` rounded, and the part of `pi` it misses.
const PI_HI: f64 = std::f64::consts::PI;
const PI_LO: f64 = 1.224_646_799_147_353_2e-16;

/// `atan(num / den)` for `0 <= num <= den`, as a rounded value and a
/// small correction.
#[inline(always)]
fn atan_unit<T: Real>(num: T, den: T) -> (T, T) {
    let t = num / den;
    let reduce = t.gt(T::splat(REDUCE_ABOVE));
    // `num - den` is exact here (Sterbenz: num > den / 2).
    let u = choose!(T, reduce, (num - den) / (num + den), t);
    let z = u * u;
    let p = (((z * P0 + P1) * z + P2) * z + P3) * z + P4;
    let q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4;
    let a = u + u * (z * p / q);
    (
        T::select(reduce, T::splat(PIO4_HI), T::splat(0.0)),
        T::select(reduce, a + PIO4_LO, a),
    )
}

/// The four-quadrant arctangent of `y / x`, rad in `[-pi, pi]`, within
/// 2 ulp; zeros, infinities and NaN give exactly [`f64::atan2`]'s result.
#[inline(always)]
#[must_use]
pub fn atan2(y: f64, x: f64) -> f64 {
    if is_atan2_special(y, x) {
        return y.atan2(x);
    }
    atan2_finite(y, x)
}

/// [`atan2`] of each lane: the lanes' arithmetic at once while every lane
/// is finite and not `(0, 0)`, each lane [`atan2`] alone otherwise.
#[inline(always)]
#[must_use]
pub fn atan2_of<T: Real>(y: T, x: T) -> T {
    let (ax, ay) = (x.abs(), y.abs());
    let zero = T::splat(0.0);
    let special = !(ax.is_finite() & ay.is_finite()) | (ax.le(zero) & ay.le(zero));
    if T::any(special) {
        return T::from_fn(|i| atan2(y.lane(i), x.lane(i)));
    }
    atan2_finite(y, x)
}

/// Zeros, infinities and NaN, which take the standard library's
/// conventions.
#[inline(always)]
fn is_atan2_special(y: f64, x: f64) -> bool {
    let (ax, ay) = (x.abs(), y.abs());
    !(ax.is_finite() && ay.is_finite()) || (ax == 0.0 && ay == 0.0)
}

/// [`atan2`] of finite arguments, not both zero.
#[inline(always)]
fn atan2_finite<T: Real>(y: T, x: T) -> T {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay.gt(ax);
    let (base, a) = atan_unit(T::select(swap, ax, ay), T::select(swap, ay, ax));
    // Octant then quadrant, adding the big constants last.
    let v = T::select(
        swap,
        (T::splat(PIO2_HI) - base) + (T::splat(PIO2_LO) - a),
        base + a,
    );
    let v = T::select(x.is_sign_negative(), (T::splat(PI_HI) - v) + PI_LO, v);
    v.flip_sign(y.is_sign_negative())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Distance in units in the last place between two finite doubles.
    fn ulps(a: f64, b: f64) -> u64 {
        if a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0) {
            return 0;
        }
        let key = |v: f64| {
            let bits = v.to_bits() as i64;
            if bits < 0 { i64::MIN - bits } else { bits }
        };
        key(a).abs_diff(key(b))
    }

    /// The error of `got` against the standard library's `want`, in ulp of
    /// `want` (1 ulp of the std result is its own rounding at most 0.5 ulp
    /// plus ours).
    fn check(got: f64, want: f64, max_ulp: u64, what: &str) -> Result<(), TestCaseError> {
        let e = ulps(got, want);
        // Near zero an absolute error of an ulp of the function's scale is
        // what a rounded reduction can promise.
        let abs_ok = (got - want).abs() <= f64::EPSILON * 1e-3;
        prop_assert!(
            e <= max_ulp || abs_ok,
            "{what}: got {got:e}, std {want:e}, {e} ulp"
        );
        Ok(())
    }

    /// Random cases per property: 20,000, or `RPAS_MATH_CASES`.
    fn cases() -> u32 {
        std::env::var("RPAS_MATH_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(20_000)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(cases()))]

        #[test]
        fn sin_cos_is_within_an_ulp_near_the_flight_range(x in -40.0f64..40.0) {
            let (s, c) = sin_cos(x);
            check(s, x.sin(), 1, "sin")?;
            check(c, x.cos(), 1, "cos")?;
        }

        #[test]
        fn sin_cos_is_within_an_ulp_up_to_the_reduction_limit(x in -REDUCE_LIMIT..REDUCE_LIMIT) {
            let (s, c) = sin_cos(x);
            check(s, x.sin(), 1, "sin")?;
            check(c, x.cos(), 1, "cos")?;
        }

        #[test]
        fn lanes_give_the_bits_of_one_at_a_time(
            x in proptest::array::uniform13(-2e6f64..2e6),
            scale in prop_oneof![Just(1.0), Just(1e-3), Just(1e-6)],
        ) {
            let x = x.map(|v| v * scale);
            let check_lanes = |got: (&[f64], &[f64]), xs: &[f64]| {
                for (i, &v) in xs.iter().enumerate() {
                    let (s, c) = sin_cos(v);
                    assert_eq!(got.0[i].to_bits(), s.to_bits(), "sin lane {i} of {v:e}");
                    assert_eq!(got.1[i].to_bits(), c.to_bits(), "cos lane {i} of {v:e}");
                }
            };
            let (s, c) = sin_cos_lanes(&x);
            check_lanes((&s, &c), &x);
            let five: [f64; 5] = std::array::from_fn(|i| x[i]);
            let (s, c) = sin_cos_lanes(&five);
            check_lanes((&s, &c), &five);
            let eight: [f64; 8] = std::array::from_fn(|i| x[i + 5]);
            let (s, c) = sin_cos_lanes(&eight);
            check_lanes((&s, &c), &eight);
        }

        #[test]
        fn atan2_lanes_give_the_bits_of_one_at_a_time(
            y in proptest::array::uniform8(-1e6f64..1e6),
            x in proptest::array::uniform8(-1e6f64..1e6),
            special in 0usize..10,
        ) {
            let (mut y, mut x) = (y, x);
            // Now and then one lane of zeros, an infinity or a NaN.
            if special < 8 {
                (y[special], x[special]) = [(0.0, -0.0), (f64::INFINITY, 1.0), (f64::NAN, 2.0)][special % 3];
            }
            let many = atan2_of(Lanes(y), Lanes(x));
            for i in 0..8 {
                let one = atan2(y[i], x[i]);
                prop_assert!(
                    many.0[i].to_bits() == one.to_bits() || (many.0[i].is_nan() && one.is_nan()),
                    "lane {i}: atan2({}, {}) = {} alone, {} in lanes", y[i], x[i], one, many.0[i]
                );
            }
        }

        #[test]
        fn atan2_is_within_two_ulp(y in -1e6f64..1e6, x in -1e6f64..1e6) {
            check(atan2(y, x), y.atan2(x), 2, "atan2")?;
        }

        #[test]
        fn atan2_is_within_two_ulp_for_small_ratios(
            y in -1.0f64..1.0, x in -1e6f64..1e6, e in -300i32..0,
        ) {
            let y = y * 10f64.powi(e);
            check(atan2(y, x), y.atan2(x), 2, "atan2")?;
            check(atan2(x, y), x.atan2(y), 2, "atan2 swapped")?;
        }
    }

    /// Every instruction set this CPU has gives the bits of the scalar
    /// path (the machine that runs a sweep need not be the one that
    /// recorded its golden file).
    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        let x: [f64; 11] = std::array::from_fn(|i| (i as f64 - 5.0) * 1.37 + 0.1);
        let bits = |(s, c): ([f64; 11], [f64; 11])| (s.map(f64::to_bits), c.map(f64::to_bits));
        let want = bits(pulp::Scalar::new().vectorize(SinCosLanes { x: &x }));
        let mut tried = 1;
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                assert_eq!(
                    bits(Simd::vectorize(v3, SinCosLanes { x: &x })),
                    want,
                    "AVX2"
                );
                tried += 1;
            }
            if let Some(v4) = pulp::x86::V4::try_new() {
                assert_eq!(
                    bits(Simd::vectorize(v4, SinCosLanes { x: &x })),
                    want,
                    "AVX-512"
                );
                tried += 1;
            }
        }
        eprintln!("instruction sets compared: {tried}");
        for (i, &v) in x.iter().enumerate() {
            assert_eq!(want.0[i], sin_cos(v).0.to_bits());
            assert_eq!(want.1[i], sin_cos(v).1.to_bits());
        }
    }

    /// The transcribed constants are the published doubles (fdlibm gives
    /// their bit patterns beside the decimals).
    #[test]
    fn constants_are_the_published_doubles() {
        assert_eq!(PIO2_1.to_bits(), 0x3FF9_21FB_5440_0000);
        assert_eq!(PIO2_2.to_bits(), 0x3DD0_B461_1A60_0000);
        assert_eq!(PIO2_2T.to_bits(), 0x3BA3_198A_2E03_7073);
        assert_eq!(S1.to_bits(), 0xBFC5_5555_5555_5549);
        assert_eq!(S6.to_bits(), 0x3DE5_D93A_5ACF_D57C);
        assert_eq!(C1.to_bits(), 0x3FA5_5555_5555_554C);
        assert_eq!(C6.to_bits(), 0xBDA8_FAE9_BE88_38D4);
    }

    #[test]
    fn sin_cos_hits_the_quadrant_edges() {
        for k in -1000i32..=1000 {
            let base = f64::from(k) * std::f64::consts::FRAC_PI_4;
            for x in [base, base.next_up(), base.next_down()] {
                let (s, c) = sin_cos(x);
                assert!(
                    ulps(s, x.sin()) <= 1 || (s - x.sin()).abs() < 1e-19,
                    "sin {x:e}"
                );
                assert!(
                    ulps(c, x.cos()) <= 1 || (c - x.cos()).abs() < 1e-19,
                    "cos {x:e}"
                );
            }
        }
    }

    #[test]
    fn sin_cos_forwards_what_it_does_not_reduce() {
        for x in [1e6, -3e9, 1e300, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (ws, wc) = x.sin_cos();
            assert!(s.to_bits() == ws.to_bits() || (s.is_nan() && ws.is_nan()));
            assert!(c.to_bits() == wc.to_bits() || (c.is_nan() && wc.is_nan()));
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn atan2_special_values_are_the_standard_ones() {
        let v = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &y in &v {
            for &x in &v {
                let (got, want) = (atan2(y, x), y.atan2(x));
                assert!(
                    got.to_bits() == want.to_bits()
                        || (got.is_nan() && want.is_nan())
                        || ulps(got, want) <= 1,
                    "atan2({y}, {x}) = {got}, std {want}"
                );
            }
        }
        // Signed axes.
        assert_eq!(atan2(0.0, 5.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(atan2(-0.0, 5.0).to_bits(), (-0.0f64).to_bits());
        assert!((atan2(1.0, 0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-16);
        assert!((atan2(0.0, -1.0) - std::f64::consts::PI).abs() < 1e-15);
    }
}
