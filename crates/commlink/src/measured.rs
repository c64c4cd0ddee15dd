//! A measured link: the on/off record of a real link, read from a log, and
//! flown by windows.
//!
//! Two log formats are read here (the MAVLink telemetry log is read by the
//! program that knows MAVLink and hands its outages over as a
//! [`MeasuredLink::from_outages`]):
//!
//! - **a switch log**, CSV `t_s,state`: the state (`on` or `off`, or `1`,
//!   `0`) from each row's time until the next row's; the last row's state
//!   is `end`, the end of the recording. Times are seconds, `>= 0` and
//!   strictly increasing; the first row's time is the origin.
//! - **a packet log**, CSV `seq,send_s,recv_s` (an empty or `nan` `recv_s`:
//!   the packet was lost): the link is off from `timeout_s` after a packet
//!   arrives (or after the start of the record) until the next one
//!   arrives; the record
//!   ends at the last send time. The per-packet latencies `recv_s - send_s`
//!   are kept for the link's statistics ([`LatencyStats`]).
//!
//! A flight of horizon `H` flies a window `[o, o + H]` of the record,
//! shifted to start at 0: `o = 0` with [`Window::Start`] (the flight sees
//! exactly the logged switches), or `o` uniform on `[0, D - H]` with
//! [`Window::Random`], drawn from the sample's link stream. A record
//! shorter than `H` is refused unless it may wrap around
//! ([`MeasuredLink::wrapping`]).
//!
//! ```
//! use commlink::{LinkModel, MeasuredLink, Window, sample_rng};
//!
//! let log = "t_s,state\n0,on\n10,off\n12.5,on\n60,end\n";
//! let link = MeasuredLink::from_switch_csv("demo.csv", log.as_bytes())?;
//! assert_eq!(link.duration_s(), 60.0);
//! assert!((link.availability().get() - 57.5 / 60.0).abs() < 1e-15);
//! let trace = link.sample_trace(30.0, &mut sample_rng(1, 0))?;
//! assert_eq!(trace.switches_s(), &[10.0, 12.5]); // Window::Start by default
//! let random = link.with_window(Window::Random);
//! let t = random.sample_trace(30.0, &mut sample_rng(1, 0))?;
//! assert_eq!(t.horizon_s(), 30.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::Arc;

use rand::RngExt;
use rcp_metrics::Probability;

use crate::error::{LinkError, Result, positive, saturating_probability, seconds};
use crate::model::LinkModel;
use crate::seed::SampleRng;
use crate::trace::LinkTrace;

/// Which part of the record a flight flies (`start`, `random`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Window {
    /// From the start of the record: every flight sees the same switches.
    /// The default.
    #[default]
    Start,
    /// From an offset drawn uniformly over the record (each sample its
    /// own, from its link stream).
    Random,
}

impl rcp_metrics::Named for Window {
    const ALL: &'static [Self] = &[Self::Start, Self::Random];

    fn name(self) -> &'static str {
        match self {
            Self::Start => "start",
            Self::Random => "random",
        }
    }
}

/// The per-packet latency statistics of a packet log (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencyStats {
    /// Packets in the log.
    pub sent: u64,
    /// Packets received.
    pub received: u64,
    /// Mean one-way latency of the received packets (s).
    pub mean_s: f64,
    /// Median (s).
    pub median_s: f64,
    /// 95th percentile (s).
    pub p95_s: f64,
    /// Largest (s).
    pub max_s: f64,
}

/// The on/off record of a measured link (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredLink {
    /// The record over `[0, duration_s]`; shared by every worker's copy.
    record: Arc<LinkTrace>,
    window: Window,
    wrap: bool,
    source: String,
    latency: Option<LatencyStats>,
}

/// A log error at `line` of `source`.
fn bad(source: &str, line: u64, field: &'static str, reason: impl Into<String>) -> LinkError {
    LinkError::Log {
        log: source.to_string(),
        at: format!("line {line}"),
        field,
        reason: reason.into(),
    }
}

/// The line of a CSV record (1-based, the header is line 1).
fn line_of(record: &csv::StringRecord, index: usize) -> u64 {
    record
        .position()
        .map_or(index as u64 + 2, csv::Position::line)
}

/// The CSV reader of a log: a header, `#` comments, surrounding spaces
/// trimmed.
fn reader(bytes: &[u8]) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(bytes)
}

/// The index of column `name` in the header of `source`.
fn column(source: &str, header: &csv::StringRecord, name: &'static str) -> Result<usize> {
    header.iter().position(|h| h == name).ok_or_else(|| {
        bad(
            source,
            1,
            name,
            format!(
                "the header has no `{name}` column (found: {})",
                header.iter().collect::<Vec<_>>().join(", ")
            ),
        )
    })
}

/// A time (s) of the log: finite and `>= 0`.
fn time(source: &str, line: u64, field: &'static str, text: &str) -> Result<f64> {
    match text.parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(bad(
            source,
            line,
            field,
            format!("must be a time in s, finite and >= 0, got {text:?}"),
        )),
    }
}

impl MeasuredLink {
    /// The link of a switch log (see the module docs); `source` names it in
    /// messages.
    ///
    /// # Errors
    /// [`LinkError::Log`] naming the source, the line and the field: a
    /// missing column, a bad or decreasing time, an unknown state, no
    /// `end` row, fewer than two rows.
    pub fn from_switch_csv(source: &str, bytes: &[u8]) -> Result<Self> {
        let mut r = reader(bytes);
        let header = r
            .headers()
            .map_err(|e| bad(source, 1, "header", e.to_string()))?
            .clone();
        let (ti, si) = (
            column(source, &header, "t_s")?,
            column(source, &header, "state")?,
        );
        let mut rows: Vec<(f64, Option<bool>, u64)> = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| bad(source, i as u64 + 2, "row", e.to_string()))?;
            let line = line_of(&rec, i);
            let t = time(source, line, "t_s", rec.get(ti).unwrap_or(""))?;
            let state = match rec.get(si).unwrap_or("") {
                "on" | "1" => Some(true),
                "off" | "0" => Some(false),
                "end" => None,
                other => {
                    return Err(bad(
                        source,
                        line,
                        "state",
                        format!("must be on, off, 1, 0 or end, got {other:?}"),
                    ));
                }
            };
            if let Some(&(previous, previous_state, _)) = rows.last() {
                if previous_state.is_none() {
                    return Err(bad(source, line, "state", "rows after the `end` row"));
                }
                if t <= previous {
                    return Err(bad(
                        source,
                        line,
                        "t_s",
                        format!("must increase: {t} s after {previous} s"),
                    ));
                }
            }
            rows.push((t, state, line));
        }
        let Some(&(t_end, None, _)) = rows.last() else {
            let line = rows.last().map_or(2, |r| r.2);
            return Err(bad(
                source,
                line,
                "state",
                "the last row must be `end`, the end of the recording",
            ));
        };
        let Some(&(t0, Some(initial_on), _)) = rows.first() else {
            return Err(bad(source, 2, "state", "no on or off row before `end`"));
        };
        let mut switches = Vec::new();
        let mut on = initial_on;
        for &(t, state, _) in &rows[1..rows.len() - 1] {
            if let Some(s) = state
                && s != on
            {
                switches.push(t - t0);
                on = s;
            }
        }
        let record = LinkTrace::from_switches(initial_on, switches, t_end - t0)?;
        Ok(Self::of(record, source))
    }

    /// The link of a packet log (see the module docs): off from
    /// `timeout_s` after each arrival until the next one.
    ///
    /// # Errors
    /// [`LinkError::Log`] naming the source, the line and the field (a
    /// missing column, a bad or decreasing send time, a receive time
    /// before its send time, no packet received); [`LinkError::OutOfRange`]
    /// naming `timeout_s` unless it is finite and `> 0`.
    pub fn from_packet_csv(source: &str, bytes: &[u8], timeout_s: f64) -> Result<Self> {
        let timeout_s = positive_timeout(timeout_s)?;
        let mut r = reader(bytes);
        let header = r
            .headers()
            .map_err(|e| bad(source, 1, "header", e.to_string()))?
            .clone();
        let si = column(source, &header, "send_s")?;
        let ri = column(source, &header, "recv_s")?;
        let mut send = Vec::new();
        let mut arrivals = Vec::new();
        let mut latencies = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec = rec.map_err(|e| bad(source, i as u64 + 2, "row", e.to_string()))?;
            let line = line_of(&rec, i);
            let s = time(source, line, "send_s", rec.get(si).unwrap_or(""))?;
            if let Some(&previous) = send.last()
                && s < previous
            {
                return Err(bad(
                    source,
                    line,
                    "send_s",
                    format!("must not decrease: {s} s after {previous} s"),
                ));
            }
            send.push(s);
            let recv = rec.get(ri).unwrap_or("");
            if recv.is_empty() || recv.eq_ignore_ascii_case("nan") {
                continue;
            }
            let t = time(source, line, "recv_s", recv)?;
            if t < s {
                return Err(bad(
                    source,
                    line,
                    "recv_s",
                    format!("{t} s is before its send time {s} s"),
                ));
            }
            arrivals.push(t);
            latencies.push(t - s);
        }
        let (Some(&t0), Some(&t_end)) = (send.first(), send.last()) else {
            return Err(bad(source, 2, "send_s", "the log holds no packet"));
        };
        if arrivals.is_empty() {
            return Err(bad(source, 2, "recv_s", "no packet was received"));
        }
        arrivals.sort_by(f64::total_cmp);
        let shifted: Vec<f64> = arrivals.iter().map(|a| a - t0).collect();
        let mut link = Self::from_arrivals(source, &shifted, timeout_s, t_end - t0)?;
        link.latency = Some(latency_stats(send.len() as u64, &mut latencies));
        Ok(link)
    }

    /// The link of arrival times `arrivals_s` (sorted, s from the start of
    /// a record of `duration_s`): off from `timeout_s` after an arrival (or
    /// after the start of the record) until the next arrival. Arrivals
    /// after `duration_s` are ignored.
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `timeout_s` or `duration_s`, or
    /// `arrivals_s` when not sorted or negative.
    pub fn from_arrivals(
        source: &str,
        arrivals_s: &[f64],
        timeout_s: f64,
        duration_s: f64,
    ) -> Result<Self> {
        let timeout_s = positive_timeout(timeout_s)?;
        let duration_s = seconds("duration_s", duration_s)?;
        let sorted = arrivals_s.windows(2).all(|w| w[0] <= w[1]);
        if !sorted || arrivals_s.iter().any(|a| a.is_nan() || *a < 0.0) {
            return Err(LinkError::OutOfRange {
                field: "arrivals_s",
                value: arrivals_s.first().copied().unwrap_or(f64::NAN),
                allowed: "sorted times >= 0 s",
            });
        }
        // The start of the record counts as an arrival: the link is
        // declared lost `timeout_s` after the last arrival, whichever it is.
        let mut outages = Vec::new();
        let mut last = 0.0;
        for &a in arrivals_s.iter().filter(|&&a| a <= duration_s) {
            if a > last + timeout_s {
                outages.push((last + timeout_s, a));
            }
            last = a;
        }
        if last + timeout_s < duration_s {
            outages.push((last + timeout_s, duration_s));
        }
        Self::from_outages(source, &outages, duration_s)
    }

    /// The link of a record of `duration_s` (s) that is on except in the
    /// `outages_s` (`(start, end)` in s, sorted, disjoint, within the
    /// record; touching outages are merged).
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `duration_s` or `outages_s`.
    pub fn from_outages(source: &str, outages_s: &[(f64, f64)], duration_s: f64) -> Result<Self> {
        let duration_s = seconds("duration_s", duration_s)?;
        let mut initial_on = true;
        let mut switches: Vec<f64> = Vec::new();
        let mut previous_end = 0.0;
        for &(a, b) in outages_s {
            if !(a >= previous_end && b > a && b <= duration_s) {
                return Err(LinkError::OutOfRange {
                    field: "outages_s",
                    value: a,
                    allowed: "sorted, disjoint (start, end) pairs with 0 <= start < end <= duration_s",
                });
            }
            if a == 0.0 {
                initial_on = false;
            } else if switches.last() == Some(&a) {
                switches.pop(); // touching the previous outage: one outage
            } else {
                switches.push(a);
            }
            if b < duration_s {
                switches.push(b);
            }
            previous_end = b;
        }
        let record = LinkTrace::from_switches(initial_on, switches, duration_s)?;
        Ok(Self::of(record, source))
    }

    fn of(record: LinkTrace, source: &str) -> Self {
        Self {
            record: Arc::new(record),
            window: Window::Start,
            wrap: false,
            source: source.to_string(),
            latency: None,
        }
    }

    /// The same link flying windows chosen by `window`.
    #[must_use]
    pub fn with_window(self, window: Window) -> Self {
        Self { window, ..self }
    }

    /// The same link, allowed (`true`) to wrap around a record shorter
    /// than a flight (the record repeated end to start).
    #[must_use]
    pub fn wrapping(self, wrap: bool) -> Self {
        Self { wrap, ..self }
    }

    /// The whole record over `[0, duration_s]`.
    #[must_use]
    pub fn record(&self) -> &LinkTrace {
        &self.record
    }

    /// The record's length (s).
    #[must_use]
    pub fn duration_s(&self) -> f64 {
        self.record.horizon_s()
    }

    /// The log's name, as given.
    #[must_use]
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The window rule.
    #[must_use]
    pub const fn window(&self) -> Window {
        self.window
    }

    /// Whether a flight longer than the record wraps around it.
    #[must_use]
    pub const fn wraps(&self) -> bool {
        self.wrap
    }

    /// The outage durations (s) of the record, in order (a record that
    /// ends in an outage counts it as far as it was recorded).
    #[must_use]
    pub fn outages_s(&self) -> Vec<f64> {
        self.record
            .intervals()
            .filter(|iv| !iv.2 && iv.1 > iv.0)
            .map(|(a, b, _)| b - a)
            .collect()
    }

    /// The per-packet latency statistics of a packet log.
    #[must_use]
    pub const fn latency(&self) -> Option<LatencyStats> {
        self.latency
    }
}

fn positive_timeout(timeout_s: f64) -> Result<f64> {
    positive("timeout_s", timeout_s, "finite and > 0 s")
}

/// The statistics of `latencies` (sorted here).
fn latency_stats(sent: u64, latencies: &mut [f64]) -> LatencyStats {
    latencies.sort_by(f64::total_cmp);
    let n = latencies.len();
    let at = |q: f64| {
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "q in [0, 1] times a length"
        )]
        let i = ((q * (n - 1) as f64).round() as usize).min(n - 1);
        latencies[i]
    };
    LatencyStats {
        sent,
        received: n as u64,
        mean_s: latencies.iter().sum::<f64>() / n as f64,
        median_s: at(0.5),
        p95_s: at(0.95),
        max_s: latencies[n - 1],
    }
}

impl LinkModel for MeasuredLink {
    /// The record's on-fraction.
    fn availability(&self) -> Probability {
        saturating_probability(self.record.on_fraction())
    }

    fn sample_trace_into(
        &self,
        horizon_s: f64,
        rng: &mut SampleRng,
        out: &mut LinkTrace,
    ) -> Result<()> {
        let horizon_s = seconds("horizon_s", horizon_s)?;
        let d = self.duration_s();
        if horizon_s > d && !self.wrap {
            return Err(LinkError::LogTooShort {
                log: self.source.clone(),
                duration_s: d,
                horizon_s,
            });
        }
        let offset = match self.window {
            Window::Start => 0.0,
            Window::Random if d > horizon_s => rng.random::<f64>() * (d - horizon_s),
            Window::Random => rng.random::<f64>() * d,
        };
        let r = &*self.record;
        out.reset(r.is_on(offset), horizon_s);
        let mut on = out.initial_on();
        // Copy k of the record starts at k d - offset; only a wrapping
        // link gets past the first.
        let mut k = 0_u32;
        loop {
            let base = f64::from(k) * d - offset;
            if k > 0 {
                if base > horizon_s || d <= 0.0 {
                    return Ok(());
                }
                // The joint: the record starts again in its initial state.
                if r.initial_on() != on {
                    if out.switches_s().last() == Some(&base) {
                        out.pop_switch();
                    } else {
                        out.push_switch(base);
                    }
                    on = !on;
                }
            }
            for &s in r.switches_s() {
                let t = base + s;
                if t <= 0.0 {
                    continue;
                }
                if t > horizon_s {
                    return Ok(());
                }
                out.push_switch(t);
                on = !on;
            }
            k += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::sample_rng;

    fn log(text: &str) -> Result<MeasuredLink> {
        MeasuredLink::from_switch_csv("t.csv", text.as_bytes())
    }

    #[test]
    fn a_switch_log_is_flown_exactly_from_its_start() {
        let link =
            log("t_s,state\n# a comment\n100,on\n110,off\n110.5,off\n112,on\n130,off\n160,end\n")
                .unwrap();
        assert_eq!(link.record().switches_s(), &[10.0, 12.0, 30.0]);
        assert_eq!(link.outages_s(), vec![2.0, 30.0]);
        let t = link.sample_trace(40.0, &mut sample_rng(0, 0)).unwrap();
        assert!(t.initial_on());
        assert_eq!(t.switches_s(), &[10.0, 12.0, 30.0]);
        assert!(link.sample_trace(61.0, &mut sample_rng(0, 0)).is_err());
        let w = link.clone().wrapping(true);
        let t = w.sample_trace(130.0, &mut sample_rng(0, 0)).unwrap();
        // The record ends off and starts on: a switch at each joint.
        assert_eq!(
            t.switches_s(),
            &[10.0, 12.0, 30.0, 60.0, 70.0, 72.0, 90.0, 120.0, 130.0]
        );
    }

    #[test]
    fn random_windows_are_pieces_of_the_record() {
        let link = log("t_s,state\n0,on\n10,off\n12,on\n30,off\n31,on\n60,end\n")
            .unwrap()
            .with_window(Window::Random);
        let r = link.record();
        let mut with_switches = 0;
        for i in 0..50 {
            let t = link.sample_trace(20.0, &mut sample_rng(3, i)).unwrap();
            let Some(&s0) = t.switches_s().first() else {
                continue;
            };
            with_switches += 1;
            // Some offset o makes the window the record on [o, o + 20].
            let grid: Vec<f64> = (0..400).map(|k| 0.025 + 0.05 * f64::from(k)).collect();
            let fits = |o: f64| grid.iter().all(|&x| t.is_on(x) == r.is_on(o + x));
            let found = r
                .switches_s()
                .iter()
                .map(|x| x - s0)
                .any(|o| (0.0..=40.0).contains(&o) && fits(o));
            assert!(found, "sample {i}: {:?}", t.switches_s());
        }
        assert!(with_switches > 25, "{with_switches}");
    }

    #[test]
    fn a_packet_log_gives_outages_after_the_timeout_and_latencies() {
        let text = "seq,send_s,recv_s\n0,0.0,0.05\n1,0.1,0.15\n2,0.2,\n3,0.3,nan\n4,0.4,\n5,0.5,0.56\n6,0.6,0.65\n7,1.0,\n";
        let link = MeasuredLink::from_packet_csv("p.csv", text.as_bytes(), 0.2).unwrap();
        // Off from 0.15 + 0.2 to 0.56, and from 0.65 + 0.2 to the end, 1.0.
        let r = link.record();
        assert!(r.initial_on());
        assert_eq!(r.switches_s().len(), 3);
        assert!((r.switches_s()[0] - 0.35).abs() < 1e-12);
        assert!((r.switches_s()[1] - 0.56).abs() < 1e-12);
        assert!((r.switches_s()[2] - 0.85).abs() < 1e-12);
        let l = link.latency().unwrap();
        assert_eq!((l.sent, l.received), (8, 4));
        assert!((l.max_s - 0.06).abs() < 1e-12);
    }

    #[test]
    fn bad_logs_name_the_line_and_the_field() {
        let message = |r: Result<MeasuredLink>| r.unwrap_err().to_string();
        assert_eq!(
            message(log("t_s,state\n0,on\n5,off\n4,on\n9,end\n")),
            "t.csv, line 4: `t_s` must increase: 4 s after 5 s"
        );
        assert!(message(log("t_s,state\n0,on\n-1,off\n")).contains("line 3: `t_s` must be a time"));
        assert!(message(log("t_s,state\n0,on\n5,maybe\n")).contains("`state` must be on, off"));
        assert!(message(log("t_s,state\n0,on\n5,off\n")).contains("the last row must be `end`"));
        assert!(message(log("t_s,state\n")).contains("`state`"));
        assert!(message(log("time,state\n0,on\n")).contains("no `t_s` column"));
        let p = |t: &str| MeasuredLink::from_packet_csv("p.csv", t.as_bytes(), 0.1);
        assert!(message(p("seq,send_s,recv_s\n0,1,0.5\n")).contains("before its send time"));
        assert!(message(p("seq,send_s,recv_s\n0,1,\n")).contains("no packet was received"));
        assert!(message(p("seq,send_s,recv_s\n")).contains("holds no packet"));
        assert!(matches!(
            MeasuredLink::from_packet_csv("p.csv", b"send_s,recv_s\n0,0\n", 0.0),
            Err(LinkError::OutOfRange {
                field: "timeout_s",
                ..
            })
        ));
        let short = log("t_s,state\n0,on\n10,end\n").unwrap();
        assert_eq!(
            short
                .sample_trace(20.0, &mut sample_rng(0, 0))
                .unwrap_err()
                .to_string(),
            "t.csv is 10 s long, shorter than the flight's 20 s horizon; allow wrapping (`wrap = true`) or fly a shorter mission"
        );
    }
}
