//! `x^y` for `x` within a factor of two of 1, as straight-line code: the
//! density's `(1 - 0.703e-5 h)^4.14` without the platform's `pow`.
//!
//! `x = 2^k m` with `m` in `[sqrt(1/2), sqrt(2)]` (`k` in `{-1, 0, 1}`);
//! `log(m) = f - c` with `f = m - 1` (exact) and `c` from Sun's fdlibm
//! `e_log.c` (the minimax polynomial `Lg1..Lg7` in `s = f / (2 + f)`;
//! coefficients transcribed); `log x` is carried as a double-double
//! `L_hi + L_lo` (Knuth's two-sum), and `y L_hi` is formed exactly
//! (Dekker's two-product with Veltkamp's split, no fused multiply-add), so
//! the exponent `y log x` reaches the exponential with about 2^-100 of
//! relative error besides the polynomial's. Then `exp` as fdlibm's
//! `e_exp.c`: `n = round(a / ln 2)`, `r = a - n ln 2` in two parts
//! (`ln2_hi` has 32 significant bits, so `n ln2_hi` and `a - n ln2_hi` are
//! exact), its minimax polynomial `P1..P5` and the scale `2^n` from a
//! table.
//!
//! Other arguments (`x` outside `[0.5, 2)`, `|y| > 8`, NaN) go to
//! [`f64::powf`], lane by lane.

use crate::real::Real;

/// fdlibm `e_log.c`, `Lg1`.
const LG1: f64 = 6.666_666_666_666_735e-1;
/// `Lg2`.
const LG2: f64 = 3.999_999_999_940_942e-1;
/// `Lg3`.
const LG3: f64 = 2.857_142_874_366_239e-1;
/// `Lg4`.
const LG4: f64 = 2.222_219_843_214_978_4e-1;
/// `Lg5`.
const LG5: f64 = 1.818_357_216_161_805e-1;
/// `Lg6`.
const LG6: f64 = 1.531_383_769_920_937_3e-1;
/// `Lg7`.
const LG7: f64 = 1.479_819_860_511_658_6e-1;
/// fdlibm `e_exp.c`, `P1`.
const P1: f64 = 1.666_666_666_666_660_2e-1;
/// `P2`.
const P2: f64 = -2.777_777_777_701_559_3e-3;
/// `P3`.
const P3: f64 = 6.613_756_321_437_934e-5;
/// `P4`.
const P4: f64 = -1.653_390_220_546_525_2e-6;
/// `P5`.
const P5: f64 = 4.138_136_797_057_238_5e-8;
/// The first 32 bits of `ln 2` (fdlibm `ln2HI`, `0x3fe62e42_fee00000`).
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
/// `ln 2 - LN2_HI` (fdlibm `ln2LO`).
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// `1 / ln 2`.
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// Veltkamp's splitter `2^27 + 1`.
const SPLITTER: f64 = 134_217_729.0;
/// `1.5 * 2^52`: adding and subtracting it rounds to the nearest integer.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
/// Largest `|y|` computed here: `|y log x| < 8 ln 2`, so `|n| <= 8`.
const MAX_EXPONENT: f64 = 8.0;
/// `2^n` for `n = -8..=8`.
const POW2: [f64; 17] = [
    0.003_906_25,
    0.007_812_5,
    0.015_625,
    0.031_25,
    0.062_5,
    0.125,
    0.25,
    0.5,
    1.0,
    2.0,
    4.0,
    8.0,
    16.0,
    32.0,
    64.0,
    128.0,
    256.0,
];

/// `x^y`, within 2 ulp of [`f64::powf`] for `x` in `[0.5, 2)` and
/// `|y| <= 8`, and within 1 ulp for the density's `y = 4.14` over the
/// atmosphere's range (the standard library's result elsewhere).
#[inline(always)]
#[must_use]
pub fn powf(x: f64, y: f64) -> f64 {
    powf_of(x, y)
}

/// [`powf`] of each lane of `x` (of one run, or of each run of a batch:
/// see [`crate::real`]), each lane the bits of [`powf`] alone.
#[inline(always)]
#[must_use]
pub fn powf_of<T: Real>(x: T, y: f64) -> T {
    if y.is_nan() || y.abs() > MAX_EXPONENT {
        return x.map(|v| v.powf(y));
    }
    let inside = x.ge(T::splat(0.5)) & x.lt(T::splat(2.0));
    let own = reduced_powf(x, y);
    if T::all(inside) {
        own
    } else {
        T::select(inside, own, x.map(|v| v.powf(y)))
    }
}

/// `(s, e)` with `s + e = a + b` exactly (Knuth's two-sum).
#[inline(always)]
fn two_sum<T: Real>(a: T, b: T) -> (T, T) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `(hi, lo)`: `a = hi + lo`, each with at most 26 significant bits.
#[inline(always)]
fn split<T: Real>(a: T) -> (T, T) {
    let t = a * SPLITTER;
    let hi = t - (t - a);
    (hi, a - hi)
}

/// `(p, e)` with `p + e = a * b` exactly (Dekker's two-product).
#[inline(always)]
fn two_product<T: Real>(a: T, b: T) -> (T, T) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// `x^y` for `x` in `[0.5, 2)` and `|y| <= 8` (garbage elsewhere, but no
/// panic: the table index is clamped).
#[inline(always)]
fn reduced_powf<T: Real>(x: T, y: f64) -> T {
    let one = T::splat(1.0);
    // x = 2^k m, m in [sqrt(1/2), sqrt(2)]: exact scalings.
    let big = x.gt(T::splat(std::f64::consts::SQRT_2));
    let small = x.lt(T::splat(std::f64::consts::FRAC_1_SQRT_2));
    let m = T::select(big, x * 0.5, T::select(small, x * 2.0, x));
    let k = T::select(big, one, T::select(small, -one, T::splat(0.0)));
    // log(m) = f - c (fdlibm e_log.c), f exact by Sterbenz's lemma.
    let f = m - 1.0;
    let s = f / (f + 2.0);
    let z = s * s;
    let w = z * z;
    let t1 = w * (w * (w * LG6 + LG4) + LG2);
    let t2 = z * (w * (w * (w * LG7 + LG5) + LG3) + LG1);
    let hfsq = f * f * 0.5;
    let c = hfsq - s * (hfsq + (t2 + t1));
    // log x = k ln2 + f - c as a double-double.
    let (t_hi, t_lo) = two_sum(f, -c);
    let (l_hi, e) = two_sum(k * LN2_HI, t_hi);
    let l_lo = e + t_lo + k * LN2_LO;
    // a = y log x = p + q, p exact.
    let (p, p_err) = two_product(l_hi, T::splat(y));
    let q = p_err + l_lo * y;
    // exp(p + q) (fdlibm e_exp.c).
    let n = (p * INV_LN2 + ROUND_MAGIC) - ROUND_MAGIC;
    let hi = p - n * LN2_HI;
    let lo = n * LN2_LO - q;
    let r = hi - lo;
    let rr = r * r;
    let cc = r - rr * (rr * (rr * (rr * (rr * P5 + P4) + P3) + P2) + P1);
    let e = one - ((lo - (r * cc) / (T::splat(2.0) - cc)) - hi);
    let i = (n + MAX_EXPONENT).trunc_clamp(0, 16).to_index();
    e * T::gather(&POW2, i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::Lanes;
    use proptest::prelude::*;

    /// Ulps between two finite doubles of one sign.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn the_density_exponent_is_within_one_ulp_over_the_atmosphere() {
        // From 10,000 ft below sea level to 71,000 ft (where the factor
        // reaches 0.5), every 1.75 ft. Every 0.25 ft (324,001 altitudes),
        // 90.0% are the standard library's bits and the rest 1 ulp off.
        let mut worst = 0;
        let mut h = -10_000.0;
        while h <= 71_000.0 {
            let tfac = 1.0 - h * 0.703e-5;
            let got = powf(tfac, 4.14);
            let want = tfac.powf(4.14);
            worst = worst.max(ulps(got, want));
            h += 1.75;
        }
        assert!(worst <= 1, "worst {worst} ulp");
    }

    #[test]
    fn constants_are_the_published_doubles() {
        // The bit patterns printed beside them in fdlibm's e_log.c and e_exp.c.
        let published = [
            (LG1, 0x3FE5_5555_5555_5593),
            (LG2, 0x3FD9_9999_9997_FA04),
            (LG3, 0x3FD2_4924_9422_9359),
            (LG4, 0x3FCC_71C5_1D8E_78AF),
            (LG5, 0x3FC7_4664_96CB_03DE),
            (LG6, 0x3FC3_9A09_D078_C69F),
            (LG7, 0x3FC2_F112_DF3E_5244),
            (P1, 0x3FC5_5555_5555_553E),
            (P2, 0xBF66_C16C_16BE_BD93),
            (P3, 0x3F11_566A_AF25_DE2C),
            (P4, 0xBEBB_BD41_C5D2_6BF1),
            (P5, 0x3E66_3769_72BE_A4D0),
            (LN2_HI, 0x3FE6_2E42_FEE0_0000),
            (LN2_LO, 0x3DEA_39EF_3579_3C76),
        ];
        for (i, (c, bits)) in published.into_iter().enumerate() {
            assert_eq!(c.to_bits(), bits, "constant {i}");
        }
    }

    #[test]
    fn exact_cases_and_the_edges_of_the_range() {
        assert_eq!(powf(1.0, 4.14).to_bits(), 1f64.to_bits());
        assert_eq!(powf(0.5, 2.0).to_bits(), 0.25f64.to_bits());
        assert_eq!(powf(1.5, 2.0).to_bits(), 2.25f64.to_bits());
        let below_two = 2.0_f64.next_down();
        assert_eq!(powf(below_two, 1.0).to_bits(), below_two.to_bits());
        assert_eq!(powf(0.75, 0.0).to_bits(), 1f64.to_bits());
        // Outside the range: the standard library's bits.
        for (x, y) in [
            (2.0, 4.14),
            (0.5_f64.next_down(), 4.14),
            (-0.5, 4.14),
            (0.0, 4.14),
            (-0.0, 4.14),
            (f64::INFINITY, 4.14),
            (f64::NAN, 4.14),
            (1.25, 9.0),
            (1.25, f64::NAN),
            (1.25, f64::NEG_INFINITY),
        ] {
            let (got, want) = (powf(x, y), x.powf(y));
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "{x}^{y}: {got} vs {want}"
            );
        }
    }

    proptest! {
        #[test]
        fn within_two_ulp_of_the_standard_library(x in 0.5f64..2.0, y in -8.0f64..8.0) {
            let (got, want) = (powf(x, y), x.powf(y));
            prop_assert!(ulps(got, want) <= 2, "{x}^{y}: {got} vs {want}");
        }

        #[test]
        fn a_lane_has_the_bits_of_its_value_alone(
            x in proptest::array::uniform4(prop_oneof![0.5f64..2.0, -4.0f64..4.0]),
            y in -9.0f64..9.0,
        ) {
            let lanes = powf_of(Lanes::<4>::from_fn(|i| x[i]), y);
            for (i, &xi) in x.iter().enumerate() {
                let alone = powf(xi, y);
                let lane = lanes.lane(i);
                prop_assert!(
                    lane.to_bits() == alone.to_bits() || (lane.is_nan() && alone.is_nan()),
                    "lane {i}: {lane} vs {alone}"
                );
            }
        }
    }
}
