//! Actuator saturation switches: the instants where a channel's command
//! reaches or leaves its limit.
//!
//! Between stops each channel's saturation mode ([`Sat`]) is frozen, so the
//! right-hand side is smooth inside every step; a command that passes the
//! boundary of its mode is a switch, located as a stop. Two ways find one:
//!
//! - *ahead*: the remote pilot's command up to `t + D` is a function of the
//!   history alone, so a switch there is found before the step (one probe
//!   at its end, a search only when it shows a crossing) and the step lands
//!   on it;
//! - *inside* a computed step: a stage saw a command past its boundary
//!   ([`StageWatch`]); the switch is located on the step's dense output and
//!   the step redone to end on it.
//!
//! Both searches are [`locate_crossing`] of a command given as a function
//! of time; the closed loop supplies it (`ClosedLoop::predict_switch`,
//! `ClosedLoop::locate_switch` in `closed_loop.rs`). The root of each
//! crossing is found by [`illinois`], a regula falsi.

use f16_control::References;
use f16_dynamics::{ControlVector, StateVector};

use super::plant::Plant;
use super::state::N_INTEGRATORS;

/// Bracket width at which a saturation switch counts as located, s.
pub(crate) const SWITCH_TOL_S: f64 = 1e-10;
/// How far (deg, or throttle fraction) a command must pass a limit before a
/// step is searched for a saturation switch: above the noise between the
/// dense output and the step that is redone to end on the switch.
pub(crate) const SAT_HYSTERESIS: f64 = 1e-7;
/// Most iterations of the regula falsi.
const MAX_ROOT_ITERATIONS: usize = 40;

/// The saturation mode of one actuator channel, frozen between stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Sat {
    /// Inside the limits: the unsaturated command is applied.
    Free,
    /// At the lower limit.
    Lo,
    /// At the upper limit.
    Hi,
}

/// No law acts on the channels.
pub(crate) const NO_LAW: ControlVector = [f64::NAN; 4];

/// The saturation mode of command `v` within `[lo, hi]` (NaN: free).
#[inline]
pub(crate) fn classify(v: f64, [lo, hi]: [f64; 2]) -> Sat {
    if v > hi {
        Sat::Hi
    } else if v < lo {
        Sat::Lo
    } else {
        Sat::Free
    }
}

/// The LQR inner loop's command with the saturation modes `sat` applied,
/// and the unsaturated command. Inside the limits this is bit-identical to
/// `LowLevelController::control`.
#[inline]
pub(crate) fn saturated_law<G>(
    plant: &Plant<G>,
    sat: &[Sat; 4],
    x: &StateVector,
    integrators: &[f64; N_INTEGRATORS],
    refs: &References,
) -> (ControlVector, ControlVector) {
    let v = plant.llc.unsaturated_control(x, integrators, refs);
    (saturate(&v, sat, &plant.limits()), v)
}

/// The command `v` with the modes `sat` applied on the channels' limits.
#[inline]
pub(crate) fn saturate(v: &ControlVector, sat: &[Sat; 4], lim: &[[f64; 2]; 4]) -> ControlVector {
    let mut u = *v;
    for ((uk, &m), [lo, hi]) in u.iter_mut().zip(sat).zip(lim) {
        match m {
            Sat::Free => {}
            Sat::Lo => *uk = *lo,
            Sat::Hi => *uk = *hi,
        }
    }
    u
}

/// How far command `v` is past the boundary that the mode `m` of a channel
/// with limits `[lo, hi]` would cross next: positive once the mode must
/// change (`Free`: beyond either limit; `Hi`: below `hi`; `Lo`: above `lo`).
#[inline]
pub(crate) fn past_boundary(v: f64, [lo, hi]: [f64; 2], m: Sat) -> f64 {
    match m {
        Sat::Free => (v - hi).max(lo - v),
        Sat::Hi => hi - v,
        Sat::Lo => v - lo,
    }
}

/// Whether some channel's command, now `v` (rate `rate`, 1/s) may reach
/// the boundary of its mode within `dt_s` (s): a margin of twice the linear
/// extrapolation; unknown values (NaN) always may.
#[inline]
pub(crate) fn may_reach_limit(
    v: &ControlVector,
    rate: &ControlVector,
    sat: &[Sat; 4],
    lim: &[[f64; 2]; 4],
    dt_s: f64,
) -> bool {
    (0..4).any(|k| {
        let g = past_boundary(v[k], lim[k], sat[k]);
        let r = rate[k].abs();
        !(g.is_finite() && r.is_finite()) || g + 2.0 * r * dt_s + SAT_HYSTERESIS > 0.0
    })
}

/// What the stages of a step saw of the unsaturated command.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StageWatch {
    /// Channels whose command passed the boundary of their mode.
    pub(crate) crossed: [bool; 4],
    /// The command at the last stage evaluated (the step's end).
    pub(crate) last_v: ControlVector,
}

impl Default for StageWatch {
    fn default() -> Self {
        Self {
            crossed: [false; 4],
            last_v: NO_LAW,
        }
    }
}

impl StageWatch {
    /// A stage computed the unsaturated command `v` under the modes `sat`.
    #[inline]
    pub(crate) fn observe(&mut self, v: &ControlVector, sat: &[Sat; 4], lim: &[[f64; 2]; 4]) {
        for (k, crossed) in self.crossed.iter_mut().enumerate() {
            if past_boundary(v[k], lim[k], sat[k]) > SAT_HYSTERESIS {
                *crossed = true;
            }
        }
        self.last_v = *v;
    }

    /// Whether any channel crossed.
    pub(crate) fn any(&self) -> bool {
        self.crossed.iter().any(|&c| c)
    }
}

/// A located saturation switch: when, which channel, its new mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Switch {
    pub(crate) t_s: f64,
    pub(crate) channel: usize,
    pub(crate) mode: Sat,
}

impl Switch {
    /// The channel and its new mode.
    pub(crate) const fn change(&self) -> (usize, Sat) {
        (self.channel, self.mode)
    }
}

/// The first instant in `[a, b]` where `g` becomes positive, given
/// `ga = g(a)` and `gb = g(b) > 0`: `a` itself if `ga >= 0`, else the
/// Illinois variant of regula falsi (the retained end's value is halved
/// when the same end moves twice), to a bracket of [`SWITCH_TOL_S`]; the
/// right end of the final bracket, where `g > 0`.
pub(crate) fn illinois(mut g: impl FnMut(f64) -> f64, a: f64, b: f64, ga: f64, gb: f64) -> f64 {
    if ga >= 0.0 {
        return a;
    }
    let (mut a, mut b, mut ga, mut gb) = (a, b, ga, gb);
    let mut side = 0i8;
    for _ in 0..MAX_ROOT_ITERATIONS {
        if b - a <= SWITCH_TOL_S {
            break;
        }
        let m = (a * gb - b * ga) / (gb - ga);
        let m = if m > a && m < b { m } else { 0.5 * (a + b) };
        let gm = g(m);
        if gm > 0.0 {
            b = m;
            gb = gm;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = m;
            ga = gm;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    b
}

/// Where a switch is searched: `(t0, t1]`, the channels flagged in
/// `crossed`, bracketed on `pieces` equal parts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SwitchSearch {
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    pub(crate) crossed: [bool; 4],
    pub(crate) pieces: u32,
}

/// The first instant of the search's interval where the unsaturated command
/// `v_at(t)` of a flagged channel passes the boundary of its mode in `sat`
/// (limits `lim`), with the channel and its new mode: the first of the
/// `pieces` brackets whose end shows a crossing, then [`illinois`] per
/// channel. `None` if no bracket end shows one.
pub(crate) fn locate_crossing(
    mut v_at: impl FnMut(f64) -> ControlVector,
    sat: &[Sat; 4],
    lim: &[[f64; 2]; 4],
    search: SwitchSearch,
) -> Option<Switch> {
    let SwitchSearch {
        t0,
        t1,
        crossed,
        pieces,
    } = search;
    let g = |v: &ControlVector, k: usize| past_boundary(v[k], lim[k], sat[k]);
    let mut prev = t0;
    let mut g_prev = v_at(t0);
    for q in 1..=pieces {
        let tq = if q == pieces {
            t1
        } else {
            t0 + (t1 - t0) * f64::from(q) / f64::from(pieces)
        };
        let vq = v_at(tq);
        let mut best: Option<Switch> = None;
        for k in (0..4).filter(|&k| crossed[k] && g(&vq, k) > SAT_HYSTERESIS) {
            let mode = match sat[k] {
                Sat::Free if vq[k] > lim[k][1] => Sat::Hi,
                Sat::Free => Sat::Lo,
                _ => Sat::Free,
            };
            let t_s = illinois(|m| g(&v_at(m), k), prev, tq, g(&g_prev, k), g(&vq, k));
            if best.is_none_or(|b| t_s < b.t_s) {
                best = Some(Switch {
                    t_s,
                    channel: k,
                    mode,
                });
            }
        }
        if best.is_some() {
            return best;
        }
        prev = tq;
        g_prev = vq;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_the_crossing_of_a_ramp() {
        let mut calls = 0;
        let t = illinois(
            |t| {
                calls += 1;
                t - 0.3
            },
            0.0,
            1.0,
            -0.3,
            0.7,
        );
        // The answer is the right end of a bracket no wider than the
        // tolerance: at or just past the root.
        assert!(t >= 0.3 && t - 0.3 <= SWITCH_TOL_S, "t = {t}");
        assert!(calls <= MAX_ROOT_ITERATIONS, "{calls} evaluations");
    }

    #[test]
    fn illinois_converges_on_a_curved_crossing_and_returns_the_positive_side() {
        // g(t) = t^3 - 0.1: root at 0.1^(1/3); the plain regula falsi would
        // stall on one side, Illinois halves it.
        let root = 0.1f64.cbrt();
        let mut calls = 0;
        let t = illinois(
            |t| {
                calls += 1;
                t * t * t - 0.1
            },
            0.0,
            1.0,
            -0.1,
            0.9,
        );
        assert!(t >= root - 1e-15, "the right end, g > 0: {t} vs {root}");
        assert!(t - root <= SWITCH_TOL_S + 1e-15, "{t} vs {root}");
        assert!(calls < MAX_ROOT_ITERATIONS, "{calls} evaluations");
    }

    #[test]
    fn a_crossing_already_at_the_left_end_is_the_left_end() {
        assert_eq!(
            illinois(|_| panic!("not called"), 2.0, 3.0, 0.0, 1.0).to_bits(),
            2.0f64.to_bits()
        );
    }

    const LIMS: [[f64; 2]; 4] = [[0.0, 1.0], [-25.0, 25.0], [-21.5, 21.5], [-30.0, 30.0]];

    #[test]
    fn a_switch_on_a_ramp_is_located_where_the_command_reaches_its_limit() {
        // The elevator command ramps at 30 deg/s from 0: it reaches +25 deg
        // at 5/6 s; the aileron ramps down at -10 deg/s and reaches -21.5 at
        // 2.15 s, later. Four brackets on [0, 3] s, both flagged.
        let v_at = |t: f64| [0.5, 30.0 * t, -10.0 * t, 0.0];
        let search = SwitchSearch {
            t0: 0.0,
            t1: 3.0,
            crossed: [false, true, true, false],
            pieces: 4,
        };
        let s = locate_crossing(v_at, &[Sat::Free; 4], &LIMS, search).expect("a switch");
        assert_eq!(s.change(), (1, Sat::Hi));
        assert!(
            s.t_s >= 5.0 / 6.0 && s.t_s - 5.0 / 6.0 <= SWITCH_TOL_S,
            "{}",
            s.t_s
        );
        // Leaving the limit: saturated high, the command ramps back down.
        let down = |t: f64| [0.5, 40.0 - 10.0 * t, 0.0, 0.0];
        let search = SwitchSearch {
            t0: 0.0,
            t1: 2.0,
            crossed: [false, true, false, false],
            pieces: 1,
        };
        let sat = [Sat::Free, Sat::Hi, Sat::Free, Sat::Free];
        let s = locate_crossing(down, &sat, &LIMS, search).expect("a switch");
        assert_eq!(s.change(), (1, Sat::Free));
        assert!(s.t_s >= 1.5 && s.t_s - 1.5 <= SWITCH_TOL_S, "{}", s.t_s);
        // An unflagged channel is not searched.
        let search = SwitchSearch {
            crossed: [true, false, false, false],
            ..search
        };
        assert_eq!(locate_crossing(down, &sat, &LIMS, search), None);
    }

    #[test]
    fn modes_and_boundaries() {
        let lim = [-25.0, 25.0];
        assert_eq!(classify(30.0, lim), Sat::Hi);
        assert_eq!(classify(-30.0, lim), Sat::Lo);
        assert_eq!(classify(f64::NAN, lim), Sat::Free);
        // Free: how far beyond either limit; at a limit: how far back inside.
        assert!((past_boundary(20.0, lim, Sat::Free) + 5.0).abs() < 1e-12);
        assert!((past_boundary(27.0, lim, Sat::Free) - 2.0).abs() < 1e-12);
        assert!((past_boundary(24.0, lim, Sat::Hi) - 1.0).abs() < 1e-12);
        assert!((past_boundary(-24.0, lim, Sat::Lo) - 1.0).abs() < 1e-12);
        let lims = [[0.0, 1.0], lim, lim, lim];
        let u = saturate(
            &[0.5, 30.0, -30.0, 3.0],
            &[Sat::Free, Sat::Hi, Sat::Lo, Sat::Free],
            &lims,
        );
        assert_eq!(
            u.map(f64::to_bits),
            [0.5, 25.0, -25.0, 3.0].map(f64::to_bits)
        );
    }

    #[test]
    fn a_command_far_from_its_limits_cannot_reach_them_within_a_short_step() {
        let lims = LIMS;
        let v = [0.5, 0.0, 0.0, 0.0];
        let rate = [0.1, 10.0, 10.0, 10.0];
        let sat = [Sat::Free; 4];
        assert!(!may_reach_limit(&v, &rate, &sat, &lims, 0.01));
        // Twice the linear extrapolation: 10 deg/s for 1.1 s reaches 22 > 21.5.
        assert!(may_reach_limit(&v, &rate, &sat, &lims, 1.1));
        // Unknown values always may.
        assert!(may_reach_limit(&NO_LAW, &rate, &sat, &lims, 0.0));
    }

    #[test]
    fn the_stage_watch_flags_channels_past_their_boundary() {
        let lims = LIMS;
        let mut w = StageWatch::default();
        w.observe(&[0.5, 0.0, 0.0, 0.0], &[Sat::Free; 4], &lims);
        assert!(!w.any());
        // Within the hysteresis: not yet.
        w.observe(
            &[1.0 + 0.5 * SAT_HYSTERESIS, 0.0, 0.0, 0.0],
            &[Sat::Free; 4],
            &lims,
        );
        assert!(!w.any());
        w.observe(&[0.5, 26.0, 0.0, 0.0], &[Sat::Free; 4], &lims);
        assert_eq!(w.crossed, [false, true, false, false]);
        assert_eq!(w.last_v[1].to_bits(), 26.0f64.to_bits());
    }
}
