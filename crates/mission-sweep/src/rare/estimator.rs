//! The stages of an importance-sampling estimate (the module docs of
//! [`crate::rare`]).

use std::path::Path;

use commlink::LinkTrace;
use commlink::importance::cross_entropy_rates;
use mission_sim::Station;
use rcp_metrics::LinkRates;
use serde::Serialize;

use super::scan::{end_time_of, failure_of};
use super::stats::{NoOutageTerm, ProbabilityEstimate, WeightedOutcome};
use super::weights::{WeightedRow, write_weights};
use super::{ImportanceLink, RareEventError};
use crate::manifest::write_atomic;
use crate::{
    Design, GridDesign, Progress, Shard, SimRunnerFactory, SweepError, SweepSettings, read_sweep,
    read_sweep_partial, run_sweep,
};

/// The file of an estimate's result (JSON).
pub const ESTIMATE_FILE: &str = "estimate.json";
/// The file of the final stage's rows with their weights (Parquet).
pub const WEIGHTS_FILE: &str = "weights.parquet";

/// The final stage's sweep directory inside an estimate's directory.
pub const FINAL_STAGE: &str = "final";

/// The settings of an estimate at one `(P_A, eps)` cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RareEventSettings {
    /// The link availability `P_A`, in `(0, 1)`.
    pub p_a: f64,
    /// The one-way latency `eps` (s).
    pub eps_s: f64,
    /// Flights of the final stage `N`. By default 10,000.
    pub samples: u64,
    /// Flights of each cross-entropy level. By default 1,000.
    pub pilot_samples: u64,
    /// The most cross-entropy levels, `>= 1`. By default 4: it stops
    /// earlier when an update moves both rates by less than 10 %.
    pub ce_levels: u32,
    /// Failures a pilot level needs for a cross-entropy update; with fewer,
    /// the next level's outages are three times longer. By default 20.
    pub min_pilot_failures: u64,
    /// The nominal law's share `alpha` in `[0, 1)` of the final stage's
    /// defensive mixture. By default 0.1.
    pub defensive_alpha: f64,
    /// Whether every trace is forced to an outage before `H` (needs the
    /// continuous station, whose no-outage flight is deterministic). By
    /// default `true`.
    pub forcing: bool,
    /// The master seed `S`; stage `k`'s sweep is seeded
    /// `stage_seed(S, k)` (`k = 0` the final stage, `1..` the pilots).
    pub master_seed: u64,
    /// Samples per chunk file of each stage's sweep. By default 1,024.
    pub chunk_size: u64,
    /// Worker threads, `0` for one per core. The result does not depend
    /// on it.
    pub threads: usize,
    /// A given tilt `lambda~` for the final stage: no pilot levels are
    /// flown. By default `None`: the cross-entropy method chooses it.
    pub tilt: Option<LinkRates>,
    /// The share of the final stage this process flies (the pilots, which
    /// choose the tilt, are flown whole by every shard: the same tilt
    /// everywhere). A shard's estimate is that of its own flights; merge
    /// the shards' `final/` directories (`rpas merge`) into one estimate
    /// directory's `final/` and run the estimate there again, unsharded, to
    /// get the whole one, bit for bit the unsharded run's. By default the
    /// whole stage.
    pub shard: Shard,
}

impl Default for RareEventSettings {
    fn default() -> Self {
        Self {
            p_a: 0.999,
            eps_s: 0.0,
            samples: 10_000,
            pilot_samples: 1_000,
            ce_levels: 4,
            min_pilot_failures: 20,
            defensive_alpha: 0.1,
            forcing: true,
            master_seed: 0,
            chunk_size: 1024,
            threads: 0,
            tilt: None,
            shard: Shard::default(),
        }
    }
}

/// One cross-entropy level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CeLevel {
    /// The level, from 0.
    pub level: u32,
    /// The tilt it flew, `lambda~_on` (1/s).
    pub tilt_lambda_on_per_s: f64,
    /// The tilt it flew, `lambda~_off` (1/s).
    pub tilt_lambda_off_per_s: f64,
    /// Its flights.
    pub flights: u64,
    /// Its failures.
    pub failures: u64,
    /// Its own estimate of `p` (no defensive mixture).
    pub estimate: f64,
    /// What it did next: `"cross-entropy"` (an update from its failures)
    /// or `"lengthen"` (too few failures: outages three times longer).
    pub update: &'static str,
}

/// The result of [`estimate_failure_probability`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RareEventResult {
    /// The mission's name.
    pub mission: String,
    /// `P_A`.
    pub p_a: f64,
    /// `eps` (s).
    pub eps_s: f64,
    /// The nominal `lambda_on` (1/s).
    pub lambda_on_per_s: f64,
    /// The nominal `lambda_off` (1/s).
    pub lambda_off_per_s: f64,
    /// The forcing horizon `H` (s), when forced.
    pub forcing_horizon_s: Option<f64>,
    /// The final stage's tilt `lambda~_on` (1/s).
    pub tilt_lambda_on_per_s: f64,
    /// The final stage's tilt `lambda~_off` (1/s).
    pub tilt_lambda_off_per_s: f64,
    /// The final stage's defensive share `alpha`.
    pub defensive_alpha: f64,
    /// The master seed.
    pub master_seed: u64,
    /// The cross-entropy levels.
    pub ce_history: Vec<CeLevel>,
    /// Flights of all pilot levels.
    pub pilot_flights: u64,
    /// The share of the final stage flown (`1/1`: all of it).
    pub shard: String,
    /// The final stage's sweep ID.
    pub final_sweep_id: String,
    /// The estimate and its diagnostics.
    pub estimate: ProbabilityEstimate,
}

/// The seed of stage `stage` of an estimate seeded `master_seed`
/// (splitmix64 of their combination): `0` the final stage, `1..` the pilot
/// levels.
#[must_use]
pub fn stage_seed(master_seed: u64, stage: u64) -> u64 {
    let mut z = master_seed ^ stage.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl RareEventSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`RareEventError::Setting`] naming the field.
    pub fn validate(&self) -> Result<(), RareEventError> {
        let bad = |field, value: f64, allowed| {
            Err(RareEventError::Setting {
                field,
                value,
                allowed,
            })
        };
        if !(self.p_a > 0.0 && self.p_a < 1.0) {
            return bad("pa", self.p_a, "in (0, 1): at P_A = 1 the link never fails");
        }
        if !(0.0..=10.0).contains(&self.eps_s) {
            return bad("eps", self.eps_s, "in [0, 10] s");
        }
        if self.samples < 2 {
            return bad("samples", self.samples as f64, ">= 2");
        }
        if self.pilot_samples < 2 {
            return bad("pilot-samples", self.pilot_samples as f64, ">= 2");
        }
        if !(1..=50).contains(&self.ce_levels) {
            return bad("ce-levels", f64::from(self.ce_levels), "in 1..=50");
        }
        if !(0.0..1.0).contains(&self.defensive_alpha) {
            return bad("alpha", self.defensive_alpha, "in [0, 1)");
        }
        Ok(())
    }
}

/// A stage's sweep: `samples` flights at the cell, seeded `seed`, over
/// `link`; its rows with their weights.
/// What every pilot level shares: the nominal rates, the horizon of the
/// cross-entropy update, the forcing horizon and the no-outage term.
struct Pilots {
    nominal: LinkRates,
    horizon_s: f64,
    forcing_horizon_s: Option<f64>,
    no_outage: Option<NoOutageTerm>,
}

/// Refuses what the estimator cannot do: bad settings, a link it cannot
/// tilt, forcing with a sampled station.
fn check_estimable(
    factory: &SimRunnerFactory,
    settings: &RareEventSettings,
) -> Result<(), RareEventError> {
    settings.validate()?;
    if !factory.link.is_paper_default() {
        return Err(RareEventError::Untiltable {
            family: factory.link.spec.family(),
        });
    }
    if settings.forcing && matches!(factory.settings.station, Station::Sampled(_)) {
        return Err(RareEventError::Setting {
            field: "forcing",
            value: 1.0,
            allowed: "off for a sampled station (its no-outage flight is random): pass --no-forcing",
        });
    }
    Ok(())
}

struct Stage<'a> {
    factory: &'a SimRunnerFactory,
    mission: &'a str,
    settings: &'a RareEventSettings,
    progress: &'a (dyn Fn(&str) -> Box<dyn Progress> + Sync),
}

impl Stage<'_> {
    fn fly(
        &self,
        dir: &Path,
        name: &str,
        link: ImportanceLink,
        (samples, seed): (u64, u64),
    ) -> Result<(Vec<WeightedRow>, String), RareEventError> {
        let s = self.settings;
        let shard = if name == FINAL_STAGE {
            s.shard
        } else {
            Shard::default()
        };
        let sweep = SweepSettings {
            shard,
            design: Design::Grid(GridDesign {
                pa_values: vec![s.p_a],
                eps_values_s: vec![s.eps_s],
                replicates: samples,
            }),
            samples,
            master_seed: seed,
            chunk_size: s.chunk_size,
            threads: s.threads,
        };
        let factory = SimRunnerFactory {
            importance: Some(link),
            ..self.factory.clone()
        };
        let dir = dir.join(name);
        let progress = (self.progress)(name);
        let outcome = run_sweep(
            &dir,
            &sweep,
            &factory,
            self.mission,
            true,
            progress.as_ref(),
        )?;
        // A shard holds its own chunks (all of them: run_sweep returned).
        let rows = if shard.count > 1 {
            read_sweep_partial(&dir)?.1
        } else {
            read_sweep(&dir)?.1
        };
        let mut runner = factory.build_runner()?;
        let mut weighted = Vec::with_capacity(rows.len());
        for row in rows {
            let weight = runner
                .trace_weight(&row.spec, row.result.end_time_s)?
                .ok_or_else(|| RareEventError::ThreadPool("no importance link".into()))?;
            weighted.push(WeightedRow { row, weight });
        }
        Ok((weighted, outcome.sweep_id))
    }

    /// The cross-entropy pilot levels from `tilt` (none when the settings
    /// give the tilt): the final stage's tilt, the levels' history and
    /// their flights.
    fn pilots(
        &self,
        dir: &Path,
        pilots: &Pilots,
        mut tilt: LinkRates,
    ) -> Result<(LinkRates, Vec<CeLevel>, u64), RareEventError> {
        let settings = self.settings;
        let mut ce_history = Vec::new();
        let mut pilot_flights = 0;
        let levels = if settings.tilt.is_some() {
            0
        } else {
            settings.ce_levels
        };
        for level in 0..levels {
            let link = ImportanceLink {
                tilt,
                forcing_horizon_s: pilots.forcing_horizon_s,
                defensive_alpha: 0.0,
            };
            let seed = stage_seed(settings.master_seed, u64::from(level) + 1);
            let (rows, _) = self.fly(
                dir,
                &format!("pilot-{level}"),
                link,
                (settings.pilot_samples, seed),
            )?;
            pilot_flights += rows.len() as u64;
            let estimate =
                ProbabilityEstimate::from_outcomes(&outcomes(&rows), pilots.no_outage, 0.0);
            let update = if estimate.failures_observed >= settings.min_pilot_failures {
                cross_entropy_update(&rows, pilots.nominal, pilots.horizon_s)
            } else {
                None
            };
            ce_history.push(CeLevel {
                level,
                tilt_lambda_on_per_s: tilt.lambda_on(),
                tilt_lambda_off_per_s: tilt.lambda_off(),
                flights: rows.len() as u64,
                failures: estimate.failures_observed,
                estimate: estimate.estimate,
                update: if update.is_some() {
                    "cross-entropy"
                } else {
                    "lengthen"
                },
            });
            let next = match update {
                Some(next) => next,
                None => LinkRates::new(
                    (tilt.lambda_on() / 3.0).max(pilots.nominal.lambda_on() * 1e-3),
                    tilt.lambda_off(),
                )?,
            };
            let moved = |a: f64, b: f64| (a - b).abs() > 0.1 * b;
            let converged = update.is_some()
                && !moved(next.lambda_on(), tilt.lambda_on())
                && !moved(next.lambda_off(), tilt.lambda_off());
            tilt = next;
            if converged {
                break;
            }
        }
        Ok((tilt, ce_history, pilot_flights))
    }
}

fn outcomes(rows: &[WeightedRow]) -> Vec<WeightedOutcome> {
    rows.iter()
        .map(|r| WeightedOutcome {
            log_weight: r.weight.log_weight,
            failure: r.row.result.failure_reason,
        })
        .collect()
}

/// The cross-entropy update from a pilot level's rows, kept within three
/// decades of the nominal rates (and `lambda~_off` within `10 / H`).
fn cross_entropy_update(
    rows: &[WeightedRow],
    nominal: LinkRates,
    horizon_s: f64,
) -> Option<LinkRates> {
    let pilots: Vec<_> = rows
        .iter()
        .map(|r| {
            let hit = r.row.result.failure_reason.is_some();
            (
                r.weight.stats,
                if hit { r.weight.log_weight.exp() } else { 0.0 },
            )
        })
        .collect();
    let new = cross_entropy_rates(&pilots)?;
    let on = nominal.lambda_on();
    let off = nominal.lambda_off();
    LinkRates::new(
        new.lambda_on().clamp(on * 1e-3, on * 10.0),
        new.lambda_off().clamp(off * 0.1, off.max(10.0 / horizon_s)),
    )
    .ok()
}

/// Estimates the failure probability of `factory`'s mission at the cell of
/// `settings` into `dir` (the module docs of [`crate::rare`]); `progress`
/// gives the progress of each stage by its name (`pilot-K`, `final`).
/// Running it again resumes: the stages on disk are kept, and the same
/// settings give the same result bit for bit.
///
/// # Errors
/// [`RareEventError::Setting`] naming a setting out of range (forcing with
/// a sampled station included); the simulator's, a link's or a stage's
/// sweep error (a stage on disk with other settings is refused).
pub fn estimate_failure_probability(
    dir: &Path,
    factory: &SimRunnerFactory,
    mission: &str,
    settings: &RareEventSettings,
    progress: &(dyn Fn(&str) -> Box<dyn Progress> + Sync),
) -> Result<RareEventResult, RareEventError> {
    check_estimable(factory, settings)?;
    let nominal = factory
        .settings
        .link_family
        .with_availability(settings.p_a)?;
    let mut runner = factory.build_runner()?;
    let trace_end_s = runner.simulator().trace_horizon_s();
    let (forcing_horizon_s, no_outage) = if settings.forcing {
        let always_on = LinkTrace::from_switches(true, Vec::new(), trace_end_s)?;
        let f0 = runner.fly_given_trace(&always_on, settings.eps_s)?;
        let h = end_time_of(&f0).clamp(1e-3, trace_end_s);
        let term = NoOutageTerm {
            probability: (-nominal.lambda_off() * h).exp(),
            failure: failure_of(&f0),
        };
        (Some(h), Some(term))
    } else {
        (None, None)
    };
    let horizon_s = forcing_horizon_s.unwrap_or(trace_end_s);
    let mut tilt = if settings.forcing {
        nominal
    } else {
        LinkRates::new(
            nominal.lambda_on(),
            nominal.lambda_off().max(1.0 / horizon_s),
        )?
    };
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    let stage = Stage {
        factory,
        mission,
        settings,
        progress,
    };
    if let Some(given) = settings.tilt {
        tilt = given;
    }
    let pilots = Pilots {
        nominal,
        horizon_s,
        forcing_horizon_s,
        no_outage,
    };
    let (tilt, ce_history, pilot_flights) = stage.pilots(dir, &pilots, tilt)?;
    let link = ImportanceLink {
        tilt,
        forcing_horizon_s,
        defensive_alpha: settings.defensive_alpha,
    };
    let seed = stage_seed(settings.master_seed, 0);
    let (rows, final_sweep_id) = stage.fly(dir, FINAL_STAGE, link, (settings.samples, seed))?;
    write_weights(&dir.join(super::WEIGHTS_FILE), &rows)?;
    let estimate =
        ProbabilityEstimate::from_outcomes(&outcomes(&rows), no_outage, settings.defensive_alpha);
    let result = RareEventResult {
        mission: mission.to_string(),
        p_a: settings.p_a,
        eps_s: settings.eps_s,
        lambda_on_per_s: nominal.lambda_on(),
        lambda_off_per_s: nominal.lambda_off(),
        forcing_horizon_s,
        tilt_lambda_on_per_s: tilt.lambda_on(),
        tilt_lambda_off_per_s: tilt.lambda_off(),
        defensive_alpha: settings.defensive_alpha,
        master_seed: settings.master_seed,
        ce_history,
        pilot_flights,
        shard: settings.shard.to_string(),
        final_sweep_id,
        estimate,
    };
    let path = dir.join(ESTIMATE_FILE);
    let text = serde_json::to_string_pretty(&result).map_err(|source| SweepError::Json {
        path: path.clone(),
        source,
    })?;
    write_atomic(&path, text.as_bytes())?;
    Ok(result)
}
