//! The simulator pinned bit for bit: a matrix of configurations flown at
//! several `(P_A, eps)` on the three presets, every [`RunSummary`] field as
//! bits (the counters too, so the sequence of events is pinned and not only
//! the result), the waypoint times, and a hash of the 30 Hz trajectory for a
//! few cases, compared with `test_data/golden_bits.txt`.
//!
//! The matrix: the three autonomy splits x three lost-link policies x both
//! arrival rules x the continuous station and the sampled station (50 Hz,
//! uniform jitter of +-5 ms) x Dormand-Prince (the default tolerance) and
//! RK4 (1/240 s), at three `(P_A, eps, sample)` points on `paper-s1`,
//! `paper-s2` and `aerobench-waypoint`; plus a few extra settings (capture
//! on the 30 Hz grid, the benchmark's settings, a mean-outage link family,
//! normal jitter, the other overtaking rules, a lost-link timeout, uplink-
//! and downlink-only delays).
//!
//! Release builds fly every case (`cargo test --release -p mission-sim --test it
//! golden_bits`, which CI runs); debug builds fly every 9th (the whole
//! matrix takes minutes there).
//!
//! The file changes only with a change that must move bits, in a commit
//! saying why: regenerate it with `RPAS_BLESS_GOLDEN=1 cargo test --release
//! -p mission-sim --test it golden_bits` and review the diff.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use commlink::{MarkovLink, OvertakingRule, StartState};
use mission_sim::Mission;
use mission_sim::integrate::Method;
use mission_sim::{
    ArrivalRule, Autonomy, CaptureCheck, Jitter, LostLinkPolicy, Outcome, RunSummary,
    SampledStation, SimSettings, Simulator, Station, Trajectory,
};
use rcp_metrics::LinkFamily;

/// Where the golden file lives.
fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("test_data")
        .join("golden_bits.txt")
}

/// One case of the matrix.
struct Case {
    name: String,
    mission: &'static str,
    settings: SimSettings,
    p_a: f64,
    eps_up_s: f64,
    eps_down_s: f64,
    sample: u64,
    trajectory: bool,
}

const SEED: u64 = 20_261_216;
const MISSIONS: [&str; 3] = ["paper-s1", "paper-s2", "aerobench-waypoint"];
/// `(P_A, eps, sample)`: a perfect link, light loss with some latency, heavy
/// loss with much latency.
const POINTS: [(f64, f64, u64); 3] = [(1.0, 0.0, 0), (0.93, 0.03, 1), (0.75, 0.07, 2)];

fn sampled(jitter: Jitter, overtaking: OvertakingRule) -> Station {
    Station::Sampled(SampledStation {
        jitter,
        overtaking,
        ..SampledStation::at(50.0)
    })
}

fn station_name(s: Station) -> String {
    match s {
        Station::Continuous => "continuous".into(),
        Station::Sampled(st) => format!(
            "sampled{}-{}{}-{:?}{}",
            st.frame_rate_hz,
            st.jitter.name(),
            st.jitter.width_s(),
            st.overtaking,
            st.lost_link_timeout_s
                .map_or(String::new(), |t| format!("-timeout{t}"))
        ),
    }
}

fn method_name(m: Method) -> String {
    match m {
        Method::Rk4 { h_s } => format!("rk4-{h_s}"),
        Method::Dopri5 {
            rtol,
            atol,
            h_max_s,
        } => format!("dopri5-{rtol}-{atol}-{h_max_s}"),
    }
}

fn settings_name(s: &SimSettings) -> String {
    let capture = match s.capture {
        CaptureCheck::Exact => "exact".to_string(),
        CaptureCheck::Grid { rate_hz } => format!("grid{rate_hz}"),
    };
    let family = match s.link_family {
        LinkFamily::CycleRate(nu) => format!("cycle{}", nu.get()),
        LinkFamily::OutageRate(l) => format!("outage{}", 1.0 / l.get()),
        other => format!("{other:?}"),
    };
    format!(
        "{}/{}/{}/{}/{}/{capture}/{family}/after{}",
        s.autonomy.name(),
        s.lost_link.name(),
        s.arrival.name(),
        station_name(s.station),
        method_name(s.method),
        s.fly_after_completion_s
    )
}

fn matrix_settings() -> Vec<SimSettings> {
    let mut out = Vec::new();
    let stations = [
        Station::Continuous,
        sampled(
            Jitter::Uniform {
                half_width_s: 0.005,
            },
            OvertakingRule::DropStale,
        ),
    ];
    let methods = [Method::default(), Method::Rk4 { h_s: 1.0 / 240.0 }];
    for autonomy in [
        Autonomy::RemotePilot,
        Autonomy::RemoteAutopilot,
        Autonomy::Onboard,
    ] {
        for lost_link in [
            LostLinkPolicy::ZeroCommands,
            LostLinkPolicy::HoldLast,
            LostLinkPolicy::LevelHold,
        ] {
            for arrival in [ArrivalRule::Paper, ArrivalRule::Packet] {
                for station in stations {
                    for method in methods {
                        out.push(SimSettings {
                            autonomy,
                            lost_link,
                            arrival,
                            station,
                            method,
                            ..SimSettings::default()
                        });
                    }
                }
            }
        }
    }
    out
}

/// Settings outside the matrix that the event loop treats differently.
fn extra_settings() -> Vec<SimSettings> {
    let base = SimSettings::default();
    let ra = SimSettings {
        autonomy: Autonomy::RemoteAutopilot,
        ..base
    };
    vec![
        SimSettings {
            capture: CaptureCheck::Grid { rate_hz: 30.0 },
            ..base
        },
        SimSettings::aerobench(),
        SimSettings {
            fly_after_completion_s: 5.0,
            ..ra
        },
        SimSettings {
            link_family: LinkFamily::mean_outage(2.0).unwrap(),
            lost_link: LostLinkPolicy::LevelHold,
            ..base
        },
        SimSettings {
            station: sampled(Jitter::TruncatedNormal { sd_s: 0.01 }, OvertakingRule::Fifo),
            ..base
        },
        SimSettings {
            station: sampled(
                Jitter::Uniform { half_width_s: 0.02 },
                OvertakingRule::DeliverOutOfOrder,
            ),
            arrival: ArrivalRule::Packet,
            ..ra
        },
        SimSettings {
            station: Station::Sampled(SampledStation {
                lost_link_timeout_s: Some(0.2),
                ..SampledStation::at(20.0)
            }),
            arrival: ArrivalRule::Packet,
            lost_link: LostLinkPolicy::HoldLast,
            ..base
        },
        SimSettings {
            method: Method::Dopri5 {
                rtol: 1e-6,
                atol: 1e-6,
                h_max_s: 0.1,
            },
            ..base
        },
    ]
}

fn cases() -> Vec<Case> {
    let mut cases = Vec::new();
    let mut push = |mission: &'static str,
                    settings: SimSettings,
                    (p_a, eps, sample): (f64, f64, u64),
                    split: (f64, f64),
                    trajectory: bool| {
        let (up, down) = (split.0 * eps, split.1 * eps);
        cases.push(Case {
            name: format!(
                "{mission}/{}/pa{p_a}/up{up}/down{down}/s{sample}{}",
                settings_name(&settings),
                if trajectory { "/traj" } else { "" }
            ),
            mission,
            settings,
            p_a,
            eps_up_s: up,
            eps_down_s: down,
            sample,
            trajectory,
        });
    };
    let matrix = matrix_settings();
    for mission in MISSIONS {
        for (k, s) in matrix.iter().enumerate() {
            for (j, &point) in POINTS.iter().enumerate() {
                // A trajectory hash for one point of every eighth setting.
                let traj = j == 1 && k % 8 == 0;
                push(mission, *s, point, (1.0, 1.0), traj);
            }
        }
        for s in extra_settings() {
            for &point in &POINTS[1..] {
                push(mission, s, point, (1.0, 1.0), false);
            }
        }
        for split in [(1.0, 0.0), (0.0, 1.0)] {
            push(mission, SimSettings::default(), POINTS[2], split, false);
        }
    }
    cases
}

/// 64-bit FNV-1a over the bits of every number of the trajectory.
fn trajectory_hash(t: &Trajectory) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: u64| {
        for b in v.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for r in &t.rows {
        eat(r.t_s.to_bits());
        for v in
            r.x.iter()
                .chain(&r.integrators)
                .chain(&r.references)
                .chain(&r.control)
        {
            eat(v.to_bits());
        }
        eat(u64::from(r.link_on));
        eat(r.target as u64);
    }
    eat(t.rows.len() as u64);
    h
}

fn bits(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

/// The case's line: every summary field as bits, the waypoint times and the
/// trajectory hash.
fn fly_case(case: &Case) -> String {
    let mission = Mission::preset(case.mission).unwrap();
    let mut sim = Simulator::new(&mission, case.settings).unwrap();
    let rates = case
        .settings
        .link_family
        .with_availability(case.p_a)
        .unwrap();
    let link = MarkovLink::new(rates, StartState::On);
    let mut traj = case.trajectory.then(|| Trajectory::new(30.0));
    #[allow(
        clippy::float_cmp,
        reason = "one-way cases are built with one side exactly 0"
    )]
    let one_way = case.eps_up_s != case.eps_down_s;
    let s: RunSummary = if case.trajectory || one_way {
        sim.fly_link(
            &link,
            case.eps_up_s,
            case.eps_down_s,
            SEED,
            case.sample,
            traj.as_mut(),
        )
        .unwrap()
    } else {
        sim.fly(case.p_a, case.eps_up_s, SEED, case.sample).unwrap()
    };
    let outcome = match s.outcome {
        Outcome::Success { completion_time_s } => format!("success {}", bits(completion_time_s)),
        Outcome::Failure { reason, time_s } => format!("failure {reason:?} {}", bits(time_s)),
    };
    let mut line = format!(
        "{outcome} | wp {} | miss {} | closing {} | on {} | acc {} rej {} evals {} redone {} corr {} search {} | times",
        s.waypoints_captured,
        bits(s.closest_miss_ft),
        bits(s.min_capture_closing_speed_ftps),
        bits(s.link_on_fraction),
        s.steps_accepted,
        s.steps_rejected,
        s.rhs_evaluations,
        s.steps_redone,
        s.corrector_passes,
        s.event_search_evaluations,
    );
    for t in sim.waypoint_times_s() {
        let _ = write!(line, " {}", bits(*t));
    }
    if let Some(t) = &traj {
        let _ = write!(line, " | traj {} {:016x}", t.rows.len(), trajectory_hash(t));
    }
    line
}

fn read_golden() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(golden_path()).unwrap_or_else(|e| {
        panic!(
            "cannot read {}: {e} (generate it with RPAS_BLESS_GOLDEN=1)",
            golden_path().display()
        )
    });
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| l.split_once('\t'))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// Flies the cases on all cores; results in case order.
fn fly_all(cases: &[&Case]) -> Vec<String> {
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out = std::sync::Mutex::new(vec![String::new(); cases.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(case) = cases.get(k) else { break };
                    let line = fly_case(case);
                    out.lock().unwrap()[k] = line;
                }
            });
        }
    });
    out.into_inner().unwrap()
}

#[test]
fn the_simulator_is_pinned_bit_for_bit() {
    let all = cases();
    let bless = std::env::var_os("RPAS_BLESS_GOLDEN").is_some();
    let stride = if cfg!(debug_assertions) && !bless {
        9
    } else {
        1
    };
    let chosen: Vec<&Case> = all.iter().step_by(stride).collect();
    let lines = fly_all(&chosen);
    if bless {
        let mut text = String::from(
            "# Bit-level golden results of the simulator (tests/it/golden_bits.rs).\n\
             # Regenerate only for a change that must move bits:\n\
             # RPAS_BLESS_GOLDEN=1 cargo test --release -p mission-sim --test it golden_bits\n\
             # One line per case: name TAB outcome | counters | waypoint times (| trajectory hash).\n",
        );
        for (case, line) in chosen.iter().zip(&lines) {
            let _ = writeln!(text, "{}\t{line}", case.name);
        }
        std::fs::write(golden_path(), text).unwrap();
        println!(
            "wrote {} cases to {}",
            chosen.len(),
            golden_path().display()
        );
        return;
    }
    let golden = read_golden();
    assert_eq!(
        golden.len(),
        all.len(),
        "the golden file has {} cases, the matrix {}: regenerate it (see the module docs)",
        golden.len(),
        all.len()
    );
    let mut bad = Vec::new();
    for (case, line) in chosen.iter().zip(&lines) {
        match golden.get(&case.name) {
            Some(want) if want == line => {}
            Some(want) => bad.push(format!("{}\n  want {want}\n  got  {line}", case.name)),
            None => bad.push(format!("{}: not in the golden file", case.name)),
        }
    }
    println!("{} of {} cases flown and compared", chosen.len(), all.len());
    assert!(
        bad.is_empty(),
        "{} of {} cases differ:\n{}",
        bad.len(),
        chosen.len(),
        bad.iter().take(10).cloned().collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn case_names_are_unique() {
    let all = cases();
    let names: std::collections::BTreeSet<&str> = all.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names.len(), all.len());
}
