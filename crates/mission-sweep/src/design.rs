//! Sample designs: which `(P_A, eps)` pair sample `i` gets.

use commlink::{SampleRng, Substream, substream_rng};
use rand::RngExt;
use rcp_metrics::Compact;
use serde::{Deserialize, Serialize};

use crate::SampleSpec;
use crate::error::SweepError;

/// The substream (of sample `i`'s ChaCha stream) the design draws `(P_A,
/// eps)` from; 0..=3 belong to the link and latency models.
pub(crate) const DESIGN_SUBSTREAM: u8 = 4;

/// How sample `i` gets its `(P_A, eps)` pair.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Design {
    /// Independent uniform draws on a grid (the paper's design).
    Uniform(UniformDesign),
    /// Every cell of a `P_A x eps` grid, each with `replicates` samples.
    Grid(GridDesign),
}

impl Default for Design {
    /// The paper's design: [`UniformDesign::default`].
    fn default() -> Self {
        Self::Uniform(UniformDesign::default())
    }
}

/// `P_A ~ Uniform{pa_min, pa_min + pa_step, ..., pa_max}` and
/// `eps ~ Uniform{eps_min_s, ..., eps_max_s}`, drawn independently for each
/// sample (both ends included).
///
/// When `1 / step` is an integer `m` (as for the paper's `1e-3`), a value is
/// computed as `k / m` with `k` an integer, so that it is exactly the `f64`
/// nearest to its decimal (`0.937`, not `0.9370000000000001`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UniformDesign {
    /// Lowest availability. By default `0.5` (the paper).
    pub pa_min: f64,
    /// Highest availability. By default `1.0`.
    pub pa_max: f64,
    /// Availability grid step. By default `1e-3`.
    pub pa_step: f64,
    /// Lowest one-way latency (s). By default `0`.
    pub eps_min_s: f64,
    /// Highest one-way latency (s). By default `0.1`.
    pub eps_max_s: f64,
    /// Latency grid step (s). By default `1e-3`.
    pub eps_step_s: f64,
}

impl Default for UniformDesign {
    fn default() -> Self {
        Self {
            pa_min: 0.5,
            pa_max: 1.0,
            pa_step: 1e-3,
            eps_min_s: 0.0,
            eps_max_s: 0.1,
            eps_step_s: 1e-3,
        }
    }
}

/// Every cell of `pa_values x eps_values_s`, `replicates` times: sample `i`
/// is cell `i mod cells` (`P_A` index `cell / n_eps`, `eps` index
/// `cell mod n_eps`), replicate `i / cells`, so any prefix of the samples
/// covers the cells evenly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridDesign {
    /// Availabilities `P_A`, each in `[0, 1]`.
    pub pa_values: Vec<f64>,
    /// One-way latencies `eps` (s), each `>= 0`.
    pub eps_values_s: Vec<f64>,
    /// Samples per cell, `>= 1`.
    pub replicates: u64,
}

/// A validated grid axis: `n` points `min + k * step`, `k = 0..n`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    n: u64,
    min: f64,
    max: f64,
    step: f64,
    /// `Some((k0, m))` when values are `(k0 + k) / m` exactly.
    exact: Option<(f64, f64)>,
}

impl Axis {
    fn new(
        names: [&'static str; 3],
        min: f64,
        max: f64,
        step: f64,
        bounds: (f64, f64),
    ) -> Result<Self, SweepError> {
        let [min_name, max_name, step_name] = names;
        let in_bounds = |v: f64| v.is_finite() && v >= bounds.0 && v <= bounds.1;
        if !in_bounds(min) {
            return Err(out_of_range(
                min_name,
                min,
                "finite and within the quantity's range",
            ));
        }
        if !in_bounds(max) || max < min {
            return Err(out_of_range(
                max_name,
                max,
                "finite, >= the minimum and within range",
            ));
        }
        if !(step.is_finite() && step > 0.0) {
            return Err(out_of_range(step_name, step, "finite and > 0"));
        }
        let steps = ((max - min) / step).round();
        if steps.is_nan() || steps >= 1e9 {
            return Err(out_of_range(
                step_name,
                step,
                "such that (max - min) / step < 1e9",
            ));
        }
        // The grid must end on `max`: (max - min) a whole number of steps.
        if ((max - min) - steps * step).abs() > 1e-9 * step.max(max.abs()) {
            return Err(out_of_range(
                step_name,
                step,
                "a step that divides (max - min) into a whole number of steps",
            ));
        }
        let m = (1.0 / step).round();
        let exact = if ((1.0 / step) - m).abs() < 1e-9 * m && m >= 1.0 {
            let k0 = (min * m).round();
            ((min * m - k0).abs() < 1e-6).then_some((k0, m))
        } else {
            None
        };
        Ok(Self {
            // `steps` is a non-negative integer below 1e9.
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            n: steps as u64 + 1,
            min,
            max,
            step,
            exact,
        })
    }

    #[allow(clippy::cast_precision_loss)]
    fn value(&self, k: u64) -> f64 {
        let v = match self.exact {
            Some((k0, m)) => (k0 + k as f64) / m,
            None => self.min + k as f64 * self.step,
        };
        v.clamp(self.min, self.max)
    }
}

fn out_of_range(field: &'static str, value: f64, allowed: &'static str) -> SweepError {
    SweepError::OutOfRange {
        field,
        value: Compact(value).to_string(),
        allowed,
    }
}

/// A design checked once and ready to draw samples.
#[derive(Debug, Clone)]
pub(crate) enum Sampler {
    Uniform {
        pa: Axis,
        eps: Axis,
        substream: Substream,
    },
    Grid {
        pa: Vec<f64>,
        eps: Vec<f64>,
        cells: u64,
    },
}

impl Design {
    /// Checks the design's ranges, steps and values.
    ///
    /// # Errors
    /// [`SweepError::OutOfRange`] naming the flag (`pa-min`, `eps-step`,
    /// `pa-values`, `replicates`, ...) and the allowed range.
    pub fn validate(&self) -> Result<(), SweepError> {
        self.sampler().map(|_| ())
    }

    /// The [`SampleSpec`] of sample `index` of a sweep seeded `master_seed`:
    /// exactly what the driver flies, for tools that fly samples outside a
    /// sweep (audits, profiles, trajectory figures).
    ///
    /// # Errors
    /// As [`Design::validate`].
    pub fn spec(&self, master_seed: u64, index: u64) -> Result<SampleSpec, SweepError> {
        let (p_a, eps_s) = self.sampler()?.draw(master_seed, index);
        Ok(SampleSpec {
            index,
            p_a,
            eps_s,
            master_seed,
        })
    }

    pub(crate) fn sampler(&self) -> Result<Sampler, SweepError> {
        match self {
            Self::Uniform(u) => {
                let pa = Axis::new(
                    ["pa-min", "pa-max", "pa-step"],
                    u.pa_min,
                    u.pa_max,
                    u.pa_step,
                    (0.0, 1.0),
                )?;
                let eps = Axis::new(
                    ["eps-min", "eps-max", "eps-step"],
                    u.eps_min_s,
                    u.eps_max_s,
                    u.eps_step_s,
                    (0.0, 1e6),
                )?;
                let substream =
                    Substream::custom(DESIGN_SUBSTREAM).map_err(|_| SweepError::OutOfRange {
                        field: "substream",
                        value: DESIGN_SUBSTREAM.to_string(),
                        allowed: "in 4..=15",
                    })?;
                Ok(Sampler::Uniform { pa, eps, substream })
            }
            Self::Grid(g) => {
                if g.pa_values.is_empty() {
                    return Err(out_of_range("pa-values", f64::NAN, "a non-empty list"));
                }
                if let Some(&v) = g
                    .pa_values
                    .iter()
                    .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
                {
                    return Err(out_of_range("pa-values", v, "values in [0, 1]"));
                }
                if g.eps_values_s.is_empty() {
                    return Err(out_of_range("eps-values", f64::NAN, "a non-empty list"));
                }
                if let Some(&v) = g
                    .eps_values_s
                    .iter()
                    .find(|v| !(v.is_finite() && **v >= 0.0))
                {
                    return Err(out_of_range("eps-values", v, "finite values >= 0 (s)"));
                }
                if g.replicates == 0 {
                    return Err(SweepError::OutOfRange {
                        field: "replicates",
                        value: "0".into(),
                        allowed: ">= 1",
                    });
                }
                let cells = (g.pa_values.len() as u64).saturating_mul(g.eps_values_s.len() as u64);
                if cells.checked_mul(g.replicates).is_none() {
                    return Err(SweepError::OutOfRange {
                        field: "replicates",
                        value: g.replicates.to_string(),
                        allowed: "such that cells x replicates fits in 64 bits",
                    });
                }
                Ok(Sampler::Grid {
                    pa: g.pa_values.clone(),
                    eps: g.eps_values_s.clone(),
                    cells,
                })
            }
        }
    }

    /// The number of samples the design defines by itself: `cells x
    /// replicates` for a grid, `None` for a uniform design (any number).
    #[must_use]
    pub fn natural_samples(&self) -> Option<u64> {
        match self {
            Self::Uniform(_) => None,
            Self::Grid(g) => (g.pa_values.len() as u64)
                .checked_mul(g.eps_values_s.len() as u64)
                .and_then(|c| c.checked_mul(g.replicates)),
        }
    }

    /// The ranges `((pa_lo, pa_hi), (eps_lo_s, eps_hi_s))` the design covers,
    /// used as the envelopes' histogram extent.
    #[must_use]
    pub fn extent(&self) -> ((f64, f64), (f64, f64)) {
        match self {
            Self::Uniform(u) => ((u.pa_min, u.pa_max), (u.eps_min_s, u.eps_max_s)),
            Self::Grid(g) => (min_max(&g.pa_values), min_max(&g.eps_values_s)),
        }
    }
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}

impl Sampler {
    /// The `(P_A, eps_s)` pair of sample `index`: a function of
    /// `(master_seed, index)` only.
    pub(crate) fn draw(&self, master_seed: u64, index: u64) -> (f64, f64) {
        match self {
            Self::Uniform { pa, eps, substream } => {
                let mut rng: SampleRng = substream_rng(master_seed, index, *substream);
                let k_pa = rng.random_range(0..pa.n);
                let k_eps = rng.random_range(0..eps.n);
                (pa.value(k_pa), eps.value(k_eps))
            }
            Self::Grid { pa, eps, cells } => {
                let cell = index % cells;
                let n_eps = eps.len() as u64;
                // Both indices are below the vectors' lengths.
                #[allow(clippy::cast_possible_truncation)]
                let (i, j) = ((cell / n_eps) as usize, (cell % n_eps) as usize);
                (pa[i], eps[j])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_design_stays_on_the_grid_and_covers_both_ends() {
        let s = Design::default().sampler().unwrap();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..20_000 {
            let (pa, eps) = s.draw(1, i);
            assert!((0.5..=1.0).contains(&pa) && (0.0..=0.1).contains(&eps));
            // Exactly the f64 of a three-decimal number.
            let text = format!("{pa:.3}");
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), pa.to_bits(), "{pa}");
            let text = format!("{eps:.3}");
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                eps.to_bits(),
                "{eps}"
            );
            lo = lo.min(pa);
            hi = hi.max(pa);
        }
        assert_eq!(lo.to_bits(), 0.5_f64.to_bits());
        assert_eq!(hi.to_bits(), 1.0_f64.to_bits());
    }

    #[test]
    fn grid_design_cycles_through_cells() {
        let d = Design::Grid(GridDesign {
            pa_values: vec![0.5, 1.0],
            eps_values_s: vec![0.0, 0.05, 0.1],
            replicates: 2,
        });
        assert_eq!(d.natural_samples(), Some(12));
        let s = d.sampler().unwrap();
        let first: Vec<_> = (0..6).map(|i| s.draw(0, i)).collect();
        let second: Vec<_> = (6..12).map(|i| s.draw(0, i)).collect();
        assert_eq!(first, second);
        assert_eq!(first[4], (1.0, 0.05));
    }

    #[test]
    fn bad_designs_name_the_flag() {
        let bad = Design::Uniform(UniformDesign {
            pa_step: 0.0007,
            ..UniformDesign::default()
        });
        assert!(matches!(
            bad.validate(),
            Err(SweepError::OutOfRange {
                field: "pa-step",
                ..
            })
        ));
        let bad = Design::Uniform(UniformDesign {
            pa_max: 1.2,
            ..UniformDesign::default()
        });
        assert!(matches!(
            bad.validate(),
            Err(SweepError::OutOfRange {
                field: "pa-max",
                ..
            })
        ));
        let bad = Design::Grid(GridDesign {
            pa_values: vec![0.5],
            eps_values_s: vec![-1.0],
            replicates: 1,
        });
        assert!(matches!(
            bad.validate(),
            Err(SweepError::OutOfRange {
                field: "eps-values",
                ..
            })
        ));
    }
}
