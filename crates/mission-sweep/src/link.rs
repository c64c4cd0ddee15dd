//! The link a sweep flies: the paper's Markov chain by default, or the
//! [`LinkSpec`] of a link file (`docs/links.md`), with the record of a
//! replayed log loaded once and shared by every worker.
//!
//! A link file is TOML with the spec's keys at the top level:
//!
//! ```toml
//! family = "semi-markov"
//! on = { law = "weibull", shape = 0.8 }
//! off = { law = "lognormal", mean_s = 2.0, cv = 1.5 }
//! ```
//!
//! A replay's `path` (or each of its `paths`) is relative to the link file.
//! The manifest records the file as given, the spec and a digest of the
//! file and of the logs, so a changed file is refused when a row is flown
//! again. A mission file's `[link]` table ([`LinkChoice::of_mission`]) is
//! the mission's link when no link file is given; its replay logs are
//! relative to the mission file.

use std::path::Path;

use commlink::{AnyLink, LinkModel, LinkSpec, LogFormat, MeasuredLink};
use commlink_tlog::{TlogSettings, read_tlog};
use mission_sim::{Mission, SimError, SimSettings, Station};
use serde_json::json;

use crate::sim_runner::fnv1a_hex;

/// The link of a [`crate::SimRunnerFactory`] (see the module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkChoice {
    /// The link.
    pub spec: LinkSpec,
    /// The link file it was read from, as given; `None`: the default.
    pub file: Option<String>,
    /// A digest (64-bit FNV-1a, hex) of the link file's bytes and of a
    /// replayed log's.
    pub digest: Option<String>,
    /// The records of a replay's logs, in the spec's order (empty for the
    /// other families).
    pub measured: Vec<MeasuredLink>,
}

impl LinkChoice {
    /// The link of the link file `path`.
    ///
    /// # Errors
    /// A message naming the file (and, for a log, the line and field): a
    /// file that cannot be read, bad TOML, an unknown family or law, a
    /// parameter out of range.
    pub fn from_file(path: &str) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {path}: {e}"))?;
        let text = String::from_utf8_lossy(&bytes);
        let spec: LinkSpec = toml::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
        spec.validate().map_err(|e| format!("{path}: {e}"))?;
        let dir = Path::new(path).parent().unwrap_or_else(|| Path::new(""));
        let (measured, logs) = load_logs(&spec, dir)?;
        let mut digested = bytes;
        digested.extend_from_slice(&logs);
        Ok(Self {
            spec,
            file: Some(path.to_string()),
            digest: Some(fnv1a_hex(&digested)),
            measured,
        })
    }

    /// The link of `mission`'s `[link]` table (the paper's link without
    /// one), a replay's logs read from the mission file's folder. The
    /// mission's digest covers the spec; [`LinkChoice::digest`] is that of
    /// the logs (none for a link without logs).
    ///
    /// # Errors
    /// A message naming the log (and its line and field).
    pub fn of_mission(mission: &Mission) -> Result<Self, String> {
        let Some(link) = &mission.link else {
            return Ok(Self::default());
        };
        let (measured, logs) = load_logs(&link.spec, &link.dir)
            .map_err(|e| format!("the mission file's `[link]`: {e}"))?;
        Ok(Self {
            spec: link.spec.clone(),
            file: None,
            digest: (!measured.is_empty()).then(|| fnv1a_hex(&logs)),
            measured,
        })
    }

    /// The spec of `mission`'s `[link]` table without its logs loaded
    /// ([`SimRunnerFactory::new`](crate::SimRunnerFactory::new)): a
    /// replay flown from it is refused until [`LinkChoice::of_mission`]
    /// loads them.
    #[must_use]
    pub fn unloaded(mission: &Mission) -> Self {
        Self {
            spec: mission
                .link
                .as_ref()
                .map(|l| l.spec.clone())
                .unwrap_or_default(),
            ..Self::default()
        }
    }

    /// Whether this is the paper's link, as every sweep flew it before
    /// links were data (its manifests record no `link`).
    #[must_use]
    pub fn is_paper_default(&self) -> bool {
        self.file.is_none() && self.spec.is_paper_default()
    }

    /// Checks the link against the simulator's settings.
    ///
    /// # Errors
    /// A message: a Gilbert-Elliott link needs the sampled station (its
    /// losses are per frame).
    pub fn check(&self, settings: &SimSettings) -> Result<(), String> {
        if matches!(self.spec, LinkSpec::GilbertElliott { .. })
            && settings.station == Station::Continuous
        {
            return Err(
                "a gilbert-elliott link loses frames: it needs --station sampled".to_string(),
            );
        }
        Ok(())
    }

    /// The link of one sample at availability `p_a` under `settings`.
    ///
    /// # Errors
    /// [`SimError`] naming the link parameter or `p_a` out of range.
    pub fn model(&self, p_a: f64, settings: &SimSettings) -> Result<AnyLink, SimError> {
        let frame_rate_hz = match settings.station {
            Station::Sampled(st) => st.frame_rate_hz,
            Station::Continuous => 50.0,
        };
        Ok(self
            .spec
            .model(p_a, settings.link_family, frame_rate_hz, &self.measured)?)
    }

    /// The manifest's record of the link: the file as given, its digest,
    /// the spec, and for a replay the measured availability (the mean over
    /// its logs) and each log's length, outage count and record (initial
    /// state and switch times, from which `mission-analysis` reports the
    /// outage-length distribution beside the envelope), and a packet log's
    /// latency statistics.
    #[must_use]
    pub fn describe(&self) -> serde_json::Value {
        let mut d = json!({
            "file": self.file,
            "digest": self.digest,
            "spec": self.spec,
        });
        if let (false, Some(map)) = (self.measured.is_empty(), d.as_object_mut()) {
            let logs: Vec<_> = self
                .measured
                .iter()
                .map(|m| {
                    let mut log = json!({
                        "availability": m.availability().get(),
                        "duration_s": m.duration_s(),
                        "outages": m.outages_s().len(),
                        "initial_on": m.record().initial_on(),
                        "switches_s": m.record().switches_s(),
                    });
                    if let (Some(l), Some(map)) = (m.latency(), log.as_object_mut()) {
                        map.insert(
                            "latency".into(),
                            json!({
                                "sent": l.sent,
                                "received": l.received,
                                "mean_s": l.mean_s,
                                "median_s": l.median_s,
                                "p95_s": l.p95_s,
                                "max_s": l.max_s,
                            }),
                        );
                    }
                    log
                })
                .collect();
            let n = self.measured.len() as f64;
            let availability = self
                .measured
                .iter()
                .map(|m| m.availability().get())
                .sum::<f64>()
                / n;
            map.insert(
                "measured".into(),
                json!({ "availability": availability, "logs": logs }),
            );
        }
        d
    }
}

/// The records of `spec`'s logs (paths relative to `dir`) and their bytes,
/// concatenated in order (for the digest); none for a link without logs.
fn load_logs(spec: &LinkSpec, dir: &Path) -> Result<(Vec<MeasuredLink>, Vec<u8>), String> {
    let LinkSpec::Replay {
        format,
        timeout_s,
        window,
        wrap,
        system_id,
        component_id,
        ..
    } = spec
    else {
        return Ok((Vec::new(), Vec::new()));
    };
    let mut records = Vec::new();
    let mut bytes = Vec::new();
    for log in spec.log_paths() {
        let log_path = dir.join(log);
        let name = log_path.display().to_string();
        let log_bytes = std::fs::read(&log_path).map_err(|e| format!("cannot read {name}: {e}"))?;
        let link = match format {
            LogFormat::Switches => MeasuredLink::from_switch_csv(&name, &log_bytes),
            LogFormat::Packets => {
                MeasuredLink::from_packet_csv(&name, &log_bytes, timeout_s.unwrap_or(0.0))
            }
            LogFormat::Tlog => {
                let settings = TlogSettings {
                    timeout_s: timeout_s.unwrap_or(0.0),
                    system_id: *system_id,
                    component_id: *component_id,
                };
                read_tlog(&name, &log_bytes, settings).map(|(link, _)| link)
            }
        }
        .map_err(|e| e.to_string())?;
        bytes.extend_from_slice(&log_bytes);
        records.push(link.with_window(*window).wrapping(*wrap));
    }
    Ok((records, bytes))
}
