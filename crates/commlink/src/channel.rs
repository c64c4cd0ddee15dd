//! A packet channel over a sampled link, and its zero-order-hold receiver.

use std::collections::VecDeque;

use crate::error::{LinkError, Result, seconds};
use crate::latency::{LatencyModel, OvertakingRule};
use crate::seed::SampleRng;
use crate::trace::TraceCursor;

/// When the link lets a message through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DeliveryRule {
    /// The link is on at the send instant `t_k` (the paper's simulation,
    /// where the mask `X(t)` multiplies the command). The default.
    #[default]
    OnAtSend,
    /// The link is on for the whole interval `[t_k, t_k + tau_msg + eps]`,
    /// the event whose probability for a random `t_k` is the
    /// communicability `P_comm = P_A exp(-lambda_off (tau_msg + eps))`.
    OnForWholeMessage,
}

/// The settings of a [`PacketChannel`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSettings {
    /// The one-way latency `eps` of each message. By default zero.
    pub latency: LatencyModel,
    /// The transaction time `tau_msg = S_bits / R_bitrate` (s); see
    /// `rcp_metrics::transaction_time`. By default 0.
    pub tau_msg_s: f64,
    /// When the link lets a message through. By default
    /// [`DeliveryRule::OnAtSend`].
    pub delivery: DeliveryRule,
    /// What happens to overtaken messages. By default
    /// [`OvertakingRule::DropStale`].
    pub overtaking: OvertakingRule,
    /// The most messages in flight at once (sent, not yet arrived); the
    /// buffer is allocated once. By default 256.
    pub max_in_flight: usize,
}

impl Default for ChannelSettings {
    fn default() -> Self {
        Self {
            latency: LatencyModel::default(),
            tau_msg_s: 0.0,
            delivery: DeliveryRule::OnAtSend,
            overtaking: OvertakingRule::DropStale,
            max_in_flight: 256,
        }
    }
}

/// A message held by the receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Received<const N: usize> {
    /// The payload, e.g. the four F-16 control inputs.
    pub payload: [f64; N],
    /// Its send time `t_k` (s).
    pub sent_s: f64,
    /// Its arrival time `t_k + tau_msg + eps` (s), after any FIFO hold-back.
    pub arrival_s: f64,
}

impl<const N: usize> Received<N> {
    /// The age of the held message at `now_s`: `now_s - t_k` (s).
    #[must_use]
    pub fn age_s(&self, now_s: f64) -> f64 {
        now_s - self.sent_s
    }
}

/// The fate of one sent message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SendOutcome {
    /// In flight; the receiver gets it at `arrival_s` (s).
    Scheduled {
        /// Arrival time (s).
        arrival_s: f64,
    },
    /// Lost: the link did not satisfy the [`DeliveryRule`].
    Lost,
}

/// Counters of a [`PacketChannel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChannelStats {
    /// Messages sent.
    pub sent: u64,
    /// Messages lost to the link.
    pub lost: u64,
    /// Messages that arrived and were taken by the receiver.
    pub delivered: u64,
    /// Messages that arrived after a newer one and were discarded
    /// ([`OvertakingRule::DropStale`]).
    pub dropped_stale: u64,
}

/// Messages of `N` numbers sent at times `t_k` over a sampled link, each
/// arriving at `t_k + tau_msg + eps_k` (eps drawn from the latency model)
/// if the link allows it, and a zero-order-hold receiver that keeps the last
/// delivered message and knows its age.
///
/// Call [`PacketChannel::send`] at non-decreasing times and
/// [`PacketChannel::poll`] at the receiver's times. After
/// [`PacketChannel::new`] nothing allocates. One latency is drawn per sent
/// message, lost or not, so the latency stream does not depend on the link.
#[derive(Debug, Clone)]
pub struct PacketChannel<const N: usize> {
    settings: ChannelSettings,
    /// In-flight messages, sorted by arrival time (ties in send order).
    in_flight: VecDeque<Received<N>>,
    held: Option<Received<N>>,
    last_send_s: f64,
    last_arrival_s: f64,
    stats: ChannelStats,
}

impl<const N: usize> PacketChannel<N> {
    /// A channel with the given settings and an empty receiver.
    ///
    /// # Errors
    /// [`LinkError::Rcp`] naming `tau_msg_s` unless it is finite and `>= 0`;
    /// [`LinkError::OutOfRange`] naming `max_in_flight` if it is zero.
    pub fn new(settings: ChannelSettings) -> Result<Self> {
        seconds("tau_msg_s", settings.tau_msg_s)?;
        if settings.max_in_flight == 0 {
            return Err(LinkError::OutOfRange {
                field: "max_in_flight",
                value: 0.0,
                allowed: "at least 1",
            });
        }
        Ok(Self {
            settings,
            in_flight: VecDeque::with_capacity(settings.max_in_flight),
            held: None,
            last_send_s: f64::NEG_INFINITY,
            last_arrival_s: f64::NEG_INFINITY,
            stats: ChannelStats::default(),
        })
    }

    /// The settings.
    #[must_use]
    pub const fn settings(&self) -> &ChannelSettings {
        &self.settings
    }

    /// Sends `payload` at `t_s` (s) over the link read through `link`, drawing
    /// its latency from `rng` (use the [`crate::Substream::UPLINK`] or
    /// [`crate::Substream::DOWNLINK`] stream of the sample).
    ///
    /// # Errors
    /// [`LinkError::OutOfRange`] naming `t_s` unless finite;
    /// [`LinkError::NotIncreasing`] naming `t_s` if earlier than the previous
    /// send; [`LinkError::InFlightFull`] if `max_in_flight` messages are
    /// already in flight (the message is then not sent).
    pub fn send(
        &mut self,
        t_s: f64,
        payload: [f64; N],
        link: &mut TraceCursor<'_>,
        rng: &mut SampleRng,
    ) -> Result<SendOutcome> {
        if !t_s.is_finite() {
            return Err(LinkError::OutOfRange {
                field: "t_s",
                value: t_s,
                allowed: "finite",
            });
        }
        if t_s < self.last_send_s {
            return Err(LinkError::NotIncreasing {
                field: "t_s",
                value: t_s,
                previous: self.last_send_s,
            });
        }
        if self.in_flight.len() >= self.settings.max_in_flight {
            return Err(LinkError::InFlightFull {
                capacity: self.settings.max_in_flight,
            });
        }
        self.last_send_s = t_s;
        self.stats.sent += 1;
        let eps = self.settings.latency.sample_s(rng);
        let end = t_s + self.settings.tau_msg_s + eps;
        let through = match self.settings.delivery {
            DeliveryRule::OnAtSend => link.is_on(t_s),
            DeliveryRule::OnForWholeMessage => link.is_on_throughout(t_s, end),
        };
        if !through {
            self.stats.lost += 1;
            return Ok(SendOutcome::Lost);
        }
        let arrival_s = match self.settings.overtaking {
            OvertakingRule::Fifo => end.max(self.last_arrival_s),
            OvertakingRule::DropStale | OvertakingRule::DeliverOutOfOrder => end,
        };
        self.last_arrival_s = self.last_arrival_s.max(arrival_s);
        // Insert after every message arriving no later (stable in send order).
        let at = self.in_flight.partition_point(|m| m.arrival_s <= arrival_s);
        // Capacity was reserved in `new` and checked above: no allocation.
        self.in_flight.insert(
            at,
            Received {
                payload,
                sent_s: t_s,
                arrival_s,
            },
        );
        Ok(SendOutcome::Scheduled { arrival_s })
    }

    /// Hands every message that has arrived by `now_s` (s) to the receiver,
    /// in arrival order, and returns the message held afterwards (`None`
    /// before the first delivery).
    pub fn poll(&mut self, now_s: f64) -> Option<&Received<N>> {
        while let Some(m) = self.in_flight.front().copied() {
            if m.arrival_s > now_s {
                break;
            }
            self.in_flight.pop_front();
            let stale = self.settings.overtaking == OvertakingRule::DropStale
                && self.held.is_some_and(|h| h.sent_s > m.sent_s);
            if stale {
                self.stats.dropped_stale += 1;
            } else {
                self.stats.delivered += 1;
                self.held = Some(m);
            }
        }
        self.held.as_ref()
    }

    /// The message the receiver holds (as of the last [`Self::poll`]).
    #[must_use]
    pub const fn held(&self) -> Option<&Received<N>> {
        self.held.as_ref()
    }

    /// The age `now_s - t_k` (s) of the held message, `None` before the
    /// first delivery.
    #[must_use]
    pub fn age_s(&self, now_s: f64) -> Option<f64> {
        self.held.map(|h| h.age_s(now_s))
    }

    /// The arrival time (s) of the next message in flight (the earliest),
    /// `None` when nothing is in flight: the instant a receiver must next
    /// [`Self::poll`] at.
    #[must_use]
    pub fn next_arrival_s(&self) -> Option<f64> {
        self.in_flight.front().map(|m| m.arrival_s)
    }

    /// The number of messages in flight.
    #[must_use]
    pub fn in_flight(&self) -> usize {
        self.in_flight.len()
    }

    /// The counters.
    #[must_use]
    pub const fn stats(&self) -> ChannelStats {
        self.stats
    }

    /// Replaces the latency model (e.g. for the next Monte Carlo sample's
    /// nominal latency); nothing else changes and nothing allocates.
    pub const fn set_latency(&mut self, latency: LatencyModel) {
        self.settings.latency = latency;
    }

    /// Empties the channel and the receiver (keeps the allocation), for the
    /// next Monte Carlo sample.
    pub fn reset(&mut self) {
        self.in_flight.clear();
        self.held = None;
        self.last_send_s = f64::NEG_INFINITY;
        self.last_arrival_s = f64::NEG_INFINITY;
        self.stats = ChannelStats::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::latency::TruncatedNormal;
    use crate::seed::sample_rng;
    use crate::trace::LinkTrace;
    use approx::assert_relative_eq;

    fn always_on() -> LinkTrace {
        LinkTrace::from_switches(true, vec![], 100.0).unwrap()
    }

    #[test]
    fn next_arrival_and_set_latency() {
        let trace = always_on();
        let mut cur = trace.cursor();
        let mut rng = sample_rng(1, 2);
        let mut ch = PacketChannel::<1>::new(ChannelSettings {
            latency: LatencyModel::constant(0.5).unwrap(),
            ..ChannelSettings::default()
        })
        .unwrap();
        assert_eq!(ch.next_arrival_s(), None);
        ch.send(1.0, [1.0], &mut cur, &mut rng).unwrap();
        assert_relative_eq!(ch.next_arrival_s().unwrap(), 1.5);
        ch.set_latency(LatencyModel::constant(0.1).unwrap());
        ch.send(1.2, [2.0], &mut cur, &mut rng).unwrap();
        // The later message with the shorter latency arrives first.
        assert_relative_eq!(ch.next_arrival_s().unwrap(), 1.3);
        assert_relative_eq!(ch.poll(1.3).unwrap().payload[0], 2.0);
        assert_relative_eq!(ch.next_arrival_s().unwrap(), 1.5);
    }

    #[test]
    fn zero_latency_delivers_at_once_and_tracks_age() {
        let trace = always_on();
        let mut c = trace.cursor();
        let mut rng = sample_rng(1, 0);
        let mut ch = PacketChannel::<2>::new(ChannelSettings::default()).unwrap();
        assert!(ch.poll(0.0).is_none());
        let out = ch.send(1.0, [1.0, 2.0], &mut c, &mut rng).unwrap();
        assert_eq!(out, SendOutcome::Scheduled { arrival_s: 1.0 });
        let held = *ch.poll(1.0).unwrap();
        assert_relative_eq!(held.payload[0], 1.0);
        assert_relative_eq!(held.payload[1], 2.0);
        assert_relative_eq!(ch.age_s(1.25).unwrap(), 0.25);
    }

    #[test]
    fn delivery_rules_differ_at_a_switch() {
        // On until 1.0 s, off after.
        let trace = LinkTrace::from_switches(true, vec![1.0], 10.0).unwrap();
        let mut rng = sample_rng(1, 0);
        for (rule, expect_lost) in [
            (DeliveryRule::OnAtSend, false),
            (DeliveryRule::OnForWholeMessage, true),
        ] {
            let settings = ChannelSettings {
                latency: LatencyModel::constant(0.05).unwrap(),
                tau_msg_s: 0.1,
                delivery: rule,
                ..ChannelSettings::default()
            };
            let mut ch = PacketChannel::<1>::new(settings).unwrap();
            let mut c = trace.cursor();
            let out = ch.send(0.9, [0.0], &mut c, &mut rng).unwrap();
            assert_eq!(out == SendOutcome::Lost, expect_lost, "{rule:?}");
            let out = ch.send(0.8, [0.0], &mut c, &mut rng);
            assert!(matches!(out, Err(LinkError::NotIncreasing { .. })));
        }
    }

    #[test]
    fn overtaking_rules() {
        let trace = always_on();
        let jitter = LatencyModel::truncated_normal(TruncatedNormal {
            mean_s: 0.5,
            sd_s: 0.3,
            min_s: 0.0,
            max_s: 1.0,
        })
        .unwrap();
        for rule in [
            OvertakingRule::DropStale,
            OvertakingRule::Fifo,
            OvertakingRule::DeliverOutOfOrder,
        ] {
            let settings = ChannelSettings {
                latency: jitter,
                overtaking: rule,
                ..ChannelSettings::default()
            };
            let mut ch = PacketChannel::<1>::new(settings).unwrap();
            let mut c = trace.cursor();
            let mut rng = sample_rng(2, 0);
            let mut last_sent = f64::NEG_INFINITY;
            let mut went_back = false;
            for k in 0..2000 {
                let t = f64::from(k) * 0.02;
                ch.send(t, [t], &mut c, &mut rng).unwrap();
                if let Some(h) = ch.poll(t) {
                    went_back |= h.sent_s < last_sent;
                    last_sent = h.sent_s;
                    assert!(h.arrival_s <= t && h.arrival_s >= h.sent_s);
                }
            }
            let s = ch.stats();
            match rule {
                OvertakingRule::DropStale => assert!(!went_back && s.dropped_stale > 0),
                OvertakingRule::Fifo => assert!(!went_back && s.dropped_stale == 0),
                OvertakingRule::DeliverOutOfOrder => assert!(went_back),
            }
        }
    }

    #[test]
    fn full_buffer_is_an_error() {
        let trace = always_on();
        let mut c = trace.cursor();
        let mut rng = sample_rng(1, 0);
        let settings = ChannelSettings {
            latency: LatencyModel::constant(1.0).unwrap(),
            max_in_flight: 2,
            ..ChannelSettings::default()
        };
        let mut ch = PacketChannel::<1>::new(settings).unwrap();
        ch.send(0.0, [0.0], &mut c, &mut rng).unwrap();
        ch.send(0.1, [0.0], &mut c, &mut rng).unwrap();
        assert_eq!(
            ch.send(0.2, [0.0], &mut c, &mut rng),
            Err(LinkError::InFlightFull { capacity: 2 })
        );
        assert!(
            PacketChannel::<1>::new(ChannelSettings {
                tau_msg_s: -1.0,
                ..ChannelSettings::default()
            })
            .is_err()
        );
    }
}
