//! Applying [`SimOptions`] to simulator settings: every given option over
//! the base, each checked, with the integrator, capture rule, station and
//! link family built from the options that configure them.

use commlink::OvertakingRule;
use mission_sim::integrate::{DEFAULT_TOL, Method};
use mission_sim::{
    ArrivalRule, Autonomy, CaptureCheck, Jitter, LostLinkPolicy, SampledStation, SimError,
    SimSettings, Station,
};
use rcp_metrics::{LinkFamily, Rate};

use super::{
    CaptureKind, IntegratorKind, JitterKind, OptionError, Problem, SimOptions, StationKind,
};

impl SimOptions {
    /// `base` with every given option applied, validated.
    pub(super) fn settings_over(&self, base: SimSettings) -> Result<SimSettings, OptionError> {
        let mut s = base;
        if let Some(a) = self.choice::<Autonomy>("autonomy") {
            s.autonomy = a;
        }
        if let Some(p) = self.choice::<LostLinkPolicy>("lost_link") {
            s.lost_link = p;
        }
        if let Some(r) = self.choice::<ArrivalRule>("arrival") {
            s.arrival = r;
        }
        if let Some(family) = self.link_family()? {
            s.link_family = family;
        }
        s.method = self.method(s.method)?;
        s.capture = self.capture(s.capture)?;
        s.station = self.station(s.station)?;
        if let Some(t) = self.number("fly_after_completion_s") {
            s.fly_after_completion_s = t;
        }
        if let Some(n) = self.integer("max_steps") {
            s.max_steps = n;
        }
        s.validate().map_err(|e| {
            match &e {
                SimError::Setting {
                    field,
                    value,
                    allowed,
                } => OptionError::range(option_of(field), *value, allowed),
                other => OptionError::new(
                    "settings",
                    Problem::Name {
                        value: other.to_string(),
                        allowed: "valid settings".into(),
                    },
                ),
            }
            .caused_by(e)
        })?;
        Ok(s)
    }

    /// The link family of `cycle_rate`, `mean_outage_s` or
    /// `outage_rate_per_s` (at most one), if given.
    fn link_family(&self) -> Result<Option<LinkFamily>, OptionError> {
        let given: Vec<_> = ["cycle_rate", "mean_outage_s", "outage_rate_per_s"]
            .into_iter()
            .filter(|n| self.is_given(n))
            .collect();
        if let [first, second, ..] = given[..] {
            return Err(OptionError::new(
                first,
                Problem::Conflicts { other: second },
            ));
        }
        if let Some(t) = self.number("mean_outage_s") {
            return LinkFamily::mean_outage(t)
                .map(Some)
                .map_err(|_| OptionError::range("mean_outage_s", t, "finite and > 0 s"));
        }
        if let Some(lambda_on) = self.number("outage_rate_per_s") {
            return Rate::new(lambda_on)
                .map(|r| Some(LinkFamily::OutageRate(r)))
                .map_err(|_| {
                    OptionError::range("outage_rate_per_s", lambda_on, "finite and > 0 per s")
                });
        }
        match self.number("cycle_rate") {
            Some(nu) => Rate::new(nu)
                .map(|r| Some(LinkFamily::CycleRate(r)))
                .map_err(|_| OptionError::range("cycle_rate", nu, "finite and > 0 per s")),
            None => Ok(None),
        }
    }

    /// The integrator of the options over `base`.
    fn method(&self, base: Method) -> Result<Method, OptionError> {
        let rk4 = match self.choice::<IntegratorKind>("integrator") {
            Some(IntegratorKind::Rk4) => true,
            Some(IntegratorKind::Dopri5) => false,
            None => matches!(base, Method::Rk4 { .. }),
        };
        let needs = |option: &str, value| {
            OptionError::new(
                option,
                Problem::Needs {
                    other: "integrator",
                    value,
                },
            )
        };
        if rk4 {
            for option in ["rtol", "atol", "h_max"] {
                if self.is_given(option) {
                    return Err(needs(option, "dopri5"));
                }
            }
            let h_base = match base {
                Method::Rk4 { h_s } => h_s,
                Method::Dopri5 { .. } => 1.0 / 240.0,
            };
            return Ok(Method::Rk4 {
                h_s: self.number("rk4_step").unwrap_or(h_base),
            });
        }
        if self.is_given("rk4_step") {
            return Err(needs("rk4_step", "rk4"));
        }
        let (rtol, atol, h_max_s) = match base {
            Method::Dopri5 {
                rtol,
                atol,
                h_max_s,
            } => (rtol, atol, h_max_s),
            Method::Rk4 { .. } => match Method::default() {
                Method::Dopri5 {
                    rtol,
                    atol,
                    h_max_s,
                } => (rtol, atol, h_max_s),
                Method::Rk4 { .. } => (DEFAULT_TOL, DEFAULT_TOL, 0.5),
            },
        };
        Ok(Method::Dopri5 {
            rtol: self.number("rtol").unwrap_or(rtol),
            atol: self.number("atol").unwrap_or(atol),
            h_max_s: self.number("h_max").unwrap_or(h_max_s),
        })
    }

    /// The capture check of the options over `base`.
    fn capture(&self, base: CaptureCheck) -> Result<CaptureCheck, OptionError> {
        let base_rate = match base {
            CaptureCheck::Grid { rate_hz } => rate_hz,
            CaptureCheck::Exact => 30.0,
        };
        let grid = match self.choice::<CaptureKind>("capture") {
            Some(CaptureKind::Grid) => true,
            Some(CaptureKind::Exact) => false,
            None => matches!(base, CaptureCheck::Grid { .. }),
        };
        if !grid {
            if self.is_given("capture_grid_hz") {
                return Err(OptionError::new(
                    "capture_grid_hz",
                    Problem::Needs {
                        other: "capture",
                        value: "grid",
                    },
                ));
            }
            return Ok(CaptureCheck::Exact);
        }
        Ok(CaptureCheck::Grid {
            rate_hz: self.number("capture_grid_hz").unwrap_or(base_rate),
        })
    }

    /// The sampled-station options given.
    fn sampled_given(&self) -> Vec<&'static str> {
        [
            "frame_rate_hz",
            "jitter",
            "jitter_s",
            "overtaking",
            "lost_link_timeout_s",
        ]
        .into_iter()
        .filter(|n| self.is_given(n))
        .collect()
    }

    /// The station of the options over `base`.
    fn station(&self, base: Station) -> Result<Station, OptionError> {
        let sampled = match (self.choice::<StationKind>("station"), base) {
            (Some(StationKind::Continuous), _) | (None, Station::Continuous) => None,
            (Some(StationKind::Sampled) | None, Station::Sampled(st)) => Some(st),
            (Some(StationKind::Sampled), Station::Continuous) => Some(SampledStation::at(50.0)),
        };
        let Some(mut st) = sampled else {
            if let Some(option) = self.sampled_given().first() {
                return Err(OptionError::new(
                    option,
                    Problem::Needs {
                        other: "station",
                        value: "sampled",
                    },
                ));
            }
            return Ok(Station::Continuous);
        };
        if let Some(f) = self.number("frame_rate_hz") {
            if !(f > 0.0 && f <= 1000.0) {
                return Err(OptionError::range("frame_rate_hz", f, "in (0, 1000] Hz"));
            }
            st.frame_rate_hz = f;
        }
        let w = self.number("jitter_s").unwrap_or(st.jitter.width_s());
        if !(0.0..=1.0).contains(&w) {
            return Err(OptionError::range("jitter_s", w, "in [0, 1] s"));
        }
        let kind = self
            .choice::<JitterKind>("jitter")
            .unwrap_or(match st.jitter {
                Jitter::None => JitterKind::None,
                Jitter::Uniform { .. } => JitterKind::Uniform,
                Jitter::TruncatedNormal { .. } => JitterKind::Normal,
            });
        st.jitter = match kind {
            JitterKind::None => Jitter::None,
            JitterKind::Uniform => Jitter::Uniform { half_width_s: w },
            JitterKind::Normal => Jitter::TruncatedNormal { sd_s: w },
        };
        if let Some(o) = self.choice::<OvertakingRule>("overtaking") {
            st.overtaking = o;
        }
        if let Some(to) = self.number("lost_link_timeout_s") {
            if !(to > 0.0 && to <= 60.0) {
                return Err(OptionError::range(
                    "lost_link_timeout_s",
                    to,
                    "in (0, 60] s",
                ));
            }
            st.lost_link_timeout_s = Some(to);
        }
        Ok(Station::Sampled(st))
    }
}

/// The option that sets the simulator setting `field`.
fn option_of(field: &str) -> &'static str {
    match field {
        "h_s" => "rk4_step",
        "rtol" => "rtol",
        "atol" => "atol",
        "h_max_s" => "h_max",
        "capture_grid_hz" => "capture_grid_hz",
        "fly_after_completion_s" => "fly_after_completion_s",
        "max_steps" => "max_steps",
        "frame_rate_hz" => "frame_rate_hz",
        "jitter_s" => "jitter_s",
        "lost_link_timeout_s" => "lost_link_timeout_s",
        _ => "settings",
    }
}
