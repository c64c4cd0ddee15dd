//! Aerodynamic coefficient models: the Stevens & Lewis tables and the Morelli
//! (1998) polynomials, plus the damping table both share in the benchmark.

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

/// Which aerodynamic data the model uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AeroModel {
    /// The Stevens & Lewis wind-tunnel look-up tables (Appendix A), linearly
    /// interpolated. This is the default.
    #[default]
    Stevens,
    /// The Morelli (1998) global polynomial fits of the same data. As in the
    /// AeroBench benchmark, the table damping terms are added on top of the
    /// polynomials' own rate terms (see [`crate::F16Settings::morelli_table_damping`]).
    Morelli,
}

impl AeroModel {
    /// Both models, in a fixed order (for tests and sweeps).
    pub const ALL: [Self; 2] = [Self::Stevens, Self::Morelli];

    /// A short lower-case name: `"stevens"` or `"morelli"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stevens => "stevens",
            Self::Morelli => "morelli",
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

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "stevens" => Ok(Self::Stevens),
            "morelli" => Ok(Self::Morelli),
            _ => Err(crate::ParameterError::UnknownAeroModel { name: s.to_owned() }),
        }
    }
}
