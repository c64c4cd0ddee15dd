//! Transaction time of a message: `tau_msg = S_bits / R_bitrate`.

use crate::error::{RcpError, Result};
use crate::units::Seconds;

/// Bits in one IEEE 754 double (8 bytes).
pub const BITS_PER_DOUBLE: u64 = 64;

/// The size in bits of a message of `n` doubles: `64 n`.
///
/// The paper sends 7 doubles per control message, i.e. 56 bytes = 448 bits.
#[must_use]
pub const fn message_bits_for_doubles(n: u64) -> u64 {
    n * BITS_PER_DOUBLE
}

/// A strictly positive, finite transmission bitrate in bits per second
/// (bit/s).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Bitrate(f64);

impl Bitrate {
    /// A bitrate of `bits_per_s`, which must be finite and `> 0`.
    ///
    /// # Errors
    /// [`RcpError::OutOfRange`] naming `bitrate_bps` otherwise.
    pub fn new(bits_per_s: f64) -> Result<Self> {
        if bits_per_s.is_finite() && bits_per_s > 0.0 {
            Ok(Self(bits_per_s))
        } else {
            Err(RcpError::OutOfRange {
                field: "bitrate_bps",
                value: bits_per_s,
                allowed: "a finite bitrate in (0, inf) bit/s",
            })
        }
    }

    /// The bitrate in bit/s.
    #[must_use]
    pub const fn bits_per_s(self) -> f64 {
        self.0
    }
}

/// The transaction time `tau_msg = S_bits / R_bitrate` (s) of a message of
/// `message_bits` bits sent at `bitrate`.
///
/// For the paper's 448-bit message over VHF ACARS (2.4 kbit/s) this is
/// `0.18667 s`.
///
/// # Errors
/// [`RcpError::OutOfRange`] naming `message_bits` if it is NaN, infinite or
/// negative.
pub fn transaction_time(message_bits: f64, bitrate: Bitrate) -> Result<Seconds> {
    if !(message_bits.is_finite() && message_bits >= 0.0) {
        return Err(RcpError::OutOfRange {
            field: "message_bits",
            value: message_bits,
            allowed: "a finite size in [0, inf) bits",
        });
    }
    Seconds::new_named("transaction_time_s", message_bits / bitrate.0)
}

/// Named bitrates of aeronautical data links, each with its source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum BitratePreset {
    /// VHF ACARS, about 2.4 kbit/s (Tooley & Wyatt, *Aircraft
    /// Communications and Navigation Systems*, 2017, as cited by the paper).
    VhfAcars,
    /// AeroMACS at its maximum of 9.2 Mbit/s (the paper, section
    /// "Analysis of Communicability").
    AeroMacs,
    /// VDL Mode 2, 31.5 kbit/s D8PSK (ICAO Annex 10, Volume III, Part I,
    /// Chapter 6, VHF air-ground digital link).
    VdlMode2,
}

impl BitratePreset {
    /// Every preset, in a stable order.
    pub const ALL: [Self; 3] = [Self::VhfAcars, Self::AeroMacs, Self::VdlMode2];

    /// The preset's bitrate.
    #[must_use]
    pub fn bitrate(self) -> Bitrate {
        Bitrate(match self {
            Self::VhfAcars => 2_400.0,
            Self::AeroMacs => 9.2e6,
            Self::VdlMode2 => 31_500.0,
        })
    }

    /// A short machine-friendly name (`"acars"`, `"aeromacs"`, `"vdl2"`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::VhfAcars => "acars",
            Self::AeroMacs => "aeromacs",
            Self::VdlMode2 => "vdl2",
        }
    }

    /// Where the number comes from.
    #[must_use]
    pub const fn source(self) -> &'static str {
        match self {
            Self::VhfAcars => "VHF ACARS 2.4 kbit/s (Tooley & Wyatt 2017, cited by the paper)",
            Self::AeroMacs => "AeroMACS maximum 9.2 Mbit/s (the paper)",
            Self::VdlMode2 => "VDL Mode 2 D8PSK 31.5 kbit/s (ICAO Annex 10 Vol. III)",
        }
    }

    /// The preset called `name` (see [`BitratePreset::name`]), if any.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_acars_message_takes_0_18667_s() {
        let bits = message_bits_for_doubles(7);
        assert_eq!(bits, 448);
        #[allow(clippy::cast_precision_loss, reason = "448 is exact in f64")]
        let tau = transaction_time(bits as f64, BitratePreset::VhfAcars.bitrate()).unwrap();
        assert_relative_eq!(tau.get(), 0.186_666_666_666_666_66, max_relative = 1e-15);
    }

    #[test]
    fn presets_round_trip_by_name() {
        for p in BitratePreset::ALL {
            assert_eq!(BitratePreset::from_name(p.name()), Some(p));
            assert!(p.bitrate().bits_per_s() > 0.0);
        }
        assert_eq!(BitratePreset::from_name("nope"), None);
    }

    #[test]
    fn bad_sizes_and_rates_name_their_field() {
        let e = Bitrate::new(0.0).unwrap_err();
        assert!(e.to_string().contains("bitrate_bps"), "{e}");
        let e = transaction_time(-1.0, Bitrate::new(1.0).unwrap()).unwrap_err();
        assert!(e.to_string().contains("message_bits"), "{e}");
    }
}
