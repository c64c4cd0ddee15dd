//! MAVLink telemetry logs (`.tlog`, as ArduPilot and PX4 ground stations
//! write them): the measured C2 link of a real aircraft.
//!
//! A `.tlog` is a sequence of records, each an 8-byte big-endian timestamp
//! (microseconds of the ground station's clock) followed by one MAVLink v1
//! (magic `0xFE`) or v2 (`0xFD`) frame. Frames are parsed and their
//! checksums checked by the [`mavlink`] crate (the `common` dialect).
//!
//! The link is that of one system and component (the first seen when not
//! given): the record starts at its first frame and ends at its last; the
//! link is off from `timeout_s` after a frame until the next one
//! ([`MeasuredLink::from_arrivals`]). Lost sequence numbers (gaps in the
//! 8-bit `seq` of the followed component) are counted.
//!
//! What is refused and what is skipped: a frame whose checksum fails, or
//! whose message the dialect does not know, is **skipped and counted**
//! ([`TlogSummary::skipped`]); a log cut in the middle of its last record
//! (a ground station stopped mid-write) has that record **skipped and
//! counted** ([`TlogSummary::truncated_tail`]); a record that does not
//! start with a MAVLink magic byte is **refused** with its byte offset
//! (the framing is lost there, and guessing would invent frames), as is a
//! log in which the followed component has no frame.
//!
//! A crate of its own so that only the builds that read logs compile the
//! MAVLink dialect (a large generated crate): the simulator and its golden
//! test do not.
//!
//! ```no_run
//! use commlink_tlog::{TlogSettings, read_tlog};
//!
//! let bytes = std::fs::read("flight.tlog")?;
//! let settings = TlogSettings { timeout_s: 0.5, system_id: Some(1), component_id: None };
//! let (link, summary) = read_tlog("flight.tlog", &bytes, settings)?;
//! println!("{} outages, {} lost sequence numbers", link.outages_s().len(), summary.lost_sequence_numbers);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use mavlink::dialects::common::MavMessage;

use commlink::{LinkError, MeasuredLink, Result};

/// Which link of a `.tlog` to follow, and when it counts as lost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TlogSettings {
    /// The gap (s) after the last frame at which the link is lost, > 0.
    pub timeout_s: f64,
    /// The MAVLink system to follow; `None`: the first seen.
    pub system_id: Option<u8>,
    /// The component to follow; `None`: the first seen of the system.
    pub component_id: Option<u8>,
}

/// What a `.tlog` held.
#[derive(Debug, Clone, PartialEq)]
pub struct TlogSummary {
    /// The system and component followed.
    pub followed: (u8, u8),
    /// Frames of the followed component.
    pub frames: u64,
    /// Frames of every system.
    pub all_frames: u64,
    /// Sequence numbers of the followed component that never arrived.
    pub lost_sequence_numbers: u64,
    /// Frames skipped: a failed checksum or a message the dialect does
    /// not know.
    pub skipped: u64,
    /// Whether the log ends in a cut record (skipped).
    pub truncated_tail: bool,
}

/// The length (bytes) of the MAVLink frame starting at `frame`, if its
/// header is complete.
fn frame_len(frame: &[u8]) -> Option<usize> {
    match frame.first()? {
        0xFE => Some(usize::from(*frame.get(1)?) + 8),
        0xFD => {
            let signed = frame.get(2)? & 0x01 != 0;
            Some(usize::from(*frame.get(1)?) + 12 + if signed { 13 } else { 0 })
        }
        _ => None,
    }
}

fn refused(
    source: &str,
    offset: usize,
    field: &'static str,
    reason: impl Into<String>,
) -> LinkError {
    LinkError::Log {
        log: source.to_string(),
        at: format!("byte {offset}"),
        field,
        reason: reason.into(),
    }
}

/// The measured link of the `.tlog` `bytes` (see the module docs);
/// `source` names it in messages.
///
/// # Errors
/// [`LinkError::Log`] naming the source and the byte offset (a record
/// without a MAVLink magic byte, an empty log, no frame of the followed
/// component); [`LinkError::OutOfRange`] naming `timeout_s`.
pub fn read_tlog(
    source: &str,
    bytes: &[u8],
    settings: TlogSettings,
) -> Result<(MeasuredLink, TlogSummary)> {
    let mut offset = 0;
    let mut followed: Option<(u8, u8)> = settings.system_id.zip(settings.component_id);
    let mut times_us: Vec<u64> = Vec::new();
    let mut last_seq: Option<u8> = None;
    let mut summary = TlogSummary {
        followed: (0, 0),
        frames: 0,
        all_frames: 0,
        lost_sequence_numbers: 0,
        skipped: 0,
        truncated_tail: false,
    };
    while offset < bytes.len() {
        let rest = &bytes[offset..];
        let Some((stamp, frame)) = rest.split_first_chunk::<8>() else {
            summary.truncated_tail = true;
            break;
        };
        let Some(len) = frame_len(frame) else {
            if frame.len() < 3 && frame.first().is_none_or(|b| *b == 0xFE || *b == 0xFD) {
                summary.truncated_tail = true;
                break;
            }
            return Err(refused(
                source,
                offset + 8,
                "magic",
                format!(
                    "must be a MAVLink frame's 0xFE or 0xFD after the timestamp, got 0x{:02X}",
                    frame.first().copied().unwrap_or(0)
                ),
            ));
        };
        if frame.len() < len {
            summary.truncated_tail = true;
            break;
        }
        let t_us = u64::from_be_bytes(*stamp);
        offset += 8 + len;
        let mut reader = mavlink::MavlinkReader::new(&frame[..len]);
        let Ok(raw) = reader.read_any_raw_message::<MavMessage>() else {
            summary.skipped += 1;
            continue;
        };
        summary.all_frames += 1;
        let (Ok(system), component) = (u8::try_from(raw.system_id()), raw.component_id()) else {
            continue;
        };
        let me = match (followed, settings.system_id) {
            (Some(f), _) => f,
            (None, Some(s)) if s != system => continue,
            (None, _) => *followed.insert((system, component)),
        };
        if me != (system, component) {
            continue;
        }
        if let Some(previous) = last_seq {
            let gap = raw.sequence().wrapping_sub(previous).wrapping_sub(1);
            summary.lost_sequence_numbers += u64::from(gap);
        }
        last_seq = Some(raw.sequence());
        summary.frames += 1;
        times_us.push(t_us);
    }
    let Some(&first_us) = times_us.iter().min() else {
        let who = followed.map_or("any system".to_string(), |(s, c)| {
            format!("system {s} component {c}")
        });
        return Err(refused(
            source,
            bytes.len(),
            "frames",
            format!("the log holds no valid frame of {who}"),
        ));
    };
    summary.followed = followed.unwrap_or((0, 0));
    #[allow(
        clippy::cast_precision_loss,
        reason = "microseconds of a log, far below 2^53"
    )]
    let mut arrivals_s: Vec<f64> = times_us
        .iter()
        .map(|t| (t - first_us) as f64 * 1e-6)
        .collect();
    arrivals_s.sort_by(f64::total_cmp);
    let duration_s = arrivals_s.last().copied().unwrap_or(0.0);
    let link = MeasuredLink::from_arrivals(source, &arrivals_s, settings.timeout_s, duration_s)?;
    Ok((link, summary))
}
