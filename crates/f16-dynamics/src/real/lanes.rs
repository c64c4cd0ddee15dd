//! [`Lanes`]: `N` runs' values side by side in a plain array, the
//! [`Real`] of any width (the compiler's vector instructions, or none).

use std::ops::{
    Add, AddAssign, BitAnd, BitOr, BitXor, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign,
};

use super::Real;

/// `N` runs' values side by side: lane `i` is run `i`'s value.
///
/// Every operation is `f64`'s, lane by lane (see the
/// [module documentation](crate::real)).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// The outcome of comparing [`Lanes`], lane by lane: every bit of a lane
/// set where it holds, none where it does not (the form vector compares
/// produce and vector selects take).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct LaneMask<const N: usize>([u64; N]);

impl<const N: usize> LaneMask<N> {
    /// The mask holding in lane `i` where `holds[i]`.
    #[must_use]
    pub fn new(holds: [bool; N]) -> Self {
        Self(each!(N, 0, |i| full(holds[i])))
    }

    /// Whether the mask holds in each lane.
    #[must_use]
    pub fn holds(self) -> [bool; N] {
        each!(N, false, |i| self.0[i] != 0)
    }
}

/// A lane of a [`LaneMask`]: all bits for `true`, none for `false`.
#[inline(always)]
fn full(holds: bool) -> u64 {
    u64::from(holds).wrapping_neg()
}

impl<const N: usize> Default for Lanes<N> {
    fn default() -> Self {
        Self([0.0; N])
    }
}

/// A lane-by-lane binary operator and its `f64` and assigning forms.
macro_rules! lanes_op {
    ($trait:ident, $method:ident, $assign:ident, $assign_method:ident, $op:tt) => {
        impl<const N: usize> $trait for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(each!(N, 0.0, |i| self.0[i] $op o.0[i]))
            }
        }
        impl<const N: usize> $trait<f64> for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: f64) -> Self {
                Self(each!(N, 0.0, |i| self.0[i] $op o))
            }
        }
        impl<const N: usize> $assign for Lanes<N> {
            #[inline(always)]
            fn $assign_method(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}

lanes_op!(Add, add, AddAssign, add_assign, +);
lanes_op!(Sub, sub, SubAssign, sub_assign, -);
lanes_op!(Mul, mul, MulAssign, mul_assign, *);
lanes_op!(Div, div, DivAssign, div_assign, /);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(each!(N, 0.0, |i| -self.0[i]))
    }
}

/// A lane-by-lane operator on masks.
macro_rules! mask_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl<const N: usize> $trait for LaneMask<N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(each!(N, 0, |i| self.0[i] $op o.0[i]))
            }
        }
    };
}

mask_op!(BitAnd, bitand, &);
mask_op!(BitOr, bitor, |);
mask_op!(BitXor, bitxor, ^);

impl<const N: usize> Not for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self(each!(N, 0, |i| !self.0[i]))
    }
}

impl<const N: usize> Lanes<N> {
    /// The mask whose lane `i` is `f(self[i], other[i])`.
    #[inline(always)]
    fn compare(self, other: Self, f: impl Fn(f64, f64) -> bool) -> LaneMask<N> {
        LaneMask(each!(N, 0, |i| full(f(self.0[i], other.0[i]))))
    }

    /// Each lane's raw IEEE-754 representation through `f`.
    #[inline(always)]
    fn map_bits(self, f: impl Fn(usize, u64) -> u64) -> Self {
        Self(each!(N, 0.0, |i| f64::from_bits(f(i, self.0[i].to_bits()))))
    }
}

impl<const N: usize> Real for Lanes<N> {
    type Mask = LaneMask<N>;
    type Index = [usize; N];
    const LANES: usize = N;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self([v; N])
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Self(each!(N, 0.0, |i| f(i)))
    }
    #[inline(always)]
    fn mask_from_fn(mut f: impl FnMut(usize) -> bool) -> LaneMask<N> {
        LaneMask(each!(N, 0, |i| full(f(i))))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> LaneMask<N> {
        self.compare(other, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, other: Self) -> LaneMask<N> {
        self.compare(other, |a, b| a <= b)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> LaneMask<N> {
        self.compare(other, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> LaneMask<N> {
        self.compare(other, |a, b| a >= b)
    }
    #[inline(always)]
    fn select(mask: LaneMask<N>, a: Self, b: Self) -> Self {
        Self(each!(N, 0.0, |i| {
            let m = mask.0[i];
            f64::from_bits((a.0[i].to_bits() & m) | (b.0[i].to_bits() & !m))
        }))
    }
    #[inline(always)]
    fn all(mask: LaneMask<N>) -> bool {
        let mut all = u64::MAX;
        for m in mask.0 {
            all &= m;
        }
        all != 0
    }
    #[inline(always)]
    fn any(mask: LaneMask<N>) -> bool {
        let mut any = 0;
        for m in mask.0 {
            any |= m;
        }
        any != 0
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        Self(each!(N, 0.0, |i| self.0[i].min(other.0[i])))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        Self(each!(N, 0.0, |i| self.0[i].max(other.0[i])))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map_bits(|_, b| b & !(1 << 63))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(each!(N, 0.0, |i| self.0[i].sqrt()))
    }
    #[inline(always)]
    fn flip_sign(self, mask: LaneMask<N>) -> Self {
        self.map_bits(|i, b| b ^ (mask.0[i] & (1 << 63)))
    }
    #[inline(always)]
    fn has_bits(self, bits: u64) -> LaneMask<N> {
        LaneMask(each!(N, 0, |i| full(self.0[i].to_bits() & bits == bits)))
    }
    #[inline(always)]
    fn is_sign_negative(self) -> LaneMask<N> {
        LaneMask(each!(N, 0, |i| full(self.0[i].is_sign_negative())))
    }
    #[inline(always)]
    fn is_finite(self) -> LaneMask<N> {
        LaneMask(each!(N, 0, |i| full(self.0[i].is_finite())))
    }
    #[inline(always)]
    fn trunc_clamp(self, lo: i32, hi: i32) -> Self {
        Self(each!(N, 0.0, |i| self.0[i].trunc_clamp(lo, hi)))
    }
    #[inline(always)]
    fn to_index(self) -> [usize; N] {
        each!(N, 0, |i| self.0[i].to_index())
    }
    #[inline(always)]
    fn gather(table: &[f64], i: [usize; N]) -> Self {
        // The `min` changes no index in range, and lets the compiler drop
        // the per-lane bounds checks for one gather instruction.
        let last = table.len().saturating_sub(1);
        Self(each!(N, 0.0, |k| table[i[k].min(last)]))
    }
    #[inline(always)]
    fn gather2<const C: usize>(table: &[[f64; C]], row: [usize; N], col: [usize; N]) -> Self {
        // One gather from the flattened table; an index out of range still
        // panics, as `table[row][col]` does.
        let flat = table.as_flattened();
        let last = flat.len().saturating_sub(1);
        let mut at = [0; N];
        for i in 0..N {
            assert!(
                row[i] < table.len() && col[i] < C,
                "table index out of range"
            );
            at[i] = (row[i] * C + col[i]).min(last);
        }
        Self(each!(N, 0.0, |i| flat[at[i]]))
    }
}
