//! Aerodynamic coefficient models: the Stevens & Lewis tables (in two
//! transcriptions, [`TableSet`]) and the Morelli (1998) polynomials, plus the
//! damping table both share in the benchmark.

mod nasa_tables;
pub(crate) mod tables;

pub mod morelli;
pub mod stevens;

pub use stevens::Coefficients;

/// Wing area `S`, ft² (Stevens & Lewis, Table 3.5-1 / Appendix A).
pub const WING_AREA_FT2: f64 = 300.0;
/// Wing span `b`, ft.
pub const SPAN_FT: f64 = 30.0;
/// Mean aerodynamic chord `cbar`, ft.
pub const CHORD_FT: f64 = 11.32;
/// Reference centre-of-gravity position of the aerodynamic data, fraction of
/// the mean aerodynamic chord.
pub const XCG_REF: f64 = 0.35;

/// Which transcription of the Stevens & Lewis data a model reads: the
/// aerodynamic tables, the damping table and the engine's thrust tables.
///
/// The two sets differ in nine table entries and one constant; the crate's
/// data provenance section lists them with their sources.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TableSet {
    /// The tables of the AeroBench benchmark (AeroBenchVVPython and the
    /// MATLAB AeroBenchVV agree entry for entry). This is the default.
    #[default]
    AeroBench,
    /// The tables of NASA's NESC F-16 check-case package, `F16_aero.dml`
    /// (mod P, 2013-10-21) and `F16_prop.dml` (2012-08-07), which pass
    /// NASA's 25 static check cases.
    Nasa,
}

impl TableSet {
    /// The data of this set.
    #[inline(always)]
    pub(crate) fn data(self) -> &'static tables::StevensData {
        match self {
            Self::AeroBench => &tables::AEROBENCH,
            Self::Nasa => &nasa_tables::NASA,
        }
    }
}

/// Which aerodynamic data the model uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AeroModel {
    /// The Stevens & Lewis wind-tunnel look-up tables (Appendix A), linearly
    /// interpolated, as AeroBench transcribes them ([`TableSet::AeroBench`]).
    /// This is the default.
    #[default]
    Stevens,
    /// The same look-up model on NASA's transcription of the tables
    /// ([`TableSet::Nasa`]): NASA's aerodynamic tables and `C_Z` sideslip
    /// constant, and NASA's thrust tables for the engine.
    StevensNasa,
    /// The Morelli (1998) global polynomial fits of the same data. As in the
    /// AeroBench benchmark, the table damping terms are added on top of the
    /// polynomials' own rate terms (see [`crate::F16Settings::morelli_table_damping`]);
    /// the damping and thrust tables are AeroBench's.
    Morelli,
}

impl AeroModel {
    /// Every model, in a fixed order (for tests and sweeps).
    pub const ALL: [Self; 3] = [Self::Stevens, Self::StevensNasa, Self::Morelli];

    /// A short lower-case name: `"stevens"`, `"stevens-nasa"` or `"morelli"`
    /// (what [`str::parse`] reads back).
    pub fn name(self) -> &'static str {
        match self {
            Self::Stevens => "stevens",
            Self::StevensNasa => "stevens-nasa",
            Self::Morelli => "morelli",
        }
    }

    /// One line naming the data: the model and the table set it reads.
    pub fn description(self) -> &'static str {
        match self {
            Self::Stevens => "Stevens & Lewis tables, AeroBench transcription",
            Self::StevensNasa => {
                "Stevens & Lewis tables, NASA NESC transcription (F16_aero.dml, F16_prop.dml)"
            }
            Self::Morelli => {
                "Morelli (1998) polynomials; damping and thrust tables of the AeroBench transcription"
            }
        }
    }

    /// The table set the model reads for the Stevens look-ups, the damping
    /// table and the engine's thrust.
    #[inline(always)]
    pub fn table_set(self) -> TableSet {
        match self {
            Self::Stevens | Self::Morelli => TableSet::AeroBench,
            Self::StevensNasa => TableSet::Nasa,
        }
    }
}

impl std::fmt::Display for AeroModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for AeroModel {
    type Err = crate::ParameterError;

    /// Reads a [`AeroModel::name`], in any case.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.to_ascii_lowercase();
        Self::ALL
            .into_iter()
            .find(|m| m.name() == lower)
            .ok_or_else(|| crate::ParameterError::UnknownAeroModel { name: s.to_owned() })
    }
}

/// What the aerodynamic coefficients depend on: airspeed, flow angles and
/// surface deflections in degrees (the tables' units), body rates in rad/s
/// (of one run, or of each run of a batch: see [`crate::real`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AeroInputs<T = f64> {
    /// True airspeed, ft/s.
    pub vt_ftps: T,
    /// Angle of attack, deg.
    pub alpha_deg: T,
    /// Sideslip, deg (positive with the wind in the right ear).
    pub beta_deg: T,
    /// Body roll rate, rad/s (positive right wing down).
    pub p_radps: T,
    /// Body pitch rate, rad/s (positive nose up).
    pub q_radps: T,
    /// Body yaw rate, rad/s (positive nose right).
    pub r_radps: T,
    /// Elevator, deg (positive trailing edge down).
    pub elevator_deg: T,
    /// Aileron, deg (positive rolls left).
    pub aileron_deg: T,
    /// Rudder, deg (positive trailing edge left).
    pub rudder_deg: T,
}
