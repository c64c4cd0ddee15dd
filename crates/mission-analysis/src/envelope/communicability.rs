//! The communicability analysis: success rate and completion time against
//! the closed-form `P_comm` per latency interval (the paper's figure).

use rcp_metrics::{LinkFamily, Seconds};
use serde::Serialize;

use mission_sweep::SampleRow;

use super::{EnvelopeError, EnvelopeSettings};
use crate::stats::Acc;

/// One row of the communicability table: the runs of one latency interval
/// whose `P_comm` falls in one bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CommRow {
    /// Latency interval `(eps_lo_s, eps_hi_s]` (s; the first also holds
    /// `eps = eps_lo_s`).
    pub eps_lo_s: f64,
    /// Upper end of the latency interval (s).
    pub eps_hi_s: f64,
    /// `P_comm` bin `[p_comm_lo, p_comm_hi)`.
    pub p_comm_lo: f64,
    /// Upper edge of the `P_comm` bin.
    pub p_comm_hi: f64,
    /// Mean `P_comm` of the runs in the bin.
    pub p_comm_mean: f64,
    /// Runs.
    pub count: u64,
    /// Successful runs.
    pub successes: u64,
    /// Success rate.
    pub success_rate: f64,
    /// Wilson interval, lower end.
    pub wilson_lo: f64,
    /// Wilson interval, upper end.
    pub wilson_hi: f64,
    /// Mean completion time (s) of the successful runs.
    pub time_mean_s: Option<f64>,
    /// Standard deviation (s) of the completion time.
    pub time_std_s: Option<f64>,
}

/// `P_comm` of one run: `P_A exp(-lambda_off (tau_msg + eps))` with the
/// rates of availability `P_A` in the link family `family` (the sweep's).
///
/// # Errors
/// [`EnvelopeError::Rcp`] for an availability outside `[0, 1]`.
pub fn p_comm(
    p_a: f64,
    eps_s: f64,
    tau_msg_s: f64,
    family: LinkFamily,
) -> Result<f64, EnvelopeError> {
    let link = family.with_availability(p_a)?;
    Ok(link
        .communicability(
            Seconds::new_named("tau_msg_s", tau_msg_s)?,
            Seconds::new_named("eps_s", eps_s)?,
        )
        .get())
}

/// Success rate and completion time against `P_comm` for each latency
/// interval of width `settings.comm_eps_interval_s`, the paper's
/// communicability figure. Rows are sorted by interval, then `P_comm`.
///
/// # Errors
/// [`EnvelopeError`] for invalid settings or a row outside the link
/// formulas' domain.
pub fn communicability_table(
    rows: &[SampleRow],
    settings: &EnvelopeSettings,
) -> Result<Vec<CommRow>, EnvelopeError> {
    settings.validate()?;
    let tau = settings.tau_msg_s()?;
    let w = settings.comm_eps_interval_s;
    let bw = settings.comm_bin_width;
    let mut cells: std::collections::BTreeMap<(u64, u64), (Acc, f64)> =
        std::collections::BTreeMap::new();
    for r in rows {
        let pc = p_comm(r.spec.p_a, r.spec.eps_s, tau, settings.link_family)?;
        // Interval (j w, (j + 1) w], eps = 0 in the first.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let j = ((r.spec.eps_s / w - 1e-9).ceil() - 1.0).max(0.0) as u64;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let k = (pc / bw + 1e-9).floor().max(0.0) as u64;
        let cell = cells.entry((j, k)).or_default();
        cell.0.push(r.result.success, r.result.completion_time_s);
        cell.1 += pc;
    }
    let mut out = Vec::with_capacity(cells.len());
    for ((j, k), (acc, pc_sum)) in cells {
        let (rate, ci, time_mean_s, time_std_s) = acc.stats(settings.z);
        let (lo, hi) = ci.unwrap_or((0.0, 1.0));
        #[allow(clippy::cast_precision_loss)]
        out.push(CommRow {
            eps_lo_s: j as f64 * w,
            eps_hi_s: (j + 1) as f64 * w,
            p_comm_lo: k as f64 * bw,
            p_comm_hi: ((k + 1) as f64 * bw).min(1.0),
            p_comm_mean: pc_sum / acc.count as f64,
            count: acc.count,
            successes: acc.successes,
            success_rate: rate.unwrap_or(0.0),
            wilson_lo: lo,
            wilson_hi: hi,
            time_mean_s,
            time_std_s,
        });
    }
    Ok(out)
}

/// Widest `P_comm` bin [`supported_communicability`] widens to.
const MAX_COMM_BIN_WIDTH: f64 = 0.25;

/// The communicability table at the finest `P_comm` bin width the sweep
/// supports, and that width: starting from `settings.comm_bin_width`, the
/// bins are widened (x2.5, x2, x2.5, ...: 0.02, 0.05, 0.1, 0.25) until the
/// table's points hold on average at least
/// [`EnvelopeSettings::min_bin_count`] runs, or the width reaches 0.25.
///
/// # Errors
/// As [`communicability_table`].
pub fn supported_communicability(
    rows: &[SampleRow],
    settings: &EnvelopeSettings,
) -> Result<(f64, Vec<CommRow>), EnvelopeError> {
    let mut s = settings.clone();
    let mut step = 0;
    loop {
        let table = communicability_table(rows, &s)?;
        #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
        let mean = rows.len() as f64 / table.len().max(1) as f64;
        #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
        let enough = mean >= settings.min_bin_count as f64;
        if enough || s.comm_bin_width >= MAX_COMM_BIN_WIDTH {
            return Ok((s.comm_bin_width, table));
        }
        let factor = if step % 2 == 0 { 2.5 } else { 2.0 };
        s.comm_bin_width = (s.comm_bin_width * factor).min(MAX_COMM_BIN_WIDTH);
        step += 1;
    }
}
