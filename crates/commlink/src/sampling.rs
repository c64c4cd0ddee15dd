//! Variate samplers written out (rand 0.10 itself has only uniform draws).
//!
//! They are part of the reproducibility contract: the mapping from uniform
//! draws to durations is fixed here, not by a dependency's release.

use rand::RngExt;

use crate::seed::SampleRng;

/// A uniform draw in `(0, 1]` (never zero, so its logarithm is finite).
#[inline]
pub(crate) fn open_unit(rng: &mut SampleRng) -> f64 {
    1.0 - rng.random::<f64>()
}

/// A unit-mean exponential draw, `-ln U` with `U ~ Uniform(0, 1]`.
#[inline]
pub(crate) fn unit_exponential(rng: &mut SampleRng) -> f64 {
    -open_unit(rng).ln()
}

/// An `Exp(rate_per_s)` duration (s) by inversion; infinite when the rate is
/// zero (the state is absorbing).
#[inline]
pub(crate) fn exponential(rng: &mut SampleRng, rate_per_s: f64) -> f64 {
    if rate_per_s > 0.0 {
        unit_exponential(rng) / rate_per_s
    } else {
        f64::INFINITY
    }
}

/// A standard normal draw by Box-Muller (cosine branch; one pair of uniform
/// draws per value).
#[inline]
pub(crate) fn standard_normal(rng: &mut SampleRng) -> f64 {
    let radius = (-2.0 * open_unit(rng).ln()).sqrt();
    let angle = std::f64::consts::TAU * rng.random::<f64>();
    radius * angle.cos()
}

/// A `Gamma(shape, 1)` draw for `shape >= 1` by Marsaglia and Tsang (2000).
/// The acceptance rate is above 95 %; after 1000 rejections (probability
/// below `1e-1000`) it returns the mode-like value `d` rather than loop.
pub(crate) fn gamma_at_least_one(rng: &mut SampleRng, shape: f64) -> f64 {
    let d = shape - 1.0 / 3.0;
    let c = 1.0 / (9.0 * d).sqrt();
    for _ in 0..1000 {
        let x = standard_normal(rng);
        let v = 1.0 + c * x;
        if v <= 0.0 {
            continue;
        }
        let v = v * v * v;
        let u = open_unit(rng);
        if u.ln() < 0.5 * x * x + d - d * v + d * v.ln() {
            return d * v;
        }
    }
    d
}

/// `Gamma(x)` for `x > 0` by the Lanczos approximation (g = 7, 9 terms),
/// relative error about `1e-15`.
pub(crate) fn gamma_fn(x: f64) -> f64 {
    const G: f64 = 7.0;
    const COEF: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x).
        return std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma_fn(1.0 - x));
    }
    let x = x - 1.0;
    let mut a = COEF[0];
    let t = x + G + 0.5;
    for (i, &c) in COEF.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::sample_rng;
    use approx::assert_relative_eq;

    #[test]
    fn gamma_function_matches_factorials_and_sqrt_pi() {
        assert_relative_eq!(gamma_fn(1.0), 1.0, max_relative = 1e-14);
        assert_relative_eq!(gamma_fn(5.0), 24.0, max_relative = 1e-14);
        assert_relative_eq!(
            gamma_fn(0.5),
            std::f64::consts::PI.sqrt(),
            max_relative = 1e-14
        );
        assert_relative_eq!(gamma_fn(11.0), 3_628_800.0, max_relative = 1e-13);
    }

    #[test]
    fn normal_and_gamma_moments() {
        // n = 40_000 draws; tolerances are 5 sigma of the sample mean and of
        // the sample variance (Var(s^2) ~ 2 sigma^4 / n for a normal).
        let n = 40_000;
        let mut rng = sample_rng(11, 0);
        let z: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "var {var}"
        );

        // Gamma(a, 1): mean a, variance a.
        let a = 2.5;
        let g: Vec<f64> = (0..n).map(|_| gamma_at_least_one(&mut rng, a)).collect();
        let mean = g.iter().sum::<f64>() / n as f64;
        assert!(
            (mean - a).abs() < 5.0 * (a / n as f64).sqrt(),
            "gamma mean {mean}"
        );
    }
}
