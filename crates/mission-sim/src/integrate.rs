//! Allocation-free one-step integrators on fixed-size arrays: classic RK4
//! and Dormand-Prince 5(4) with its error estimate and dense output.
//!
//! The step functions take the right-hand side as a closure
//! `f(t, y, dy)` writing the derivative in place, and return the new state
//! together with a [`Segment`]: a polynomial that interpolates the step
//! (Hairer's quartic `contd5` dense output for Dormand-Prince, a cubic
//! Hermite for RK4) and can be evaluated anywhere inside it. The simulator
//! stores segments to read delayed states and to locate events exactly.
//!
//! Stepping, step-size control and event handling live in the simulator
//! (the crate's `Simulator`); this module only knows single steps.

/// Which integrator a simulation uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classic fourth-order Runge-Kutta with a fixed step `h_s` (s), clipped
    /// to land on every event.
    Rk4 {
        /// Step, s.
        h_s: f64,
    },
    /// Adaptive Dormand-Prince 5(4) (local extrapolation, FSAL) with the
    /// error norm `sqrt(mean((err_i / (atol + rtol max(|y0_i|, |y1_i|)))^2))`
    /// over the aircraft and controller states.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step, s.
        h_max_s: f64,
    },
}

/// The default Dormand-Prince `rtol = atol` (see [`Method::default`]).
pub const DEFAULT_TOL: f64 = 3e-9;

impl Default for Method {
    /// Dormand-Prince with `rtol = atol =` [`DEFAULT_TOL`] (3e-9) and
    /// `h_max_s = 0.5`: the loosest tolerance at which the accuracy audit
    /// of the paper's configuration passes at every tolerance tried at and
    /// below it (`sweep-audit audit`, 1,000 `paper-s1` samples against a
    /// tenfold tighter tolerance, seeds 0 and 1: no outcome changes, the
    /// worst completion moves 0.36 ms; at 4e-9 one outcome flips, a run
    /// that reaches the alpha limit at 89.8 s when converged;
    /// `docs/performance.md` has the table).
    fn default() -> Self {
        Self::Dopri5 {
            rtol: DEFAULT_TOL,
            atol: DEFAULT_TOL,
            h_max_s: 0.5,
        }
    }
}

/// The dense output of one step on `[t0_s, t0_s + h_s]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment<const N: usize> {
    /// Start of the step, s.
    pub t0_s: f64,
    /// Length of the step, s.
    pub h_s: f64,
    /// Coefficients: `y(t0 + theta h) = r0 + theta (r1 + (1 - theta) (r2 +
    /// theta (r3 + (1 - theta) r4)))`.
    pub r: [[f64; N]; 5],
}

impl<const N: usize> Segment<N> {
    /// A constant segment (`y = y0`) of length `h_s` from `t0_s`.
    #[must_use]
    pub fn constant(t0_s: f64, h_s: f64, y0: &[f64; N]) -> Self {
        let mut r = [[0.0; N]; 5];
        r[0] = *y0;
        Self { t0_s, h_s, r }
    }

    /// End of the step, s.
    #[must_use]
    pub fn t1_s(&self) -> f64 {
        self.t0_s + self.h_s
    }

    /// Component `i` at time `t_s` (extrapolates outside the step).
    #[inline]
    #[must_use]
    pub fn component(&self, i: usize, t_s: f64) -> f64 {
        let th = if self.h_s > 0.0 {
            (t_s - self.t0_s) / self.h_s
        } else {
            0.0
        };
        let th1 = 1.0 - th;
        let r = &self.r;
        r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])))
    }

    /// The components `range` at time `t_s` into `out`.
    #[inline(always)]
    pub fn eval_into(&self, t_s: f64, out: &mut [f64], first: usize) {
        let th = if self.h_s > 0.0 {
            (t_s - self.t0_s) / self.h_s
        } else {
            0.0
        };
        let th1 = 1.0 - th;
        let r = &self.r;
        for (k, o) in out.iter_mut().enumerate() {
            let i = first + k;
            *o = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
    }
}

/// The result of one step.
#[derive(Debug, Clone, Copy)]
pub struct Step<const N: usize> {
    /// The state at the end of the step.
    pub y1: [f64; N],
    /// The derivative at the end of the step (FSAL for Dormand-Prince).
    pub f1: [f64; N],
    /// The error norm (Dormand-Prince; 0 for RK4).
    pub err: f64,
    /// The dense output of the step.
    pub segment: Segment<N>,
}

#[inline(always)]
fn axpy<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (i, o) in out.iter_mut().enumerate() {
        let mut s = 0.0;
        for (c, k) in terms {
            s += c * k[i];
        }
        *o += h * s;
    }
    out
}

/// One classic RK4 step of length `h` from `(t, y)` with `f0 = f(t, y)`.
/// The dense output is the cubic Hermite interpolant of the end values and
/// derivatives.
pub fn rk4_step<const N: usize, F>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h: f64,
) -> Step<N>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    Stages::rk4(t, y, f0, h).run(f)
}

/// The cubic Hermite segment through `(y0, f0)` and `(y1, f1)`, written in
/// the [`Segment`] form (`r4 = 0`).
#[must_use]
pub fn hermite<const N: usize>(
    t0: f64,
    h: f64,
    y0: &[f64; N],
    f0: &[f64; N],
    y1: &[f64; N],
    f1: &[f64; N],
) -> Segment<N> {
    let mut r = [[0.0; N]; 5];
    for i in 0..N {
        let d = y1[i] - y0[i];
        r[0][i] = y0[i];
        r[1][i] = d;
        r[2][i] = h * f0[i] - d;
        r[3][i] = d - h * f1[i] - r[2][i];
    }
    Segment {
        t0_s: t0,
        h_s: h,
        r,
    }
}

// Dormand-Prince 5(4) coefficients (Hairer, Norsett & Wanner, DOPRI5).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The error norm of a Dormand-Prince step: `sqrt(mean((err_i / (atol +
/// rtol max(|y0_i|, |y1_i|)))^2))` over the components `0..components`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorNorm {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// How many leading components the norm covers.
    pub components: usize,
}

/// One Dormand-Prince 5(4) step of length `h` from `(t, y)` with
/// `f0 = f(t, y)`, its error measured by `norm`.
pub fn dopri5_step<const N: usize, F>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h: f64,
    norm: &ErrorNorm,
) -> Step<N>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    Stages::dopri5(t, y, f0, h, *norm).run(f)
}

/// Which method a [`Stages`] takes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum StageMethod {
    Rk4,
    Dopri5(ErrorNorm),
}

/// One step taken one right-hand-side evaluation at a time, so that the
/// stages of several steps (one per run of a batch) can be evaluated
/// together: [`Stages::point`] says where the next stage evaluates,
/// [`Stages::take`] takes its derivative, and once [`Stages::point`] is
/// `None`, [`Stages::finish`] gives the step. [`rk4_step`] and
/// [`dopri5_step`] are this loop with a closure, so a step taken either way
/// has the same bits.
///
/// ```
/// use mission_sim::integrate::{ErrorNorm, Stages, dopri5_step};
///
/// // y' = -y from y = 1, one step of 0.1.
/// let f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -y[0];
/// let norm = ErrorNorm { rtol: 1e-6, atol: 1e-6, components: 1 };
/// let mut stages = Stages::dopri5(0.0, &[1.0], &[-1.0], 0.1, norm);
/// let mut dy = [0.0];
/// while let Some((t, y)) = stages.point() {
///     f(t, &y, &mut dy);
///     stages.take(&dy);
/// }
/// let step = stages.finish();
/// assert!((step.y1[0] - (-0.1f64).exp()).abs() < 1e-9);
/// let alone = dopri5_step(&mut { f }, 0.0, &[1.0], &[-1.0], 0.1, &norm);
/// assert_eq!(step.y1[0].to_bits(), alone.y1[0].to_bits());
/// ```
#[derive(Debug, Clone)]
pub struct Stages<const N: usize> {
    method: StageMethod,
    t: f64,
    h: f64,
    y: [f64; N],
    /// The stage derivatives: `k[0] = f0`, then one per evaluation taken.
    k: [[f64; N]; 7],
    /// The state at the end of the step, once its stage point is given.
    y1: [f64; N],
    /// Evaluations taken so far.
    taken: usize,
}

impl<const N: usize> Stages<N> {
    /// A classic RK4 step of length `h` from `(t, y)` with `f0 = f(t, y)`
    /// (four evaluations: three stages and the end's derivative).
    #[must_use]
    pub fn rk4(t: f64, y: &[f64; N], f0: &[f64; N], h: f64) -> Self {
        Self::new(StageMethod::Rk4, t, y, f0, h)
    }

    /// A Dormand-Prince 5(4) step of length `h` from `(t, y)` with
    /// `f0 = f(t, y)`, its error measured by `norm` (six evaluations, the
    /// last at the step's end: FSAL).
    #[must_use]
    pub fn dopri5(t: f64, y: &[f64; N], f0: &[f64; N], h: f64, norm: ErrorNorm) -> Self {
        Self::new(StageMethod::Dopri5(norm), t, y, f0, h)
    }

    fn new(method: StageMethod, t: f64, y: &[f64; N], f0: &[f64; N], h: f64) -> Self {
        let mut k = [[0.0; N]; 7];
        k[0] = *f0;
        Self {
            method,
            t,
            h,
            y: *y,
            k,
            y1: *y,
            taken: 0,
        }
    }

    /// A new step of the same method (and error norm) from `(t, y)` with
    /// `f0 = f(t, y)`, written in place of this one: the same as a new
    /// [`Stages`], without building one and copying it (about a kilobyte
    /// at the simulator's size). The last step's stage derivatives are left
    /// behind; every stage overwrites its own before a point or the step's
    /// end reads it.
    #[inline(always)]
    pub fn restart(&mut self, t: f64, y: &[f64; N], f0: &[f64; N], h: f64) {
        self.t = t;
        self.h = h;
        self.y = *y;
        self.k[0] = *f0;
        self.y1 = *y;
        self.taken = 0;
    }

    /// The time (s) and state of the next stage's evaluation, or `None`
    /// when every stage has been taken. Always inlined (as are
    /// [`Stages::take`] and [`Stages::finish`]), so that a caller compiled
    /// for a wider instruction set (the simulator's batch of runs) takes
    /// the stage arithmetic in its vector registers.
    #[inline(always)]
    pub fn point(&mut self) -> Option<(f64, [f64; N])> {
        let (t, h, y, k) = (self.t, self.h, &self.y, &self.k);
        let next = match (self.method, self.taken) {
            (StageMethod::Rk4, 0) => (t + 0.5 * h, axpy(y, h, &[(0.5, &k[0])])),
            (StageMethod::Rk4, 1) => (t + 0.5 * h, axpy(y, h, &[(0.5, &k[1])])),
            (StageMethod::Rk4, 2) => (t + h, axpy(y, h, &[(1.0, &k[2])])),
            (StageMethod::Rk4, 3) => {
                let terms = [
                    (1.0 / 6.0, &k[0]),
                    (1.0 / 3.0, &k[1]),
                    (1.0 / 3.0, &k[2]),
                    (1.0 / 6.0, &k[3]),
                ];
                self.y1 = axpy(y, h, &terms);
                (t + h, self.y1)
            }
            (StageMethod::Dopri5(_), 0) => (t + C2 * h, axpy(y, h, &[(A21, &k[0])])),
            (StageMethod::Dopri5(_), 1) => (t + C3 * h, axpy(y, h, &[(A31, &k[0]), (A32, &k[1])])),
            (StageMethod::Dopri5(_), 2) => {
                let terms = [(A41, &k[0]), (A42, &k[1]), (A43, &k[2])];
                (t + C4 * h, axpy(y, h, &terms))
            }
            (StageMethod::Dopri5(_), 3) => {
                let terms = [(A51, &k[0]), (A52, &k[1]), (A53, &k[2]), (A54, &k[3])];
                (t + C5 * h, axpy(y, h, &terms))
            }
            (StageMethod::Dopri5(_), 4) => {
                let terms = [
                    (A61, &k[0]),
                    (A62, &k[1]),
                    (A63, &k[2]),
                    (A64, &k[3]),
                    (A65, &k[4]),
                ];
                (t + h, axpy(y, h, &terms))
            }
            (StageMethod::Dopri5(_), 5) => {
                let terms = [
                    (A71, &k[0]),
                    (A73, &k[2]),
                    (A74, &k[3]),
                    (A75, &k[4]),
                    (A76, &k[5]),
                ];
                self.y1 = axpy(y, h, &terms);
                (t + h, self.y1)
            }
            _ => return None,
        };
        Some(next)
    }

    /// Takes the derivative `dy` at the point [`Stages::point`] gave last.
    #[inline(always)]
    pub fn take(&mut self, dy: &[f64; N]) {
        self.taken += 1;
        self.k[self.taken] = *dy;
    }

    /// The step, once every stage has been taken.
    ///
    /// # Panics
    /// If a stage is still to be taken ([`Stages::point`] is not `None`).
    #[must_use]
    #[inline(always)]
    pub fn finish(&self) -> Step<N> {
        let (t, h, y, y1, k) = (self.t, self.h, &self.y, &self.y1, &self.k);
        match self.method {
            StageMethod::Rk4 => {
                assert_eq!(self.taken, 4, "an RK4 step takes four evaluations");
                Step {
                    y1: *y1,
                    f1: k[4],
                    err: 0.0,
                    segment: hermite(t, h, y, &k[0], y1, &k[4]),
                }
            }
            StageMethod::Dopri5(norm) => {
                assert_eq!(self.taken, 6, "a Dormand-Prince step takes six evaluations");
                dopri5_end(t, h, y, y1, k, &norm)
            }
        }
    }

    /// Takes every stage with `f` and finishes the step.
    fn run<F>(mut self, f: &mut F) -> Step<N>
    where
        F: FnMut(f64, &[f64; N], &mut [f64; N]),
    {
        let mut dy = [0.0; N];
        while let Some((tt, yy)) = self.point() {
            f(tt, &yy, &mut dy);
            self.take(&dy);
        }
        self.finish()
    }
}

/// The error norm and dense output of a Dormand-Prince step from `(t, y)`
/// to `y1` over `h` with the stage derivatives `k`.
#[inline(always)]
fn dopri5_end<const N: usize>(
    t: f64,
    h: f64,
    y: &[f64; N],
    y1: &[f64; N],
    k: &[[f64; N]; 7],
    norm: &ErrorNorm,
) -> Step<N> {
    let [k1, _, k3, k4, k5, k6, k7] = k;
    let ErrorNorm {
        rtol,
        atol,
        components,
    } = *norm;
    let mut sum = 0.0;
    let n = components.min(N);
    for i in 0..n {
        let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        let sc = atol + rtol * y[i].abs().max(y1[i].abs());
        sum += (e / sc) * (e / sc);
    }
    #[allow(clippy::cast_precision_loss, reason = "n <= N, a small array length")]
    let err = if n == 0 { 0.0 } else { (sum / n as f64).sqrt() };
    let mut r = [[0.0; N]; 5];
    for i in 0..N {
        let d = y1[i] - y[i];
        let bspl = h * k1[i] - d;
        r[0][i] = y[i];
        r[1][i] = d;
        r[2][i] = bspl;
        r[3][i] = d - h * k7[i] - bspl;
        r[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
    }
    Step {
        y1: *y1,
        f1: *k7,
        err: if err.is_nan() { f64::INFINITY } else { err },
        segment: Segment { t0_s: t, h_s: h, r },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = [y1, -y0]: a rotation, y = (sin t, cos t).
    fn osc(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }

    #[test]
    fn rk4_is_fourth_order() {
        let run = |h: f64, n: usize| {
            let mut y = [0.0, 1.0];
            let mut t = 0.0;
            let mut f = osc;
            for _ in 0..n {
                let mut f0 = [0.0; 2];
                osc(t, &y, &mut f0);
                y = rk4_step(&mut f, t, &y, &f0, h).y1;
                t += h;
            }
            (y[0] - 1f64.sin()).abs()
        };
        let e1 = run(0.1, 10);
        let e2 = run(0.05, 20);
        let ratio = e1 / e2;
        assert!((12.0..20.0).contains(&ratio), "ratio {ratio}");
    }

    #[test]
    fn dopri5_dense_output_is_accurate_inside_the_step() {
        let y = [0.0, 1.0];
        let mut f0 = [0.0; 2];
        osc(0.0, &y, &mut f0);
        let mut f = osc;
        let norm = ErrorNorm {
            rtol: 1e-6,
            atol: 1e-6,
            components: 2,
        };
        let s = dopri5_step(&mut f, 0.0, &y, &f0, 0.2, &norm);
        assert!((s.y1[0] - 0.2f64.sin()).abs() < 1e-8);
        for k in 0..=10 {
            let t = 0.02 * f64::from(k);
            assert!((s.segment.component(0, t) - t.sin()).abs() < 1e-7, "t {t}");
            assert!((s.segment.component(1, t) - t.cos()).abs() < 1e-7, "t {t}");
        }
        assert!(s.err > 0.0 && s.err < 1.0);
    }

    #[test]
    fn hermite_matches_end_values_and_cubics() {
        // y = t^3 is represented exactly by a cubic Hermite.
        let y0 = [1.0];
        let f0 = [3.0];
        let y1 = [8.0];
        let f1 = [12.0];
        let s = hermite(1.0, 1.0, &y0, &f0, &y1, &f1);
        for k in 0..=4 {
            let t = 1.0 + 0.25 * f64::from(k);
            assert!((s.component(0, t) - t * t * t).abs() < 1e-12);
        }
    }
}
