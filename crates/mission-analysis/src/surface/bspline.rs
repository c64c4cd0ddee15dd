//! Uniform B-splines on one axis and their difference penalty (the
//! P-splines of Eilers & Marx, 1996).

use nalgebra::DMatrix;

/// The most basis functions a surface axis may have.
pub(super) const MAX_BASIS: usize = 25;

/// `n` B-splines of degree `q = min(3, n - 1)` on equally spaced knots over
/// `[lo, hi]`: `t_k = lo + (k - q) h`, `k = 0..=n + q`,
/// `h = (hi - lo) / (n - q)`, so that the domain `[t_q, t_n]` is `[lo, hi]`
/// and the functions are translates of one another (which is what makes a
/// difference penalty on the coefficients a roughness penalty). On the
/// domain they are non-negative and sum to one. One function (`n = 1`) is
/// the constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Basis1d {
    lo: f64,
    hi: f64,
    n: usize,
    degree: usize,
    h: f64,
}

impl Basis1d {
    /// `n` functions over `[lo, hi]` (one if the range is a point). The
    /// caller checks `1 <= n <= MAX_BASIS` and that the range is finite.
    pub(super) fn new(lo: f64, hi: f64, n: usize) -> Self {
        let n = if hi > lo { n.clamp(1, MAX_BASIS) } else { 1 };
        let degree = 3.min(n - 1);
        #[allow(clippy::cast_precision_loss, reason = "n <= MAX_BASIS")]
        let h = if n > 1 {
            (hi - lo) / (n - degree) as f64
        } else {
            1.0
        };
        Self {
            lo,
            hi,
            n,
            degree,
            h,
        }
    }

    /// Number of functions.
    pub(super) fn len(&self) -> usize {
        self.n
    }

    /// Degree `q` of the splines.
    pub(super) fn degree(&self) -> usize {
        self.degree
    }

    /// Knot `t_k = lo + (k - q) h`.
    #[allow(clippy::cast_precision_loss, reason = "k <= 2 MAX_BASIS")]
    fn knot(&self, k: usize) -> f64 {
        self.lo + (k as f64 - self.degree as f64) * self.h
    }

    /// The `q + 1` functions that do not vanish at `x` (clamped to the
    /// domain): `(first, values)` with `values[r] = B_{first + r}(x)` for
    /// `r <= q` (the rest zero). The Cox-de Boor recursion in the form of
    /// Piegl and Tiller's algorithm A2.2.
    pub(super) fn eval(&self, x: f64) -> (usize, [f64; 4]) {
        let mut out = [0.0; 4];
        if self.n == 1 {
            out[0] = 1.0;
            return (0, out);
        }
        let q = self.degree;
        let intervals = self.n - q;
        let x = x.clamp(self.lo, self.hi);
        let u = ((x - self.lo) / self.h).floor();
        // The knot span [t_s, t_{s+1}] holding x, s = q + j, the last one
        // closed on the right.
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "u is finite, clamped below to 0"
        )]
        let j = (u.max(0.0) as usize).min(intervals - 1);
        let s = q + j;
        let (mut left, mut right) = ([0.0; 4], [0.0; 4]);
        out[0] = 1.0;
        for d in 1..=q {
            left[d] = x - self.knot(s + 1 - d);
            right[d] = self.knot(s + d) - x;
            let mut saved = 0.0;
            for r in 0..d {
                let temp = out[r] / (right[r + 1] + left[d - r]);
                out[r] = saved + right[r + 1] * temp;
                saved = left[d - r] * temp;
            }
            out[d] = saved;
        }
        (j, out)
    }

    /// `D' D` for the difference matrix `D` of order `min(2, n - 1)` (zero
    /// for the constant): `beta' D' D beta` sums the squared second
    /// differences of neighbouring coefficients.
    pub(super) fn penalty(&self) -> DMatrix<f64> {
        let n = self.n;
        let order = 2.min(n - 1);
        let mut p = DMatrix::zeros(n, n);
        if order == 0 {
            return p;
        }
        let stencil: &[f64] = if order == 1 {
            &[-1.0, 1.0]
        } else {
            &[1.0, -2.0, 1.0]
        };
        for row in 0..n - order {
            for (a, ca) in stencil.iter().enumerate() {
                for (b, cb) in stencil.iter().enumerate() {
                    p[(row + a, row + b)] += ca * cb;
                }
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;

    #[test]
    fn b_splines_are_a_partition_of_unity_on_the_domain() {
        for n in 1..=12 {
            let b = Basis1d::new(0.5, 1.0, n);
            for k in 0..=200 {
                let x = 0.5 + 0.5 * f64::from(k) / 200.0;
                let (first, v) = b.eval(x);
                assert!(first + b.degree() < b.len(), "n = {n}, x = {x}");
                assert!(v.iter().all(|&w| w >= -1e-15), "{v:?}");
                assert_relative_eq!(v.iter().sum::<f64>(), 1.0, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn cubic_b_spline_has_its_textbook_values_at_the_knots() {
        // Uniform cubic B-splines at a knot: 1/6, 2/3, 1/6, 0.
        let b = Basis1d::new(0.0, 1.0, 7);
        let (first, v) = b.eval(0.25);
        assert_eq!(first, 1);
        assert_relative_eq!(v[0], 1.0 / 6.0, epsilon = 1e-12);
        assert_relative_eq!(v[1], 2.0 / 3.0, epsilon = 1e-12);
        assert_relative_eq!(v[2], 1.0 / 6.0, epsilon = 1e-12);
        assert_relative_eq!(v[3], 0.0, epsilon = 1e-12);
    }

    #[test]
    fn second_difference_penalty_vanishes_on_straight_lines() {
        let b = Basis1d::new(0.0, 1.0, 8);
        let p = b.penalty();
        let line =
            nalgebra::DVector::from_fn(8, |i, _| 2.0 - 0.5 * f64::from(u8::try_from(i).unwrap()));
        assert_relative_eq!((&p * &line).norm(), 0.0, epsilon = 1e-12);
        let bent = nalgebra::DVector::from_fn(8, |i, _| f64::from(u8::try_from(i * i).unwrap()));
        assert!((bent.transpose() * &p * &bent)[(0, 0)] > 1.0);
    }
}
