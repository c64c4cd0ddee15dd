//! Settings of the simulator: where the link sits, what happens when it is
//! lost, which instants must be "on", integration and capture options.

use commlink::OvertakingRule;
use rcp_metrics::{LinkFamily, Named};

use crate::SimError;
use crate::integrate::Method;

/// How much autonomy is on board: which part of the controller runs on the
/// remote pilot station, behind the link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Autonomy {
    /// The station runs the whole controller (waypoint autopilot, LQR inner
    /// loop and its three integrators) on the downlinked state and
    /// measurements and sends throttle and surface commands up; nothing
    /// stabilizes the aircraft on board. The paper's configuration and the
    /// default.
    #[default]
    RemotePilot,
    /// The station runs only the waypoint autopilot on the downlinked state
    /// and sends `[Nz_ref, ps_ref, Ny_r_ref, throttle]` up; the inner loop
    /// runs on board, undelayed.
    RemoteAutopilot,
    /// Everything on board; the link carries nothing that matters.
    Onboard,
}

impl Autonomy {
    /// The name used in mission files, flags and output.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::RemotePilot => "remote-pilot",
            Self::RemoteAutopilot => "remote-autopilot",
            Self::Onboard => "onboard",
        }
    }
}

impl Named for Autonomy {
    const ALL: &'static [Self] = &[Self::RemotePilot, Self::RemoteAutopilot, Self::Onboard];

    fn name(self) -> &'static str {
        self.name()
    }
}

/// What the on-board side applies while no command arrives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LostLinkPolicy {
    /// The paper's `u(t) = X(t) u(t - 2 eps)`: whatever crosses the link
    /// becomes 0. With [`Autonomy::RemotePilot`] that is throttle 0 and all
    /// surfaces at 0 deg; with [`Autonomy::RemoteAutopilot`] the three
    /// references go to 0 and the throttle reference is held. The default.
    #[default]
    ZeroCommands,
    /// Keep the last command received.
    HoldLast,
    /// An on-board fallback holds wings level, and the altitude and airspeed
    /// of the instant the link was lost (the benchmark autopilot's "Done"
    /// law on those targets), flown by an on-board LQR inner loop whose
    /// integrators start at 0 at each loss.
    LevelHold,
}

impl LostLinkPolicy {
    /// The name used in mission files, flags and output.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::ZeroCommands => "zero-commands",
            Self::HoldLast => "hold-last",
            Self::LevelHold => "level-hold",
        }
    }
}

impl Named for LostLinkPolicy {
    const ALL: &'static [Self] = &[Self::ZeroCommands, Self::HoldLast, Self::LevelHold];

    fn name(self) -> &'static str {
        self.name()
    }
}

/// Which instants must be "on" for a command to arrive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ArrivalRule {
    /// The paper's rule: the link state `X(t)` at the application instant
    /// `t`. The default.
    #[default]
    Paper,
    /// The packet rule: the link was on when the telemetry was sent down
    /// (`t - eps_up - eps_down`) and when the command was sent up
    /// (`t - eps_up`).
    Packet,
}

impl ArrivalRule {
    /// The name used in mission files, flags and output.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Packet => "packet",
        }
    }
}

impl Named for ArrivalRule {
    const ALL: &'static [Self] = &[Self::Paper, Self::Packet];

    fn name(self) -> &'static str {
        self.name()
    }
}

/// How waypoint captures are detected.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum CaptureCheck {
    /// Located exactly (to about 1e-12 s) on the true aircraft state: the
    /// first instant the slant range drops below the capture range. The
    /// default.
    #[default]
    Exact,
    /// Checked only at the grid instants `k / rate_hz`, as the benchmark does
    /// at its 30 Hz output samples.
    Grid {
        /// Grid rate, Hz.
        rate_hz: f64,
    },
}

/// Latency jitter of the sampled station's frames: each frame's one-way
/// latency is drawn around the nominal latency `eps` of its direction (from
/// `commlink::LatencyModel`, one draw per frame on the sample's
/// `Substream::UPLINK` / `Substream::DOWNLINK` streams).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Jitter {
    /// Every frame takes exactly `eps`. The default.
    #[default]
    None,
    /// Uniform on `[max(0, eps - half_width_s), eps + half_width_s]` (s).
    Uniform {
        /// Half-width of the interval, s.
        half_width_s: f64,
    },
    /// A normal of mean `eps` and standard deviation `sd_s` (s), truncated
    /// to `[max(0, eps - 3 sd_s), eps + 3 sd_s]`.
    TruncatedNormal {
        /// Standard deviation, s.
        sd_s: f64,
    },
}

impl Jitter {
    /// The name used in flags and output.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Uniform { .. } => "uniform",
            Self::TruncatedNormal { .. } => "normal",
        }
    }

    /// The jitter's width parameter (s): the half-width or the standard
    /// deviation, 0 for none.
    #[must_use]
    pub const fn width_s(self) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Uniform { half_width_s } => half_width_s,
            Self::TruncatedNormal { sd_s } => sd_s,
        }
    }

    /// The latency model of one direction with nominal latency `eps_s` (s).
    ///
    /// # Errors
    /// [`SimError::Setting`] if the model cannot be built (a width that is
    /// not finite).
    pub fn latency_model(self, eps_s: f64) -> Result<commlink::LatencyModel, SimError> {
        use commlink::LatencyModel;
        let bad = |_| SimError::Setting {
            field: "jitter_s",
            value: self.width_s(),
            allowed: "finite and in [0, 1] s",
        };
        match self {
            Self::None => LatencyModel::constant(eps_s).map_err(bad),
            Self::Uniform { half_width_s } => {
                LatencyModel::uniform((eps_s - half_width_s).max(0.0), eps_s + half_width_s)
                    .map_err(bad)
            }
            Self::TruncatedNormal { sd_s } if sd_s > 0.0 => {
                LatencyModel::truncated_normal(commlink::TruncatedNormal {
                    mean_s: eps_s,
                    sd_s,
                    min_s: (eps_s - 3.0 * sd_s).max(0.0),
                    max_s: eps_s + 3.0 * sd_s,
                })
                .map_err(bad)
            }
            Self::TruncatedNormal { .. } => LatencyModel::constant(eps_s).map_err(bad),
        }
    }
}

/// A station that runs at a frame rate: telemetry frames are sampled on
/// board at `t_k = k / frame_rate_hz`, each frame crosses the link as a
/// packet through a `commlink::PacketChannel` (downlink, then the station's
/// command frame uplink), and the on-board receiver holds the last command
/// frame that arrived (zero-order hold). See `docs/simulator.md`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampledStation {
    /// Frame rate, Hz.
    pub frame_rate_hz: f64,
    /// Latency jitter of each frame, both directions.
    pub jitter: Jitter,
    /// What happens to a frame overtaken by a newer one (possible with
    /// jitter). By default, this is [`OvertakingRule::DropStale`].
    pub overtaking: OvertakingRule,
    /// Under [`ArrivalRule::Packet`], the on-board side declares the link
    /// lost when no command frame has arrived for this long (s); `None`: the
    /// default `1.5 / frame_rate_hz` plus the spread of the round-trip
    /// latency (so that a single lost frame trips it, and jitter alone
    /// never does).
    pub lost_link_timeout_s: Option<f64>,
}

impl SampledStation {
    /// A station at `frame_rate_hz` (Hz), no jitter, default timeout.
    #[must_use]
    pub const fn at(frame_rate_hz: f64) -> Self {
        Self {
            frame_rate_hz,
            jitter: Jitter::None,
            overtaking: OvertakingRule::DropStale,
            lost_link_timeout_s: None,
        }
    }
}

/// How the remote pilot station runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Station {
    /// The paper's: the station's controller is a continuous function of
    /// the delayed measurements, with constant latencies. The default.
    #[default]
    Continuous,
    /// Frames at a frame rate through packet channels.
    Sampled(SampledStation),
}

impl Station {
    /// The name used in flags and output.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Continuous => "continuous",
            Self::Sampled(_) => "sampled",
        }
    }
}

/// The settings of a [`crate::Simulator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Where the link sits. By default, this is [`Autonomy::RemotePilot`].
    pub autonomy: Autonomy,
    /// What the aircraft does while the link is off. By default, this is
    /// [`LostLinkPolicy::ZeroCommands`].
    pub lost_link: LostLinkPolicy,
    /// Which instants must be on. By default, this is [`ArrivalRule::Paper`].
    pub arrival: ArrivalRule,
    /// How the station runs. By default, this is [`Station::Continuous`].
    pub station: Station,
    /// The integrator. By default, this is [`Method::default`]
    /// (Dormand-Prince, `rtol = atol = 3e-9`).
    pub method: Method,
    /// Capture detection. By default, this is [`CaptureCheck::Exact`].
    pub capture: CaptureCheck,
    /// How `P_A` maps to link rates. By default, this is the paper's
    /// `lambda_on + lambda_off = 1/s` ([`LinkFamily::paper`]).
    pub link_family: LinkFamily,
    /// Keep flying this long after the last capture (the benchmark flies
    /// 5 s more); the outcome does not depend on it unless the aircraft
    /// leaves the envelope or the airspace meanwhile. By default, this is 0.
    pub fly_after_completion_s: f64,
    /// Most integrator steps (accepted or rejected) per run before the run
    /// ends as [`crate::FailureReason::StepLimit`]. By default, this is
    /// 2,000,000.
    pub max_steps: u64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            autonomy: Autonomy::RemotePilot,
            lost_link: LostLinkPolicy::ZeroCommands,
            arrival: ArrivalRule::Paper,
            station: Station::Continuous,
            method: Method::default(),
            capture: CaptureCheck::Exact,
            link_family: LinkFamily::paper(),
            fly_after_completion_s: 0.0,
            max_steps: 2_000_000,
        }
    }
}

impl SimSettings {
    /// The benchmark-compatible settings (`--compat aerobench`): everything
    /// on board, capture on the 30 Hz grid, 5 s flown after the last capture,
    /// tight Dormand-Prince.
    #[must_use]
    pub fn aerobench() -> Self {
        Self {
            autonomy: Autonomy::Onboard,
            capture: CaptureCheck::Grid { rate_hz: 30.0 },
            fly_after_completion_s: 5.0,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::Setting`] naming the field and the allowed range.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |field: &'static str, value: f64, allowed: &'static str| {
            Err(SimError::Setting {
                field,
                value,
                allowed,
            })
        };
        match self.method {
            Method::Rk4 { h_s } => {
                if !(h_s > 0.0 && h_s <= 1.0) {
                    return bad("h_s", h_s, "in (0, 1] s");
                }
            }
            Method::Dopri5 {
                rtol,
                atol,
                h_max_s,
            } => {
                if !(1e-14..=1e-1).contains(&rtol) {
                    return bad("rtol", rtol, "in [1e-14, 0.1]");
                }
                if !(1e-14..=1e-1).contains(&atol) {
                    return bad("atol", atol, "in [1e-14, 0.1]");
                }
                if !(h_max_s > 0.0 && h_max_s <= 10.0) {
                    return bad("h_max_s", h_max_s, "in (0, 10] s");
                }
            }
        }
        if let CaptureCheck::Grid { rate_hz } = self.capture
            && !(rate_hz > 0.0 && rate_hz <= 10_000.0)
        {
            return bad("capture_grid_hz", rate_hz, "in (0, 10000] Hz");
        }
        if !(0.0..=3600.0).contains(&self.fly_after_completion_s) {
            return bad(
                "fly_after_completion_s",
                self.fly_after_completion_s,
                "in [0, 3600] s",
            );
        }
        if let Station::Sampled(st) = self.station {
            if !(st.frame_rate_hz > 0.0 && st.frame_rate_hz <= 1000.0) {
                return bad("frame_rate_hz", st.frame_rate_hz, "in (0, 1000] Hz");
            }
            let w = st.jitter.width_s();
            if !(0.0..=1.0).contains(&w) {
                return bad("jitter_s", w, "in [0, 1] s");
            }
            if let Some(to) = st.lost_link_timeout_s
                && !(to > 0.0 && to <= 60.0)
            {
                return bad("lost_link_timeout_s", to, "in (0, 60] s");
            }
        }
        if self.max_steps == 0 {
            return bad("max_steps", 0.0, "at least 1");
        }
        Ok(())
    }
}
