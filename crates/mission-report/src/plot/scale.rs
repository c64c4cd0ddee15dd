//! The colour scales, contour levels and labels of the heatmaps, per
//! [`MapKind`].

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use super::{Field, MapKind};

/// The diverging colour map of the difference maps at `t` in `[0, 1]`.
pub(super) fn diverging(t: f64) -> RGBColor {
    // t in [0, 1]: blue (0) - white (0.5) - red (1).
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, s: f64| (a + (b - a) * s).round().clamp(0.0, 255.0);
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let c = |r: f64, g: f64, b: f64| RGBColor(r as u8, g as u8, b as u8);
    if t < 0.5 {
        let s = t / 0.5;
        c(
            lerp(33.0, 255.0, s),
            lerp(102.0, 255.0, s),
            lerp(172.0, 255.0, s),
        )
    } else {
        let s = (t - 0.5) / 0.5;
        c(
            lerp(255.0, 178.0, s),
            lerp(255.0, 24.0, s),
            lerp(255.0, 43.0, s),
        )
    }
}

/// The colour range of a field for `kind`.
pub(super) fn value_range(field: &Field, kind: MapKind) -> (f64, f64) {
    let finite = field.values.iter().copied().filter(|v| v.is_finite());
    match kind {
        MapKind::SuccessPercent => (0.0, 100.0),
        MapKind::WidthPoints => {
            let m = finite.fold(0.0_f64, f64::max);
            (0.0, if m > 0.0 { m } else { 1.0 })
        }
        MapKind::CompletionTime => {
            let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            if lo.is_finite() && hi > lo {
                (lo, hi)
            } else if lo.is_finite() {
                (lo - 1.0, lo + 1.0)
            } else {
                (0.0, 1.0)
            }
        }
        MapKind::DifferencePoints => {
            let m = finite.fold(0.0_f64, |a, v| a.max(v.abs())).max(1.0);
            (-m, m)
        }
    }
}

/// The colour of `kind`'s map at `t` in `[0, 1]` (clamped).
pub(super) fn colour(kind: MapKind, t: f64) -> RGBColor {
    match kind {
        MapKind::DifferencePoints => diverging(t),
        _ => ViridisRGB::get_color(t.clamp(0.0, 1.0)),
    }
}

/// Contour levels to draw for `kind` over `range`.
pub(super) fn default_levels(kind: MapKind, range: (f64, f64)) -> Vec<f64> {
    match kind {
        MapKind::SuccessPercent => vec![50.0, 80.0, 90.0, 95.0, 99.0],
        // An interval width's contours would only trace its noise.
        MapKind::WidthPoints => Vec::new(),
        MapKind::CompletionTime => {
            let step = nice_step((range.1 - range.0) / 5.0);
            let mut v = Vec::new();
            let mut x = (range.0 / step).ceil() * step;
            while x < range.1 && v.len() < 12 {
                v.push(x);
                x += step;
            }
            v
        }
        MapKind::DifferencePoints => {
            let step = nice_step(range.1 / 2.0);
            vec![-2.0 * step, -step, step, 2.0 * step]
        }
    }
}

/// `raw` rounded to 1, 2, 5 or 10 times a power of ten (1 if `raw` is not
/// positive and finite).
pub(super) fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// The label of the contour at `level` on `kind`'s map.
pub(super) fn level_label(kind: MapKind, level: f64) -> String {
    match kind {
        MapKind::SuccessPercent => format!("{level:.0}%"),
        MapKind::CompletionTime => format!("{level:.0} s"),
        MapKind::DifferencePoints => format!("{level:+.0} pt"),
        MapKind::WidthPoints => format!("{level:.0} pt"),
    }
}
