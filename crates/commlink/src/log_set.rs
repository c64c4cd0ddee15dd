//! [`LogSet`]: several measured links, one drawn per flight.

use std::sync::Arc;

use rand::RngExt;
use rcp_metrics::Probability;

use crate::error::{LinkError, Result, saturating_probability};
use crate::measured::MeasuredLink;
use crate::model::LinkModel;
use crate::seed::SampleRng;
use crate::trace::LinkTrace;

/// Several measured links, one drawn per flight: the log index uniformly
/// from the sample's link stream, then that log's window. A set of one log
/// flies exactly as the log alone (no draw).
///
/// ```
/// use commlink::{LinkModel, LogSet, MeasuredLink, sample_rng};
///
/// let a = MeasuredLink::from_switch_csv("a.csv", b"t_s,state\n0,on\n5,off\n6,on\n60,end\n")?;
/// let b = MeasuredLink::from_switch_csv("b.csv", b"t_s,state\n0,on\n60,end\n")?;
/// let set = LogSet::new(vec![a, b])?;
/// assert!((set.availability().get() - (59.0 / 60.0 + 1.0) / 2.0).abs() < 1e-15);
/// let flown: Vec<usize> = (0..40)
///     .map(|i| set.sample_trace(30.0, &mut sample_rng(3, i)).unwrap().switches_s().len())
///     .collect();
/// assert!(flown.contains(&0) && flown.contains(&2)); // both logs are drawn
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LogSet {
    logs: Arc<[MeasuredLink]>,
}

impl LogSet {
    /// The set of `logs`, at least one.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `paths` for an empty list.
    pub fn new(logs: Vec<MeasuredLink>) -> Result<Self> {
        if logs.is_empty() {
            return Err(LinkError::OutOfRange {
                field: "paths",
                value: 0.0,
                allowed: "at least one log",
            });
        }
        Ok(Self { logs: logs.into() })
    }

    /// The logs, in the order given.
    #[must_use]
    pub fn logs(&self) -> &[MeasuredLink] {
        &self.logs
    }
}

impl LinkModel for LogSet {
    /// The mean of the logs' on-fractions (each log is drawn equally
    /// often).
    fn availability(&self) -> Probability {
        let n = self.logs.len() as f64;
        let sum: f64 = self.logs.iter().map(|l| l.availability().get()).sum();
        saturating_probability(sum / n)
    }

    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        let log = match &*self.logs {
            [one] => one,
            logs => &logs[rng.random_range(0..logs.len())],
        };
        log.sample_trace_into(horizon_s, rng, out)
    }
}
