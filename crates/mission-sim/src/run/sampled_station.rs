//! The sampled station: a station that runs at a frame rate.
//!
//! Telemetry frames are sampled on board at `t_k = k / frame_rate_hz` (the
//! 13 states and the measured `(Nz, ps, Ny + r)`) and cross the downlink as
//! packets through a `commlink::PacketChannel`; the station processes them
//! in arrival order (advancing its target when a frame shows the capture,
//! computing the references and, under remote piloting, its rectangle-rule
//! integrators and the saturated command) and sends a command frame up at
//! the telemetry's arrival instant; the on-board receiver holds the last
//! command frame that arrived (zero-order hold, [`CommandFrame`]).
//!
//! Each frame's latency is drawn from the sample's `UPLINK`/`DOWNLINK`
//! substreams. Under the paper's rule every frame flies and the mask acts
//! at application; under the packet rule the link decides per frame, and
//! the on-board side declares the link lost when no command frame has
//! arrived for the lost-link timeout.
//!
//! Its stops: the telemetry instants, the frames' arrivals and the timeout.
//!
//! The station drives the on-board side through [`Onboard`] (implemented by
//! the closed loop): it samples telemetry there and hands it command frames.

use commlink::{ChannelSettings, DeliveryRule, LinkTrace, PacketChannel, SampleRng};
use f16_control::References;
use f16_dynamics::{ControlVector, NUM_STATES, StateVector};

use super::plant::Plant;
use super::state::{N_INTEGRATORS, Now};
use super::stops::{Stop, StopKind};
use crate::{Autonomy, Guidance, SampledStation, SimError};

/// First of the measured `(Nz, ps, Ny + r)` in a telemetry frame, after
/// the 13 aircraft states.
const MEASURED: usize = NUM_STATES;
/// Numbers in a telemetry frame: the 13 states and the measured
/// `(Nz, ps, Ny + r)` (one per integrator).
pub(crate) const TELEMETRY: usize = MEASURED + N_INTEGRATORS;
/// First of the references `[Nz, ps, Ny + r, throttle]` in a command frame,
/// after the 4 channels of the command `[throttle, elevator, aileron,
/// rudder]`.
const COMMAND_REFS: usize = 4;
/// First of the station's integrators in a command frame, after the 4
/// references.
const COMMAND_INTEGRATORS: usize = COMMAND_REFS + 4;
/// Numbers in a command frame: the command, the references and the
/// station's integrators.
const COMMAND: usize = COMMAND_INTEGRATORS + N_INTEGRATORS;

/// The on-board side of the loop, as the sampled station drives it.
pub(crate) trait Onboard {
    /// The telemetry frame sampled at `now` with the command held just
    /// before (see [`telemetry_frame`]).
    fn telemetry(&mut self, now: &Now) -> [f64; TELEMETRY];
    /// The on-board receiver takes a command frame: it holds it from now.
    fn receive(&mut self, frame: CommandFrame);
}

/// A telemetry frame: the aircraft states `x` and the measured
/// `(Nz, ps, Ny + r)`.
#[inline]
pub(crate) fn telemetry_frame(x: &StateVector, measured: [f64; N_INTEGRATORS]) -> [f64; TELEMETRY] {
    let mut frame = [0.0; TELEMETRY];
    frame[..MEASURED].copy_from_slice(x);
    frame[MEASURED..].copy_from_slice(&measured);
    frame
}

/// The sampled station's channels, allocated once per simulator.
#[derive(Debug, Clone)]
pub(crate) struct Frames {
    down: PacketChannel<TELEMETRY>,
    up: PacketChannel<COMMAND>,
    /// Largest number of frames the channels hold in flight.
    capacity: usize,
}

/// Frames the channels hold in flight, each way, at `frame_rate_hz`: room
/// for latencies up to 2 s.
fn frame_capacity(frame_rate_hz: f64) -> usize {
    let n = (frame_rate_hz * 2.0).ceil() + 4.0;
    if n.is_finite() && n > 0.0 && n < 1e7 {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "checked finite, positive and small just above"
        )]
        {
            n as usize
        }
    } else {
        8
    }
}

impl Frames {
    /// The channels of a station at `st.frame_rate_hz`, with room for
    /// latencies up to 2 s each way.
    ///
    /// # Errors
    /// [`SimError::Link`] if a channel cannot be built.
    pub(crate) fn new(st: &SampledStation) -> Result<Self, SimError> {
        let capacity = frame_capacity(st.frame_rate_hz);
        let ch = ChannelSettings {
            overtaking: st.overtaking,
            max_in_flight: capacity,
            delivery: DeliveryRule::OnAtSend,
            ..ChannelSettings::default()
        };
        Ok(Self {
            down: PacketChannel::new(ch)?,
            up: PacketChannel::new(ch)?,
            capacity,
        })
    }

    /// Empties the channels and sets their latencies for a run, checking
    /// that the largest draws fit the buffers.
    ///
    /// # Errors
    /// [`SimError::Setting`] naming the latency that does not fit.
    pub(crate) fn prepare(
        &mut self,
        st: &SampledStation,
        eps_up_s: f64,
        eps_down_s: f64,
    ) -> Result<(), SimError> {
        let up = st.jitter.latency_model(eps_up_s)?;
        let down = st.jitter.latency_model(eps_down_s)?;
        for (field, model) in [("eps_up_s", up), ("eps_down_s", down)] {
            let hi = model.bounds_s().1;
            #[allow(clippy::cast_precision_loss, reason = "a small buffer length")]
            let capacity = self.capacity as f64;
            if st.frame_rate_hz * hi + 2.0 > capacity {
                return Err(SimError::Setting {
                    field,
                    value: hi,
                    allowed: "at most 2 s (largest draw, jitter included) with the sampled station",
                });
            }
        }
        self.up.reset();
        self.down.reset();
        self.up.set_latency(up);
        self.down.set_latency(down);
        Ok(())
    }
}

/// The command frame the on-board receiver holds.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CommandFrame {
    /// The surface and throttle command (remote piloting).
    pub(crate) u: ControlVector,
    /// The references it was computed for.
    pub(crate) refs: References,
    /// The station's integrators then.
    pub(crate) e: [f64; N_INTEGRATORS],
    /// When it arrived, s.
    pub(crate) arrival_s: f64,
}

impl CommandFrame {
    /// The frame whose payload `p` arrived at `arrival_s`.
    fn from_payload(p: &[f64; COMMAND], arrival_s: f64) -> Self {
        Self {
            u: [p[0], p[1], p[2], p[3]],
            refs: References {
                nz_g: p[COMMAND_REFS],
                ps_radps: p[COMMAND_REFS + 1],
                ny_r: p[COMMAND_REFS + 2],
                throttle: p[COMMAND_REFS + 3],
            },
            e: [
                p[COMMAND_INTEGRATORS],
                p[COMMAND_INTEGRATORS + 1],
                p[COMMAND_INTEGRATORS + 2],
            ],
            arrival_s,
        }
    }
}

/// The station's own state.
#[derive(Debug, Clone, Copy)]
struct StationState {
    /// Integrators (remote piloting), rectangle rule over frames.
    e: [f64; N_INTEGRATORS],
    /// Sample time of the last frame processed (s), NaN before the first.
    last_sample_s: f64,
    /// The waypoint the station flies to.
    target: usize,
}

impl StationState {
    /// The station's work on one telemetry frame (sampled at `sent_s`):
    /// advance its target if the frame shows the capture, compute the
    /// references, and under remote piloting update its integrators by the
    /// rectangle rule and compute the saturated command.
    fn process<G: Guidance>(
        &mut self,
        plant: &Plant<G>,
        frame: &[f64; TELEMETRY],
        sent_s: f64,
    ) -> [f64; COMMAND] {
        let mut x = [0.0; NUM_STATES];
        x.copy_from_slice(&frame[..NUM_STATES]);
        if self.target < plant.waypoints.len()
            && plant.slant_ft(self.target, &frame[..NUM_STATES]) < plant.capture_range_ft
        {
            self.target += 1;
        }
        let refs = plant.guidance.references(self.target, &x);
        let mut out = [0.0; COMMAND];
        if plant.settings.autonomy == Autonomy::RemotePilot {
            let dt = if self.last_sample_s.is_nan() {
                0.0
            } else {
                (sent_s - self.last_sample_s).max(0.0)
            };
            self.e[0] += dt * (frame[MEASURED] - refs.nz_g);
            self.e[1] += dt * (frame[MEASURED + 1] - refs.ps_radps);
            self.e[2] += dt * (frame[MEASURED + 2] - refs.ny_r);
            let u = plant.llc.control(&x, &self.e, &refs);
            out[..COMMAND_REFS].copy_from_slice(&u);
        }
        self.last_sample_s = sent_s;
        out[COMMAND_REFS..COMMAND_INTEGRATORS].copy_from_slice(&refs.to_array());
        out[COMMAND_INTEGRATORS..].copy_from_slice(&self.e);
        out
    }
}

/// The sampled station of one run.
pub(crate) struct SampledRun<'a> {
    frames: Frames,
    /// Latency streams: uplink, downlink.
    rngs: [SampleRng; 2],
    station: StationState,
    /// A link that is always on: the channels under the paper's rule,
    /// where the mask acts at application instead.
    always_on: &'a LinkTrace,
    /// Under the packet rule the link decides per frame, and the on-board
    /// side times out.
    packet: bool,
    period_s: f64,
    timeout_s: f64,
    /// The smallest downlink latency: frames arriving by `t + min_down`
    /// can be processed at `t` (no later frame overtakes them).
    min_down_s: f64,
    /// The largest round trip: before the first command frame can arrive
    /// the pre-history holds.
    first_arrival_s: f64,
    /// The index of the next telemetry frame.
    next_frame_k: f64,
}

impl<'a> SampledRun<'a> {
    /// The station `st` of a run over `frames` (prepared for the run's
    /// latencies), with the sample's latency streams `rngs` (uplink,
    /// downlink); `packet` under the packet rule.
    pub(crate) fn new(
        st: &SampledStation,
        frames: Frames,
        rngs: [SampleRng; 2],
        always_on: &'a LinkTrace,
        packet: bool,
    ) -> Self {
        let (ulo, uhi) = frames.up.settings().latency.bounds_s();
        let (dlo, dhi) = frames.down.settings().latency.bounds_s();
        let period_s = 1.0 / st.frame_rate_hz;
        let timeout_s = st
            .lost_link_timeout_s
            .unwrap_or(1.5 * period_s + (uhi + dhi - ulo - dlo));
        Self {
            frames,
            rngs,
            station: StationState {
                e: [0.0; 3],
                last_sample_s: f64::NAN,
                target: 0,
            },
            always_on,
            packet,
            period_s,
            timeout_s,
            min_down_s: dlo,
            first_arrival_s: uhi + dhi,
            next_frame_k: 0.0,
        }
    }

    /// The frame channels, handed back at the run's end.
    pub(crate) fn into_frames(self) -> Frames {
        self.frames
    }

    /// When the first command frame can arrive, s.
    pub(crate) const fn first_arrival_s(&self) -> f64 {
        self.first_arrival_s
    }

    /// Whether the channels decide arrivals (the packet rule).
    pub(crate) const fn frames_decide(&self) -> bool {
        self.packet
    }

    /// Under the packet rule, when the link is declared lost if no command
    /// frame arrives after `frame`.
    pub(crate) fn lost_at_s(&self, frame: &CommandFrame) -> Option<f64> {
        self.packet.then_some(frame.arrival_s + self.timeout_s)
    }

    /// `stop`, or the station's next stop after `t` if earlier: the next
    /// telemetry instant, a frame's arrival, the lost-link timeout.
    pub(crate) fn next_stop(&self, stop: Stop, t: f64, frame: &CommandFrame) -> Stop {
        let mut stop = stop
            .or_earlier(self.next_frame_k * self.period_s, StopKind::TelemetryFrame)
            .or_earlier_opt(self.frames.up.next_arrival_s(), StopKind::FrameArrival)
            .or_earlier_opt(self.frames.down.next_arrival_s(), StopKind::FrameArrival);
        if let Some(lost_at) = self.lost_at_s(frame)
            && lost_at > t
        {
            stop = stop.or_earlier(lost_at, StopKind::LostLinkTimeout);
        }
        stop
    }

    /// The station's events at `now.t`, in this order until nothing more
    /// happens: the telemetry frame due at `t` is sampled (with the command
    /// held just before `t`) and sent down; the station processes, in
    /// arrival order, every telemetry frame arriving by `t + min_down` and
    /// sends its command frame up at the telemetry's arrival instant;
    /// command frames arriving by `t` are handed to the on-board receiver
    /// `onboard` (of the plant `plant`). Returns whether the held command
    /// changed.
    pub(crate) fn events<G: Guidance>(
        &mut self,
        plant: &Plant<G>,
        onboard: &mut impl Onboard,
        trace: &LinkTrace,
        now: &Now,
    ) -> bool {
        let t = now.t;
        let mut changed = false;
        // Under the paper's rule every frame flies; the mask acts at
        // application. Under the packet rule the link decides per frame.
        let mut link = if self.packet {
            trace.cursor_at(t)
        } else {
            self.always_on.cursor()
        };
        loop {
            let mut progressed = false;
            if self.next_frame_k * self.period_s <= t {
                let frame = onboard.telemetry(now);
                // The buffers are sized for the latencies (checked at the
                // start of the run): a full buffer cannot happen; a lost
                // send is a lost frame.
                let _ = self
                    .frames
                    .down
                    .send(t, frame, &mut link, &mut self.rngs[1]);
                self.next_frame_k += 1.0;
                progressed = true;
            }
            while let Some(a) = self.frames.down.next_arrival_s() {
                if a > t + self.min_down_s {
                    break;
                }
                let before = self.frames.down.held().map(|h| h.sent_s);
                let Some(held) = self.frames.down.poll(a).copied() else {
                    continue;
                };
                #[allow(clippy::float_cmp, reason = "identity of the held frame")]
                if before == Some(held.sent_s) {
                    continue;
                }
                let cmd = self.station.process(plant, &held.payload, held.sent_s);
                let _ = self.frames.up.send(a, cmd, &mut link, &mut self.rngs[0]);
                progressed = true;
            }
            if self.frames.up.next_arrival_s().is_some_and(|a| a <= t) {
                if let Some(h) = self.frames.up.poll(t).copied() {
                    onboard.receive(CommandFrame::from_payload(&h.payload, t));
                    changed = true;
                }
                progressed = true;
            }
            if !progressed {
                return changed;
            }
        }
    }
}
