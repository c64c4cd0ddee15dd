//! Stability margins of a state-feedback loop broken at the plant input,
//! and its delay margin: how much pure time delay the loop tolerates.
//!
//! A linear plant `x' = A x + B u` under state feedback `u = -K x` has the
//! loop transfer, broken at the plant input,
//!
//! `L(s) = K (sI - A)^{-1} B` (an `m x m` matrix for `m` inputs).
//!
//! With the same pure delay `tau` on every input, `u(t) = -K x(t - tau)`,
//! the closed loop `x' = A x - B K x(t - tau)` gains a root on the imaginary
//! axis `s = j omega` exactly when `-e^{j omega tau}` is an eigenvalue of
//! `L(j omega)`: an eigenvalue locus crosses the unit circle at the *gain
//! crossover* `omega_c` with phase `arg(lambda)`, and the delay that rotates
//! that crossing onto `-1` is
//!
//! `tau_c = (pi + arg lambda(j omega_c)) / omega_c`, the *phase margin*
//! `pi + arg lambda` (rad) over the crossover frequency.
//!
//! The *delay margin* is the smallest `tau_c` over all crossings (the
//! nominal closed loop being stable); the *gain margin* is `1 / |lambda|`
//! where a locus crosses the negative real axis inside the unit circle (a
//! common gain on every input that makes the loop marginally stable); none
//! means an infinite gain margin. For one input these are the classical
//! SISO margins; for several inputs delayed together they are those of the
//! characteristic loci (a common delay and a common gain).
//!
//! [`FeedbackLoop::margins`] finds the crossings on a logarithmic frequency
//! grid and refines each by bisection; [`FeedbackLoop::broken_at`] breaks
//! one input with the others closed; [`simulate_delayed`] integrates the
//! delayed closed loop, to check a margin in the time domain.
//!
//! ```
//! use f16_control::margins::{FeedbackLoop, MarginSettings};
//! use faer::mat;
//!
//! // L(s) = k / s: crossover at k, phase margin 90 deg, delay margin
//! // pi / (2 k).
//! let k = 4.0;
//! let lp = FeedbackLoop::new(mat![[0.0]], mat![[1.0]], mat![[k]])?;
//! let m = lp.margins(&MarginSettings::default())?;
//! let tau = m.delay_margin_s.unwrap();
//! assert!((tau - std::f64::consts::PI / (2.0 * k)).abs() < 1e-9);
//! assert!((m.crossover_rad_s.unwrap() - k).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::f64::consts::PI;

mod inner;
mod simulate;

use faer::Mat;
use num_complex::Complex64;

pub use inner::{InnerLoopMargins, inner_loop_margins, inner_loops};
pub use simulate::simulate_delayed;

/// Why a margin analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MarginError {
    /// The matrices do not fit together (`A` n x n, `B` n x m, `K` m x n).
    #[error("`{matrix}` is {rows}x{cols}, expected {expected}")]
    Shape {
        /// The matrix at fault.
        matrix: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// The expected shape.
        expected: String,
    },
    /// A matrix entry is not finite.
    #[error("`{matrix}` has a non-finite entry")]
    NonFinite {
        /// The matrix at fault.
        matrix: &'static str,
    },
    /// More inputs than the eigenvalue loci support.
    #[error("{inputs} inputs: the loci are computed for 1 or 2 inputs delayed together")]
    TooManyInputs {
        /// The number of inputs.
        inputs: usize,
    },
    /// The nominal closed loop `A - B K` is not stable: no margin exists.
    #[error("the closed loop without delay is unstable (eigenvalue real part {real_part})")]
    Unstable {
        /// The largest real part of an eigenvalue of `A - B K` found.
        real_part: f64,
    },
    /// `sI - A` is singular at a frequency of the grid.
    #[error("sI - A is singular at omega = {omega_rad_s} rad/s")]
    Singular {
        /// The frequency, rad/s.
        omega_rad_s: f64,
    },
    /// A setting is out of range.
    #[error("`{field}` must be {allowed}, got {}", f16_dynamics::Compact(*.value))]
    Setting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
}

/// The frequency grid of a margin analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginSettings {
    /// Lowest frequency, rad/s. By default, this is `1e-4`.
    pub omega_min_rad_s: f64,
    /// Highest frequency, rad/s. By default, this is `1e4`.
    pub omega_max_rad_s: f64,
    /// Grid points per decade. By default, this is `400`.
    pub points_per_decade: usize,
}

impl Default for MarginSettings {
    fn default() -> Self {
        Self {
            omega_min_rad_s: 1e-4,
            omega_max_rad_s: 1e4,
            points_per_decade: 400,
        }
    }
}

impl MarginSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`MarginError::Setting`] naming the field.
    pub fn validate(&self) -> Result<(), MarginError> {
        let bad = |field, value, allowed| {
            Err(MarginError::Setting {
                field,
                value,
                allowed,
            })
        };
        if !(self.omega_min_rad_s.is_finite() && self.omega_min_rad_s > 0.0) {
            return bad("omega_min_rad_s", self.omega_min_rad_s, "finite and > 0");
        }
        if !(self.omega_max_rad_s.is_finite() && self.omega_max_rad_s > self.omega_min_rad_s) {
            return bad(
                "omega_max_rad_s",
                self.omega_max_rad_s,
                "finite and > omega_min_rad_s",
            );
        }
        if !(4..=100_000).contains(&self.points_per_decade) {
            #[allow(clippy::cast_precision_loss, reason = "a setting shown in an error")]
            return bad(
                "points_per_decade",
                self.points_per_decade as f64,
                "in 4..=100000",
            );
        }
        Ok(())
    }
}

/// One crossing of the unit circle by an eigenvalue locus of `L(j omega)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// The gain-crossover frequency, rad/s.
    pub omega_rad_s: f64,
    /// The phase margin there, deg: `180 + arg lambda`, in `(0, 360)`.
    pub phase_margin_deg: f64,
    /// The delay that brings this crossing onto `-1`, s.
    pub delay_s: f64,
}

/// The margins of a loop (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Margins {
    /// The smallest delay (s) on every input at which the closed loop
    /// becomes unstable (`None`: no gain crossover, any delay is tolerated).
    pub delay_margin_s: Option<f64>,
    /// The gain-crossover frequency (rad/s) of the crossing that sets the
    /// delay margin.
    pub crossover_rad_s: Option<f64>,
    /// The smallest phase margin over the crossings, deg.
    pub phase_margin_deg: Option<f64>,
    /// The gain margin, dB: the smallest `-20 log10 |lambda|` where a locus
    /// crosses the negative real axis inside the unit circle (`None`:
    /// infinite).
    pub gain_margin_db: Option<f64>,
    /// Every crossing found, in frequency order.
    pub crossings: Vec<Crossing>,
}

impl Margins {
    /// The margins of loops that are independent of each other (a
    /// block-diagonal loop, e.g. the decoupled longitudinal and lateral
    /// loops delayed together): the loci are the union of the blocks', so
    /// each margin is the smallest of the blocks'.
    #[must_use]
    pub fn combined(parts: &[&Self]) -> Self {
        let mut crossings: Vec<Crossing> = parts
            .iter()
            .flat_map(|m| m.crossings.iter().copied())
            .collect();
        crossings.sort_by(|a, b| a.omega_rad_s.total_cmp(&b.omega_rad_s));
        summarize(crossings, parts.iter().filter_map(|m| m.gain_margin_db))
    }
}

/// The margins of `crossings` and the gain margins of the phase crossovers.
fn summarize(crossings: Vec<Crossing>, gain_margins_db: impl Iterator<Item = f64>) -> Margins {
    let critical = crossings
        .iter()
        .min_by(|a, b| a.delay_s.total_cmp(&b.delay_s))
        .copied();
    Margins {
        delay_margin_s: critical.map(|c| c.delay_s),
        crossover_rad_s: critical.map(|c| c.omega_rad_s),
        phase_margin_deg: crossings
            .iter()
            .map(|c| c.phase_margin_deg)
            .min_by(f64::total_cmp),
        gain_margin_db: gain_margins_db.min_by(f64::total_cmp),
        crossings,
    }
}

/// A plant `x' = A x + B u` under state feedback `u = -K x`.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackLoop {
    a: Mat<f64>,
    b: Mat<f64>,
    k: Mat<f64>,
}

fn check(matrix: &'static str, m: &Mat<f64>, rows: usize, cols: usize) -> Result<(), MarginError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(MarginError::Shape {
            matrix,
            rows: m.nrows(),
            cols: m.ncols(),
            expected: format!("{rows}x{cols}"),
        });
    }
    let finite = (0..rows).all(|i| (0..cols).all(|j| m[(i, j)].is_finite()));
    if finite {
        Ok(())
    } else {
        Err(MarginError::NonFinite { matrix })
    }
}

impl FeedbackLoop {
    /// The loop of `A` (n x n), `B` (n x m) and `K` (m x n).
    ///
    /// # Errors
    /// [`MarginError::Shape`] or [`MarginError::NonFinite`] naming the
    /// matrix.
    pub fn new(a: Mat<f64>, b: Mat<f64>, k: Mat<f64>) -> Result<Self, MarginError> {
        let n = a.nrows();
        check("A", &a, n, n)?;
        let m = b.ncols();
        check("B", &b, n, m)?;
        check("K", &k, m, n)?;
        Ok(Self { a, b, k })
    }

    /// Number of states.
    #[must_use]
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs.
    #[must_use]
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    /// The loop broken at input `channel` alone, the other inputs closed:
    /// `A' = A - B_o K_o`, `B' = B_channel`, `K' = K_channel`.
    ///
    /// # Errors
    /// [`MarginError::Setting`] for a channel out of range.
    pub fn broken_at(&self, channel: usize) -> Result<Self, MarginError> {
        let (n, m) = (self.states(), self.inputs());
        if channel >= m {
            #[allow(
                clippy::cast_precision_loss,
                reason = "a small index shown in an error"
            )]
            return Err(MarginError::Setting {
                field: "channel",
                value: channel as f64,
                allowed: "below the number of inputs",
            });
        }
        let a = Mat::from_fn(n, n, |i, j| {
            let closed: f64 = (0..m)
                .filter(|&c| c != channel)
                .map(|c| self.b[(i, c)] * self.k[(c, j)])
                .sum();
            self.a[(i, j)] - closed
        });
        let b = Mat::from_fn(n, 1, |i, _| self.b[(i, channel)]);
        let k = Mat::from_fn(1, n, |_, j| self.k[(channel, j)]);
        Ok(Self { a, b, k })
    }

    /// The closed loop without delay, `A - B K`.
    #[must_use]
    pub fn closed(&self) -> Mat<f64> {
        let (n, m) = (self.states(), self.inputs());
        Mat::from_fn(n, n, |i, j| {
            self.a[(i, j)] - (0..m).map(|c| self.b[(i, c)] * self.k[(c, j)]).sum::<f64>()
        })
    }

    /// `L(j omega) = K (j omega I - A)^{-1} B`, row-major `m x m`.
    ///
    /// # Errors
    /// [`MarginError::Singular`] if `j omega` is an eigenvalue of `A`.
    pub fn transfer(&self, omega_rad_s: f64) -> Result<Vec<Complex64>, MarginError> {
        let (n, m) = (self.states(), self.inputs());
        // X solves (j omega I - A) X = B, by Gaussian elimination with
        // partial pivoting on the augmented matrix [M | B].
        let w = n + m;
        let mut g: Vec<Complex64> = (0..n)
            .flat_map(|i| {
                (0..w).map(move |j| {
                    if j < n {
                        let d = if i == j {
                            Complex64::new(0.0, omega_rad_s)
                        } else {
                            Complex64::new(0.0, 0.0)
                        };
                        d - self.a[(i, j)]
                    } else {
                        Complex64::new(self.b[(i, j - n)], 0.0)
                    }
                })
            })
            .collect();
        let singular = MarginError::Singular { omega_rad_s };
        for col in 0..n {
            let pivot = (col..n)
                .max_by(|&r, &s| g[r * w + col].norm().total_cmp(&g[s * w + col].norm()))
                .ok_or_else(|| singular.clone())?;
            if g[pivot * w + col].norm() < 1e-300 {
                return Err(singular);
            }
            if pivot != col {
                for j in 0..w {
                    g.swap(col * w + j, pivot * w + j);
                }
            }
            let p = g[col * w + col];
            for r in 0..n {
                if r != col {
                    let f = g[r * w + col] / p;
                    for j in col..w {
                        let v = g[col * w + j];
                        g[r * w + j] -= f * v;
                    }
                }
            }
        }
        // X[i][c] = g[i][n + c] / g[i][i]; L = K X.
        Ok((0..m)
            .flat_map(|r| {
                let g = &g;
                (0..m).map(move |c| {
                    (0..n)
                        .map(|i| self.k[(r, i)] * (g[i * w + n + c] / g[i * w + i]))
                        .sum()
                })
            })
            .collect())
    }

    /// The eigenvalues of `L(j omega)` (1 or 2 inputs).
    ///
    /// # Errors
    /// As [`Self::transfer`]; [`MarginError::TooManyInputs`] beyond 2.
    pub fn loci(&self, omega_rad_s: f64) -> Result<Vec<Complex64>, MarginError> {
        let l = self.transfer(omega_rad_s)?;
        match self.inputs() {
            1 => Ok(vec![l[0]]),
            2 => {
                let tr = l[0] + l[3];
                let det = l[0] * l[3] - l[1] * l[2];
                let root = (tr * tr - 4.0 * det).sqrt();
                Ok(vec![0.5 * (tr + root), 0.5 * (tr - root)])
            }
            inputs => Err(MarginError::TooManyInputs { inputs }),
        }
    }

    /// The eigenvalue loci of `L(j omega)` at the frequencies `omegas`
    /// (rad/s, increasing), each locus continued from one frequency to the
    /// next: `loci[k][i]` is locus `i` at `omegas[k]`.
    ///
    /// # Errors
    /// As [`Self::loci`].
    pub fn loci_over(&self, omegas: &[f64]) -> Result<Vec<Vec<Complex64>>, MarginError> {
        let mut loci: Vec<Vec<Complex64>> = Vec::with_capacity(omegas.len());
        for &w in omegas {
            let mut now = self.loci(w)?;
            if let Some(prev) = loci.last() {
                match_order(prev, &mut now);
            }
            loci.push(now);
        }
        Ok(loci)
    }

    /// The margins of the loop with every input delayed together (see the
    /// module docs).
    ///
    /// # Errors
    /// [`MarginError::Unstable`] if `A - B K` is not stable; the errors of
    /// [`Self::loci`] and [`MarginSettings::validate`].
    pub fn margins(&self, settings: &MarginSettings) -> Result<Margins, MarginError> {
        settings.validate()?;
        if self.inputs() > 2 {
            return Err(MarginError::TooManyInputs {
                inputs: self.inputs(),
            });
        }
        let real_part = spectral_abscissa(&self.closed());
        if real_part >= 0.0 {
            return Err(MarginError::Unstable { real_part });
        }
        let grid = log_grid(settings);
        let loci = self.loci_over(&grid)?;
        let mut crossings = Vec::new();
        let mut gain_margins = Vec::new();
        for (w, pair) in grid.windows(2).zip(loci.windows(2)) {
            for (&l0, &l1) in pair[0].iter().zip(&pair[1]) {
                self.crossings_between((w[0], w[1]), (l0, l1), &mut crossings, &mut gain_margins)?;
            }
        }
        crossings.sort_by(|a, b| a.omega_rad_s.total_cmp(&b.omega_rad_s));
        Ok(summarize(crossings, gain_margins.into_iter()))
    }

    /// The unit-circle crossing and the phase crossover (inside the unit
    /// circle) of one locus between two grid frequencies, if any, refined.
    fn crossings_between(
        &self,
        (w0, w1): (f64, f64),
        (l0, l1): (Complex64, Complex64),
        crossings: &mut Vec<Crossing>,
        gain_margins: &mut Vec<f64>,
    ) -> Result<(), MarginError> {
        // A sign change, a value exactly 0 counting as positive (so a
        // crossing on a grid point is found once).
        if (l0.norm() >= 1.0) != (l1.norm() >= 1.0) {
            let w = self.refine((w0, w1), l0, |l| l.norm() - 1.0)?;
            let l = self.nearest(w, l0)?;
            let phase = PI + l.arg();
            crossings.push(Crossing {
                omega_rad_s: w,
                phase_margin_deg: phase.to_degrees(),
                delay_s: phase / w,
            });
        }
        if (l0.im >= 0.0) != (l1.im >= 0.0) && l0.re < 0.0 && l1.re < 0.0 {
            let w = self.refine((w0, w1), l0, |l| l.im)?;
            let l = self.nearest(w, l0)?;
            if l.norm() < 1.0 {
                gain_margins.push(-20.0 * l.norm().log10());
            }
        }
        Ok(())
    }

    /// The eigenvalue of `L(j omega)` nearest `near`.
    fn nearest(&self, omega: f64, near: Complex64) -> Result<Complex64, MarginError> {
        let loci = self.loci(omega)?;
        Ok(loci
            .into_iter()
            .min_by(|a, b| (a - near).norm().total_cmp(&(b - near).norm()))
            .unwrap_or(near))
    }

    /// Bisection in `log omega` on `[w0, w1]` for the sign change of `f`
    /// along the locus that starts at `l0`.
    fn refine(
        &self,
        (w0, w1): (f64, f64),
        l0: Complex64,
        f: impl Fn(Complex64) -> f64,
    ) -> Result<f64, MarginError> {
        let (mut a, mut b) = (w0.ln(), w1.ln());
        let (mut la, mut fa) = (l0, f(l0));
        for _ in 0..80 {
            let m = 0.5 * (a + b);
            let lm = self.nearest(m.exp(), la)?;
            let fm = f(lm);
            if fa * fm <= 0.0 {
                b = m;
            } else {
                a = m;
                la = lm;
                fa = fm;
            }
        }
        Ok((0.5 * (a + b)).exp())
    }
}

/// Reorders `now` (two eigenvalues at most) to continue the loci `prev`.
fn match_order(prev: &[Complex64], now: &mut [Complex64]) {
    if let ([p0, p1], [n0, n1]) = (prev, &*now) {
        let straight = (n0 - p0).norm() + (n1 - p1).norm();
        let crossed = (n1 - p0).norm() + (n0 - p1).norm();
        if crossed < straight {
            now.swap(0, 1);
        }
    }
}

/// The logarithmic frequency grid of `settings`.
fn log_grid(settings: &MarginSettings) -> Vec<f64> {
    let (lo, hi) = (
        settings.omega_min_rad_s.log10(),
        settings.omega_max_rad_s.log10(),
    );
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "a few thousand grid points"
    )]
    let n = ((hi - lo) * settings.points_per_decade as f64)
        .ceil()
        .max(1.0) as usize;
    #[allow(clippy::cast_precision_loss, reason = "a few thousand grid points")]
    (0..=n)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / n as f64))
        .collect()
}

/// The largest real part of the eigenvalues of a real matrix, from its
/// complex Schur form.
fn spectral_abscissa(m: &Mat<f64>) -> f64 {
    match m.eigenvalues() {
        Ok(ev) => ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max),
        Err(_) => f64::INFINITY,
    }
}

#[cfg(test)]
mod tests;
